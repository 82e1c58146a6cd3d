//! The checks of the sweep configuration's blocks: every list and value against its range,
//! each error naming its dotted key.

use super::config::{Comparison, ConfigError, GranularBlock, SlideGrid, WalkGrid};
use super::traverse_block::TraverseBlock;

pub(super) fn invalid(
    key: &'static str,
    value: String,
    allowed: &'static str,
) -> Result<(), ConfigError> {
    Err(ConfigError::Invalid {
        key,
        value,
        allowed: allowed.to_string(),
    })
}

fn list(values: &[f64]) -> String {
    format!("{values:?}")
}

fn slopes_ok(slopes: &[f64], max_deg: f64) -> bool {
    !slopes.is_empty()
        && slopes
            .iter()
            .all(|s| s.is_finite() && *s >= 0.0 && *s < max_deg)
}

fn coefficients_ok(values: &[f64]) -> bool {
    !values.is_empty()
        && values
            .iter()
            .all(|m| m.is_finite() && *m > 0.0 && *m <= 2.0)
}

fn speed_ok(v: f64) -> bool {
    v.is_finite() && v > 0.0 && v <= 1.0
}

impl WalkGrid {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        if !slopes_ok(&self.slopes_deg, 60.0) {
            return invalid(
                "walk.slopes_deg",
                list(&self.slopes_deg),
                "a non-empty list of slopes in [0, 60) degrees",
            );
        }
        if self.speeds_mps.is_empty() || !self.speeds_mps.iter().all(|v| speed_ok(*v)) {
            return invalid(
                "walk.speeds_mps",
                list(&self.speeds_mps),
                "a non-empty list of speeds in (0, 1] m/s",
            );
        }
        Ok(())
    }
}

impl SlideGrid {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        if !slopes_ok(&self.slopes_deg, 60.0) {
            return invalid(
                "slide.slopes_deg",
                list(&self.slopes_deg),
                "a non-empty list of slopes in [0, 60) degrees",
            );
        }
        if !coefficients_ok(&self.mu_s) {
            return invalid(
                "slide.mu_s",
                list(&self.mu_s),
                "a non-empty list of coefficients in (0, 2]",
            );
        }
        if !speed_ok(self.speed_mps) {
            return invalid("slide.speed_mps", self.speed_mps.to_string(), "(0, 1] m/s");
        }
        Ok(())
    }
}

impl Comparison {
    pub(super) fn validate(&self, walk: &WalkGrid, slide: &SlideGrid) -> Result<(), ConfigError> {
        if self.speeds_mps.iter().any(|v| !walk.speeds_mps.contains(v)) {
            return invalid(
                "comparison.speeds_mps",
                list(&self.speeds_mps),
                "speeds listed in walk.speeds_mps",
            );
        }
        if self.mu_s.iter().any(|m| !slide.mu_s.contains(m)) {
            return invalid(
                "comparison.mu_s",
                list(&self.mu_s),
                "values listed in slide.mu_s",
            );
        }
        if self.bootstrap_replicates == 0 || self.bootstrap_replicates > 100_000 {
            return invalid(
                "comparison.bootstrap_replicates",
                self.bootstrap_replicates.to_string(),
                "1 to 100000",
            );
        }
        Ok(())
    }
}

impl GranularBlock {
    pub(super) fn validate(&self, gravity_mps2: f64) -> Result<(), ConfigError> {
        if !slopes_ok(&self.slopes_deg, 30.0 + 1e-12) {
            return invalid(
                "granular.slopes_deg",
                list(&self.slopes_deg),
                "a non-empty list of slopes in [0, 30] degrees",
            );
        }
        if !coefficients_ok(&self.mu_s) {
            return invalid(
                "granular.mu_s",
                list(&self.mu_s),
                "a non-empty list of coefficients in (0, 2]",
            );
        }
        if self.repetitions == 0 || self.repetitions > 1000 {
            return invalid(
                "granular.repetitions",
                self.repetitions.to_string(),
                "1 to 1000",
            );
        }
        for &slope in &self.slopes_deg {
            if let Err(e) = self.bed.bed_spec(slope, gravity_mps2).validate() {
                return Err(ConfigError::Parse(format!("[granular.bed]: {e}")));
            }
        }
        Ok(())
    }
}

impl TraverseBlock {
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        if !coefficients_ok(&self.mu_s) {
            return invalid(
                "traverse.mu_s",
                list(&self.mu_s),
                "a non-empty list of coefficients in (0, 2]",
            );
        }
        if self.repetitions == 0 || self.repetitions > 100 {
            return invalid(
                "traverse.repetitions",
                self.repetitions.to_string(),
                "1 to 100",
            );
        }
        Ok(())
    }
}

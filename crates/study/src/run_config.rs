//! The whole configuration of one run (scenario, mode, commanded speed, protocol, controller
//! parameters) as one typed, versioned record. A run's bag stores it as JSON in its `glissade`
//! metadata record, so that anything made from the bag (the signal table, a granular replay)
//! knows exactly how the run was made; [`RunConfig::from_bag`] is the one way to read it back.

use std::collections::BTreeMap;
use std::path::Path;

use glissade_control::slide::SlideParams;
use glissade_control::walk::{WalkParams, WalkPreset};
use glissade_model::{Mode, Scenario, ScenarioConfig};
use glissade_sim::bag::Bag;
use serde::{Deserialize, Serialize};

use crate::episode::EpisodeSpec;
use crate::error::StudyError;

/// Version of the record's layout; a bag with another version is refused, not guessed at.
pub const RUN_CONFIG_VERSION: u32 = 1;
/// Key of the record in the bag's `glissade` metadata.
pub const RUN_CONFIG_KEY: &str = "run_config";

/// The controllers' parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerParams {
    /// The preset the walker's parameters come from (recorded with the run).
    #[serde(default)]
    pub walker: WalkPreset,
    /// The walker's.
    pub walk: WalkParams,
    /// The slider's.
    pub slide: SlideParams,
}

impl ControllerParams {
    /// The default parameters (the reference walker) with both controllers commanded to
    /// `speed_mps`.
    pub fn at_speed(speed_mps: f64) -> Self {
        Self::with_walker(WalkPreset::Reference, speed_mps)
    }

    /// The walker of `preset` and the default slider, both commanded to `speed_mps`.
    pub fn with_walker(preset: WalkPreset, speed_mps: f64) -> Self {
        Self {
            walker: preset,
            walk: WalkParams {
                speed_mps,
                ..WalkParams::preset(preset)
            },
            slide: SlideParams {
                speed_mps,
                ..SlideParams::default()
            },
        }
    }

    /// The commanded speed of `mode`'s controller, m/s.
    pub fn speed_of(&self, mode: Mode) -> f64 {
        match mode {
            Mode::Walk => self.walk.speed_mps,
            Mode::Slide | Mode::SlideGranular => self.slide.speed_mps,
        }
    }
}

/// Everything that determines a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Layout version ([`RUN_CONFIG_VERSION`]).
    pub format_version: u32,
    /// The glissade version that made the run.
    pub glissade_version: String,
    /// Locomotion mode.
    pub mode: Mode,
    /// The scenario (validated again when read back).
    pub scenario: ScenarioConfig,
    /// Commanded speed, m/s.
    pub speed_mps: f64,
    /// Distance the measured window must cover, m.
    pub distance_m: f64,
    /// Simulated time allowed for the measured window, s.
    pub timeout_s: f64,
    /// The controllers' parameters.
    pub controllers: ControllerParams,
    /// Total robot mass, kg.
    pub mass_kg: f64,
    /// One physics step in this many is logged.
    pub log_every_steps: usize,
}

impl RunConfig {
    /// The record of a run of `scenario` under `spec` with `controllers`.
    pub fn new(
        scenario: &Scenario,
        spec: &EpisodeSpec,
        controllers: &ControllerParams,
        mass_kg: f64,
        log_every_steps: usize,
    ) -> Self {
        Self {
            format_version: RUN_CONFIG_VERSION,
            glissade_version: env!("CARGO_PKG_VERSION").to_string(),
            mode: spec.mode,
            scenario: scenario.config().clone(),
            speed_mps: spec.speed,
            distance_m: spec.distance,
            timeout_s: spec.timeout,
            controllers: controllers.clone(),
            mass_kg,
            log_every_steps,
        }
    }

    /// The bag metadata that holds this record.
    pub fn to_metadata(&self) -> Result<BTreeMap<String, String>, StudyError> {
        let json = serde_json::to_string(self).map_err(|e| StudyError::Serialise {
            what: "the run configuration",
            message: e.to_string(),
        })?;
        Ok(BTreeMap::from([(RUN_CONFIG_KEY.to_string(), json)]))
    }

    /// The record stored in `bag` (read from `path`), checked: the version is this one and
    /// the scenario is valid.
    pub fn from_bag(bag: &Bag, path: &Path) -> Result<Self, StudyError> {
        let bad = |message: String| StudyError::RunConfig {
            path: path.to_path_buf(),
            message,
        };
        let json = bag.metadata.get(RUN_CONFIG_KEY).ok_or_else(|| {
            bad(format!(
                "the bag has no `{RUN_CONFIG_KEY}` metadata (not a glissade run log, or one written before version {RUN_CONFIG_VERSION} of the record)"
            ))
        })?;
        let version: serde_json::Value =
            serde_json::from_str(json).map_err(|e| bad(format!("`{RUN_CONFIG_KEY}`: {e}")))?;
        let found = version.get("format_version").and_then(|v| v.as_u64());
        if found != Some(u64::from(RUN_CONFIG_VERSION)) {
            return Err(bad(format!(
                "run configuration version {found:?}; this glissade reads version {RUN_CONFIG_VERSION}"
            )));
        }
        let config: RunConfig =
            serde_json::from_str(json).map_err(|e| bad(format!("`{RUN_CONFIG_KEY}`: {e}")))?;
        Scenario::new(config.scenario.clone())
            .map_err(|e| bad(format!("its scenario is invalid: {e}")))?;
        Ok(config)
    }

    /// The validated scenario of the run.
    pub fn scenario(&self) -> Result<Scenario, StudyError> {
        Ok(Scenario::new(self.scenario.clone())?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> RunConfig {
        let scenario = Scenario::new(ScenarioConfig {
            slope_deg: 12.5,
            seed: 7,
            ..ScenarioConfig::default()
        })
        .expect("scenario");
        let spec = EpisodeSpec::new(Mode::Slide, 0.25);
        RunConfig::new(&scenario, &spec, &ControllerParams::at_speed(0.25), 24.0, 1)
    }

    #[test]
    fn the_record_round_trips_through_bag_metadata() {
        let config = config();
        let bag = Bag {
            metadata: config.to_metadata().expect("metadata"),
            steps: Vec::new(),
        };
        let back = RunConfig::from_bag(&bag, Path::new("run.mcap")).expect("read back");
        assert_eq!(back, config);
        assert_eq!(back.speed_mps, 0.25);
    }

    #[test]
    fn another_version_or_a_missing_record_is_refused() {
        let mut config = config();
        config.format_version = RUN_CONFIG_VERSION + 1;
        let bag = Bag {
            metadata: config.to_metadata().expect("metadata"),
            steps: Vec::new(),
        };
        let err = RunConfig::from_bag(&bag, Path::new("run.mcap")).expect_err("version");
        assert!(err.to_string().contains("version"), "{err}");
        let err = RunConfig::from_bag(&Bag::default(), Path::new("run.mcap")).expect_err("none");
        assert!(err.to_string().contains(RUN_CONFIG_KEY), "{err}");
    }
}

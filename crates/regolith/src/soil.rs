//! Soil parameters of the Soil Contact Model and of the soil-body interface, with their
//! ranges and named presets (figures: `shared/notes/regolith.md`).

pub use glissade_model::SoilPreset;
use serde::{Deserialize, Serialize};

/// The soil: Bekker-Wong pressure-sinkage, Mohr-Coulomb shear strength, Janosi shear
/// modulus, and the elastic stiffness and damping of a node.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilParams {
    /// Cohesive modulus k_c, N/m^(n+1).
    pub k_c: f64,
    /// Frictional modulus k_phi, N/m^(n+2).
    pub k_phi: f64,
    /// Sinkage exponent n.
    pub n: f64,
    /// Cohesion c, Pa.
    pub cohesion: f64,
    /// Internal friction angle phi, degrees.
    pub friction_angle_deg: f64,
    /// Janosi shear modulus K, m.
    pub shear_modulus: f64,
    /// Elastic stiffness K_e of a node's unloading and reloading, Pa/m.
    pub elastic_stiffness: f64,
    /// Normal damping R, Pa s/m.
    pub damping: f64,
}

/// The contact of a body's surface with the soil: what replaces the soil's own cohesion,
/// friction angle and shear modulus in the shear law (the pressure-sinkage law is the
/// soil's).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interface {
    /// Adhesion, Pa.
    pub cohesion: f64,
    /// Interface friction coefficient, tan of the interface friction angle.
    pub friction: f64,
    /// Janosi shear modulus of the interface, m.
    pub shear_modulus: f64,
}

/// A soil parameter out of its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("soil parameter `{field}` = {value} is invalid; allowed: {allowed}")]
pub struct SoilError {
    /// The parameter.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What is accepted.
    pub allowed: &'static str,
}

/// The first of `checks` (field, value, in range, what is allowed) that fails.
fn first_invalid(checks: &[(&'static str, f64, bool, &'static str)]) -> Result<(), SoilError> {
    match checks
        .iter()
        .find(|(_, value, ok, _)| !(value.is_finite() && *ok))
    {
        Some(&(field, value, _, allowed)) => Err(SoilError {
            field,
            value,
            allowed,
        }),
        None => Ok(()),
    }
}

/// The `dem-gravel` soil as `glissade calibrate-soil` fitted it (k_c, k_phi, n, c, phi, K)
/// on its bed settled at the replays' step, before beds were settled at a coarser one
/// (2026-12-25): README, "Calibration against the DEM gravel", for the curves, the
/// command and why the fit on today's bed is not taken.
const DEM_GRAVEL_SOIL: (f64, f64, f64, f64, f64, f64) = (0.0, 5.596e5, 1.2085, 0.0, 31.18, 0.00320);

/// The `dem-gravel` shell interface as `glissade calibrate-soil` fitted it (the steel
/// plate's drag): friction and K.
const DEM_GRAVEL_SHELL: (f64, f64) = (0.6672, 0.01853);

impl Interface {
    /// The belly shell's interface with the soil `preset` when the soil fixes it:
    /// `dem-gravel`'s shell is the DEM's steel on gravel whatever the run's torso friction;
    /// `None` for the other presets, whose shell interface takes the run's mu_s.
    pub fn shell_of(preset: SoilPreset) -> Option<Interface> {
        match preset {
            SoilPreset::DemGravel => Some(Interface {
                cohesion: 0.0,
                friction: DEM_GRAVEL_SHELL.0,
                shear_modulus: DEM_GRAVEL_SHELL.1,
            }),
            SoilPreset::Lunar | SoilPreset::Toyoura | SoilPreset::DrySand => None,
        }
    }
}

impl SoilParams {
    /// The parameters of `preset` (elastic stiffness 2e8 Pa/m and damping 3e4 Pa s/m,
    /// Chrono's for the lunar set, for all three).
    pub fn preset(preset: SoilPreset) -> Self {
        let (k_c, k_phi, n, cohesion, friction_angle_deg, shear_modulus) = match preset {
            SoilPreset::Lunar => (1.4e3, 8.2e5, 1.0, 170.0, 35.0, 0.0178),
            SoilPreset::Toyoura => (1.37e3, 8.14e5, 1.0, 800.0, 37.2, 0.036),
            SoilPreset::DrySand => (0.99e3, 1.528e6, 1.1, 1040.0, 28.0, 0.02),
            SoilPreset::DemGravel => DEM_GRAVEL_SOIL,
        };
        SoilParams {
            k_c,
            k_phi,
            n,
            cohesion,
            friction_angle_deg,
            shear_modulus,
            elastic_stiffness: 2e8,
            damping: 3e4,
        }
    }
}

impl SoilParams {
    /// Checks every field; the error names the first out of range.
    pub fn validate(&self) -> Result<(), SoilError> {
        let checks = [
            (
                "k_c",
                self.k_c,
                self.k_c >= 0.0 && self.k_c <= 1e8,
                "0 to 1e8 N/m^(n+1)",
            ),
            (
                "k_phi",
                self.k_phi,
                self.k_phi > 0.0 && self.k_phi <= 1e10,
                "0 < k_phi <= 1e10 N/m^(n+2)",
            ),
            ("n", self.n, (0.3..=2.0).contains(&self.n), "0.3 to 2"),
            (
                "cohesion",
                self.cohesion,
                (0.0..=1e5).contains(&self.cohesion),
                "0 to 1e5 Pa",
            ),
            (
                "friction_angle_deg",
                self.friction_angle_deg,
                self.friction_angle_deg > 0.0 && self.friction_angle_deg < 60.0,
                "0 < phi < 60 degrees",
            ),
            (
                "shear_modulus",
                self.shear_modulus,
                self.shear_modulus > 0.0 && self.shear_modulus <= 1.0,
                "0 < K <= 1 m",
            ),
            (
                "elastic_stiffness",
                self.elastic_stiffness,
                self.elastic_stiffness > 0.0 && self.elastic_stiffness <= 1e12,
                "0 < K_e <= 1e12 Pa/m",
            ),
            (
                "damping",
                self.damping,
                (0.0..=1e8).contains(&self.damping),
                "0 to 1e8 Pa s/m",
            ),
        ];
        first_invalid(&checks)
    }

    /// The soil's own shear law as an interface (soil on soil).
    pub fn soil_interface(&self) -> Interface {
        Interface {
            cohesion: self.cohesion,
            friction: self.friction_angle_deg.to_radians().tan(),
            shear_modulus: self.shear_modulus,
        }
    }

    /// Bekker-Wong pressure at sinkage `s` under a patch of width `b`: (k_c / b + k_phi) s^n.
    pub fn bekker_pressure(&self, sinkage: f64, width: f64) -> f64 {
        if sinkage <= 0.0 {
            return 0.0;
        }
        (self.k_c / width.max(1e-6) + self.k_phi) * sinkage.powf(self.n)
    }
}

impl Interface {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), SoilError> {
        let checks = [
            (
                "interface.cohesion",
                self.cohesion,
                (0.0..=1e5).contains(&self.cohesion),
                "0 to 1e5 Pa",
            ),
            (
                "interface.friction",
                self.friction,
                (0.0..=2.0).contains(&self.friction),
                "0 to 2",
            ),
            (
                "interface.shear_modulus",
                self.shear_modulus,
                self.shear_modulus > 0.0 && self.shear_modulus <= 1.0,
                "0 < K <= 1 m",
            ),
        ];
        first_invalid(&checks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_bad_fields_are_named() {
        for preset in [
            SoilPreset::Lunar,
            SoilPreset::Toyoura,
            SoilPreset::DrySand,
            SoilPreset::DemGravel,
        ] {
            SoilParams::preset(preset).validate().expect("valid preset");
            if let Some(interface) = Interface::shell_of(preset) {
                interface.validate().expect("valid interface");
            }
        }
        let mut bad = SoilParams::preset(SoilPreset::Lunar);
        bad.friction_angle_deg = 75.0;
        assert_eq!(bad.validate().unwrap_err().field, "friction_angle_deg");
        let interface = Interface {
            cohesion: 0.0,
            friction: -0.1,
            shear_modulus: 0.0178,
        };
        assert_eq!(
            interface.validate().unwrap_err().field,
            "interface.friction"
        );
    }
}

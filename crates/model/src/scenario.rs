//! The physical conditions of one run: ramp, gravity, friction, time step and seed.
//!
//! [`ScenarioConfig`] is plain data (serde, with documented defaults); a [`Scenario`] is made
//! from it by validation, so a `Scenario` that exists is valid.

use serde::{Deserialize, Serialize};

use crate::actuators::ActuatorPreset;
use crate::ground::{SoilPreset, TerrainKind};

/// Lunar surface gravity, m/s^2.
pub const LUNAR_GRAVITY: f64 = 1.625;
/// Ratio of dynamic to static torso friction used when `mu_d` is not given.
pub const DEFAULT_MU_D_RATIO: f64 = 0.85;

/// Plain, unvalidated scenario parameters (what a TOML file or the command line gives).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// Ramp inclination, degrees, in [0, 60).
    pub slope_deg: f64,
    /// Gravity magnitude, m/s^2 (default lunar, 1.625).
    pub gravity_mps2: f64,
    /// Length of the ramp surface along its slope, m (default 6). The robot starts 1 m below
    /// its upper edge.
    pub ramp_length_m: f64,
    /// Foot-ground Coulomb friction coefficient (default 1.0: rubber foot pads on rock; at 35
    /// degrees a standing foot needs at least tan 35 = 0.70).
    pub foot_friction: f64,
    /// Torso (belly shell and trunk) to ground static friction coefficient (default 0.6).
    pub mu_s: f64,
    /// Torso to ground dynamic friction coefficient; `None` means 0.85 mu_s.
    pub mu_d: Option<f64>,
    /// Relative slip speed above which the torso contact counts as sliding, m/s (default 1e-3,
    /// well above the 1e-5 m/s single-precision residual of a resting contact).
    pub slip_threshold_mps: f64,
    /// Physics time step, s (default 0.001, 1 kHz).
    pub time_step_s: f64,
    /// Solver substeps per physics step (default 2). See README for the measured effect.
    pub substeps: usize,
    /// Whether the multibody's mass matrix is built anew at every substep (default false:
    /// built once per physics step and reused by its later substeps, as rapier already reuses
    /// the constraint rows; README, "Physics fidelity"). Without effect at 1 substep.
    pub mass_matrix_every_substep: bool,
    /// Whether the multibody's mass matrices are assembled from composite inertias up the
    /// kinematic tree (default true) rather than link by link over every pair of ancestor
    /// DoFs, the stock engine's way: the same matrices to rounding, 13 % fewer instructions
    /// per physics step (README, "Physics fidelity"; patches/PATCHES.md, item 4). A
    /// configuration written without the field reads `false`, as it ran.
    #[serde(default)]
    pub composite_mass_matrix: bool,
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// Joint actuators (default `identified`: the robot description's armature, damping and
    /// Coulomb friction; `ideal`: all zero).
    pub actuators: ActuatorPreset,
    /// The ground (default `rigid`; `regolith`: deformable soil over the ramp).
    pub terrain: TerrainKind,
    /// The regolith's soil (default `lunar`; used with `terrain = "regolith"`).
    pub soil: SoilPreset,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            slope_deg: 0.0,
            gravity_mps2: LUNAR_GRAVITY,
            ramp_length_m: 6.0,
            foot_friction: 1.0,
            mu_s: 0.6,
            mu_d: None,
            slip_threshold_mps: 1e-3,
            time_step_s: 1e-3,
            substeps: 2,
            mass_matrix_every_substep: false,
            composite_mass_matrix: true,
            seed: 0,
            actuators: ActuatorPreset::Identified,
            terrain: TerrainKind::Rigid,
            soil: SoilPreset::Lunar,
        }
    }
}

/// A scenario field that is out of its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("scenario field `{field}` = {value} is invalid; allowed: {allowed}")]
pub struct ScenarioError {
    /// The offending field.
    pub field: &'static str,
    /// Its value as given.
    pub value: String,
    /// What would be accepted.
    pub allowed: String,
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "ScenarioConfig")]
pub struct Scenario {
    config: ScenarioConfig,
    mu_d: f64,
}

impl From<Scenario> for ScenarioConfig {
    fn from(s: Scenario) -> Self {
        s.config
    }
}

impl<'de> Deserialize<'de> for Scenario {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let config = ScenarioConfig::deserialize(d)?;
        Scenario::new(config).map_err(serde::de::Error::custom)
    }
}

fn check(
    ok: bool,
    field: &'static str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(ScenarioError {
            field,
            value: value.to_string(),
            allowed: allowed.to_string(),
        })
    }
}

impl Scenario {
    /// Validates `config`; the error names the first field that is out of range.
    pub fn new(config: ScenarioConfig) -> Result<Self, ScenarioError> {
        let c = &config;
        check(
            c.slope_deg.is_finite() && (0.0..60.0).contains(&c.slope_deg),
            "slope_deg",
            c.slope_deg,
            "0 <= slope_deg < 60 (degrees)",
        )?;
        check(
            c.gravity_mps2.is_finite() && c.gravity_mps2 >= 0.01 && c.gravity_mps2 <= 30.0,
            "gravity_mps2",
            c.gravity_mps2,
            "0.01 <= gravity_mps2 <= 30 (m/s^2: small moons to beyond Earth's 9.81; lunar 1.625)",
        )?;
        check(
            c.ramp_length_m.is_finite() && (2.0..=1000.0).contains(&c.ramp_length_m),
            "ramp_length_m",
            c.ramp_length_m,
            "2 <= ramp_length_m <= 1000 (m)",
        )?;
        check(
            c.foot_friction.is_finite() && (0.0..=2.0).contains(&c.foot_friction),
            "foot_friction",
            c.foot_friction,
            "0 <= foot_friction <= 2",
        )?;
        check(
            c.mu_s.is_finite() && (0.0..=2.0).contains(&c.mu_s),
            "mu_s",
            c.mu_s,
            "0 <= mu_s <= 2",
        )?;
        let mu_d = c.mu_d.unwrap_or(DEFAULT_MU_D_RATIO * c.mu_s);
        check(
            mu_d.is_finite() && mu_d >= 0.0 && mu_d <= c.mu_s,
            "mu_d",
            mu_d,
            &format!("a finite value with 0 <= mu_d <= mu_s = {}", c.mu_s),
        )?;
        check(
            c.slip_threshold_mps.is_finite()
                && c.slip_threshold_mps > 0.0
                && c.slip_threshold_mps <= 0.1,
            "slip_threshold_mps",
            c.slip_threshold_mps,
            "0 < slip_threshold_mps <= 0.1 (m/s)",
        )?;
        check(
            c.time_step_s.is_finite() && c.time_step_s > 0.0 && c.time_step_s <= 0.01,
            "time_step_s",
            c.time_step_s,
            "0 < time_step_s <= 0.01 (s)",
        )?;
        check(
            (1..=16).contains(&c.substeps),
            "substeps",
            c.substeps,
            "an integer from 1 to 16",
        )?;
        Ok(Self { config, mu_d })
    }

    /// The parameters as given.
    pub fn config(&self) -> &ScenarioConfig {
        &self.config
    }
    /// Ramp inclination, rad.
    pub fn slope_rad(&self) -> f64 {
        self.config.slope_deg.to_radians()
    }
    /// Gravity magnitude, m/s^2.
    pub fn gravity(&self) -> f64 {
        self.config.gravity_mps2
    }
    /// Torso static friction coefficient.
    pub fn mu_s(&self) -> f64 {
        self.config.mu_s
    }
    /// Torso dynamic friction coefficient (resolved default).
    pub fn mu_d(&self) -> f64 {
        self.mu_d
    }
    /// Physics time step, s.
    pub fn time_step(&self) -> f64 {
        self.config.time_step_s
    }

    /// The joint actuator preset.
    pub fn actuators(&self) -> ActuatorPreset {
        self.config.actuators
    }

    /// The ground.
    pub fn terrain(&self) -> TerrainKind {
        self.config.terrain
    }

    /// The regolith's soil.
    pub fn soil(&self) -> SoilPreset {
        self.config.soil
    }

    /// The run's seed.
    pub fn seed(&self) -> u64 {
        self.config.seed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(f: impl FnOnce(&mut ScenarioConfig)) -> Result<Scenario, ScenarioError> {
        let mut c = ScenarioConfig::default();
        f(&mut c);
        Scenario::new(c)
    }

    #[test]
    fn default_scenario_is_valid_and_lunar() {
        let s = with(|_| {}).expect("default is valid");
        assert_eq!(s.gravity(), 1.625);
        assert!((s.mu_d() - 0.51).abs() < 1e-12);
    }

    #[test]
    fn each_invalid_field_is_named() {
        type Change = Box<dyn FnOnce(&mut ScenarioConfig)>;
        let cases: Vec<(&str, Change)> = vec![
            ("slope_deg", Box::new(|c| c.slope_deg = 60.0)),
            ("slope_deg", Box::new(|c| c.slope_deg = -1.0)),
            ("slope_deg", Box::new(|c| c.slope_deg = f64::NAN)),
            ("gravity_mps2", Box::new(|c| c.gravity_mps2 = 0.0)),
            ("time_step_s", Box::new(|c| c.time_step_s = -1e-3)),
            ("foot_friction", Box::new(|c| c.foot_friction = -0.1)),
            ("mu_s", Box::new(|c| c.mu_s = f64::NAN)),
            ("mu_d", Box::new(|c| c.mu_d = Some(0.9))),
            (
                "ramp_length_m",
                Box::new(|c| c.ramp_length_m = f64::INFINITY),
            ),
            ("substeps", Box::new(|c| c.substeps = 0)),
        ];
        for (field, change) in cases {
            let err = with(change).expect_err(field);
            assert_eq!(err.field, field);
            assert!(err.to_string().contains(field), "{err}");
        }
    }

    #[test]
    fn unknown_keys_and_bad_values_fail_deserialization() {
        let unknown: Result<Scenario, _> = toml::from_str("slope = 3.0");
        assert!(unknown.is_err());
        let bad: Result<Scenario, _> = toml::from_str("slope_deg = 75.0");
        let msg = bad.expect_err("75 degrees is rejected").to_string();
        assert!(msg.contains("slope_deg"), "{msg}");
    }
}

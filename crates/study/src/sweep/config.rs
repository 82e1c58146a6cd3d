//! The sweep's configuration: plain data read from TOML (the embedded default is
//! `configs/sweep.toml`), validated before any run starts.

use glissade_model::{
    ActuatorPreset, Mode, RunSetup, Scenario, ScenarioConfig, SoilPreset, TerrainKind, WalkPreset,
};
use serde::{Deserialize, Serialize};

use super::config_checks::invalid;
use crate::granular_run::GranularOptions;
use crate::sweep::traverse_block::TraverseBlock;

const DEFAULT: &str = include_str!("../../../../configs/sweep.toml");

/// The walking block of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkGrid {
    /// Slopes, degrees.
    pub slopes_deg: Vec<f64>,
    /// Commanded speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// rapier solver substeps per physics step (configurations written before the key
    /// existed ran with 2).
    #[serde(default = "substeps_before_the_key")]
    pub substeps: usize,
    /// Physics time step, s (configurations written before the key existed ran with 1 ms).
    #[serde(default = "time_step_before_the_key")]
    pub time_step_s: f64,
    /// Whether the mass matrix is built anew at every substep rather than once per step
    /// (configurations written before the key existed ran with `true`).
    #[serde(default = "mass_matrix_every_substep_before_the_key")]
    pub mass_matrix_every_substep: bool,
}

/// The sliding block of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlideGrid {
    /// Slopes, degrees.
    pub slopes_deg: Vec<f64>,
    /// Torso static friction coefficients.
    pub mu_s: Vec<f64>,
    /// Commanded speed of the sliding gait, m/s.
    pub speed_mps: f64,
    /// rapier solver substeps per physics step (configurations written before the key
    /// existed ran with 2).
    #[serde(default = "substeps_before_the_key")]
    pub substeps: usize,
    /// Physics time step, s (configurations written before the key existed ran with 1 ms).
    #[serde(default = "time_step_before_the_key")]
    pub time_step_s: f64,
    /// Whether the mass matrix is built anew at every substep rather than once per step
    /// (configurations written before the key existed ran with `true`).
    #[serde(default = "mass_matrix_every_substep_before_the_key")]
    pub mass_matrix_every_substep: bool,
}

/// Which (speed, mu_s) pairs are compared.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    /// Walking speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// Sliding mu_s values.
    pub mu_s: Vec<f64>,
    /// Bootstrap replicates.
    pub bootstrap_replicates: usize,
}

/// The granular block (SPEC section 8): rigid sliding runs replayed on a gravel bed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GranularBlock {
    /// Whether the sweep runs it (`glissade sweep --no-granular` also skips it).
    pub enabled: bool,
    /// Slopes, degrees.
    pub slopes_deg: Vec<f64>,
    /// Torso static friction of the replayed rigid runs.
    pub mu_s: Vec<f64>,
    /// Repetitions per condition (seeds seed .. seed + repetitions - 1, the rigid runs'
    /// own seeds).
    pub repetitions: usize,
    /// Bed and particle parameters.
    pub bed: GranularOptions,
}

impl Default for GranularBlock {
    /// SPEC section 8's block, disabled.
    fn default() -> Self {
        Self {
            enabled: false,
            slopes_deg: vec![5.0, 20.0],
            mu_s: vec![0.6],
            repetitions: 10,
            bed: GranularOptions::default(),
        }
    }
}

/// The regolith block: the main walker and the sliding gait over the whole walking and
/// sliding grids again, closed loop on deformable regolith of one soil.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegolithBlock {
    /// Whether the sweep runs it (`glissade sweep --no-regolith` also skips it).
    pub enabled: bool,
    /// The soil (default `lunar`, the Apollo-derived set).
    #[serde(default)]
    pub soil: SoilPreset,
    /// Repetitions per condition (seeds seed .. seed + repetitions - 1, the rigid runs'
    /// own seeds).
    pub repetitions: usize,
    /// Physics time step of every run on regolith, walking and sliding, s (the grids' own
    /// steps are the rigid ramp's; configurations written before the key existed ran with
    /// 1 ms).
    #[serde(default = "time_step_before_the_key")]
    pub time_step_s: f64,
}

impl Default for RegolithBlock {
    /// The block of a configuration written before it existed: disabled.
    fn default() -> Self {
        Self {
            enabled: false,
            soil: SoilPreset::Lunar,
            repetitions: 10,
            time_step_s: time_step_before_the_key(),
        }
    }
}

/// The whole sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Seed of repetition 0.
    pub seed: u64,
    /// Repetitions per condition.
    pub repetitions: usize,
    /// Distance per run, m.
    pub distance_m: f64,
    /// Gravity, m/s^2.
    pub gravity_mps2: f64,
    /// Joint actuators of every run (default `identified`; configurations written before the
    /// actuators existed had ideal joints and read as `ideal`).
    #[serde(default = "ideal_actuators")]
    pub actuators: ActuatorPreset,
    /// The walker preset of the walking grid (default `reference`).
    #[serde(default)]
    pub walker: WalkPreset,
    /// Whether every run's mass matrices are assembled from composite inertias up the tree
    /// (`ScenarioConfig::composite_mass_matrix`; configurations written before the key
    /// existed ran with the engine's link-by-link sums and read `false`).
    #[serde(default)]
    pub composite_mass_matrix: bool,
    /// Walking grid.
    pub walk: WalkGrid,
    /// Sliding grid.
    pub slide: SlideGrid,
    /// Comparison pairs.
    pub comparison: Comparison,
    /// Granular replays (absent in configurations written before the block existed:
    /// then disabled).
    #[serde(default)]
    pub granular: GranularBlock,
    /// Optional side-by-side comparison of walker presets and actuators (absent: disabled).
    #[serde(default)]
    pub presets: PresetComparison,
    /// The traverse of the crater wall by every policy (absent: disabled).
    #[serde(default)]
    pub traverse: TraverseBlock,
    /// The grid again on deformable regolith (absent: disabled).
    #[serde(default)]
    pub regolith: RegolithBlock,
}

/// Walking with other walker presets and actuators, beside the main grid: every walker in
/// `walkers` on every actuator preset in `actuators` walks the whole walking grid, and the
/// sliding grid is run on every actuator preset too, so that each combination has its own
/// transition angles.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PresetComparison {
    /// Whether the sweep runs it.
    pub enabled: bool,
    /// Walker presets to compare.
    pub walkers: Vec<WalkPreset>,
    /// Actuator presets to compare.
    pub actuators: Vec<ActuatorPreset>,
}

impl SweepConfig {
    /// The walking setups of the sweep: the main one first, then the comparison's others on
    /// the rigid ramp, then the main one on regolith.
    pub fn walk_setups(&self) -> Vec<RunSetup> {
        let main = RunSetup {
            walker: Some(self.walker),
            actuators: self.actuators,
            ..RunSetup::default()
        };
        let mut setups = vec![main];
        if self.presets.enabled {
            for &actuators in &self.presets.actuators {
                for &walker in &self.presets.walkers {
                    let setup = RunSetup {
                        walker: Some(walker),
                        actuators,
                        ..RunSetup::default()
                    };
                    if !setups.contains(&setup) {
                        setups.push(setup);
                    }
                }
            }
        }
        if let Some(regolith) = self.regolith_setup() {
            setups.push(regolith);
        }
        setups
    }

    /// The main walking setup on the regolith block's soil, when the block is enabled.
    pub fn regolith_setup(&self) -> Option<RunSetup> {
        self.regolith.enabled.then_some(RunSetup {
            walker: Some(self.walker),
            actuators: self.actuators,
            terrain: TerrainKind::Regolith,
            soil: Some(self.regolith.soil),
        })
    }

    /// The sliding setups of the sweep (one per actuator preset and ground), the main one
    /// first.
    pub fn slide_setups(&self) -> Vec<RunSetup> {
        let mut setups: Vec<RunSetup> = Vec::new();
        for walk in self.walk_setups() {
            let slide = walk.without_walker();
            if !setups.contains(&slide) {
                setups.push(slide);
            }
        }
        setups
    }

    /// The physics time step of a run of `mode` on `terrain`, s: the grid's on the rigid
    /// ramp, the regolith block's on regolith.
    pub fn time_step_s(&self, mode: Mode, terrain: TerrainKind) -> f64 {
        match (terrain, mode) {
            (TerrainKind::Regolith, _) => self.regolith.time_step_s,
            (TerrainKind::Rigid, Mode::Walk) => self.walk.time_step_s,
            (TerrainKind::Rigid, Mode::Slide | Mode::SlideGranular) => self.slide.time_step_s,
        }
    }

    /// Repetitions of every condition of `setup` (the regolith block has its own).
    pub fn repetitions_of(&self, setup: &RunSetup) -> usize {
        match setup.terrain {
            TerrainKind::Rigid => self.repetitions,
            TerrainKind::Regolith => self.regolith.repetitions,
        }
    }
}

/// What a configuration without a `substeps` key ran with.
fn substeps_before_the_key() -> usize {
    2
}

/// What a configuration without a `time_step_s` key ran with, s.
fn time_step_before_the_key() -> f64 {
    1e-3
}

/// What a configuration without a `mass_matrix_every_substep` key ran with.
fn mass_matrix_every_substep_before_the_key() -> bool {
    true
}

/// What a configuration without an `actuators` key ran with.
fn ideal_actuators() -> ActuatorPreset {
    ActuatorPreset::Ideal
}

/// A configuration that cannot run.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// Not TOML, an unknown key, a missing key or a wrong type.
    #[error("sweep configuration: {0}")]
    Parse(String),
    /// The configuration could not be written as TOML.
    #[error("sweep configuration cannot be written as TOML: {0}")]
    Serialise(String),
    /// A value out of range.
    #[error("sweep configuration key `{key}` = {value} is invalid; allowed: {allowed}")]
    Invalid {
        /// Dotted key.
        key: &'static str,
        /// Its value.
        value: String,
        /// What is accepted.
        allowed: String,
    },
}

impl SweepConfig {
    /// The embedded default protocol.
    pub fn default_protocol() -> Self {
        // The embedded file is part of the binary and checked by this module's tests.
        Self::from_toml(DEFAULT).expect("the embedded configs/sweep.toml is valid")
    }

    /// The text of the embedded default.
    pub fn default_text() -> &'static str {
        DEFAULT
    }

    /// A small smoke grid: two slopes, one speed, two friction values, two repetitions,
    /// 0.5 m per run; without the granular and regolith blocks.
    pub fn quick() -> Self {
        let mut c = Self::default_protocol();
        c.repetitions = 2;
        c.distance_m = 0.5;
        c.walk.slopes_deg = vec![0.0, 30.0];
        c.walk.speeds_mps = vec![0.2];
        c.slide.slopes_deg = vec![0.0, 30.0];
        c.slide.mu_s = vec![0.4, 0.8];
        c.comparison.speeds_mps = vec![0.2];
        c.comparison.mu_s = vec![0.4, 0.8];
        c.comparison.bootstrap_replicates = 200;
        c.granular.enabled = false;
        c.regolith.enabled = false;
        c.regolith.repetitions = c.repetitions;
        c
    }

    /// Parses and validates TOML text.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every value; the error names the first offending key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.repetitions == 0 || self.repetitions > 1000 {
            return invalid("repetitions", self.repetitions.to_string(), "1 to 1000");
        }
        if !(self.distance_m.is_finite() && self.distance_m > 0.0 && self.distance_m <= 20.0) {
            return invalid("distance_m", self.distance_m.to_string(), "0 < d <= 20 m");
        }
        // The scenario owns the physical ranges: gravity and each grid's substeps and time
        // step are checked there, once; an error of either names the grid's key.
        for (grid, substeps, time_step_s) in [
            ("walk", self.walk.substeps, self.walk.time_step_s),
            ("slide", self.slide.substeps, self.slide.time_step_s),
            ("regolith", 1, self.regolith.time_step_s),
        ] {
            let scenario = ScenarioConfig {
                gravity_mps2: self.gravity_mps2,
                substeps,
                time_step_s,
                ..ScenarioConfig::default()
            };
            match Scenario::new(scenario) {
                Err(e) if e.field == "substeps" || e.field == "time_step_s" => {
                    let key = match (grid, e.field) {
                        ("walk", "substeps") => "walk.substeps",
                        ("walk", _) => "walk.time_step_s",
                        ("slide", "substeps") => "slide.substeps",
                        ("slide", _) => "slide.time_step_s",
                        _ => "regolith.time_step_s",
                    };
                    return Err(ConfigError::Invalid {
                        key,
                        value: e.value,
                        allowed: e.allowed,
                    });
                }
                Err(e) => return Err(ConfigError::Parse(e.to_string())),
                Ok(_) => {}
            }
        }
        self.walk.validate()?;
        self.slide.validate()?;
        self.comparison.validate(&self.walk, &self.slide)?;
        if self.granular.enabled {
            self.granular.validate(self.gravity_mps2)?;
        }
        if self.traverse.enabled {
            self.traverse.validate()?;
        }
        if self.regolith.enabled
            && (self.regolith.repetitions == 0 || self.regolith.repetitions > 1000)
        {
            return invalid(
                "regolith.repetitions",
                self.regolith.repetitions.to_string(),
                "1 to 1000",
            );
        }
        if self.presets.enabled
            && (self.presets.walkers.is_empty() || self.presets.actuators.is_empty())
        {
            return invalid(
                "presets",
                format!("{:?} x {:?}", self.presets.walkers, self.presets.actuators),
                "non-empty lists `walkers` (reference, efficient) and `actuators` (identified, ideal)",
            );
        }
        Ok(())
    }

    /// The configuration as TOML (saved next to the results); an error, never an empty
    /// text, if it cannot be written.
    pub fn to_toml(&self) -> Result<String, ConfigError> {
        toml::to_string(self).map_err(|e| ConfigError::Serialise(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_protocol_is_the_spec_grid() {
        let c = SweepConfig::default_protocol();
        assert_eq!(
            c.walk.slopes_deg.len() * c.walk.speeds_mps.len() * c.repetitions,
            240
        );
        assert_eq!(
            c.slide.slopes_deg.len() * c.slide.mu_s.len() * c.repetitions,
            400
        );
        let g = &c.granular;
        assert!(g.enabled);
        // The regolith block walks and slides the same grid on lunar soil.
        assert!(c.regolith.enabled && c.regolith.soil == SoilPreset::Lunar);
        let rigid_runs = (240 + 400) / c.repetitions;
        assert_eq!(
            super::super::plan::plan(&c).len(),
            rigid_runs * (c.repetitions + c.regolith.repetitions) + 20
        );
        assert_eq!(g.slopes_deg.len() * g.mu_s.len() * g.repetitions, 20);
        assert_eq!(
            SweepConfig::from_toml(&c.to_toml().expect("toml")).expect("round trip"),
            c
        );
        // The default builds the mass matrix once per step; a configuration written before
        // the key existed ran, and reads, with the engine's every-substep matrix.
        assert!(!c.slide.mass_matrix_every_substep && !c.walk.mass_matrix_every_substep);
        // Likewise the bed's wings and the composite mass matrices: on by default, off in a
        // configuration without the key.
        assert!(c.granular.bed.bed_wings && c.composite_mass_matrix);
        assert_eq!(c.granular.bed.bed_tile_length, Some(3.0));
        let before_the_keys: String = SweepConfig::default_text()
            .lines()
            .filter(|line| {
                !line.starts_with("mass_matrix_every_substep")
                    && !line.starts_with("bed_wings")
                    && !line.starts_with("bed_tile_length")
                    && !line.starts_with("composite_mass_matrix")
                    && !line.starts_with("time_step_s")
                    && !line.starts_with("time_step_fraction")
            })
            .map(|line| format!("{line}\n"))
            .collect();
        let old = SweepConfig::from_toml(&before_the_keys).expect("config without the keys");
        assert!(old.slide.mass_matrix_every_substep && old.walk.mass_matrix_every_substep);
        assert!(!old.granular.bed.bed_wings && !old.composite_mass_matrix);
        assert_eq!(old.granular.bed.bed_tile_length, None);
        assert_eq!(
            (
                old.walk.time_step_s,
                old.slide.time_step_s,
                old.regolith.time_step_s
            ),
            (1e-3, 1e-3, 1e-3)
        );
        assert_eq!(old.granular.bed.time_step_fraction, 0.25);
        // A configuration written before the granular block existed still reads, without it.
        let old = c.to_toml().expect("toml");
        let old = &old[..old.find("[granular]").expect("granular table")];
        assert!(
            !SweepConfig::from_toml(old)
                .expect("old config")
                .granular
                .enabled
        );
    }

    /// The embedded configuration's physics steps are the modes' own defaults (what `run`
    /// uses), so a single run and the sweep's run of the same condition agree.
    #[test]
    fn the_grids_time_steps_are_the_modes_defaults() {
        let c = SweepConfig::default_protocol();
        for mode in [Mode::Walk, Mode::Slide] {
            for terrain in [TerrainKind::Rigid, TerrainKind::Regolith] {
                assert_eq!(
                    c.time_step_s(mode, terrain),
                    mode.default_time_step_s(terrain),
                    "{mode:?} on {terrain:?}"
                );
            }
        }
    }

    #[test]
    fn bad_configurations_name_the_key() {
        let unknown = format!("{}\nrepetitons = 3\n", SweepConfig::default_text());
        let err = SweepConfig::from_toml(&unknown).expect_err("unknown key");
        assert!(err.to_string().contains("repetitons"), "{err}");
        let empty =
            SweepConfig::default_text().replace("mu_s = [0.4, 0.5, 0.6, 0.7, 0.8]", "mu_s = []");
        let err = SweepConfig::from_toml(&empty).expect_err("empty grid");
        assert!(err.to_string().contains("slide.mu_s"), "{err}");
        let coarse = SweepConfig::default_text()
            .replace("particle_diameter = 0.02", "particle_diameter = 0.5");
        let err = SweepConfig::from_toml(&coarse).expect_err("granular bed");
        assert!(err.to_string().contains("particle_diameter"), "{err}");
        for short in ["0.5", "nan"] {
            let tiles = SweepConfig::default_text().replace(
                "bed_tile_length = 3.0",
                &format!("bed_tile_length = {short}"),
            );
            let err = SweepConfig::from_toml(&tiles).expect_err("tiles too short");
            assert!(
                err.to_string().contains("tile_length") && err.to_string().contains("2.4 m"),
                "{err}"
            );
        }
        let no_reps = SweepConfig::default_text().replace(
            "soil = \"lunar\"\nrepetitions = 10",
            "soil = \"lunar\"\nrepetitions = 0",
        );
        let err = SweepConfig::from_toml(&no_reps).expect_err("no regolith repetitions");
        assert!(err.to_string().contains("regolith.repetitions"), "{err}");
        let steep = SweepConfig::default_text().replacen("30.0, 35.0]", "30.0, 65.0]", 1);
        let err = SweepConfig::from_toml(&steep).expect_err("out of range");
        assert!(err.to_string().contains("walk.slopes_deg"), "{err}");
        for (grid, at) in [
            ("walk", "[walk]"),
            ("slide", "[slide]"),
            ("regolith", "[regolith]"),
        ] {
            let text = SweepConfig::default_text();
            let start = text.find(at).expect("grid table");
            let long = format!(
                "{}{}",
                &text[..start],
                text[start..].replacen("time_step_s = ", "time_step_s = 0.05 # ", 1)
            );
            let err = SweepConfig::from_toml(&long).expect_err("time step");
            let message = err.to_string();
            assert!(
                message.contains(&format!("{grid}.time_step_s"))
                    && message.contains("0.05")
                    && message.contains("<= 0.01"),
                "{message}"
            );
        }
        let coarse_dem = SweepConfig::default_text()
            .replace("time_step_fraction = ", "time_step_fraction = 0.5 # ");
        let err = SweepConfig::from_toml(&coarse_dem).expect_err("DEM step");
        assert!(err.to_string().contains("time_step_fraction"), "{err}");
        let no_substeps = SweepConfig::default_text().replacen("substeps = 2", "substeps = 0", 1);
        let err = SweepConfig::from_toml(&no_substeps).expect_err("substeps");
        assert!(
            err.to_string().contains("slide.substeps") && err.to_string().contains("1 to 16"),
            "{err}"
        );
    }
}

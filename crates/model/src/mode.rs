//! The locomotion mode of a run, the walker preset and the run's setup: closed sets used by
//! every table, figure and record.

use serde::{Deserialize, Serialize};

use crate::actuators::ActuatorPreset;
use crate::ground::{SoilPreset, TerrainKind};

/// Locomotion mode of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Lying on the belly shell, front legs pushing.
    Slide,
    /// Trotting under the convex MPC.
    Walk,
    /// A rigid-ramp sliding run's joint trajectory replayed on a granular bed
    /// (`glissade replay --granular`; not a mode a controller runs).
    SlideGranular,
}

impl Mode {
    /// rapier solver substeps per 1 ms step that keep the mode's CoT within 1 % of the finer
    /// setting (README, "Physics fidelity", measured on both grids): walking 1 (0.3 % from 2
    /// substeps), sliding 2 (1 substep biases the sliding CoT by +3 %; 2 is within 0.2 % of
    /// 4 on the grid's mean).
    pub fn default_substeps(self) -> usize {
        match self {
            Mode::Walk => 1,
            Mode::Slide | Mode::SlideGranular => 2,
        }
    }

    /// Physics time step, s, that keeps the mode's CoT on `terrain` within 1 % of a 1 ms
    /// step (README, "Physics fidelity", measured on the walking grid): walking on the rigid
    /// ramp 2 ms (+0.5 % on the grid's mean, at most +0.9 %), the reference walker's
    /// whole-body rate; everything else 1 ms (on regolith a 2 ms walk moved by up to 15 %:
    /// the soil's sinkage is integrated at the step).
    pub fn default_time_step_s(self, terrain: TerrainKind) -> f64 {
        match (self, terrain) {
            (Mode::Walk, TerrainKind::Rigid) => 2e-3,
            _ => 1e-3,
        }
    }

    /// The mode's name in tables and logs.
    pub fn label(self) -> &'static str {
        match self {
            Mode::Slide => "slide",
            Mode::Walk => "walk",
            Mode::SlideGranular => "slide-granular",
        }
    }
}

impl std::fmt::Display for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// The walker presets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WalkPreset {
    /// The study's own torque layer and rates (Quadruped-PyMPC): Cartesian swing impedance
    /// with feedback linearisation, damping compensation, MPC 12 x 0.02 s at 100 Hz,
    /// torques clipped to 0.9 of the effort limit. The protocol's default.
    #[default]
    Reference,
    /// glissade's lighter walker: joint-PD swing, MPC 10 x 0.05 s at 50 Hz, no damping
    /// compensation.
    Efficient,
}

impl WalkPreset {
    /// Both presets.
    pub const ALL: [WalkPreset; 2] = [WalkPreset::Reference, WalkPreset::Efficient];

    /// The preset's name in tables and on the command line.
    pub fn label(self) -> &'static str {
        match self {
            WalkPreset::Reference => "reference",
            WalkPreset::Efficient => "efficient",
        }
    }
}

impl std::fmt::Display for WalkPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// How a run was set up besides its physical conditions: the walker preset (walking runs
/// only), the joint actuators and the ground (the rigid ramp, or regolith of a soil).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct RunSetup {
    /// The walker preset; `None` for runs without a walker (sliding, replays).
    #[serde(default)]
    pub walker: Option<WalkPreset>,
    /// The joint actuators (records written before the field existed ran ideal joints).
    #[serde(default = "ideal")]
    pub actuators: ActuatorPreset,
    /// The ground (records written before regolith existed were on the rigid ramp).
    #[serde(default)]
    pub terrain: TerrainKind,
    /// The regolith's soil; `None` on the rigid ramp.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soil: Option<SoilPreset>,
}

fn ideal() -> ActuatorPreset {
    ActuatorPreset::Ideal
}

impl RunSetup {
    /// The setup's name in tables: `reference / identified`, or `identified` without a
    /// walker; on regolith followed by the soil, `reference / identified / lunar regolith`.
    pub fn label(&self) -> String {
        let mut label = match self.walker {
            Some(w) => format!("{} / {}", w.label(), self.actuators.label()),
            None => self.actuators.label().to_string(),
        };
        if self.terrain != TerrainKind::Rigid {
            label += &match self.soil {
                Some(soil) => format!(" / {} {}", soil.label(), self.terrain.label()),
                None => format!(" / {}", self.terrain.label()),
            };
        }
        label
    }

    /// The same setup without the walker: the sliding runs compared with a walking setup.
    pub fn without_walker(&self) -> Self {
        Self {
            walker: None,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_match_the_serde_names() {
        for mode in [Mode::Slide, Mode::Walk, Mode::SlideGranular] {
            assert_eq!(serde_name(mode), mode.label());
        }
    }

    /// The serde name of `mode`, read through the TOML serializer (a dev-dependency).
    fn serde_name(mode: Mode) -> String {
        #[derive(Serialize)]
        struct Wrap {
            mode: Mode,
        }
        let text = toml::to_string(&Wrap { mode }).expect("toml");
        text.trim()
            .trim_start_matches("mode = ")
            .trim_matches('"')
            .to_string()
    }
}

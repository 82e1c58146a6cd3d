//! What a run's ground is made of: the rigid ramp, or deformable regolith of a named soil.

use serde::{Deserialize, Serialize};

/// The ground under the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TerrainKind {
    /// The rigid ramp (one rapier cuboid with the torso friction hook).
    #[default]
    Rigid,
    /// Deformable regolith over the ramp (the Soil Contact Model on a height map).
    Regolith,
}

/// The named soils of the regolith.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SoilPreset {
    /// Apollo-derived lunar soil (Wong; Lunar Sourcebook), as in Chrono's Viper demo; already
    /// at lunar conditions.
    #[default]
    Lunar,
    /// Toyoura sand (Ishigami 2007).
    Toyoura,
    /// Dry sand, LLL (Wong).
    DrySand,
    /// glissade's own DEM gravel (the sweep's granular bed: 2 cm particles, 29 MPa), fitted
    /// by `glissade calibrate-soil`'s virtual bevameter; with its own shell interface (the
    /// DEM's shell is steel on gravel, whatever the run's torso friction).
    DemGravel,
}

impl TerrainKind {
    /// The name in records and on the command line.
    pub fn label(&self) -> &'static str {
        match self {
            TerrainKind::Rigid => "rigid",
            TerrainKind::Regolith => "regolith",
        }
    }
}

impl SoilPreset {
    /// The name in records, configurations and on the command line.
    pub fn label(&self) -> &'static str {
        match self {
            SoilPreset::Lunar => "lunar",
            SoilPreset::Toyoura => "toyoura",
            SoilPreset::DrySand => "dry-sand",
            SoilPreset::DemGravel => "dem-gravel",
        }
    }
}

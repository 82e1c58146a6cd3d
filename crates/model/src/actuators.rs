//! The actuator of each joint: the geared rotor's reflected inertia (armature), the
//! gearbox's viscous damping and its Coulomb (static) friction, as identified on the real
//! Aliengo (`shared/notes/actuators.md`), and the presets a scenario chooses between.
//!
//! In the robot description they live in each actuated joint's
//! `<dynamics damping="N m s/rad" friction="N m" armature="kg m^2"/>`: `damping` and
//! `friction` are URDF's own attributes; `armature` is glissade's extra attribute on the same
//! element (MuJoCo's name for the reflected rotor inertia; URDF has none).

use serde::{Deserialize, Serialize};

/// The figures of one joint's actuator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointDynamics {
    /// Reflected rotor inertia, kg m^2 (added to the joint's diagonal of the mass matrix).
    pub armature: f64,
    /// Viscous damping, N m s/rad (a torque -b qdot).
    pub damping: f64,
    /// Coulomb (static) friction, N m: the joint holds until the net torque exceeds it, and
    /// slips against it.
    pub friction: f64,
}

impl JointDynamics {
    /// Every figure zero: an ideal joint.
    pub const IDEAL: JointDynamics = JointDynamics {
        armature: 0.0,
        damping: 0.0,
        friction: 0.0,
    };
}

/// Which actuator figures a run uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActuatorPreset {
    /// The figures of the robot description (for the shipped Aliengo, those identified on
    /// the real robot). The default.
    #[default]
    Identified,
    /// Every joint ideal: no rotor inertia, no damping, no friction (for comparison).
    Ideal,
}

impl ActuatorPreset {
    /// Both presets.
    pub const ALL: [ActuatorPreset; 2] = [ActuatorPreset::Identified, ActuatorPreset::Ideal];

    /// The preset's name in tables and on the command line.
    pub fn label(self) -> &'static str {
        match self {
            ActuatorPreset::Identified => "identified",
            ActuatorPreset::Ideal => "ideal",
        }
    }

    /// The preset named `label`.
    pub fn from_label(label: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.label() == label)
    }
}

impl std::fmt::Display for ActuatorPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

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

/// Below this joint speed a joint with Coulomb friction counts as sticking, rad/s.
pub const STICKING_SPEED: f64 = 1e-3;

impl JointDynamics {
    /// The direction its Coulomb friction opposes at `qdot`: the sign of `qdot` while the
    /// joint slips, 0 while it sticks (|qdot| <= [`STICKING_SPEED`]).
    pub fn slip_sign(qdot: f64) -> f64 {
        if qdot.abs() > STICKING_SPEED {
            qdot.signum()
        } else {
            0.0
        }
    }

    /// The torque the motor spends on its own actuator at `qdot` and `qddot`: the rotor's
    /// inertia, the damping and the slipping friction, `I_a qddot + b qdot + F_s sign(qdot)`.
    pub fn motor_share(&self, qdot: f64, qddot: f64) -> f64 {
        self.armature * qddot + self.damping * qdot + self.friction * Self::slip_sign(qdot)
    }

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
    /// The preset's name in tables and on the command line.
    pub fn label(self) -> &'static str {
        match self {
            ActuatorPreset::Identified => "identified",
            ActuatorPreset::Ideal => "ideal",
        }
    }
}

impl std::fmt::Display for ActuatorPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

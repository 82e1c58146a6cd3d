//! What the robot senses each step, and what a controller sends back.
//!
//! These types carry no physics-engine data: a controller that reads an [`Observation`] and
//! returns [`JointTorques`] could drive the real robot.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::leg::NUM_JOINTS;

/// Joint torques in the canonical joint order (see [`crate::leg`]), N m.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTorques(pub [f64; NUM_JOINTS]);

/// Proprioception of the 12 joints, canonical order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Joint angles, rad (written after each physics step).
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qdot: [f64; NUM_JOINTS],
    /// Torque the motor applied during the step that just ended, after the effort limit,
    /// N m (what the CoT counts).
    pub tau: [f64; NUM_JOINTS],
    /// Torque of the joint's Coulomb friction on it during the step, N m: `-F_s sign(qdot)`
    /// while it slips; while it sticks (|qdot| < 1e-3 rad/s) the engine does not
    /// report the holding torque, and this is the estimate `-clamp(tau, -F_s, F_s)` (it does
    /// no work either way).
    pub tau_friction: [f64; NUM_JOINTS],
    /// Torque of the joint's viscous damping on it, `-b qdot`, N m.
    pub tau_damping: [f64; NUM_JOINTS],
}

/// An inertial measurement unit at the trunk origin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    /// Orientation of the trunk in the world frame.
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity in the trunk frame, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Specific force (acceleration minus gravity) in the trunk frame, m/s^2; at rest it reads
    /// +g along the trunk's up direction.
    pub linear_acceleration: Vector3<f64>,
}

/// A body part touching the ground.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// True while the part has a contact with a non-zero normal force.
    pub in_contact: bool,
    /// Force of the ground on the part, world frame, N (mean over the last step).
    pub force: Vector3<f64>,
}

/// Ground-truth pose and twist of the trunk (odometry).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaseState {
    /// Trunk origin in the world frame, m.
    pub position: Vector3<f64>,
    /// Trunk orientation in the world frame.
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the trunk origin in the world frame, m/s.
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity in the world frame, rad/s.
    pub angular_velocity: Vector3<f64>,
}

/// Everything the robot senses at one instant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Simulation time, s.
    pub time: f64,
    /// Joint angles, velocities and applied torques.
    pub joints: JointState,
    /// IMU reading.
    pub imu: Imu,
    /// Foot contacts, order LF, RF, LH, RH.
    pub feet: [Contact; 4],
    /// Belly shell and trunk contact with the ground.
    pub belly: Contact,
    /// Ground-truth odometry.
    pub base: BaseState,
}

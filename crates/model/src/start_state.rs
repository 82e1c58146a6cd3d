//! Where and how a run begins: the robot's pose relative to the ramp and its joint angles.

use nalgebra::{UnitQuaternion, Vector3};

use crate::leg::NUM_JOINTS;

/// Initial state of the robot, expressed in the ramp frame (x downhill, z normal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartState {
    /// Trunk origin in the ramp frame, m.
    pub base_position: Vector3<f64>,
    /// Trunk orientation relative to the ramp frame.
    pub base_orientation: UnitQuaternion<f64>,
    /// Joint angles, canonical order, rad; clamped into the joint limits before the first step.
    pub joint_positions: [f64; NUM_JOINTS],
    /// Initial velocity of the robot's centre of mass in the ramp frame, m/s.
    pub base_velocity: Vector3<f64>,
}

impl StartState {
    /// Trunk parallel to the ramp at `height` above the surface, `x` along the slope.
    pub fn on_ramp(x: f64, height: f64, joint_positions: [f64; NUM_JOINTS]) -> Self {
        Self {
            base_position: Vector3::new(x, 0.0, height),
            base_orientation: UnitQuaternion::identity(),
            joint_positions,
            base_velocity: Vector3::zeros(),
        }
    }
}

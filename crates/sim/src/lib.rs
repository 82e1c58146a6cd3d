//! glissade's simulator: the rapier3d world in which every rigid-ramp run happens, and the
//! ROS 2 bag that records it.
//!
//! - [`World`]: one run's rapier world; `observe` -> controller -> `apply` -> `step`;
//! - [`friction`]: the static/dynamic torso friction hook;
//! - [`sliding_box`]: a rigid box on the same ramp, the analytic reference of that hook;
//! - [`joint_rig`]: one joint with the robot's actuator model, the reference of its physics;
//! - [`bag`]: the run log as an MCAP file that ROS 2 tools open (writer and reader).
//!
//! The robot, its kinematics and the scenario come from the engine-free `glissade-model`.
//! Nothing in this crate knows about a controller.

mod actuators;
pub mod bag;
mod contact_forces;
mod convert;
pub mod friction;
mod ground;
pub mod joint_rig;
mod robot_assembly;
pub mod sliding_box;
pub mod world;

pub use world::{World, WorldError};

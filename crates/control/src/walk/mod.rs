//! The walking controller: a trot under a convex MPC in the style of Quadruped-PyMPC, with
//! exact friction cones about the ramp normal.

mod controller;
pub mod gait;
pub mod params;
pub mod swing;
pub mod terrain;

pub(crate) use controller::standing_feet;
pub use controller::{WalkController, WalkSetupError};
pub use params::{TorqueLayer, WalkParams, WalkPreset};

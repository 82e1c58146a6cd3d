//! glissade's controllers. A controller reads an [`Observation`] (what the robot senses) and
//! returns [`JointTorques`]; nothing here calls the physics engine, so the same controller
//! could drive the real robot.
//!
//! - [`slide`]: the sliding controller (front-leg thrust on the belly shell).

pub mod mpc;
pub mod slide;

pub use glissade_sim::{JointTorques, Observation};

/// Observation in, joint torques out, once per control tick.
pub trait Controller {
    /// Torques for the next tick, canonical joint order (see `glissade_sim::leg`).
    fn update(&mut self, observation: &Observation) -> JointTorques;

    /// True once the controller's own settle phase is over: the measured window (energy,
    /// distance, duration) is open from the first tick at which this returns true.
    fn measuring(&self) -> bool;
}

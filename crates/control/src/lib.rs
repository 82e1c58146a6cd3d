//! glissade's controllers. A controller reads an [`Observation`] (what the robot senses) and
//! returns [`JointTorques`]; nothing here calls the physics engine, so the same controller
//! could drive the real robot.

pub use glissade_sim::{JointTorques, Observation};

/// Observation in, joint torques out, once per control tick.
pub trait Controller {
    /// Torques for the next tick, canonical joint order (see `glissade_sim::leg`).
    fn update(&mut self, observation: &Observation) -> JointTorques;
}

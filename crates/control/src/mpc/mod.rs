//! The convex model predictive controller of the walking gait: a single-rigid-body model
//! ([`srbd`]) of the robot, planned over a horizon as a second-order cone program
//! ([`qp`]) whose unknowns are the ground reaction forces.

pub mod qp;
mod qp_layout;
pub mod srbd;

pub use qp::{ConvexMpc, MpcProblem, MpcSettings, MpcSolution};
pub use srbd::{STATE_DIM, State};

//! The convex model predictive controller of the walking gait: a single-rigid-body model
//! ([`srbd`]) of the robot, planned over a horizon as a second-order cone program
//! ([`qp`]) whose unknowns are the ground reaction forces.

mod force_cone;
mod interior_point;
pub mod qp;
mod qp_layout;
mod riccati;
pub mod srbd;

pub use qp::{ConvexMpc, MpcProblem, MpcSettings, MpcSolution};
pub use srbd::{STATE_DIM, State};

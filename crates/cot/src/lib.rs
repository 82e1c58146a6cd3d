//! Mechanical energy and Cost of Transport of a run, from its logged signals.
//!
//! E = integral over the window of sum_i |tau_i qdot_i| dt over the actuated joints, and
//! CoT = E / (m g d).

pub mod energy;

pub use energy::{EnergyError, cost_of_transport, joint_energy};

//! glissade's controllers. A controller reads an [`Observation`] (what the robot senses) and
//! returns [`JointTorques`]; nothing here calls the physics engine, so the same controller
//! could drive the real robot.
//!
//! - [`slide`]: the sliding controller (front-leg thrust on the belly shell);
//! - [`walk`]: the trot under the convex MPC of [`mpc`];
//! - [`switch`]: the block that routes exactly one controller's torques to the joints;
//! - [`transition`]: lying down and standing up as manoeuvres of the legs;
//! - [`mode_switch`]: the traverse's switch, which changes mode through those manoeuvres.

pub mod mode_switch;
pub mod mpc;
pub mod slide;
pub mod switch;
pub mod transition;
pub mod walk;

pub use glissade_model::{JointTorques, Observation};

/// Observation in, joint torques out, once per control tick.
pub trait Controller {
    /// Torques for the next tick, canonical joint order (see `glissade_model::leg`).
    fn update(&mut self, observation: &Observation) -> JointTorques;

    /// True once the controller's own settle phase is over: the measured window (energy,
    /// distance, duration) is open from the first tick at which this returns true.
    fn measuring(&self) -> bool;

    /// Statistics of the controller's optimiser, if it has one.
    fn mpc_stats(&self) -> Option<MpcStats> {
        None
    }

    /// What the controller is doing now, for the run log.
    fn telemetry(&self) -> Telemetry {
        Telemetry::default()
    }
}

/// A controller's state for the run log.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Telemetry {
    /// Gait phase of each leg in [0, 1), if the controller runs a gait.
    pub gait_phase: Option<[f64; 4]>,
    /// Solver time of the latest MPC solve, ms.
    pub mpc_solve_time_ms: f64,
    /// Outcome of the latest MPC solve: `solved`, `inaccurate`, `failed`, or `none`.
    pub mpc_status: &'static str,
}

/// How the MPC solves of a run went.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MpcStats {
    /// Solves attempted.
    pub solves: u64,
    /// Solves that met only Clarabel's reduced tolerances (their forces were used).
    pub inaccurate: u64,
    /// Solves without a usable solution (the previous plan was kept).
    pub failures: u64,
    /// Solver time of every solve, s.
    pub solve_times_s: Vec<f64>,
    /// Interior-point iterations summed over the solves.
    pub iterations: u64,
}

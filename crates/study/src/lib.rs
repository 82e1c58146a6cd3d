//! glissade's run pipeline: everything between a command line and the physics.
//!
//! - [`rigid_run`] and [`episode`]: one run on the rigid ramp, the loop
//!   `observe -> controller.update -> apply -> step -> log`, with only the selected controller
//!   built and the seeded [`perturbation`] of the start pose;
//! - [`run_log`]: the one signal-row builder and the one window rule, used by rigid runs,
//!   [`bag_signals`] (a run rebuilt from its ROS 2 bag) and [`granular_run`] (a sliding run
//!   replayed on the DEM gravel bed);
//! - [`run_record`]: the record of a run, made by its one builder; [`run_config`]: the
//!   whole configuration of a run, stored in its bag;
//! - [`sweep`]: the protocol's grid in parallel, resumable; [`analysis`], [`figures`] and
//!   [`summary`]: the tables, figures and report of a sweep;
//! - [`traverse`]: a course of changing slope, walked, slid or decided on the way;
//! - [`soil_calibration`]: the regolith's soil fitted to the DEM gravel.
//!
//! Errors are [`StudyError`]; a run that fails is never an error but a labelled record.
//! The engine-free core, the simulator, the DEM, the controllers and the CoT stage are
//! re-exported under their crate names so that the binary depends on this crate alone.

pub mod analysis;
pub mod atomic_file;
pub mod bag_signals;
pub mod episode;
mod error;
pub mod figures;
pub mod granular_run;
pub mod perturbation;
pub mod rigid_run;
pub mod run_config;
pub mod run_log;
pub mod run_record;
pub mod soil_calibration;
pub mod summary;
pub mod sweep;
pub mod traverse;

pub use error::StudyError;
pub use glissade_control as control;
pub use glissade_cot as cot;
pub use glissade_granular as granular;
pub use glissade_model as model;
pub use glissade_sim as sim;

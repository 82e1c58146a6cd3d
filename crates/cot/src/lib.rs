//! Mechanical energy and Cost of Transport of glissade runs, and what the study concludes
//! from them (SPEC sections 6, 7 and 8).
//!
//! - [`energy`]: E = integral of sum |tau qdot| dt (trapezoidal) and CoT = E / (m g d);
//! - [`signals`]: the per-run signal table (CSV / Parquet through polars) and its checks;
//! - [`run_cot`]: a run's CoT from joint signals, or rebuilt from Cartesian ones;
//! - [`stats`]: per-condition statistics over the repetitions (failed runs counted, never
//!   averaged);
//! - [`crossing`]: Delta CoT, its sign changes and their bootstrap uncertainty.

pub mod crossing;
pub mod energy;
pub mod parquet_layout;
pub mod run_cot;
pub mod signals;
pub mod stats;
mod table_error;

pub use energy::{EnergyError, cost_of_transport, joint_energy};
pub use table_error::TableError;

//! The `glissade` command line and the episode runner that every command uses.
//! Physics lives in `glissade-sim`, control in `glissade-control`, energy in `glissade-cot`.

pub mod analysis;
pub mod commands;
pub mod episode;
pub mod figures;
pub mod granular_run;
pub mod locomotion_run;
pub mod run_record;
pub mod summary;
pub mod sweep;
pub mod sweep_config;

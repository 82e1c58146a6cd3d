//! The `glissade` command line and the episode runner that every command uses.
//! Physics lives in `glissade-sim`, control in `glissade-control`, energy in `glissade-cot`.

pub mod commands;
pub mod episode;
pub mod locomotion_run;
pub mod run_record;

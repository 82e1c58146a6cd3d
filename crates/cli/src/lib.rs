//! The `glissade` command line and the episode runner that every command uses.
//! Physics lives in `glissade-sim`, control in `glissade-control`, energy in `glissade-cot`.

pub mod commands;
pub mod episode;
pub mod run_record;
pub mod slide_run;
pub mod walk_run;

//! The `glissade` command line: argument parsing and the commands that run on the other
//! crates. Physics lives in `glissade-sim`, control in `glissade-control`.

pub mod commands;

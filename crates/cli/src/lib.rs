//! The `glissade` command line: a thin clap layer that parses ([`args`]), calls the study
//! pipeline ([`commands`]) and prints ([`print`], [`progress`]).

pub mod args;
pub mod commands;
pub mod print;
pub mod progress;

//! Why a study step could not be carried out. A run that fails (falls, diverges, times out,
//! gives no CoT) is not an error: it is a labelled run record. These are the things that stop
//! a command: a bad input, an unreadable or unwritable file, a model that cannot be built.

use std::path::PathBuf;

use glissade_control::slide::SlideParamsError;
use glissade_control::walk::WalkSetupError;
use glissade_cot::TableError;
use glissade_granular::bed::BedError;
use glissade_granular::robot_shape::ShapeError;
use glissade_model::{ModelError, ScenarioError};
use glissade_sim::WorldError;
use glissade_sim::bag::BagError;

use crate::sweep::config::ConfigError;

/// An error of the run pipeline; every variant says what to fix.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The robot description.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The walking controller's parameters or its standing pose.
    #[error(transparent)]
    Walk(#[from] WalkSetupError),
    /// The sliding controller's parameters.
    #[error(transparent)]
    Slide(#[from] SlideParamsError),
    /// The rapier world.
    #[error(transparent)]
    World(#[from] WorldError),
    /// A ROS 2 bag.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// A signal or results table.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The sweep configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A granular bed.
    #[error(transparent)]
    Bed(#[from] BedError),
    /// The robot's shape for the granular replay.
    #[error(transparent)]
    Shape(#[from] ShapeError),
    /// A run configuration stored in a bag.
    #[error("{path}: {message}")]
    RunConfig {
        /// The bag.
        path: PathBuf,
        /// What is wrong with its configuration record.
        message: String,
    },
    /// An option out of its range.
    #[error("`{field}` = {value} is not allowed: {allowed}")]
    Invalid {
        /// The option.
        field: &'static str,
        /// Its value.
        value: String,
        /// What is accepted.
        allowed: String,
    },
    /// A traverse profile that cannot be read or makes no course.
    #[error("profile {source_name}: {message}")]
    Profile {
        /// The file (or `embedded`).
        source_name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A sweep folder that cannot be used as asked.
    #[error("{0}")]
    SweepFolder(String),
    /// Shard folders that cannot be merged into one sweep.
    #[error("merge refused: {0}")]
    Merge(String),
    /// A file that could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A saved run record or configuration that cannot be read back.
    #[error("{path} is not a {what}: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What it should have been.
        what: &'static str,
        /// The parser's message.
        message: String,
    },
    /// A value that cannot be serialised (a bug, reported rather than written half).
    #[error("serialising {what}: {message}")]
    Serialise {
        /// What was being written.
        what: &'static str,
        /// The serialiser's message.
        message: String,
    },
    /// Building a results table or drawing a figure failed.
    #[error("{what}: {message}")]
    Output {
        /// The table or figure.
        what: String,
        /// What went wrong.
        message: String,
    },
    /// Formatting a report failed (writing into a `String`; reported, not ignored).
    #[error("formatting a report: {0}")]
    Format(#[from] std::fmt::Error),
    /// The worker pool could not start.
    #[error("worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
}

impl StudyError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> StudyError {
        let path = path.into();
        move |source| StudyError::Io { path, source }
    }

    /// An output error on `what`.
    pub fn output(what: impl Into<String>) -> impl FnOnce(String) -> StudyError {
        let what = what.into();
        move |message| StudyError::Output { what, message }
    }
}

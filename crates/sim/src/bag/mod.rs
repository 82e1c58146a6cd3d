//! Run logs as ROS 2 bags (MCAP, rosbag2 `ros2` profile): `/joint_states`, `/imu`, `/odom`,
//! one `/wrench/*` per foot and one for the belly, and `/controller`; sim-time stamps.

pub mod messages;
mod reader;
mod writer;

pub use reader::{Bag, BagStep, decode_bag, read_bag};
pub use writer::{BELLY_TOPIC, BagWriter, FOOT_TOPICS};

/// A bag that could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// Writing failed.
    #[error("writing {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// Reading failed, or the file is truncated or corrupt.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

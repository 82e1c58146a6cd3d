//! The traverse of a crater wall: a downhill course whose slope changes, crossed by a robot
//! that walks, slides, or decides on the way, and pays for every change of mode with a real
//! manoeuvre (lying down, standing up).
//!
//! - [`profile_file`]: the course from a TOML profile (the crater wall by default);
//! - [`locomotion_map`]: the CoT of each mode from a sweep's `conditions.csv`;
//! - [`estimate`]: slope, speed and torso friction from the robot's own senses;
//! - [`policy`]: `walk`, `slide`, `adaptive` (hysteresis, transition cost against the
//!   distance a mode is expected to last) and `oracle` (dynamic programming over the
//!   segments);
//! - [`run_traverse`]: one traverse, closed loop; [`record`]: its record and timeline;
//! - [`figure`]: the profile coloured by mode for each policy, with the cumulative energy.

pub mod estimate;
pub mod figure;
pub mod locomotion_map;
pub mod policy;
pub mod profile_file;
pub mod record;
mod run;

pub use run::{TraverseSettings, bag_metadata, run_policies, run_traverse};

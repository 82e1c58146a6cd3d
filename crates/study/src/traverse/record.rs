//! The record of one traverse: what it cost, how it ended, and its timeline of modes and
//! transitions, with the names of the run record (`policy`, `energy_j`, `distance_m`,
//! `duration_s`, `cot`, `status`, `failure`).

use serde::{Deserialize, Serialize};

use crate::run_record::RunStatus;
use crate::traverse::policy::PolicyKind;

/// One span of the timeline: a mode, or a transition between modes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimelineEntry {
    /// `walk`, `slide`, `lie-down` or `stand-up`.
    pub activity: String,
    /// Where along the surface path it began and ended, m.
    pub start_m: f64,
    /// End, m.
    pub end_m: f64,
    /// When it began, s.
    pub start_s: f64,
    /// How long it lasted, s.
    pub duration_s: f64,
    /// Joint energy spent in it, J.
    pub energy_j: f64,
    /// The slope the robot estimated when it began, degrees.
    pub slope_estimate_deg: f64,
    /// A transition's outcome: `completed`, or which phases timed out (for example a stop
    /// the belly could not make on a steep slope); empty for a mode.
    pub outcome: String,
}

/// A sample of the cumulative energy along the path (for the figure).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnergySample {
    /// Surface-path position, m.
    pub arclength_m: f64,
    /// Energy spent since the start, J.
    pub energy_j: f64,
}

/// One traverse.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraverseRecord {
    /// The policy.
    pub policy: PolicyKind,
    /// The course's name.
    pub course: String,
    /// Torso static friction of the ground.
    pub mu_s: f64,
    /// Seed of the start perturbation.
    pub seed: u64,
    /// How it ended (`ok` when the robot reached the end of the course).
    pub status: RunStatus,
    /// Why it failed, when it did.
    pub failure: Option<String>,
    /// Joint energy over the whole traverse, J.
    pub energy_j: f64,
    /// Distance along the surface path from start to finish, m.
    pub distance_m: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// energy / (m g distance); `None` unless `ok`.
    pub cot: Option<f64>,
    /// Transitions made.
    pub transitions: usize,
    /// Energy of the transitions, J.
    pub transition_energy_j: f64,
    /// The torso friction the robot estimated from its slides (`None` if it never slid).
    pub mu_s_estimate: Option<f64>,
    /// The modes and transitions, in order.
    pub timeline: Vec<TimelineEntry>,
    /// The cumulative energy along the path, every 0.1 s.
    pub energy_profile: Vec<EnergySample>,
}

//! The record of one run: its conditions, its measured window and how it ended.

use serde::{Deserialize, Serialize};

/// Locomotion mode of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Lying on the belly shell, front legs pushing.
    Slide,
    /// Trotting under the convex MPC.
    Walk,
}

/// How a run ended. Only `Ok` runs carry a CoT.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// Covered the distance.
    Ok,
    /// The trunk tipped over (its up axis left the ramp normal by more than 60 degrees).
    Fell,
    /// The distance was not covered within the timeout.
    Timeout,
    /// The simulation produced NaN or infinite state.
    Diverged,
}

/// Everything `glissade run` reports about a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Locomotion mode.
    pub mode: Mode,
    /// Ramp inclination, degrees.
    pub slope_deg: f64,
    /// Commanded forward speed, m/s.
    pub speed_mps: f64,
    /// Torso static friction coefficient.
    pub mu_s: f64,
    /// Torso dynamic friction coefficient.
    pub mu_d: f64,
    /// Gravity, m/s^2.
    pub gravity_mps2: f64,
    /// Seed of the run's perturbation.
    pub seed: u64,
    /// E = integral of sum |tau qdot| dt over the measured window, J.
    pub energy_j: f64,
    /// Distance travelled downhill along the ramp over the window, m.
    pub distance_m: f64,
    /// Length of the measured window, s.
    pub duration_s: f64,
    /// distance / duration, m/s.
    pub mean_speed_mps: f64,
    /// E / (m g d); `None` unless the status is ok.
    pub cot: Option<f64>,
    /// How the run ended.
    pub status: RunStatus,
    /// What triggered a failure, in words.
    pub failure: Option<String>,
    /// Robot mass used in the CoT, kg.
    pub mass_kg: f64,
    /// MPC statistics (walking runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpc: Option<MpcSummary>,
}

/// Summary of a run's MPC solves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MpcSummary {
    /// Solves attempted.
    pub solves: u64,
    /// Solves that met only the reduced tolerances.
    pub inaccurate: u64,
    /// Solves without a usable solution (previous plan kept).
    pub failures: u64,
    /// Median solver time, ms.
    pub solve_ms_median: f64,
    /// 99th-percentile solver time, ms.
    pub solve_ms_p99: f64,
    /// Mean interior-point iterations per solve.
    pub mean_iterations: f64,
}

impl MpcSummary {
    /// Summarises the controller's statistics.
    pub fn from_stats(stats: &glissade_control::MpcStats) -> Self {
        let mut times = stats.solve_times_s.clone();
        times.sort_by(f64::total_cmp);
        let quantile = |q: f64| -> f64 {
            if times.is_empty() {
                return 0.0;
            }
            let i = ((times.len() - 1) as f64 * q).round() as usize;
            times[i] * 1e3
        };
        Self {
            solves: stats.solves,
            inaccurate: stats.inaccurate,
            failures: stats.failures,
            solve_ms_median: quantile(0.5),
            solve_ms_p99: quantile(0.99),
            mean_iterations: stats.iterations as f64 / stats.solves.max(1) as f64,
        }
    }
}

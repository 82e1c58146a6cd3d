//! The record of one run: its conditions, its measured window and how it ended, and the one
//! builder every kind of run (rigid ramp, granular replay) makes it with.
//!
//! The rule the builder applies: a run whose outcome is `ok` but whose window yields no CoT
//! (too few rows, no distance downhill) is not `ok`: it is `unmeasured`, with the reason.
//! Only an `ok` record carries a CoT.

use glissade_cot::run_cot::RunCot;
use glissade_model::{Mode, RunSetup, Scenario, TerrainKind, WalkPreset};
use serde::{Deserialize, Serialize};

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
    /// A granular replay reached the end wall or the floor of its bed (the bed was too
    /// small for the run).
    #[serde(rename = "left-bed")]
    LeftBed,
    /// The run ended normally but its measured window gives no CoT (too few rows, or no
    /// distance downhill); the failure says why.
    Unmeasured,
}

impl RunStatus {
    /// The status's name in tables and records.
    pub fn label(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Fell => "fell",
            RunStatus::Timeout => "timeout",
            RunStatus::Diverged => "diverged",
            RunStatus::LeftBed => "left-bed",
            RunStatus::Unmeasured => "unmeasured",
        }
    }
}

/// The conditions of a run, as recorded.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConditions {
    /// Locomotion mode.
    pub mode: Mode,
    /// Walker preset (walking runs) and joint actuators.
    #[serde(flatten)]
    pub setup: RunSetup,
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
}

impl RunConditions {
    /// The conditions of `scenario` run in `mode` at `speed_mps`, by `walker` (walking runs).
    pub fn of(scenario: &Scenario, mode: Mode, speed_mps: f64, walker: Option<WalkPreset>) -> Self {
        Self {
            mode,
            setup: RunSetup {
                walker,
                actuators: scenario.actuators(),
                terrain: scenario.terrain(),
                soil: (scenario.terrain() == TerrainKind::Regolith).then(|| scenario.soil()),
            },
            slope_deg: scenario.config().slope_deg,
            speed_mps,
            mu_s: scenario.mu_s(),
            mu_d: scenario.mu_d(),
            gravity_mps2: scenario.gravity(),
            seed: scenario.seed(),
        }
    }
}

/// How the run itself ended, before its window is measured.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// `Ok` when the run did what it was asked (covered the distance, replayed the whole
    /// trajectory).
    pub status: RunStatus,
    /// What triggered a failure, in words.
    pub failure: Option<String>,
}

impl RunOutcome {
    /// A run that did what it was asked.
    pub fn ok() -> Self {
        Self {
            status: RunStatus::Ok,
            failure: None,
        }
    }

    /// A failed run.
    pub fn failed(status: RunStatus, why: impl Into<String>) -> Self {
        Self {
            status,
            failure: Some(why.into()),
        }
    }
}

/// Everything `glissade run` reports about a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's conditions (flattened: the record's first fields).
    #[serde(flatten)]
    pub conditions: RunConditions,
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
    /// The part of E the joints' Coulomb friction turned into heat, J (absent where the log
    /// has no joint losses).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_heat_j: Option<f64>,
    /// The part of E the joints' viscous damping turned into heat, J.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_heat_j: Option<f64>,
    /// How the run ended.
    pub status: RunStatus,
    /// What triggered a failure, in words.
    pub failure: Option<String>,
    /// Robot mass used in the CoT, kg.
    pub mass_kg: f64,
    /// MPC statistics (walking runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpc: Option<MpcSummary>,
    /// Bed and replay figures (granular replays only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub granular: Option<GranularSummary>,
}

/// What a granular replay used and measured besides the CoT.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GranularSummary {
    /// Mean particle diameter, m.
    pub particle_diameter_m: f64,
    /// Simulated Young's modulus of the gravel, Pa (SPEC: 29 GPa).
    pub youngs_modulus_pa: f64,
    /// Bed length x width x depth, m.
    pub bed_size_m: [f64; 3],
    /// Particles in the bed.
    pub particles: usize,
    /// Bulk packing fraction of the settled bed.
    pub packing_fraction: f64,
    /// DEM time step, s.
    pub time_step_s: f64,
    /// Largest number of moving particles at once.
    pub max_active_particles: usize,
    /// Sum over steps of the moving particles.
    pub particle_steps: u64,
    /// Smallest gap between the robot and the bed floor, m.
    pub min_floor_clearance_m: f64,
    /// Smallest gap between the robot and a side wall, m.
    pub min_side_clearance_m: f64,
    /// Mean force of the particles on the shell and trunk over the window, bed frame
    /// (x downhill, z normal), N.
    pub mean_torso_force_n: [f64; 3],
    /// CoT of the rigid-ramp run whose trajectory was replayed (joint path).
    pub rigid_cot: Option<f64>,
    /// Distance the rigid-ramp run covered in the same window, m.
    pub rigid_distance_m: f64,
    /// Wall-clock time of the replay (bed preparation excluded), s (not reproducible; kept
    /// out of runs.csv).
    pub wall_time_s: f64,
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

impl RunRecord {
    /// The record of a run of `conditions` that ended with `outcome`, measured by
    /// `measured` (the CoT stage on its window, or why it could not measure it). The only
    /// place a record is made: see the module's rule.
    pub fn build(
        conditions: RunConditions,
        mass_kg: f64,
        outcome: RunOutcome,
        measured: Result<RunCot, glissade_cot::TableError>,
    ) -> Self {
        let RunOutcome {
            mut status,
            mut failure,
        } = outcome;
        let (energy_j, distance_m, duration_s, cot) = match &measured {
            Ok(m) => (m.energy_j, m.distance_m, m.duration_s, m.cot),
            Err(_) => (0.0, 0.0, 0.0, None),
        };
        let (friction_heat_j, damping_heat_j) = measured
            .as_ref()
            .map_or((None, None), |m| (m.friction_heat_j, m.damping_heat_j));
        if status == RunStatus::Ok {
            match (&measured, cot) {
                (Err(e), _) => {
                    status = RunStatus::Unmeasured;
                    failure = Some(format!("the measured window gives no CoT: {e}"));
                }
                (Ok(m), None) => {
                    status = RunStatus::Unmeasured;
                    failure = Some(format!(
                        "the measured window gives no CoT: distance downhill {:.4} m",
                        m.distance_m
                    ));
                }
                (Ok(_), Some(_)) => {}
            }
        }
        Self {
            conditions,
            energy_j,
            distance_m,
            duration_s,
            mean_speed_mps: if duration_s > 0.0 {
                distance_m / duration_s
            } else {
                0.0
            },
            cot: if status == RunStatus::Ok { cot } else { None },
            friction_heat_j,
            damping_heat_j,
            status,
            failure,
            mass_kg,
            mpc: None,
            granular: None,
        }
    }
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

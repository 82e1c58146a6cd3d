//! A granular replay as a run: the rigid-ramp sliding run (re-simulated from its scenario
//! and seed, or read from its bag), its joint trajectory replayed on the cached gravel bed,
//! the Cartesian CoT of the replay, and a run record of mode `slide-granular`.

use std::path::PathBuf;
use std::time::Instant;

use glissade_cot::run_cot::{cartesian_cot, joint_cot, reconstruct};
use glissade_cot::signals::{SignalRow, Signals};
use glissade_sim::granular::bed::{BedSpec, load_or_generate};
use glissade_sim::granular::replay::{JointTrajectory, Replay, ReplayEnd, ReplaySettings};
use glissade_sim::{Leg, RobotModel, Scenario};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::episode::EpisodeSpec;
use crate::locomotion_run::{ControllerParams, run_mode_with};
use crate::run_record::{GranularSummary, Mode, RunRecord, RunStatus};

/// The granular model's parameters a user may change.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GranularOptions {
    /// Mean particle diameter, m.
    pub particle_diameter: f64,
    /// Simulated Young's modulus of the gravel, Pa.
    pub youngs_modulus: f64,
    /// Bed length along the slope, m.
    pub bed_length: f64,
    /// Bed width, m.
    pub bed_width: f64,
    /// Bed depth, m.
    pub bed_depth: f64,
    /// Where settled beds are cached.
    pub cache_dir: PathBuf,
}

impl Default for GranularOptions {
    fn default() -> Self {
        let bed = BedSpec::default();
        Self {
            particle_diameter: bed.particle_diameter,
            youngs_modulus: bed.youngs_modulus,
            bed_length: bed.length,
            bed_width: bed.width,
            bed_depth: bed.depth,
            cache_dir: PathBuf::from("cache/granular"),
        }
    }
}

impl GranularOptions {
    /// The bed these options give on `slope_deg` under `gravity`.
    pub fn bed_spec(&self, slope_deg: f64, gravity: f64) -> BedSpec {
        BedSpec {
            slope_deg,
            gravity,
            length: self.bed_length,
            width: self.bed_width,
            depth: self.bed_depth,
            particle_diameter: self.particle_diameter,
            youngs_modulus: self.youngs_modulus,
            ..BedSpec::default()
        }
    }
}

/// The rigid-ramp run a replay starts from.
#[derive(Clone, Debug)]
pub struct RigidSource {
    /// Its measured window.
    pub signals: Signals,
    /// Ramp inclination, degrees.
    pub slope_deg: f64,
    /// Torso friction of the rigid run.
    pub mu_s: f64,
    /// Its mu_d.
    pub mu_d: f64,
    /// Its seed.
    pub seed: u64,
    /// Commanded speed, m/s.
    pub speed: f64,
}

/// Re-simulates the rigid sliding run of `scenario` with `params` over `spec` (its mode is
/// taken as sliding).
pub fn rigid_source(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    spec: &EpisodeSpec,
) -> anyhow::Result<RigidSource> {
    let spec = EpisodeSpec {
        mode: Mode::Slide,
        ..*spec
    };
    let episode = run_mode_with(model, scenario, params, &spec)?;
    Ok(RigidSource {
        signals: episode.log.signals,
        slope_deg: scenario.config().slope_deg,
        mu_s: scenario.mu_s(),
        mu_d: scenario.mu_d(),
        seed: scenario.seed(),
        speed: params.slide.speed_mps,
    })
}

/// A finished replay: its record and its signal table.
#[derive(Clone, Debug)]
pub struct GranularRun {
    /// The run record (mode `slide-granular`).
    pub record: RunRecord,
    /// The replay's signals (joint torques rebuilt by the Cartesian path).
    pub signals: Signals,
}

/// Replays `source` on the bed of `options`; `progress(stage, fraction)` reports the bed
/// preparation ("bed") and the replay ("replay").
pub fn replay_granular(
    model: &RobotModel,
    source: &RigidSource,
    options: &GranularOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> anyhow::Result<GranularRun> {
    let gravity = source.signals.gravity;
    let spec = options.bed_spec(source.slope_deg, gravity);
    let bed = load_or_generate(&spec, &options.cache_dir, &mut |f| progress("bed", f))?;
    let started = Instant::now();
    let rows = &source.signals.rows;
    let first = rows
        .first()
        .ok_or_else(|| anyhow::anyhow!("the rigid run has an empty measured window"))?;
    let trajectory = JointTrajectory {
        time: rows.iter().map(|r| r.time).collect(),
        q: rows.iter().map(|r| r.q).collect(),
        qdot: rows.iter().map(|r| r.qdot).collect(),
    };
    let settings = ReplaySettings::default();
    let replay = Replay::new(model, &bed, first.q, &settings, 0.0)?;
    let outcome = replay.run(&trajectory, &settings, &mut |f| progress("replay", f));
    let origin = outcome
        .samples
        .first()
        .map_or_else(Vector3::zeros, |s| s.base_position);
    let mut signals = Signals {
        rows: outcome
            .samples
            .iter()
            .map(|s| {
                let mut row = SignalRow {
                    time: s.time,
                    q: s.q,
                    qdot: s.qdot,
                    foot_force: s.foot_force,
                    gravity_base: s.gravity_base,
                    base_displacement: s.base_position - origin,
                    ..SignalRow::default()
                };
                for leg in Leg::ALL {
                    let k = 3 * leg.index();
                    let q = [s.q[k], s.q[k + 1], s.q[k + 2]];
                    row.foot_velocity[leg.index()] = model.leg(leg).foot_jacobian(&q)
                        * Vector3::new(s.qdot[k], s.qdot[k + 1], s.qdot[k + 2]);
                }
                row
            })
            .collect(),
        mass: model.total_mass(),
        gravity,
    };
    // The torque column holds what the Cartesian path rebuilds, so that an exported table
    // gives the same CoT on the joint path.
    let (tau, _) = reconstruct(model, &signals.rows);
    for (row, t) in signals.rows.iter_mut().zip(tau) {
        row.tau = t;
    }
    let (mut status, mut failure) = match &outcome.end {
        ReplayEnd::Completed => (RunStatus::Ok, None),
        ReplayEnd::Diverged(why) => (RunStatus::Diverged, Some(why.clone())),
        ReplayEnd::Fell(why) => (RunStatus::Fell, Some(why.clone())),
        ReplayEnd::LeftTheBed(why) => (RunStatus::LeftBed, Some(why.clone())),
    };
    let measured = cartesian_cot(model, &signals, None).ok();
    if status == RunStatus::Ok && measured.and_then(|m| m.cot).is_none() {
        status = RunStatus::Timeout;
        failure = Some(format!(
            "the robot did not move downhill on the bed ({:.4} m)",
            measured.map_or(0.0, |m| m.distance_m)
        ));
    }
    let rigid = joint_cot(&source.signals, None).ok();
    let torso = if outcome.samples.is_empty() {
        Vector3::zeros()
    } else {
        outcome
            .samples
            .iter()
            .map(|s| s.torso_force)
            .sum::<Vector3<f64>>()
            / outcome.samples.len() as f64
    };
    let (energy, distance, duration) = measured.map_or((0.0, 0.0, 0.0), |m| {
        (m.energy_j, m.distance_m, m.duration_s)
    });
    let record = RunRecord {
        mode: Mode::SlideGranular,
        slope_deg: source.slope_deg,
        speed_mps: source.speed,
        mu_s: source.mu_s,
        mu_d: source.mu_d,
        gravity_mps2: gravity,
        seed: source.seed,
        energy_j: energy,
        distance_m: distance,
        duration_s: duration,
        mean_speed_mps: if duration > 0.0 {
            distance / duration
        } else {
            0.0
        },
        cot: if status == RunStatus::Ok {
            measured.and_then(|m| m.cot)
        } else {
            None
        },
        status,
        failure,
        mass_kg: model.total_mass(),
        mpc: None,
        granular: Some(GranularSummary {
            particle_diameter_m: spec.particle_diameter,
            youngs_modulus_pa: spec.youngs_modulus,
            bed_size_m: [spec.length, spec.width, spec.depth],
            particles: bed.particles.len(),
            packing_fraction: bed.packing_fraction(),
            time_step_s: spec.time_step(),
            max_active_particles: outcome.max_active,
            particle_steps: outcome.particle_steps,
            min_floor_clearance_m: outcome.min_floor_clearance,
            min_side_clearance_m: outcome.min_side_clearance,
            mean_torso_force_n: [torso.x, torso.y, torso.z],
            rigid_cot: rigid.and_then(|r| r.cot),
            rigid_distance_m: rigid.map_or(0.0, |r| r.distance_m),
            wall_time_s: started.elapsed().as_secs_f64(),
        }),
    };
    Ok(GranularRun { record, signals })
}

//! One run from start to finish, whatever the controller: build a fresh world, place the
//! robot in the nominal start pose (with the seeded perturbation), let the controller
//! settle, measure the window, and stop when the distance is covered, at the timeout, or at
//! the first sign of failure.

use glissade_control::Controller;
use glissade_cot::run_cot::joint_cot;
use glissade_cot::signals::{SignalRow, Signals};
use glissade_sim::bag::messages::ControllerStateMsg;
use glissade_sim::bag::{BagError, BagWriter};
use glissade_sim::{Leg, Observation, RobotModel, Scenario, StartState, World, WorldError};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::run_record::{Mode, MpcSummary, RunRecord, RunStatus};

/// A trunk tilted further than this from the ramp normal has fallen over, degrees.
const FALL_TILT_DEG: f64 = 60.0;

/// What a run must achieve, independent of the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSpec {
    /// Locomotion mode (recorded).
    pub mode: Mode,
    /// Commanded speed (recorded), m/s.
    pub speed: f64,
    /// Distance to cover downhill along the ramp in the measured window, m (default 2).
    pub distance: f64,
    /// Simulated time allowed for the measured window, s.
    pub timeout: f64,
}

impl EpisodeSpec {
    /// The default protocol: 2 m, and a timeout of five times the time the commanded speed
    /// needs (at least 60 s).
    pub fn new(mode: Mode, speed: f64) -> Self {
        Self::with_distance(mode, speed, 2.0)
    }

    /// The protocol for another distance, with the same timeout rule.
    pub fn with_distance(mode: Mode, speed: f64, distance: f64) -> Self {
        let timeout = if speed > 0.0 {
            (5.0 * distance / speed).max(60.0)
        } else {
            60.0
        };
        Self {
            mode,
            speed,
            distance,
            timeout,
        }
    }
}

/// The measured window, one row per physics step: the signal table the CoT stage reads,
/// and the belly contact and trunk tilt the run's checks use.
#[derive(Clone, Debug, Default)]
pub struct RunLog {
    /// Joint, foot and trunk signals, with the robot mass and gravity.
    pub signals: Signals,
    /// Whether the belly shell (or trunk) touched the ramp at each row.
    pub belly_contact: Vec<bool>,
    /// Angle between the trunk's up axis and the ramp normal at each row, degrees.
    pub tilt_deg: Vec<f64>,
}

impl RunLog {
    fn push(
        &mut self,
        model: &RobotModel,
        world: &World,
        obs: &Observation,
        displacement: &Vector3<f64>,
    ) {
        let to_base = obs.base.orientation.inverse();
        let mut row = SignalRow {
            time: obs.time,
            q: obs.joints.q,
            qdot: obs.joints.qdot,
            tau: obs.joints.tau,
            gravity_base: to_base * Vector3::new(0.0, 0.0, -self.signals.gravity),
            base_displacement: *displacement,
            ..SignalRow::default()
        };
        for leg in Leg::ALL {
            let k = 3 * leg.index();
            let q = [obs.joints.q[k], obs.joints.q[k + 1], obs.joints.q[k + 2]];
            let qdot = Vector3::new(
                obs.joints.qdot[k],
                obs.joints.qdot[k + 1],
                obs.joints.qdot[k + 2],
            );
            row.foot_force[leg.index()] = to_base * obs.feet[leg.index()].force;
            row.foot_velocity[leg.index()] = model.leg(leg).foot_jacobian(&q) * qdot;
        }
        self.signals.rows.push(row);
        self.belly_contact.push(obs.belly.in_contact);
        self.tilt_deg.push(tilt_deg(obs, world));
    }
}

/// Angle between the trunk's up axis and the ramp normal, degrees.
fn tilt_deg(obs: &Observation, world: &World) -> f64 {
    let up = obs.base.orientation * Vector3::z();
    up.dot(&world.ramp().normal())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// A finished run: the record and the window's signals.
#[derive(Clone, Debug)]
pub struct Episode {
    /// The run record.
    pub record: RunRecord,
    /// The measured window.
    pub log: RunLog,
}

/// The seeded perturbation that makes repetitions differ: the start pose is shifted along
/// the ramp by U(-2, 2) cm, yawed by N(0, 1 degree), and every joint angle offset by
/// N(0, 0.01 rad). Same seed, same perturbation.
pub fn perturb(start: &mut StartState, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    start.base_position.x += rng.random_range(-0.02..0.02);
    let yaw = Normal::new(0.0, 1f64.to_radians())
        .map(|n| n.sample(&mut rng))
        .unwrap_or(0.0);
    start.base_orientation =
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * start.base_orientation;
    let joint_noise = Normal::new(0.0, 0.01).ok();
    for q in start.joint_positions.iter_mut() {
        if let Some(n) = &joint_noise {
            *q += n.sample(&mut rng);
        }
    }
}

/// Runs one episode of `controller` in a fresh world of `scenario` from `start`.
pub fn run_episode(
    model: &RobotModel,
    scenario: &Scenario,
    start: &StartState,
    controller: &mut dyn Controller,
    spec: &EpisodeSpec,
) -> Result<Episode, EpisodeError> {
    run_episode_logged(model, scenario, start, controller, spec, None)
}

/// Why a logged episode failed to run (a failed *run* is a status, not an error).
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The world could not be built.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The bag could not be written.
    #[error(transparent)]
    Bag(#[from] BagError),
}

fn controller_state(mode: Mode, controller: &dyn Controller) -> ControllerStateMsg {
    let telemetry = controller.telemetry();
    let stats = controller.mpc_stats();
    ControllerStateMsg {
        mode: mode.label().into(),
        measuring: controller.measuring(),
        gait_phase: telemetry.gait_phase.map_or(vec![-1.0; 4], |p| p.to_vec()),
        mpc_solve_time_ms: telemetry.mpc_solve_time_ms,
        mpc_status: telemetry.mpc_status.to_string(),
        mpc_solves: stats.as_ref().map_or(0, |s| s.solves as u32),
        mpc_failures: stats.as_ref().map_or(0, |s| s.failures as u32),
        ..ControllerStateMsg::default()
    }
}

/// [`run_episode`], also logging every step to `bag` (at the bag's rate). Energy is always
/// integrated at the full physics rate, from the run's own log.
pub fn run_episode_logged(
    model: &RobotModel,
    scenario: &Scenario,
    start: &StartState,
    controller: &mut dyn Controller,
    spec: &EpisodeSpec,
    mut bag: Option<&mut BagWriter>,
) -> Result<Episode, EpisodeError> {
    let mut world = World::new(model, scenario, start)?;
    let mut log = RunLog::default();
    log.signals.mass = model.total_mass();
    log.signals.gravity = scenario.gravity();
    let mut window_start: Option<(f64, Vector3<f64>)> = None;
    let mut status = RunStatus::Timeout;
    let mut failure = None;
    let settle_limit = 30.0;
    loop {
        let obs = world.observe();
        if let Some(reason) = diverged(&obs) {
            status = RunStatus::Diverged;
            failure = Some(reason);
            break;
        }
        let tilt = tilt_deg(&obs, &world);
        if tilt > FALL_TILT_DEG {
            status = RunStatus::Fell;
            failure = Some(format!(
                "trunk tilted {tilt:.0} degrees from the ramp normal"
            ));
            break;
        }
        let tau = controller.update(&obs);
        world.apply(&tau);
        world.step();
        let after = world.observe();
        if let Some(bag) = bag.as_deref_mut() {
            bag.record(&after, &controller_state(spec.mode, controller))?;
        }
        if controller.measuring() {
            let (t0, p0) = *window_start.get_or_insert((obs.time, obs.base.position));
            if log.signals.rows.is_empty() {
                // The window opens at the state before the first measured step.
                log.push(model, &world, &obs, &Vector3::zeros());
            }
            let displacement = world.ramp().to_ramp(&(after.base.position - p0));
            let d = displacement.x;
            log.push(model, &world, &after, &displacement);
            if d >= spec.distance {
                status = RunStatus::Ok;
                break;
            }
            if after.time - t0 >= spec.timeout {
                failure = Some(format!(
                    "covered {d:.3} m of {} m in {} s",
                    spec.distance, spec.timeout
                ));
                break;
            }
        } else if after.time > settle_limit {
            failure = Some(format!(
                "the controller did not open its measured window within {settle_limit} s"
            ));
            break;
        }
    }
    // Energy, distance and duration come from the log, through the CoT stage.
    let measured = joint_cot(&log.signals, None).ok();
    let energy = measured.map_or(0.0, |m| m.energy_j);
    let duration = measured.map_or(0.0, |m| m.duration_s);
    let distance = measured.map_or(0.0, |m| m.distance_m);
    let mass = model.total_mass();
    let cot = if status == RunStatus::Ok {
        measured.and_then(|m| m.cot)
    } else {
        None
    };
    let record = RunRecord {
        mode: spec.mode,
        slope_deg: scenario.config().slope_deg,
        speed_mps: spec.speed,
        mu_s: scenario.mu_s(),
        mu_d: scenario.mu_d(),
        gravity_mps2: scenario.gravity(),
        seed: scenario.seed(),
        energy_j: energy,
        distance_m: distance,
        duration_s: duration,
        mean_speed_mps: if duration > 0.0 {
            distance / duration
        } else {
            0.0
        },
        cot,
        status,
        failure,
        mass_kg: mass,
        mpc: controller
            .mpc_stats()
            .map(|stats| MpcSummary::from_stats(&stats)),
        granular: None,
    };
    Ok(Episode { record, log })
}

fn diverged(obs: &Observation) -> Option<String> {
    let finite = obs.base.position.iter().all(|v| v.is_finite())
        && obs.base.linear_velocity.iter().all(|v| v.is_finite())
        && obs
            .joints
            .q
            .iter()
            .chain(&obs.joints.qdot)
            .all(|v| v.is_finite());
    if !finite {
        return Some("non-finite robot state".into());
    }
    if obs.base.linear_velocity.norm() > 20.0 {
        return Some(format!(
            "base speed {:.1} m/s",
            obs.base.linear_velocity.norm()
        ));
    }
    None
}

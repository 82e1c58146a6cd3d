//! One run from start to finish, whatever the controller: build a fresh world, place the
//! robot in the nominal start pose (with the seeded perturbation), let the controller
//! settle, measure the window, and stop when the distance is covered, at the timeout, or at
//! the first sign of failure.

use glissade_control::Controller;
use glissade_cot::{cost_of_transport, joint_energy};
use glissade_sim::{NUM_JOINTS, Observation, RobotModel, Scenario, StartState, World, WorldError};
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
        let distance = 2.0;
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

/// The signals of the measured window, one row per physics step (what the CoT stage reads).
#[derive(Clone, Debug, Default)]
pub struct RunLog {
    /// Time stamps, s.
    pub time: Vec<f64>,
    /// Applied joint torques during the step ending at each time stamp, N m.
    pub tau: Vec<[f64; NUM_JOINTS]>,
    /// Joint velocities at each time stamp, rad/s.
    pub qdot: Vec<[f64; NUM_JOINTS]>,
    /// Distance along the ramp since the window opened, m.
    pub distance: Vec<f64>,
    /// Sideways displacement across the ramp since the window opened, m.
    pub lateral: Vec<f64>,
    /// Whether the belly shell (or trunk) touched the ramp at each time stamp.
    pub belly_contact: Vec<bool>,
    /// Angle between the trunk's up axis and the ramp normal at each time stamp, degrees.
    pub tilt_deg: Vec<f64>,
}

impl RunLog {
    fn push(&mut self, obs: &Observation, displacement: &Vector3<f64>, tilt_deg: f64) {
        self.time.push(obs.time);
        self.tau.push(obs.joints.tau);
        self.qdot.push(obs.joints.qdot);
        self.distance.push(displacement.x);
        self.lateral.push(displacement.y);
        self.belly_contact.push(obs.belly.in_contact);
        self.tilt_deg.push(tilt_deg);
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
) -> Result<Episode, WorldError> {
    let mut world = World::new(model, scenario, start)?;
    let mut log = RunLog::default();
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
        if controller.measuring() {
            let (t0, p0) = *window_start.get_or_insert((obs.time, obs.base.position));
            if log.time.is_empty() {
                // The window opens at the state before the first measured step.
                log.push(&obs, &Vector3::zeros(), tilt);
            }
            let displacement = world.ramp().to_ramp(&(after.base.position - p0));
            let d = displacement.x;
            log.push(&after, &displacement, tilt_deg(&after, &world));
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
    let energy = if log.time.len() > 1 {
        joint_energy(&log.time, &log.tau, &log.qdot).unwrap_or(f64::NAN)
    } else {
        0.0
    };
    let duration = match (log.time.first(), log.time.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let distance = log.distance.last().copied().unwrap_or(0.0);
    let mass = model.total_mass();
    let cot = if status == RunStatus::Ok && energy.is_finite() {
        cost_of_transport(energy, mass, scenario.gravity(), distance)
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

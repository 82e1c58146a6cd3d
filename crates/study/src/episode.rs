//! One run from start to finish, whatever the controller: a fresh world, the controller's
//! settle phase, the measured window, and the stop when the distance is covered, at the
//! timeout, or at the first sign of failure.
//!
//! The loop is MuJoCo's: `observe` -> `controller.update` -> `apply` -> `step`; every
//! observation after a step goes to the run log (and to the bag, when one is kept). Energy,
//! distance and duration come from the log, through the CoT stage, and the record from the
//! one record builder.

use glissade_control::Controller;
use glissade_cot::run_cot::joint_cot;
use glissade_model::{Mode, Observation, RobotModel, Scenario, StartState, WalkPreset};
use glissade_sim::World;
use glissade_sim::bag::BagWriter;
use glissade_sim::bag::messages::ControllerStateMsg;
use nalgebra::Vector3;

use crate::error::StudyError;
use crate::run_log::{RobotSample, RunLog, WindowRecorder};
use crate::run_record::{MpcSummary, RunConditions, RunOutcome, RunRecord, RunStatus};

/// A trunk tilted further than this from the ramp normal has fallen over, degrees.
const FALL_TILT_DEG: f64 = 60.0;
/// Simulated time a controller may take to open its measured window, s.
const SETTLE_LIMIT_S: f64 = 30.0;
/// A base faster than this has diverged, m/s.
const DIVERGED_SPEED_MPS: f64 = 20.0;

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
    /// The walker preset (recorded; walking runs).
    pub walker: Option<WalkPreset>,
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
            walker: None,
        }
    }
}

/// A finished run: the record and the window's signals.
#[derive(Clone, Debug)]
pub struct Episode {
    /// The run record.
    pub record: RunRecord,
    /// The measured window.
    pub log: RunLog,
}

/// The sample of the robot's state the run log takes from an observation.
pub fn sample_of(obs: &Observation) -> RobotSample {
    RobotSample {
        time: obs.time,
        q: obs.joints.q,
        qdot: obs.joints.qdot,
        tau: Some(obs.joints.tau),
        joint_losses: Some((obs.joints.tau_friction, obs.joints.tau_damping)),
        base_position: obs.base.position,
        base_orientation: obs.base.orientation,
        foot_force: obs.feet.map(|f| f.force),
        belly_contact: obs.belly.in_contact,
    }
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

/// Runs one episode of `controller` in a fresh world of `scenario` from `start`, logging
/// every step to `bag` (at the bag's rate) when one is given. Energy is always integrated at
/// the full physics rate, from the run's own log.
///
/// Long on purpose: the run loop is one sequence per step (checks, control, step, log, stop rules), as MuJoCo's.
pub fn run_episode(
    model: &RobotModel,
    scenario: &Scenario,
    start: &StartState,
    controller: &mut dyn Controller,
    spec: &EpisodeSpec,
    mut bag: Option<&mut BagWriter>,
) -> Result<Episode, StudyError> {
    let mut world = World::new(model, scenario, start)?;
    let gravity = Vector3::new(0.0, 0.0, -scenario.gravity());
    let mut window = WindowRecorder::new(model, gravity, *world.ramp());
    let mut obs = world.observe();
    window.push(sample_of(&obs), false);
    let outcome = loop {
        if let Some(reason) = diverged(&obs) {
            break RunOutcome::failed(RunStatus::Diverged, reason);
        }
        let tilt = window.builder().tilt_deg(&obs.base.orientation);
        if tilt > FALL_TILT_DEG {
            break RunOutcome::failed(
                RunStatus::Fell,
                format!("trunk tilted {tilt:.0} degrees from the ramp normal"),
            );
        }
        let tau = controller.update(&obs);
        world.apply(&tau);
        world.step();
        obs = world.observe();
        if let Some(bag) = bag.as_deref_mut() {
            bag.record(&obs, &controller_state(spec.mode, controller))?;
        }
        window.push(sample_of(&obs), controller.measuring());
        if let (Some(t0), Some(displacement)) = (window.start_time(), window.displacement()) {
            let d = displacement.x;
            if d >= spec.distance {
                break RunOutcome::ok();
            }
            if obs.time - t0 >= spec.timeout {
                break RunOutcome::failed(
                    RunStatus::Timeout,
                    format!(
                        "covered {d:.3} m of {} m in {} s",
                        spec.distance, spec.timeout
                    ),
                );
            }
        } else if obs.time > SETTLE_LIMIT_S {
            break RunOutcome::failed(
                RunStatus::Timeout,
                format!(
                    "the controller did not open its measured window within {SETTLE_LIMIT_S} s"
                ),
            );
        }
    };
    let log = window.finish();
    let conditions = RunConditions::of(scenario, spec.mode, spec.speed, spec.walker);
    let mut record = RunRecord::build(
        conditions,
        model.total_mass(),
        outcome,
        joint_cot(&log.signals, None),
    );
    record.mpc = controller
        .mpc_stats()
        .map(|stats| MpcSummary::from_stats(&stats));
    Ok(Episode { record, log })
}

/// Why the robot's state shows a diverged simulation, if it does.
pub(crate) fn diverged(obs: &Observation) -> Option<String> {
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
    let speed = obs.base.linear_velocity.norm();
    (speed > DIVERGED_SPEED_MPS).then(|| format!("base speed {speed:.1} m/s"))
}

//! One traverse of a course under one policy, closed loop at the physics rate: the world on
//! the course, the mode switch, the estimates and the policy's decision ten times a second,
//! and the stop at the end of the course or at the first sign of failure.
//!
//! Energy comes from the joints' logged torques and velocities through the CoT stage's
//! one integration rule (`joint_energy`), over the whole traverse and over each span of the
//! timeline; distances are measured along the course's surface path.

use std::collections::BTreeMap;

use glissade_control::Controller;
use glissade_control::mode_switch::{Activity, ModeSwitch};
use glissade_control::slide::SlideParams;
use glissade_control::switch::LocomotionMode;
use glissade_control::transition::TransitionParams;
use glissade_control::walk::{WalkParams, WalkPreset};
use glissade_cot::energy::{cost_of_transport, joint_energy};
use glissade_model::scenario::LUNAR_GRAVITY;
use glissade_model::{
    Course, NUM_JOINTS, Observation, RobotModel, Scenario, ScenarioConfig, StartState,
};
use glissade_sim::World;
use glissade_sim::bag::BagWriter;
use glissade_sim::bag::messages::ControllerStateMsg;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::episode::diverged;
use crate::error::StudyError;
use crate::perturbation::perturb;
use crate::run_record::RunStatus;
use crate::traverse::estimate::Estimator;
use crate::traverse::locomotion_map::LocomotionMap;
use crate::traverse::policy::{
    AdaptivePolicy, AdaptiveSettings, OraclePlan, PolicyKind, TransitionCosts, mode_cot,
};
use crate::traverse::record::{EnergySample, TimelineEntry, TraverseRecord};

/// A trunk tilted further than this from the local surface normal has fallen over, degrees.
const FALL_TILT_DEG: f64 = 60.0;
/// Physics steps between two samples of the energy profile (0.1 s at 1 kHz).
const PROFILE_EVERY: usize = 100;

/// Everything a traverse needs besides the course, the map and the policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraverseSettings {
    /// Torso static friction of the ground (the dynamic one is 0.85 of it).
    pub mu_s: f64,
    /// Seed of the start perturbation.
    pub seed: u64,
    /// Gravity, m/s^2 (lunar).
    pub gravity_mps2: f64,
    /// Solver substeps per 1 ms step (default 2: the sliding grid's setting, the finer of
    /// the two modes').
    pub substeps: usize,
    /// The walker (the reference preset, following the plane of its feet with a 0.3 s time
    /// constant).
    pub walk: WalkParams,
    /// The slider (steering to the fall line with a gain of 1 per rad).
    pub slide: SlideParams,
    /// The transitions.
    pub transition: TransitionParams,
    /// The adaptive policy.
    pub adaptive: AdaptiveSettings,
    /// Transition costs as the adaptive and oracle policies reckon them.
    pub costs: TransitionCosts,
    /// Torso friction the adaptive policy assumes until it has slid (default 0.6, the
    /// middle of the study's range).
    pub prior_mu_s: f64,
    /// Where along the path the robot starts, m (default 0.6: its trunk clear of the rim).
    pub start_m: f64,
    /// The traverse ends this far before the end of the path, m (default 0.6).
    pub end_margin_m: f64,
    /// Time between two decisions of a policy, s (default 0.1).
    pub decision_period_s: f64,
    /// Simulated time allowed, s (default 600).
    pub time_limit_s: f64,
}

impl TraverseSettings {
    /// The defaults at torso friction `mu_s` and `seed`.
    pub fn new(mu_s: f64, seed: u64) -> Self {
        Self {
            mu_s,
            seed,
            gravity_mps2: LUNAR_GRAVITY,
            substeps: 2,
            walk: WalkParams {
                terrain_tracking_s: 0.3,
                ..WalkParams::preset(WalkPreset::Reference)
            },
            slide: SlideParams {
                steer_gain_per_rad: 1.0,
                ..SlideParams::default()
            },
            transition: TransitionParams::default(),
            adaptive: AdaptiveSettings::default(),
            costs: TransitionCosts::default(),
            prior_mu_s: 0.6,
            start_m: 0.6,
            end_margin_m: 0.6,
            decision_period_s: 0.1,
            time_limit_s: 600.0,
        }
    }

    fn scenario(&self) -> Result<Scenario, StudyError> {
        Ok(Scenario::new(ScenarioConfig {
            mu_s: self.mu_s,
            gravity_mps2: self.gravity_mps2,
            substeps: self.substeps,
            seed: self.seed,
            ..ScenarioConfig::default()
        })?)
    }
}

/// The per-step signals a traverse keeps.
#[derive(Default)]
struct Trace {
    time: Vec<f64>,
    tau: Vec<[f64; NUM_JOINTS]>,
    qdot: Vec<[f64; NUM_JOINTS]>,
    arclength: Vec<f64>,
}

impl Trace {
    fn push(&mut self, obs: &Observation, arclength: f64) {
        self.time.push(obs.time);
        self.tau.push(obs.joints.tau);
        self.qdot.push(obs.joints.qdot);
        self.arclength.push(arclength);
    }

    fn index(&self, t: f64) -> usize {
        self.time
            .partition_point(|&s| s < t)
            .min(self.time.len() - 1)
    }

    fn energy(&self, from: usize, to: usize) -> Result<f64, StudyError> {
        if to <= from {
            return Ok(0.0);
        }
        joint_energy(
            &self.time[from..=to],
            &self.tau[from..=to],
            &self.qdot[from..=to],
        )
        .map_err(|e| StudyError::Output {
            what: "traverse energy".into(),
            message: e.to_string(),
        })
    }
}

/// How the policy picks the mode.
enum Decider {
    Fixed(LocomotionMode),
    Adaptive(AdaptivePolicy, Box<Estimator>),
    /// The plan and the furthest segment reached: the plan only moves forward, so that a
    /// manoeuvre which shifts the trunk back across a segment's start (standing up moves it
    /// a few centimetres uphill) does not undo the change it has just made.
    Oracle(OraclePlan, usize),
}

/// Runs `policy` over `course` with `settings`, deciding from `map`; logs every step to
/// `bag` (at its rate) when one is given.
pub fn run_traverse(
    model: &RobotModel,
    course: &Course,
    map: &LocomotionMap,
    policy: PolicyKind,
    settings: &TraverseSettings,
    mut bag: Option<&mut BagWriter>,
) -> Result<TraverseRecord, StudyError> {
    let scenario = settings.scenario()?;
    let model = &model.with_actuators(scenario.actuators());
    let weight = model.total_mass() * settings.gravity_mps2;
    let walk_speed = settings.walk.speed_mps;
    let start_point = course.at(settings.start_m);
    let start_slope_deg = start_point.slope_rad.to_degrees();
    let mut decider = match policy {
        PolicyKind::Walk => Decider::Fixed(LocomotionMode::Walk),
        PolicyKind::Slide => Decider::Fixed(LocomotionMode::Slide),
        PolicyKind::Adaptive => Decider::Adaptive(
            AdaptivePolicy::new(settings.adaptive, settings.costs, weight, walk_speed),
            Box::new(Estimator::new(
                model,
                settings.gravity_mps2,
                settings.prior_mu_s,
                2.0 / settings.slide.step_frequency_hz,
            )),
        ),
        PolicyKind::Oracle => Decider::Oracle(
            OraclePlan::plan(
                course,
                map,
                &settings.costs,
                settings.mu_s,
                weight,
                walk_speed,
            ),
            0,
        ),
    };
    let start_mode = match &decider {
        Decider::Fixed(mode) => *mode,
        Decider::Adaptive(..) => {
            let cot = |m| mode_cot(map, m, start_slope_deg, settings.prior_mu_s, walk_speed);
            if cot(LocomotionMode::Walk) <= cot(LocomotionMode::Slide) {
                LocomotionMode::Walk
            } else {
                LocomotionMode::Slide
            }
        }
        Decider::Oracle(plan, _) => plan.modes[course.segment_at(settings.start_m)],
    };
    let mut switch = ModeSwitch::new(
        model,
        settings.walk.clone(),
        settings.slide.clone(),
        settings.transition.clone(),
        start_mode,
        start_point.slope_rad,
    )
    .map_err(|e| StudyError::Invalid {
        field: "traverse controllers",
        value: format!("{e}"),
        allowed: "controllers that can be built at the start of the course".into(),
    })?;
    let height = match start_mode {
        LocomotionMode::Walk => switch.standing_height(start_point.slope_rad) + 0.005,
        LocomotionMode::Slide => model.shell_depth_below_trunk(),
    };
    let joints = switch.start_joints().unwrap_or([0.0; NUM_JOINTS]);
    let mut start = StartState::on_ramp(0.0, height, joints);
    perturb(&mut start, settings.seed);
    start.joint_positions = model.clamp_to_limits(&start.joint_positions);
    let mut world = World::on_course(model, &scenario, course, settings.start_m, &start)?;

    let mut trace = Trace::default();
    let mut obs = world.observe();
    // Where the robot is on the path: located once per step, after it.
    let mut here = course.locate(&obs.base.position);
    let start_m = here.arclength;
    trace.push(&obs, start_m);
    let steps_per_decision = (settings.decision_period_s / world.time_step())
        .round()
        .max(1.0) as usize;
    let mut step = 0usize;
    let end_m = course.length() - settings.end_margin_m;
    let mut estimator_mu = None;
    let (status, failure) = loop {
        if let Some(reason) = diverged(&obs) {
            break (RunStatus::Diverged, Some(reason));
        }
        let up = obs.base.orientation * Vector3::z();
        let tilt = up.dot(&here.normal()).clamp(-1.0, 1.0).acos().to_degrees();
        if tilt > FALL_TILT_DEG {
            break (
                RunStatus::Fell,
                Some(format!(
                    "trunk tilted {tilt:.0} degrees from the surface normal at {:.2} m ({})",
                    here.arclength,
                    switch.activity().label()
                )),
            );
        }
        if obs.base.position.y.abs() > 0.5 * course.width() - 0.3 {
            break (
                RunStatus::Fell,
                Some(format!(
                    "left the course sideways at {:.2} m (y = {:.2} m)",
                    here.arclength, obs.base.position.y
                )),
            );
        }
        if here.arclength >= end_m {
            break (RunStatus::Ok, None);
        }
        if obs.time >= settings.time_limit_s {
            break (
                RunStatus::Timeout,
                Some(format!(
                    "reached {:.2} m of {end_m:.2} m in {} s",
                    here.arclength, settings.time_limit_s
                )),
            );
        }
        let activity = switch.activity();
        let estimates = match &mut decider {
            Decider::Adaptive(_, estimator) => {
                let slope = switch.slope_estimate(&obs);
                let estimates = estimator.update(&obs, slope, activity);
                estimator_mu = estimator.measured_mu_s();
                Some(estimates)
            }
            _ => None,
        };
        if step.is_multiple_of(steps_per_decision) {
            let current = match activity {
                Activity::Walk => Some(LocomotionMode::Walk),
                Activity::Slide => Some(LocomotionMode::Slide),
                Activity::LieDown | Activity::StandUp => None,
            };
            let in_mode = obs.time - switch.timeline().last().map_or(0.0, |s| s.start_s);
            let wanted = match (&mut decider, current, estimates) {
                (Decider::Fixed(mode), Some(_), _) => Some(*mode),
                (Decider::Oracle(plan, furthest), Some(_), _) => {
                    *furthest = (*furthest).max(course.segment_at(here.arclength));
                    Some(plan.modes[*furthest])
                }
                (Decider::Adaptive(policy, _), Some(mode), Some(estimates)) => {
                    Some(policy.decide(map, (mode, in_mode), &estimates, here.arclength - start_m))
                }
                _ => None,
            };
            if let Some(mode) = wanted {
                switch.request(mode);
            }
        }
        let tau = switch.update(&obs);
        world.apply(&tau);
        world.step();
        step += 1;
        obs = world.observe();
        if let Some(bag) = bag.as_deref_mut() {
            bag.record(&obs, &controller_state(&switch))?;
        }
        here = course.locate(&obs.base.position);
        trace.push(&obs, here.arclength);
    };
    if let Some(message) = switch.failure() {
        // A handover that could not be built is the traverse's failure, if nothing worse.
        if status == RunStatus::Ok {
            return Err(StudyError::Invalid {
                field: "traverse",
                value: message.to_string(),
                allowed: "transitions that can be built".into(),
            });
        }
    }
    switch.close(obs.time);
    build_record(
        policy,
        course,
        settings,
        model.total_mass(),
        &trace,
        &switch,
        (status, failure),
        estimator_mu,
    )
}

fn controller_state(switch: &ModeSwitch) -> ControllerStateMsg {
    let telemetry = switch.telemetry();
    ControllerStateMsg {
        mode: switch.activity().label().into(),
        measuring: true,
        gait_phase: telemetry.gait_phase.map_or(vec![-1.0; 4], |p| p.to_vec()),
        mpc_solve_time_ms: telemetry.mpc_solve_time_ms,
        mpc_status: telemetry.mpc_status.to_string(),
        ..ControllerStateMsg::default()
    }
}

/// The record of a finished traverse: energy over the whole and per span, the timeline, the
/// energy profile.
#[allow(clippy::too_many_arguments)]
fn build_record(
    policy: PolicyKind,
    course: &Course,
    settings: &TraverseSettings,
    mass: f64,
    trace: &Trace,
    switch: &ModeSwitch,
    (status, failure): (RunStatus, Option<String>),
    mu_s_estimate: Option<f64>,
) -> Result<TraverseRecord, StudyError> {
    let last = trace.time.len() - 1;
    let energy = trace.energy(0, last)?;
    let mut timeline = Vec::new();
    for span in switch.timeline() {
        let from = trace.index(span.start_s);
        let to = trace.index(span.end_s.unwrap_or(trace.time[last]));
        let timed_out: Vec<&str> = span
            .phases
            .iter()
            .filter(|p| p.timed_out)
            .map(|p| p.name)
            .collect();
        let outcome = if !span.activity.is_transition() {
            String::new()
        } else if span.phases.is_empty() {
            "interrupted".into()
        } else if timed_out.is_empty() {
            "completed".into()
        } else {
            format!("completed; timed out: {}", timed_out.join(", "))
        };
        timeline.push(TimelineEntry {
            activity: span.activity.label().into(),
            start_m: trace.arclength[from],
            end_m: trace.arclength[to],
            start_s: trace.time[from],
            duration_s: trace.time[to] - trace.time[from],
            energy_j: trace.energy(from, to)?,
            slope_estimate_deg: span.slope_estimate_rad.to_degrees(),
            outcome,
        });
    }
    let mut energy_profile = vec![EnergySample {
        arclength_m: trace.arclength[0],
        energy_j: 0.0,
    }];
    let mut cumulative = 0.0;
    let mut k = 0;
    while k < last {
        let next = (k + PROFILE_EVERY).min(last);
        cumulative += trace.energy(k, next)?;
        energy_profile.push(EnergySample {
            arclength_m: trace.arclength[next],
            energy_j: cumulative,
        });
        k = next;
    }
    let distance = trace.arclength[last] - trace.arclength[0];
    let transitions: Vec<&TimelineEntry> = timeline
        .iter()
        .filter(|e| e.activity == "lie-down" || e.activity == "stand-up")
        .collect();
    let cot = if status == RunStatus::Ok {
        cost_of_transport(energy, mass, settings.gravity_mps2, distance)
    } else {
        None
    };
    Ok(TraverseRecord {
        policy,
        course: course.profile().name.clone(),
        mu_s: settings.mu_s,
        seed: settings.seed,
        status,
        failure,
        energy_j: energy,
        distance_m: distance,
        duration_s: trace.time[last] - trace.time[0],
        cot,
        transitions: transitions.len(),
        transition_energy_j: transitions.iter().map(|e| e.energy_j).sum(),
        mu_s_estimate,
        timeline,
        energy_profile,
    })
}

/// The metadata of a traverse's bag: the settings, the policy and the course.
pub fn bag_metadata(
    course: &Course,
    policy: PolicyKind,
    settings: &TraverseSettings,
) -> Result<BTreeMap<String, String>, StudyError> {
    let serialise = |what: &'static str, value: Result<String, serde_json::Error>| {
        value.map_err(|e| StudyError::Serialise {
            what,
            message: e.to_string(),
        })
    };
    Ok(BTreeMap::from([
        (
            "glissade.traverse.settings".to_string(),
            serialise("the traverse settings", serde_json::to_string(settings))?,
        ),
        (
            "glissade.traverse.profile".to_string(),
            serialise("the profile", serde_json::to_string(course.profile()))?,
        ),
        (
            "glissade.traverse.policy".to_string(),
            policy.label().to_string(),
        ),
    ]))
}

/// Runs each of `policies` over `course` with `settings`, side by side on the available
/// cores; the records come back in the order of `policies`.
pub fn run_policies(
    model: &RobotModel,
    course: &Course,
    map: &LocomotionMap,
    policies: &[PolicyKind],
    settings: &TraverseSettings,
) -> Result<Vec<TraverseRecord>, StudyError> {
    use rayon::prelude::*;
    policies
        .par_iter()
        .map(|&policy| run_traverse(model, course, map, policy, settings, None))
        .collect()
}

//! A run in either mode: both controllers built behind the controller switch, the nominal
//! start pose of the selected mode, and the episode runner.

use glissade_control::Controller;
use glissade_control::slide::{SlideController, SlideParams};
use glissade_control::switch::{ControllerSwitch, LocomotionMode};
use glissade_control::walk::{WalkController, WalkParams};
use glissade_sim::{RobotModel, Scenario, StartState};

use std::collections::BTreeMap;
use std::path::Path;

use glissade_sim::bag::BagWriter;

use crate::episode::{Episode, EpisodeSpec, perturb, run_episode, run_episode_logged};
use crate::run_record::Mode;

/// The controllers' parameters.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControllerParams {
    /// The walker's.
    pub walk: WalkParams,
    /// The slider's.
    pub slide: SlideParams,
}

impl From<Mode> for LocomotionMode {
    fn from(mode: Mode) -> Self {
        match mode {
            Mode::Walk => LocomotionMode::Walk,
            Mode::Slide | Mode::SlideGranular => LocomotionMode::Slide,
        }
    }
}

/// Builds the switch with both controllers, `mode` active.
pub fn controller_switch(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    mode: Mode,
) -> anyhow::Result<ControllerSwitch> {
    let walk = WalkController::new(model, params.walk.clone(), scenario.slope_rad())?;
    let slide = SlideController::new(model, params.slide.clone())?;
    Ok(ControllerSwitch::new(walk, slide, mode.into()))
}

/// The nominal start of `mode`, perturbed by the scenario's seed. Sliding: lying on the shell,
/// touching the ramp (a drop would break the static contact). Walking: standing at the
/// slope's height, feet 5 mm above the ramp.
pub fn nominal_start(
    model: &RobotModel,
    switch: &ControllerSwitch,
    scenario: &Scenario,
) -> StartState {
    let mut start = match switch.active() {
        LocomotionMode::Slide => StartState::on_ramp(
            0.0,
            model.shell_depth_below_trunk(),
            switch.slide().start_joints(),
        ),
        LocomotionMode::Walk => {
            let height = switch.walk().start_height(scenario.slope_rad()) + 0.005;
            StartState::on_ramp(0.0, height, switch.walk().start_joints())
        }
    };
    perturb(&mut start, scenario.seed());
    start.joint_positions = model.clamp_to_limits(&start.joint_positions);
    start
}

/// Runs `mode` on `scenario` over the default protocol (2 m).
pub fn run_mode(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    mode: Mode,
) -> anyhow::Result<Episode> {
    let speed = match mode {
        Mode::Walk => params.walk.speed_mps,
        Mode::Slide | Mode::SlideGranular => params.slide.speed_mps,
    };
    run_mode_with(model, scenario, params, &EpisodeSpec::new(mode, speed))
}

/// Runs `spec.mode` on `scenario` with an explicit episode specification.
pub fn run_mode_with(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    spec: &EpisodeSpec,
) -> anyhow::Result<Episode> {
    run_mode_logged(model, scenario, params, spec, None)
}

/// Where and how often to log a run as a ROS 2 bag.
#[derive(Clone, Copy, Debug)]
pub struct BagLog<'a> {
    /// The `.mcap` file.
    pub path: &'a Path,
    /// Log one physics step in this many (1: every step).
    pub every: usize,
}

/// [`run_mode_with`], logging the run to a bag when `log` is given.
pub fn run_mode_logged(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    spec: &EpisodeSpec,
    log: Option<BagLog>,
) -> anyhow::Result<Episode> {
    let mut switch = controller_switch(model, scenario, params, spec.mode)?;
    let start = nominal_start(model, &switch, scenario);
    let controller: &mut dyn Controller = &mut switch;
    let Some(log) = log else {
        return Ok(run_episode(model, scenario, &start, controller, spec)?);
    };
    let mut metadata = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        metadata.insert(k.to_string(), v);
    };
    put("mode", format!("{:?}", spec.mode).to_lowercase());
    put("slope_deg", scenario.config().slope_deg.to_string());
    put("gravity_mps2", scenario.gravity().to_string());
    put("mass_kg", model.total_mass().to_string());
    put("mu_s", scenario.mu_s().to_string());
    put("mu_d", scenario.mu_d().to_string());
    put("seed", scenario.seed().to_string());
    put("time_step_s", scenario.time_step().to_string());
    put("log_every_steps", log.every.to_string());
    let mut bag = BagWriter::create(log.path, &metadata, log.every)?;
    let episode = run_episode_logged(model, scenario, &start, controller, spec, Some(&mut bag))?;
    bag.finish()?;
    Ok(episode)
}

/// A sliding run with `params` and the default protocol.
pub fn run_slide(
    model: &RobotModel,
    scenario: &Scenario,
    params: SlideParams,
) -> anyhow::Result<Episode> {
    run_mode(
        model,
        scenario,
        &ControllerParams {
            slide: params,
            ..ControllerParams::default()
        },
        Mode::Slide,
    )
}

/// A walking run with `params` and the default protocol.
pub fn run_walk(
    model: &RobotModel,
    scenario: &Scenario,
    params: WalkParams,
) -> anyhow::Result<Episode> {
    run_mode(
        model,
        scenario,
        &ControllerParams {
            walk: params,
            ..ControllerParams::default()
        },
        Mode::Walk,
    )
}

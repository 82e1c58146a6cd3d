//! A run on the rigid ramp in either mode: only the selected controller built behind the
//! controller switch, the mode's nominal start pose with the seeded perturbation, the
//! episode runner, and the ROS 2 bag when one is asked for.

use std::path::Path;

use glissade_control::slide::{SlideController, SlideParams};
use glissade_control::switch::ControllerSwitch;
use glissade_control::walk::{WalkController, WalkParams};
use glissade_model::{Mode, RobotModel, Scenario, StartState};
use glissade_sim::bag::BagWriter;

use crate::episode::{Episode, EpisodeSpec, run_episode};
use crate::error::StudyError;
use crate::perturbation::perturb;
use crate::run_config::{ControllerParams, RunConfig};

/// Where and how often to log a run as a ROS 2 bag.
#[derive(Clone, Copy, Debug)]
pub struct BagLog<'a> {
    /// The `.mcap` file.
    pub path: &'a Path,
    /// Log one physics step in this many (1: every step).
    pub every: usize,
}

/// The switch holding only `mode`'s controller, in charge, and the nominal start of that
/// mode perturbed by the scenario's seed. Sliding: lying on the shell, touching the ramp (a
/// drop would break the static contact). Walking: standing at the slope's height, feet 5 mm
/// above the ramp. A granular replay's source run is a slide.
pub fn prepare(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    mode: Mode,
) -> Result<(ControllerSwitch, StartState), StudyError> {
    // The controllers know the robot as the world simulates it, its actuators included.
    let model = &model.with_actuators(scenario.actuators());
    let (switch, mut start) = match mode {
        Mode::Walk => {
            let walk = WalkController::new(model, params.walk.clone(), scenario.slope_rad())?;
            let height = walk.start_height(scenario.slope_rad()) + 0.005;
            let start = StartState::on_ramp(0.0, height, walk.start_joints());
            (ControllerSwitch::walking(walk), start)
        }
        Mode::Slide | Mode::SlideGranular => {
            let slide = SlideController::new(model, params.slide.clone())?;
            let height = model.shell_depth_below_trunk();
            let start = StartState::on_ramp(0.0, height, slide.start_joints());
            (ControllerSwitch::sliding(slide), start)
        }
    };
    perturb(&mut start, scenario.seed());
    start.joint_positions = model.clamp_to_limits(&start.joint_positions);
    Ok((switch, start))
}

/// Runs `spec.mode` on `scenario` with `params`, logging the run to a bag when `log` is
/// given. The bag's metadata holds the whole [`RunConfig`].
pub fn run_rigid(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    spec: &EpisodeSpec,
    log: Option<BagLog>,
) -> Result<Episode, StudyError> {
    let (mut switch, start) = prepare(model, scenario, params, spec.mode)?;
    let spec = &EpisodeSpec {
        walker: (spec.mode == Mode::Walk).then_some(params.walker),
        ..*spec
    };
    let Some(log) = log else {
        return run_episode(model, scenario, &start, &mut switch, spec, None);
    };
    let config = RunConfig::new(scenario, spec, params, model.total_mass(), log.every);
    let mut bag = BagWriter::create(log.path, &config.to_metadata()?, log.every)?;
    let episode = run_episode(model, scenario, &start, &mut switch, spec, Some(&mut bag))?;
    bag.finish()?;
    Ok(episode)
}

/// Runs `mode` on `scenario` over the default protocol (2 m), at the speed `params` command.
pub fn run_mode(
    model: &RobotModel,
    scenario: &Scenario,
    params: &ControllerParams,
    mode: Mode,
) -> Result<Episode, StudyError> {
    let spec = EpisodeSpec::new(mode, params.speed_of(mode));
    run_rigid(model, scenario, params, &spec, None)
}

/// A sliding run with `params` over the default protocol.
pub fn run_slide(
    model: &RobotModel,
    scenario: &Scenario,
    params: SlideParams,
) -> Result<Episode, StudyError> {
    let params = ControllerParams {
        slide: params,
        ..ControllerParams::default()
    };
    run_mode(model, scenario, &params, Mode::Slide)
}

/// A walking run with `params` over the default protocol.
pub fn run_walk(
    model: &RobotModel,
    scenario: &Scenario,
    params: WalkParams,
) -> Result<Episode, StudyError> {
    let params = ControllerParams {
        walk: params,
        ..ControllerParams::default()
    };
    run_mode(model, scenario, &params, Mode::Walk)
}

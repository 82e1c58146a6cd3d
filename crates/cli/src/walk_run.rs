//! A walking run with the nominal start: standing on the ramp at the slope's height.

use glissade_control::walk::{WalkController, WalkParams};
use glissade_sim::{RobotModel, Scenario, StartState};

use crate::episode::{Episode, EpisodeSpec, perturb, run_episode};
use crate::run_record::Mode;

/// Runs the walking controller with `params` on `scenario`; the scenario's seed drives the
/// perturbation of the start pose.
pub fn run_walk(
    model: &RobotModel,
    scenario: &Scenario,
    params: WalkParams,
) -> anyhow::Result<Episode> {
    let mut controller = WalkController::new(model, params, scenario.slope_rad())?;
    let spec = EpisodeSpec::new(Mode::Walk, controller.params().speed_mps);
    let start = walk_start(model, &controller, scenario);
    Ok(run_episode(
        model,
        scenario,
        &start,
        &mut controller,
        &spec,
    )?)
}

/// The nominal standing start, perturbed by the scenario's seed: trunk parallel to the ramp,
/// feet 5 mm above it.
pub fn walk_start(
    model: &RobotModel,
    controller: &WalkController,
    scenario: &Scenario,
) -> StartState {
    let height = controller.start_height(scenario.slope_rad()) + 0.005;
    let mut start = StartState::on_ramp(0.0, height, controller.start_joints());
    perturb(&mut start, scenario.seed());
    start.joint_positions = model.clamp_to_limits(&start.joint_positions);
    start
}

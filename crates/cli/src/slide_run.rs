//! A sliding run with the nominal start: lying on the belly shell, in contact with the ramp.

use glissade_control::slide::{SlideController, SlideParams};
use glissade_sim::{RobotModel, Scenario, StartState};

use crate::episode::{Episode, EpisodeSpec, perturb, run_episode};
use crate::run_record::Mode;

/// Runs the sliding controller with `params` on `scenario`; the scenario's seed drives the
/// perturbation of the start pose.
pub fn run_slide(
    model: &RobotModel,
    scenario: &Scenario,
    params: SlideParams,
) -> anyhow::Result<Episode> {
    let mut controller = SlideController::new(model, params)?;
    let spec = EpisodeSpec::new(Mode::Slide, controller.params().speed_mps);
    let start = slide_start(model, &controller, scenario.seed());
    Ok(run_episode(
        model,
        scenario,
        &start,
        &mut controller,
        &spec,
    )?)
}

/// The nominal sliding start, perturbed by `seed`: trunk parallel to the ramp, shell
/// touching it (a drop would break the static contact), 1 m below the ramp's upper edge.
pub fn slide_start(model: &RobotModel, controller: &SlideController, seed: u64) -> StartState {
    let mut start = StartState::on_ramp(
        0.0,
        model.shell_depth_below_trunk(),
        controller.start_joints(),
    );
    perturb(&mut start, seed);
    start.joint_positions = model.clamp_to_limits(&start.joint_positions);
    start
}

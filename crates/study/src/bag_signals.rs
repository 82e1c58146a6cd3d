//! The signal table of a run rebuilt from its ROS 2 bag: the logged steps go through the run
//! log's window rule and row builder, exactly as the run's own log did, with the ramp and
//! gravity of the run configuration stored in the bag.

use glissade_cot::signals::Signals;
use glissade_model::{Ramp, RobotModel};
use glissade_sim::bag::{Bag, BagStep};
use nalgebra::Vector3;

use crate::error::StudyError;
use crate::run_config::RunConfig;
use crate::run_log::{RobotSample, WindowRecorder};

fn sample_of(step: &BagStep) -> RobotSample {
    RobotSample {
        time: step.time,
        q: step.q,
        qdot: step.qdot,
        tau: Some(step.tau),
        // The bag logs the motor torque; the joint losses are in the run's own log only.
        joint_losses: None,
        base_position: step.position,
        base_orientation: step.orientation,
        foot_force: step.foot_force,
        belly_contact: step.belly_force.norm() > 0.0,
    }
}

/// The measured window of `bag`, a run made with `config`, as a signal table.
pub fn signals_from_bag(
    model: &RobotModel,
    bag: &Bag,
    config: &RunConfig,
) -> Result<Signals, StudyError> {
    let scenario = config.scenario()?;
    let ramp = Ramp::new(scenario.slope_rad(), scenario.config().ramp_length_m);
    let gravity = Vector3::new(0.0, 0.0, -scenario.gravity());
    let mut window = WindowRecorder::new(model, gravity, ramp);
    for step in &bag.steps {
        window.push(sample_of(step), step.controller.measuring);
    }
    if !window.is_open() {
        return Err(glissade_cot::TableError::Empty { rows: 0 }.into());
    }
    Ok(window.finish().signals)
}

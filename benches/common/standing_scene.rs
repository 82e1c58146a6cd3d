//! The scene every physics-step measurement uses, shared by `benches/physics_step.rs` and
//! `examples/standing_steps.rs` (included with `#[path]`): the Aliengo standing on a 20
//! degree lunar ramp under a joint PD (kp 300, kd 8), settled for `SETTLE_STEPS` so that every
//! measured step has four foot contacts. `benches/mujoco/step.py` builds the same scene in
//! MuJoCo.

use glissade::model::{
    JointTorques, Leg, LegJoint, NUM_JOINTS, RobotModel, Scenario, ScenarioConfig, StartState,
};
use glissade::sim::World;

/// Steps run before any is measured.
pub const SETTLE_STEPS: usize = 2000;

/// The PD's target: hips at 0, thighs at 0.9 rad, knees at -1.8 rad.
pub fn standing_joints() -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        q[leg.joint_index(LegJoint::Hfe)] = 0.9;
        q[leg.joint_index(LegJoint::Kfe)] = -1.8;
    }
    q
}

/// The robot placed on the ramp at `substeps` solver substeps, not yet settled; an invalid
/// substep count is refused with the scenario's message.
pub fn standing_world(
    model: &RobotModel,
    substeps: usize,
    mass_matrix_every_substep: bool,
) -> Result<World, String> {
    let config = ScenarioConfig {
        slope_deg: 20.0,
        substeps,
        mass_matrix_every_substep,
        ..ScenarioConfig::default()
    };
    let scenario = Scenario::new(config).map_err(|e| e.to_string())?;
    let start = StartState::on_ramp(0.5, 0.342, standing_joints());
    World::new(model, &scenario, &start).map_err(|e| e.to_string())
}

/// Applies the PD torques towards `target` for the next step (the step itself is the caller's).
pub fn apply_pd(world: &mut World, target: &[f64; NUM_JOINTS]) {
    let o = world.observe();
    let tau = std::array::from_fn(|i| 300.0 * (target[i] - o.joints.q[i]) - 8.0 * o.joints.qdot[i]);
    world.apply(&JointTorques(tau));
}

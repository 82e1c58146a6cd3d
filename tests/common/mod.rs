//! Shared helpers of the acceptance tests: nominal poses and a joint PD that holds them.

#![allow(dead_code)]

use glissade::model::{
    JointTorques, Leg, LegJoint, NUM_JOINTS, Observation, RobotModel, Scenario, ScenarioConfig,
    StartState,
};
use glissade::sim::World;

/// Standing joint angles (foot under the hip, knee behind): the Aliengo home pose.
pub fn standing_joints() -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        q[leg.joint_index(LegJoint::Hfe)] = 0.9;
        q[leg.joint_index(LegJoint::Kfe)] = -1.8;
    }
    q
}

/// Legs folded above the hips, clear of the ground while the robot lies on its belly.
pub fn folded_joints() -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        q[leg.joint_index(LegJoint::Hfe)] = 2.6;
        q[leg.joint_index(LegJoint::Kfe)] = -2.6;
    }
    q
}

/// Height of the trunk origin above the ramp when standing on the foot spheres at home.
pub fn standing_height(model: &RobotModel) -> f64 {
    let q = standing_joints();
    let foot = model.leg(Leg::LF).foot_position(&[q[0], q[1], q[2]]);
    -foot.z + model.foot_radius()
}

/// Joint PD towards `target`.
pub fn hold(obs: &Observation, target: &[f64; NUM_JOINTS], kp: f64, kd: f64) -> JointTorques {
    JointTorques(std::array::from_fn(|i| {
        kp * (target[i] - obs.joints.q[i]) - kd * obs.joints.qdot[i]
    }))
}

/// A validated scenario from the defaults with `f` applied.
pub fn scenario(f: impl FnOnce(&mut ScenarioConfig)) -> Scenario {
    let mut c = ScenarioConfig::default();
    f(&mut c);
    Scenario::new(c).expect("test scenario is valid")
}

/// The robot standing on the ramp of `scenario`, 5 mm above its feet.
pub fn standing_world(model: &RobotModel, scenario: &Scenario) -> World {
    let start = StartState::on_ramp(0.5, standing_height(model) + 0.005, standing_joints());
    World::new(model, scenario, &start).expect("world builds")
}

/// The robot lying on its belly, legs folded, `speed` m/s downhill.
pub fn lying_world(model: &RobotModel, scenario: &Scenario, speed: f64) -> World {
    let mut start = StartState::on_ramp(
        0.5,
        model.shell_depth_below_trunk() + 0.002,
        folded_joints(),
    );
    start.base_velocity.x = speed;
    World::new(model, scenario, &start).expect("world builds")
}

/// Runs `world` for `seconds` under a stiff joint PD towards `target` (kp 300 N m/rad, kd 8
/// N m s/rad, the Unitree Gazebo thigh and knee gains).
pub fn run_holding(world: &mut World, target: &[f64; NUM_JOINTS], seconds: f64) {
    let steps = (seconds / world.time_step()).round() as usize;
    for _ in 0..steps {
        let obs = world.observe();
        world.apply(&hold(&obs, target, 300.0, 8.0));
        world.step();
    }
}

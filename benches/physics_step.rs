//! Speed of one physics step: the robot standing on a 20 degree lunar ramp under a joint PD
//! (what every walking and sliding run pays per millisecond of simulated time), with the
//! mass matrix built once per step (the default) and, for comparison, at every substep.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glissade::model::{
    JointTorques, Leg, LegJoint, NUM_JOINTS, RobotModel, Scenario, ScenarioConfig, StartState,
};
use glissade::sim::World;

fn standing_joints() -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        q[leg.joint_index(LegJoint::Hfe)] = 0.9;
        q[leg.joint_index(LegJoint::Kfe)] = -1.8;
    }
    q
}

fn pd_step(world: &mut World, target: &[f64; NUM_JOINTS]) {
    let o = world.observe();
    let tau = std::array::from_fn(|i| 300.0 * (target[i] - o.joints.q[i]) - 8.0 * o.joints.qdot[i]);
    world.apply(&JointTorques(tau));
    world.step();
}

fn physics_step(c: &mut Criterion) {
    let model = RobotModel::aliengo().expect("model");
    // The default (the mass matrix once per step) at 1, 2 and 4 substeps, and the mass
    // matrix built at every substep (the stock engine's way) where that differs.
    for (substeps, mass_matrix_every_substep) in
        [(1, false), (2, false), (2, true), (4, false), (4, true)]
    {
        let config = ScenarioConfig {
            slope_deg: 20.0,
            substeps,
            mass_matrix_every_substep,
            ..ScenarioConfig::default()
        };
        let scenario = Scenario::new(config).expect("scenario");
        let target = standing_joints();
        let start = StartState::on_ramp(0.5, 0.342, target);
        let mut world = World::new(&model, &scenario, &start).expect("world");
        // Warm up into the settled stance, so that every measured step sees four foot contacts.
        for _ in 0..2000 {
            pd_step(&mut world, &target);
        }
        let every = if mass_matrix_every_substep {
            "_mass_matrix_every_substep"
        } else {
            ""
        };
        let name = format!("physics_step_standing_20deg_{substeps}_substeps{every}");
        c.bench_function(&name, |b| b.iter(|| pd_step(&mut world, &target)));
    }
}

criterion_group!(benches, physics_step);
criterion_main!(benches);

//! Cost of the regolith: one physics step of the robot on the rigid ramp and on lunar
//! regolith, side by side in one invocation, for the two poses the study runs: lying on the
//! belly (the slide; the shell's hull presses the soil) and standing on four feet (the walk;
//! the shell is clear). The ratio is the regolith's price per simulated millisecond.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glissade::model::{
    JointTorques, Leg, LegJoint, NUM_JOINTS, RobotModel, Scenario, ScenarioConfig, StartState,
    TerrainKind,
};
use glissade::sim::World;

fn pose(hfe: f64, kfe: f64) -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        q[leg.joint_index(LegJoint::Hfe)] = hfe;
        q[leg.joint_index(LegJoint::Kfe)] = kfe;
    }
    q
}

fn pd_step(world: &mut World, target: &[f64; NUM_JOINTS]) {
    let o = world.observe();
    let tau = std::array::from_fn(|i| 300.0 * (target[i] - o.joints.q[i]) - 8.0 * o.joints.qdot[i]);
    world.apply(&JointTorques(tau));
    world.step();
}

fn regolith_step(c: &mut Criterion) {
    let model = RobotModel::aliengo().expect("model");
    let lying = pose(2.6, -2.6);
    let standing = pose(0.9, -1.8);
    for (what, target, height) in [
        ("lying", lying, model.shell_depth_below_trunk()),
        ("standing", standing, 0.342),
    ] {
        for terrain in [TerrainKind::Rigid, TerrainKind::Regolith] {
            let scenario = Scenario::new(ScenarioConfig {
                slope_deg: 10.0,
                terrain,
                ..ScenarioConfig::default()
            })
            .expect("scenario");
            let start = StartState::on_ramp(0.5, height, target);
            let mut world = World::new(&model, &scenario, &start).expect("world");
            // Settle first, so that every measured step sees the contacts of the pose.
            for _ in 0..2000 {
                pd_step(&mut world, &target);
            }
            let name = format!("step_{what}_10deg_{}", terrain.label());
            c.bench_function(&name, |b| b.iter(|| pd_step(&mut world, &target)));
        }
    }
}

criterion_group!(benches, regolith_step);
criterion_main!(benches);

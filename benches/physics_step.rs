//! Speed of one physics step: the robot standing on a 20 degree lunar ramp under a joint PD
//! (what every walking and sliding run pays per millisecond of simulated time), with the
//! mass matrix built once per step (the default) and, for comparison, at every substep.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glissade::model::{NUM_JOINTS, RobotModel};
use glissade::sim::World;

#[path = "common/standing_scene.rs"]
mod standing_scene;
use standing_scene::{SETTLE_STEPS, apply_pd, standing_joints, standing_world};

fn pd_step(world: &mut World, target: &[f64; NUM_JOINTS]) {
    apply_pd(world, target);
    world.step();
}

fn physics_step(c: &mut Criterion) {
    let model = RobotModel::aliengo().expect("model");
    let target = standing_joints();
    // The default (the mass matrix once per step) at 1, 2 and 4 substeps, and the mass
    // matrix built at every substep (the stock engine's way) where that differs.
    for (substeps, mass_matrix_every_substep) in
        [(1, false), (2, false), (2, true), (4, false), (4, true)]
    {
        let mut world =
            standing_world(&model, substeps, mass_matrix_every_substep).expect("standing scene");
        // Warm up into the settled stance, so that every measured step sees four foot contacts.
        for _ in 0..SETTLE_STEPS {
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

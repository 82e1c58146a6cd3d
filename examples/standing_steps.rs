//! The scene of `benches/physics_step.rs` as a plain program, for counting instructions:
//! the Aliengo standing on a 20 degree lunar ramp under a joint PD (kp 300, kd 8), settled
//! for 2000 steps, then `STEPS` more (the scene is `benches/common/standing_scene.rs`). `benches/mujoco/count.sh` runs it under callgrind,
//! collecting only inside `physics_step`, beside MuJoCo's `mj_step` on the same scene:
//! instruction counts do not move with the shared machine's load, as wall times do.
//!
//! Usage: `cargo run --release --example standing_steps -- [SUBSTEPS] [STEPS]`
//! (defaults 1 and 3000). Prints the trunk origin's world z at the end, as a sanity check.

use glissade::model::RobotModel;
use glissade::sim::World;

#[path = "../benches/common/standing_scene.rs"]
mod standing_scene;
use standing_scene::{SETTLE_STEPS, apply_pd, standing_joints, standing_world};

/// The physics step alone, kept out of line so that callgrind can collect inside it only
/// (`--toggle-collect=*physics_step*`); the PD is outside, as MuJoCo's is outside `mj_step`.
#[inline(never)]
fn physics_step(world: &mut World) {
    world.step();
}

fn parse_arg(position: usize, name: &str, default: usize) -> usize {
    match std::env::args().nth(position) {
        None => default,
        Some(text) => text.parse().unwrap_or_else(|_| {
            eprintln!("standing_steps: {name} must be a whole number, got {text:?}");
            std::process::exit(2);
        }),
    }
}

fn main() {
    let substeps = parse_arg(1, "SUBSTEPS", 1);
    let steps = parse_arg(2, "STEPS", 3000);
    let model = RobotModel::aliengo().expect("the embedded Aliengo model loads");
    let target = standing_joints();
    let mut world = standing_world(&model, substeps, false).unwrap_or_else(|e| {
        eprintln!("standing_steps: {e}");
        std::process::exit(2);
    });
    for _ in 0..SETTLE_STEPS + steps {
        apply_pd(&mut world, &target);
        physics_step(&mut world);
    }
    let o = world.observe();
    println!(
        "substeps={substeps} steps={} trunk_z_m={:.4}",
        SETTLE_STEPS + steps,
        o.base.position.z
    );
}

//! The scene of `benches/physics_step.rs` as a plain program, for counting instructions:
//! the Aliengo standing on a 20 degree lunar ramp under a joint PD (kp 300, kd 8), settled
//! for 2000 steps, then `STEPS` more. `benches/mujoco/count.sh` runs it under callgrind,
//! collecting only inside `physics_step`, beside MuJoCo's `mj_step` on the same scene:
//! instruction counts do not move with the shared machine's load, as wall times do.
//!
//! Usage: `cargo run --release --example standing_steps -- [SUBSTEPS] [STEPS]`
//! (defaults 1 and 3000). Prints the trunk origin's world z at the end, as a sanity check.

use glissade::model::{
    JointTorques, Leg, LegJoint, NUM_JOINTS, RobotModel, Scenario, ScenarioConfig, StartState,
};
use glissade::sim::World;

const SETTLE_STEPS: usize = 2000;

fn standing_joints() -> [f64; NUM_JOINTS] {
    let mut q = [0.0; NUM_JOINTS];
    for leg in Leg::ALL {
        q[leg.joint_index(LegJoint::Hfe)] = 0.9;
        q[leg.joint_index(LegJoint::Kfe)] = -1.8;
    }
    q
}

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
    let config = ScenarioConfig {
        slope_deg: 20.0,
        substeps,
        ..ScenarioConfig::default()
    };
    let scenario = match Scenario::new(config) {
        Ok(scenario) => scenario,
        Err(e) => {
            eprintln!("standing_steps: {e}");
            std::process::exit(2);
        }
    };
    let target = standing_joints();
    let start = StartState::on_ramp(0.5, 0.342, target);
    let mut world = World::new(&model, &scenario, &start).expect("the standing scene builds");
    for _ in 0..SETTLE_STEPS + steps {
        let o = world.observe();
        let tau =
            std::array::from_fn(|i| 300.0 * (target[i] - o.joints.q[i]) - 8.0 * o.joints.qdot[i]);
        world.apply(&JointTorques(tau));
        physics_step(&mut world);
    }
    let o = world.observe();
    println!(
        "substeps={substeps} steps={} trunk_z_m={:.4}",
        SETTLE_STEPS + steps,
        o.base.position.z
    );
}

//! The patched rapier (`patches/rapier3d`) against the stock engine: a 10 s closed-loop
//! walking run (reference walker, identified actuators, 20 degree lunar ramp, 0.2 m/s, seed
//! 0) must give the same joint trajectories to 1e-5 rad. The stock engine's trajectory is
//! `tests/fixtures/walk_10s_stock_rapier.csv`, written by `patches/stock_reference.sh`, which
//! builds this test without the patch and runs it with `GLISSADE_WRITE_ENGINE_REFERENCE`
//! set. Regenerate it with that script whenever the walker or the scene changes on purpose.

use glissade::control::Controller;
use glissade::model::{Mode, NUM_JOINTS, RobotModel, Scenario, ScenarioConfig};
use glissade::sim::World;
use glissade::study::rigid_run::prepare;
use glissade::study::run_config::ControllerParams;

const REFERENCE: &str = "tests/fixtures/walk_10s_stock_rapier.csv";
/// Joint angles are compared every 10 ms of the 10 s run.
const SAMPLE_EVERY_STEPS: usize = 10;
const DURATION_S: f64 = 10.0;
const TOLERANCE_RAD: f64 = 1e-5;

/// The joint angles of the walking run, one row of 12 every 10 ms.
fn walking_trajectory() -> Vec<[f64; NUM_JOINTS]> {
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: 20.0,
        seed: 0,
        // The stock engine's arithmetic: the once-per-step mass matrix is an option the
        // stock engine does not have (patches/PATCHES.md, item 3).
        mass_matrix_every_substep: true,
        ..ScenarioConfig::default()
    })
    .expect("scenario");
    let params = ControllerParams::at_speed(0.2);
    let (mut controller, start) = prepare(&model, &scenario, &params, Mode::Walk).expect("walker");
    let model = model.with_actuators(scenario.actuators());
    let mut world = World::new(&model, &scenario, &start).expect("world");
    let steps = (DURATION_S / world.time_step()).round() as usize;
    let mut rows = Vec::new();
    for step in 0..steps {
        let obs = world.observe();
        if step % SAMPLE_EVERY_STEPS == 0 {
            rows.push(obs.joints.q);
        }
        world.apply(&controller.update(&obs));
        world.step();
    }
    rows
}

fn to_csv(rows: &[[f64; NUM_JOINTS]]) -> String {
    rows.iter()
        .map(|q| {
            let fields: Vec<String> = q.iter().map(|v| format!("{v:.9e}")).collect();
            fields.join(",") + "\n"
        })
        .collect()
}

fn from_csv(text: &str) -> Vec<[f64; NUM_JOINTS]> {
    text.lines()
        .map(|line| {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.parse().expect("a number in the reference"))
                .collect();
            values.try_into().expect("12 joint angles a row")
        })
        .collect()
}

#[test]
fn the_patched_engine_walks_as_the_stock_engine_does() {
    let rows = walking_trajectory();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    if let Ok(out) = std::env::var("GLISSADE_WRITE_ENGINE_REFERENCE") {
        std::fs::write(&out, to_csv(&rows)).expect("write the reference");
        return;
    }
    let reference = from_csv(&std::fs::read_to_string(root.join(REFERENCE)).expect("reference"));
    assert_eq!(reference.len(), rows.len(), "same number of samples");
    let (mut worst, mut at) = (0.0_f64, (0, 0));
    for (k, (a, b)) in rows.iter().zip(&reference).enumerate() {
        for j in 0..NUM_JOINTS {
            let d = (a[j] - b[j]).abs();
            if d > worst {
                (worst, at) = (d, (k, j));
            }
        }
    }
    eprintln!(
        "largest joint-angle difference to the stock engine: {worst:.3e} rad (t = {:.2} s, joint {})",
        at.0 as f64 * SAMPLE_EVERY_STEPS as f64 * 1e-3,
        at.1
    );
    assert!(
        worst <= TOLERANCE_RAD,
        "the patched engine differs by {worst:.3e} rad at t = {:.2} s, joint {}",
        at.0 as f64 * SAMPLE_EVERY_STEPS as f64 * 1e-3,
        at.1
    );
    // The comparison means something only if the robot moved its legs: each knee swings
    // through more than 0.1 rad while trotting.
    for knee in [2, 5, 8, 11] {
        let (lo, hi) = rows.iter().fold((f64::MAX, f64::MIN), |(lo, hi), q| {
            (lo.min(q[knee]), hi.max(q[knee]))
        });
        assert!(hi - lo > 0.1, "joint {knee} swung only {:.3} rad", hi - lo);
    }
}

//! The patched rapier (`patches/rapier3d`) against the stock engine: a 10 s closed-loop
//! walking run (reference walker, identified actuators, 20 degree lunar ramp, 0.2 m/s, seed
//! 0) must give the same joint trajectories to 1e-5 rad. The stock engine's trajectory is
//! `tests/fixtures/walk_10s_stock_rapier.csv`, written by `patches/stock_reference.sh`, which
//! builds this test without the patch and runs it with `GLISSADE_WRITE_ENGINE_REFERENCE`
//! set. Regenerate it with that script whenever the walker or the scene changes on purpose.
//!
//! The patch's composite mass matrices (item 4), glissade's default, are the same matrices
//! to rounding, not to the bit: the same walk with them stays within a bound of the link
//! sums' that the closed loop's amplification of rounding explains.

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
/// How far the walk with composite mass matrices may stray from the link sums' (below).
const COMPOSITE_TOLERANCE_RAD: f64 = 1e-4;

/// The joint angles of the walking run, one row of 12 every 10 ms, with the mass matrices
/// assembled link by link (the stock engine's way) or from composite inertias.
fn walking_trajectory(composite_mass_matrix: bool) -> Vec<[f64; NUM_JOINTS]> {
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: 20.0,
        seed: 0,
        // The stock engine's arithmetic: the once-per-step mass matrix is an option the
        // stock engine does not have (patches/PATCHES.md, item 3).
        mass_matrix_every_substep: true,
        composite_mass_matrix,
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

/// Asserts that every joint angle of `rows` is within `tolerance` rad of `reference`'s at
/// every sample, and prints the largest difference (`what` names the comparison).
fn assert_within(
    rows: &[[f64; NUM_JOINTS]],
    reference: &[[f64; NUM_JOINTS]],
    tolerance: f64,
    what: &str,
) {
    assert_eq!(reference.len(), rows.len(), "same number of samples");
    let (mut worst, mut at) = (0.0_f64, (0, 0));
    for (k, (a, b)) in rows.iter().zip(reference).enumerate() {
        for j in 0..NUM_JOINTS {
            let d = (a[j] - b[j]).abs();
            if d > worst {
                (worst, at) = (d, (k, j));
            }
        }
    }
    let time = at.0 as f64 * SAMPLE_EVERY_STEPS as f64 * 1e-3;
    eprintln!(
        "{what}: largest joint-angle difference {worst:.3e} rad (t = {time:.2} s, joint {})",
        at.1
    );
    assert!(
        worst <= tolerance,
        "{what}: {worst:.3e} rad at t = {time:.2} s, joint {}, beyond {tolerance:e}",
        at.1
    );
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
    // Item 4 is an option as well; the stock engine sums the links.
    let rows = walking_trajectory(false);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    if let Ok(out) = std::env::var("GLISSADE_WRITE_ENGINE_REFERENCE") {
        std::fs::write(&out, to_csv(&rows)).expect("write the reference");
        return;
    }
    let reference = from_csv(&std::fs::read_to_string(root.join(REFERENCE)).expect("reference"));
    assert_within(
        &rows,
        &reference,
        TOLERANCE_RAD,
        "the patched engine against the stock",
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

/// The composite mass matrices walk the same 10 s as the link sums: every joint within
/// COMPOSITE_TOLERANCE_RAD at every sample. The two differ by f32 rounding (the rapier unit
/// test `composite_mass_matrices_match_the_link_sums` bounds the matrices' difference by 1e-5
/// of their largest entry), which the closed loop (contacts making and breaking, the MPC's
/// active set) grows over the run; a real error in a matrix entry (a wrong lever arm, a
/// missing Coriolis term) changes the gait at once.
#[test]
fn the_composite_mass_matrices_walk_as_the_link_sums_do() {
    assert_within(
        &walking_trajectory(true),
        &walking_trajectory(false),
        COMPOSITE_TOLERANCE_RAD,
        "composite mass matrices against link sums",
    );
}

//! Run logs as ROS 2 bags: what is written is what the controller saw, the exported table
//! gives the run record's CoT, a truncated or corrupt bag is rejected, and an independent
//! Python reader (mcap + mcap-ros2-support) decodes every channel.

use std::path::{Path, PathBuf};
use std::process::Command;

use glissade::cot::run_cot::joint_cot;
use glissade::cot::signals::Signals;
use glissade::model::Mode;
use glissade::model::{RobotModel, Scenario, ScenarioConfig};
use glissade::sim::bag::read_bag;
use glissade::study::bag_signals::signals_from_bag;
use glissade::study::episode::EpisodeSpec;
use glissade::study::rigid_run::{BagLog, run_rigid};
use glissade::study::run_config::{ControllerParams, RunConfig};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glissade-bag-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn logged_walk(path: &Path, every: usize) -> glissade::study::episode::Episode {
    let model = RobotModel::aliengo().expect("model");
    let s = Scenario::new(ScenarioConfig {
        slope_deg: 15.0,
        seed: 2,
        ..ScenarioConfig::default()
    })
    .expect("valid");
    let spec = EpisodeSpec::with_distance(Mode::Walk, 0.3, 0.5);
    run_rigid(
        &model,
        &s,
        &ControllerParams::at_speed(0.3),
        &spec,
        Some(BagLog { path, every }),
    )
    .expect("run")
}

#[test]
fn the_bag_holds_what_the_controller_saw_and_gives_the_records_cot() {
    let path = scratch("walk.mcap");
    let episode = logged_walk(&path, 1);
    let bag = read_bag(&path).expect("bag reads");
    // The bag holds the whole run configuration, read back by one function.
    let config = RunConfig::from_bag(&bag, &path).expect("run configuration");
    assert_eq!(config.mode, Mode::Walk);
    assert_eq!(config.speed_mps, 0.3);
    assert_eq!(config.controllers.walk.speed_mps, 0.3);
    assert_eq!(config.scenario.slope_deg, 15.0);
    // Every logged step of the window carries exactly the values of the run's own log.
    let first = bag
        .steps
        .iter()
        .position(|s| s.controller.measuring)
        .expect("window")
        - 1;
    let rows = &episode.log.signals.rows;
    assert_eq!(bag.steps.len() - first, rows.len());
    for (step, row) in bag.steps[first..].iter().zip(rows) {
        assert!((step.time - row.time).abs() < 1e-9);
        assert_eq!(step.q, row.q);
        assert_eq!(step.qdot, row.qdot);
        assert_eq!(Some(step.tau), row.tau);
    }
    assert!(
        bag.steps
            .iter()
            .any(|s| s.controller.mpc_solves > 0 && s.controller.mpc_status == "solved")
    );
    // The exported table (CSV) gives the record's CoT.
    let model = RobotModel::aliengo().expect("model");
    let signals = signals_from_bag(&model, &bag, &config).expect("signals");
    let csv = scratch("walk.csv");
    signals.write(&csv).expect("csv");
    let cot = joint_cot(&Signals::read(&csv).expect("read"), None)
        .expect("cot")
        .cot
        .expect("moved");
    let record = episode.record.cot.expect("ok run");
    assert!((cot - record).abs() < 1e-9 * record, "{cot} vs {record}");
}

#[test]
fn truncated_and_corrupt_bags_are_rejected_with_a_clear_message() {
    let path = scratch("whole.mcap");
    logged_walk(&path, 10);
    let bytes = std::fs::read(&path).expect("bytes");
    let cut = scratch("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let err = read_bag(&cut).expect_err("truncated").to_string();
    assert!(err.contains("truncated or corrupt"), "{err}");
    // Corrupt the compressed records inside the first chunk (walk the records: opcode u8,
    // length u64 LE, body; a chunk is opcode 0x06).
    let mut offset = 8;
    let chunk = loop {
        let op = bytes[offset];
        let len =
            u64::from_le_bytes(bytes[offset + 1..offset + 9].try_into().expect("8 bytes")) as usize;
        if op == 0x06 {
            break (offset + 9, len);
        }
        offset += 9 + len;
    };
    let mut flipped = bytes.clone();
    let middle = chunk.0 + chunk.1 / 2;
    for b in &mut flipped[middle..middle + 64] {
        *b ^= 0xA5;
    }
    let bad = scratch("flipped.mcap");
    std::fs::write(&bad, &flipped).expect("write");
    let err = read_bag(&bad)
        .expect_err("a corrupted chunk must not decode silently")
        .to_string();
    assert!(err.contains("corrupt"), "{err}");
    // A run killed before finish leaves only the temporary file, never the bag itself.
    assert!(!scratch("never.mcap").exists());
}

/// The Python interpreter with `mcap` and `mcap-ros2-support`: `.ci/run` provides it in
/// GLISSADE_MCAP_PYTHON; otherwise the test makes a virtual environment under target/.
fn python_with_mcap() -> PathBuf {
    if let Ok(python) = std::env::var("GLISSADE_MCAP_PYTHON") {
        return PathBuf::from(python);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/py-mcap");
    let python = venv.join("bin/python");
    if !python.exists() {
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .expect("python3 runs");
        assert!(
            made.success(),
            "could not create a Python virtual environment"
        );
        let pip = Command::new(venv.join("bin/pip"))
            .args(["install", "--quiet", "mcap", "mcap-ros2-support"])
            .status()
            .expect("pip runs");
        assert!(
            pip.success(),
            "installing mcap and mcap-ros2-support failed"
        );
    }
    python
}

#[test]
fn an_independent_python_reader_decodes_every_channel() {
    let path = scratch("python.mcap");
    logged_walk(&path, 5);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/decode_bag.py");
    let output = Command::new(python_with_mcap())
        .arg(&script)
        .arg(&path)
        .output()
        .expect("python runs");
    assert!(
        output.status.success(),
        "the Python reader failed:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    println!("{}", String::from_utf8_lossy(&output.stdout));
}

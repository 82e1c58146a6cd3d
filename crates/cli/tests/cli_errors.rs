//! The binary's answer to bad input: a message that names what to fix, exit code 2, and
//! nothing started or half-written.

use std::process::Command;

fn glissade(args: &[&str]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_glissade"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn bad_configuration_is_rejected_before_any_run() {
    let dir = std::env::temp_dir().join(format!("glissade-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let config = dir.join("bad.toml");
    let text = include_str!("../../../configs/sweep.toml")
        .replace("repetitions = 10", "repetitions = 10\nrepeats = 3");
    std::fs::write(&config, text).expect("write");
    let out = dir.join("out");
    let (code, stderr) = glissade(&[
        "sweep",
        "--config",
        config.to_str().expect("utf8"),
        "--out",
        out.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("repeats"), "{stderr}");
    assert!(
        !out.exists(),
        "nothing may be written for a rejected configuration"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_run_arguments_exit_with_code_two() {
    let (code, stderr) = glissade(&["run", "--mode", "slide", "--slope", "70"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("slope_deg") && stderr.contains("60"),
        "{stderr}"
    );
    let (code, stderr) = glissade(&["run", "--mode", "fly", "--slope", "5"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("fly"), "{stderr}");
    let (code, stderr) = glissade(&["cot", "/nonexistent/run.csv"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("/nonexistent/run.csv"), "{stderr}");
}

#[test]
fn bad_replay_arguments_exit_with_code_two_before_any_simulation() {
    let cache = std::env::temp_dir().join(format!("glissade-cli-replay-{}", std::process::id()));
    let cache_arg = cache.to_str().expect("utf8");
    // A particle larger than the bed allows is named, with its range, before the rigid run.
    let (code, stderr) = glissade(&[
        "replay",
        "--granular",
        "--slope",
        "5",
        "--particle-diameter",
        "0.5",
        "--cache",
        cache_arg,
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("particle_diameter") && stderr.contains("100 mm"),
        "{stderr}"
    );
    assert!(
        !cache.exists(),
        "no bed may be written for rejected options"
    );
    let (code, stderr) = glissade(&[
        "replay",
        "--granular",
        "--slope",
        "40",
        "--cache",
        cache_arg,
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("slope_deg"), "{stderr}");
    // Without --granular the command says what is missing; without a source as well.
    let (code, stderr) = glissade(&["replay", "--slope", "5"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--granular"), "{stderr}");
    let (code, stderr) = glissade(&["replay", "--granular", "--from", "/nonexistent/run.mcap"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("/nonexistent/run.mcap"), "{stderr}");
}

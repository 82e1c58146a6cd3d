//! The binary's answer to bad input: a message that names what to fix, exit code 2, and
//! nothing started or half-written.

mod common;

use common::glissade;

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

/// Every bad value of a numeric flag, negative ones included, is parsed and then rejected
/// with the field's name and range: exit code 2, and no file left in the output folder.
/// Long on purpose: one table of bad inputs, each checked the same way.
#[test]
fn each_bad_input_names_its_field_exits_two_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("glissade-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let path = |name: &str| dir.join(name).display().to_string();
    let (signals, log, out) = (path("run.csv"), path("run.mcap"), path("sweep"));
    let run = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = [
            "run",
            "--mode",
            "slide",
            "--signals",
            &signals,
            "--log",
            &log,
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (run(&["--slope", "-5"]), "slope_deg"),
        (run(&["--slope", "60"]), "slope_deg"),
        (run(&["--slope", "NaN"]), "slope_deg"),
        (run(&["--slope", "5", "--mu-s", "-1"]), "mu_s"),
        (run(&["--slope", "5", "--mu-s", "inf"]), "mu_s"),
        (run(&["--slope", "5", "--mu-s", "3"]), "mu_s"),
        (run(&["--slope", "5", "--speed", "-0.1"]), "speed_mps"),
        (run(&["--slope", "5", "--speed", "2"]), "speed_mps"),
        (run(&["--slope", "5", "--gravity", "1e9"]), "gravity_mps2"),
        (run(&["--slope", "5", "--gravity", "0"]), "gravity_mps2"),
        (run(&["--slope", "5", "--gravity", "-1.6"]), "gravity_mps2"),
        (
            ["sweep", "--quick", "--reps", "0", "--out", &out]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            "repetitions",
        ),
        (
            ["cot", &signals, "--window", "5:1"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            "--window",
        ),
        (
            ["cot", &signals, "--window", "-1:x"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            "--window",
        ),
    ];
    for (args, field) in &cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, stderr) = glissade(&refs);
        assert_eq!(code, 2, "{args:?}: exit {code}, {stderr}");
        assert!(
            stderr.contains(field),
            "{args:?}: `{stderr}` does not name `{field}`"
        );
        let left: Vec<_> = std::fs::read_dir(&dir)
            .expect("dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_traverse_arguments_exit_with_code_two_naming_what_to_fix() {
    let dir = std::env::temp_dir().join(format!("glissade-traverse-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let profile = dir.join("steep.toml");
    let text = include_str!("../../../configs/crater_wall.toml").replacen(
        "slope_deg = 35.0",
        "slope_deg = 50.0",
        1,
    );
    std::fs::write(&profile, text).expect("write");
    let profile = profile.to_str().expect("utf8");
    let (code, stderr) = glissade(&["traverse", "--profile", profile]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("segment 4") && stderr.contains("slope_deg = 50") && stderr.contains("45"),
        "{stderr}"
    );
    let (code, stderr) = glissade(&["traverse", "--mu-s", "3"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("mu_s"), "{stderr}");
    let (code, stderr) = glissade(&["traverse", "--map", "/nonexistent/sweep"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--map") && stderr.contains("conditions.csv"),
        "{stderr}"
    );
    let bag = dir.join("t.mcap");
    let (code, stderr) = glissade(&["traverse", "--log", bag.to_str().expect("utf8")]);
    assert_eq!(code, 2);
    assert!(stderr.contains("one --policy"), "{stderr}");
    assert!(!bag.exists());
    let (code, stderr) = glissade(&["traverse", "--policy", "fly"]);
    assert_eq!(code, 2);
    assert!(stderr.contains("fly"), "{stderr}");
    let _ = std::fs::remove_dir_all(dir);
}

//! `glissade traverse` end to end on a short course: one policy's record as one JSON object
//! with the run record's names, its ROS 2 bag and its figure written whole.

use std::process::Command;

#[test]
fn a_traverse_prints_its_record_and_writes_its_bag_and_figure() {
    let dir = std::env::temp_dir().join(format!("glissade-traverse-cmd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let profile = dir.join("short.toml");
    std::fs::write(
        &profile,
        "name = \"short\"\n[[segment]]\nslope_deg = 0.0\nlength_m = 1.5\n\n[[segment]]\nslope_deg = 10.0\nlength_m = 1.5\n",
    )
    .expect("profile");
    let bag = dir.join("walk.mcap");
    let figure = dir.join("walk.png");
    let path = |p: &std::path::Path| p.to_str().expect("utf8").to_string();
    let output = Command::new(env!("CARGO_BIN_EXE_glissade"))
        .args([
            "traverse",
            "--profile",
            &path(&profile),
            "--policy",
            "walk",
            "--log",
            &path(&bag),
            "--figure",
            &path(&figure),
            "--json",
        ])
        .output()
        .expect("binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let record: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("one JSON object");
    assert_eq!(record["policy"], "walk");
    assert_eq!(record["status"], "ok", "{record}");
    assert_eq!(record["course"], "short");
    let distance = record["distance_m"].as_f64().expect("distance");
    let energy = record["energy_j"].as_f64().expect("energy");
    let cot = record["cot"].as_f64().expect("cot");
    assert!(distance > 1.5 && energy > 0.0, "{record}");
    assert!(record["failure"].is_null());
    // CoT = E / (m g d) with the 25.5 kg robot (shell included) on the Moon.
    let implied_mass = energy / (cot * 1.625 * distance);
    assert!((implied_mass - 25.536).abs() < 0.01, "mass {implied_mass}");
    assert!(std::fs::metadata(&bag).expect("bag").len() > 10_000);
    for ext in ["png", "svg"] {
        let drawn = figure.with_extension(ext);
        assert!(std::fs::metadata(&drawn).expect("figure").len() > 1_000);
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

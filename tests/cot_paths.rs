//! The CoT stage on simulated runs: the signal table round-trips through CSV and Parquet to
//! the run record's numbers, the Cartesian reconstruction agrees with the joint path, and
//! broken tables are rejected naming the column and row.

use std::path::PathBuf;

use glissade::control::slide::SlideParams;
use glissade::control::walk::WalkParams;
use glissade::cot::TableError;
use glissade::cot::run_cot::{cartesian_cot, joint_cot};
use glissade::cot::signals::{Signals, read_frame, write_frame};
use glissade::model::{RobotModel, Scenario, ScenarioConfig};
use glissade::study::rigid_run::{run_slide, run_walk};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glissade-cot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn flat_slide() -> glissade::study::episode::Episode {
    let model = RobotModel::aliengo().expect("model");
    let s = Scenario::new(ScenarioConfig {
        mu_s: 0.4,
        seed: 4,
        ..ScenarioConfig::default()
    })
    .expect("valid");
    run_slide(&model, &s, SlideParams::default()).expect("run")
}

#[test]
fn signal_table_round_trips_to_the_run_record() {
    let episode = flat_slide();
    for name in ["slide.csv", "slide.parquet"] {
        let path = scratch(name);
        episode.log.signals.write(&path).expect("write");
        let back = Signals::read(&path).expect("read");
        assert_eq!(back.rows.len(), episode.log.signals.rows.len());
        let cot = joint_cot(&back, None).expect("cot");
        let r = &episode.record;
        assert!(
            (cot.energy_j - r.energy_j).abs() <= 1e-9 * r.energy_j,
            "{name}: {} vs {}",
            cot.energy_j,
            r.energy_j
        );
        assert!((cot.distance_m - r.distance_m).abs() < 1e-9);
        assert!(
            (cot.cot.expect("moved") - r.cot.expect("ok run")).abs() <= 1e-9 * r.cot.expect("ok")
        );
    }
}

#[test]
fn cartesian_and_joint_paths_agree_on_simulated_runs() {
    let model = RobotModel::aliengo().expect("model");
    let slide = flat_slide();
    let walk = run_walk(
        &model,
        &Scenario::new(ScenarioConfig {
            slope_deg: 20.0,
            seed: 4,
            ..ScenarioConfig::default()
        })
        .expect("valid"),
        WalkParams::default(),
    )
    .expect("run");
    for (label, episode) in [("slide", slide), ("walk", walk)] {
        let joint = joint_cot(&episode.log.signals, None)
            .expect("joint")
            .cot
            .expect("moved");
        let cartesian = cartesian_cot(&model, &episode.log.signals, None)
            .expect("cartesian")
            .cot
            .expect("moved");
        let difference = (cartesian - joint).abs() / joint;
        println!(
            "{label}: joint CoT {joint:.4}, Cartesian CoT {cartesian:.4}, difference {:.2} %",
            100.0 * difference
        );
        // Stated tolerance 6 %: the reconstruction neglects the coupling to the trunk's motion
        // and differentiates the 1 kHz velocities through foot impacts (measured 2.5 % sliding,
        // 4.6 % walking).
        assert!(difference < 0.06, "{label}: {joint} vs {cartesian}");
    }
}

#[test]
fn broken_tables_name_the_column_and_row() {
    let episode = flat_slide();
    let mut frame = episode.log.signals.to_frame().expect("frame");
    let missing = frame.drop("tau_RF_KFE_Nm").expect("drop");
    let err = Signals::from_frame(&missing).expect_err("missing column");
    assert!(
        matches!(&err, TableError::MissingColumn { column } if column == "tau_RF_KFE_Nm"),
        "{err}"
    );

    let mut time: Vec<f64> = episode.log.signals.rows.iter().map(|r| r.time).collect();
    time.swap(10, 11);
    frame
        .with_column(polars::prelude::Column::new("time_s".into(), time))
        .expect("replace");
    let err = Signals::from_frame(&frame).expect_err("time goes back");
    assert!(
        matches!(err, TableError::NonMonotonicTime { row: 11 }),
        "{err}"
    );

    let mut qdot: Vec<f64> = episode.log.signals.rows.iter().map(|r| r.qdot[0]).collect();
    qdot[7] = f64::NAN;
    let mut nan = episode.log.signals.to_frame().expect("frame");
    nan.with_column(polars::prelude::Column::new(
        "qdot_LF_HAA_radps".into(),
        qdot,
    ))
    .expect("replace");
    let path = scratch("nan.csv");
    write_frame(&mut nan, &path).expect("write");
    let err = Signals::from_frame(&read_frame(&path).expect("read")).expect_err("NaN");
    assert!(
        err.to_string().contains("qdot_LF_HAA_radps") && err.to_string().contains("row 7"),
        "{err}"
    );

    let empty = episode.log.signals.to_frame().expect("frame").head(Some(0));
    assert!(matches!(
        Signals::from_frame(&empty),
        Err(TableError::Empty { rows: 0 })
    ));
}

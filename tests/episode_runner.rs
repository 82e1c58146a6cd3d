//! The episode runner on real closed-loop sliding runs: its energy is the trapezoidal
//! integral of the logged signals, a run that fails is labelled, a slope steeper than the
//! dynamic friction angle slides with the legs held still, and the seed decides the run.

use glissade::control::slide::SlideParams;
use glissade::model::Mode;
use glissade::model::{RobotModel, Scenario, ScenarioConfig};
use glissade::study::episode::EpisodeSpec;
use glissade::study::rigid_run::{run_rigid, run_slide};
use glissade::study::run_config::ControllerParams;
use glissade::study::run_record::RunStatus;

fn scenario(slope_deg: f64, mu_s: f64, seed: u64) -> Scenario {
    Scenario::new(ScenarioConfig {
        slope_deg,
        mu_s,
        seed,
        ..ScenarioConfig::default()
    })
    .expect("valid")
}

/// Front legs held still with the feet lifted 5 cm clear of the ramp: no thrust at all.
fn legs_still() -> SlideParams {
    SlideParams {
        speed_mps: 0.0,
        reference_height_m: 0.04,
        ..SlideParams::default()
    }
}

#[test]
fn robot_slides_downhill_with_legs_still_when_the_slope_beats_dynamic_friction() {
    // mu_s 0.5, mu_d 0.425: tan 30 deg = 0.577 exceeds both, so the robot breaks away and slides.
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(30.0, 0.5, 1);
    let episode = run_slide(&model, &s, legs_still()).expect("run");
    let r = &episode.record;
    assert_eq!(r.status, RunStatus::Ok, "{r:?}");
    assert!(r.distance_m >= 2.0 && r.mean_speed_mps > 0.0);
    // Uniform acceleration a = g (sin - mu_d cos) from rest at t = 0; the window opens after
    // the 1 s settle, at x = a / 2, and closes 2 m further down: at sqrt(1 + 4 / a) s.
    let a = 1.625 * (30f64.to_radians().sin() - 0.425 * 30f64.to_radians().cos());
    let expected = (1.0 + 2.0 * 2.0 / a).sqrt() - 1.0;
    assert!(
        (r.duration_s - expected).abs() / expected < 0.05,
        "{} s vs {expected} s",
        r.duration_s
    );
    assert!(r.cot.is_some_and(|c| c.is_finite() && c >= 0.0));
}

#[test]
fn record_energy_is_the_trapezoidal_integral_of_the_logged_power() {
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(30.0, 0.5, 2);
    let episode = run_slide(&model, &s, legs_still()).expect("run");
    let rows = &episode.log.signals.rows;
    let mut energy = 0.0;
    for k in 1..rows.len() {
        let power = |j: usize| -> f64 {
            let tau = rows[j].tau.expect("a rigid run logs its motor torques");
            (0..12).map(|i| (tau[i] * rows[j].qdot[i]).abs()).sum()
        };
        energy += 0.5 * (power(k) + power(k - 1)) * (rows[k].time - rows[k - 1].time);
    }
    assert!(
        energy > 0.0,
        "the hold torques do work against the sliding legs' vibration"
    );
    assert!(
        (energy - episode.record.energy_j).abs() <= 1e-9 * energy,
        "{energy} vs {}",
        episode.record.energy_j
    );
    let mean_speed = episode.record.distance_m / episode.record.duration_s;
    assert!((mean_speed - episode.record.mean_speed_mps).abs() < 1e-12);
}

#[test]
fn a_run_that_cannot_cover_the_distance_times_out_without_a_cot() {
    // 5 degrees with mu_s 0.8 and the legs still: the robot never moves.
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(5.0, 0.8, 3);
    let params = ControllerParams {
        slide: legs_still(),
        ..ControllerParams::default()
    };
    let spec = EpisodeSpec {
        mode: Mode::Slide,
        speed: 0.0,
        distance: 2.0,
        timeout: 5.0,
        walker: None,
    };
    let episode = run_rigid(&model, &s, &params, &spec, None).expect("run");
    assert_eq!(episode.record.status, RunStatus::Timeout);
    assert_eq!(episode.record.cot, None);
    assert!(
        episode
            .record
            .failure
            .as_deref()
            .is_some_and(|f| f.contains("covered"))
    );
}

#[test]
fn the_seed_decides_the_run() {
    let model = RobotModel::aliengo().expect("model");
    let run = |seed| {
        run_slide(&model, &scenario(30.0, 0.5, seed), legs_still())
            .expect("run")
            .record
    };
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a, b, "same seed, same record");
    // The slide itself barely depends on the start pose; the legs' settling work does.
    assert_ne!(a.energy_j, c.energy_j, "another seed perturbs the start");
}

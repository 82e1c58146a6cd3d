//! The MPC walker in closed loop on the real physics, both presets (reference and
//! efficient) on the identified actuators: 20 s of trotting downhill at 0.1 and 0.3 m/s on
//! 0, 20 and 35 degree lunar ramps (foot friction 1.0) without falling, at the commanded
//! speed, straight, with the trunk parallel to the ramp.

use glissade::control::Controller;
use glissade::control::slide::SlideController;
use glissade::control::switch::{ControllerSwitch, LocomotionMode};
use glissade::control::walk::{WalkController, WalkPreset};
use glissade::model::Mode;
use glissade::model::{RobotModel, Scenario, ScenarioConfig, TerrainKind};
use glissade::sim::World;
use glissade::study::episode::EpisodeSpec;
use glissade::study::rigid_run::{prepare, run_rigid};
use glissade::study::run_config::ControllerParams;
use glissade::study::run_record::RunStatus;

fn ramp(slope_deg: f64) -> Scenario {
    // 12 m of ramp: 20 s at 0.3 m/s after the stand-up needs about 7 m.
    Scenario::new(ScenarioConfig {
        slope_deg,
        ramp_length_m: 12.0,
        seed: 5,
        // The study's walking step (README, "Physics fidelity").
        time_step_s: Mode::Walk.default_time_step_s(TerrainKind::Rigid),
        ..ScenarioConfig::default()
    })
    .expect("valid")
}

fn walk_for_twenty_seconds(preset: WalkPreset, slope_deg: f64, speed: f64) {
    let model = RobotModel::aliengo().expect("model");
    let params = ControllerParams::with_walker(preset, speed);
    // No distance goal: the window runs its full 20 s.
    let spec = EpisodeSpec {
        mode: Mode::Walk,
        speed,
        distance: f64::INFINITY,
        timeout: 20.0,
        walker: Some(preset),
    };
    let episode = run_rigid(&model, &ramp(slope_deg), &params, &spec, None).expect("run");
    let r = &episode.record;
    let label = format!("{preset} walker, {slope_deg} deg, {speed} m/s");
    assert_eq!(r.status, RunStatus::Timeout, "{label}: {r:?}");
    assert!(
        (r.duration_s - 20.0).abs() < 0.01,
        "{label}: walked {} s",
        r.duration_s
    );
    let speed_error = (r.mean_speed_mps - speed).abs() / speed;
    assert!(
        speed_error < 0.10,
        "{label}: mean speed {} m/s",
        r.mean_speed_mps
    );
    let lateral = episode
        .log
        .signals
        .rows
        .iter()
        .fold(0.0f64, |m, r| m.max(r.base_displacement.y.abs()));
    assert!(
        lateral < 0.10 * r.distance_m,
        "{label}: drifted {lateral} m over {} m",
        r.distance_m
    );
    let tilt = episode.log.tilt_deg.iter().fold(0.0f64, |m, &t| m.max(t));
    assert!(
        tilt < 10.0,
        "{label}: trunk {tilt} degrees off the ramp plane"
    );
    let mpc = r.mpc.as_ref().expect("walking runs report MPC statistics");
    assert!(mpc.solves > 1000 && mpc.failures == 0, "{label}: {mpc:?}");
    println!(
        "{label}: {:.4} m/s, drift {lateral:.4} m, tilt {tilt:.2} deg, {mpc:?}",
        r.mean_speed_mps
    );
}

#[test]
fn the_reference_walker_walks_on_level_ground() {
    walk_for_twenty_seconds(WalkPreset::Reference, 0.0, 0.1);
    walk_for_twenty_seconds(WalkPreset::Reference, 0.0, 0.3);
}

#[test]
fn the_reference_walker_walks_down_twenty_degrees() {
    walk_for_twenty_seconds(WalkPreset::Reference, 20.0, 0.1);
    walk_for_twenty_seconds(WalkPreset::Reference, 20.0, 0.3);
}

#[test]
fn the_reference_walker_walks_down_thirty_five_degrees() {
    walk_for_twenty_seconds(WalkPreset::Reference, 35.0, 0.1);
    walk_for_twenty_seconds(WalkPreset::Reference, 35.0, 0.3);
}

#[test]
fn the_efficient_walker_walks_on_level_ground() {
    walk_for_twenty_seconds(WalkPreset::Efficient, 0.0, 0.1);
    walk_for_twenty_seconds(WalkPreset::Efficient, 0.0, 0.3);
}

#[test]
fn the_efficient_walker_walks_down_twenty_degrees() {
    walk_for_twenty_seconds(WalkPreset::Efficient, 20.0, 0.1);
    walk_for_twenty_seconds(WalkPreset::Efficient, 20.0, 0.3);
}

#[test]
fn the_efficient_walker_walks_down_thirty_five_degrees() {
    walk_for_twenty_seconds(WalkPreset::Efficient, 35.0, 0.1);
    walk_for_twenty_seconds(WalkPreset::Efficient, 35.0, 0.3);
}

#[test]
fn the_switch_routes_exactly_the_selected_controllers_torques() {
    let model = RobotModel::aliengo().expect("model");
    let scenario = ramp(10.0);
    let params = ControllerParams::default();
    let (mut walker_only, start) = prepare(&model, &scenario, &params, Mode::Walk).expect("walker");
    // A run builds only its own controller: there is no slider to switch to.
    assert!(walker_only.select(LocomotionMode::Slide).is_err());
    assert_eq!(walker_only.active(), LocomotionMode::Walk);
    let world = World::new(&model, &scenario, &start).expect("world");
    let obs = world.observe();
    let build_walk =
        || WalkController::new(&model, params.walk.clone(), scenario.slope_rad()).expect("walk");
    let build_slide = || SlideController::new(&model, params.slide.clone()).expect("slide");
    let mut switch = ControllerSwitch::new(build_walk(), build_slide(), LocomotionMode::Walk);
    let mut walk = build_walk();
    assert_eq!(walker_only.update(&obs), walk.update(&obs));
    let (mut walk, mut slide) = (build_walk(), build_slide());
    assert_eq!(switch.update(&obs), walk.update(&obs));
    switch
        .select(LocomotionMode::Slide)
        .expect("the switch holds a slider");
    assert_eq!(switch.active(), LocomotionMode::Slide);
    assert_eq!(switch.update(&obs), slide.update(&obs));
    assert_ne!(
        walk.update(&obs),
        slide.update(&obs),
        "the two modes differ at this state"
    );
}

//! Static and dynamic friction on the ramp against the analytic block-on-incline solution:
//! a 24 kg box and the robot lying on its belly, mu_s 0.5, mu_d 0.425, lunar gravity.

mod common;

use common::{folded_joints, run_holding, scenario};
use glissade::model::{ActuatorPreset, RobotModel, Scenario, StartState};
use glissade::sim::World;
use glissade::sim::sliding_box::SlidingBox;
use nalgebra::Vector3;

const MU_S: f64 = 0.5;
const MU_D: f64 = 0.425;

fn ramp(slope_deg: f64) -> Scenario {
    scenario(|c| {
        c.slope_deg = slope_deg;
        c.mu_s = MU_S;
        c.mu_d = Some(MU_D);
    })
}

fn analytic_acceleration(s: &Scenario) -> f64 {
    let a = s.slope_rad();
    s.gravity() * (a.sin() - MU_D * a.cos())
}

/// The Aliengo trunk box (0.647 x 0.15 x 0.112 m) with the robot's mass rounded to 24 kg.
fn box_on(s: &Scenario, speed: f64) -> SlidingBox {
    SlidingBox::new(s, 24.0, Vector3::new(0.3235, 0.075, 0.056), speed)
}

fn run_box(b: &mut SlidingBox, seconds: f64) {
    for _ in 0..(seconds * 1000.0).round() as usize {
        b.step();
    }
}

/// Mean acceleration from the speed change over `seconds`, after a 0.5 s transient.
fn box_acceleration(s: &Scenario, speed: f64, seconds: f64) -> f64 {
    let mut b = box_on(s, speed);
    run_box(&mut b, 0.5);
    let v0 = b.speed_downhill();
    run_box(&mut b, seconds);
    (b.speed_downhill() - v0) / seconds
}

#[test]
fn box_at_rest_sticks_below_the_static_angle() {
    // tan 20 deg = 0.364 < mu_d; tan 25 deg = 0.466 lies between mu_d and mu_s.
    for slope in [20.0, 25.0] {
        let s = ramp(slope);
        let mut b = box_on(&s, 0.0);
        run_box(&mut b, 10.0);
        assert!(
            b.distance_downhill().abs() < 1e-3,
            "{slope} deg: drifted {} m",
            b.distance_downhill()
        );
    }
}

#[test]
fn moving_box_slides_with_the_dynamic_coefficient() {
    for slope in [25.0, 30.0, 40.0] {
        let s = ramp(slope);
        let expected = analytic_acceleration(&s);
        let measured = box_acceleration(&s, 0.2, 3.0);
        let error = (measured - expected).abs() / expected;
        assert!(
            error < 0.01,
            "{slope} deg: a = {measured} m/s^2, expected {expected} ({error:.4})"
        );
    }
}

#[test]
fn box_released_above_the_static_angle_slides() {
    // tan 30 deg = 0.577 > mu_s: the box breaks away from rest and then slides on mu_d.
    let s = ramp(30.0);
    let measured = box_acceleration(&s, 0.0, 3.0);
    let expected = analytic_acceleration(&s);
    assert!(
        (measured - expected).abs() / expected < 0.01,
        "a = {measured}, expected {expected}"
    );
}

fn lying_robot(model: &RobotModel, s: &Scenario, speed: f64) -> World {
    // Placed exactly on the surface: a drop would break the static contact at impact.
    let mut start = StartState::on_ramp(0.5, model.shell_depth_below_trunk(), folded_joints());
    start.base_velocity.x = speed;
    World::new(model, s, &start).expect("world builds")
}

fn along_ramp(world: &World) -> (f64, f64) {
    let o = world.observe();
    let ramp = world.ramp();
    (
        ramp.to_ramp(&o.base.position).x,
        ramp.to_ramp(&o.base.linear_velocity).x,
    )
}

/// Ideal joints on purpose: the test is about the torso's static friction, and the legs'
/// stiff hold (joint PD 300 / 8, explicit) against the identified joints' implicit Coulomb
/// friction and damping hunts in a small limit cycle (0.1-0.4 rad/s) that jiggles the robot
/// off its static contact (3 cm in 10 s at 20 degrees); with either loss alone it does not.
#[test]
fn robot_on_its_belly_sticks_from_rest_below_the_static_angle() {
    let model = RobotModel::aliengo().expect("model");
    for slope in [20.0, 25.0] {
        let s = scenario(|c| {
            c.slope_deg = slope;
            c.mu_s = MU_S;
            c.mu_d = Some(MU_D);
            c.actuators = ActuatorPreset::Ideal;
        });
        let mut w = lying_robot(&model, &s, 0.0);
        run_holding(&mut w, &folded_joints(), 0.5);
        let (x0, _) = along_ramp(&w);
        run_holding(&mut w, &folded_joints(), 10.0);
        let (x1, _) = along_ramp(&w);
        assert!((x1 - x0).abs() < 1e-3, "{slope} deg: drifted {} m", x1 - x0);
        let o = w.observe();
        assert!(
            o.belly.in_contact && o.feet.iter().all(|f| !f.in_contact),
            "only the belly touches"
        );
    }
}

#[test]
fn robot_on_its_belly_slides_with_the_dynamic_coefficient() {
    let model = RobotModel::aliengo().expect("model");
    let s = ramp(25.0);
    let mut w = lying_robot(&model, &s, 0.2);
    run_holding(&mut w, &folded_joints(), 0.5);
    let (_, v0) = along_ramp(&w);
    run_holding(&mut w, &folded_joints(), 3.0);
    let (_, v1) = along_ramp(&w);
    let measured = (v1 - v0) / 3.0;
    let expected = analytic_acceleration(&s);
    assert!(
        (measured - expected).abs() / expected < 0.01,
        "a = {measured}, expected {expected}"
    );
}

#[test]
fn base_velocity_is_the_time_derivative_of_the_base_position() {
    let model = RobotModel::aliengo().expect("model");
    let s = ramp(30.0);
    let mut w = lying_robot(&model, &s, 0.3);
    run_holding(&mut w, &folded_joints(), 0.5);
    let before = w.observe();
    run_holding(&mut w, &folded_joints(), 0.01);
    let after = w.observe();
    let fd = (after.base.position - before.base.position) / (after.time - before.time);
    let mean = 0.5 * (after.base.linear_velocity + before.base.linear_velocity);
    assert!(
        (fd - mean).norm() < 1e-3 * mean.norm().max(0.1),
        "fd {fd} vs {mean}"
    );
}

//! The course as ground: one triangle mesh that a sliding box crosses like the analytic
//! block, on a straight segment and over the rounded junctions, without snagging on a chord.

mod common;

use common::scenario;
use glissade::model::{Course, Profile, Scenario, Segment};
use glissade::sim::sliding_box::SlidingBox;
use nalgebra::Vector3;

const MU_S: f64 = 0.3;
const MU_D: f64 = 0.25;

fn friction() -> Scenario {
    scenario(|c| {
        c.mu_s = MU_S;
        c.mu_d = Some(MU_D);
    })
}

fn course(segments: &[(f64, f64)]) -> Course {
    Course::new(Profile {
        segments: segments
            .iter()
            .map(|&(slope_deg, length_m)| Segment {
                slope_deg,
                length_m,
            })
            .collect(),
        ..Profile::crater_wall()
    })
    .expect("valid profile")
}

/// A small 24 kg box: short next to the 1 m junction radius, so it follows the path as a
/// point mass would.
fn small_box(s: &Scenario, course: &Course, arclength: f64, speed: f64) -> SlidingBox {
    SlidingBox::on_course(
        s,
        course,
        arclength,
        24.0,
        Vector3::new(0.05, 0.1, 0.02),
        speed,
    )
}

#[test]
fn a_box_on_a_straight_segment_slides_as_on_the_ramp() {
    let s = friction();
    let course = course(&[(30.0, 10.0)]);
    let mut b = small_box(&s, &course, 1.0, 0.1);
    for _ in 0..500 {
        b.step();
    }
    let v0 = course.locate(&b.position());
    let speed0 = b.velocity().norm();
    for _ in 0..2000 {
        b.step();
    }
    let a_measured = (b.velocity().norm() - speed0) / 2.0;
    let slope = 30f64.to_radians();
    let a_analytic = s.gravity() * (slope.sin() - MU_D * slope.cos());
    assert!(
        (a_measured / a_analytic - 1.0).abs() < 0.01,
        "a = {a_measured} vs {a_analytic} m/s^2 (from s = {})",
        v0.arclength
    );
}

/// Point mass on the path: dv/dt = g sin(theta) - mu_d N / m with the normal force
/// N / m = g cos(theta) - v^2 kappa (kappa > 0 on a convex bend, where the slope steepens).
fn point_mass(course: &Course, s0: f64, v0: f64, g: f64, seconds: f64) -> (f64, f64) {
    let (mut s, mut v) = (s0, v0);
    let dt = 1e-4;
    let ds = 1e-4;
    for _ in 0..(seconds / dt).round() as usize {
        let theta = course.at(s).slope_rad;
        let kappa = (course.at(s + ds).slope_rad - course.at(s - ds).slope_rad) / (2.0 * ds);
        let normal = (g * theta.cos() - v * v * kappa).max(0.0);
        let a = g * theta.sin() - MU_D * normal;
        v += a * dt;
        s += v * dt;
    }
    (s, v)
}

#[test]
fn a_box_crosses_rounded_junctions_as_a_point_mass_on_the_path() {
    let s = friction();
    // Steepening (convex), then flattening (concave) bends, both at 1 m radius.
    let course = course(&[(20.0, 2.0), (40.0, 3.0), (15.0, 4.0)]);
    let start = 1.0;
    let mut b = small_box(&s, &course, start, 0.3);
    let mut previous_speed: f64 = 0.3;
    let mut largest_drop: f64 = 0.0;
    let seconds = 5.0;
    for _ in 0..(seconds * 1000.0) as usize {
        b.step();
        let speed = b.velocity().norm();
        largest_drop = largest_drop.max((previous_speed - speed) / speed);
        previous_speed = speed;
    }
    let reached = course.locate(&b.position());
    let (s_expected, v_expected) = point_mass(&course, start, 0.3, s.gravity(), seconds);
    assert!(
        reached.arclength > course.segment_start(2) + 0.3,
        "the box should be past the second bend: at {} m",
        reached.arclength
    );
    let v = b.velocity().norm();
    assert!(
        (v / v_expected - 1.0).abs() < 0.02,
        "speed {v} vs point mass {v_expected} m/s"
    );
    // The box is 10 cm long and rides its corners over the concave bend: 1.5 % of the path.
    assert!(
        (reached.arclength - s_expected).abs() < 0.015 * (s_expected - start),
        "at {} vs point mass {s_expected} m",
        reached.arclength
    );
    // A snag on a mesh edge stops a body: a loss of the order of its speed within a step.
    // What remains is physics: a rigid box entering the concave bend at 2.1 m/s must gain
    // the angular velocity v / R at once (the curvature jumps from 0 to 1 / R), which
    // costs it 1.4 % of its speed; the chords of the arcs cost at most 0.3 %.
    assert!(
        largest_drop < 0.02,
        "speed fell by {:.1} % in one step",
        100.0 * largest_drop
    );
}

//! The sliding gait in closed loop on the real physics: it advances on a flat ramp on its
//! belly at low and high torso friction, friction costs energy, and a lifted front foot
//! follows the trajectory generator.

use glissade::control::Controller;
use glissade::control::slide::SlideParams;
use glissade::model::Mode;
use glissade::model::{ActuatorPreset, Leg, LegJoint, RobotModel, Scenario, ScenarioConfig};
use glissade::sim::World;
use glissade::study::rigid_run::{prepare, run_slide};
use glissade::study::run_config::ControllerParams;
use glissade::study::run_record::RunStatus;

fn flat(mu_s: f64) -> Scenario {
    Scenario::new(ScenarioConfig {
        slope_deg: 0.0,
        mu_s,
        seed: 11,
        ..ScenarioConfig::default()
    })
    .expect("valid")
}

#[test]
fn advances_on_its_belly_on_a_flat_ramp_and_higher_friction_costs_more() {
    let model = RobotModel::aliengo().expect("model");
    let mut cots = Vec::new();
    for mu_s in [0.4, 0.8] {
        let episode = run_slide(&model, &flat(mu_s), SlideParams::default()).expect("run");
        let r = &episode.record;
        assert_eq!(r.status, RunStatus::Ok, "mu_s {mu_s}: {r:?}");
        assert!(
            r.mean_speed_mps > 0.05,
            "mu_s {mu_s}: mean speed {}",
            r.mean_speed_mps
        );
        let log = &episode.log;
        let on_belly =
            log.belly_contact.iter().filter(|&&c| c).count() as f64 / log.signals.rows.len() as f64;
        let mut gap = 0usize;
        let mut longest = 0usize;
        for &c in &log.belly_contact {
            gap = if c { 0 } else { gap + 1 };
            longest = longest.max(gap);
        }
        let max_tilt = log.tilt_deg.iter().fold(0.0f64, |m, &t| m.max(t));
        println!(
            "mu_s {mu_s}: v {:.3} m/s, CoT {:?}, on belly {on_belly:.3}, longest off {longest} ms, max tilt {max_tilt:.1} deg",
            r.mean_speed_mps, r.cot
        );
        // "On its belly": the shell carries the robot; the push makes it skip briefly.
        assert!(
            on_belly > 0.75,
            "mu_s {mu_s}: belly on the ramp only {on_belly:.2} of the time"
        );
        assert!(
            longest < 250,
            "mu_s {mu_s}: belly off the ramp for {longest} ms"
        );
        assert!(
            max_tilt < 20.0,
            "mu_s {mu_s}: trunk tilted {max_tilt} degrees"
        );
        cots.push(r.cot.expect("ok runs have a CoT"));
    }
    assert!(
        cots[1] > cots[0],
        "CoT at mu_s 0.8 ({}) should exceed CoT at 0.4 ({})",
        cots[1],
        cots[0]
    );
}

/// The in-air tracking error of a front foot over 4 s of the gait, with `actuators`.
fn in_air_tracking_error(actuators: ActuatorPreset) -> f64 {
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        actuators,
        ..flat(0.6).config().clone()
    })
    .expect("scenario");
    let (mut controller, start) =
        prepare(&model, &scenario, &ControllerParams::default(), Mode::Slide).expect("slider");
    let mut world = World::new(&model, &scenario, &start).expect("world");
    let mut largest_error: f64 = 0.0;
    let mut samples = 0;
    let mut air_time = [0.0f64; 2];
    for _ in 0..4000 {
        let obs = world.observe();
        let tau = controller.update(&obs);
        world.apply(&tau);
        world.step();
        if !controller.measuring() {
            continue;
        }
        let after = world.observe();
        for (i, leg) in [Leg::LF, Leg::RF].into_iter().enumerate() {
            if after.feet[leg.index()].in_contact {
                air_time[i] = 0.0;
                continue;
            }
            air_time[i] += 1e-3;
            let k = leg.joint_index(LegJoint::Haa);
            let q = [
                after.joints.q[k],
                after.joints.q[k + 1],
                after.joints.q[k + 2],
            ];
            let tracked = model.leg(leg).foot_position(&q);
            let reference = controller.slide().expect("slider").foot_references()[i].position;
            // Skip the first 0.1 s after lift-off: the foot leaves the ground where friction
            // held it, up to 3 cm behind the moving reference, and catches up in that time.
            if air_time[i] < 0.1 {
                continue;
            }
            largest_error = largest_error.max((tracked - reference).norm());
            samples += 1;
        }
    }
    println!(
        "{actuators} joints: largest tracking error in the air {largest_error:.4} m over {samples} samples"
    );
    assert!(samples > 500, "only {samples} in-air samples");
    assert_eq!(controller.slide().expect("slider").unreachable_samples(), 0);
    largest_error
}

#[test]
fn a_lifted_front_foot_follows_the_generator() {
    let ideal = in_air_tracking_error(ActuatorPreset::Ideal);
    assert!(ideal < 0.01, "in-air tracking error {ideal} m exceeds 1 cm");
    // The joint impedance (K = 60 N m/rad) holds a foot only to its friction dead band,
    // F_s / K = 7 mrad per joint, about 4 mm of foot per joint on a 0.5 m leg: the identified
    // joints may lag up to 1 cm more.
    let identified = in_air_tracking_error(ActuatorPreset::Identified);
    assert!(
        identified < 0.02,
        "in-air tracking error {identified} m exceeds 2 cm"
    );
}

/// Heading error after `seconds` of the sliding gait on a 15 degree ramp (where the belly
/// holds, tan 15 < mu_d: only the front legs move the robot) from a start yawed `yaw_deg`
/// off the fall line, with the steering gain `gain`: the angle between the trunk's
/// forward axis and the fall line, degrees.
fn heading_after(gain: f64, seconds: f64, yaw_deg: f64) -> f64 {
    use glissade::model::StartState;
    use nalgebra::{UnitQuaternion, Vector3};
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: 15.0,
        mu_s: 0.7,
        ramp_length_m: 30.0,
        ..ScenarioConfig::default()
    })
    .expect("valid");
    let params = SlideParams {
        steer_gain_per_rad: gain,
        ..SlideParams::default()
    };
    let mut slide = glissade::control::slide::SlideController::new(&model, params).expect("slider");
    let mut start = StartState::on_ramp(0.0, model.shell_depth_below_trunk(), slide.start_joints());
    start.base_orientation =
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians());
    let mut world = World::new(&model, &scenario, &start).expect("world");
    for _ in 0..(seconds * 1000.0) as usize {
        let obs = world.observe();
        let tau = slide.update(&obs);
        world.apply(&tau);
        world.step();
    }
    let obs = world.observe();
    let forward = world.ramp().to_ramp(&(obs.base.orientation * Vector3::x()));
    forward.y.atan2(forward.x).to_degrees().abs()
}

#[test]
fn the_steered_slider_turns_to_the_fall_line_faster_than_the_unsteered_one() {
    // The fall line attracts even the unsteered slider (its dragging front feet act as a
    // keel): from starts 20 to 30 degrees off it, either side, 8.4 degrees on average after
    // 5 s; steering cuts that to 1.8. One start alone is a single trajectory of a stick-slip
    // gait, whose heading after a few seconds moves by degrees with any change of the
    // engine's rounding (the feet folded into the calves took the 25 degree start from 7.0
    // to 10.5 degrees after 3 s); the six starts' mean keeps its verdict (3.0 against 7.6
    // degrees with the feet folded).
    let starts = [20.0, -20.0, 25.0, -25.0, 30.0, -30.0];
    let mean = |gain: f64| {
        let errors: Vec<f64> = starts
            .iter()
            .map(|&yaw| heading_after(gain, 5.0, yaw))
            .collect();
        println!("gain {gain}: heading errors after 5 s {errors:.1?} deg");
        errors.iter().sum::<f64>() / errors.len() as f64
    };
    let steered = mean(1.0);
    let free = mean(0.0);
    assert!(
        steered < 5.0,
        "steered: {steered:.1} degrees off the fall line on average"
    );
    assert!(
        steered < 0.6 * free,
        "steered {steered:.1} vs unsteered {free:.1} degrees on average"
    );
}

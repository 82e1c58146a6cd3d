//! Lying down and standing up as real manoeuvres, closed loop on the rigid ramp (and on
//! lunar regolith at 15 degrees): walk, lie down onto the belly, slide, stand up, walk
//! again, at 0, 15 and 30 degrees, with no fall,
//! and the energy of each transition counted from the joints (a stand-up must pay at least
//! the potential energy it gives the robot).

mod common;

use common::scenario;
use glissade::control::Controller;
use glissade::control::mode_switch::{Activity, ModeSwitch};
use glissade::control::slide::SlideParams;
use glissade::control::switch::LocomotionMode;
use glissade::control::transition::TransitionParams;
use glissade::control::walk::WalkParams;
use glissade::cot::energy::joint_energy;
use glissade::model::{NUM_JOINTS, RobotModel, StartState, TerrainKind};
use glissade::sim::World;
use nalgebra::Vector3;

struct Trace {
    time: Vec<f64>,
    tau: Vec<[f64; NUM_JOINTS]>,
    qdot: Vec<[f64; NUM_JOINTS]>,
    potential: Vec<f64>,
    max_tilt_deg: f64,
}

impl Trace {
    fn energy(&self, start: f64, end: f64) -> f64 {
        let lo = self.time.partition_point(|&t| t < start);
        let hi = self.time.partition_point(|&t| t <= end);
        joint_energy(&self.time[lo..hi], &self.tau[lo..hi], &self.qdot[lo..hi]).expect("finite")
    }

    fn potential_at(&self, t: f64) -> f64 {
        self.potential[self
            .time
            .partition_point(|&s| s < t)
            .min(self.time.len() - 1)]
    }
}

/// Walks, asks for the slide at 4 s, and for the walk again once the slide has run 3 s;
/// stops 4 s after the walker is back.
fn walk_slide_walk(slope_deg: f64, mu_s: f64, terrain: TerrainKind) -> (ModeSwitch, Trace) {
    let model = RobotModel::aliengo().expect("embedded model");
    let s = scenario(|c| {
        c.slope_deg = slope_deg;
        c.mu_s = mu_s;
        c.terrain = terrain;
        // Long enough for a robot that cannot stop on its belly (on regolith, whose height
        // map covers the ramp in 1 cm cells, what the manoeuvres need).
        c.ramp_length_m = match terrain {
            TerrainKind::Rigid => 40.0,
            TerrainKind::Regolith => 12.0,
        };
    });
    let model = model.with_actuators(s.actuators());
    let mut switch = ModeSwitch::new(
        &model,
        WalkParams::default(),
        SlideParams::default(),
        TransitionParams::default(),
        LocomotionMode::Walk,
        s.slope_rad(),
    )
    .expect("switch");
    let height = switch.standing_height(s.slope_rad()) + 0.005;
    let start = StartState::on_ramp(0.0, height, switch.start_joints().expect("walker"));
    let mut world = World::new(&model, &s, &start).expect("world");
    let mut trace = Trace {
        time: vec![],
        tau: vec![],
        qdot: vec![],
        potential: vec![],
        max_tilt_deg: 0.0,
    };
    let mut slide_since = None;
    let mut walk_again_since = None;
    for _ in 0..60_000 {
        let obs = world.observe();
        let tau = switch.update(&obs);
        world.apply(&tau);
        world.step();
        let after = world.observe();
        trace.time.push(after.time);
        trace.tau.push(after.joints.tau);
        trace.qdot.push(after.joints.qdot);
        trace.potential.push(world.potential_energy());
        let up = after.base.orientation * Vector3::z();
        let tilt = up.dot(&world.ramp().normal()).clamp(-1.0, 1.0).acos();
        trace.max_tilt_deg = trace.max_tilt_deg.max(tilt.to_degrees());
        let t = after.time;
        if t > 4.0 && switch.requested() == LocomotionMode::Walk && slide_since.is_none() {
            switch.request(LocomotionMode::Slide);
        }
        if switch.activity() == Activity::Slide {
            let since = *slide_since.get_or_insert(t);
            if t - since > 3.0 {
                switch.request(LocomotionMode::Walk);
            }
        }
        if slide_since.is_some() && switch.activity() == Activity::Walk {
            let since = *walk_again_since.get_or_insert(t);
            if t - since > 4.0 {
                break;
            }
        }
    }
    switch.close(world.time());
    (switch, trace)
}

fn check(slope_deg: f64, mu_s: f64, terrain: TerrainKind) {
    let (switch, trace) = walk_slide_walk(slope_deg, mu_s, terrain);
    let spans = switch.timeline();
    let activities: Vec<Activity> = spans.iter().map(|s| s.activity).collect();
    assert_eq!(
        activities,
        [
            Activity::Walk,
            Activity::LieDown,
            Activity::Slide,
            Activity::StandUp,
            Activity::Walk
        ],
        "{slope_deg} deg: {spans:#?}"
    );
    assert!(switch.failure().is_none(), "{:?}", switch.failure());
    assert!(
        trace.max_tilt_deg < 30.0,
        "{slope_deg} deg: the trunk tilted {:.0} degrees from the ramp normal",
        trace.max_tilt_deg
    );
    for span in spans.iter().filter(|s| s.activity.is_transition()) {
        let end = span.end_s.expect("closed");
        let energy = trace.energy(span.start_s, end);
        let lift = trace.potential_at(end) - trace.potential_at(span.start_s);
        eprintln!(
            "{slope_deg} deg {}: {:.2} s, {energy:.1} J, potential {lift:+.1} J, phases {:?}",
            span.activity.label(),
            end - span.start_s,
            span.phases
                .iter()
                .map(|p| (p.name, p.end_s - p.start_s, p.timed_out))
                .collect::<Vec<_>>()
        );
        assert!(energy.is_finite() && energy > 0.0);
        if span.activity == Activity::StandUp {
            // From the stop on (the robot may slide down before it), the joints did at least
            // the work that raised the robot.
            let stopped = span.phases[0].end_s;
            let raise = trace.potential_at(end) - trace.potential_at(stopped);
            let pushed = trace.energy(stopped, end);
            assert!(raise > 3.0, "a stand-up raises the robot: {raise} J");
            assert!(
                pushed >= raise,
                "{pushed} J < {raise} J of potential energy"
            );
        }
        assert!(
            span.phases.iter().all(|p| !p.timed_out),
            "{slope_deg} deg: a phase timed out: {:?}",
            span.phases
        );
    }
}

#[test]
fn lie_down_and_stand_up_on_level_ground() {
    check(0.0, 0.6, TerrainKind::Rigid);
}

#[test]
fn lie_down_and_stand_up_at_15_degrees() {
    check(15.0, 0.6, TerrainKind::Rigid);
}

#[test]
fn lie_down_and_stand_up_on_15_degrees_of_lunar_regolith() {
    check(15.0, 0.6, TerrainKind::Regolith);
}

#[test]
fn lie_down_and_stand_up_at_30_degrees() {
    check(30.0, 0.8, TerrainKind::Rigid);
}

/// The stand-up where the belly cannot hold the slope, over the neighbourhood of 30 degrees
/// and mu_s 0.5. The test once ran that one condition only; while the stop waited out its
/// grace the slide reached 1.9 m/s, and a change of the engine's rounding was enough to tip
/// the robot over there.
#[test]
fn a_stand_up_on_a_slope_the_belly_cannot_hold_is_labelled_and_recovered_by_the_feet() {
    for slope_deg in [28.0, 29.0, 30.0, 31.0, 32.0] {
        for mu_s in [0.45, 0.5, 0.55] {
            // mu_d = 0.85 mu_s <= 0.47 < tan 28 deg = 0.53: on its belly the robot cannot stop.
            let (switch, trace) = walk_slide_walk(slope_deg, mu_s, TerrainKind::Rigid);
            let at = format!("{slope_deg} deg, mu_s {mu_s}");
            let stand_up = switch
                .timeline()
                .iter()
                .find(|s| s.activity == Activity::StandUp)
                .expect("a stand-up was asked for");
            let stop = &stand_up.phases[0];
            assert_eq!(stop.name, "stop");
            // The stop gives up as soon as the slide shows it will not end, not after its
            // 5 s of grace.
            assert!(
                stop.timed_out && stop.end_s - stop.start_s < 2.0,
                "{at}: the belly cannot stop the slide: {stop:?}"
            );
            // The feet, with their friction of 1.0 > tan 32 deg, brake the robot: it stands
            // and walks.
            assert_eq!(switch.activity(), Activity::Walk, "{at}");
            assert!(
                stand_up.phases.iter().skip(1).all(|p| !p.timed_out),
                "{at}: {:?}",
                stand_up.phases
            );
            assert!(
                trace.max_tilt_deg < 30.0,
                "{at}: tilted {:.0} degrees",
                trace.max_tilt_deg
            );
        }
    }
}

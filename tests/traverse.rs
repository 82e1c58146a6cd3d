//! The traverse closed loop on a short course (level, 30 degrees, nearly level): every
//! policy reaches the end; the timeline covers the traverse without gap and its spans'
//! energies add up to the total; distances are measured along the surface path; the oracle
//! plans the obvious modes and the record speaks the run record's names.

use glissade::control::switch::LocomotionMode;
use glissade::model::{Course, Profile, RobotModel, Segment};
use glissade::study::run_record::RunStatus;
use glissade::study::traverse::locomotion_map::LocomotionMap;
use glissade::study::traverse::policy::{OraclePlan, PolicyKind};
use glissade::study::traverse::{TraverseSettings, run_policies};

fn short_course() -> Course {
    let segments = [(0.0, 1.5), (30.0, 3.5), (5.0, 2.0)]
        .map(|(slope_deg, length_m)| Segment {
            slope_deg,
            length_m,
        })
        .to_vec();
    Course::new(Profile {
        name: "short wall".into(),
        segments,
        ..Profile::crater_wall()
    })
    .expect("valid")
}

#[test]
fn every_policy_crosses_a_short_wall_and_its_energy_is_accounted_for() {
    let model = RobotModel::aliengo().expect("model");
    let course = short_course();
    let map = LocomotionMap::embedded().expect("map");
    let settings = TraverseSettings::new(0.5, 3);
    let weight = model.total_mass() * settings.gravity_mps2;
    let plan = OraclePlan::plan(&course, &map, &settings.costs, 0.5, weight, 0.2);
    assert_eq!(
        plan.modes,
        [
            LocomotionMode::Walk,
            LocomotionMode::Slide,
            LocomotionMode::Walk
        ],
        "{plan:?}"
    );
    let records =
        run_policies(&model, &course, &map, &PolicyKind::ALL, &settings).expect("traverses");
    for r in &records {
        let summary: Vec<(&str, f64, f64)> = r
            .timeline
            .iter()
            .map(|e| (e.activity.as_str(), e.start_m, e.energy_j))
            .collect();
        println!(
            "{}: {} {:.1} J over {:.2} m in {:.1} s, CoT {:?}: {summary:?}",
            r.policy.label(),
            r.status.label(),
            r.energy_j,
            r.distance_m,
            r.duration_s,
            r.cot
        );
        assert_eq!(
            r.status,
            RunStatus::Ok,
            "{}: {:?}",
            r.policy.label(),
            r.failure
        );
        // From the start point to the end margin, along the path.
        let expected = course.length() - settings.end_margin_m - settings.start_m;
        assert!(
            (r.distance_m - expected).abs() < 0.1,
            "{}: {} m vs {expected} m",
            r.policy.label(),
            r.distance_m
        );
        // The spans tile the traverse and share its energy exactly (one trapezoidal rule).
        for pair in r.timeline.windows(2) {
            let end = pair[0].start_s + pair[0].duration_s;
            assert!((pair[1].start_s - end).abs() < 1e-9, "gap in the timeline");
        }
        let spans: f64 = r.timeline.iter().map(|e| e.energy_j).sum();
        assert!(
            (spans - r.energy_j).abs() < 1e-9 * r.energy_j,
            "{spans} J in the spans vs {} J",
            r.energy_j
        );
        let profile = &r.energy_profile;
        assert!(profile.windows(2).all(|w| w[1].energy_j >= w[0].energy_j));
        let last = profile.last().expect("samples").energy_j;
        assert!((last - r.energy_j).abs() < 1e-9 * r.energy_j);
        let cot = r.cot.expect("an ok traverse has a CoT");
        let by_hand = r.energy_j / (weight * r.distance_m);
        assert!((cot - by_hand).abs() < 1e-12);
    }
    let of = |p: PolicyKind| &records[PolicyKind::ALL.iter().position(|&q| q == p).unwrap()];
    assert_eq!(of(PolicyKind::Walk).transitions, 0);
    assert_eq!(of(PolicyKind::Slide).transitions, 0);
    // The oracle lies down on the wall and stands up below it, each a completed manoeuvre.
    let oracle = of(PolicyKind::Oracle);
    let activities: Vec<&str> = oracle
        .timeline
        .iter()
        .map(|e| e.activity.as_str())
        .collect();
    assert_eq!(
        activities,
        ["walk", "lie-down", "slide", "stand-up", "walk"]
    );
    for e in oracle.timeline.iter().filter(|e| !e.outcome.is_empty()) {
        assert!(e.outcome.starts_with("completed"), "{e:?}");
        assert!(e.energy_j > 5.0, "a manoeuvre costs energy: {e:?}");
    }
    // The record speaks the run record's names.
    let json = serde_json::to_value(oracle).expect("json");
    for key in [
        "policy",
        "energy_j",
        "distance_m",
        "duration_s",
        "cot",
        "status",
        "failure",
    ] {
        assert!(json.get(key).is_some(), "no `{key}` in {json}");
    }
    assert_eq!(json["policy"], "oracle");
    assert_eq!(json["status"], "ok");
}

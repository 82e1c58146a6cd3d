//! The robot standing under a joint PD: it stays up, the ground carries exactly its weight,
//! and the run is deterministic.

mod common;

use common::{hold, run_holding, scenario, standing_joints, standing_world};
use glissade::model::{Observation, RobotModel};
use nalgebra::Vector3;

fn height_above_ramp(w: &glissade::sim::World) -> f64 {
    let o = w.observe();
    w.ramp().to_ramp(&o.base.position).z
}

#[test]
fn joint_pd_keeps_the_robot_standing_for_ten_seconds() {
    let model = RobotModel::aliengo().expect("model");
    for slope in [0.0, 15.0] {
        let s = scenario(|c| c.slope_deg = slope);
        let mut w = standing_world(&model, &s);
        run_holding(&mut w, &standing_joints(), 1.0);
        let settled = height_above_ramp(&w);
        let mut lowest = settled;
        let mut highest = settled;
        for _ in 0..90 {
            run_holding(&mut w, &standing_joints(), 0.1);
            let h = height_above_ramp(&w);
            lowest = lowest.min(h);
            highest = highest.max(h);
            let up = w.observe().base.orientation * Vector3::z();
            assert!(
                up.dot(&w.ramp().normal()) > 0.99,
                "{slope} deg: trunk tilted"
            );
        }
        assert!(settled > 0.30, "{slope} deg: settled at {settled} m");
        assert!(
            highest - lowest < 2e-3,
            "{slope} deg: height varied {lowest}..{highest} m"
        );
        assert!(w.observe().feet.iter().all(|f| f.in_contact));
    }
}

#[test]
fn contact_forces_carry_the_weight_at_rest() {
    let model = RobotModel::aliengo().expect("model");
    for slope in [0.0, 15.0] {
        let s = scenario(|c| c.slope_deg = slope);
        let mut w = standing_world(&model, &s);
        run_holding(&mut w, &standing_joints(), 8.0);
        let o = w.observe();
        let total: Vector3<f64> =
            o.feet.iter().map(|f| f.force).sum::<Vector3<f64>>() + o.belly.force;
        let weight = model.total_mass() * s.gravity();
        let error = (total - Vector3::new(0.0, 0.0, weight)).norm() / weight;
        assert!(
            error < 0.01,
            "{slope} deg: ground force {total} vs weight {weight} N"
        );
        // The IMU at rest reads +g along the up direction.
        assert!((o.imu.linear_acceleration.norm() - s.gravity()).abs() < 0.01 * s.gravity());
    }
}

#[test]
fn two_runs_of_one_scenario_are_bit_identical() {
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(|c| c.slope_deg = 10.0);
    let trace = || -> Vec<Observation> {
        let mut w = standing_world(&model, &s);
        (0..1500)
            .map(|_| {
                let o = w.observe();
                w.apply(&hold(&o, &standing_joints(), 60.0, 1.5));
                w.step();
                o
            })
            .collect()
    };
    assert!(
        trace() == trace(),
        "observations differ between identical runs"
    );
}

#[test]
fn applied_torques_are_clamped_to_the_effort_limits() {
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(|_| {});
    let mut w = standing_world(&model, &s);
    w.apply(&glissade::model::JointTorques([1e4; 12]));
    w.step();
    let tau = w.observe().joints.tau;
    assert_eq!(&tau, model.effort_limits());
    w.apply(&glissade::model::JointTorques([f64::NAN; 12]));
    w.step();
    assert!(w.observe().joints.tau.iter().all(|&t| t == 0.0));
}

#[test]
fn composite_body_of_the_model_matches_the_rapier_robot() {
    // Two independent builds of the same robot: the engine-free composite rigid body
    // (`sim::composite`, used by the MPC) and rapier's bodies from the URDF loader.
    let model = RobotModel::aliengo().expect("model");
    let s = scenario(|c| c.slope_deg = 20.0);
    let w = standing_world(&model, &s);
    let o = w.observe();
    let body = glissade::model::composite::composite_body(&model, &o.joints.q);
    assert!(
        (w.robot_mass() - body.mass).abs() < 1e-4 * body.mass,
        "{} vs {}",
        w.robot_mass(),
        body.mass
    );
    let com_world = o.base.position + o.base.orientation * body.com;
    assert!(
        (w.robot_center_of_mass() - com_world).norm() < 1e-4,
        "{} vs {com_world}",
        w.robot_center_of_mass()
    );
}

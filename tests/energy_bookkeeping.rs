//! With no contact, the work of the motor torques equals the change of the robot's kinetic
//! (links and geared rotors) plus potential energy, plus the heat of the joints' Coulomb
//! friction and viscous damping (the identified actuators; the torque pair is a pure joint
//! torque that does no work on the floating base). The friction and damping torques are the
//! ones the observation reports.
//!
//! Rapier's multibody integrator is first order: at 1 kHz its energy error for these fast
//! leg motions is several percent and halves each time the solver substeps double (README,
//! "Physics fidelity"). The test therefore checks the bookkeeping where it is exact, in the
//! limit of small substeps (Richardson extrapolation from 1 and 2 substeps, and from 2 and 4),
//! and checks that the remaining error really is the integrator's first-order error.

mod common;

use common::{scenario, standing_joints};
use glissade::model::{JointTorques, RobotModel, StartState};
use glissade::sim::World;

/// Runs 1 s of joint-space oscillation in free fall; returns the largest |joint work| and
/// the balance error (energy change minus joint work) after every step.
fn balance(model: &RobotModel, substeps: usize) -> (f64, Vec<f64>) {
    let s = scenario(|c| {
        c.slope_deg = 0.0;
        c.substeps = substeps;
    });
    // 3 m above the ramp: one second of lunar free fall drops it 0.8 m, no contact.
    let start = StartState::on_ramp(0.5, 3.0, standing_joints());
    let mut w = World::new(model, &s, &start).expect("world");
    let e0 = w.kinetic_energy() + w.potential_energy();
    let home = standing_joints();
    let mut work = 0.0;
    let mut largest_work: f64 = 0.0;
    let mut errors = Vec::new();
    let mut q_before = w.observe().joints.q;
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        // Every joint tracks a 0.4 rad sine (2 to 3.1 Hz) about the home pose: joules of
        // energy pumped into and out of the legs, no joint near a limit (a limit impact is
        // inelastic and would take energy out of the bookkeeping).
        let o = w.observe();
        let tau: [f64; 12] = std::array::from_fn(|i| {
            let omega = std::f64::consts::TAU * (2.0 + 0.1 * i as f64);
            let reference = home[i] + 0.4 * (omega * t).sin();
            let reference_rate = 0.4 * omega * (omega * t).cos();
            60.0 * (reference - o.joints.q[i]) + 1.0 * (reference_rate - o.joints.qdot[i])
        });
        w.apply(&JointTorques(tau));
        w.step();
        let o = w.observe();
        assert!(o.feet.iter().all(|f| !f.in_contact) && !o.belly.in_contact);
        for i in 0..12 {
            let (lo, hi) = model.position_limits(i);
            assert!(
                o.joints.q[i] > lo + 0.05 && o.joints.q[i] < hi - 0.05,
                "joint {i} near a limit"
            );
        }
        // The exact work of a torque held constant over the step: the motor's, and the
        // (negative) work of the joint's friction and damping on it.
        work += (0..12)
            .map(|i| {
                let joint = o.joints.tau[i] + o.joints.tau_friction[i] + o.joints.tau_damping[i];
                joint * (o.joints.q[i] - q_before[i])
            })
            .sum::<f64>();
        q_before = o.joints.q;
        largest_work = largest_work.max(work.abs());
        errors.push(w.kinetic_energy() + w.potential_energy() - e0 - work);
    }
    (largest_work, errors)
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, e| m.max(e.abs()))
}

#[test]
fn joint_work_equals_the_change_of_mechanical_energy_in_flight() {
    let model = RobotModel::aliengo().expect("model");
    let (work, one) = balance(&model, 1);
    let (_, two) = balance(&model, 2);
    let (_, four) = balance(&model, 4);
    assert!(
        work > 1.0,
        "the test torques must exchange joules ({work} J)"
    );
    eprintln!(
        "joint work {work:.3} J; largest balance error {:.3} J at 1 substep, {:.3} J at 2, {:.3} J at 4",
        largest(&one),
        largest(&two),
        largest(&four)
    );
    // First-order convergence: halving the substep halves the error (ratio near 0.5), from
    // 1 to 2 substeps and from 2 to 4.
    for (coarse, fine, label) in [(&one, &two, "1 -> 2"), (&two, &four, "2 -> 4")] {
        let ratio = largest(fine) / largest(coarse);
        assert!(
            (0.35..0.65).contains(&ratio),
            "{label} substeps: error ratio {ratio} is not first order"
        );
        let extrapolated: Vec<f64> = fine.iter().zip(coarse).map(|(f, c)| 2.0 * f - c).collect();
        assert!(
            largest(&extrapolated) < 0.01 * work,
            "{label} substeps: extrapolated balance off by {} J against {work} J of joint work",
            largest(&extrapolated)
        );
    }
}

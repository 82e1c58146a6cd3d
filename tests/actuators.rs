//! The joint actuator model on one joint in zero gravity (`sim::joint_rig`, the same code
//! that sets the robot's joints): the armature adds to the inertia, the viscous damping
//! sets the spin-down time constant, the Coulomb friction holds below breakaway and costs
//! F_s + b w at a steady speed, the motor's work is the link's kinetic energy plus the
//! friction and damping heat, and a joint limit leaves the joint free inside it and holds it
//! at its bound.

use glissade::model::JointDynamics;
use glissade::sim::joint_rig::JointRig;

/// The LF knee's identified figures (`assets/aliengo.urdf`).
const KNEE: JointDynamics = JointDynamics {
    armature: 0.0151,
    damping: 0.302,
    friction: 0.429,
};
const DT: f64 = 1e-3;
const SUBSTEPS: usize = 2;

fn rig(actuator: JointDynamics) -> JointRig {
    // 1 kg, 4 x 20 x 4 cm: 3.47e-3 kg m^2 about x, a fifth of the knee's armature.
    JointRig::new(1.0, [0.02, 0.1, 0.02], &actuator, DT, SUBSTEPS)
}

#[test]
fn a_constant_torque_accelerates_link_and_rotor() {
    let actuator = JointDynamics {
        armature: KNEE.armature,
        ..JointDynamics::IDEAL
    };
    let mut joint = rig(actuator);
    let tau = 0.5;
    let steps = 500;
    for _ in 0..steps {
        joint.step(tau);
    }
    let measured = joint.velocity() / (steps as f64 * DT);
    let expected = tau / (joint.link_inertia() + actuator.armature);
    let error = (measured - expected).abs() / expected;
    eprintln!(
        "acceleration {measured:.4} vs tau / (I + I_a) = {expected:.4} rad/s^2 ({:.3} %)",
        100.0 * error
    );
    assert!(
        error < 0.01,
        "{measured} vs {expected} rad/s^2 ({error:.4})"
    );
    // Without the armature the same torque accelerates the link alone, 5.4 times faster.
    let mut bare = rig(JointDynamics::IDEAL);
    for _ in 0..steps {
        bare.step(tau);
    }
    let bare_rate = bare.velocity() / (steps as f64 * DT);
    assert!((bare_rate * bare.link_inertia() / tau - 1.0).abs() < 0.01);
}

#[test]
fn viscous_damping_spins_the_joint_down_with_its_time_constant() {
    let actuator = JointDynamics {
        friction: 0.0,
        ..KNEE
    };
    let mut joint = rig(actuator);
    let omega0 = 10.0;
    joint.set_velocity(omega0);
    let expected = (joint.link_inertia() + actuator.armature) / actuator.damping;
    let mut t = 0.0;
    while joint.velocity() > omega0 / std::f64::consts::E {
        joint.step(0.0);
        t += DT;
        assert!(t < 10.0 * expected, "no spin-down");
    }
    let error = (t - expected).abs() / expected;
    eprintln!(
        "spin-down time constant {t:.4} s vs (I + I_a) / b = {expected:.4} s ({:.3} %)",
        100.0 * error
    );
    assert!(
        error < 0.02,
        "time constant {t} s vs {expected} s ({error:.4})"
    );
}

#[test]
fn coulomb_friction_holds_below_breakaway_and_slips_above() {
    let mut held = rig(KNEE);
    for _ in 0..1000 {
        held.step(0.95 * KNEE.friction);
    }
    assert!(
        held.angle().abs() < 1e-4 && held.velocity().abs() < 1e-3,
        "a torque below F_s moved the joint: {} rad, {} rad/s",
        held.angle(),
        held.velocity()
    );
    let mut slipping = rig(KNEE);
    for _ in 0..1000 {
        slipping.step(1.05 * KNEE.friction);
    }
    assert!(slipping.angle() > 0.01, "{}", slipping.angle());
}

#[test]
fn at_a_steady_speed_the_motor_pays_friction_plus_damping() {
    let mut joint = rig(KNEE);
    let tau = 1.0;
    // Five seconds is 80 time constants: the speed is steady.
    for _ in 0..5000 {
        joint.step(tau);
    }
    let w = joint.velocity();
    let losses = KNEE.friction + KNEE.damping * w;
    let error = (tau - losses).abs() / tau;
    eprintln!(
        "steady {w:.4} rad/s: motor {tau} N m, F_s + b w = {losses:.5} N m ({:.3} %)",
        100.0 * error
    );
    assert!(
        error < 0.01,
        "at {w} rad/s: motor {tau} N m vs F_s + b w = {losses} N m"
    );
}

/// Long on purpose: one simulation, every term of the balance summed step by step.
#[test]
fn motor_work_is_kinetic_energy_plus_friction_and_damping_heat() {
    // A sinusoidal motor torque of 3 F_s at 2 Hz: the joint slips, reverses, and sticks.
    let mut joint = rig(KNEE);
    let inertia = joint.link_inertia() + KNEE.armature;
    let (mut work, mut friction_heat, mut damping_heat) = (0.0, 0.0, 0.0);
    let mut stuck_steps = 0;
    let steps = 2000;
    for k in 0..steps {
        let t = k as f64 * DT;
        let tau = 3.0 * KNEE.friction * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        joint.step(tau);
        // Per step, with the end-of-step velocity (the implicit integrator's): motor power,
        // and the heat of the friction (while slipping) and of the damping.
        let w = joint.velocity();
        work += tau * w * DT;
        if w.abs() > 1e-3 {
            friction_heat += KNEE.friction * w.abs() * DT;
        } else {
            stuck_steps += 1;
        }
        damping_heat += KNEE.damping * w * w * DT;
    }
    let kinetic = 0.5 * inertia * joint.velocity().powi(2);
    let residual = work - kinetic - friction_heat - damping_heat;
    let relative = residual.abs() / work;
    eprintln!(
        "motor work {work:.5} J = kinetic {kinetic:.5} + friction {friction_heat:.5} + damping {damping_heat:.5} + residual {residual:.2e} ({:.3} %), {stuck_steps} steps stuck",
        100.0 * relative
    );
    assert!(stuck_steps > 10, "the joint never stuck: {stuck_steps}");
    assert!(friction_heat > 0.1 * work && damping_heat > 0.05 * work);
    // Stated tolerance 1 %: the implicit step dissipates I (dw)^2 / 2 per step, and the
    // friction changes from slip to stick inside a step.
    assert!(
        relative < 0.01,
        "energy balance off by {:.3} %",
        100.0 * relative
    );
}

#[test]
fn a_joint_limit_is_idle_inside_and_holds_the_link_at_its_bound() {
    // An ideal joint limited to +-0.3 rad, turned by a constant torque: free, it follows
    // theta = tau t^2 / (2 I) (the limit's rows are inactive, and the patched engine skips
    // them: patches/PATCHES.md, item 8) until it reaches 0.3 rad; there the limit stops it
    // and holds it against the torque.
    let limit = 0.3;
    let mut joint = rig(JointDynamics::IDEAL).limited([-limit, limit]);
    let tau = 0.05;
    let inertia = joint.link_inertia();
    let reach_s = (2.0 * limit * inertia / tau).sqrt();
    let free_steps = (0.8 * reach_s / DT) as usize;
    for _ in 0..free_steps {
        joint.step(tau);
    }
    let t = free_steps as f64 * DT;
    let free = 0.5 * tau / inertia * t * t;
    let free_error = (joint.angle() - free).abs() / free;
    eprintln!(
        "free: {:.5} rad against {free:.5} ({:.3} %) at {t:.3} s",
        joint.angle(),
        100.0 * free_error
    );
    assert!(free_error < 0.01, "{} against {free} rad", joint.angle());
    for _ in 0..(2.0 * reach_s / DT) as usize {
        joint.step(tau);
    }
    let (held, speed) = (joint.angle(), joint.velocity());
    eprintln!("held: {held:.5} rad (bound {limit}), {speed:.2e} rad/s");
    assert!(
        (held - limit).abs() < 0.01 * limit,
        "held at {held} rad against the bound {limit}"
    );
    assert!(speed.abs() < 0.01, "still turning at {speed} rad/s");
}

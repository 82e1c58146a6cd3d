//! The walker's torque layer: a stance leg applies its planned ground force through
//! `tau = -J^T f`; a swing leg tracks the swing trajectory towards its foothold, with one of
//! two laws ([`TorqueLayer`]):
//! - joint PD (efficient): references from the closed-form IK and `J^-1` of the reference
//!   velocity;
//! - Cartesian impedance with feedback linearisation (reference, Quadruped-PyMPC's):
//!   `tau = J^T (Kp e + Kd e') + M J^-1 (a_des + Kp e + Kd e' - J' qdot) + C + G`, with `M`
//!   the leg's joint-space mass matrix plus the rotor armature, from the engine-free leg
//!   dynamics.
//!
//! Then (reference) the joints' own damping `b qdot` is added to every command, and every
//! torque is clipped to `torque_limit_fraction` of its effort limit.

use glissade_model::leg_dynamics::{leg_coriolis_torque, leg_gravity_torque, leg_mass_matrix};
use glissade_model::{Leg, NUM_JOINTS};
use nalgebra::{Matrix3, Vector3};

use super::{Calibration, TerrainState, WalkController};
use crate::walk::params::TorqueLayer;
use crate::walk::swing::swing_point;

/// Joint speed over which the friction compensation turns from zero to full, rad/s.
const FRICTION_SMOOTHING: f64 = 0.05;

impl WalkController {
    /// Torque of a stance leg whose foot Jacobian (base frame) is `jac`.
    pub(super) fn stance_torque(
        &self,
        leg: Leg,
        s: &TerrainState,
        jac: &Matrix3<f64>,
    ) -> Vector3<f64> {
        let f_base = s.rotation.inverse() * self.forces[leg.index()];
        -(jac.transpose() * f_base)
    }

    /// Torque of a swing leg `progress` (0 to 1) into its swing, at joint angles `q` and
    /// velocities `qdot`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn swing_torque(
        &mut self,
        leg: Leg,
        s: &TerrainState,
        cal: &Calibration,
        speed: f64,
        progress: f64,
        q: &[f64; 3],
        qdot: &[f64; 3],
    ) -> Vector3<f64> {
        let i = leg.index();
        let start = *self.liftoff[i].get_or_insert(s.feet[i]);
        let remaining = (1.0 - progress) * self.gait.swing_duration();
        let end = self.foothold(leg, s, cal, speed, remaining);
        let (p, v) = swing_point(
            &start,
            &end,
            self.params.swing_clearance_m,
            progress,
            self.gait.swing_duration(),
        );
        let p_base = s.rotation.inverse() * (p - s.base);
        let v_base = s.rotation.inverse() * (v - s.base_velocity - s.omega.cross(&(p - s.base)));
        if self.params.torque_layer == TorqueLayer::CartesianImpedance {
            // Reference acceleration by a central difference of the trajectory's velocity.
            let h = 1e-4;
            let duration = self.gait.swing_duration();
            let clearance = self.params.swing_clearance_m;
            let at = |x: f64| swing_point(&start, &end, clearance, x, duration).1;
            let a = (at(progress + h) - at(progress - h)) / (2.0 * h * duration);
            let a_base = s.rotation.inverse() * a;
            let gravity_base = s.rotation.inverse() * cal.gravity;
            return self.impedance_torque(leg, q, qdot, &p_base, &v_base, &a_base, &gravity_base);
        }
        let g = &self.legs[i];
        if let Ok(q_ref) = g.inverse(&p_base) {
            self.swing_reference[i] = q_ref;
        }
        let q_ref = self.swing_reference[i];
        let qdot_ref = g
            .foot_jacobian(&q_ref)
            .try_inverse()
            .map(|inv| inv * v_base)
            .unwrap_or_else(Vector3::zeros);
        Vector3::from_fn(|j, _| {
            self.params.swing_kp * (q_ref[j] - q[j])
                + self.params.swing_kd * (qdot_ref[j] - qdot[j])
        })
    }

    /// The reference swing law for `leg` at `q`, `qdot` towards the base-frame reference
    /// position, velocity and acceleration, under `gravity_base`.
    #[allow(clippy::too_many_arguments)]
    fn impedance_torque(
        &self,
        leg: Leg,
        q: &[f64; 3],
        qdot: &[f64; 3],
        p_ref: &Vector3<f64>,
        v_ref: &Vector3<f64>,
        a_ref: &Vector3<f64>,
        gravity_base: &Vector3<f64>,
    ) -> Vector3<f64> {
        let g = &self.legs[leg.index()];
        let qd = Vector3::new(qdot[0], qdot[1], qdot[2]);
        let jac = g.foot_jacobian(q);
        let e = p_ref - g.foot_position(q);
        let e_dot = v_ref - jac * qd;
        let feedback = self.params.swing_cartesian_kp * e + self.params.swing_cartesian_kd * e_dot;
        // J' qdot by a finite difference of J along qdot.
        let h = 1e-5;
        let ahead = [q[0] + qd.x * h, q[1] + qd.y * h, q[2] + qd.z * h];
        let jdot_qdot = (g.foot_jacobian(&ahead) - jac) / h * qd;
        let k = 3 * leg.index();
        let armature = Matrix3::from_diagonal(&Vector3::from_fn(|j, _| {
            self.model.joint_dynamics()[k + j].armature
        }));
        let mass = leg_mass_matrix(&self.model, leg, q) + armature;
        let joint_accel = jac
            .try_inverse()
            .map_or_else(Vector3::zeros, |inv| inv * (a_ref + feedback - jdot_qdot));
        jac.transpose() * feedback
            + mass * joint_accel
            + leg_coriolis_torque(&self.model, leg, q, &qd)
            + leg_gravity_torque(&self.model, leg, q, gravity_base)
    }

    /// The last stage of every command: the damping compensation `+b qdot` (when on) and the
    /// clip to `torque_limit_fraction` of the effort limit.
    pub(super) fn finish_torques(
        &self,
        mut tau: [f64; NUM_JOINTS],
        qdot: &[f64; NUM_JOINTS],
    ) -> [f64; NUM_JOINTS] {
        let dynamics = self.model.joint_dynamics();
        let limits = self.model.effort_limits();
        for i in 0..NUM_JOINTS {
            if self.params.damping_compensation {
                tau[i] += dynamics[i].damping * qdot[i];
            }
            if self.params.friction_compensation {
                tau[i] += dynamics[i].friction * (qdot[i] / FRICTION_SMOOTHING).tanh();
            }
            let limit = self.params.torque_limit_fraction * limits[i];
            tau[i] = tau[i].clamp(-limit, limit);
        }
        tau
    }
}

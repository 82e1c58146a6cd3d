//! The walker's torque layer: a stance leg applies its planned ground force through
//! `tau = -J^T f`; a swing leg tracks the swing trajectory towards its foothold with a joint
//! PD whose references come from the closed-form IK and `J^-1` of the reference velocity.

use glissade_model::Leg;
use nalgebra::{Matrix3, Vector3};

use super::{Calibration, TerrainState, WalkController};
use crate::walk::swing::swing_point;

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
}

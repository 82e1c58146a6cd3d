//! The walker's MPC tick: footholds (Raibert-style, shifted downhill, with speed feedback),
//! the horizon's references, stance schedule and lever arms, and the solve.

use glissade_model::Leg;
use nalgebra::{Matrix3, Vector3};

use super::{Calibration, TerrainState, WalkController};
use crate::mpc::qp::MpcStatus;
use crate::mpc::{MpcProblem, State};

impl WalkController {
    pub(super) fn foothold(
        &self,
        leg: Leg,
        s: &TerrainState,
        cal: &Calibration,
        speed: f64,
        dt_touchdown: f64,
    ) -> Vector3<f64> {
        let g = &self.legs[leg.index()];
        let hip = s.base + s.rotation * (g.hip_origin + Vector3::new(0.0, g.hip_offset_y, 0.0));
        let stance_half = 0.5 * self.gait.stance_duration();
        let feedback = |error: f64| (self.params.foothold_feedback_s * error).clamp(-0.05, 0.05);
        Vector3::new(
            hip.x
                + speed * (dt_touchdown + stance_half)
                + cal.shift
                + feedback(s.com_velocity.x - speed),
            hip.y + feedback(s.com_velocity.y),
            self.foot_radius,
        )
    }

    /// Fills the horizon's references, stance flags and lever arms for a solve at
    /// `gait_time` (negative before the trot starts: all feet down).
    fn fill_horizon(&mut self, s: &TerrainState, cal: &Calibration, gait_time: f64, speed: f64) {
        let n = self.params.horizon;
        let dt = self.params.mpc_dt_s;
        let com_height = cal.height + self.com_base.z;
        let walking = gait_time >= 0.0;
        let footholds: [Vector3<f64>; 4] = Leg::ALL.map(|leg| {
            let to_touchdown = if walking {
                self.gait.time_to_touchdown(leg, gait_time)
            } else {
                0.0
            };
            self.foothold(leg, s, cal, speed, to_touchdown)
        });
        for k in 0..n {
            let t_k = gait_time + k as f64 * dt;
            let mut x = State::zeros();
            x[3] = s.com.x + speed * (k + 1) as f64 * dt;
            x[4] = cal.lateral_reference;
            x[5] = com_height;
            x[9] = speed;
            self.x_ref[k] = x;
            let com_k = Vector3::new(s.com.x + speed * k as f64 * dt, s.com.y, s.com.z);
            for leg in Leg::ALL {
                let i = leg.index();
                let stance_now = !walking || self.gait.in_stance(leg, gait_time);
                let stance_k = !walking || t_k < 0.0 || self.gait.in_stance(leg, t_k);
                self.stance[k][i] = stance_k;
                // A foot still in the stance it is in now pushes from where it stands; after
                // a swing, from its planned foothold.
                let still_down = stance_now
                    && (!walking
                        || (self.gait.phase(leg, gait_time)
                            + (t_k - gait_time) * self.gait.frequency)
                            < self.gait.duty);
                let foot = if still_down { s.feet[i] } else { footholds[i] };
                self.lever[k][i] = foot - com_k;
            }
        }
    }

    /// Plans the stance forces over the horizon and keeps the solution (or, when the solve
    /// fails, the last feasible plan).
    pub(super) fn solve_mpc(
        &mut self,
        s: &TerrainState,
        cal: &Calibration,
        gait_time: f64,
        speed: f64,
    ) {
        self.fill_horizon(s, cal, gait_time, speed);
        let (roll, pitch, yaw) = s.rotation.euler_angles();
        let mut x0 = State::zeros();
        x0.fixed_rows_mut::<3>(0)
            .copy_from(&Vector3::new(roll, pitch, yaw));
        x0.fixed_rows_mut::<3>(3).copy_from(&s.com);
        x0.fixed_rows_mut::<3>(6).copy_from(&s.omega);
        x0.fixed_rows_mut::<3>(9).copy_from(&s.com_velocity);
        let inertia = s.rotation.matrix() * self.inertia_base * s.rotation.matrix().transpose();
        let problem = MpcProblem {
            x0,
            x_ref: &self.x_ref,
            stance: &self.stance,
            lever: &self.lever,
            inertia_inv: inertia.try_inverse().unwrap_or_else(Matrix3::identity),
            mass: self.mass,
            gravity: cal.gravity,
            yaw,
            mu: self.params.friction_coefficient,
            f_max: self.params.max_force_weights * self.mass * cal.gravity.norm(),
        };
        let solution = self.mpc.solve(&problem);
        self.stats.solves += 1;
        self.stats.solve_times_s.push(solution.solve_time);
        self.stats.iterations += u64::from(solution.iterations);
        self.last_solve = Some((solution.solve_time * 1e3, solution.status));
        match solution.status {
            MpcStatus::Solved => self.forces = solution.forces,
            MpcStatus::Inaccurate => {
                self.stats.inaccurate += 1;
                self.forces = solution.forces;
            }
            // Keep the last feasible plan.
            MpcStatus::Failed => self.stats.failures += 1,
        }
    }
}

//! Engine-free leg kinematics: foot position in the base frame, the 3x3 foot Jacobian and the
//! closed-form inverse kinematics of one Aliengo-type leg.
//!
//! A leg is hip abduction about the base x axis at `hip_origin`, then a lateral offset
//! `(0, hip_offset_y, 0)` to the hip flexion axis (y), a thigh of length `thigh_length` along
//! -z to the knee axis (y) and a calf of length `calf_length` along -z to the foot centre.
//! With `q = (q1, q2, q3)`:
//!
//! ```text
//! p = hip_origin + Rx(q1) * (px, d, pz),
//! px = -l1 sin q2 - l2 sin(q2 + q3),   pz = -l1 cos q2 - l2 cos(q2 + q3)
//! ```

use nalgebra::{Matrix3, Vector3};

/// Geometry and joint limits of one leg, read from the URDF by [`crate::RobotModel`].
#[derive(Clone, Debug, PartialEq)]
pub struct LegGeometry {
    /// Hip abduction joint origin in the base (trunk) frame, m.
    pub hip_origin: Vector3<f64>,
    /// Lateral offset from the abduction axis to the hip flexion axis, m (+ left, - right).
    pub hip_offset_y: f64,
    /// Hip flexion axis to knee axis, m.
    pub thigh_length: f64,
    /// Knee axis to foot-sphere centre, m.
    pub calf_length: f64,
    /// Lower joint limits (HAA, HFE, KFE), rad.
    pub lower: [f64; 3],
    /// Upper joint limits (HAA, HFE, KFE), rad.
    pub upper: [f64; 3],
}

/// Why a foot position has no joint solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unreachable {
    /// The point is closer to the abduction axis than the hip offset.
    InsideHipOffset,
    /// The point is farther than the stretched leg or closer than the folded leg.
    OutOfReach,
    /// A solution exists but a joint would leave its limits.
    OutsideJointLimits,
    /// The target contains NaN or infinity.
    NotFinite,
}

impl LegGeometry {
    /// Foot-centre position in the base frame.
    pub fn foot_position(&self, q: &[f64; 3]) -> Vector3<f64> {
        let (px, pz) = self.sagittal(q);
        self.hip_origin + rotate_x(q[0], Vector3::new(px, self.hip_offset_y, pz))
    }

    /// Jacobian d p_foot / d q in the base frame (columns HAA, HFE, KFE).
    pub fn foot_jacobian(&self, q: &[f64; 3]) -> Matrix3<f64> {
        let (px, pz) = self.sagittal(q);
        let (s1, c1) = q[0].sin_cos();
        let d = self.hip_offset_y;
        let q23 = q[1] + q[2];
        let col_haa = Vector3::new(0.0, -d * s1 - pz * c1, d * c1 - pz * s1);
        let col_hfe = rotate_x(q[0], Vector3::new(pz, 0.0, -px));
        let col_kfe = rotate_x(
            q[0],
            Vector3::new(
                -self.calf_length * q23.cos(),
                0.0,
                self.calf_length * q23.sin(),
            ),
        );
        Matrix3::from_columns(&[col_haa, col_hfe, col_kfe])
    }

    /// Joint angles that put the foot centre at `p` (base frame).
    ///
    /// Of the two abduction branches the one with the foot below the hip flexion axis
    /// (`pz < 0`, the branch every gait uses) is tried first, then the other; the knee always
    /// bends backwards (negative KFE, as the Aliengo limits require) and the hip flexion angle
    /// is taken in its limit range modulo 2 pi.
    pub fn inverse(&self, p: &Vector3<f64>) -> Result<[f64; 3], Unreachable> {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(Unreachable::NotFinite);
        }
        let r = p - self.hip_origin;
        let d = self.hip_offset_y;
        let yz_sq = r.y * r.y + r.z * r.z;
        let pz_sq = yz_sq - d * d;
        if pz_sq < 0.0 {
            return Err(Unreachable::InsideHipOffset);
        }
        let (l1, l2) = (self.thigh_length, self.calf_length);
        let reach_sq = r.x * r.x + pz_sq;
        let cos_knee = (reach_sq - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&cos_knee) {
            return Err(Unreachable::OutOfReach);
        }
        let q3 = -cos_knee.acos();
        let mut last = Unreachable::OutsideJointLimits;
        for pz in [-pz_sq.sqrt(), pz_sq.sqrt()] {
            let q1 = r.z.atan2(r.y) - pz.atan2(d);
            let q1 = wrap_angle(q1);
            // Sagittal two-link: (px, pz) = -l1 (sin q2, cos q2) - l2 (sin q23, cos q23).
            let (a, b) = (l1 + l2 * q3.cos(), l2 * q3.sin());
            // px = -(a sin q2 + b cos q2), pz = -(a cos q2 - b sin q2)
            let q2 = (-r.x).atan2(-pz) - b.atan2(a);
            let q = self.snap_to_limits([q1, self.wrap_into_limits(1, wrap_angle(q2)), q3]);
            if self.within_limits(&q) {
                return Ok(q);
            }
            last = Unreachable::OutsideJointLimits;
        }
        Err(last)
    }

    /// True when every joint angle lies inside its limits (inclusive).
    pub fn within_limits(&self, q: &[f64; 3]) -> bool {
        (0..3).all(|i| q[i] >= self.lower[i] && q[i] <= self.upper[i])
    }

    /// Round-off of the trigonometry can put a solution on a limit a few ulp outside it.
    fn snap_to_limits(&self, mut q: [f64; 3]) -> [f64; 3] {
        const ROUND_OFF: f64 = 1e-9;
        for ((angle, &lower), &upper) in q.iter_mut().zip(&self.lower).zip(&self.upper) {
            if *angle < lower && *angle > lower - ROUND_OFF {
                *angle = lower;
            } else if *angle > upper && *angle < upper + ROUND_OFF {
                *angle = upper;
            }
        }
        q
    }

    fn sagittal(&self, q: &[f64; 3]) -> (f64, f64) {
        let q23 = q[1] + q[2];
        let px = -self.thigh_length * q[1].sin() - self.calf_length * q23.sin();
        let pz = -self.thigh_length * q[1].cos() - self.calf_length * q23.cos();
        (px, pz)
    }

    fn wrap_into_limits(&self, joint: usize, angle: f64) -> f64 {
        let tau = std::f64::consts::TAU;
        for candidate in [angle, angle + tau, angle - tau] {
            if candidate >= self.lower[joint] && candidate <= self.upper[joint] {
                return candidate;
            }
        }
        angle
    }
}

fn rotate_x(angle: f64, v: Vector3<f64>) -> Vector3<f64> {
    let (s, c) = angle.sin_cos();
    Vector3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z)
}

fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = (a + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aliengo_left_front() -> LegGeometry {
        LegGeometry {
            hip_origin: Vector3::new(0.2407, 0.051, 0.0),
            hip_offset_y: 0.0868,
            thigh_length: 0.25,
            calf_length: 0.25,
            lower: [-1.2217, -2.0944, -2.7751],
            upper: [1.2217, 4.1888, -0.6458],
        }
    }

    #[test]
    fn home_pose_foot_is_below_the_hip() {
        let leg = aliengo_left_front();
        let p = leg.foot_position(&[0.0, 0.0, -1.0]);
        // Thigh straight down, knee bent by 1 rad: foot forward of the knee.
        assert!((p.x - (0.2407 + 0.25 * 1.0f64.sin())).abs() < 1e-12);
        assert!((p.y - (0.051 + 0.0868)).abs() < 1e-12);
        assert!((p.z - (-0.25 - 0.25 * 1.0f64.cos())).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_central_finite_differences() {
        let leg = aliengo_left_front();
        let q = [0.3, 0.7, -1.4];
        let jac = leg.foot_jacobian(&q);
        let h = 1e-6;
        for j in 0..3 {
            let (mut qp, mut qm) = (q, q);
            qp[j] += h;
            qm[j] -= h;
            let fd = (leg.foot_position(&qp) - leg.foot_position(&qm)) / (2.0 * h);
            assert!(
                (fd - jac.column(j)).norm() < 1e-8,
                "column {j}: {fd} vs {}",
                jac.column(j)
            );
        }
    }

    #[test]
    fn unreachable_points_are_reported() {
        let leg = aliengo_left_front();
        let far = leg.hip_origin + Vector3::new(0.0, 0.0, -0.7);
        assert_eq!(leg.inverse(&far), Err(Unreachable::OutOfReach));
        let inside = leg.hip_origin + Vector3::new(0.0, 0.01, 0.01);
        assert_eq!(leg.inverse(&inside), Err(Unreachable::InsideHipOffset));
        let nan = Vector3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(leg.inverse(&nan), Err(Unreachable::NotFinite));
    }

    #[test]
    fn angle_wrapping_stays_in_half_open_interval() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}

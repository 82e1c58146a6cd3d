//! Single-rigid-body dynamics, linearised about the reference yaw and discretised by forward
//! Euler at the MPC step (the convex MPC of Di Carlo et al., 2018).
//!
//! Everything is in the terrain frame (x downhill along the ramp, z along its normal).
//! State `x = [theta (roll, pitch, yaw), p (CoM position), omega (angular velocity), v (CoM
//! velocity)]`; input `u = [f_LF, f_RF, f_LH, f_RH]`, the ground forces on the feet.
//!
//! ```text
//! theta' = Rz(yaw)^T omega          (small roll and pitch)
//! p'     = v
//! omega' = I^-1 sum_i r_i x f_i     (I: inertia in the terrain frame, r_i: foot - CoM)
//! v'     = sum_i f_i / m + g
//! ```

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// Number of state variables.
pub const STATE_DIM: usize = 12;
/// Number of inputs (three force components on each of four feet).
pub const INPUT_DIM: usize = 12;

/// A state vector of the single rigid body.
pub type State = SVector<f64, STATE_DIM>;

/// The discrete model x_{k+1} = A x_k + B u_k + c for one step.
#[derive(Clone, Debug)]
pub struct DiscreteModel {
    /// State transition.
    pub a: SMatrix<f64, STATE_DIM, STATE_DIM>,
    /// Input matrix.
    pub b: SMatrix<f64, STATE_DIM, INPUT_DIM>,
    /// Affine gravity term.
    pub c: State,
}

/// Skew-symmetric matrix of `r`: `skew(r) f = r x f`.
pub fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// The discrete model for lever arms `r` (foot minus CoM), inverse inertia `inertia_inv`
/// (terrain frame), mass, gravity (terrain frame), reference yaw and step `dt`.
pub fn discretise(
    r: &[Vector3<f64>; 4],
    inertia_inv: &Matrix3<f64>,
    mass: f64,
    gravity: &Vector3<f64>,
    yaw: f64,
    dt: f64,
) -> DiscreteModel {
    let mut a = SMatrix::<f64, STATE_DIM, STATE_DIM>::identity();
    let (s, c) = yaw.sin_cos();
    let rz_t = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    a.fixed_view_mut::<3, 3>(0, 6).copy_from(&(rz_t * dt));
    a.fixed_view_mut::<3, 3>(3, 9)
        .copy_from(&(Matrix3::identity() * dt));
    let mut b = SMatrix::<f64, STATE_DIM, INPUT_DIM>::zeros();
    for (i, r_i) in r.iter().enumerate() {
        b.fixed_view_mut::<3, 3>(6, 3 * i)
            .copy_from(&(inertia_inv * skew(r_i) * dt));
        b.fixed_view_mut::<3, 3>(9, 3 * i)
            .copy_from(&(Matrix3::identity() * (dt / mass)));
    }
    let mut affine = State::zeros();
    affine.fixed_rows_mut::<3>(9).copy_from(&(gravity * dt));
    DiscreteModel { a, b, c: affine }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_supporting_forces_keep_the_body_still() {
        let g = Vector3::new(0.3, 0.0, -1.6);
        let mass = 25.0;
        let r = [
            Vector3::new(0.24, 0.14, -0.3),
            Vector3::new(0.24, -0.14, -0.3),
            Vector3::new(-0.24, 0.14, -0.3),
            Vector3::new(-0.24, -0.14, -0.3),
        ];
        let model = discretise(&r, &Matrix3::identity(), mass, &g, 0.0, 0.04);
        // Equal forces cancelling gravity: zero net force, zero net moment by symmetry?
        // Not quite: the tangential part acts below the CoM and pitches the body. The
        // linear momentum balance must still hold exactly.
        let f = -g * mass / 4.0;
        let u = SVector::<f64, INPUT_DIM>::from_iterator((0..4).flat_map(|_| [f.x, f.y, f.z]));
        let next = model.a * State::zeros() + model.b * u + model.c;
        assert!(
            next.fixed_rows::<3>(9).norm() < 1e-12,
            "linear velocity stays zero"
        );
        let moment: Vector3<f64> = r.iter().map(|ri| ri.cross(&f)).sum();
        assert!((next.fixed_rows::<3>(6) - moment * 0.04).norm() < 1e-12);
    }

    #[test]
    fn skew_is_the_cross_product() {
        let r = Vector3::new(1.0, -2.0, 0.5);
        let f = Vector3::new(0.3, 0.7, -1.1);
        assert!((skew(&r) * f - r.cross(&f)).norm() < 1e-15);
    }
}

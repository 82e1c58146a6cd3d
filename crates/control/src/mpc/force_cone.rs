//! The inequality constraints of one planned foot force `f = (f_x, f_y, f_n)` (terrain
//! frame) in conic form, `G f + s = h` with the slack `s` in the cone `R+ x Q3`:
//!
//! - the bound `f_n <= f_max`: `s_b = f_max - f_n >= 0`;
//! - the exact friction cone `|(f_x, f_y)| <= mu f_n`: `s_c = (mu f_n, f_x, f_y)` in the
//!   second-order cone `Q3 = {(t, v): t >= |v|}`.
//!
//! With it, what a primal-dual interior-point method needs of that cone: the Jordan product
//! and its inverse, the Nesterov-Todd scaling of a slack and a multiplier, and the longest
//! step that stays inside (L. Vandenberghe, "The CVXOPT linear and quadratic cone program
//! solvers", 2010, sections 2 and 4).

use nalgebra::{Matrix3, Vector3};

/// A point of `R+ x Q3` (or of its ambient space): the bound's entry, then the cone's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ConePoint {
    /// The bound's entry.
    pub bound: f64,
    /// The second-order cone's entries (t, v).
    pub cone: Vector3<f64>,
}

impl ConePoint {
    /// The identity element `e` of the cone's Jordan algebra.
    pub fn identity() -> Self {
        Self {
            bound: 1.0,
            cone: Vector3::x(),
        }
    }

    /// `G f` for the force `f`.
    pub fn of_force(f: &Vector3<f64>, mu: f64) -> Self {
        Self {
            bound: f.z,
            cone: -Vector3::new(mu * f.z, f.x, f.y),
        }
    }

    /// `G^T y` for this point `y`.
    pub fn to_force(self, mu: f64) -> Vector3<f64> {
        Vector3::new(-self.cone.y, -self.cone.z, self.bound - mu * self.cone.x)
    }

    /// `h`, the constant side of `G f + s = h`.
    pub fn limits(f_max: f64) -> Self {
        Self {
            bound: f_max,
            cone: Vector3::zeros(),
        }
    }

    /// `self + alpha other`.
    pub fn plus(&self, alpha: f64, other: &Self) -> Self {
        Self {
            bound: self.bound + alpha * other.bound,
            cone: self.cone + other.cone * alpha,
        }
    }

    /// `alpha self`.
    pub fn scaled(&self, alpha: f64) -> Self {
        Self {
            bound: alpha * self.bound,
            cone: self.cone * alpha,
        }
    }

    /// The inner product.
    pub fn dot(&self, other: &Self) -> f64 {
        self.bound * other.bound + self.cone.dot(&other.cone)
    }

    /// The largest absolute entry.
    pub fn amax(&self) -> f64 {
        self.bound.abs().max(self.cone.amax())
    }

    /// The Jordan product `self o other`.
    pub fn jordan(&self, other: &Self) -> Self {
        let (u, v) = (&self.cone, &other.cone);
        Self {
            bound: self.bound * other.bound,
            cone: Vector3::new(u.dot(v), u.x * v.y + v.x * u.y, u.x * v.z + v.x * u.z),
        }
    }

    /// The `w` with `self o w = v`, for `self` inside the cone.
    pub fn jordan_divide(&self, v: &Self) -> Self {
        let l = &self.cone;
        let w0 = (l.x * v.cone.x - l.y * v.cone.y - l.z * v.cone.z)
            / (l.x * l.x - l.y * l.y - l.z * l.z);
        Self {
            bound: v.bound / self.bound,
            cone: Vector3::new(w0, (v.cone.y - w0 * l.y) / l.x, (v.cone.z - w0 * l.z) / l.x),
        }
    }

    /// How far outside the cone the point lies: the smallest `a` with `self + a e` on the
    /// boundary (negative inside).
    pub fn depth_outside(&self) -> f64 {
        (-self.bound).max(self.cone.yz().norm() - self.cone.x)
    }

    /// The longest step `alpha >= 0` with `self + alpha d` in the cone (`self` inside);
    /// infinite when the ray stays inside.
    pub fn step_to_boundary(&self, d: &Self) -> f64 {
        let bound = if d.bound < 0.0 {
            -self.bound / d.bound
        } else {
            f64::INFINITY
        };
        // (x0 + a d0)^2 - |x1 + a d1|^2 = qa a^2 + 2 qb a + qc, positive at a = 0. Its first
        // positive root is where the ray leaves the cone: the ray cannot cross into the
        // mirrored cone without passing the apex, where the quadratic is zero too.
        let (x, dx) = (&self.cone, &d.cone);
        let qa = dx.x * dx.x - dx.yz().norm_squared();
        let qb = x.x * dx.x - x.yz().dot(&dx.yz());
        let qc = x.x * x.x - x.yz().norm_squared();
        let disc = qb * qb - qa * qc;
        let cone = if (qa < 0.0 || qb < 0.0) && disc >= 0.0 {
            qc / (disc.sqrt() - qb)
        } else {
            f64::INFINITY
        };
        bound.min(cone)
    }
}

/// The Nesterov-Todd scaling `W` of a slack `s` and a multiplier `z` inside the cone: the
/// symmetric `W` with `W z = W^-1 s` (= `lambda`, the scaled point), an automorphism of the
/// cone. On `Q3`, `W = beta [w0, w1^T; w1, I + w1 w1^T / (1 + w0)]` with `w^T J w = 1`
/// (its square is `beta^2 (2 w w^T - J)`).
#[derive(Clone, Copy, Debug)]
pub(super) struct NtScaling {
    /// `sqrt(s_b / z_b)`.
    bound: f64,
    /// `beta = (|s|_J / |z|_J)^(1/2)`.
    beta: f64,
    /// The scaling point `w`, `w^T J w = 1`.
    w: Vector3<f64>,
}

/// `J v`, the reflection of the second-order cone's quadratic form.
fn reflect(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, -v.z)
}

/// `sqrt(t^2 - |v|^2)` of a point inside `Q3`.
fn cone_norm(v: &Vector3<f64>) -> f64 {
    ((v.x - v.yz().norm()) * (v.x + v.yz().norm())).sqrt()
}

impl NtScaling {
    /// The scaling of `s` and `z`, both strictly inside the cone.
    pub fn new(s: &ConePoint, z: &ConePoint) -> Self {
        let (s_norm, z_norm) = (cone_norm(&s.cone), cone_norm(&z.cone));
        let s_bar = s.cone / s_norm;
        let z_bar = z.cone / z_norm;
        let gamma = ((1.0 + s_bar.dot(&z_bar)) / 2.0).sqrt();
        Self {
            bound: (s.bound / z.bound).sqrt(),
            beta: (s_norm / z_norm).sqrt(),
            w: (s_bar + reflect(&z_bar)) / (2.0 * gamma),
        }
    }

    /// `[w0, w1^T; w1, I + w1 w1^T / (1 + w0)] v`, `w` being the scaling point or its
    /// reflection (which gives the inverse).
    fn hyperbolic(w: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let (w1, v1) = (w.yz(), v.yz());
        let tail = v1 + w1 * (v.x + w1.dot(&v1) / (1.0 + w.x));
        Vector3::new(w.x * v.x + w1.dot(&v1), tail.x, tail.y)
    }

    /// `W v`.
    pub fn apply(&self, v: &ConePoint) -> ConePoint {
        ConePoint {
            bound: self.bound * v.bound,
            cone: Self::hyperbolic(&self.w, &v.cone) * self.beta,
        }
    }

    /// `W^-1 v`.
    pub fn apply_inverse(&self, v: &ConePoint) -> ConePoint {
        ConePoint {
            bound: v.bound / self.bound,
            cone: Self::hyperbolic(&reflect(&self.w), &v.cone) / self.beta,
        }
    }

    /// `W^-2` as (the bound's entry, the cone's block): `(2 J w w^T J - J) / beta^2`.
    fn inverse_squared(&self) -> (f64, Matrix3<f64>) {
        let jw = reflect(&self.w);
        let j = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        let cone = (jw * jw.transpose() * 2.0 - j) / (self.beta * self.beta);
        (1.0 / (self.bound * self.bound), cone)
    }

    /// `G^T W^-2 G`, the force's block of the Newton system.
    pub fn force_block(&self, mu: f64) -> Matrix3<f64> {
        let (bound, cone) = self.inverse_squared();
        // G's cone rows are -(mu f_n, f_x, f_y): C f with C selecting and scaling.
        let c = Matrix3::new(0.0, 0.0, mu, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let mut block = c.transpose() * cone * c;
        block[(2, 2)] += bound;
        block
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inside(bound: f64, t: f64, a: f64, b: f64) -> ConePoint {
        ConePoint {
            bound,
            cone: Vector3::new(t, a, b),
        }
    }

    #[test]
    fn the_scaling_maps_the_multiplier_and_the_slack_to_one_point() {
        let s = inside(0.7, 2.0, 0.3, -1.1);
        let z = inside(3.1, 0.9, -0.5, 0.2);
        let w = NtScaling::new(&s, &z);
        let (a, b) = (w.apply(&z), w.apply_inverse(&s));
        assert!((a.bound - b.bound).abs() < 1e-12 && (a.cone - b.cone).norm() < 1e-12);
        // lambda^T lambda = s^T z: the scaled point carries the duality gap.
        assert!((a.dot(&a) - s.dot(&z)).abs() < 1e-12);
        let back = w.apply_inverse(&w.apply(&s));
        assert!((back.cone - s.cone).norm() < 1e-12);
        // W^-2 as a matrix is the inverse applied twice.
        let (_, inverse_squared) = w.inverse_squared();
        let twice = w.apply_inverse(&w.apply_inverse(&s)).cone;
        assert!((inverse_squared * s.cone - twice).norm() < 1e-12);
    }

    #[test]
    fn the_scaling_holds_near_the_boundary() {
        // A multiplier almost on the boundary beside a slack deep inside, as at the end of a
        // solve where the cone is not active.
        let s = inside(25.0, 14.26, -3.34, 0.92);
        for gap in [1e-2, 1e-5, 1e-8] {
            let tail = nalgebra::Vector2::new(0.0018772, -0.00051628);
            let z = inside(1e-8, tail.norm() * (1.0 + gap), tail.x, tail.y);
            let w = NtScaling::new(&s, &z);
            let (a, b) = (w.apply(&z), w.apply_inverse(&s));
            assert!((a.cone - b.cone).norm() < 1e-9 * a.cone.norm(), "{gap}");
            assert!((a.dot(&a) - s.dot(&z)).abs() < 1e-9 * s.dot(&z), "{gap}");
        }
    }

    #[test]
    fn jordan_division_inverts_the_product() {
        let l = inside(0.4, 1.5, 0.2, 0.9);
        let v = inside(-0.3, 0.1, 2.0, -0.7);
        let w = l.jordan_divide(&v);
        let back = l.jordan(&w);
        assert!((back.bound - v.bound).abs() < 1e-12 && (back.cone - v.cone).norm() < 1e-12);
    }

    #[test]
    fn the_step_to_the_boundary_ends_on_it() {
        let x = inside(0.5, 1.0, 0.2, -0.1);
        for d in [
            inside(0.1, -1.0, 0.3, 0.2),
            inside(0.1, 0.2, 2.0, 0.0),
            inside(-1.0, 0.5, 0.0, 0.1),
            inside(0.0, 0.0, -0.3, 0.4),
        ] {
            let alpha = x.step_to_boundary(&d);
            assert!(alpha.is_finite() && alpha > 0.0);
            let end = x.plus(alpha, &d);
            assert!(end.depth_outside().abs() < 1e-12, "{d:?}: {end:?}");
        }
        // A ray into the cone's interior never leaves it.
        assert!(
            x.step_to_boundary(&inside(1.0, 1.0, 0.1, 0.0))
                .is_infinite()
        );
    }

    #[test]
    fn the_force_block_is_g_transpose_w_minus_two_g() {
        let s = inside(0.7, 2.0, 0.3, -1.1);
        let z = inside(3.1, 0.9, -0.5, 0.2);
        let w = NtScaling::new(&s, &z);
        let mu = 0.8;
        let f = Vector3::new(0.3, -1.2, 2.5);
        let scaled = w.apply_inverse(&w.apply_inverse(&ConePoint::of_force(&f, mu)));
        assert!((w.force_block(mu) * f - scaled.to_force(mu)).norm() < 1e-12);
        // G^T is the adjoint of G.
        let y = inside(0.4, -0.2, 1.3, 0.6);
        let g = Vector3::new(-0.7, 0.1, 0.9);
        assert!((ConePoint::of_force(&g, mu).dot(&y) - g.dot(&y.to_force(mu))).abs() < 1e-12);
    }
}

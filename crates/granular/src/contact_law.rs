//! The particle contact law: Hertz normal force with restitution damping, Mindlin tangential
//! spring with history and a Coulomb limit (static and dynamic), and type C (elastic-plastic
//! spring) rolling resistance.
//!
//! - Normal: `F_n = 4/3 E* sqrt(R*) d^1.5 + a sqrt(S_n m*) d'`, `S_n = 2 E* sqrt(R* d)`, never
//!   attractive. The damping constant `a` is found once per material pair by integrating the
//!   dimensionless Hertz impact, so that a head-on collision rebounds with exactly the
//!   pair's coefficient of restitution, whatever the speed (the damping scales as `d^1/4`).
//! - Tangential: spring `k_t = 8 G* sqrt(R* d)` on the accumulated tangential displacement
//!   (rotated into the current tangent plane each step) plus the same damping; the contact
//!   sticks until the spring force exceeds `mu_s F_n`, then slides at `mu_d F_n` until the
//!   trial force falls back under it.
//! - Rolling: a spring `k_r = k_t R*^2` on the relative rolling rotation, its moment capped
//!   at `mu_r r_r F_n` with `r_r` the rolling radius, centre to contact point (averaged over
//!   a pair so that the two moments stay equal and opposite); this is the "type C" model of
//!   the reference DEM code (elastic-plastic spring, no damper).
//! - Twisting: the Hertz contact patch (radius `a = sqrt(R* d)`) resists spin about the
//!   normal with the torsional stiffness `16/3 G* a^3` up to its Coulomb limit
//!   `3 pi / 16 mu a F_n` (Deresiewicz). Without it a particle set spinning about the normal
//!   would spin for ever.

use nalgebra::Vector3;

use crate::material::{Material, PairModuli, SurfacePair};

/// What a contact remembers from one step to the next.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactHistory {
    /// Accumulated tangential displacement, m.
    pub shear: Vector3<f64>,
    /// Rolling-spring moment on the first body, N m.
    pub rolling: Vector3<f64>,
    /// Twisting moment on the first body about the normal, N m.
    pub twisting: f64,
    /// Whether the contact is sliding (dynamic friction applies).
    pub sliding: bool,
}

/// Everything the law needs about one kind of contact (gravel-gravel, gravel-steel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Effective moduli.
    pub moduli: PairModuli,
    /// Friction, rolling and restitution figures.
    pub surface: SurfacePair,
    /// Dimensionless damping constant `a` (0 for perfectly elastic contact).
    pub damping: f64,
}

/// Geometry and kinematics of one contact, seen from body 1 (`normal` points from body 2 to
/// body 1).
#[derive(Clone, Copy, Debug)]
pub struct ContactState {
    /// Overlap, m (positive).
    pub overlap: f64,
    /// Unit normal from body 2 towards body 1.
    pub normal: Vector3<f64>,
    /// Effective radius R*, m.
    pub radius: f64,
    /// Rolling radius: distance from the centre to the contact point, m.
    pub rolling_radius: f64,
    /// Effective mass m*, kg.
    pub mass: f64,
    /// Velocity of body 1 minus body 2 at the contact point, m/s.
    pub relative_velocity: Vector3<f64>,
    /// Angular velocity of body 1 minus body 2, rad/s.
    pub relative_spin: Vector3<f64>,
}

/// Force and rolling moment on body 1 (body 2 receives the opposite).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Normal plus tangential force on body 1, N.
    pub force: Vector3<f64>,
    /// Tangential part of `force`, N (its moment arm is the caller's).
    pub tangential: Vector3<f64>,
    /// Rolling and twisting resistance moment on body 1, N m.
    pub rolling_moment: Vector3<f64>,
}

impl ContactLaw {
    /// The law for materials `a` and `b` with surface figures `surface`.
    pub fn new(a: &Material, b: &Material, surface: SurfacePair) -> Self {
        Self {
            moduli: PairModuli::of(a, b),
            surface,
            damping: damping_for_restitution(surface.restitution),
        }
    }

    /// Force of one step of length `dt`, updating `history`.
    pub fn force(&self, c: &ContactState, history: &mut ContactHistory, dt: f64) -> ContactForce {
        let n = c.normal;
        let sqrt_rd = (c.radius * c.overlap).sqrt();
        let stiffness_n = 2.0 * self.moduli.youngs * sqrt_rd;
        let elastic = 4.0 / 3.0 * self.moduli.youngs * sqrt_rd * c.overlap;
        let v_n = c.relative_velocity.dot(&n);
        // d' = -v_n: a closing contact (v_n < 0) is pushed apart harder.
        let gamma_n = self.damping * (stiffness_n * c.mass).sqrt();
        let normal_force = (elastic - gamma_n * v_n).max(0.0);

        let v_t = c.relative_velocity - v_n * n;
        history.shear = rotate_into_plane(&history.shear, &n) + v_t * dt;
        let stiffness_t = 8.0 * self.moduli.shear * sqrt_rd;
        let gamma_t = self.damping * (stiffness_t * c.mass).sqrt();
        let trial = -stiffness_t * history.shear - gamma_t * v_t;
        let trial_norm = trial.norm();
        let limit = if history.sliding {
            self.surface.dynamic_friction
        } else {
            self.surface.static_friction
        } * normal_force;
        let tangential = if trial_norm > limit && trial_norm > 0.0 {
            history.sliding = true;
            let capped = trial * (self.surface.dynamic_friction * normal_force / trial_norm);
            history.shear = if stiffness_t > 0.0 {
                -capped / stiffness_t
            } else {
                Vector3::zeros()
            };
            capped
        } else {
            history.sliding = false;
            trial
        };

        let spin_n = c.relative_spin.dot(&n);
        let spin = c.relative_spin - spin_n * n;
        let stiffness_r = stiffness_t * c.radius * c.radius;
        let mut rolling = rotate_into_plane(&history.rolling, &n) - stiffness_r * spin * dt;
        let rolling_limit = self.surface.rolling_resistance * c.rolling_radius * normal_force;
        let rolling_norm = rolling.norm();
        if rolling_norm > rolling_limit && rolling_norm > 0.0 {
            rolling *= rolling_limit / rolling_norm;
        }
        history.rolling = rolling;
        let patch = sqrt_rd;
        let stiffness_w = 16.0 / 3.0 * self.moduli.shear * patch.powi(3);
        let twist_limit =
            3.0 * std::f64::consts::PI / 16.0 * self.surface.static_friction * patch * normal_force;
        history.twisting =
            (history.twisting - stiffness_w * spin_n * dt).clamp(-twist_limit, twist_limit);
        ContactForce {
            force: normal_force * n + tangential,
            tangential,
            rolling_moment: rolling + history.twisting * n,
        }
    }
}

/// `v` turned into the plane normal to `n`, keeping its length (the contact frame rotates
/// with the bodies; the spring must not shrink because of it).
fn rotate_into_plane(v: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    let norm = v.norm();
    if norm == 0.0 {
        return *v;
    }
    let projected = v - v.dot(n) * n;
    let p = projected.norm();
    if p > 1e-12 * norm {
        projected * (norm / p)
    } else {
        Vector3::zeros()
    }
}

/// Rebound speed over impact speed of the dimensionless Hertz impact
/// `x'' = -x^1.5 - a sqrt(1.5) x^0.25 x'` (force never attractive), from `x = 0, x' = 1`.
pub fn restitution_of_damping(damping: f64) -> f64 {
    let c = damping * 1.5f64.sqrt();
    let accel = |x: f64, v: f64| -> f64 {
        let x = x.max(0.0);
        (-(x.powf(1.5)) - c * x.powf(0.25) * v).min(0.0)
    };
    let (mut x, mut v) = (0.0f64, 1.0f64);
    let h = 2e-4;
    // The undamped contact lasts 3.2 time units; a heavily damped one a little longer.
    for _ in 0..200_000 {
        // Classical Runge-Kutta on (x, v).
        let (k1x, k1v) = (v, accel(x, v));
        let (k2x, k2v) = (
            v + 0.5 * h * k1v,
            accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * h * k2v,
            accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v),
        );
        let (k4x, k4v) = (v + h * k3v, accel(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x <= 0.0 && v < 0.0 {
            return -v;
        }
    }
    // Overdamped: the bodies never separate with speed.
    0.0
}

/// The damping constant whose impact rebounds with `restitution` (bisection; the rebound
/// falls monotonically with the damping). Each restitution is fitted once per process (a
/// few tenths of a second of impacts integrated) and remembered: the fit is a pure function
/// of its argument, so every caller gets the same bits.
pub fn damping_for_restitution(restitution: f64) -> f64 {
    static FITTED: std::sync::Mutex<Vec<(u64, f64)>> = std::sync::Mutex::new(Vec::new());
    let key = restitution.to_bits();
    let remembered = |fitted: &[(u64, f64)]| fitted.iter().find(|(k, _)| *k == key).map(|e| e.1);
    if let Some(a) = FITTED.lock().ok().and_then(|f| remembered(&f)) {
        return a;
    }
    let a = fit_damping(restitution);
    if let Ok(mut fitted) = FITTED.lock()
        && remembered(&fitted).is_none()
    {
        fitted.push((key, a));
    }
    a
}

/// [`damping_for_restitution`]'s bisection.
fn fit_damping(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, 8.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if restitution_of_damping(mid) > restitution {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_reproduces_the_restitution_it_was_fitted_to() {
        for e in [0.3, 0.46, 0.6, 0.9] {
            let a = damping_for_restitution(e);
            assert!((restitution_of_damping(a) - e).abs() < 1e-6, "e {e}");
            // Remembered: the same bits as a fresh fit.
            assert_eq!(
                damping_for_restitution(e).to_bits(),
                fit_damping(e).to_bits()
            );
        }
        assert!((restitution_of_damping(0.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn sticking_contact_switches_to_dynamic_friction_once_it_slips() {
        let law = ContactLaw::new(
            &Material::GRAVEL.softened(1000.0),
            &Material::GRAVEL.softened(1000.0),
            SurfacePair {
                static_friction: 0.6,
                dynamic_friction: 0.4,
                rolling_resistance: 0.0,
                restitution: 1.0,
            },
        );
        let mut history = ContactHistory::default();
        let state = ContactState {
            overlap: 1e-4,
            normal: Vector3::z(),
            radius: 0.005,
            rolling_radius: 0.005,
            mass: 1e-3,
            relative_velocity: Vector3::new(0.01, 0.0, 0.0),
            relative_spin: Vector3::zeros(),
        };
        let mut last = ContactForce::default();
        for _ in 0..2000 {
            last = law.force(&state, &mut history, 1e-5);
        }
        let normal = last.force.z;
        assert!(history.sliding);
        assert!((last.tangential.norm() - 0.4 * normal).abs() < 1e-9 * normal);
        assert!(last.tangential.x < 0.0, "friction opposes the slip");
    }
}

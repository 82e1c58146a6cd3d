//! The front-leg trajectory generator of the sliding gait (SPEC section 4).
//!
//! Sampled at the task servo rate f_s: t_k = k / f_s, phi_k = 2 pi f t_k,
//!
//! ```text
//! x[k] = v L_plus s_k   (s_k >= 0)        x[k] = v L_swing s_k   (s_k < 0)
//! y[k] = 0
//! z[k] = -z0 + v H_swing c_k
//! p_foot[k] = p_home[k] + (x, y, z)[k] + p_steer[k]
//! p_steer[k] = (g - 1) (x, 0, 0)[k]   (the stroke scaled by g per foot; g = 1, no steering,
//!                                        unless the controller steers)
//! p_home[k+1] = (1 - a) p_home[k] + a p_home_input
//! ```
//!
//! The foot rises at c = 1 (phi = 0), moves forward by v L_plus while high, presses down at
//! phi = pi and strokes back by v L_swing: the stance half pushes the body forward.

use nalgebra::Vector3;

/// The generator's parameters (see [`crate::slide::SlideParams`] for defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryParams {
    /// Commanded forward velocity v, m/s.
    pub speed: f64,
    /// Step frequency f, Hz.
    pub step_frequency: f64,
    /// Reduced forward amplitude L_plus, s (x amplitude is v L_plus).
    pub forward_amplitude: f64,
    /// Nominal swing length L_swing, s (x amplitude is v L_swing).
    pub swing_length: f64,
    /// Swing height H_swing, s (z amplitude is v H_swing).
    pub swing_height: f64,
    /// Reference height z0 of the foot below the hip plane, m.
    pub reference_height: f64,
    /// Smoothing factor a of the home position, 0 < a < 1 (per servo sample).
    pub home_smoothing: f64,
}

/// One sample of the generator for one leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootReference {
    /// Foot position in the base frame, m.
    pub position: Vector3<f64>,
    /// Foot velocity in the base frame, m/s (derivative of the periodic part).
    pub velocity: Vector3<f64>,
}

/// Stateful generator for one leg: the smoothed home position is its state.
#[derive(Clone, Debug)]
pub struct FootTrajectory {
    params: TrajectoryParams,
    home: Vector3<f64>,
    home_input: Vector3<f64>,
}

impl FootTrajectory {
    /// Starts with the home position at `initial_home` (where the foot is) converging to
    /// `home_input`.
    pub fn new(
        params: TrajectoryParams,
        initial_home: Vector3<f64>,
        home_input: Vector3<f64>,
    ) -> Self {
        Self {
            params,
            home: initial_home,
            home_input,
        }
    }

    /// The periodic offset (x, 0, z) and its time derivative at time `t` since the start.
    pub fn offset(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let p = &self.params;
        let omega = std::f64::consts::TAU * p.step_frequency;
        let (s, c) = (omega * t).sin_cos();
        let amplitude = if s >= 0.0 {
            p.forward_amplitude
        } else {
            p.swing_length
        };
        let x = p.speed * amplitude * s;
        let z = -p.reference_height + p.speed * p.swing_height * c;
        let xdot = p.speed * amplitude * omega * c;
        let zdot = -p.speed * p.swing_height * omega * s;
        (Vector3::new(x, 0.0, z), Vector3::new(xdot, 0.0, zdot))
    }

    /// Sample k at time `t`: returns the reference, then advances the home smoothing.
    pub fn sample(&mut self, t: f64) -> FootReference {
        self.sample_steered(t, 1.0)
    }

    /// Sample k at time `t` with the stroke along x scaled by `stroke_scale`: the steering
    /// term `p_steer = (stroke_scale - 1) (x, 0, 0)[k]` (1 gives SPEC's `p_steer = 0`).
    pub fn sample_steered(&mut self, t: f64, stroke_scale: f64) -> FootReference {
        let (offset, rate) = self.offset(t);
        let steer = Vector3::new(stroke_scale, 1.0, 1.0);
        let reference = FootReference {
            position: self.home + offset.component_mul(&steer),
            velocity: rate.component_mul(&steer),
        };
        let a = self.params.home_smoothing;
        self.home = (1.0 - a) * self.home + a * self.home_input;
        reference
    }

    /// The current smoothed home position.
    pub fn home(&self) -> Vector3<f64> {
        self.home
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> TrajectoryParams {
        TrajectoryParams {
            speed: 0.2,
            step_frequency: 1.0,
            forward_amplitude: 0.15,
            swing_length: 0.35,
            swing_height: 0.25,
            reference_height: 0.1,
            home_smoothing: 0.01,
        }
    }

    #[test]
    fn offset_follows_the_piecewise_formula() {
        let traj = FootTrajectory::new(params(), Vector3::zeros(), Vector3::zeros());
        let (quarter, _) = traj.offset(0.25);
        assert!(
            (quarter.x - 0.2 * 0.15).abs() < 1e-12,
            "forward amplitude v L_plus"
        );
        let (three_quarters, _) = traj.offset(0.75);
        assert!(
            (three_quarters.x + 0.2 * 0.35).abs() < 1e-12,
            "backward amplitude v L_swing"
        );
        let (top, _) = traj.offset(0.0);
        assert!((top.z - (-0.1 + 0.2 * 0.25)).abs() < 1e-12);
        assert_eq!(top.y, 0.0);
    }

    #[test]
    fn velocity_is_the_derivative_of_the_offset() {
        let traj = FootTrajectory::new(params(), Vector3::zeros(), Vector3::zeros());
        for t in [0.1, 0.3, 0.6, 0.9] {
            let h = 1e-6;
            let fd = (traj.offset(t + h).0 - traj.offset(t - h).0) / (2.0 * h);
            assert!((fd - traj.offset(t).1).norm() < 1e-6, "t {t}");
        }
    }

    #[test]
    fn home_converges_geometrically_to_its_input() {
        let mut traj = FootTrajectory::new(params(), Vector3::new(1.0, 0.0, 0.0), Vector3::zeros());
        for _ in 0..100 {
            traj.sample(0.0);
        }
        assert!((traj.home().x - 0.99f64.powi(100)).abs() < 1e-12);
    }
}

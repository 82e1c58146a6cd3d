//! What the robot knows of the ground from its own senses, for the decision: the slope
//! (from the walker's feet plane while walking, from the trunk attitude on the belly: the
//! controller switch gives it; low-passed over 0.5 s), the speed (odometry), and the torso friction, from the
//! slide's own deceleration against the slope, or a stated prior until the robot has slid.
//!
//! The friction estimate: while the belly slides faster than 5 cm/s, the acceleration along
//! the slope over 0.25 s gives `mu_d = (g sin a - dv/dt) / (g cos a)`; its running mean over
//! the samples is turned into `mu_s = mu_d / 0.85` (the study's ratio). The front legs'
//! thrust pushes the robot forward, so the estimate errs low where the thrust is a sizeable
//! part of the force (slow slides); the record keeps the estimate next to the truth.

use glissade_model::Observation;
use glissade_model::scenario::DEFAULT_MU_D_RATIO;
use nalgebra::Vector3;

/// The slide counts for the friction estimate above this speed, m/s.
const SLIDING_SPEED_MPS: f64 = 0.05;
/// Window of the deceleration's finite difference, s.
const DECELERATION_WINDOW_S: f64 = 0.25;
/// Time constant of the slope estimate's low-pass filter, s (the thrust gait rocks the
/// trunk, the trot rocks the feet plane).
const SLOPE_FILTER_S: f64 = 0.5;

/// The estimates at one decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimates {
    /// Slope under the robot, rad.
    pub slope_rad: f64,
    /// Speed along the ground, m/s.
    pub speed_mps: f64,
    /// Torso static friction: the estimate once the robot has slid, the prior before.
    pub mu_s: f64,
    /// True once `mu_s` comes from the robot's own slides.
    pub mu_measured: bool,
}

/// Keeps the running estimates.
#[derive(Clone, Debug)]
pub struct Estimator {
    gravity: f64,
    prior_mu_s: f64,
    last_sliding: Option<(f64, f64)>,
    /// Filtered slope (rad) and when it was last updated.
    slope: Option<(f64, f64)>,
    mu_d_sum: f64,
    mu_d_count: usize,
}

impl Estimator {
    /// An estimator for a planet of `gravity` (m/s^2) with the friction `prior_mu_s`.
    pub fn new(gravity: f64, prior_mu_s: f64) -> Self {
        Self {
            gravity,
            prior_mu_s,
            last_sliding: None,
            slope: None,
            mu_d_sum: 0.0,
            mu_d_count: 0,
        }
    }

    /// The estimate of torso friction from the slides so far, if any.
    pub fn measured_mu_s(&self) -> Option<f64> {
        (self.mu_d_count > 0).then(|| self.mu_d_sum / self.mu_d_count as f64 / DEFAULT_MU_D_RATIO)
    }

    /// Updates the estimates with `obs`; `slope_rad` is the switch's slope estimate and
    /// `sliding` whether the slider is in charge (the belly on the ground).
    pub fn update(&mut self, obs: &Observation, slope_rad: f64, sliding: bool) -> Estimates {
        let slope_rad = match self.slope {
            Some((filtered, t)) => {
                let blend = ((obs.time - t) / SLOPE_FILTER_S).clamp(0.0, 1.0);
                filtered + blend * (slope_rad - filtered)
            }
            None => slope_rad,
        };
        self.slope = Some((slope_rad, obs.time));
        let downhill = Vector3::new(slope_rad.cos(), 0.0, -slope_rad.sin());
        let along = obs.base.linear_velocity.dot(&downhill);
        let speed = obs.base.linear_velocity.norm();
        if sliding && along > SLIDING_SPEED_MPS {
            match self.last_sliding {
                Some((t0, v0)) if obs.time - t0 >= DECELERATION_WINDOW_S => {
                    let acceleration = (along - v0) / (obs.time - t0);
                    let g = self.gravity;
                    let mu_d = (g * slope_rad.sin() - acceleration) / (g * slope_rad.cos());
                    if mu_d.is_finite() && mu_d > 0.0 {
                        self.mu_d_sum += mu_d;
                        self.mu_d_count += 1;
                    }
                    self.last_sliding = Some((obs.time, along));
                }
                Some(_) => {}
                None => self.last_sliding = Some((obs.time, along)),
            }
        } else {
            self.last_sliding = None;
        }
        let measured = self.measured_mu_s();
        Estimates {
            slope_rad,
            speed_mps: speed,
            mu_s: measured.unwrap_or(self.prior_mu_s),
            mu_measured: measured.is_some(),
        }
    }
}

//! What the robot knows of the ground from its own senses, for the decision: the slope
//! (from the walker's feet plane while walking, low-passed over 0.5 s; on the belly, from
//! the direction of the trunk's displacement over the last thrust cycle once it slides
//! faster than 10 cm/s on average; held during manoeuvres), the speed (odometry), and the
//! torso friction, from the slide's own deceleration against the slope, or a stated prior
//! until the robot has slid.
//!
//! The friction estimate is a force balance on the whole sliding robot, along and across
//! the slope, over windows of two thrust cycles (1.33 s at the gait's 1.5 Hz) while the
//! trunk slides downhill faster than 5 cm/s:
//!
//! ```text
//! F_friction = m g sin a + F_feet . d - m a_com . d     (d: downhill along the surface)
//! N_belly    = m g cos a - F_feet . n + m a_com . n     (n: the surface normal)
//! mu_d       = F_friction / N_belly
//! ```
//!
//! with `F_feet` the ground's force on the four feet (the foot force sensors) averaged over
//! the window, and `a_com` the acceleration of the whole robot's centre of mass (trunk pose
//! and joint angles through the model's composite body), from its positions at the start,
//! middle and end of the window: one cycle apart, so that the gait's own rocking cancels
//! from the second difference (half a cycle apart it would be amplified four times). The feet's thrust and drag are not belly friction, and the
//! legs' swing moves the trunk against the centre of mass: a balance on the trunk's own
//! deceleration without the feet read 0.43 on a wall of mu_s 0.8 and 0.50 on one of 0.4.
//! The windows' median (from the third window on) is turned into `mu_s = mu_d / 0.85`
//! (the study's ratio); the record keeps the estimate next to the truth.

use glissade_control::mode_switch::Activity;
use glissade_model::composite::composite_body;
use glissade_model::scenario::DEFAULT_MU_D_RATIO;
use glissade_model::{Observation, RobotModel};
use nalgebra::Vector3;
use std::collections::VecDeque;

/// Above this speed on the belly the slope is read from the direction of motion, m/s.
const MOTION_SLOPE_SPEED_MPS: f64 = 0.1;
/// Friction windows needed before the estimate replaces the prior.
const MIN_FRICTION_WINDOWS: usize = 3;
/// The slide counts for the friction estimate above this speed, m/s.
const SLIDING_SPEED_MPS: f64 = 0.05;
/// Time constant of the walking slope estimate's low-pass filter, s (the trot rocks the
/// feet plane; on the belly the thrust cycle's displacement is the average).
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

/// The sums of one friction window.
#[derive(Clone, Copy, Debug)]
struct Window {
    /// Start time and the centre of mass then, world frame.
    start: (f64, Vector3<f64>),
    /// Half-way time and the centre of mass then.
    middle: Option<(f64, Vector3<f64>)>,
    last_time: f64,
    /// Time integral of the feet's ground force, N s.
    feet_impulse: Vector3<f64>,
}

/// Keeps the running estimates; updated every physics step.
#[derive(Clone, Debug)]
pub struct Estimator {
    model: RobotModel,
    gravity: f64,
    prior_mu_s: f64,
    /// Length of a friction window, s.
    window_s: f64,
    window: Option<Window>,
    /// Filtered slope (rad) and when it was last updated.
    slope: Option<(f64, f64)>,
    /// The trunk's positions on the belly over the last thrust cycle (time, position).
    trail: VecDeque<(f64, Vector3<f64>)>,
    /// The friction windows' mu_d, in order.
    mu_d_windows: Vec<f64>,
}

impl Estimator {
    /// An estimator for `model` on a planet of `gravity` (m/s^2), with the friction
    /// `prior_mu_s`, balancing forces over windows of `window_s` (two thrust cycles).
    pub fn new(model: &RobotModel, gravity: f64, prior_mu_s: f64, window_s: f64) -> Self {
        Self {
            model: model.clone(),
            gravity,
            prior_mu_s,
            window_s,
            window: None,
            slope: None,
            trail: VecDeque::new(),
            mu_d_windows: Vec::new(),
        }
    }

    /// The whole robot's centre of mass, world frame.
    fn centre_of_mass(&self, obs: &Observation) -> Vector3<f64> {
        let body = composite_body(&self.model, &obs.joints.q);
        obs.base.position + obs.base.orientation * body.com
    }

    /// The estimate of torso friction from the slides so far: the median of the windows'
    /// mu_d (robust to the odd window where a foot strikes or slips),
    /// over 0.85; `None` before three windows.
    pub fn measured_mu_s(&self) -> Option<f64> {
        if self.mu_d_windows.len() < MIN_FRICTION_WINDOWS {
            return None;
        }
        let mut sorted = self.mu_d_windows.clone();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Some(median / DEFAULT_MU_D_RATIO)
    }

    /// Updates the estimates with `obs` (every physics step: the feet's forces are
    /// integrated over each window); `slope_rad` is the switch's slope estimate and
    /// `activity` what the robot is doing.
    pub fn update(&mut self, obs: &Observation, slope_rad: f64, activity: Activity) -> Estimates {
        let sliding = activity == Activity::Slide;
        // What measures the slope now: the walker's feet plane; on the belly, the direction
        // of the trunk's motion over the last thrust cycle (a slide moves along the surface:
        // its displacement's angle below the horizontal), once faster than 10 cm/s on
        // average (slower, the settle's wobble points anywhere). The trunk's attitude on the belly does not:
        // the pressing front feet lift its nose (on the 25 degree wall it read 17 to 22
        // degrees); it serves only when nothing else has measured yet. During a manoeuvre,
        // and on a slide too slow to show its direction, the estimate holds.
        let cycle = 0.5 * self.window_s;
        if sliding {
            self.trail.push_back((obs.time, obs.base.position));
            while self.trail.len() > 2 && obs.time - self.trail[1].0 >= cycle {
                self.trail.pop_front();
            }
        } else {
            self.trail.clear();
        }
        // The trunk's displacement over one whole thrust cycle: the gait's rocking (the
        // pressing front feet lift the nose and drop it again) cancels from it, where the
        // instantaneous velocity of a slow slide driven by the front feet read 13 to 16
        // degrees on a 27 degree wall, and the adaptive policy stood up on it.
        let moved = match (self.trail.front(), self.trail.back()) {
            (Some(&(t0, p0)), Some(&(t1, p1))) if t1 - t0 >= cycle => Some(p1 - p0),
            _ => None,
        };
        let measured = match (activity, moved) {
            (Activity::Walk, _) => Some(slope_rad),
            (Activity::Slide, Some(d)) if d.x.hypot(d.y) > MOTION_SLOPE_SPEED_MPS * cycle => {
                Some((-d.z).atan2(d.x.hypot(d.y)))
            }
            _ if self.slope.is_none() => Some(slope_rad),
            _ => None,
        };
        let slope_rad = match (self.slope, measured) {
            // On the belly the thrust cycle's displacement is already an average: filtering
            // it again would only add lag.
            (Some(_), Some(m)) if sliding => m,
            (Some((filtered, t)), Some(m)) => {
                let blend = ((obs.time - t) / SLOPE_FILTER_S).clamp(0.0, 1.0);
                filtered + blend * (m - filtered)
            }
            (Some((filtered, _)), None) => filtered,
            (None, m) => m.unwrap_or(slope_rad),
        };
        self.slope = Some((slope_rad, obs.time));
        let downhill = Vector3::new(slope_rad.cos(), 0.0, -slope_rad.sin());
        let normal = Vector3::new(slope_rad.sin(), 0.0, slope_rad.cos());
        let along = obs.base.linear_velocity.dot(&downhill);
        let speed = obs.base.linear_velocity.norm();
        if sliding && along > SLIDING_SPEED_MPS {
            let feet: Vector3<f64> = obs.feet.iter().map(|f| f.force).sum();
            let half = 0.5 * self.window_s;
            let com_now = match self.window {
                None => Some(self.centre_of_mass(obs)),
                Some(w) if w.middle.is_none() && obs.time - w.start.0 >= half => {
                    Some(self.centre_of_mass(obs))
                }
                Some(w) if obs.time - w.start.0 >= self.window_s => Some(self.centre_of_mass(obs)),
                Some(_) => None,
            };
            let w = self.window.get_or_insert(Window {
                start: (obs.time, com_now.unwrap_or_default()),
                middle: None,
                last_time: obs.time,
                feet_impulse: Vector3::zeros(),
            });
            w.feet_impulse += feet * (obs.time - w.last_time);
            w.last_time = obs.time;
            let elapsed = obs.time - w.start.0;
            if w.middle.is_none() && elapsed >= half {
                w.middle = com_now.map(|c| (obs.time, c));
            } else if let (Some((t1, c1)), Some(c2)) = (w.middle, com_now)
                && elapsed >= self.window_s
            {
                let (t0, c0) = w.start;
                let (h1, h2) = (t1 - t0, obs.time - t1);
                let acceleration = 2.0 * ((c2 - c1) / h2 - (c1 - c0) / h1) / (h1 + h2);
                let feet_mean = w.feet_impulse / elapsed;
                let (m, g) = (self.model.total_mass(), self.gravity);
                let friction = m * g * slope_rad.sin() + feet_mean.dot(&downhill)
                    - m * acceleration.dot(&downhill);
                let belly_normal = m * g * slope_rad.cos() - feet_mean.dot(&normal)
                    + m * acceleration.dot(&normal);
                let mu_d = friction / belly_normal;
                if mu_d.is_finite() && mu_d > 0.0 && belly_normal > 0.0 {
                    self.mu_d_windows.push(mu_d);
                }
                self.window = None;
            }
        } else {
            self.window = None;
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

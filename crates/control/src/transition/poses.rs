//! The two manoeuvres between the modes, built from the poses of the walker and the slider
//! at a slope:
//!
//! - **lie down** (walk to slide): stop on the standing feet; lower the trunk in Cartesian
//!   space until the belly carries 40 % of the weight, the feet under the hips and spread
//!   outward to a crouch the knees can reach; fold into the slider's start pose (front feet sprawled,
//!   hind legs retracted);
//! - **stand up** (slide to walk): stop thrusting and hold the slider's pose until the trunk
//!   stops, or until the slide shows it is not slowing (a slope the belly cannot hold: the
//!   feet then brake it); place the feet in the crouch, trunk still on the belly; push up in
//!   Cartesian space to the walker's standing feet at the slope; balance until still.
//!
//! The slope is the caller's estimate (the walker's feet plane, or the trunk attitude on
//! the belly, which reads a few degrees low while the front feet press); the standing feet are exactly the walker's, so that the walker built at the
//! same slope takes over without a jerk.

use glissade_model::{Leg, LegGeometry, NUM_JOINTS, RobotModel};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::slide::SlideController;
use crate::transition::manoeuvre::{Goal, Manoeuvre, Phase, Until};
use crate::walk::{WalkParams, standing_feet};

/// Gains and timings of the transitions, with documented defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransitionParams {
    /// Joint stiffness while the legs carry the trunk, N m/rad (default 150, the walker's
    /// stand-up gain).
    pub support_kp: f64,
    /// Joint damping while the legs carry the trunk, N m s/rad (default 4).
    pub support_kd: f64,
    /// Joint stiffness and damping of the folding moves (default 60 and 2, the slider's).
    pub fold_kp: f64,
    /// Joint damping of the folding moves, N m s/rad.
    pub fold_kd: f64,
    /// The trunk counts as stopped below this speed, m/s (default 0.05).
    pub stop_speed_mps: f64,
    /// Time the stop may take before the manoeuvre goes on regardless, s (default 5).
    pub stop_grace_s: f64,
    /// Duration of lowering the trunk onto the belly, s (default 2).
    pub lower_s: f64,
    /// The lowering aims this far below the belly's contact height, m (default 0.03), so
    /// that the shell takes the load from the legs (at 0.01 the front legs still carried
    /// two thirds of the weight on a 25 degree slope).
    pub belly_press_m: f64,
    /// Duration of folding into the slider's pose, s (default 1).
    pub fold_s: f64,
    /// Duration of placing the feet in the crouch, s (default 1.5).
    pub place_s: f64,
    /// Duration of pushing up from the belly, s (default 2).
    pub push_s: f64,
    /// Smallest margin the crouch leaves to the knee's limit, rad (default 0.15).
    pub knee_margin_rad: f64,
}

impl Default for TransitionParams {
    fn default() -> Self {
        Self {
            support_kp: 150.0,
            support_kd: 4.0,
            fold_kp: 60.0,
            fold_kd: 2.0,
            stop_speed_mps: 0.05,
            stop_grace_s: 5.0,
            lower_s: 2.0,
            belly_press_m: 0.03,
            fold_s: 1.0,
            place_s: 1.5,
            push_s: 2.0,
            knee_margin_rad: 0.15,
        }
    }
}

/// The lowering ends once the belly carries this fraction of the weight (the fold that
/// follows lifts the legs and hands it the rest).
const BELLY_LOADED_FRACTION: f64 = 0.4;

/// A crouch the legs cannot reach at any spread up to 0.3 m.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("no crouch with the trunk {height:.3} m above the ground is within the reach of leg {leg}")]
pub struct CrouchUnreachable {
    /// Trunk height, m.
    pub height: f64,
    /// The leg.
    pub leg: &'static str,
}

/// The poses both manoeuvres are made of, at one slope.
#[derive(Clone, Debug)]
pub struct TransitionPoses {
    legs: [LegGeometry; 4],
    mass: f64,
    foot_radius: f64,
    shell_depth: f64,
    stand: [Vector3<f64>; 4],
    slide_start: [f64; NUM_JOINTS],
    params: TransitionParams,
}

impl TransitionPoses {
    /// The poses of `model` at `slope_rad`: the walker's standing feet for `walk` and the
    /// slider's start pose of `slide`.
    pub fn new(
        model: &RobotModel,
        walk: &WalkParams,
        slide: &SlideController,
        slope_rad: f64,
        params: TransitionParams,
    ) -> Self {
        let legs = Leg::ALL.map(|leg| model.leg(leg).clone());
        let stand = standing_feet(&legs, walk, slope_rad, model.foot_radius());
        Self {
            mass: model.total_mass(),
            foot_radius: model.foot_radius(),
            shell_depth: model.shell_depth_below_trunk(),
            legs,
            stand,
            slide_start: slide.start_joints(),
            params,
        }
    }

    /// Feet (base frame) with the trunk `height` above the ground, under the hips (Aliengo's
    /// knees bend backwards: a foot ahead of its hip under a low trunk puts the knee into
    /// the ground, which is what the walker's downhill foothold shift would do on a steep
    /// slope), moved outward from the standing feet by the smallest spread (in 1 cm steps) that keeps every knee
    /// `knee_margin_rad` inside its limits. Outward, as the slider's sprawl: a leg abducted
    /// lifts its knee clear of the ground, where a foot moved fore or aft lays the calf on it.
    fn crouch_feet(&self, height: f64) -> Result<[Vector3<f64>; 4], CrouchUnreachable> {
        let mut stuck = Leg::LF;
        for step in 0..=30 {
            let spread = 0.01 * step as f64;
            let feet: [Vector3<f64>; 4] = std::array::from_fn(|i| {
                let outward = spread * self.legs[i].hip_offset_y.signum();
                let hip = &self.legs[i].hip_origin;
                Vector3::new(hip.x, self.stand[i].y + outward, self.foot_radius - height)
            });
            let unreachable = Leg::ALL.into_iter().find(|leg| {
                let (foot, geometry) = (&feet[leg.index()], &self.legs[leg.index()]);
                !geometry.inverse(foot).is_ok_and(|q| {
                    q[2] >= geometry.lower[2] + self.params.knee_margin_rad
                        && q[2] <= geometry.upper[2] - self.params.knee_margin_rad
                })
            });
            match unreachable {
                None => return Ok(feet),
                Some(leg) => stuck = leg,
            }
        }
        Err(CrouchUnreachable {
            height,
            leg: stuck.name(),
        })
    }

    fn joints_of(&self, feet: &[Vector3<f64>; 4]) -> [f64; NUM_JOINTS] {
        let mut q = [0.0; NUM_JOINTS];
        for i in 0..4 {
            if let Ok(angles) = self.legs[i].inverse(&feet[i]) {
                q[3 * i..3 * i + 3].copy_from_slice(&angles);
            }
        }
        q
    }

    fn phase(&self, name: &'static str, goal: Goal, duration_s: f64, until: Until) -> Phase {
        Phase {
            name,
            goal,
            duration_s,
            kp: self.params.support_kp,
            kd: self.params.support_kd,
            until,
            grace_s: self.params.stop_grace_s,
        }
    }

    /// Walk to slide: stop, lower onto the belly, fold into the slider's pose.
    pub fn lie_down(&self) -> Result<Manoeuvre, CrouchUnreachable> {
        let p = &self.params;
        let low = self.crouch_feet(self.shell_depth - p.belly_press_m)?;
        let phases = vec![
            self.phase(
                "stop",
                Goal::Feet(self.stand),
                0.5,
                Until::Stopped(p.stop_speed_mps),
            ),
            self.phase(
                "lower",
                Goal::Feet(low),
                p.lower_s,
                Until::BellyLoaded(BELLY_LOADED_FRACTION),
            ),
            Phase {
                kp: p.fold_kp,
                kd: p.fold_kd,
                ..self.phase(
                    "fold",
                    Goal::Joints(self.slide_start),
                    p.fold_s,
                    Until::Elapsed,
                )
            },
        ];
        Ok(Manoeuvre::new(phases, self.legs.clone(), self.mass))
    }

    /// Slide to walk: stop thrusting, place the feet, push up, balance.
    pub fn stand_up(&self) -> Result<Manoeuvre, CrouchUnreachable> {
        let p = &self.params;
        let crouch = self.joints_of(&self.crouch_feet(self.shell_depth)?);
        let phases = vec![
            Phase {
                kp: p.fold_kp,
                kd: p.fold_kd,
                ..self.phase(
                    "stop",
                    Goal::Joints(self.slide_start),
                    0.3,
                    Until::StoppedOrNotSlowing(p.stop_speed_mps),
                )
            },
            self.phase("place", Goal::Joints(crouch), p.place_s, Until::Elapsed),
            self.phase("push up", Goal::Feet(self.stand), p.push_s, Until::Elapsed),
            self.phase(
                "balance",
                Goal::Feet(self.stand),
                0.5,
                Until::Stopped(p.stop_speed_mps),
            ),
        ];
        Ok(Manoeuvre::new(phases, self.legs.clone(), self.mass))
    }
}

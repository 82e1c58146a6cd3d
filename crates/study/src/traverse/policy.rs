//! The four ways to choose the mode along a course:
//!
//! - `walk` and `slide`: one mode for the whole course;
//! - `adaptive`: decides as it goes, from its own estimates and the locomotion map. It
//!   changes mode when the other mode's CoT at the estimated slope, friction and speed,
//!   times the distance the new mode can be expected to last, saves more than the
//!   transition costs (with a hysteresis margin). The expected distance is the distance over
//!   which the slope has already stayed within 4 degrees of its present estimate (a slope
//!   that has lasted long is expected to last; at least `min_expected_run_m`), so a switch
//!   waits until a new slope has shown itself;
//! - `oracle`: knows the profile and the friction, and plans the mode of every segment by
//!   dynamic programming over the segments, transitions included, with the same map and
//!   transition costs; it changes mode where a segment begins.

use std::str::FromStr;

use glissade_control::switch::LocomotionMode;
use glissade_model::Course;
use serde::{Deserialize, Serialize};

use crate::traverse::estimate::Estimates;
use crate::traverse::locomotion_map::LocomotionMap;

/// A policy's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PolicyKind {
    /// Walk the whole course.
    Walk,
    /// Slide the whole course.
    Slide,
    /// Decide on the way, from proprioception and the locomotion map.
    Adaptive,
    /// Plan every segment knowing the profile and the friction.
    Oracle,
}

impl PolicyKind {
    /// All four, in report order.
    pub const ALL: [PolicyKind; 4] = [
        PolicyKind::Walk,
        PolicyKind::Slide,
        PolicyKind::Adaptive,
        PolicyKind::Oracle,
    ];

    /// The name in records and on the command line.
    pub fn label(&self) -> &'static str {
        match self {
            PolicyKind::Walk => "walk",
            PolicyKind::Slide => "slide",
            PolicyKind::Adaptive => "adaptive",
            PolicyKind::Oracle => "oracle",
        }
    }
}

impl FromStr for PolicyKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        PolicyKind::ALL
            .into_iter()
            .find(|p| p.label() == s)
            .ok_or_else(|| format!("unknown policy `{s}`; allowed: walk, slide, adaptive, oracle"))
    }
}

/// What a change of mode costs, as the policies reckon it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionCosts {
    /// Lying down, J (default 15: the lie-downs measured on 0 to 30 degree ramps took 14 to
    /// 15 J, on the crater wall 15 to 18 J).
    pub lie_down_j: f64,
    /// Standing up, J, with the walker's own restart (its stand, balance and speed ramp)
    /// (default 35: the stand-ups took 17 to 18 J on the ramps, 17 to 20 J on the crater
    /// wall; the restart about 2.5 s at 8 W).
    pub stand_up_j: f64,
}

impl Default for TransitionCosts {
    fn default() -> Self {
        Self {
            lie_down_j: 15.0,
            stand_up_j: 35.0,
        }
    }
}

impl TransitionCosts {
    /// The cost of changing from `from` to `to` (0 for staying).
    pub fn of(&self, from: LocomotionMode, to: LocomotionMode) -> f64 {
        match (from, to) {
            (LocomotionMode::Walk, LocomotionMode::Slide) => self.lie_down_j,
            (LocomotionMode::Slide, LocomotionMode::Walk) => self.stand_up_j,
            _ => 0.0,
        }
    }
}

/// The map's CoT of `mode` at a slope (degrees), torso friction and walking speed.
pub fn mode_cot(
    map: &LocomotionMap,
    mode: LocomotionMode,
    slope_deg: f64,
    mu_s: f64,
    walk_speed: f64,
) -> f64 {
    match mode {
        LocomotionMode::Walk => map.walk_cot(slope_deg, walk_speed),
        LocomotionMode::Slide => map.slide_cot(slope_deg, mu_s),
    }
}

fn other(mode: LocomotionMode) -> LocomotionMode {
    match mode {
        LocomotionMode::Walk => LocomotionMode::Slide,
        LocomotionMode::Slide => LocomotionMode::Walk,
    }
}

/// Settings of the adaptive policy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveSettings {
    /// The saving must exceed the transition's cost by this factor (default 1.25).
    pub hysteresis: f64,
    /// The slope counts as unchanged within this band, degrees (default 4).
    pub slope_band_deg: f64,
    /// Smallest distance a new mode is expected to last, m (default 1).
    pub min_expected_run_m: f64,
    /// Time a mode runs before the policy may leave it, s (default 3: the walker's stand,
    /// balance and speed ramp take 2.5 s, the slider's settle 1 s; before that the mode's
    /// cost is not yet what the map measured).
    pub min_dwell_s: f64,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        Self {
            hysteresis: 1.25,
            slope_band_deg: 4.0,
            min_expected_run_m: 1.0,
            min_dwell_s: 3.0,
        }
    }
}

/// The adaptive policy's state.
#[derive(Clone, Debug)]
pub struct AdaptivePolicy {
    settings: AdaptiveSettings,
    costs: TransitionCosts,
    weight: f64,
    walk_speed: f64,
    /// Slope (degrees) and where along the path it was first seen.
    slope_since: Option<(f64, f64)>,
}

impl AdaptivePolicy {
    /// The policy for a robot of `weight` (N) walking at `walk_speed`.
    pub fn new(
        settings: AdaptiveSettings,
        costs: TransitionCosts,
        weight: f64,
        walk_speed: f64,
    ) -> Self {
        Self {
            settings,
            costs,
            weight,
            walk_speed,
            slope_since: None,
        }
    }

    /// The mode to be in, given the mode in charge and how long it has been (s), the
    /// estimates and the distance travelled along the path (m, from odometry).
    pub fn decide(
        &mut self,
        map: &LocomotionMap,
        (current, in_mode_s): (LocomotionMode, f64),
        estimates: &Estimates,
        travelled_m: f64,
    ) -> LocomotionMode {
        let slope = estimates.slope_rad.to_degrees();
        let since = match self.slope_since {
            Some((seen, at)) if (slope - seen).abs() <= self.settings.slope_band_deg => at,
            _ => {
                self.slope_since = Some((slope, travelled_m));
                travelled_m
            }
        };
        if in_mode_s < self.settings.min_dwell_s {
            return current;
        }
        let expected = (travelled_m - since).max(self.settings.min_expected_run_m);
        let cot = |mode| mode_cot(map, mode, slope, estimates.mu_s, self.walk_speed);
        let alternative = other(current);
        let saving = (cot(current) - cot(alternative)) * self.weight * expected;
        if saving > self.settings.hysteresis * self.costs.of(current, alternative) {
            // The slope it decided on starts a new run of that mode.
            self.slope_since = Some((slope, travelled_m));
            alternative
        } else {
            current
        }
    }
}

/// The oracle's plan: the mode of every segment.
#[derive(Clone, Debug, PartialEq)]
pub struct OraclePlan {
    /// One mode per profile segment.
    pub modes: Vec<LocomotionMode>,
    /// The plan's predicted energy, J.
    pub energy_j: f64,
}

impl OraclePlan {
    /// The cheapest assignment of modes to the segments of `course` at `mu_s`, by dynamic
    /// programming: `E_i(m) = min over m' of E_{i-1}(m') + C(m' -> m)`, plus segment i's
    /// CoT x weight x path length in mode m; the first segment's mode is free (the robot
    /// starts in it).
    pub fn plan(
        course: &Course,
        map: &LocomotionMap,
        costs: &TransitionCosts,
        mu_s: f64,
        weight: f64,
        walk_speed: f64,
    ) -> Self {
        let modes = [LocomotionMode::Walk, LocomotionMode::Slide];
        let segments = &course.profile().segments;
        let mut best: Vec<[f64; 2]> = Vec::with_capacity(segments.len());
        let mut from: Vec<[usize; 2]> = Vec::with_capacity(segments.len());
        for (i, segment) in segments.iter().enumerate() {
            let length = course.segment_start(i + 1) - course.segment_start(i);
            let cost = |m: LocomotionMode| {
                mode_cot(map, m, segment.slope_deg, mu_s, walk_speed) * weight * length
            };
            let mut row = [0.0; 2];
            let mut choice = [0; 2];
            for (k, &mode) in modes.iter().enumerate() {
                let (prev, total) = if i == 0 {
                    (k, 0.0)
                } else {
                    (0..2)
                        .map(|j| (j, best[i - 1][j] + costs.of(modes[j], mode)))
                        .min_by(|a, b| a.1.total_cmp(&b.1))
                        .unwrap_or((k, 0.0))
                };
                row[k] = total + cost(mode);
                choice[k] = prev;
            }
            best.push(row);
            from.push(choice);
        }
        let n = segments.len();
        let mut k = if best[n - 1][0] <= best[n - 1][1] {
            0
        } else {
            1
        };
        let energy_j = best[n - 1][k];
        let mut plan = vec![LocomotionMode::Walk; n];
        for i in (0..n).rev() {
            plan[i] = modes[k];
            k = from[i][k];
        }
        Self {
            modes: plan,
            energy_j,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glissade_model::{Profile, Segment};

    fn course(slopes: &[f64]) -> Course {
        Course::new(Profile {
            segments: slopes
                .iter()
                .map(|&slope_deg| Segment {
                    slope_deg,
                    length_m: 3.0,
                })
                .collect(),
            ..Profile::crater_wall()
        })
        .expect("valid")
    }

    /// Every assignment of modes, priced the same way.
    fn brute_force(course: &Course, map: &LocomotionMap, costs: &TransitionCosts) -> f64 {
        let n = course.profile().segments.len();
        let mut best = f64::INFINITY;
        for bits in 0..(1u32 << n) {
            let mode = |i: usize| {
                if bits >> i & 1 == 1 {
                    LocomotionMode::Slide
                } else {
                    LocomotionMode::Walk
                }
            };
            let mut e = 0.0;
            for i in 0..n {
                let length = course.segment_start(i + 1) - course.segment_start(i);
                let slope = course.profile().segments[i].slope_deg;
                e += mode_cot(map, mode(i), slope, 0.6, 0.2) * 39.0 * length;
                if i > 0 {
                    e += costs.of(mode(i - 1), mode(i));
                }
            }
            best = best.min(e);
        }
        best
    }

    #[test]
    fn the_oracle_finds_the_cheapest_assignment() {
        let map = LocomotionMap::embedded().expect("map");
        for costs in [
            TransitionCosts::default(),
            TransitionCosts {
                lie_down_j: 200.0,
                stand_up_j: 300.0,
            },
            TransitionCosts {
                lie_down_j: 0.0,
                stand_up_j: 0.0,
            },
        ] {
            let c = course(&[0.0, 10.0, 25.0, 35.0, 20.0, 5.0, 30.0]);
            let plan = OraclePlan::plan(&c, &map, &costs, 0.6, 39.0, 0.2);
            let truth = brute_force(&c, &map, &costs);
            assert!(
                (plan.energy_j - truth).abs() < 1e-9,
                "{} vs {truth}",
                plan.energy_j
            );
        }
        // Free transitions: each segment takes its own cheaper mode.
        let c = course(&[0.0, 35.0, 0.0]);
        let free = TransitionCosts {
            lie_down_j: 0.0,
            stand_up_j: 0.0,
        };
        let plan = OraclePlan::plan(&c, &map, &free, 0.6, 39.0, 0.2);
        assert_eq!(
            plan.modes,
            [
                LocomotionMode::Walk,
                LocomotionMode::Slide,
                LocomotionMode::Walk
            ]
        );
    }

    #[test]
    fn adaptive_waits_for_a_new_slope_to_last_before_it_pays_a_transition() {
        let map = LocomotionMap::embedded().expect("map");
        let mut policy = AdaptivePolicy::new(
            AdaptiveSettings::default(),
            TransitionCosts::default(),
            39.0,
            0.2,
        );
        let at = |slope_deg: f64| Estimates {
            slope_rad: f64::to_radians(slope_deg),
            speed_mps: 0.2,
            mu_s: 0.6,
            mu_measured: false,
        };
        let walk = LocomotionMode::Walk;
        // Level: walking is cheaper; stay.
        assert_eq!(policy.decide(&map, (walk, 10.0), &at(0.0), 0.0), walk);
        assert_eq!(policy.decide(&map, (walk, 10.0), &at(0.0), 2.0), walk);
        // 25 degrees: sliding saves (1.23 - 0.79) x 39 N = 17 J/m; a lie-down costs 15 J
        // x 1.25 = 18.8 J, so the slope must be expected to last more than 1.1 m.
        assert_eq!(policy.decide(&map, (walk, 10.0), &at(25.0), 2.1), walk);
        assert_eq!(policy.decide(&map, (walk, 10.0), &at(25.0), 2.9), walk);
        assert_eq!(
            policy.decide(&map, (walk, 10.0), &at(25.0), 3.4),
            LocomotionMode::Slide
        );
        // Not before the mode has run its dwell time.
        let mut fresh = AdaptivePolicy::new(
            AdaptiveSettings::default(),
            TransitionCosts::default(),
            39.0,
            0.2,
        );
        assert_eq!(fresh.decide(&map, (walk, 1.0), &at(35.0), 5.0), walk);
        // On the belly at 35 degrees, it stays.
        assert_eq!(
            policy.decide(&map, (LocomotionMode::Slide, 10.0), &at(35.0), 4.0),
            LocomotionMode::Slide
        );
        // 20 degrees at mu 0.6: the two CoTs are within 3 %; a stand-up (35 J) never pays
        // over the short run seen so far.
        assert_eq!(
            policy.decide(&map, (LocomotionMode::Slide, 10.0), &at(20.0), 4.5),
            LocomotionMode::Slide
        );
    }
}

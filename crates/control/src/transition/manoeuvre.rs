//! A manoeuvre: a sequence of named phases, each moving the legs from wherever they are at
//! its start to a goal (joint angles, or foot positions in the base frame followed by inverse
//! kinematics) along a smoothstep in time, under joint PD, and ending when its duration is
//! over and its condition holds.
//!
//! A phase whose condition does not hold within its grace time ends anyway and is marked
//! `timed out`: the manoeuvre goes on (a stand-up on a slope where the robot keeps sliding
//! is finished with the feet braking it) and the record says so.

use glissade_model::{JointTorques, LegGeometry, NUM_JOINTS, Observation};
use nalgebra::Vector3;

use crate::Controller;

/// Where a phase moves the legs.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    /// Joint angles, canonical order, rad; interpolated in joint space.
    Joints([f64; NUM_JOINTS]),
    /// Foot positions of LF, RF, LH, RH in the base frame, m; interpolated in Cartesian space
    /// from the feet at the phase's start (each target through the leg's inverse kinematics).
    Feet([Vector3<f64>; 4]),
}

/// What must hold before a phase may end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Until {
    /// Nothing beyond its duration.
    Elapsed,
    /// The belly carries at least this fraction of the robot's weight.
    BellyLoaded(f64),
    /// The trunk moves slower than this, m/s (odometry).
    Stopped(f64),
}

/// One phase of a manoeuvre.
#[derive(Clone, Debug, PartialEq)]
pub struct Phase {
    /// Its name in the record.
    pub name: &'static str,
    /// Where it moves the legs.
    pub goal: Goal,
    /// Time of the smoothstep from the start pose to the goal, s.
    pub duration_s: f64,
    /// Joint stiffness, N m/rad.
    pub kp: f64,
    /// Joint damping, N m s/rad.
    pub kd: f64,
    /// The condition that ends it.
    pub until: Until,
    /// Time after the duration that the condition may take, s.
    pub grace_s: f64,
}

/// How a finished phase ended.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseReport {
    /// The phase.
    pub name: &'static str,
    /// Its start and end times, s (observation time).
    pub start_s: f64,
    /// End time, s.
    pub end_s: f64,
    /// True when its condition did not hold within the grace time.
    pub timed_out: bool,
}

/// A phased joint-space manoeuvre (lying down, standing up).
#[derive(Clone, Debug)]
pub struct Manoeuvre {
    phases: Vec<Phase>,
    legs: [LegGeometry; 4],
    mass: f64,
    current: usize,
    start: Option<(f64, [f64; NUM_JOINTS], [Vector3<f64>; 4])>,
    reports: Vec<PhaseReport>,
}

impl Manoeuvre {
    /// The manoeuvre of `phases` for a robot of `mass` with `legs` (LF, RF, LH, RH).
    pub fn new(phases: Vec<Phase>, legs: [LegGeometry; 4], mass: f64) -> Self {
        Self {
            phases,
            legs,
            mass,
            current: 0,
            start: None,
            reports: Vec::new(),
        }
    }

    /// True once the last phase has ended.
    pub fn finished(&self) -> bool {
        self.current >= self.phases.len()
    }

    /// The phases that have ended, in order.
    pub fn reports(&self) -> &[PhaseReport] {
        &self.reports
    }

    /// The phase in progress, if any.
    pub fn phase(&self) -> Option<&'static str> {
        self.phases.get(self.current).map(|p| p.name)
    }

    /// The joint reference and its rate of the phase in progress at `t`.
    fn reference(&self, phase: &Phase, t: f64) -> ([f64; NUM_JOINTS], [f64; NUM_JOINTS]) {
        let Some((t0, q0, feet0)) = &self.start else {
            return ([0.0; NUM_JOINTS], [0.0; NUM_JOINTS]);
        };
        let (s, sdot) = smoothstep(t - t0, phase.duration_s);
        match &phase.goal {
            Goal::Joints(target) => (
                std::array::from_fn(|i| q0[i] + s * (target[i] - q0[i])),
                std::array::from_fn(|i| sdot * (target[i] - q0[i])),
            ),
            Goal::Feet(target) => {
                let mut q = *q0;
                let mut qdot = [0.0; NUM_JOINTS];
                for (i, leg) in self.legs.iter().enumerate() {
                    let foot = feet0[i] + s * (target[i] - feet0[i]);
                    let velocity = sdot * (target[i] - feet0[i]);
                    // A target out of reach keeps the leg's last reachable angles.
                    if let Ok(angles) = leg.inverse(&foot) {
                        q[3 * i..3 * i + 3].copy_from_slice(&angles);
                        if let Some(inverse) = leg.foot_jacobian(&angles).try_inverse() {
                            let rates = inverse * velocity;
                            qdot[3 * i..3 * i + 3].copy_from_slice(rates.as_slice());
                        }
                    }
                }
                (q, qdot)
            }
        }
    }

    fn condition_holds(&self, until: Until, obs: &Observation) -> bool {
        match until {
            Until::Elapsed => true,
            Until::BellyLoaded(fraction) => {
                // At rest the IMU's specific force is the local gravity.
                let weight = self.mass * obs.imu.linear_acceleration.norm();
                obs.belly.in_contact && obs.belly.force.norm() >= fraction * weight
            }
            Until::Stopped(speed) => obs.base.linear_velocity.norm() < speed,
        }
    }

    /// Ends the phase in progress at `t` when it is done, and starts the next from `obs`.
    fn advance(&mut self, obs: &Observation) {
        let t = obs.time;
        while let Some(phase) = self.phases.get(self.current) {
            let Some((t0, _, _)) = self.start else {
                let q0 = obs.joints.q;
                let feet0 = std::array::from_fn(|i| {
                    self.legs[i].foot_position(&[q0[3 * i], q0[3 * i + 1], q0[3 * i + 2]])
                });
                self.start = Some((t, q0, feet0));
                return;
            };
            let elapsed = t - t0;
            if elapsed < phase.duration_s {
                return;
            }
            let holds = self.condition_holds(phase.until, obs);
            let timed_out = !holds && elapsed >= phase.duration_s + phase.grace_s;
            if !(holds || timed_out) {
                return;
            }
            self.reports.push(PhaseReport {
                name: phase.name,
                start_s: t0,
                end_s: t,
                timed_out,
            });
            self.current += 1;
            self.start = None;
        }
    }
}

/// s(t) = 3 u^2 - 2 u^3 with u = t / T clamped to [0, 1], and its time derivative.
fn smoothstep(t: f64, duration: f64) -> (f64, f64) {
    if duration <= 0.0 {
        return (1.0, 0.0);
    }
    let u = (t / duration).clamp(0.0, 1.0);
    (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / duration)
}

impl Controller for Manoeuvre {
    fn update(&mut self, obs: &Observation) -> JointTorques {
        self.advance(obs);
        let Some(phase) = self.phases.get(self.current) else {
            // Finished: hold the last goal's joints (the switch hands over at once).
            return JointTorques([0.0; NUM_JOINTS]);
        };
        let (q_ref, qdot_ref) = self.reference(phase, obs.time);
        JointTorques(std::array::from_fn(|i| {
            phase.kp * (q_ref[i] - obs.joints.q[i]) + phase.kd * (qdot_ref[i] - obs.joints.qdot[i])
        }))
    }

    /// A manoeuvre is never part of a measured window of a mode.
    fn measuring(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_starts_and_ends_at_rest() {
        let (s0, v0) = smoothstep(0.0, 2.0);
        let (s1, v1) = smoothstep(2.0, 2.0);
        assert_eq!((s0, v0, s1, v1), (0.0, 0.0, 1.0, 0.0));
        // The rate is the derivative of the position.
        let h = 1e-6;
        let (a, _) = smoothstep(0.7 - h, 2.0);
        let (b, _) = smoothstep(0.7 + h, 2.0);
        let (_, v) = smoothstep(0.7, 2.0);
        assert!(((b - a) / (2.0 * h) - v).abs() < 1e-8);
    }
}

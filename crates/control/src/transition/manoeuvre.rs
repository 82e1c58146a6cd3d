//! A manoeuvre: a sequence of named phases, each moving the legs from wherever they are at
//! its start to a goal (joint angles, or foot positions in the base frame followed by inverse
//! kinematics) along a smoothstep in time, under joint PD, and ending when its duration is
//! over and its condition holds.
//!
//! A phase whose condition does not hold within its grace time ends anyway and is marked
//! `timed out`: the manoeuvre goes on (a stand-up on a slope where the robot keeps sliding
//! is finished with the feet braking it) and the record says so. A stop on the belly gives
//! up as soon as the slide is no slower than in the stop's first half-second: on a slope
//! the belly cannot hold, waiting only lets the slide gather speed for the feet to catch
//! (at 31 degrees and mu_s 0.5, 1.9 m/s after the 5 s of grace, and the feet tipped the
//! robot over).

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
    /// As `Stopped`, but the phase gives up (timed out) at once when the trunk's mean speed
    /// over a window of [`SLOWING_WINDOW_S`] is no lower than over the phase's first window.
    StoppedOrNotSlowing(f64),
}

/// The windows over which a stop compares the slide's mean speed (net displacement over
/// time), s. The trunk's own speed is no measure: it pitches and bounces on the belly after
/// the slider's last stroke by +-0.15 m/s within a tenth of a second, where a slide the belly
/// can just stop (30 degrees, mu_s 0.8) slows by 0.07 m/s in half a second.
pub const SLOWING_WINDOW_S: f64 = 0.5;

/// A slide watched window by window: is it slower than in its first window?
#[derive(Clone, Debug)]
struct SlideWatch {
    /// Start time and trunk position of the window in progress.
    since: f64,
    from: Vector3<f64>,
    /// Mean speed over the first window, m/s.
    first_mps: Option<f64>,
    /// True once a later window was no slower than the first.
    not_slowing: bool,
}

impl SlideWatch {
    fn new(obs: &Observation) -> Self {
        Self {
            since: obs.time,
            from: obs.base.position,
            first_mps: None,
            not_slowing: false,
        }
    }

    fn observe(&mut self, obs: &Observation) {
        let span = obs.time - self.since;
        if span < SLOWING_WINDOW_S {
            return;
        }
        let mean = (obs.base.position - self.from).norm() / span;
        match self.first_mps {
            None => self.first_mps = Some(mean),
            Some(first) => self.not_slowing |= mean >= first,
        }
        self.since = obs.time;
        self.from = obs.base.position;
    }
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

/// What a phase began from.
#[derive(Clone, Debug)]
struct PhaseStart {
    /// Observation time, s.
    time: f64,
    /// Joint angles.
    q: [f64; NUM_JOINTS],
    /// Feet in the base frame, m.
    feet: [Vector3<f64>; 4],
    /// The trunk's slide since then.
    watch: SlideWatch,
}

/// A phased joint-space manoeuvre (lying down, standing up).
#[derive(Clone, Debug)]
pub struct Manoeuvre {
    phases: Vec<Phase>,
    legs: [LegGeometry; 4],
    mass: f64,
    current: usize,
    start: Option<PhaseStart>,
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
        let Some(PhaseStart {
            time: t0,
            q: q0,
            feet: feet0,
            ..
        }) = &self.start
        else {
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

    /// True when the phase must end at `obs` although its condition does not hold: its grace
    /// time is over after `elapsed` s, or (for `StoppedOrNotSlowing`) a window of the slide
    /// was no slower than its first.
    fn gives_up(&self, phase: &Phase, elapsed: f64) -> bool {
        if elapsed >= phase.duration_s + phase.grace_s {
            return true;
        }
        match (phase.until, &self.start) {
            (Until::StoppedOrNotSlowing(_), Some(start)) => start.watch.not_slowing,
            _ => false,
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
            Until::Stopped(speed) | Until::StoppedOrNotSlowing(speed) => {
                obs.base.linear_velocity.norm() < speed
            }
        }
    }

    /// Ends the phase in progress at `t` when it is done, and starts the next from `obs`.
    fn advance(&mut self, obs: &Observation) {
        let t = obs.time;
        while let Some(phase) = self.phases.get(self.current) {
            let Some(start) = &mut self.start else {
                let q = obs.joints.q;
                let feet = std::array::from_fn(|i| {
                    self.legs[i].foot_position(&[q[3 * i], q[3 * i + 1], q[3 * i + 2]])
                });
                self.start = Some(PhaseStart {
                    time: t,
                    q,
                    feet,
                    watch: SlideWatch::new(obs),
                });
                return;
            };
            start.watch.observe(obs);
            let t0 = start.time;
            let elapsed = t - t0;
            if elapsed < phase.duration_s {
                return;
            }
            let holds = self.condition_holds(phase.until, obs);
            let timed_out = !holds && self.gives_up(phase, elapsed);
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
    use glissade_model::{BaseState, Contact, Imu, JointState, Leg, RobotModel};
    use nalgebra::UnitQuaternion;

    /// The trunk at `x` along its slide at `time`, moving at `speed`.
    fn sliding_at(time: f64, x: f64, speed: f64) -> Observation {
        let level = UnitQuaternion::identity();
        Observation {
            time,
            joints: JointState::default(),
            imu: Imu {
                orientation: level,
                angular_velocity: Vector3::zeros(),
                linear_acceleration: Vector3::new(0.0, 0.0, 1.62),
            },
            feet: [Contact::default(); 4],
            belly: Contact::default(),
            base: BaseState {
                position: Vector3::new(x, 0.0, 0.0),
                orientation: level,
                linear_velocity: Vector3::new(speed, 0.0, 0.0),
                angular_velocity: Vector3::zeros(),
            },
        }
    }

    fn stop(until: Until) -> Manoeuvre {
        let model = RobotModel::aliengo().expect("embedded model");
        let phase = Phase {
            name: "stop",
            goal: Goal::Joints([0.0; NUM_JOINTS]),
            duration_s: 0.3,
            kp: 60.0,
            kd: 2.0,
            until,
            grace_s: 5.0,
        };
        let legs = Leg::ALL.map(|leg| model.leg(leg).clone());
        Manoeuvre::new(vec![phase], legs, model.total_mass())
    }

    /// Runs `stop` on a trunk whose speed is `speed(t)` every 10 ms up to 10 s; the report.
    fn run(mut stop: Manoeuvre, speed: impl Fn(f64) -> f64) -> PhaseReport {
        let dt = 0.01;
        let mut x = 0.0;
        for k in 0..=1000 {
            let t = dt * k as f64;
            stop.update(&sliding_at(t, x, speed(t)));
            x += speed(t) * dt;
        }
        stop.reports()[0].clone()
    }

    #[test]
    fn a_slide_that_speeds_up_ends_the_stop_after_two_windows() {
        // Speeding up at 0.2 m/s^2 from 1 m/s: the second window is faster than the first.
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), |t| 1.0 + 0.2 * t);
        assert!(report.timed_out, "{report:?}");
        assert!(
            (report.end_s - 2.0 * SLOWING_WINDOW_S).abs() < 0.011,
            "{report:?}"
        );
        // A bounce of +-0.15 m/s every 0.1 s on a slide slowing at 0.15 m/s^2 is waited for.
        let bouncing = |t: f64| {
            let bounce = if (t / 0.1).floor() as i64 % 2 == 0 {
                0.15
            } else {
                -0.15
            };
            (0.6 - 0.15 * t + bounce).max(0.0)
        };
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), bouncing);
        assert!(!report.timed_out, "{report:?}");
        // Slowing at first, then speeding up for good: given up at the first window that is
        // no slower than the first one.
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), |t| {
            0.8 - 0.2 * t.min(1.0) + 0.3 * (t - 1.0).max(0.0)
        });
        assert!(
            report.timed_out && report.end_s > 1.4 && report.end_s < 3.0,
            "{report:?}"
        );
        // The plain stop waits out its grace.
        let report = run(stop(Until::Stopped(0.05)), |t| 1.0 + 0.2 * t);
        assert!(
            report.timed_out && (report.end_s - 5.3).abs() < 0.011,
            "{report:?}"
        );
    }

    #[test]
    fn a_slide_that_slows_is_waited_for() {
        // Slowing at 0.2 m/s^2 from 1 m/s: below 0.05 m/s after 4.75 s, within the grace.
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), |t| {
            (1.0 - 0.2 * t).max(0.0)
        });
        assert!(!report.timed_out, "{report:?}");
        assert!((report.end_s - 4.75).abs() < 0.011, "{report:?}");
        // Slowing too slowly to stop in time: the grace runs out, as for the plain stop.
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), |t| 1.0 - 0.1 * t);
        assert!(
            report.timed_out && (report.end_s - 5.3).abs() < 0.011,
            "{report:?}"
        );
    }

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

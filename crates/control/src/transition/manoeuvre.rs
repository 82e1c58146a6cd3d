//! A manoeuvre: a sequence of named phases, each moving the legs from wherever they are at
//! its start to a goal (joint angles, or foot positions in the base frame followed by inverse
//! kinematics) along a smoothstep in time, under joint PD, and ending when its duration is
//! over and its condition holds.
//!
//! A phase whose condition does not hold within its grace time ends anyway and is marked
//! `timed out`: the manoeuvre goes on (a stand-up on a slope where the robot keeps sliding
//! is finished with the feet braking it) and the record says so. A stop on the belly gives
//! up as soon as the slide shows it is not decelerating: on a slope the belly cannot hold,
//! waiting only lets the slide gather speed for the feet to catch (at 31 degrees and mu_s
//! 0.5, 1.9 m/s after the 5 s of grace, and the feet tipped the robot over).

use glissade_model::{JointTorques, LegGeometry, NUM_JOINTS, Observation};
use nalgebra::{Matrix3, Vector3};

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
    /// As `Stopped`, but the phase gives up (timed out) at once when, from
    /// [`SLOWING_JUDGED_AFTER_S`] on, the slide since the phase began is not decelerating.
    StoppedOrNotSlowing(f64),
}

/// How long a stop watches the slide before it may judge that it is not slowing, s. The
/// trunk hops on its belly after the slider's last stroke: it speeds up while the belly is
/// off the ground and slows in bursts when it lands, so over a shorter time a slide the belly
/// can just stop (30 degrees, mu_s 0.8, 0.14 m/s^2) can look no slower. On stops logged over
/// 20 to 35 degrees and mu_s 0.45 to 0.8, a fit over 1.5 s gave up on no slide that went on to
/// stop, and on every slide that sped up but one whose mu_d was 0.1 % below the slope's
/// tangent, with the feet folded into the calves or not; over 1 s it gave up on slides that
/// stopped.
pub const SLOWING_JUDGED_AFTER_S: f64 = 1.5;

/// The distance slid since a phase began, fitted by least squares as `c0 + c1 t + c2 t^2`
/// over every observation since (running sums: no allocation).
#[derive(Clone, Debug)]
struct SlideFit {
    /// Time and trunk position at the start.
    since: f64,
    from: Vector3<f64>,
    /// Sums of `t^k` for k = 0..4, and of `s t^k` for k = 0..2.
    t_powers: [f64; 5],
    s_moments: [f64; 3],
}

impl SlideFit {
    fn new(obs: &Observation) -> Self {
        Self {
            since: obs.time,
            from: obs.base.position,
            t_powers: [0.0; 5],
            s_moments: [0.0; 3],
        }
    }

    fn observe(&mut self, obs: &Observation) {
        let t = obs.time - self.since;
        let s = (obs.base.position - self.from).norm();
        let mut power = 1.0;
        for k in 0..5 {
            self.t_powers[k] += power;
            if k < 3 {
                self.s_moments[k] += s * power;
            }
            power *= t;
        }
    }

    /// The fitted acceleration of the slide, m/s^2 (`None` while the fit is not determined).
    fn acceleration(&self) -> Option<f64> {
        let p = &self.t_powers;
        let normal = Matrix3::new(p[0], p[1], p[2], p[1], p[2], p[3], p[2], p[3], p[4]);
        let rhs = Vector3::from(self.s_moments);
        normal.lu().solve(&rhs).map(|c| 2.0 * c[2])
    }

    /// True when the slide, watched for `elapsed` s, is long enough watched and not
    /// decelerating.
    fn not_slowing(&self, elapsed: f64) -> bool {
        elapsed >= SLOWING_JUDGED_AFTER_S && self.acceleration().is_some_and(|a| a >= 0.0)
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
    /// The trunk's slide since then, for a phase that watches it (`StoppedOrNotSlowing`).
    slide: Option<SlideFit>,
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
    /// time is over after `elapsed` s, or (for `StoppedOrNotSlowing`) the slide is not
    /// decelerating.
    fn gives_up(&self, phase: &Phase, elapsed: f64) -> bool {
        if elapsed >= phase.duration_s + phase.grace_s {
            return true;
        }
        self.start
            .as_ref()
            .and_then(|start| start.slide.as_ref())
            .is_some_and(|slide| slide.not_slowing(elapsed))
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
                    slide: matches!(phase.until, Until::StoppedOrNotSlowing(_))
                        .then(|| SlideFit::new(obs)),
                });
                return;
            };
            if let Some(slide) = &mut start.slide {
                slide.observe(obs);
            }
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
    fn a_slide_that_does_not_slow_ends_the_stop_once_judged() {
        // Speeding up at 0.2 m/s^2 from 1 m/s: given up as soon as it may be judged.
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), |t| 1.0 + 0.2 * t);
        assert!(report.timed_out, "{report:?}");
        assert!(
            (report.end_s - SLOWING_JUDGED_AFTER_S).abs() < 0.011,
            "{report:?}"
        );
        // Slowing for 1.5 s, then speeding up for good: given up once the fit since the start
        // turns (the speed's minimum is at 1.5 s).
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), |t| {
            0.8 - 0.2 * t.min(1.5) + 0.3 * (t - 1.5).max(0.0)
        });
        assert!(
            report.timed_out && report.end_s > 1.7 && report.end_s < 3.0,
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
    fn a_hopping_slide_that_slows_is_waited_for() {
        // The belly's hops: +-0.15 m/s every 0.1 s on a slide slowing at 0.15 m/s^2.
        let hopping = |t: f64| {
            let hop = if (t / 0.1).floor() as i64 % 2 == 0 {
                0.15
            } else {
                -0.15
            };
            (0.6 - 0.15 * t + hop).max(0.0)
        };
        let report = run(stop(Until::StoppedOrNotSlowing(0.05)), hopping);
        assert!(!report.timed_out, "{report:?}");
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

//! The sliding controller and its configuration.

use glissade_model::{
    JointTorques, Leg, LegGeometry, LegJoint, NUM_JOINTS, Observation, RobotModel,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::Controller;
use crate::slide::impedance::JointImpedance;
use crate::slide::trajectory::{FootReference, FootTrajectory, TrajectoryParams};

/// Every gain and trajectory parameter of the sliding controller, with documented defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlideParams {
    /// Commanded forward velocity v, m/s (default 0.2). The x and z amplitudes scale with it.
    pub speed_mps: f64,
    /// Task servo rate f_s at which the trajectory is sampled, Hz (default 1000).
    pub servo_rate_hz: f64,
    /// Step frequency f, Hz (default 1.5).
    pub step_frequency_hz: f64,
    /// L_plus, s: forward x amplitude v L_plus while the foot is high (default 0.3).
    pub forward_amplitude_s: f64,
    /// L_swing, s: backward x amplitude v L_swing during the push (default 0.6).
    pub swing_length_s: f64,
    /// H_swing, s: z amplitude v H_swing about -z0 (default 0.25).
    pub swing_height_s: f64,
    /// z0, m: reference foot height below the hip plane (default 0.09; the ramp is 0.0895 m
    /// below the hips at the foot centre, so the foot is on the ground for the lower half of
    /// the cycle and presses in by up to v H_swing).
    pub reference_height_m: f64,
    /// a: first-order smoothing of the home position per servo sample (default 0.005, a time
    /// constant of 0.2 s at 1 kHz).
    pub home_smoothing: f64,
    /// Front-foot home position ahead of the hip joint, m (default -0.05, near the centre of
    /// mass so that the pressing feet do not pitch the trunk up).
    pub home_forward_m: f64,
    /// Front-foot home position outward of the thigh, m (default 0.15). The sprawl matters:
    /// Aliengo's knee only bends backwards, and with the trunk 0.116 m above the ramp a foot
    /// under the thigh puts the knee (or the calf) on the ground; abducting the leg about 55
    /// degrees lifts the knee clear.
    pub home_outward_m: f64,
    /// K_q of the front legs (HAA, HFE, KFE), N m/rad (default 60, 60, 60).
    pub front_stiffness: [f64; 3],
    /// D_q of the front legs, N m s/rad (default 1, 1, 1).
    pub front_damping: [f64; 3],
    /// Retracted hind-leg joint angles (HAA, HFE, KFE), rad (default 0, 2.6, -2.6: thigh
    /// pointing back and up, knee folded, foot 5 cm above the ramp).
    pub hind_home: [f64; 3],
    /// K_q holding the hind legs, N m/rad (default 60, 60, 60).
    pub hind_stiffness: [f64; 3],
    /// D_q of the hind legs, N m s/rad (default 2, 2, 2).
    pub hind_damping: [f64; 3],
    /// Settle time on the belly before the front legs start, s (default 1.0).
    pub settle_time_s: f64,
    /// Heading gain, 1/rad (default 0: no steering, SPEC's `p_steer = 0`). When positive,
    /// the front feet's strokes are scaled by `1 -+ k e` (left, right; at most +-0.8), where
    /// `e` is the angle from the trunk's forward axis to the fall line, found from the IMU
    /// (gravity projected on the trunk's plane): the foot on the side the robot must turn
    /// away from pushes harder. The traverse steers with 1.0: over a long slide the
    /// unsteered robot spins round.
    pub steer_gain_per_rad: f64,
}

impl Default for SlideParams {
    fn default() -> Self {
        Self {
            speed_mps: 0.2,
            servo_rate_hz: 1000.0,
            step_frequency_hz: 1.5,
            forward_amplitude_s: 0.3,
            swing_length_s: 0.6,
            swing_height_s: 0.25,
            reference_height_m: 0.09,
            home_smoothing: 0.005,
            home_forward_m: -0.05,
            home_outward_m: 0.15,
            front_stiffness: [60.0; 3],
            front_damping: [1.0; 3],
            hind_home: [0.0, 2.6, -2.6],
            hind_stiffness: [60.0; 3],
            hind_damping: [2.0; 3],
            settle_time_s: 1.0,
            steer_gain_per_rad: 0.0,
        }
    }
}

/// A sliding-controller parameter out of range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("slide parameter `{field}` = {value} is invalid; allowed: {allowed}")]
pub struct SlideParamsError {
    /// The parameter.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// What is accepted.
    pub allowed: &'static str,
}

impl SlideParams {
    /// Checks every field; the error names the first that is out of range.
    ///
    /// One check per field, in the order of the struct, on purpose: each names its field and range.
    pub fn validate(&self) -> Result<(), SlideParamsError> {
        let scalar = [
            (
                "speed_mps",
                self.speed_mps,
                self.speed_mps >= 0.0 && self.speed_mps <= 1.0,
                "0 <= v <= 1 m/s",
            ),
            (
                "servo_rate_hz",
                self.servo_rate_hz,
                self.servo_rate_hz > 0.0,
                "a positive rate in Hz",
            ),
            (
                "step_frequency_hz",
                self.step_frequency_hz,
                self.step_frequency_hz > 0.0 && self.step_frequency_hz <= 5.0,
                "0 < f <= 5 Hz",
            ),
            (
                "forward_amplitude_s",
                self.forward_amplitude_s,
                self.forward_amplitude_s >= 0.0,
                ">= 0 s",
            ),
            (
                "swing_length_s",
                self.swing_length_s,
                self.swing_length_s >= 0.0,
                ">= 0 s",
            ),
            (
                "swing_height_s",
                self.swing_height_s,
                self.swing_height_s >= 0.0,
                ">= 0 s",
            ),
            (
                "reference_height_m",
                self.reference_height_m,
                self.reference_height_m > 0.0,
                "z0 > 0 m",
            ),
            (
                "home_smoothing",
                self.home_smoothing,
                self.home_smoothing > 0.0 && self.home_smoothing < 1.0,
                "0 < a < 1",
            ),
            (
                "home_forward_m",
                self.home_forward_m,
                self.home_forward_m.abs() < 0.4,
                "|x| < 0.4 m",
            ),
            (
                "home_outward_m",
                self.home_outward_m,
                self.home_outward_m.abs() < 0.3,
                "|y| < 0.3 m",
            ),
            (
                "settle_time_s",
                self.settle_time_s,
                self.settle_time_s >= 0.0,
                ">= 0 s",
            ),
            (
                "steer_gain_per_rad",
                self.steer_gain_per_rad,
                (0.0..=10.0).contains(&self.steer_gain_per_rad),
                "0 <= k <= 10 per rad (0: no steering)",
            ),
        ];
        for (field, value, ok, allowed) in scalar {
            if !(value.is_finite() && ok) {
                return Err(SlideParamsError {
                    field,
                    value: value.to_string(),
                    allowed,
                });
            }
        }
        let gains = [
            ("front_stiffness", self.front_stiffness),
            ("front_damping", self.front_damping),
            ("hind_stiffness", self.hind_stiffness),
            ("hind_damping", self.hind_damping),
        ];
        for (field, g) in gains {
            if g.iter().any(|v| !v.is_finite() || *v < 0.0) {
                return Err(SlideParamsError {
                    field,
                    value: format!("{g:?}"),
                    allowed: "finite gains >= 0",
                });
            }
        }
        Ok(())
    }

    fn trajectory(&self) -> TrajectoryParams {
        TrajectoryParams {
            speed: self.speed_mps,
            step_frequency: self.step_frequency_hz,
            forward_amplitude: self.forward_amplitude_s,
            swing_length: self.swing_length_s,
            swing_height: self.swing_height_s,
            reference_height: self.reference_height_m,
            home_smoothing: self.home_smoothing,
        }
    }
}

const FRONT: [Leg; 2] = [Leg::LF, Leg::RF];
const HIND: [Leg; 2] = [Leg::LH, Leg::RH];

/// The sliding controller (front-leg thrust on the belly shell).
#[derive(Clone, Debug)]
pub struct SlideController {
    params: SlideParams,
    legs: [LegGeometry; 2],
    trajectories: [FootTrajectory; 2],
    front_impedance: JointImpedance,
    hind_impedance: JointImpedance,
    start_joints: [f64; NUM_JOINTS],
    q_ref: [[f64; 3]; 2],
    qdot_ref: [[f64; 3]; 2],
    references: [FootReference; 2],
    next_sample_time: Option<f64>,
    unreachable_samples: u64,
    /// Stroke scale of each front foot (LF, RF), from the heading error.
    stroke_scale: [f64; 2],
    measuring: bool,
}

impl SlideController {
    /// Builds the controller for `model`; the parameters must be valid.
    pub fn new(model: &RobotModel, params: SlideParams) -> Result<Self, SlideParamsError> {
        params.validate()?;
        let legs = FRONT.map(|leg| model.leg(leg).clone());
        let traj_params = params.trajectory();
        let homes = FRONT.map(|leg| front_home(model.leg(leg), &params));
        let trajectories =
            std::array::from_fn(|i| FootTrajectory::new(traj_params, homes[i], homes[i]));
        let start_feet: [Vector3<f64>; 2] =
            std::array::from_fn(|i| homes[i] + trajectories[i].offset(0.0).0);
        let mut start_joints = [0.0; NUM_JOINTS];
        let mut q_ref = [[0.0; 3]; 2];
        for (i, leg) in FRONT.iter().enumerate() {
            let q = legs[i]
                .inverse(&start_feet[i])
                .map_err(|_| SlideParamsError {
                    field: "reference_height_m",
                    value: format!(
                        "{} (with home_forward_m {})",
                        params.reference_height_m, params.home_forward_m
                    ),
                    allowed: "a front-foot start position inside the leg's reach",
                })?;
            q_ref[i] = q;
            for j in LegJoint::ALL {
                start_joints[leg.joint_index(j)] = q[j.index()];
            }
        }
        for leg in HIND {
            for j in LegJoint::ALL {
                start_joints[leg.joint_index(j)] = params.hind_home[j.index()];
            }
        }
        let references = start_feet.map(|position| FootReference {
            position,
            velocity: Vector3::zeros(),
        });
        Ok(Self {
            front_impedance: JointImpedance {
                stiffness: params.front_stiffness,
                damping: params.front_damping,
            },
            hind_impedance: JointImpedance {
                stiffness: params.hind_stiffness,
                damping: params.hind_damping,
            },
            params,
            legs,
            trajectories,
            start_joints,
            q_ref,
            qdot_ref: [[0.0; 3]; 2],
            references,
            next_sample_time: None,
            unreachable_samples: 0,
            stroke_scale: [1.0; 2],
            measuring: false,
        })
    }

    /// Joint angles of the nominal start pose: front feet at the trajectory's first sample,
    /// hind legs retracted.
    pub fn start_joints(&self) -> [f64; NUM_JOINTS] {
        self.start_joints
    }

    /// The parameters in use.
    pub fn params(&self) -> &SlideParams {
        &self.params
    }

    /// The latest front-foot references (LF, RF), base frame.
    pub fn foot_references(&self) -> &[FootReference; 2] {
        &self.references
    }

    /// Servo samples whose foot target had no inverse-kinematics solution (the previous
    /// joint reference was kept).
    pub fn unreachable_samples(&self) -> u64 {
        self.unreachable_samples
    }

    fn servo_sample(&mut self, trajectory_time: f64) {
        for i in 0..2 {
            let reference =
                self.trajectories[i].sample_steered(trajectory_time, self.stroke_scale[i]);
            self.references[i] = reference;
            match self.legs[i].inverse(&reference.position) {
                Ok(q) => {
                    self.q_ref[i] = q;
                    let jac = self.legs[i].foot_jacobian(&q);
                    self.qdot_ref[i] = match jac.try_inverse() {
                        Some(inv) => {
                            let qd = inv * reference.velocity;
                            [qd.x, qd.y, qd.z]
                        }
                        None => [0.0; 3],
                    };
                }
                Err(_) => {
                    self.unreachable_samples += 1;
                    self.qdot_ref[i] = [0.0; 3];
                }
            }
        }
    }
}

/// The front-foot home position in the base frame: ahead of the hip, under the thigh, at the
/// hip plane (the generator adds -z0).
fn front_home(leg: &LegGeometry, params: &SlideParams) -> Vector3<f64> {
    let outward = params.home_outward_m * leg.hip_offset_y.signum();
    Vector3::new(
        leg.hip_origin.x + params.home_forward_m,
        leg.hip_origin.y + leg.hip_offset_y + outward,
        0.0,
    )
}

/// Angle from the trunk's forward axis to the fall line, in the trunk's plane, rad
/// (positive: the fall line is to the left), faded out below 5 degrees of slope where the
/// fall line is ill-defined.
fn heading_error(obs: &Observation) -> f64 {
    let down = obs.base.orientation.inverse() * Vector3::new(0.0, 0.0, -1.0);
    let in_plane = (down.x * down.x + down.y * down.y).sqrt();
    let fade = (in_plane / 5f64.to_radians().sin()).min(1.0);
    if in_plane < 1e-9 {
        return 0.0;
    }
    fade * down.y.atan2(down.x)
}

impl Controller for SlideController {
    fn update(&mut self, obs: &Observation) -> JointTorques {
        let t = obs.time;
        if self.params.steer_gain_per_rad > 0.0 {
            let steer = (self.params.steer_gain_per_rad * heading_error(obs)).clamp(-0.8, 0.8);
            // To turn left the right foot pushes harder.
            self.stroke_scale = [1.0 - steer, 1.0 + steer];
        }
        if t >= self.params.settle_time_s {
            self.measuring = true;
            let period = 1.0 / self.params.servo_rate_hz;
            let next = *self
                .next_sample_time
                .get_or_insert(self.params.settle_time_s);
            if t + 1e-9 >= next {
                self.servo_sample(next - self.params.settle_time_s);
                // Zero-order hold between servo samples; catch up if the tick is slower.
                let mut following = next + period;
                while following <= t + 1e-9 {
                    following += period;
                }
                self.next_sample_time = Some(following);
            }
        }
        let mut tau = [0.0; NUM_JOINTS];
        for (i, leg) in FRONT.iter().enumerate() {
            let k = leg.joint_index(LegJoint::Haa);
            let leg_tau = self.front_impedance.torques(
                &self.q_ref[i],
                &self.qdot_ref[i],
                &obs.joints.q[k..k + 3],
                &obs.joints.qdot[k..k + 3],
            );
            tau[k..k + 3].copy_from_slice(&leg_tau);
        }
        for leg in HIND {
            let k = leg.joint_index(LegJoint::Haa);
            let leg_tau = self.hind_impedance.torques(
                &self.params.hind_home,
                &[0.0; 3],
                &obs.joints.q[k..k + 3],
                &obs.joints.qdot[k..k + 3],
            );
            tau[k..k + 3].copy_from_slice(&leg_tau);
        }
        JointTorques(tau)
    }

    fn measuring(&self) -> bool {
        self.measuring
    }
}

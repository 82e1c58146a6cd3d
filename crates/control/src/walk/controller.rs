//! The walking controller: stand up, balance, trot downhill under the convex MPC.
//!
//! Phases (the rule is the same for every run):
//! 1. stand-up, `stand_time_s`: joint PD holding the nominal standing pose; at its end the
//!    terrain plane is estimated from the four feet and gravity from the IMU at rest;
//! 2. balance, `balance_time_s`: MPC with all four feet in stance;
//! 3. trot: the command ramps from 0 to the speed over `speed_ramp_s`; the measured window
//!    opens once the ramp is done and one full gait cycle has passed at full speed.
//!
//! Stance legs apply the planned ground force `f` through `tau = -J^T f` (`f` is the force
//! of the ground on the foot, in the base frame; the leg pushes on the ground with `-f`).
//! Swing legs track the swing trajectory with the preset's torque layer (`leg_torque.rs`:
//! joint PD, or Cartesian impedance with feedback linearisation), and the joints' known
//! losses are compensated as the preset says.

use glissade_model::composite::composite_body;
use glissade_model::{
    JointTorques, Leg, LegGeometry, LegJoint, NUM_JOINTS, Observation, RobotModel,
};
use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::mpc::qp::MpcStatus;
use crate::mpc::{ConvexMpc, MpcProblem, State};
use crate::walk::gait::TrotGait;
use crate::walk::params::{WalkParams, WalkParamsError};
use crate::walk::terrain::TerrainFrame;
use crate::{Controller, MpcStats, Telemetry};

mod leg_torque;
mod mpc_plan;

/// Why a walking controller could not be built.
#[derive(Debug, thiserror::Error)]
pub enum WalkSetupError {
    /// A parameter is out of range.
    #[error(transparent)]
    Params(#[from] WalkParamsError),
    /// The standing pose for this slope is out of the legs' reach.
    #[error("the standing pose at {slope_deg:.1} degrees is out of reach of leg {leg}")]
    Unreachable {
        /// The slope.
        slope_deg: f64,
        /// The leg.
        leg: &'static str,
    },
    /// The QP could not be set up.
    #[error(transparent)]
    Mpc(#[from] crate::mpc::qp::MpcSetupError),
}

/// The trunk state in the terrain frame.
struct TerrainState {
    rotation: Rotation3<f64>,
    base: Vector3<f64>,
    com: Vector3<f64>,
    omega: Vector3<f64>,
    base_velocity: Vector3<f64>,
    com_velocity: Vector3<f64>,
    feet: [Vector3<f64>; 4],
}

/// Where the terrain and gravity were found at the end of the stand-up.
#[derive(Clone, Copy, Debug)]
struct Calibration {
    terrain: TerrainFrame,
    /// Gravity in the terrain frame, m/s^2.
    gravity: Vector3<f64>,
    /// Its magnitude, m/s^2.
    g: f64,
    height: f64,
    shift: f64,
    lateral_reference: f64,
    /// The point the lateral reference was taken at, world frame.
    lateral_point: Vector3<f64>,
}

impl Calibration {
    /// The calibration for `terrain`, the rest kept: gravity turned into it, the slope's
    /// height and foothold shift, the lateral reference re-expressed.
    fn on(&self, terrain: TerrainFrame, params: &WalkParams) -> Self {
        let slope = terrain.slope();
        Self {
            terrain,
            gravity: terrain.vector_to_terrain(&Vector3::new(0.0, 0.0, -self.g)),
            height: params.height(slope),
            shift: params.foothold_shift(slope),
            lateral_reference: terrain.point_to_terrain(&self.lateral_point).y,
            ..*self
        }
    }
}

/// The MPC walker.
pub struct WalkController {
    /// The robot as the walker knows it (its leg dynamics, actuators included).
    model: RobotModel,
    params: WalkParams,
    legs: [LegGeometry; 4],
    foot_radius: f64,
    mass: f64,
    com_base: Vector3<f64>,
    inertia_base: Matrix3<f64>,
    gait: TrotGait,
    mpc: ConvexMpc,
    stand_joints: [f64; NUM_JOINTS],
    calibration: Option<Calibration>,
    forces: [Vector3<f64>; 4],
    next_solve_time: f64,
    liftoff: [Option<Vector3<f64>>; 4],
    swing_reference: [[f64; 3]; 4],
    stats: MpcStats,
    last_solve: Option<(f64, MpcStatus)>,
    gait_time: f64,
    x_ref: Vec<State>,
    stance: Vec<[bool; 4]>,
    lever: Vec<[Vector3<f64>; 4]>,
    /// Where each foot last stood loaded, world frame (terrain tracking).
    footprints: [Option<Vector3<f64>>; 4],
    measuring: bool,
}

impl WalkController {
    /// A walker for `model`, placed on a ramp of `slope_rad` (the experimenter's nominal
    /// standing pose depends on it; the controller itself estimates the terrain).
    ///
    /// Long on purpose: the walker's construction reads as one sequence (checks, standing pose, composite body, MPC pattern).
    pub fn new(
        model: &RobotModel,
        params: WalkParams,
        slope_rad: f64,
    ) -> Result<Self, WalkSetupError> {
        params.validate()?;
        let legs = Leg::ALL.map(|leg| model.leg(leg).clone());
        let stand_joints = standing_joints(&legs, &params, slope_rad, model.foot_radius())?;
        let body = composite_body(model, &stand_joints);
        let n = params.horizon;
        let settings = params.mpc_settings();
        let nominal_lever = Leg::ALL.map(|leg| {
            let g = model.leg(leg);
            Vector3::new(
                g.hip_origin.x,
                g.hip_origin.y + g.hip_offset_y,
                -params.height_flat_m,
            )
        });
        let x_ref = vec![State::zeros(); n];
        let stance = vec![[true; 4]; n];
        let lever = vec![nominal_lever; n];
        let nominal = MpcProblem {
            x0: State::zeros(),
            x_ref: &x_ref,
            stance: &stance,
            lever: &lever,
            inertia_inv: body.inertia.try_inverse().unwrap_or_else(Matrix3::identity),
            mass: body.mass,
            gravity: Vector3::new(0.0, 0.0, -1.625),
            yaw: 0.0,
            mu: params.friction_coefficient,
            f_max: params.max_force_weights * body.mass * 1.625,
        };
        let mpc = ConvexMpc::new(settings, &nominal)?;
        let gait = TrotGait {
            frequency: params.step_frequency_hz,
            duty: params.duty_factor,
        };
        let swing_reference = std::array::from_fn(|i| {
            let k = 3 * i;
            [stand_joints[k], stand_joints[k + 1], stand_joints[k + 2]]
        });
        Ok(Self {
            model: model.clone(),
            legs,
            foot_radius: model.foot_radius(),
            mass: body.mass,
            com_base: body.com,
            inertia_base: body.inertia,
            gait,
            mpc,
            stand_joints,
            calibration: None,
            forces: [Vector3::zeros(); 4],
            next_solve_time: 0.0,
            liftoff: [None; 4],
            swing_reference,
            stats: MpcStats::default(),
            last_solve: None,
            gait_time: f64::NEG_INFINITY,
            x_ref,
            stance,
            lever,
            footprints: [None; 4],
            measuring: false,
            params,
        })
    }

    /// Joint angles of the nominal standing pose.
    pub fn start_joints(&self) -> [f64; NUM_JOINTS] {
        self.stand_joints
    }

    /// Trunk height above the ramp of the nominal standing pose, m.
    pub fn start_height(&self, slope_rad: f64) -> f64 {
        self.params.height(slope_rad)
    }

    /// The parameters in use.
    pub fn params(&self) -> &WalkParams {
        &self.params
    }

    fn walk_start(&self) -> f64 {
        self.params.stand_time_s + self.params.balance_time_s
    }

    fn commanded_speed(&self, gait_time: f64) -> f64 {
        if self.params.speed_ramp_s <= 0.0 {
            return self.params.speed_mps;
        }
        self.params.speed_mps * (gait_time / self.params.speed_ramp_s).clamp(0.0, 1.0)
    }

    fn terrain_state(&self, obs: &Observation, terrain: &TerrainFrame) -> TerrainState {
        let r_wb = obs.base.orientation.to_rotation_matrix();
        let rotation = terrain.rotation.inverse() * r_wb;
        let base = terrain.point_to_terrain(&obs.base.position);
        let com_offset = rotation * self.com_base;
        let omega = terrain.vector_to_terrain(&obs.base.angular_velocity);
        let base_velocity = terrain.vector_to_terrain(&obs.base.linear_velocity);
        let feet = std::array::from_fn(|i| {
            let k = 3 * i;
            base + rotation
                * self.legs[i].foot_position(&[
                    obs.joints.q[k],
                    obs.joints.q[k + 1],
                    obs.joints.q[k + 2],
                ])
        });
        TerrainState {
            rotation,
            base,
            com: base + com_offset,
            omega,
            base_velocity,
            com_velocity: base_velocity + omega.cross(&com_offset),
            feet,
        }
    }

    fn calibrate(&mut self, obs: &Observation) {
        let r_wb = obs.base.orientation.to_rotation_matrix();
        let feet_world: [Vector3<f64>; 4] = std::array::from_fn(|i| {
            let k = 3 * i;
            obs.base.position
                + r_wb
                    * self.legs[i].foot_position(&[
                        obs.joints.q[k],
                        obs.joints.q[k + 1],
                        obs.joints.q[k + 2],
                    ])
        });
        let terrain = TerrainFrame::from_feet(&feet_world, self.foot_radius);
        self.footprints = feet_world.map(Some);
        // At rest the IMU reads the specific force -g: its magnitude is the local gravity.
        let g = obs.imu.linear_acceleration.norm();
        let gravity = terrain.vector_to_terrain(&Vector3::new(0.0, 0.0, -g));
        let slope = terrain.slope();
        let state_com_y = terrain.point_to_terrain(&obs.base.position).y;
        self.calibration = Some(Calibration {
            terrain,
            gravity,
            g,
            height: self.params.height(slope),
            shift: self.params.foothold_shift(slope),
            lateral_reference: state_com_y,
            lateral_point: obs.base.position,
        });
    }

    /// The slope of the ground as the walker estimates it (from its feet), rad; `None` before
    /// the stand-up's end.
    pub fn terrain_slope(&self) -> Option<f64> {
        self.calibration.map(|c| c.terrain.slope())
    }

    /// Terrain tracking: remembers where each loaded stance foot stands, and at each MPC
    /// solve moves the terrain plane towards the plane of the four latest footprints, with
    /// the time constant `terrain_tracking_s` (a first-order filter on its normal and
    /// origin, so that one misplaced foot does not tilt the plan at once).
    fn track_terrain(&mut self, obs: &Observation, stance: &[bool; 4]) -> Option<Calibration> {
        let cal = self.calibration?;
        let r_wb = obs.base.orientation.to_rotation_matrix();
        for (i, &in_stance) in stance.iter().enumerate() {
            if in_stance && obs.feet[i].in_contact {
                let k = 3 * i;
                let q = [obs.joints.q[k], obs.joints.q[k + 1], obs.joints.q[k + 2]];
                self.footprints[i] =
                    Some(obs.base.position + r_wb * self.legs[i].foot_position(&q));
            }
        }
        let feet = [
            self.footprints[0]?,
            self.footprints[1]?,
            self.footprints[2]?,
            self.footprints[3]?,
        ];
        let measured = TerrainFrame::from_feet(&feet, self.foot_radius);
        let blend = (self.params.mpc_period_s / self.params.terrain_tracking_s).min(1.0);
        let normal = cal.terrain.normal() + blend * (measured.normal() - cal.terrain.normal());
        let origin = cal.terrain.origin + blend * (measured.origin - cal.terrain.origin);
        Some(cal.on(TerrainFrame::from_plane(&origin, &normal), &self.params))
    }

    /// Planned touchdown point of `leg` touching down `dt_touchdown` from now.
    fn stand_torques(&self, obs: &Observation) -> JointTorques {
        JointTorques(std::array::from_fn(|i| {
            self.params.stand_kp * (self.stand_joints[i] - obs.joints.q[i])
                - self.params.stand_kd * obs.joints.qdot[i]
        }))
    }
}

/// The nominal standing feet (LF, RF, LH, RH) in the base frame: trunk parallel to the ramp
/// at the slope's height, feet under the thighs, shifted downhill by the slope's foothold
/// shift.
pub(crate) fn standing_feet(
    legs: &[LegGeometry; 4],
    params: &WalkParams,
    slope_rad: f64,
    foot_radius: f64,
) -> [Vector3<f64>; 4] {
    let height = params.height(slope_rad);
    let shift = params.foothold_shift(slope_rad);
    std::array::from_fn(|i| {
        let g = &legs[i];
        Vector3::new(
            g.hip_origin.x + shift,
            g.hip_origin.y + g.hip_offset_y,
            foot_radius - height,
        )
    })
}

/// The nominal standing pose: the joint angles of [`standing_feet`].
fn standing_joints(
    legs: &[LegGeometry; 4],
    params: &WalkParams,
    slope_rad: f64,
    foot_radius: f64,
) -> Result<[f64; NUM_JOINTS], WalkSetupError> {
    let mut q = [0.0; NUM_JOINTS];
    let feet = standing_feet(legs, params, slope_rad, foot_radius);
    for leg in Leg::ALL {
        let solution = legs[leg.index()].inverse(&feet[leg.index()]).map_err(|_| {
            WalkSetupError::Unreachable {
                slope_deg: slope_rad.to_degrees(),
                leg: leg.name(),
            }
        })?;
        for j in LegJoint::ALL {
            q[leg.joint_index(j)] = solution[j.index()];
        }
    }
    Ok(q)
}

impl Controller for WalkController {
    fn update(&mut self, obs: &Observation) -> JointTorques {
        let t = obs.time;
        if t < self.params.stand_time_s {
            return self.stand_torques(obs);
        }
        if self.calibration.is_none() {
            self.calibrate(obs);
            self.next_solve_time = t;
        }
        let Some(mut cal) = self.calibration else {
            return self.stand_torques(obs);
        };
        let gait_time = t - self.walk_start();
        self.gait_time = gait_time;
        let speed = if gait_time >= 0.0 {
            self.commanded_speed(gait_time)
        } else {
            0.0
        };
        if gait_time >= self.params.speed_ramp_s + 1.0 / self.gait.frequency {
            self.measuring = true;
        }
        let solve_now = t + 1e-9 >= self.next_solve_time;
        if solve_now && self.params.terrain_tracking_s > 0.0 && gait_time >= 0.0 {
            let stance = Leg::ALL.map(|leg| self.gait.swing_progress(leg, gait_time).is_none());
            if let Some(tracked) = self.track_terrain(obs, &stance) {
                self.calibration = Some(tracked);
                cal = tracked;
            }
        }
        let s = self.terrain_state(obs, &cal.terrain);
        if solve_now {
            self.solve_mpc(&s, &cal, gait_time, speed);
            self.next_solve_time += self.params.mpc_period_s;
        }
        let mut tau = [0.0; NUM_JOINTS];
        for leg in Leg::ALL {
            let i = leg.index();
            let k = 3 * i;
            let q = [obs.joints.q[k], obs.joints.q[k + 1], obs.joints.q[k + 2]];
            let qdot = [
                obs.joints.qdot[k],
                obs.joints.qdot[k + 1],
                obs.joints.qdot[k + 2],
            ];
            let jac = self.legs[i].foot_jacobian(&q);
            let swing = if gait_time >= 0.0 {
                self.gait.swing_progress(leg, gait_time)
            } else {
                None
            };
            let leg_tau = match swing {
                None => {
                    self.liftoff[i] = None;
                    self.stance_torque(leg, &s, &jac)
                }
                Some(progress) => self.swing_torque(leg, &s, &cal, speed, progress, &q, &qdot),
            };
            tau[k..k + 3].copy_from_slice(leg_tau.as_slice());
        }
        JointTorques(self.finish_torques(tau, &obs.joints.qdot))
    }

    fn measuring(&self) -> bool {
        self.measuring
    }

    fn mpc_stats(&self) -> Option<MpcStats> {
        Some(self.stats.clone())
    }

    fn telemetry(&self) -> Telemetry {
        let (time, status) = match self.last_solve {
            Some((ms, MpcStatus::Solved)) => (ms, "solved"),
            Some((ms, MpcStatus::Inaccurate)) => (ms, "inaccurate"),
            Some((ms, MpcStatus::Failed)) => (ms, "failed"),
            None => (0.0, "none"),
        };
        let gait_phase = (self.gait_time >= 0.0)
            .then(|| Leg::ALL.map(|leg| self.gait.phase(leg, self.gait_time)));
        Telemetry {
            gait_phase,
            mpc_solve_time_ms: time,
            mpc_status: status,
        }
    }
}

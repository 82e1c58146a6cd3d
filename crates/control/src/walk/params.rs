//! Configuration of the walking controller, with documented defaults.

pub use glissade_model::WalkPreset;
use serde::{Deserialize, Serialize};

/// How the walker turns its plan into joint torques.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorqueLayer {
    /// glissade's own: swing legs track the swing trajectory with a joint PD (`swing_kp`,
    /// `swing_kd`) about the closed-form IK of the swing point.
    JointPd,
    /// The study's (Quadruped-PyMPC): swing legs under a Cartesian impedance
    /// (`swing_cartesian_kp`, `swing_cartesian_kd`) with feedback linearisation through the
    /// leg's joint-space mass matrix (armature included) plus gravity and Coriolis.
    CartesianImpedance,
}

/// Every gain and gait parameter of the walker.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkParams {
    /// Commanded forward speed downhill, m/s (default 0.2).
    pub speed_mps: f64,
    /// Trot cycles per second, Hz (default 1.4, Quadruped-PyMPC's trot).
    pub step_frequency_hz: f64,
    /// Stance fraction of the cycle (default 0.65, Quadruped-PyMPC's trot).
    pub duty_factor: f64,
    /// MPC horizon steps N (reference 12, efficient 10).
    pub horizon: usize,
    /// MPC step, s (reference 0.02, Quadruped-PyMPC's; efficient 0.05: N dt = 0.5 s covers
    /// the 0.46 s stance; N = 12 at 0.04 s walked the same grid and cost 20 % more per solve).
    pub mpc_dt_s: f64,
    /// Time between MPC solves, s (reference 0.01, 100 Hz; efficient 0.02, 50 Hz; forces
    /// held in between).
    pub mpc_period_s: f64,
    /// Friction coefficient of the MPC's cones (default 0.9: 10 % below the default foot
    /// friction 1.0; at 0.8 the cones bind at 35 degrees, where tan 35 = 0.70, and the walker
    /// overshoots its speed by 8-9 %).
    pub friction_coefficient: f64,
    /// Upper bound of each foot's normal force as a multiple of the weight (default 1.0).
    pub max_force_weights: f64,
    /// Trunk-origin height above the ramp on level ground, m (default 0.30).
    pub height_flat_m: f64,
    /// Trunk-origin height above the ramp at 35 degrees, m (default 0.28; the walker fell at
    /// 35 degrees with 0.18 and 0.22); the height is interpolated linearly in the slope in
    /// between (and extrapolated beyond).
    pub height_35deg_m: f64,
    /// Swing clearance along the ramp normal, m (default 0.06).
    pub swing_clearance_m: f64,
    /// Raibert speed-feedback gain, s (default 0.1), clipped to +-0.05 m.
    pub foothold_feedback_s: f64,
    /// Swing-leg joint stiffness of the joint-PD layer, N m/rad (default 40).
    pub swing_kp: f64,
    /// Swing-leg joint damping of the joint-PD layer, N m s/rad (default 1.0).
    pub swing_kd: f64,
    /// Stand-up joint stiffness, N m/rad (default 150).
    pub stand_kp: f64,
    /// Stand-up joint damping, N m s/rad (default 4).
    pub stand_kd: f64,
    /// Stand-up time under joint PD, s (default 1.0).
    pub stand_time_s: f64,
    /// All-feet MPC balance before the trot, s (default 0.5).
    pub balance_time_s: f64,
    /// Time to ramp the command from 0 to the speed, s (default 1.0).
    pub speed_ramp_s: f64,
    /// Weights of the state error (roll, pitch, yaw, x, y, z, omega, v).
    pub state_weights: [f64; 12],
    /// Weight of the force error about the weight-sharing reference, 1/N^2 (default 1e-3).
    pub force_weight: f64,
    /// The torque layer (reference: Cartesian impedance; efficient: joint PD).
    pub torque_layer: TorqueLayer,
    /// Swing-foot Cartesian stiffness per axis, N/m (reference: 500, Quadruped-PyMPC's).
    pub swing_cartesian_kp: f64,
    /// Swing-foot Cartesian damping per axis, N s/m (reference: 10).
    pub swing_cartesian_kd: f64,
    /// Add the joints' own viscous damping torque `b qdot` to every command (reference: on).
    pub damping_compensation: bool,
    /// Add the joints' Coulomb friction `F_s tanh(qdot / 0.05 rad/s)` to every command
    /// (efficient: on; the reference walker does not).
    pub friction_compensation: bool,
    /// Commanded torques are clipped to this fraction of each joint's effort limit
    /// (reference: 0.9; efficient: 1.0, the world's own clamp).
    pub torque_limit_fraction: f64,
    /// Time constant with which the trotting walker follows the plane of its feet, s
    /// (default 0: the plane found at the end of the stand-up is kept, as on a ramp of one
    /// slope; the traverse sets 0.3 s, about half a gait cycle, on a course whose slope
    /// changes).
    pub terrain_tracking_s: f64,
}

impl Default for WalkParams {
    /// The reference preset.
    fn default() -> Self {
        Self::preset(WalkPreset::Reference)
    }
}

impl WalkParams {
    /// The parameters of `preset`.
    pub fn preset(preset: WalkPreset) -> Self {
        match preset {
            WalkPreset::Efficient => Self::efficient(),
            WalkPreset::Reference => Self::reference(),
        }
    }

    /// The study's walker (Quadruped-PyMPC's torque layer and rates) on glissade's MPC with
    /// exact friction cones about the ramp normal. The gait (trot 1.4 Hz, duty 0.65) is the
    /// efficient walker's; the step height 0.2 x hip height is 0.06 m at the 0.30 m walking
    /// height, the efficient walker's clearance too.
    pub fn reference() -> Self {
        Self {
            horizon: 12,
            mpc_dt_s: 0.02,
            mpc_period_s: 0.01,
            torque_layer: TorqueLayer::CartesianImpedance,
            damping_compensation: true,
            friction_compensation: false,
            torque_limit_fraction: 0.9,
            ..Self::efficient()
        }
    }

    /// glissade's own lighter walker.
    pub fn efficient() -> Self {
        Self {
            speed_mps: 0.2,
            step_frequency_hz: 1.4,
            duty_factor: 0.65,
            horizon: 10,
            mpc_dt_s: 0.05,
            mpc_period_s: 0.02,
            friction_coefficient: 0.9,
            max_force_weights: 1.0,
            height_flat_m: 0.30,
            height_35deg_m: 0.28,
            swing_clearance_m: 0.06,
            foothold_feedback_s: 0.1,
            swing_kp: 40.0,
            swing_kd: 1.0,
            stand_kp: 150.0,
            stand_kd: 4.0,
            stand_time_s: 1.0,
            balance_time_s: 0.5,
            speed_ramp_s: 1.0,
            state_weights: [
                200.0, 200.0, 50.0, 0.0, 50.0, 500.0, 5.0, 5.0, 5.0, 200.0, 200.0, 200.0,
            ],
            force_weight: 1e-3,
            torque_layer: TorqueLayer::JointPd,
            swing_cartesian_kp: 500.0,
            swing_cartesian_kd: 10.0,
            damping_compensation: true,
            friction_compensation: true,
            torque_limit_fraction: 1.0,
            terrain_tracking_s: 0.0,
        }
    }
}

/// A walking parameter out of range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("walk parameter `{field}` = {value} is invalid; allowed: {allowed}")]
pub struct WalkParamsError {
    /// The parameter.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// What is accepted.
    pub allowed: &'static str,
}

impl WalkParams {
    /// Checks every field; the error names the first that is out of range.
    ///
    /// One check per field, in the order of the struct, on purpose: each names its field and range.
    pub fn validate(&self) -> Result<(), WalkParamsError> {
        let checks = [
            (
                "speed_mps",
                self.speed_mps,
                (0.0..=1.0).contains(&self.speed_mps),
                "0 <= v <= 1 m/s",
            ),
            (
                "step_frequency_hz",
                self.step_frequency_hz,
                self.step_frequency_hz > 0.0 && self.step_frequency_hz <= 5.0,
                "0 < f <= 5 Hz",
            ),
            (
                "duty_factor",
                self.duty_factor,
                self.duty_factor > 0.5 && self.duty_factor < 1.0,
                "0.5 < duty < 1",
            ),
            (
                "horizon",
                self.horizon as f64,
                (2..=40).contains(&self.horizon),
                "2 to 40 steps",
            ),
            (
                "mpc_dt_s",
                self.mpc_dt_s,
                self.mpc_dt_s > 0.0 && self.mpc_dt_s <= 0.2,
                "0 < dt <= 0.2 s",
            ),
            (
                "mpc_period_s",
                self.mpc_period_s,
                self.mpc_period_s > 0.0 && self.mpc_period_s <= self.mpc_dt_s,
                "0 < period <= mpc_dt_s",
            ),
            (
                "friction_coefficient",
                self.friction_coefficient,
                self.friction_coefficient > 0.0,
                "> 0",
            ),
            (
                "max_force_weights",
                self.max_force_weights,
                self.max_force_weights > 0.0,
                "> 0",
            ),
            (
                "height_flat_m",
                self.height_flat_m,
                (0.12..=0.45).contains(&self.height_flat_m),
                "0.12 to 0.45 m",
            ),
            (
                "height_35deg_m",
                self.height_35deg_m,
                (0.12..=0.45).contains(&self.height_35deg_m),
                "0.12 to 0.45 m",
            ),
            (
                "swing_clearance_m",
                self.swing_clearance_m,
                (0.0..=0.2).contains(&self.swing_clearance_m),
                "0 to 0.2 m",
            ),
            (
                "foothold_feedback_s",
                self.foothold_feedback_s,
                self.foothold_feedback_s >= 0.0,
                ">= 0 s",
            ),
            ("swing_kp", self.swing_kp, self.swing_kp >= 0.0, ">= 0"),
            ("swing_kd", self.swing_kd, self.swing_kd >= 0.0, ">= 0"),
            ("stand_kp", self.stand_kp, self.stand_kp >= 0.0, ">= 0"),
            ("stand_kd", self.stand_kd, self.stand_kd >= 0.0, ">= 0"),
            (
                "stand_time_s",
                self.stand_time_s,
                self.stand_time_s > 0.0,
                "> 0 s",
            ),
            (
                "balance_time_s",
                self.balance_time_s,
                self.balance_time_s >= 0.0,
                ">= 0 s",
            ),
            (
                "speed_ramp_s",
                self.speed_ramp_s,
                self.speed_ramp_s >= 0.0,
                ">= 0 s",
            ),
            (
                "force_weight",
                self.force_weight,
                self.force_weight > 0.0,
                "> 0",
            ),
            (
                "swing_cartesian_kp",
                self.swing_cartesian_kp,
                self.swing_cartesian_kp >= 0.0,
                ">= 0 N/m",
            ),
            (
                "swing_cartesian_kd",
                self.swing_cartesian_kd,
                self.swing_cartesian_kd >= 0.0,
                ">= 0 N s/m",
            ),
            (
                "torque_limit_fraction",
                self.torque_limit_fraction,
                self.torque_limit_fraction > 0.0 && self.torque_limit_fraction <= 1.0,
                "0 < fraction <= 1",
            ),
            (
                "terrain_tracking_s",
                self.terrain_tracking_s,
                self.terrain_tracking_s >= 0.0,
                ">= 0 s (0: keep the stand-up's plane)",
            ),
        ];
        for (field, value, ok, allowed) in checks {
            if !(value.is_finite() && ok) {
                return Err(WalkParamsError {
                    field,
                    value: value.to_string(),
                    allowed,
                });
            }
        }
        if self
            .state_weights
            .iter()
            .any(|w| !w.is_finite() || *w < 0.0)
        {
            return Err(WalkParamsError {
                field: "state_weights",
                value: format!("{:?}", self.state_weights),
                allowed: "finite weights >= 0",
            });
        }
        Ok(())
    }

    /// The MPC's horizon, step and weights.
    pub fn mpc_settings(&self) -> crate::mpc::MpcSettings {
        crate::mpc::MpcSettings {
            horizon: self.horizon,
            dt: self.mpc_dt_s,
            state_weights: self.state_weights,
            force_weight: self.force_weight,
        }
    }

    /// Trunk height above the ramp for a slope, m.
    pub fn height(&self, slope_rad: f64) -> f64 {
        let fraction = slope_rad / 35f64.to_radians();
        self.height_flat_m + (self.height_35deg_m - self.height_flat_m) * fraction
    }

    /// Downhill shift of the footholds relative to the hips for a slope, m: the point where
    /// the gravity line through a trunk at `height` meets the ramp, so that each diagonal
    /// support line of the trot passes under it.
    pub fn foothold_shift(&self, slope_rad: f64) -> f64 {
        self.height(slope_rad) * slope_rad.tan()
    }
}

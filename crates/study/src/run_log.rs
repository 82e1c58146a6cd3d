//! The run log: the measured window of a run as the signal table the CoT stage reads, with
//! the belly contact and trunk tilt the run's checks use.
//!
//! Two rules live here and nowhere else:
//! - **the row**: how a sample of the robot's state becomes a signal row (forces and gravity
//!   turned into the trunk frame, foot velocities rebuilt as J(q) qdot, the displacement
//!   expressed in the ramp frame), in [`SignalRowBuilder`];
//! - **the window**: the measured window opens at the sample just before the first sample
//!   taken after a measured controller tick, so that its first row is the state the first
//!   measured step started from, in [`WindowRecorder`].
//!
//! Rigid runs, bag export and granular replays all build their tables through them.

use glissade_cot::signals::{SignalRow, Signals};
use glissade_model::{Leg, NUM_JOINTS, Ramp, RobotModel};
use nalgebra::{UnitQuaternion, Vector3};

/// The robot's state at one instant, in the run's world frame (for a granular replay, the
/// bed frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotSample {
    /// Time, s.
    pub time: f64,
    /// Joint angles, rad.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qdot: [f64; NUM_JOINTS],
    /// Torque the motors delivered, N m; `None` where there are no motors (a granular
    /// replay prescribes the joints).
    pub tau: Option<[f64; NUM_JOINTS]>,
    /// Torques of the joints' Coulomb friction and viscous damping, N m; `None` where not
    /// measured.
    pub joint_losses: Option<([f64; NUM_JOINTS], [f64; NUM_JOINTS])>,
    /// Trunk origin, m.
    pub base_position: Vector3<f64>,
    /// Trunk orientation (trunk to world).
    pub base_orientation: UnitQuaternion<f64>,
    /// Ground force on each foot, world frame, N.
    pub foot_force: [Vector3<f64>; 4],
    /// Whether the belly shell (or trunk) touches the ground.
    pub belly_contact: bool,
}

/// Turns samples into signal rows.
#[derive(Clone, Debug)]
pub struct SignalRowBuilder<'m> {
    model: &'m RobotModel,
    gravity: Vector3<f64>,
    ramp: Ramp,
}

impl<'m> SignalRowBuilder<'m> {
    /// Rows of `model`'s samples under `gravity` (world frame) on `ramp`.
    pub fn new(model: &'m RobotModel, gravity: Vector3<f64>, ramp: Ramp) -> Self {
        Self {
            model,
            gravity,
            ramp,
        }
    }

    /// The row of `sample`, its trunk displaced from `origin` (world frame).
    pub fn row(&self, sample: &RobotSample, origin: &Vector3<f64>) -> SignalRow {
        let to_base = sample.base_orientation.inverse();
        let mut row = SignalRow {
            time: sample.time,
            q: sample.q,
            qdot: sample.qdot,
            tau: sample.tau,
            tau_friction: sample.joint_losses.map(|l| l.0),
            tau_damping: sample.joint_losses.map(|l| l.1),
            gravity_base: to_base * self.gravity,
            base_displacement: self.ramp.to_ramp(&(sample.base_position - origin)),
            ..SignalRow::default()
        };
        for leg in Leg::ALL {
            let k = 3 * leg.index();
            let q = [sample.q[k], sample.q[k + 1], sample.q[k + 2]];
            let qdot = Vector3::new(sample.qdot[k], sample.qdot[k + 1], sample.qdot[k + 2]);
            row.foot_force[leg.index()] = to_base * sample.foot_force[leg.index()];
            row.foot_velocity[leg.index()] = self.model.leg(leg).foot_jacobian(&q) * qdot;
        }
        row
    }

    /// Angle between the trunk's up axis and the ramp normal, degrees.
    pub fn tilt_deg(&self, orientation: &UnitQuaternion<f64>) -> f64 {
        let up = orientation * Vector3::z();
        up.dot(&self.ramp.normal())
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees()
    }
}

/// The measured window, one row per logged step.
#[derive(Clone, Debug, Default)]
pub struct RunLog {
    /// Joint, foot and trunk signals, with the robot mass and gravity.
    pub signals: Signals,
    /// Whether the belly shell (or trunk) touched the ramp at each row.
    pub belly_contact: Vec<bool>,
    /// Angle between the trunk's up axis and the ramp normal at each row, degrees.
    pub tilt_deg: Vec<f64>,
}

/// Builds a [`RunLog`] from the samples of a run in time order, applying the window rule.
#[derive(Clone, Debug)]
pub struct WindowRecorder<'m> {
    builder: SignalRowBuilder<'m>,
    previous: Option<RobotSample>,
    origin: Option<Vector3<f64>>,
    log: RunLog,
}

impl<'m> WindowRecorder<'m> {
    /// An empty window of `model`'s run under `gravity` (world frame, m/s^2) on `ramp`.
    pub fn new(model: &'m RobotModel, gravity: Vector3<f64>, ramp: Ramp) -> Self {
        let mut log = RunLog::default();
        log.signals.mass = model.total_mass();
        log.signals.gravity = gravity.norm();
        Self {
            builder: SignalRowBuilder::new(model, gravity, ramp),
            previous: None,
            origin: None,
            log,
        }
    }

    /// The row builder.
    pub fn builder(&self) -> &SignalRowBuilder<'m> {
        &self.builder
    }

    /// Adds the next sample; `measured` tells whether the controller tick that led to it was
    /// inside the controller's measured phase (for the first sample of a run, false).
    pub fn push(&mut self, sample: RobotSample, measured: bool) {
        if self.origin.is_none() {
            if !measured {
                self.previous = Some(sample);
                return;
            }
            // The first measured sample of a run that had none before opens its own window.
            let previous = self.previous.take();
            let start = previous.unwrap_or(sample);
            self.origin = Some(start.base_position);
            if previous.is_some() {
                self.record(&start);
            }
        }
        self.record(&sample);
    }

    fn record(&mut self, sample: &RobotSample) {
        let origin = self.origin.unwrap_or(sample.base_position);
        let row = self.builder.row(sample, &origin);
        self.log.signals.rows.push(row);
        self.log.belly_contact.push(sample.belly_contact);
        self.log
            .tilt_deg
            .push(self.builder.tilt_deg(&sample.base_orientation));
    }

    /// Whether the window has opened.
    pub fn is_open(&self) -> bool {
        self.origin.is_some()
    }

    /// Displacement of the latest row from the window's start, ramp frame (x downhill), m.
    pub fn displacement(&self) -> Option<Vector3<f64>> {
        self.log.signals.rows.last().map(|r| r.base_displacement)
    }

    /// Time at which the window opened, s.
    pub fn start_time(&self) -> Option<f64> {
        self.log.signals.rows.first().map(|r| r.time)
    }

    /// The window recorded so far.
    pub fn finish(self) -> RunLog {
        self.log
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(time: f64, x: f64) -> RobotSample {
        RobotSample {
            time,
            q: [0.0; NUM_JOINTS],
            qdot: [0.0; NUM_JOINTS],
            tau: Some([0.0; NUM_JOINTS]),
            joint_losses: None,
            base_position: Vector3::new(x, 0.0, 0.0),
            base_orientation: UnitQuaternion::identity(),
            foot_force: [Vector3::zeros(); 4],
            belly_contact: true,
        }
    }

    #[test]
    fn window_opens_at_the_sample_before_the_first_measured_one() {
        let model = RobotModel::aliengo().expect("model");
        let mut recorder =
            WindowRecorder::new(&model, Vector3::new(0.0, 0.0, -1.625), Ramp::new(0.0, 6.0));
        recorder.push(sample(0.0, 0.0), false);
        recorder.push(sample(0.001, 0.1), false);
        assert!(!recorder.is_open());
        recorder.push(sample(0.002, 0.3), true);
        recorder.push(sample(0.003, 0.6), true);
        let log = recorder.finish();
        let times: Vec<f64> = log.signals.rows.iter().map(|r| r.time).collect();
        assert_eq!(times, vec![0.001, 0.002, 0.003]);
        // Displacements are measured from the window's first row.
        let along: Vec<f64> = log
            .signals
            .rows
            .iter()
            .map(|r| r.base_displacement.x)
            .collect();
        assert!((along[0]).abs() < 1e-12 && (along[2] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn gravity_and_forces_are_turned_into_the_trunk_frame() {
        let model = RobotModel::aliengo().expect("model");
        let builder =
            SignalRowBuilder::new(&model, Vector3::new(0.0, 0.0, -1.625), Ramp::new(0.0, 6.0));
        let mut s = sample(0.0, 0.0);
        // Trunk yawed 90 degrees: world x is trunk -y.
        s.base_orientation =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5 * std::f64::consts::PI);
        s.foot_force[0] = Vector3::new(1.0, 0.0, 0.0);
        let row = builder.row(&s, &Vector3::zeros());
        assert!((row.foot_force[0] - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((row.gravity_base - Vector3::new(0.0, 0.0, -1.625)).norm() < 1e-12);
    }
}

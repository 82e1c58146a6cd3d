//! Reads a bag written by [`super::BagWriter`] back into per-step records.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::BagError;
use super::messages::*;
use super::writer::{BELLY_TOPIC, FOOT_TOPICS};
use glissade_model::leg::NUM_JOINTS;

/// Everything logged at one step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BagStep {
    /// Time, s.
    pub time: f64,
    /// Joint angles, rad.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qdot: [f64; NUM_JOINTS],
    /// Applied torques, N m.
    pub tau: [f64; NUM_JOINTS],
    /// IMU message.
    pub imu: ImuMsg,
    /// Trunk position, world, m.
    pub position: Vector3<f64>,
    /// Trunk orientation, world.
    pub orientation: UnitQuaternion<f64>,
    /// Trunk linear velocity, trunk frame, m/s.
    pub linear_velocity_trunk: Vector3<f64>,
    /// Trunk angular velocity, trunk frame, rad/s.
    pub angular_velocity_trunk: Vector3<f64>,
    /// Ground force on each foot, world, N.
    pub foot_force: [Vector3<f64>; 4],
    /// Ground force on the belly, world, N.
    pub belly_force: Vector3<f64>,
    /// Controller state.
    pub controller: ControllerStateMsg,
}

/// A whole bag.
#[derive(Clone, Debug, Default)]
pub struct Bag {
    /// The `glissade` metadata record.
    pub metadata: BTreeMap<String, String>,
    /// Steps in time order.
    pub steps: Vec<BagStep>,
}

fn vec3(v: &Vector3Msg) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Reads and decodes `path`. A file without a valid footer and summary (a run killed while
/// writing, a truncated copy) is rejected: it is never returned as a shorter table.
///
/// Long on purpose: one pass over the messages, decoding each channel into the step it belongs to.
pub fn read_bag(path: &Path) -> Result<Bag, BagError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| BagError::Read {
        path: name.clone(),
        message: e.to_string(),
    })?;
    let bad = |message: String| BagError::Read {
        path: name.clone(),
        message,
    };
    let summary = mcap::Summary::read(&bytes)
        .map_err(|e| {
            bad(format!(
                "truncated or corrupt MCAP (the writer did not finish): {e}"
            ))
        })?
        .ok_or_else(|| {
            bad("truncated or corrupt MCAP: no summary section (the writer did not finish)".into())
        })?;
    let mut metadata = BTreeMap::new();
    for index in &summary.metadata_indexes {
        let record = mcap::read::metadata(&bytes, index)
            .map_err(|e| bad(format!("metadata record: {e}")))?;
        if record.name == "glissade" {
            metadata = record.metadata;
        }
    }
    let mut steps: BTreeMap<u64, BagStep> = BTreeMap::new();
    let stream = mcap::MessageStream::new(&bytes).map_err(|e| bad(e.to_string()))?;
    for message in stream {
        let message = message.map_err(|e| bad(format!("corrupt message data: {e}")))?;
        let step = steps.entry(message.log_time).or_default();
        step.time = message.log_time as f64 * 1e-9;
        let topic = message.channel.topic.as_str();
        let decode_err = |e: cdr::Error| bad(format!("topic {topic}: CDR decoding failed: {e}"));
        match topic {
            "/joint_states" => {
                let m: JointStateMsg = cdr::deserialize(&message.data).map_err(decode_err)?;
                if m.position.len() != NUM_JOINTS
                    || m.velocity.len() != NUM_JOINTS
                    || m.effort.len() != NUM_JOINTS
                {
                    return Err(bad(format!(
                        "/joint_states carries {} joints, expected {NUM_JOINTS}",
                        m.position.len()
                    )));
                }
                step.q.copy_from_slice(&m.position);
                step.qdot.copy_from_slice(&m.velocity);
                step.tau.copy_from_slice(&m.effort);
            }
            "/imu" => step.imu = cdr::deserialize(&message.data).map_err(decode_err)?,
            "/odom" => {
                let m: OdometryMsg = cdr::deserialize(&message.data).map_err(decode_err)?;
                let o = m.pose.pose.orientation;
                step.position = vec3(&m.pose.pose.position);
                step.orientation =
                    UnitQuaternion::from_quaternion(Quaternion::new(o.w, o.x, o.y, o.z));
                step.linear_velocity_trunk = vec3(&m.twist.twist.linear);
                step.angular_velocity_trunk = vec3(&m.twist.twist.angular);
            }
            "/controller" => {
                step.controller = cdr::deserialize(&message.data).map_err(decode_err)?
            }
            t if t == BELLY_TOPIC => {
                let m: WrenchStampedMsg = cdr::deserialize(&message.data).map_err(decode_err)?;
                step.belly_force = vec3(&m.wrench.force);
            }
            t => {
                if let Some(i) = FOOT_TOPICS.iter().position(|f| *f == t) {
                    let m: WrenchStampedMsg =
                        cdr::deserialize(&message.data).map_err(decode_err)?;
                    step.foot_force[i] = vec3(&m.wrench.force);
                }
            }
        }
    }
    Ok(Bag {
        metadata,
        steps: steps.into_values().collect(),
    })
}

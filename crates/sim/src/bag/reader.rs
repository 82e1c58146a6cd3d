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

/// Walks the records of an MCAP file and checks every chunk before mcap reads it: its
/// declared uncompressed size is plausible (at most 1000 times its compressed records plus
/// 1 MiB, and at most 1 GiB), it decompresses to that size, and every record inside it fits
/// in what remains. mcap 0.26 reserves what a chunk or an inner record declares, unchecked:
/// a corrupt length would make it allocate without bound (found by `tests/fuzz_readers.rs`).
fn check_chunks(bytes: &[u8]) -> Result<(), String> {
    const CHUNK: u8 = 0x06;
    const FOOTER: u8 = 0x02;
    let mut at = 8; // after the magic
    while let (Some(&op), Some(length)) = (bytes.get(at), u64_at(bytes, at + 1)) {
        if op == FOOTER {
            break;
        }
        let start = at + 9;
        let end = usize::try_from(length)
            .ok()
            .and_then(|l| start.checked_add(l))
            .filter(|&end| end <= bytes.len());
        if op == CHUNK {
            // A chunk that claims to run past the end is still read by mcap as far as it
            // goes: check what there is of it.
            check_chunk(bytes.get(start..end.unwrap_or(bytes.len())).unwrap_or(&[]))?;
        }
        let Some(end) = end else {
            break; // a truncated record: mcap reports it
        };
        at = end;
    }
    Ok(())
}

fn u64_at(bytes: &[u8], at: usize) -> Option<u64> {
    bytes
        .get(at..at.checked_add(8)?)
        .and_then(|b| b.try_into().ok())
        .map(u64::from_le_bytes)
}

/// Checks one chunk record's body (see [`check_chunks`]).
fn check_chunk(body: &[u8]) -> Result<(), String> {
    let corrupt = |what: &str| format!("corrupt MCAP chunk: {what}");
    // start time, end time, uncompressed size, crc, compression, records.
    let declared = u64_at(body, 16).ok_or_else(|| corrupt("truncated header"))?;
    let name_len = body
        .get(28..32)
        .and_then(|b| b.try_into().ok())
        .map(u32::from_le_bytes)
        .ok_or_else(|| corrupt("truncated header"))? as usize;
    let name_end = 32usize
        .checked_add(name_len)
        .ok_or_else(|| corrupt("compression name"))?;
    let compression = body
        .get(32..name_end)
        .ok_or_else(|| corrupt("compression name"))?;
    let records_len = u64_at(body, name_end).ok_or_else(|| corrupt("records length"))?;
    let records = usize::try_from(records_len)
        .ok()
        .and_then(|l| body.get(name_end + 8..(name_end + 8).checked_add(l)?))
        .ok_or_else(|| corrupt("records longer than the chunk"))?;
    let bound = (1000u64.saturating_mul(records_len))
        .saturating_add(1 << 20)
        .min(1 << 30);
    if declared > bound {
        return Err(corrupt(&format!(
            "{records_len} compressed bytes declare {declared} bytes uncompressed"
        )));
    }
    let plain = match compression {
        b"" => records.to_vec(),
        b"zstd" => zstd::bulk::decompress(records, declared as usize)
            .map_err(|e| corrupt(&format!("zstd: {e}")))?,
        // mcap refuses compressions it was not built with.
        _ => return Ok(()),
    };
    if plain.len() as u64 != declared {
        return Err(corrupt("uncompressed size differs from the declared one"));
    }
    let mut at = 0usize;
    while at < plain.len() {
        let length = u64_at(&plain, at + 1).ok_or_else(|| corrupt("truncated record"))?;
        let end = usize::try_from(length)
            .ok()
            .and_then(|l| (at + 9).checked_add(l))
            .filter(|&end| end <= plain.len())
            .ok_or_else(|| corrupt("a record longer than its chunk"))?;
        at = end;
    }
    Ok(())
}

fn vec3(v: &Vector3Msg) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Reads and decodes `path`. A file without a valid footer and summary (a run killed while
/// writing, a truncated copy) is rejected: it is never returned as a shorter table.
pub fn read_bag(path: &Path) -> Result<Bag, BagError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| BagError::Read {
        path: name.clone(),
        message: e.to_string(),
    })?;
    decode_bag(&bytes, &name)
}

/// Decodes the bytes of a bag (read from `name`, named in errors), with the checks of
/// [`read_bag`].
///
/// Long on purpose: one pass over the messages, decoding each channel into the step it belongs to.
pub fn decode_bag(bytes: &[u8], name: &str) -> Result<Bag, BagError> {
    let name = name.to_string();
    let bad = |message: String| BagError::Read {
        path: name.clone(),
        message,
    };
    let summary = mcap::Summary::read(bytes)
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
        let record =
            mcap::read::metadata(bytes, index).map_err(|e| bad(format!("metadata record: {e}")))?;
        if record.name == "glissade" {
            metadata = record.metadata;
        }
    }
    let mut steps: BTreeMap<u64, BagStep> = BTreeMap::new();
    // A corrupt chunk must be refused here, before mcap reserves what it declares.
    check_chunks(bytes).map_err(&bad)?;
    let stream = mcap::MessageStream::new(bytes).map_err(|e| bad(e.to_string()))?;
    // Should mcap still panic on some corruption the checks above do not see, the panic is
    // reported as the corruption it is.
    let messages = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        stream.collect::<Result<Vec<_>, _>>()
    }))
    .map_err(|_| bad("corrupt MCAP: a chunk's records are inconsistent".into()))?
    .map_err(|e| bad(format!("corrupt message data: {e}")))?;
    for message in messages {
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

//! Writes a run as a ROS 2 bag in MCAP (rosbag2 `ros2` profile, CDR messages, full
//! `ros2msg` schemas, summary with statistics), to a temporary file renamed into place by
//! [`BagWriter::finish`]: a run killed mid-way leaves only `<name>.tmp`, which the reader
//! rejects as truncated, and a writer dropped without finishing (a failed run, a full disk)
//! removes its temporary file.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};

use super::BagError;
use super::messages::*;
use glissade_model::leg::{Leg, joint_names};
use glissade_model::observation::Observation;

/// Topic of each foot's wrench, in leg order.
pub const FOOT_TOPICS: [&str; 4] = [
    "/wrench/LF_foot",
    "/wrench/RF_foot",
    "/wrench/LH_foot",
    "/wrench/RH_foot",
];
/// Topic of the belly wrench.
pub const BELLY_TOPIC: &str = "/wrench/belly";

struct Channels {
    joints: u16,
    imu: u16,
    odom: u16,
    feet: [u16; 4],
    belly: u16,
    controller: u16,
}

/// An open bag.
pub struct BagWriter {
    writer: mcap::Writer<BufWriter<File>>,
    channels: Channels,
    tmp: PathBuf,
    path: PathBuf,
    every: usize,
    steps: usize,
    sequence: u32,
    names: Vec<String>,
    /// Dropped last: removes the temporary file unless the bag was finished.
    unfinished: Unfinished,
}

fn v3(v: &nalgebra::Vector3<f64>) -> Vector3Msg {
    Vector3Msg {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quat(q: &nalgebra::UnitQuaternion<f64>) -> QuaternionMsg {
    QuaternionMsg {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

impl BagWriter {
    /// Opens `path` (written as `path.tmp` until [`Self::finish`]); `metadata` goes into a
    /// `glissade` metadata record; one step in `every` is logged.
    ///
    /// Long on purpose: the file, its profile and one channel per topic, set up in the order a reader sees them.
    pub fn create(
        path: &Path,
        metadata: &BTreeMap<String, String>,
        every: usize,
    ) -> Result<Self, BagError> {
        let err = |e: &dyn std::error::Error| BagError::Write {
            path: path.display().to_string(),
            message: with_causes(e),
        };
        let tmp = PathBuf::from(format!("{}.tmp", path.display()));
        let file = File::create(&tmp).map_err(|e| err(&e))?;
        let mut writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("glissade ", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            // The physics loop must not compete with a compressor thread on two cores.
            .compression_threads(0)
            .create(BufWriter::new(file))
            .map_err(|e| err(&e))?;
        let mut channel = |topic: &str, type_name: &str| -> Result<u16, BagError> {
            let definition = schema(type_name).unwrap_or_default();
            let schema_id = writer
                .add_schema(type_name, "ros2msg", definition.as_bytes())
                .map_err(|e| err(&e))?;
            let mut meta = BTreeMap::new();
            meta.insert("offered_qos_profiles".to_string(), String::new());
            meta.insert("topic_type_hash".to_string(), String::new());
            writer
                .add_channel(schema_id, topic, "cdr", &meta)
                .map_err(|e| err(&e))
        };
        let joints = channel("/joint_states", "sensor_msgs/msg/JointState")?;
        let imu = channel("/imu", "sensor_msgs/msg/Imu")?;
        let odom = channel("/odom", "nav_msgs/msg/Odometry")?;
        let mut feet = [0u16; 4];
        for (i, topic) in FOOT_TOPICS.iter().enumerate() {
            feet[i] = channel(topic, "geometry_msgs/msg/WrenchStamped")?;
        }
        let belly = channel(BELLY_TOPIC, "geometry_msgs/msg/WrenchStamped")?;
        let controller = channel("/controller", "glissade_msgs/msg/ControllerState")?;
        writer
            .write_metadata(&Metadata {
                name: "glissade".into(),
                metadata: metadata.clone(),
            })
            .map_err(|e| err(&e))?;
        Ok(Self {
            writer,
            channels: Channels {
                joints,
                imu,
                odom,
                feet,
                belly,
                controller,
            },
            unfinished: Unfinished {
                tmp: tmp.clone(),
                keep: false,
            },
            tmp,
            path: path.to_path_buf(),
            every: every.max(1),
            steps: 0,
            sequence: 0,
            names: joint_names(),
        })
    }

    fn write<T: serde::Serialize>(
        &mut self,
        channel: u16,
        time: f64,
        message: &T,
    ) -> Result<(), BagError> {
        let data = cdr::serialize::<_, _, cdr::CdrLe>(message, cdr::Infinite).map_err(|e| {
            BagError::Write {
                path: self.path.display().to_string(),
                message: e.to_string(),
            }
        })?;
        let ns = (time * 1e9).round() as u64;
        self.sequence += 1;
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| BagError::Write {
                path: self.path.display().to_string(),
                message: with_causes(&e),
            })
    }

    /// Logs one step (if it falls on the logging rate): every topic at the observation's time.
    ///
    /// Long on purpose: one message per channel for the step, written in channel order.
    pub fn record(
        &mut self,
        obs: &Observation,
        controller: &ControllerStateMsg,
    ) -> Result<(), BagError> {
        let due = self.steps.is_multiple_of(self.every);
        self.steps += 1;
        if !due {
            return Ok(());
        }
        let stamp = Time::from_seconds(obs.time);
        let header = |frame: &str| Header {
            stamp,
            frame_id: frame.to_string(),
        };
        let joints = JointStateMsg {
            header: header(""),
            name: self.names.clone(),
            position: obs.joints.q.to_vec(),
            velocity: obs.joints.qdot.to_vec(),
            effort: obs.joints.tau.to_vec(),
        };
        self.write(self.channels.joints, obs.time, &joints)?;
        let imu = ImuMsg {
            header: header("trunk"),
            orientation: quat(&obs.imu.orientation),
            orientation_covariance: [0.0; 9],
            angular_velocity: v3(&obs.imu.angular_velocity),
            angular_velocity_covariance: [0.0; 9],
            linear_acceleration: v3(&obs.imu.linear_acceleration),
            linear_acceleration_covariance: [0.0; 9],
        };
        self.write(self.channels.imu, obs.time, &imu)?;
        // ROS convention: pose in the header frame (world), twist in the child frame (trunk).
        let to_trunk = obs.base.orientation.inverse();
        let odom = OdometryMsg {
            header: header("world"),
            child_frame_id: "trunk".into(),
            pose: PoseWithCovarianceMsg {
                pose: PoseMsg {
                    position: v3(&obs.base.position),
                    orientation: quat(&obs.base.orientation),
                },
                covariance: [0.0; 36],
            },
            twist: TwistWithCovarianceMsg {
                twist: TwistMsg {
                    linear: v3(&(to_trunk * obs.base.linear_velocity)),
                    angular: v3(&(to_trunk * obs.base.angular_velocity)),
                },
                covariance: [0.0; 36],
            },
        };
        self.write(self.channels.odom, obs.time, &odom)?;
        for leg in Leg::ALL {
            let wrench = WrenchStampedMsg {
                header: header("world"),
                wrench: WrenchMsg {
                    force: v3(&obs.feet[leg.index()].force),
                    torque: Vector3Msg::default(),
                },
            };
            self.write(self.channels.feet[leg.index()], obs.time, &wrench)?;
        }
        let belly = WrenchStampedMsg {
            header: header("world"),
            wrench: WrenchMsg {
                force: v3(&obs.belly.force),
                torque: Vector3Msg::default(),
            },
        };
        self.write(self.channels.belly, obs.time, &belly)?;
        let mut state = controller.clone();
        state.header = header("");
        self.write(self.channels.controller, obs.time, &state)
    }

    /// Writes the summary (statistics, indexes) and moves the file into place.
    pub fn finish(mut self) -> Result<(), BagError> {
        let err = |e: &dyn std::error::Error, path: &Path| BagError::Write {
            path: path.display().to_string(),
            message: with_causes(e),
        };
        self.writer.finish().map_err(|e| err(&e, &self.path))?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| err(&e, &self.path))?;
        self.unfinished.keep = true;
        Ok(())
    }
}

/// `e` and its causes (the MCAP writer's "I/O error" wraps the operating system's reason,
/// such as a full disk), joined by ": ".
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut message = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        message.push_str(&format!(": {c}"));
        cause = c.source();
    }
    message
}

/// Removes the temporary file of a bag that was not finished, when dropped.
struct Unfinished {
    tmp: PathBuf,
    keep: bool,
}

impl Drop for Unfinished {
    fn drop(&mut self) {
        if !self.keep {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

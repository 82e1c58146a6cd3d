//! ROS 2 message types written to the bag, as serde structs in `.msg` field order (CDR
//! little endian), and their full `ros2msg` definitions (root text, then each dependency
//! after a line of 80 `=` and `MSG: pkg/Type`, as rosbag2 writes them).

use serde::{Deserialize, Serialize};
use serde_big_array::BigArray;

/// builtin_interfaces/Time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

impl Time {
    /// Simulation time in seconds as a ROS time stamp.
    pub fn from_seconds(t: f64) -> Self {
        let ns = (t * 1e9).round().max(0.0) as u64;
        Self {
            sec: (ns / 1_000_000_000) as i32,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }
    /// Seconds.
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// std_msgs/Header.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Frame.
    pub frame_id: String,
}

/// geometry_msgs/Vector3 (also used for Point, with the same layout).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3Msg {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// geometry_msgs/Quaternion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct QuaternionMsg {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

/// sensor_msgs/msg/JointState.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointStateMsg {
    /// Header.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Angles, rad.
    pub position: Vec<f64>,
    /// Velocities, rad/s.
    pub velocity: Vec<f64>,
    /// Applied torques, N m.
    pub effort: Vec<f64>,
}

/// sensor_msgs/msg/Imu.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ImuMsg {
    /// Header.
    pub header: Header,
    /// Orientation.
    pub orientation: QuaternionMsg,
    /// Covariance (row major); -1 in the first entry would mean "no estimate".
    pub orientation_covariance: [f64; 9],
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3Msg,
    /// Covariance.
    pub angular_velocity_covariance: [f64; 9],
    /// Specific force, m/s^2.
    pub linear_acceleration: Vector3Msg,
    /// Covariance.
    pub linear_acceleration_covariance: [f64; 9],
}

/// geometry_msgs/Pose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseMsg {
    /// Position (geometry_msgs/Point).
    pub position: Vector3Msg,
    /// Orientation.
    pub orientation: QuaternionMsg,
}

/// geometry_msgs/PoseWithCovariance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovarianceMsg {
    /// Pose.
    pub pose: PoseMsg,
    /// Covariance.
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}

/// geometry_msgs/Twist.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistMsg {
    /// Linear velocity.
    pub linear: Vector3Msg,
    /// Angular velocity.
    pub angular: Vector3Msg,
}

/// geometry_msgs/TwistWithCovariance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovarianceMsg {
    /// Twist.
    pub twist: TwistMsg,
    /// Covariance.
    #[serde(with = "BigArray")]
    pub covariance: [f64; 36],
}

/// nav_msgs/msg/Odometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OdometryMsg {
    /// Header.
    pub header: Header,
    /// Child frame.
    pub child_frame_id: String,
    /// Pose in the header frame.
    pub pose: PoseWithCovarianceMsg,
    /// Twist (here in the header frame, world).
    pub twist: TwistWithCovarianceMsg,
}

/// geometry_msgs/msg/WrenchStamped.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WrenchStampedMsg {
    /// Header.
    pub header: Header,
    /// Force (N) and torque (N m).
    pub wrench: WrenchMsg,
}

/// geometry_msgs/Wrench.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WrenchMsg {
    /// Force, N.
    pub force: Vector3Msg,
    /// Torque, N m.
    pub torque: Vector3Msg,
}

/// glissade_msgs/msg/ControllerState: what the active controller did this step.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerStateMsg {
    /// Header.
    pub header: Header,
    /// `walk` or `slide`.
    pub mode: String,
    /// True inside the measured window.
    pub measuring: bool,
    /// Gait phase of each leg (LF, RF, LH, RH) in [0, 1); -1 when the mode has none.
    pub gait_phase: Vec<f64>,
    /// Solver time of the latest MPC solve, ms (0 without MPC).
    pub mpc_solve_time_ms: f64,
    /// `solved`, `inaccurate`, `failed` or `none`.
    pub mpc_status: String,
    /// Solves so far.
    pub mpc_solves: u32,
    /// Failed solves so far.
    pub mpc_failures: u32,
}

const SEP: &str =
    "\n================================================================================\n";
const HEADER: &str = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const TIME: &str = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const VECTOR3: &str = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str =
    "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const POINT: &str = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
const POSE: &str = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n";

fn definition(root: &str, deps: &[&str]) -> String {
    let mut text = root.to_string();
    for d in deps {
        text.push_str(SEP);
        text.push_str(d);
    }
    text
}

/// (schema name, full ros2msg definition) of every message type the bag uses.
pub fn schema(type_name: &str) -> Option<String> {
    Some(match type_name {
        "sensor_msgs/msg/JointState" => definition(
            "std_msgs/Header header\n\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
            &[HEADER, TIME],
        ),
        "sensor_msgs/msg/Imu" => definition(
            "std_msgs/Header header\n\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
            &[HEADER, TIME, QUATERNION, VECTOR3],
        ),
        "nav_msgs/msg/Odometry" => definition(
            "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
            &[
                HEADER,
                TIME,
                "MSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n",
                POSE,
                POINT,
                QUATERNION,
                "MSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n",
                "MSG: geometry_msgs/Twist\nVector3  linear\nVector3  angular\n",
                VECTOR3,
            ],
        ),
        "geometry_msgs/msg/WrenchStamped" => definition(
            "std_msgs/Header header\nWrench wrench\n",
            &[
                HEADER,
                TIME,
                "MSG: geometry_msgs/Wrench\nVector3  force\nVector3  torque\n",
                VECTOR3,
            ],
        ),
        "glissade_msgs/msg/ControllerState" => definition(
            "std_msgs/Header header\nstring mode\nbool measuring\nfloat64[] gait_phase\nfloat64 mpc_solve_time_ms\nstring mpc_status\nuint32 mpc_solves\nuint32 mpc_failures\n",
            &[HEADER, TIME],
        ),
        _ => return None,
    })
}

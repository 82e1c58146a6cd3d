//! glissade's engine-free core: everything about the robot and a run's conditions that
//! does not need a physics engine, shared by the simulator, the DEM, the controllers and
//! the CoT stage.
//!
//! - [`RobotModel`]: the URDF read once and validated (immutable, shared by all runs);
//! - [`kinematics`]: foot position, Jacobian and closed-form inverse kinematics of a leg;
//! - [`leg_dynamics`] and [`composite`]: a leg's joint-space dynamics and the composite
//!   rigid body of the whole robot;
//! - [`Scenario`]: the validated physical conditions of a run, and [`Mode`] its mode;
//! - [`Observation`] and [`JointTorques`]: what a controller reads and what it returns;
//! - [`Ramp`] and [`StartState`]: the ramp's geometry and the pose a run starts from;
//! - [`Course`]: a downhill profile of segments with rounded junctions (the traverse);
//! - [`hull`]: the outward face planes of a convex hull (the belly shell's).
//!
//! This crate never names a physics engine: a controller that depends on it alone cannot
//! reach the simulator.

mod actuator_reading;
pub mod actuators;
pub mod composite;
pub mod course;
pub mod ground;
pub mod hull;
pub mod kinematics;
pub mod leg;
pub mod leg_dynamics;
mod mode;
mod model_error;
pub mod observation;
pub mod ramp;
pub mod robot_model;
pub mod scenario;
pub mod start_state;
mod urdf_reading;

pub use actuators::{ActuatorPreset, JointDynamics, STICKING_SPEED};
pub use course::{Course, CourseError, Profile, Segment, SurfacePoint};
pub use ground::{SoilPreset, TerrainKind};
pub use kinematics::{LegGeometry, Unreachable};
pub use leg::{Leg, LegJoint, NUM_JOINTS, joint_name};
pub use mode::{Mode, RunSetup, WalkPreset};
pub use model_error::ModelError;
pub use observation::{BaseState, Contact, Imu, JointState, JointTorques, Observation};
pub use ramp::Ramp;
pub use robot_model::RobotModel;
pub use scenario::{Scenario, ScenarioConfig, ScenarioError};
pub use start_state::StartState;
/// The URDF parser whose types [`RobotModel::description`] returns.
pub use urdf_rs;

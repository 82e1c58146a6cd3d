//! glissade's simulator: the Aliengo robot model, its leg kinematics and the rapier3d ramp
//! world in which every run happens.
//!
//! - [`RobotModel`]: the URDF read once and validated (immutable, shared by all runs);
//! - [`kinematics`]: engine-free foot position, Jacobian and closed-form inverse kinematics;
//! - [`Scenario`]: the validated physical conditions of a run;
//! - [`World`]: one run's rapier world; `observe` -> controller -> `apply` -> `step`.
//!
//! Nothing in this crate knows about a controller.

pub mod bag;
pub mod composite;
mod contact_forces;
mod convert;
pub mod friction;
pub mod granular;
mod ground;
pub mod kinematics;
pub mod leg;
pub mod leg_dynamics;
mod model_error;
pub mod observation;
pub mod ramp;
pub mod robot_model;
pub mod scenario;
pub mod sliding_box;
pub mod start_state;
pub mod world;

pub use kinematics::{LegGeometry, Unreachable};
pub use leg::{Leg, LegJoint, NUM_JOINTS, joint_name};
pub use model_error::ModelError;
pub use observation::{BaseState, Contact, Imu, JointState, JointTorques, Observation};
pub use ramp::Ramp;
pub use robot_model::RobotModel;
pub use scenario::{Scenario, ScenarioConfig, ScenarioError};
pub use start_state::StartState;
pub use world::{World, WorldError};

//! glissade's deformable regolith: the Soil Contact Model planetary rovers use (SCM, as in
//! Project Chrono: Bekker-Wong pressure-sinkage with an elastic-plastic memory per node, and
//! Janosi-Hanamoto shear), written for the robot's belly shell and feet, and free of any
//! physics engine: the simulator asks it for the force on a body of given shape, pose and
//! velocity, and applies that force itself.
//!
//! - [`soil`]: the soil and soil-body interface parameters, their ranges and named presets
//!   (the Apollo-derived lunar set by default);
//! - [`node`]: the law of one grid node: normal stress from the sinkage along an
//!   elastic-plastic path, tangential stress from a Janosi loading curve with elastic
//!   unloading, so that a node at rest holds a static load and never returns more work than
//!   it took;
//! - [`shape`]: the bodies that press on the ground (spheres, boxes, convex hulls);
//! - [`terrain`]: the height map of nodes, the contact patch of a body (its width b = 2A/L
//!   for the Bekker term) and the force and torque on the body;
//! - [`fit`]: the parameters fitted to soil-test curves (pressure-sinkage, shear).
//!
//! Frame: the terrain frame, z along the undisturbed surface's normal, the undisturbed
//! surface at z = 0 (on a ramp, tilt it with the ramp).

pub mod fit;
pub mod node;
pub mod shape;
pub mod soil;
pub mod terrain;

pub use node::NodeState;
pub use shape::{BodyPose, ContactShape, ConvexHull, Cuboid, Sphere};
pub use soil::{Interface, SoilError, SoilParams, SoilPreset};
pub use terrain::{BodyForce, Terrain, TerrainGrid};

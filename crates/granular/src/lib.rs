//! The granular terrain: a discrete element model (DEM) of a gravel bed on a steel ramp,
//! and the replay of a recorded sliding run on it.
//!
//! - [`material`]: SPEC section 8's gravel and steel, and their softening;
//! - [`contact_law`]: Hertz-Mindlin with restitution damping and type C rolling resistance;
//! - [`neighbours`]: the Verlet pair list with carried-over contact histories;
//! - [`system`]: one bed in motion (active region, walls, explicit step, rayon);
//! - [`bed`]: bed generation, settling and the on-disk cache;
//! - [`bed_tiles`]: a long bed made of copies of a shorter settled tile along the slope;
//! - [`bed_wings`]: a settled bed widened by copies of its interior;
//! - [`tiling`]: the copies' cut, their seams filled and settled (for both);
//! - [`robot_shape`]: the robot's collision geometry seen by the particles;
//! - [`face_grid`]: a convex hull's faces listed per cell of a grid, for its signed distance;
//! - [`floating_base`]: a free base whose joints follow a prescribed trajectory;
//! - [`replay`]: the two coupled, step by step;
//! - [`bevameter`]: the soil tests (plate pressing and shearing) on a flat bed.

pub mod bed;
mod bed_cache;
pub mod bed_tiles;
pub mod bed_wings;
pub mod bevameter;
mod contact_lanes;
pub mod contact_law;
pub mod container;
pub mod face_grid;
pub mod floating_base;
pub mod material;
pub mod neighbours;
pub mod particles;
pub mod replay;
mod robot_contacts;
pub mod robot_shape;
pub mod system;
pub mod tiling;

pub use contact_law::{ContactHistory, ContactLaw};
pub use container::Container;
pub use material::{Material, SurfacePair};
pub use particles::Particles;
pub use system::{GranularSystem, Region};

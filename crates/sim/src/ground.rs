//! The ramp as a rapier collider: one fixed cuboid whose top face is the ramp surface.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use crate::convert::pose;
use crate::ramp::Ramp;

/// Inserts `ramp` and returns its collider. Friction and restitution are set per contact by
/// [`crate::friction::GroundFriction`], which this collider activates.
pub(crate) fn insert_ramp(physics: &mut PhysicsWorld, ramp: &Ramp) -> ColliderHandle {
    let length = ramp.lower_edge_x - ramp.upper_edge_x;
    // One cuboid for the whole ramp: seams between colliders catch sliding bodies.
    let centre_ramp = Vector3::new(
        0.5 * (ramp.upper_edge_x + ramp.lower_edge_x),
        0.0,
        -0.5 * ramp.thickness,
    );
    let collider = ColliderBuilder::cuboid(
        (0.5 * length) as Real,
        (0.5 * ramp.width) as Real,
        (0.5 * ramp.thickness) as Real,
    )
    .position(pose(&ramp.to_world(&centre_ramp), &ramp.rotation()))
    .friction(1.0)
    .restitution(0.0)
    .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
    .build();
    physics.colliders.insert(collider)
}

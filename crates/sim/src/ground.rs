//! The physics of an empty ramp world, shared by the robot's [`crate::World`] and the
//! [`crate::sliding_box::SlidingBox`] reference body: gravity, time step and solver
//! iterations from the scenario, the ramp as one fixed cuboid whose top face is the ramp
//! surface, and the friction hook that gives the torso its static and dynamic coefficients.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use crate::convert::{pose, to_rapier};
use crate::friction::GroundFriction;
use glissade_model::ramp::Ramp;
use glissade_model::scenario::Scenario;

/// A rapier world holding only the ramp of a scenario.
pub(crate) struct RampPhysics {
    /// The rapier world.
    pub physics: PhysicsWorld,
    /// The ramp collider.
    pub ground: ColliderHandle,
    /// The ramp's geometry.
    pub ramp: Ramp,
}

impl RampPhysics {
    /// The ramp, gravity and integration settings of `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        let ramp = Ramp::new(scenario.slope_rad(), scenario.config().ramp_length_m);
        let mut physics = PhysicsWorld::new();
        physics.gravity = to_rapier(&Vector3::new(0.0, 0.0, -scenario.gravity()));
        physics.integration_parameters.dt = scenario.time_step() as Real;
        physics.integration_parameters.num_solver_iterations = scenario.config().substeps;
        let ground = insert_ramp(&mut physics, &ramp);
        Self {
            physics,
            ground,
            ramp,
        }
    }

    /// The friction hook of `scenario` for a body whose torso colliders are `torso`.
    pub fn friction(&self, scenario: &Scenario, torso: Vec<ColliderHandle>) -> GroundFriction {
        GroundFriction {
            ground: self.ground,
            torso,
            mu_s: scenario.mu_s() as Real,
            mu_d: scenario.mu_d() as Real,
            foot: scenario.config().foot_friction as Real,
            slip_threshold: scenario.config().slip_threshold_mps as Real,
        }
    }
}

/// Inserts `ramp` and returns its collider. Friction and restitution are set per contact by
/// [`GroundFriction`], which this collider activates.
fn insert_ramp(physics: &mut PhysicsWorld, ramp: &Ramp) -> ColliderHandle {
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

//! The physics of an empty ramp or course world, shared by the robot's [`crate::World`] and
//! the [`crate::sliding_box::SlidingBox`] reference body: gravity, time step and solver
//! iterations from the scenario; the ground as one fixed collider (a cuboid whose top face is
//! the ramp surface, or one triangle mesh of the whole course); and the friction hook that
//! gives the torso its static and dynamic coefficients.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use crate::convert::{pose, to_rapier};
use crate::friction::GroundFriction;
use glissade_model::course::Course;
use glissade_model::ramp::Ramp;
use glissade_model::scenario::Scenario;

/// Largest distance between the course's arcs and the chords of its mesh, m.
const COURSE_MESH_TOLERANCE_M: f64 = 1e-5;

/// A rapier world holding only the ground of a scenario.
pub(crate) struct RampPhysics {
    /// The rapier world.
    pub physics: PhysicsWorld,
    /// The ground collider.
    pub ground: ColliderHandle,
    /// The ramp's geometry (on a course: not used for the ground).
    pub ramp: Ramp,
}

impl RampPhysics {
    /// The ramp, gravity and integration settings of `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        let ramp = Ramp::new(scenario.slope_rad(), scenario.config().ramp_length_m);
        let mut physics = empty_world(scenario);
        let ground = insert_ramp(&mut physics, &ramp);
        Self {
            physics,
            ground,
            ramp,
        }
    }

    /// `course` as the ground, with the gravity and integration settings of `scenario` (its
    /// slope and ramp length are not used); `ramp` is the course's tangent at `arclength`.
    pub fn on_course(scenario: &Scenario, course: &Course, arclength: f64) -> Self {
        let mut physics = empty_world(scenario);
        let ground = insert_course(&mut physics, course);
        let ramp = Ramp::new(course.at(arclength).slope_rad, course.length());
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

fn empty_world(scenario: &Scenario) -> PhysicsWorld {
    let mut physics = PhysicsWorld::new();
    physics.gravity = to_rapier(&Vector3::new(0.0, 0.0, -scenario.gravity()));
    physics.integration_parameters.dt = scenario.time_step() as Real;
    physics.integration_parameters.num_solver_iterations = scenario.config().substeps;
    // Options of the patched engine (patches/PATCHES.md, items 3 and 4); the stock engine,
    // built only to write the engine test's reference, builds the mass matrix at every
    // substep, link by link.
    #[cfg(feature = "patched-rapier")]
    {
        physics
            .integration_parameters
            .multibody_mass_matrix_every_substep = scenario.config().mass_matrix_every_substep;
        physics
            .integration_parameters
            .multibody_composite_mass_matrix = scenario.config().composite_mass_matrix;
    }
    physics
}

/// Inserts the whole course as one triangle mesh (two triangles per chord of its path,
/// across its width) and returns its collider. One collider with its internal edges fixed:
/// a body sliding over a seam between colliders, or over a mesh edge seen as a corner, snags.
fn insert_course(physics: &mut PhysicsWorld, course: &Course) -> ColliderHandle {
    let half_width = (0.5 * course.width()) as Real;
    let mut vertices = Vec::new();
    for s in course.sample_arclengths(COURSE_MESH_TOLERANCE_M) {
        let p = to_rapier(&course.at(s).position);
        vertices.push(Vector::new(p.x, half_width, p.z));
        vertices.push(Vector::new(p.x, -half_width, p.z));
    }
    let chords = vertices.len() / 2 - 1;
    let mut triangles = Vec::with_capacity(2 * chords);
    for k in 0..chords as u32 {
        let (left, right) = (2 * k, 2 * k + 1);
        let (next_left, next_right) = (2 * k + 2, 2 * k + 3);
        // Counter-clockwise seen from above: the normals point up.
        triangles.push([left, right, next_right]);
        triangles.push([left, next_right, next_left]);
    }
    let shape =
        SharedShape::trimesh_with_flags(vertices, triangles, TriMeshFlags::FIX_INTERNAL_EDGES)
            .expect("a course path gives a valid mesh: distinct vertices, no degenerate triangle");
    let collider = ColliderBuilder::new(shape)
        .friction(1.0)
        .restitution(0.0)
        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
        .build();
    physics.colliders.insert(collider)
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

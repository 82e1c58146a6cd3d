//! A rigid box on the ramp (or a course), with the same ground collider and friction hook as the robot's
//! world: the reference case that checks the static/dynamic friction model against the
//! analytic solution of a block on an incline.

use nalgebra::Vector3;
use rapier3d::prelude::*;

use crate::convert::{pose, to_na, to_rapier};
use crate::friction::GroundFriction;
use crate::ground::RampPhysics;
use glissade_model::course::Course;
use glissade_model::ramp::Ramp;
use glissade_model::scenario::Scenario;

/// A box of given mass and half-extents resting on the ramp surface.
pub struct SlidingBox {
    physics: PhysicsWorld,
    friction: GroundFriction,
    body: RigidBodyHandle,
    ramp: Ramp,
    start: Vector3<f64>,
}

impl SlidingBox {
    /// A box of `mass` and `half_extents` (ramp frame: along, across, normal) placed on the
    /// ramp of `scenario`, moving downhill at `speed` (m/s). The box counts as torso for the
    /// friction model (mu_s / mu_d).
    pub fn new(scenario: &Scenario, mass: f64, half_extents: Vector3<f64>, speed: f64) -> Self {
        Self::build(
            RampPhysics::new(scenario),
            scenario,
            &Vector3::zeros(),
            mass,
            half_extents,
            speed,
        )
    }

    /// The same box on `course`, `arclength` m along its path, aligned with the surface there
    /// (its other conditions from `scenario`).
    pub fn on_course(
        scenario: &Scenario,
        course: &Course,
        arclength: f64,
        mass: f64,
        half_extents: Vector3<f64>,
        speed: f64,
    ) -> Self {
        let origin = course.at(arclength).position;
        Self::build(
            RampPhysics::on_course(scenario, course, arclength),
            scenario,
            &origin,
            mass,
            half_extents,
            speed,
        )
    }

    fn build(
        mut empty: RampPhysics,
        scenario: &Scenario,
        origin: &Vector3<f64>,
        mass: f64,
        half_extents: Vector3<f64>,
        speed: f64,
    ) -> Self {
        let ramp = empty.ramp;
        let physics = &mut empty.physics;
        let start = origin + ramp.to_world(&Vector3::new(0.0, 0.0, half_extents.z));
        let body = physics.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose(&start, &ramp.rotation()))
                .linvel(to_rapier(&(ramp.downhill() * speed)))
                .can_sleep(false)
                .build(),
        );
        let volume = 8.0 * half_extents.x * half_extents.y * half_extents.z;
        let collider = ColliderBuilder::cuboid(
            half_extents.x as Real,
            half_extents.y as Real,
            half_extents.z as Real,
        )
        .density((mass / volume) as Real)
        .build();
        let collider = physics
            .colliders
            .insert_with_parent(collider, body, &mut physics.bodies);
        let friction = empty.friction(scenario, vec![collider]);
        Self {
            physics: empty.physics,
            friction,
            body,
            ramp,
            start,
        }
    }

    /// Advances by one time step.
    pub fn step(&mut self) {
        self.physics.step_with_events(&self.friction, &());
    }

    /// Displacement of the box centre along the downhill direction since the start, m.
    pub fn distance_downhill(&self) -> f64 {
        let p = to_na(self.physics.bodies[self.body].translation());
        (p - self.start).dot(&self.ramp.downhill())
    }

    /// Centre of the box, world frame, m.
    pub fn position(&self) -> Vector3<f64> {
        to_na(self.physics.bodies[self.body].translation())
    }

    /// Velocity of the box centre, world frame, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        to_na(self.physics.bodies[self.body].linvel())
    }

    /// Velocity of the box along the downhill direction, m/s.
    pub fn speed_downhill(&self) -> f64 {
        to_na(self.physics.bodies[self.body].linvel()).dot(&self.ramp.downhill())
    }
}

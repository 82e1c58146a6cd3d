//! One joint on a fixed base in zero gravity, with the robot's actuator model: the reference
//! case that checks armature, damping and Coulomb friction against their closed forms, as
//! [`crate::sliding_box::SlidingBox`] does for the torso friction.

use glissade_model::JointDynamics;
use rapier3d::prelude::*;

use crate::actuators::{apply_joint_torque, set_actuator};

/// A box link turning about a revolute joint through its centre of mass.
pub struct JointRig {
    physics: PhysicsWorld,
    joint: MultibodyJointHandle,
    bodies: (RigidBodyHandle, RigidBodyHandle),
    link_inertia: f64,
    dt: f64,
}

impl JointRig {
    /// A link of `mass` (kg) and half-extents `half` (m; the joint turns about x) on a joint
    /// with `actuator`, stepped at `dt` (s) with `substeps` solver iterations.
    pub fn new(
        mass: f64,
        half: [f64; 3],
        actuator: &JointDynamics,
        dt: f64,
        substeps: usize,
    ) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = dt as Real;
        physics.integration_parameters.num_solver_iterations = substeps;
        let base = physics.bodies.insert(RigidBodyBuilder::fixed());
        let link = physics
            .bodies
            .insert(RigidBodyBuilder::dynamic().can_sleep(false));
        let volume = 8.0 * half[0] * half[1] * half[2];
        let collider = ColliderBuilder::cuboid(half[0] as Real, half[1] as Real, half[2] as Real)
            .density((mass / volume) as Real)
            .build();
        physics
            .colliders
            .insert_with_parent(collider, link, &mut physics.bodies);
        let joint = physics
            .multibody_joints
            .insert(base, link, RevoluteJointBuilder::new(Vector::X), true)
            .expect("a fixed base and one dynamic link form a multibody");
        if let Some((mb, link_id)) = physics.multibody_joints.get_mut(joint) {
            mb.damping_mut().fill(0.0);
            let dof = mb.link(link_id).map_or(0, |l| l.assembly_id());
            set_actuator(mb, dof, actuator);
        }
        // A box about its x axis: m (b^2 + c^2) / 3 with half-extents b, c.
        let link_inertia = mass * (half[1].powi(2) + half[2].powi(2)) / 3.0;
        Self {
            physics,
            joint,
            bodies: (base, link),
            link_inertia,
            dt,
        }
    }

    /// The joint's angle limited to `[limits[0], limits[1]]` (rad), as the robot's joints
    /// are (rapier's multibody joint limits).
    pub fn limited(mut self, limits: [f64; 2]) -> Self {
        if let Some((mb, link_id)) = self.physics.multibody_joints.get_mut(self.joint)
            && let Some(link) = mb.link_mut(link_id)
        {
            link.joint
                .data
                .set_limits(JointAxis::AngX, [limits[0] as Real, limits[1] as Real]);
        }
        self
    }

    /// The link's own moment of inertia about the joint axis, kg m^2.
    pub fn link_inertia(&self) -> f64 {
        self.link_inertia
    }

    /// Time step, s.
    pub fn time_step(&self) -> f64 {
        self.dt
    }

    /// Advances one step with the motor applying `tau` (N m).
    pub fn step(&mut self, tau: f64) {
        let (base, link) = self.bodies;
        for h in [base, link] {
            self.physics.bodies[h].reset_forces(false);
            self.physics.bodies[h].reset_torques(false);
        }
        if let Some((mb, link_id)) = self.physics.multibody_joints.get(self.joint) {
            apply_joint_torque(&mut self.physics.bodies, mb, link_id, self.bodies, tau);
        }
        self.physics.step();
    }

    /// Joint angle, rad.
    pub fn angle(&self) -> f64 {
        self.physics
            .multibody_joints
            .get(self.joint)
            .and_then(|(mb, id)| mb.link(id).map(|l| l.joint().coords()[3] as f64))
            .unwrap_or(0.0)
    }

    /// Joint velocity, rad/s.
    pub fn velocity(&self) -> f64 {
        self.physics
            .multibody_joints
            .get(self.joint)
            .and_then(|(mb, id)| mb.link(id).map(|l| mb.joint_velocity(l)[0] as f64))
            .unwrap_or(0.0)
    }

    /// Sets the joint velocity, rad/s.
    pub fn set_velocity(&mut self, omega: f64) {
        if let Some((mb, link_id)) = self.physics.multibody_joints.get_mut(self.joint) {
            let dof = mb.link(link_id).map_or(0, |l| l.assembly_id());
            mb.generalized_velocity_mut()[dof] = omega as Real;
        }
    }
}

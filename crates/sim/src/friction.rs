//! Ground friction per contact pair, through a rapier physics hook.
//!
//! Rapier has one Coulomb coefficient per contact manifold and no static/dynamic split. The
//! hook below sets it every step, before the solver: the torso (belly shell and trunk) gets
//! mu_s while its contact sticks and mu_d once the fastest relative tangential speed of its
//! contact points exceeds the slip threshold; feet and legs get the foot coefficient. The
//! slip speed is read from the body velocities at the start of the step (one step of lag,
//! 1 ms by default, negligible next to the time scales of a slide).

use rapier3d::geometry::ColliderHandle;
use rapier3d::math::Real;
use rapier3d::pipeline::{ContactModificationContext, PhysicsHooks};

/// Friction coefficients of the ground against the robot's parts.
#[derive(Clone, Debug)]
pub struct GroundFriction {
    /// The ground collider.
    pub ground: ColliderHandle,
    /// Colliders of the torso (belly shell, trunk box).
    pub torso: Vec<ColliderHandle>,
    /// Torso static coefficient.
    pub mu_s: Real,
    /// Torso dynamic coefficient.
    pub mu_d: Real,
    /// Coefficient of every other robot part (feet, legs).
    pub foot: Real,
    /// Tangential slip speed above which the torso contact is sliding, m/s.
    pub slip_threshold: Real,
}

impl PhysicsHooks for GroundFriction {
    fn modify_solver_contacts(&self, ctx: &mut ContactModificationContext) {
        let other = if ctx.collider1 == self.ground {
            ctx.collider2
        } else if ctx.collider2 == self.ground {
            ctx.collider1
        } else {
            return;
        };
        let is_torso = self.torso.contains(&other);
        let bodies = ctx.bodies;
        let rb1 = ctx.rigid_body1.and_then(|h| bodies.get(h));
        let rb2 = ctx.rigid_body2.and_then(|h| bodies.get(h));
        let Some(manifold) = ctx.rigid_mut() else {
            return;
        };
        *manifold.restitution = 0.0;
        if !is_torso {
            *manifold.friction = self.foot;
            return;
        }
        let n = *manifold.normal;
        let mut slip: Real = 0.0;
        for contact in manifold.solver_contacts.iter() {
            let v1 = rb1
                .map(|rb| rb.velocity_at_point(contact.anchor1))
                .unwrap_or_default();
            let v2 = rb2
                .map(|rb| rb.velocity_at_point(contact.anchor2))
                .unwrap_or_default();
            let relative = v2 - v1;
            slip = slip.max((relative - n * relative.dot(n)).length());
        }
        *manifold.friction = if slip > self.slip_threshold {
            self.mu_d
        } else {
            self.mu_s
        };
    }
}

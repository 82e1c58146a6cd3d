//! The regolith under the robot (`terrain = "regolith"`): the ground's forces on the belly
//! shell and the feet, from the engine-free Soil Contact Model, applied to their rapier
//! bodies once per physics step before the solver (explicitly, as Chrono's SCM does).
//!
//! The height map lies in the ramp frame over the whole ramp, 1 cm cells. The shell is its
//! convex hull (the collision shape of the rigid ramp's runs), with the shell-regolith
//! interface for its shear: no adhesion, the scenario's torso friction mu_s, the soil's shear
//! modulus (a soil calibrated with its own shell interface, `dem-gravel`, brings it instead). The feet are their spheres with the soil's own shear law, the pressure on them
//! acting along their surface (so that a sunk foot meets the soil ahead of it). Other parts
//! of the legs do not touch the regolith. The rigid ramp's collider stays in the world but collides
//! with nothing, so that no rigid contact adds to the soil's.

use glissade_model::{Leg, RobotModel, Scenario};
use glissade_regolith::{
    BodyPose, ContactShape, ConvexHull, Interface, SoilParams, Sphere, Terrain, TerrainGrid,
};
use nalgebra::Vector2;
use rapier3d::prelude::*;

use super::World;
use crate::convert::{quat_to_na, to_na, to_rapier};
use crate::world::WorldError;
use glissade_model::observation::Contact;
use glissade_model::ramp::Ramp;

/// Cell of the regolith's height map, m.
const CELL_M: f64 = 0.01;

/// The regolith and the robot's parts that press on it.
pub(crate) struct RegolithGround {
    terrain: Terrain,
    shell: ConvexHull,
    foot: Sphere,
    shell_interface: Interface,
    foot_interface: Interface,
}

impl RegolithGround {
    /// The regolith of `scenario` over `ramp`, for `model`'s shell and feet.
    pub fn new(scenario: &Scenario, ramp: &Ramp, model: &RobotModel) -> Result<Self, WorldError> {
        let soil = SoilParams::preset(scenario.soil());
        let length = ramp.lower_edge_x - ramp.upper_edge_x;
        let grid = TerrainGrid {
            origin: Vector2::new(ramp.upper_edge_x, -0.5 * ramp.width),
            cell: CELL_M,
            nx: (length / CELL_M).ceil() as usize,
            ny: (ramp.width / CELL_M).ceil() as usize,
        };
        let terrain =
            Terrain::new(grid, soil).map_err(|e| WorldError::Assembly(format!("regolith: {e}")))?;
        let shell = ConvexHull::from_points(model.shell_points())
            .ok_or_else(|| WorldError::Assembly("the belly shell hull is degenerate".into()))?;
        Ok(Self {
            terrain,
            shell,
            foot: Sphere {
                radius: model.foot_radius(),
            },
            shell_interface: Interface::shell_of(scenario.soil()).unwrap_or(Interface {
                cohesion: 0.0,
                friction: scenario.mu_s(),
                shear_modulus: soil.shear_modulus,
            }),
            foot_interface: soil.soil_interface(),
        })
    }

    /// The height map.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }
}

impl World {
    /// The pose and velocity of `collider`'s frame in the ramp frame.
    fn ramp_pose(&self, collider: ColliderHandle) -> Option<(BodyPose, RigidBodyHandle)> {
        let col = self.physics.colliders.get(collider)?;
        let body = col.parent()?;
        let rb = &self.physics.bodies[body];
        let to_ramp = self.ramp.rotation().inverse();
        // From the body's pose: a collider's own world pose is brought up to date only inside
        // the step (before the first, it still sits at the origin).
        let pose = match col.position_wrt_parent() {
            Some(relative) => *rb.position() * *relative,
            None => *col.position(),
        };
        let origin = to_na(pose.translation);
        let (v_com, omega) = self.link_twist(body);
        let com = to_na(rb.center_of_mass());
        let velocity = v_com + omega.cross(&(origin - com));
        Some((
            BodyPose {
                position: to_ramp * origin,
                rotation: to_ramp * quat_to_na(pose.rotation),
                velocity: to_ramp * velocity,
                angular_velocity: to_ramp * omega,
            },
            body,
        ))
    }

    /// Computes the regolith's forces on the shell and the feet for the coming step, adds
    /// them to their bodies and keeps them as the belly's and feet's contacts.
    pub(super) fn apply_regolith(&mut self) {
        let Some(mut ground) = self.regolith.take() else {
            return;
        };
        let feet = Leg::ALL.map(|leg| (self.robot.feet[leg.index()], false));
        let parts = std::iter::once((self.robot.shell, true)).chain(feet);
        let to_world = self.ramp.rotation();
        for (k, (collider, is_shell)) in parts.enumerate() {
            let Some((pose, body)) = self.ramp_pose(collider) else {
                continue;
            };
            let (shape, interface): (&dyn ContactShape, &Interface) = if is_shell {
                (&ground.shell, &ground.shell_interface)
            } else {
                (&ground.foot, &ground.foot_interface)
            };
            let acting = ground.terrain.contact(shape, &pose, interface, self.dt);
            let force = to_world * acting.force;
            let torque_about_origin = to_world * acting.torque;
            let origin = to_world * pose.position;
            let rb = &mut self.physics.bodies[body];
            let com = to_na(rb.center_of_mass());
            // rapier applies a force at the centre of mass: carry the moment over to it.
            let torque = torque_about_origin + (origin - com).cross(&force);
            rb.add_force(to_rapier(&force), true);
            rb.add_torque(to_rapier(&torque), true);
            let contact = Contact {
                in_contact: acting.area > 0.0,
                force,
            };
            if k == 0 {
                self.belly = contact;
            } else {
                self.feet[k - 1] = contact;
            }
        }
        self.regolith = Some(ground);
    }

    /// The regolith under the robot, if the run has one.
    pub fn regolith(&self) -> Option<&Terrain> {
        self.regolith.as_ref().map(|g| g.terrain())
    }

    /// Sinkage of the ground at ramp-frame point (x, y): its permanent depression, m (0 on
    /// rigid ground).
    pub fn ground_depression(&self, x: f64, y: f64) -> f64 {
        let Some(terrain) = self.regolith() else {
            return 0.0;
        };
        let grid = terrain.grid();
        let i = ((x - grid.origin.x) / grid.cell).floor();
        let j = ((y - grid.origin.y) / grid.cell).floor();
        if i < 0.0 || j < 0.0 || i as usize >= grid.nx || j as usize >= grid.ny {
            return 0.0;
        }
        terrain.node(i as usize, j as usize).plastic_sinkage
    }
}

//! The Aliengo multibody in a rapier world: the URDF loaded as reduced-coordinate joints,
//! the belly shell's convex hull added to its link, and the handles the world needs (joint
//! links and bodies, feet, torso colliders).

use std::path::Path;

use glissade_model::leg::{Leg, LegJoint, NUM_JOINTS, joint_name};
use glissade_model::robot_model::{RobotModel, SHELL_LINK, TRUNK_LINK};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use crate::convert::to_rapier;
use crate::world::WorldError;

/// Rapier handles of the robot's parts.
#[derive(Debug)]
pub(crate) struct RobotHandles {
    pub multibody: MultibodyIndex,
    /// Multibody link id of the child link of each actuated joint.
    pub joint_links: [usize; NUM_JOINTS],
    /// Parent and child bodies of each actuated joint.
    pub joint_bodies: [(RigidBodyHandle, RigidBodyHandle); NUM_JOINTS],
    pub trunk: RigidBodyHandle,
    pub bodies: Vec<RigidBodyHandle>,
    pub feet: [ColliderHandle; 4],
    /// The belly shell's convex hull.
    pub shell: ColliderHandle,
    /// Colliders of each leg except its foot (hip, thigh, calf).
    pub torso: Vec<ColliderHandle>,
}

/// What the loader created, by URDF name.
struct Loaded {
    /// Body and colliders of each link, in the loader's order.
    links: Vec<(String, RigidBodyHandle, Vec<ColliderHandle>)>,
    /// Name, parent link index and child link index of each joint.
    joints: Vec<(String, usize, usize)>,
}

impl Loaded {
    fn link(
        &self,
        name: &str,
    ) -> Result<&(String, RigidBodyHandle, Vec<ColliderHandle>), WorldError> {
        self.links
            .iter()
            .find(|l| l.0 == name)
            .ok_or_else(|| WorldError::Assembly(format!("link `{name}` was not created")))
    }
}

/// Loads the URDF of `model` as multibody joints, without self-contacts.
fn load(physics: &mut PhysicsWorld, model: &RobotModel) -> Loaded {
    let options = UrdfLoaderOptions {
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        collider_blueprint: ColliderBuilder::default().density(0.0).restitution(0.0),
        ..UrdfLoaderOptions::default()
    };
    let description = model.description();
    let urdf_robot = UrdfRobot::from_robot(description, options, Path::new("."));
    let names: Vec<String> = urdf_robot
        .links
        .iter()
        .map(|l| description.links[l.urdf_link_index].name.clone())
        .collect();
    let joints = urdf_robot
        .joints
        .iter()
        .map(|j| {
            let name = description.joints[j.urdf_joint_index].name.clone();
            (name, j.link1, j.link2)
        })
        .collect();
    let handles = urdf_robot.insert_using_multibody_joints(
        &mut physics.bodies,
        &mut physics.colliders,
        &mut physics.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let links = names
        .into_iter()
        .zip(&handles.links)
        .map(|(name, l)| (name, l.body, l.colliders.iter().map(|c| c.handle).collect()))
        .collect();
    Loaded { links, joints }
}

/// Adds the belly shell's convex hull to its link (massless: the link's mass is in the URDF).
fn insert_shell(
    physics: &mut PhysicsWorld,
    model: &RobotModel,
    shell_body: RigidBodyHandle,
) -> Result<ColliderHandle, WorldError> {
    let hull: Vec<Vector> = model.shell_points().iter().map(to_rapier).collect();
    let collider = ColliderBuilder::convex_hull(&hull)
        .ok_or_else(|| WorldError::Assembly("the belly shell hull could not be built".into()))?
        .density(0.0)
        .restitution(0.0)
        .build();
    Ok(physics
        .colliders
        .insert_with_parent(collider, shell_body, &mut physics.bodies))
}

/// Per actuated joint: its multibody link id, and its (parent, child) bodies.
type ActuatedJoints = (
    [usize; NUM_JOINTS],
    [(RigidBodyHandle, RigidBodyHandle); NUM_JOINTS],
);

/// The multibody link id and the (parent, child) bodies of every actuated joint.
fn actuated_joints(physics: &PhysicsWorld, loaded: &Loaded) -> Result<ActuatedJoints, WorldError> {
    let trunk = loaded.link(TRUNK_LINK)?.1;
    let mut links = [0usize; NUM_JOINTS];
    let mut bodies = [(trunk, trunk); NUM_JOINTS];
    for leg in Leg::ALL {
        for joint in LegJoint::ALL {
            let name = joint_name(leg, joint);
            let (_, link1, link2) = loaded
                .joints
                .iter()
                .find(|(n, _, _)| *n == name)
                .ok_or_else(|| WorldError::Assembly(format!("joint `{name}` was not created")))?;
            let (parent, child) = (loaded.links[*link1].1, loaded.links[*link2].1);
            let link_id = physics
                .multibody_joints
                .rigid_body_link(child)
                .map(|l| l.id)
                .ok_or_else(|| {
                    WorldError::Assembly(format!("joint `{name}` is not in the multibody"))
                })?;
            links[leg.joint_index(joint)] = link_id;
            bodies[leg.joint_index(joint)] = (parent, child);
        }
    }
    Ok((links, bodies))
}

/// The robot's colliders touch everything but each other. Self-contacts are off for the
/// multibody anyway (`DISABLE_SELF_CONTACTS`), but the narrow phase found that out anew at
/// every step for each of the robot's overlapping collider pairs (about 45 of the 63 pairs
/// of a standing robot); the broad phase never makes a pair its collision groups exclude.
const ROBOT_COLLISION_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_1,
    Group::ALL.difference(Group::GROUP_1),
    InteractionTestMode::And,
);

/// Inserts the robot of `model` into `physics`.
pub(crate) fn insert_robot(
    physics: &mut PhysicsWorld,
    model: &RobotModel,
) -> Result<RobotHandles, WorldError> {
    let loaded = load(physics, model);
    let trunk = loaded.link(TRUNK_LINK)?.1;
    let shell = insert_shell(physics, model, loaded.link(SHELL_LINK)?.1)?;
    let mut torso = loaded.link(TRUNK_LINK)?.2.clone();
    torso.push(shell);
    let multibody = physics
        .multibody_joints
        .rigid_body_link(trunk)
        .map(|l| l.multibody)
        .ok_or_else(|| WorldError::Assembly("the trunk is not part of a multibody".into()))?;
    let (joint_links, joint_bodies) = actuated_joints(physics, &loaded)?;
    let robot_colliders = loaded.links.iter().flat_map(|l| l.2.iter()).copied();
    for handle in robot_colliders.chain([shell]) {
        if let Some(collider) = physics.colliders.get_mut(handle) {
            collider.set_collision_groups(ROBOT_COLLISION_GROUPS);
        }
    }
    let mut feet = [shell; 4];
    for leg in Leg::ALL {
        let foot = &loaded.link(&format!("{}_foot", leg.name()))?.2;
        feet[leg.index()] = *foot.first().ok_or_else(|| {
            WorldError::Assembly(format!("foot of {} has no collider", leg.name()))
        })?;
    }
    Ok(RobotHandles {
        multibody,
        joint_links,
        joint_bodies,
        trunk,
        bodies: loaded.links.iter().map(|l| l.1).collect(),
        feet,
        shell,
        torso,
    })
}

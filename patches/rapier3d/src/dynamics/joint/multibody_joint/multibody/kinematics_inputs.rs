//! What forward kinematics reads, kept from its last run (patch item 6).
//!
//! A step opens with `forward_kinematics(bodies, true)` on every multibody, in case the user
//! moved something since the last step. The last substep of the previous step ran forward
//! kinematics on the integrated coordinates, and nothing in the pipeline changes them in
//! between, so without a user change the opening pass computes the same poses, shifts and
//! body Jacobians again: a pure function of unchanged inputs. `Multibody` keeps those inputs
//! after every forward-kinematics pass; the step skips the opening pass when they compare
//! equal (and always runs it after a user change, a topology change or a change of the root's
//! body type or pose).

use super::Multibody;
use crate::dynamics::{JointAxesMask, MultibodyLink, RigidBodySet};
use crate::math::{Pose, Rotation, SpatialVector, Vector};

/// One link's share of the inputs of `Multibody::forward_kinematics`: its place in the tree,
/// its joint's coordinates and frames, and its body's centre of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LinkKinematicsInput {
    parent: usize,
    assembly_id: usize,
    coords: SpatialVector,
    joint_rot: Rotation,
    local_frame1: Pose,
    local_frame2: Pose,
    locked_axes: JointAxesMask,
    local_com: Option<Vector>,
}

impl LinkKinematicsInput {
    /// What forward kinematics reads of `link` now.
    fn of(link: &MultibodyLink, bodies: &RigidBodySet) -> Self {
        Self {
            parent: link.parent_internal_id,
            assembly_id: link.assembly_id,
            coords: link.joint.coords,
            joint_rot: link.joint.joint_rot,
            local_frame1: link.joint.data.local_frame1,
            local_frame2: link.joint.data.local_frame2,
            locked_axes: link.joint.data.locked_axes,
            local_com: bodies
                .get(link.rigid_body)
                .map(|rb| rb.mprops.local_mprops.local_com),
        }
    }
}

impl Multibody {
    /// Keeps the inputs of the forward-kinematics pass just run.
    pub(super) fn keep_kinematics_inputs(&mut self, bodies: &RigidBodySet) {
        self.kinematics_inputs.clear();
        self.kinematics_inputs.extend(
            self.links
                .iter()
                .map(|link| LinkKinematicsInput::of(link, bodies)),
        );
    }

    /// Whether `forward_kinematics(bodies, true)` would compute exactly what the last pass
    /// computed: the root's body has the same type and the pose the root joint already
    /// holds, and every link's inputs equal the kept ones. (`==` on the coordinates: a NaN
    /// never compares equal, so it always runs the pass.)
    pub(crate) fn kinematics_inputs_unchanged(&self, bodies: &RigidBodySet) -> bool {
        let Some(root) = self.links.first() else {
            return false;
        };
        let Some(root_body) = bodies.get(root.rigid_body) else {
            return false;
        };
        if root_body.is_dynamic() != self.root_is_dynamic {
            return false;
        }
        // What `update_root_type(bodies, true)` would write into the root joint.
        let pose = *root_body.position();
        let joint = &root.joint;
        let root_pose_held = if joint.data.locked_axes.is_empty() {
            root_pose_matches_free_coordinates(&joint.coords, &joint.joint_rot, &pose)
        } else {
            joint.data.local_frame1 == pose
        };
        root_pose_held
            && self.kinematics_inputs.len() == self.links.len()
            && self
                .links
                .iter()
                .zip(&self.kinematics_inputs)
                .all(|(link, kept)| LinkKinematicsInput::of(link, bodies) == *kept)
    }
}

/// Whether `set_free_pos(pose)` would leave a free joint's coordinates as they are.
#[cfg(feature = "dim3")]
fn root_pose_matches_free_coordinates(
    coords: &SpatialVector,
    joint_rot: &Rotation,
    pose: &Pose,
) -> bool {
    coords[0] == pose.translation.x
        && coords[1] == pose.translation.y
        && coords[2] == pose.translation.z
        && *joint_rot == pose.rotation
}

/// Whether `set_free_pos(pose)` would leave a free joint's coordinates as they are.
#[cfg(feature = "dim2")]
fn root_pose_matches_free_coordinates(
    coords: &SpatialVector,
    joint_rot: &Rotation,
    pose: &Pose,
) -> bool {
    coords.x == pose.translation.x && coords.y == pose.translation.y && *joint_rot == pose.rotation
}

//! Joint actuators in rapier's multibody: how a joint's armature, damping and Coulomb
//! friction are set on its degree of freedom, and how a motor torque is applied as a pure
//! joint torque. The robot's [`crate::World`] and the one-joint [`crate::joint_rig::JointRig`]
//! share these, so the rig's physics tests check the robot's joints.

use glissade_model::JointDynamics;
use rapier3d::prelude::*;

/// Sets `actuator` on degree of freedom `dof` of `mb`: armature on the mass matrix's
/// diagonal, viscous damping (implicit, `b dt` on the diagonal) and dry friction (a velocity
/// constraint bounded by `F_s dt`, which holds the joint up to `F_s` and slips beyond:
/// MuJoCo's `frictionloss`). All three are implicit, so stable at any time step.
pub(crate) fn set_actuator(mb: &mut Multibody, dof: usize, actuator: &JointDynamics) {
    mb.armature_mut()[dof] = actuator.armature as Real;
    mb.damping_mut()[dof] = actuator.damping as Real;
    mb.frictions_mut()[dof] = actuator.friction as Real;
}

/// Applies the motor torque `tau` about the joint of `link_id` (a revolute joint about its
/// frame's X axis, as the URDF loader builds them): `+tau a` on the child body and `-tau a`
/// on the parent, which is exactly `tau` on that degree of freedom and nothing on any other.
pub(crate) fn apply_joint_torque(
    bodies: &mut RigidBodySet,
    mb: &Multibody,
    link_id: usize,
    (parent, child): (RigidBodyHandle, RigidBodyHandle),
    tau: f64,
) {
    let Some(link) = mb.link(link_id) else {
        return;
    };
    let axis_child = link.joint().data.local_frame2.rotation * Vector::X;
    let axis = link.local_to_world().rotation * axis_child;
    let torque = axis * tau as Real;
    bodies[child].add_torque(torque, true);
    bodies[parent].add_torque(-torque, true);
}

//! The robot description the engine loads: the leaf links that hang from their parents by
//! fixed joints (the Aliengo's four feet; its belly shell too, unless kept) folded into those
//! parents.
//!
//! In reduced coordinates a fixed joint holds its child exactly where it is, so the child
//! adds nothing to the dynamics but its mass and its colliders. As a link of its own it
//! still costs the engine a body, a forward-kinematics pass, a body Jacobian and its share
//! of the mass matrix at every substep, and the feet sit at the end of the longest chains
//! (nine ancestor DoFs each). Folded, the parent carries the child's mass (the two inertias
//! combined about their common centre of mass) and the child's colliders at their place in
//! the parent's frame: the same rigid body, to rounding.

use std::ops::Range;

use glissade_model::composite::{PlacedLink, composite_of};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// A link folded into its parent.
#[derive(Clone, Debug)]
pub(crate) struct FoldedLink {
    /// The folded link's URDF name.
    pub name: String,
    /// The link it was folded into.
    pub parent: String,
    /// Its frame in the parent's frame (the fixed joint's origin).
    pub origin: urdf_rs::Pose,
    /// Its colliders among the parent's (indices into the parent's collision list).
    pub collisions: Range<usize>,
}

fn rotation(pose: &urdf_rs::Pose) -> Rotation3<f64> {
    Rotation3::from_euler_angles(pose.rpy[0], pose.rpy[1], pose.rpy[2])
}

fn translation(pose: &urdf_rs::Pose) -> Vector3<f64> {
    Vector3::new(pose.xyz[0], pose.xyz[1], pose.xyz[2])
}

/// `outer * inner` for two URDF poses (`inner` given in `outer`'s frame).
fn compose(outer: &urdf_rs::Pose, inner: &urdf_rs::Pose) -> urdf_rs::Pose {
    let r = rotation(outer);
    let xyz = translation(outer) + r * translation(inner);
    let (roll, pitch, yaw) = (r * rotation(inner)).euler_angles();
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3([xyz.x, xyz.y, xyz.z]),
        rpy: urdf_rs::Vec3([roll, pitch, yaw]),
    }
}

/// A link's inertial placed in the frame where its link frame sits at `frame`.
fn placed(inertial: &urdf_rs::Inertial, frame: &urdf_rs::Pose) -> PlacedLink {
    let i = &inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let at = compose(frame, &inertial.origin);
    let r = rotation(&at);
    PlacedLink {
        part: 0,
        mass: inertial.mass.value,
        com: translation(&at),
        inertia: r.matrix() * tensor * r.matrix().transpose(),
    }
}

/// Both inertials as one, in the parent's frame (`child_frame`: the child's link frame there).
fn combined(
    parent: &urdf_rs::Inertial,
    child: &urdf_rs::Inertial,
    child_frame: &urdf_rs::Pose,
) -> urdf_rs::Inertial {
    let parts: Vec<PlacedLink> = [
        placed(parent, &urdf_rs::Pose::default()),
        placed(child, child_frame),
    ]
    .into_iter()
    .filter(|p| p.mass > 0.0)
    .collect();
    if parts.is_empty() {
        return parent.clone();
    }
    let body = composite_of(&parts);
    let m = body.inertia;
    urdf_rs::Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3([body.com.x, body.com.y, body.com.z]),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: body.mass },
        inertia: urdf_rs::Inertia {
            ixx: m[(0, 0)],
            ixy: m[(0, 1)],
            ixz: m[(0, 2)],
            iyy: m[(1, 1)],
            iyz: m[(1, 2)],
            izz: m[(2, 2)],
        },
    }
}

/// `description` with every leaf link under a fixed joint folded into its parent, except the
/// links named in `kept`, and what was folded where. A link some joint hangs from is kept,
/// even under a fixed joint.
pub(crate) fn fold_fixed_leaves(
    description: &urdf_rs::Robot,
    kept: &[&str],
) -> (urdf_rs::Robot, Vec<FoldedLink>) {
    let mut robot = description.clone();
    let mut folded = Vec::new();
    loop {
        let is_parent = |name: &str| robot.joints.iter().any(|j| j.parent.link == name);
        let Some(index) = robot.joints.iter().position(|j| {
            matches!(j.joint_type, urdf_rs::JointType::Fixed)
                && !is_parent(&j.child.link)
                && !kept.contains(&j.child.link.as_str())
        }) else {
            break;
        };
        let joint = robot.joints.remove(index);
        let Some(child_index) = robot.links.iter().position(|l| l.name == joint.child.link) else {
            continue;
        };
        let child = robot.links.remove(child_index);
        let Some(parent) = robot.links.iter_mut().find(|l| l.name == joint.parent.link) else {
            continue;
        };
        parent.inertial = combined(&parent.inertial, &child.inertial, &joint.origin);
        let start = parent.collision.len();
        parent
            .collision
            .extend(child.collision.into_iter().map(|c| urdf_rs::Collision {
                origin: compose(&joint.origin, &c.origin),
                ..c
            }));
        folded.push(FoldedLink {
            name: child.name,
            parent: parent.name.clone(),
            origin: joint.origin,
            collisions: start..parent.collision.len(),
        });
    }
    (robot, folded)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glissade_model::robot_model::{RobotModel, SHELL_LINK, TRUNK_LINK};

    #[test]
    fn the_feet_and_the_shell_fold_into_their_parents_with_their_mass() {
        let model = RobotModel::aliengo().expect("model");
        let description = model.description();
        let (robot, folded) = fold_fixed_leaves(description, &[]);
        let names: Vec<&str> = folded.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names.len(), 5, "{names:?}");
        assert!(names.contains(&SHELL_LINK) && names.contains(&"LF_foot"));
        assert_eq!(robot.links.len(), description.links.len() - 5);
        assert!(
            robot
                .joints
                .iter()
                .all(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
        );
        let mass = |r: &urdf_rs::Robot| r.links.iter().map(|l| l.inertial.mass.value).sum::<f64>();
        assert!((mass(&robot) - mass(description)).abs() < 1e-12);

        // The calf with its foot: the centre of mass and the inertia about the calf's joint
        // are the two parts' sums (parallel axis theorem), computed here by hand.
        let calf = |r: &urdf_rs::Robot| {
            r.links
                .iter()
                .find(|l| l.name == "LF_calf")
                .cloned()
                .expect("calf")
        };
        let foot = description
            .links
            .iter()
            .find(|l| l.name == "LF_foot")
            .expect("foot");
        let (before, after) = (calf(description), calf(&robot));
        let foot_at = Vector3::new(0.0, 0.0, -0.25);
        let (m1, m2) = (before.inertial.mass.value, foot.inertial.mass.value);
        let c1 = translation(&before.inertial.origin);
        let c = (m1 * c1 + m2 * foot_at) / (m1 + m2);
        assert!((translation(&after.inertial.origin) - c).norm() < 1e-12);
        let about_joint = |inertial: &urdf_rs::Inertial, com: Vector3<f64>, mass: f64| {
            let i = &inertial.inertia;
            let own = Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            own + mass * (Matrix3::identity() * com.norm_squared() - com * com.transpose())
        };
        let sum = about_joint(&before.inertial, c1, m1) + about_joint(&foot.inertial, foot_at, m2);
        let folded_about_joint = about_joint(&after.inertial, c, m1 + m2);
        assert!(
            (sum - folded_about_joint).norm() < 1e-12,
            "{sum} vs {folded_about_joint}"
        );
        // The foot's sphere sits at the end of the calf.
        let foot_fold = folded.iter().find(|f| f.name == "LF_foot").expect("foot");
        assert_eq!(foot_fold.parent, "LF_calf");
        let sphere = &after.collision[foot_fold.collisions.start];
        assert!((translation(&sphere.origin) - foot_at).norm() < 1e-12);
        assert!(matches!(sphere.geometry, urdf_rs::Geometry::Sphere { .. }));
        let shell = folded.iter().find(|f| f.name == SHELL_LINK).expect("shell");
        assert_eq!(shell.parent, TRUNK_LINK);
    }

    #[test]
    fn a_kept_link_stays_a_link_of_its_own() {
        let model = RobotModel::aliengo().expect("model");
        let description = model.description();
        let (robot, folded) = fold_fixed_leaves(description, &[SHELL_LINK]);
        assert_eq!(folded.len(), 4);
        assert!(folded.iter().all(|f| f.name.ends_with("_foot")));
        let link = |r: &urdf_rs::Robot, name: &str| {
            r.links
                .iter()
                .find(|l| l.name == name)
                .map(|l| (l.inertial.mass.value, l.collision.len()))
        };
        assert_eq!(link(&robot, SHELL_LINK), link(description, SHELL_LINK));
        assert_eq!(link(&robot, TRUNK_LINK), link(description, TRUNK_LINK));
        assert!(robot.joints.iter().any(|j| j.child.link == SHELL_LINK));
    }

    #[test]
    fn composed_poses_are_the_product_of_the_transforms() {
        let outer = urdf_rs::Pose {
            xyz: urdf_rs::Vec3([0.1, -0.2, 0.3]),
            rpy: urdf_rs::Vec3([0.3, -0.5, 1.1]),
        };
        let inner = urdf_rs::Pose {
            xyz: urdf_rs::Vec3([-0.4, 0.05, 0.2]),
            rpy: urdf_rs::Vec3([-0.7, 0.2, 0.4]),
        };
        let both = compose(&outer, &inner);
        let p = Vector3::new(0.3, 0.7, -0.2);
        let direct =
            translation(&outer) + rotation(&outer) * (translation(&inner) + rotation(&inner) * p);
        let composed = translation(&both) + rotation(&both) * p;
        assert!((direct - composed).norm() < 1e-12, "{direct} vs {composed}");
    }
}

//! Reading the robot description: every check the URDF must pass to become a
//! [`crate::RobotModel`] (links with valid inertia, a floating trunk, four legs with the
//! joint chain and offsets the closed-form kinematics assume, spherical feet, a convex belly
//! shell), each failure naming the element.

use nalgebra::{Matrix3, Vector3};

use crate::kinematics::LegGeometry;
use crate::leg::{Leg, LegJoint, joint_name};
use crate::model_error::ModelError;
use crate::robot_model::{LinkInertia, SHELL_LINK, TRUNK_LINK};

pub(crate) fn find_joint<'a>(
    robot: &'a urdf_rs::Robot,
    name: &str,
) -> Result<&'a urdf_rs::Joint, ModelError> {
    robot
        .joints
        .iter()
        .find(|j| j.name == name)
        .ok_or_else(|| ModelError::MissingJoint {
            joint: name.to_string(),
        })
}

fn find_link<'a>(robot: &'a urdf_rs::Robot, name: &str) -> Result<&'a urdf_rs::Link, ModelError> {
    robot
        .links
        .iter()
        .find(|l| l.name == name)
        .ok_or_else(|| ModelError::MissingLink {
            link: name.to_string(),
        })
}

fn type_name(t: &urdf_rs::JointType) -> String {
    format!("{t:?}").to_lowercase()
}

fn vec3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

pub(crate) fn validate_links(robot: &urdf_rs::Robot) -> Result<Vec<LinkInertia>, ModelError> {
    robot
        .links
        .iter()
        .map(|link| {
            let inertial = &link.inertial;
            let mass = inertial.mass.value;
            if !(mass.is_finite() && mass > 0.0) {
                return Err(ModelError::NonPositiveMass { link: link.name.clone(), mass });
            }
            let rpy = vec3(&inertial.origin.rpy);
            if rpy.norm() > 1e-12 {
                return Err(ModelError::BrokenInertia {
                    link: link.name.clone(),
                    reason: format!(
                        "the inertial origin has rpy {rpy:?}; glissade needs inertia tensors in link axes (rpy 0 0 0)"
                    ),
                });
            }
            let i = &inertial.inertia;
            let inertia = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
            check_inertia(&link.name, &inertia)?;
            Ok(LinkInertia {
                name: link.name.clone(),
                mass,
                com: vec3(&inertial.origin.xyz),
                inertia,
            })
        })
        .collect()
}

fn check_inertia(link: &str, inertia: &Matrix3<f64>) -> Result<(), ModelError> {
    let broken = |reason: String| ModelError::BrokenInertia {
        link: link.to_string(),
        reason,
    };
    if inertia.iter().any(|v| !v.is_finite()) {
        return Err(broken("it contains NaN or infinity".into()));
    }
    let moments = inertia.symmetric_eigenvalues();
    if moments.iter().any(|&m| m <= 0.0) {
        return Err(broken(format!(
            "principal moments {:?} kg m^2 are not all positive",
            moments.as_slice()
        )));
    }
    let sum: f64 = moments.iter().sum();
    for &m in moments.iter() {
        // Triangle inequality of a rigid body: no moment exceeds the sum of the other two.
        if m > (sum - m) * (1.0 + 1e-6) {
            return Err(broken(format!(
                "principal moments {:?} kg m^2 violate the triangle inequality",
                moments.as_slice()
            )));
        }
    }
    Ok(())
}

pub(crate) fn check_root(robot: &urdf_rs::Robot) -> Result<(), ModelError> {
    find_link(robot, TRUNK_LINK)?;
    let roots: Vec<&str> = robot
        .links
        .iter()
        .filter(|l| !robot.joints.iter().any(|j| j.child.link == l.name))
        .map(|l| l.name.as_str())
        .collect();
    if roots != [TRUNK_LINK] {
        return Err(ModelError::UnsupportedLink {
            link: roots.first().copied().unwrap_or(TRUNK_LINK).to_string(),
            reason: format!(
                "the floating base must be the only root link and be called `{TRUNK_LINK}`; roots found: {roots:?}"
            ),
        });
    }
    Ok(())
}

/// Figures of one actuated joint read from the URDF.
struct JointFigures {
    origin: Vector3<f64>,
    lower: f64,
    upper: f64,
    effort: f64,
    velocity: f64,
    child: String,
}

/// Reads and checks the revolute joint `name`: hanging from `parent`, no rotation in its
/// origin, turning about `axis`, with finite position limits and positive effort and
/// velocity limits.
///
/// One check per property of the joint, on purpose: each error names the joint and what is wrong.
fn read_revolute(
    robot: &urdf_rs::Robot,
    name: &str,
    parent: &str,
    axis: Vector3<f64>,
) -> Result<JointFigures, ModelError> {
    let joint = find_joint(robot, name)?;
    if !matches!(joint.joint_type, urdf_rs::JointType::Revolute) {
        return Err(ModelError::WrongJointType {
            joint: name.to_string(),
            found: type_name(&joint.joint_type),
            expected: "revolute",
        });
    }
    let unsupported = |reason: String| ModelError::UnsupportedJoint {
        joint: name.to_string(),
        reason,
    };
    if joint.parent.link != parent {
        return Err(unsupported(format!(
            "its parent link is `{}`, expected `{parent}`",
            joint.parent.link
        )));
    }
    if vec3(&joint.origin.rpy).norm() > 1e-12 {
        return Err(unsupported("joint origins must have rpy 0 0 0".into()));
    }
    let found = vec3(&joint.axis.xyz);
    if (found - axis).norm() > 1e-9 {
        return Err(unsupported(format!("axis {found:?}, expected {axis:?}")));
    }
    let limit = &joint.limit;
    let bad_limit = |reason: String| ModelError::BadLimit {
        joint: name.to_string(),
        reason,
    };
    if !(limit.lower.is_finite() && limit.upper.is_finite() && limit.lower < limit.upper) {
        return Err(bad_limit(format!(
            "lower {} must be finite and below upper {}",
            limit.lower, limit.upper
        )));
    }
    if !(limit.effort.is_finite() && limit.effort > 0.0) {
        return Err(bad_limit(format!(
            "effort {} N m must be positive",
            limit.effort
        )));
    }
    if !(limit.velocity.is_finite() && limit.velocity > 0.0) {
        return Err(bad_limit(format!(
            "velocity {} rad/s must be positive",
            limit.velocity
        )));
    }
    Ok(JointFigures {
        origin: vec3(&joint.origin.xyz),
        lower: limit.lower,
        upper: limit.upper,
        effort: limit.effort,
        velocity: limit.velocity,
        child: joint.child.link.clone(),
    })
}

/// Reads the fixed foot joint of `leg` below `parent`: its offset and the foot sphere's
/// radius.
fn read_foot(
    robot: &urdf_rs::Robot,
    leg: Leg,
    parent: &str,
) -> Result<(Vector3<f64>, f64), ModelError> {
    let name = format!("{}_foot_fixed", leg.name());
    let joint = find_joint(robot, &name)?;
    if !matches!(joint.joint_type, urdf_rs::JointType::Fixed) {
        return Err(ModelError::WrongJointType {
            joint: name,
            found: type_name(&joint.joint_type),
            expected: "fixed",
        });
    }
    if joint.parent.link != parent {
        return Err(ModelError::UnsupportedJoint {
            joint: name,
            reason: format!(
                "its parent link is `{}`, expected `{parent}`",
                joint.parent.link
            ),
        });
    }
    let link_name = joint.child.link.clone();
    let link = find_link(robot, &link_name)?;
    let radius = link
        .collision
        .iter()
        .find_map(|c| match c.geometry {
            urdf_rs::Geometry::Sphere { radius } => Some(radius),
            _ => None,
        })
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| ModelError::UnsupportedLink {
            link: link_name,
            reason: "a foot needs a sphere collision shape with a positive radius".into(),
        })?;
    Ok((vec3(&joint.origin.xyz), radius))
}

/// Checks the offsets the closed-form leg kinematics assume: HFE purely lateral from HAA,
/// KFE and the foot purely downward from the joint above.
fn check_leg_structure(
    leg: Leg,
    hfe: Vector3<f64>,
    kfe: Vector3<f64>,
    foot: Vector3<f64>,
) -> Result<(), ModelError> {
    let lateral_only = |v: Vector3<f64>| v.x.abs() < 1e-9 && v.z.abs() < 1e-9;
    let downward_only = |v: Vector3<f64>| v.x.abs() < 1e-9 && v.y.abs() < 1e-9 && v.z < 0.0;
    let structure = [
        (
            joint_name(leg, LegJoint::Hfe),
            lateral_only(hfe),
            "a purely lateral offset (0, d, 0) from the HAA frame",
        ),
        (
            joint_name(leg, LegJoint::Kfe),
            downward_only(kfe),
            "a purely downward offset (0, 0, -l) from the HFE frame",
        ),
        (
            format!("{}_foot_fixed", leg.name()),
            downward_only(foot),
            "a purely downward offset (0, 0, -l) from the KFE frame",
        ),
    ];
    for (joint, ok, need) in structure {
        if !ok {
            return Err(ModelError::UnsupportedJoint {
                joint,
                reason: format!("the closed-form leg kinematics need {need}"),
            });
        }
    }
    Ok(())
}

/// Reads one leg: joint chain trunk -> HAA -> HFE -> KFE -> foot, axes x, y, y, and the
/// offsets the closed-form kinematics assume. Returns the geometry, the effort and velocity
/// limits of its three joints, and the foot radius.
pub(crate) fn read_leg(
    robot: &urdf_rs::Robot,
    leg: Leg,
) -> Result<(LegGeometry, [f64; 3], [f64; 3], f64), ModelError> {
    let axes = [Vector3::x(), Vector3::y(), Vector3::y()];
    let mut parent = TRUNK_LINK.to_string();
    let mut joints = Vec::with_capacity(3);
    for kind in LegJoint::ALL {
        let figures = read_revolute(robot, &joint_name(leg, kind), &parent, axes[kind.index()])?;
        parent = figures.child.clone();
        joints.push(figures);
    }
    let (foot_offset, radius) = read_foot(robot, leg, &parent)?;
    let (hfe, kfe) = (joints[1].origin, joints[2].origin);
    check_leg_structure(leg, hfe, kfe, foot_offset)?;
    let each = |f: fn(&JointFigures) -> f64| [f(&joints[0]), f(&joints[1]), f(&joints[2])];
    let geometry = LegGeometry {
        hip_origin: joints[0].origin,
        hip_offset_y: hfe.y,
        thigh_length: -kfe.z,
        calf_length: -foot_offset.z,
        lower: each(|j| j.lower),
        upper: each(|j| j.upper),
    };
    Ok((geometry, each(|j| j.effort), each(|j| j.velocity), radius))
}

/// Finds the belly shell, loads its mesh, and removes the mesh from the description.
///
/// Long on purpose: find the shell joint and mesh, load it and check it, one sequence of named errors.
pub(crate) fn read_shell(
    robot: &mut urdf_rs::Robot,
    read_mesh: &impl Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<(Vector3<f64>, Vec<Vector3<f64>>), ModelError> {
    let joint = find_joint(robot, "belly_shell_fixed")?;
    if !matches!(joint.joint_type, urdf_rs::JointType::Fixed) || joint.parent.link != TRUNK_LINK {
        return Err(ModelError::UnsupportedJoint {
            joint: joint.name.clone(),
            reason: format!("the belly shell must hang from `{TRUNK_LINK}` by a fixed joint"),
        });
    }
    if joint.child.link != SHELL_LINK || vec3(&joint.origin.rpy).norm() > 1e-12 {
        return Err(ModelError::UnsupportedJoint {
            joint: joint.name.clone(),
            reason: format!("its child must be `{SHELL_LINK}`, with rpy 0 0 0"),
        });
    }
    let origin = vec3(&joint.origin.xyz);
    let link = robot
        .links
        .iter_mut()
        .find(|l| l.name == SHELL_LINK)
        .ok_or_else(|| ModelError::MissingLink {
            link: SHELL_LINK.into(),
        })?;
    let index = link
        .collision
        .iter()
        .position(|c| matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }))
        .ok_or_else(|| ModelError::UnsupportedLink {
            link: SHELL_LINK.into(),
            reason: "the belly shell needs a <mesh> collision geometry (a closed convex OBJ)"
                .into(),
        })?;
    let collision = link.collision.remove(index);
    let urdf_rs::Geometry::Mesh { filename, scale } = collision.geometry else {
        unreachable!("position() matched a mesh")
    };
    let bad = |reason: String| ModelError::BadShell {
        mesh: filename.clone(),
        reason,
    };
    if vec3(&collision.origin.xyz).norm() > 1e-12 || vec3(&collision.origin.rpy).norm() > 1e-12 {
        return Err(bad(
            "the shell mesh must sit at its link origin (xyz 0 0 0, rpy 0 0 0)".into(),
        ));
    }
    let scale = scale
        .map(|s| Vector3::new(s[0], s[1], s[2]))
        .unwrap_or(Vector3::repeat(1.0));
    let bytes = read_mesh(&filename).map_err(|e| bad(format!("cannot read it: {e}")))?;
    let scene = mesh_loader::Loader::default()
        .load_obj_from_slice(&bytes, &filename)
        .map_err(|e| bad(format!("not a readable OBJ mesh: {e}")))?;
    let points: Vec<Vector3<f64>> = scene
        .meshes
        .iter()
        .flat_map(|m| m.vertices.iter())
        .map(|v| {
            Vector3::new(
                v[0] as f64 * scale.x,
                v[1] as f64 * scale.y,
                v[2] as f64 * scale.z,
            )
        })
        .collect();
    if points.len() < 4 || points.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(bad(format!(
            "needs at least 4 finite vertices, found {}",
            points.len()
        )));
    }
    if !spans_a_volume(&points) {
        return Err(bad("its vertices do not span a solid convex hull".into()));
    }
    Ok((origin, points))
}

/// Whether `points` span three dimensions, so that their convex hull is a solid: the
/// smallest principal second moment of the cloud is not negligible next to the largest.
fn spans_a_volume(points: &[Vector3<f64>]) -> bool {
    let centre = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let moments = points.iter().fold(Matrix3::zeros(), |m, p| {
        let d = p - centre;
        m + d * d.transpose()
    });
    let eigen = moments.symmetric_eigenvalues();
    let (low, high) = (eigen.min(), eigen.max());
    high > 0.0 && low > 1e-9 * high
}

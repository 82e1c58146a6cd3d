//! The immutable robot model: the Aliengo URDF read once, validated, and turned into the
//! figures glissade uses (leg geometry, joint and effort limits, masses, the belly shell).
//!
//! Per-run state never lives here: a [`RobotModel`] is shared by every run of a sweep.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use rapier3d_urdf::urdf_rs;

use crate::kinematics::LegGeometry;
use crate::leg::{Leg, LegJoint, NUM_JOINTS, joint_name};
use crate::model_error::ModelError;

/// Name of the root link (the floating base).
pub const TRUNK_LINK: &str = "trunk";
/// Name of the belly-shell link, fixed under the trunk.
pub const SHELL_LINK: &str = "belly_shell";

const EMBEDDED_URDF: &str = include_str!("../../../assets/aliengo.urdf");
const EMBEDDED_SHELL: &[u8] = include_bytes!("../../../assets/belly_shell.obj");

/// Mass properties of one link, in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkInertia {
    /// URDF link name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, link axes, kg m^2.
    pub inertia: Matrix3<f64>,
}

/// The validated robot description.
#[derive(Clone, Debug)]
pub struct RobotModel {
    description: urdf_rs::Robot,
    legs: [LegGeometry; 4],
    effort_limits: [f64; NUM_JOINTS],
    velocity_limits: [f64; NUM_JOINTS],
    links: Vec<LinkInertia>,
    foot_radius: f64,
    shell_origin: Vector3<f64>,
    shell_points: Vec<Vector3<f64>>,
}

impl RobotModel {
    /// glissade's Aliengo (`assets/aliengo.urdf` and `assets/belly_shell.obj`, embedded in the
    /// binary so that it runs from any directory).
    pub fn aliengo() -> Result<Self, ModelError> {
        Self::from_urdf_str(EMBEDDED_URDF, |_| Ok(EMBEDDED_SHELL.to_vec()))
    }

    /// Reads a URDF file; meshes are looked up relative to the file's directory.
    pub fn from_urdf_file(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::from_urdf_str(&text, |mesh| {
            let mesh_path: PathBuf = dir.join(mesh);
            std::fs::read(&mesh_path).map_err(|e| format!("{}: {e}", mesh_path.display()))
        })
    }

    /// Parses and validates URDF text; `read_mesh` returns the bytes of a mesh file named in it.
    pub fn from_urdf_str(
        text: &str,
        read_mesh: impl Fn(&str) -> Result<Vec<u8>, String>,
    ) -> Result<Self, ModelError> {
        let mut description =
            urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse(e.to_string()))?;
        let links = validate_links(&description)?;
        check_root(&description)?;
        let mut legs = Vec::with_capacity(4);
        let mut effort_limits = [0.0; NUM_JOINTS];
        let mut velocity_limits = [0.0; NUM_JOINTS];
        let mut foot_radius: Option<f64> = None;
        for leg in Leg::ALL {
            let (geometry, efforts, velocities, radius) = read_leg(&description, leg)?;
            for j in LegJoint::ALL {
                effort_limits[leg.joint_index(j)] = efforts[j.index()];
                velocity_limits[leg.joint_index(j)] = velocities[j.index()];
            }
            if let Some(r) = foot_radius
                && (r - radius).abs() > 1e-9
            {
                return Err(ModelError::UnsupportedLink {
                    link: format!("{}_foot", leg.name()),
                    reason: format!("foot radius {radius} m differs from the other feet ({r} m)"),
                });
            }
            foot_radius = Some(radius);
            legs.push(geometry);
        }
        let (shell_origin, shell_points) = read_shell(&mut description, &read_mesh)?;
        let legs: [LegGeometry; 4] = legs
            .try_into()
            .map_err(|_| ModelError::Parse("leg count".into()))?;
        Ok(Self {
            description,
            legs,
            effort_limits,
            velocity_limits,
            links,
            foot_radius: foot_radius.unwrap_or_default(),
            shell_origin,
            shell_points,
        })
    }

    /// The parsed URDF, with the belly-shell mesh collision removed (the world builds that
    /// shape itself from [`Self::shell_points`]).
    pub fn description(&self) -> &urdf_rs::Robot {
        &self.description
    }

    /// Geometry and joint limits of `leg`.
    pub fn leg(&self, leg: Leg) -> &LegGeometry {
        &self.legs[leg.index()]
    }

    /// Effort limits of the 12 joints (canonical order), N m.
    pub fn effort_limits(&self) -> &[f64; NUM_JOINTS] {
        &self.effort_limits
    }

    /// Velocity limits of the 12 joints (canonical order), rad/s, as the URDF states them.
    pub fn velocity_limits(&self) -> &[f64; NUM_JOINTS] {
        &self.velocity_limits
    }

    /// Lower and upper position limits of joint `index` (canonical order), rad.
    pub fn position_limits(&self, index: usize) -> (f64, f64) {
        let leg = &self.legs[index / 3];
        (leg.lower[index % 3], leg.upper[index % 3])
    }

    /// Mass properties of every link.
    pub fn links(&self) -> &[LinkInertia] {
        &self.links
    }

    /// Total mass of the robot, belly shell included, kg.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// Radius of the foot spheres, m.
    pub fn foot_radius(&self) -> f64 {
        self.foot_radius
    }

    /// Origin of the belly-shell link in the trunk frame, m.
    pub fn shell_origin(&self) -> Vector3<f64> {
        self.shell_origin
    }

    /// Vertices of the belly shell in its link frame; the collision shape is their convex hull.
    pub fn shell_points(&self) -> &[Vector3<f64>] {
        &self.shell_points
    }

    /// Lowest point of the belly shell below the trunk origin, m (positive).
    pub fn shell_depth_below_trunk(&self) -> f64 {
        let lowest = self
            .shell_points
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        -(self.shell_origin.z + lowest)
    }

    /// Clamps joint angles into the position limits.
    pub fn clamp_to_limits(&self, q: &[f64; NUM_JOINTS]) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|i| {
            let (lo, hi) = self.position_limits(i);
            q[i].clamp(lo, hi)
        })
    }
}

fn find_joint<'a>(robot: &'a urdf_rs::Robot, name: &str) -> Result<&'a urdf_rs::Joint, ModelError> {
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

fn validate_links(robot: &urdf_rs::Robot) -> Result<Vec<LinkInertia>, ModelError> {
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

fn check_root(robot: &urdf_rs::Robot) -> Result<(), ModelError> {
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

/// Reads one leg: joint chain trunk -> HAA -> HFE -> KFE -> foot, axes x, y, y, and the offsets
/// the closed-form kinematics assume.
fn read_leg(
    robot: &urdf_rs::Robot,
    leg: Leg,
) -> Result<(LegGeometry, [f64; 3], [f64; 3], f64), ModelError> {
    let expected_axes = [Vector3::x(), Vector3::y(), Vector3::y()];
    let mut parent = TRUNK_LINK.to_string();
    let mut origins = [Vector3::zeros(); 3];
    let (mut lower, mut upper, mut effort, mut velocity) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    for joint_kind in LegJoint::ALL {
        let name = joint_name(leg, joint_kind);
        let joint = find_joint(robot, &name)?;
        if !matches!(joint.joint_type, urdf_rs::JointType::Revolute) {
            return Err(ModelError::WrongJointType {
                joint: name,
                found: type_name(&joint.joint_type),
                expected: "revolute",
            });
        }
        let unsupported = |reason: String| ModelError::UnsupportedJoint {
            joint: name.clone(),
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
        let axis = vec3(&joint.axis.xyz);
        let expected = expected_axes[joint_kind.index()];
        if (axis - expected).norm() > 1e-9 {
            return Err(unsupported(format!("axis {axis:?}, expected {expected:?}")));
        }
        let i = joint_kind.index();
        let limit = &joint.limit;
        let bad_limit = |reason: String| ModelError::BadLimit {
            joint: name.clone(),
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
        (lower[i], upper[i], effort[i], velocity[i]) =
            (limit.lower, limit.upper, limit.effort, limit.velocity);
        origins[i] = vec3(&joint.origin.xyz);
        parent = joint.child.link.clone();
    }
    let foot_joint_name = format!("{}_foot_fixed", leg.name());
    let foot_joint = find_joint(robot, &foot_joint_name)?;
    if !matches!(foot_joint.joint_type, urdf_rs::JointType::Fixed) {
        return Err(ModelError::WrongJointType {
            joint: foot_joint_name,
            found: type_name(&foot_joint.joint_type),
            expected: "fixed",
        });
    }
    if foot_joint.parent.link != parent {
        return Err(ModelError::UnsupportedJoint {
            joint: foot_joint_name,
            reason: format!(
                "its parent link is `{}`, expected `{parent}`",
                foot_joint.parent.link
            ),
        });
    }
    let foot_offset = vec3(&foot_joint.origin.xyz);
    let hfe = origins[1];
    let kfe = origins[2];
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
            foot_joint_name.clone(),
            downward_only(foot_offset),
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
    let foot_link_name = foot_joint.child.link.clone();
    let foot_link = find_link(robot, &foot_link_name)?;
    let radius = foot_link
        .collision
        .iter()
        .find_map(|c| match c.geometry {
            urdf_rs::Geometry::Sphere { radius } => Some(radius),
            _ => None,
        })
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| ModelError::UnsupportedLink {
            link: foot_link_name.clone(),
            reason: "a foot needs a sphere collision shape with a positive radius".into(),
        })?;
    let geometry = LegGeometry {
        hip_origin: origins[0],
        hip_offset_y: hfe.y,
        thigh_length: -kfe.z,
        calf_length: -foot_offset.z,
        lower,
        upper,
    };
    Ok((geometry, effort, velocity, radius))
}

/// Finds the belly shell, loads its mesh, and removes the mesh from the description.
fn read_shell(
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
    let hull_points: Vec<rapier3d::math::Vector> = points
        .iter()
        .map(|p| rapier3d::math::Vector::new(p.x as f32, p.y as f32, p.z as f32))
        .collect();
    if rapier3d::geometry::SharedShape::convex_hull(&hull_points).is_none() {
        return Err(bad("its vertices do not span a solid convex hull".into()));
    }
    Ok((origin, points))
}

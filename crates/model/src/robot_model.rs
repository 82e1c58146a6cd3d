//! The immutable robot model: the Aliengo URDF read once, validated, and turned into the
//! figures glissade uses (leg geometry, joint and effort limits, masses, the belly shell).
//!
//! Per-run state never lives here: a [`RobotModel`] is shared by every run of a sweep.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};

use crate::actuator_reading::read_joint_dynamics;
use crate::actuators::{ActuatorPreset, JointDynamics};
use crate::kinematics::LegGeometry;
use crate::leg::{Leg, LegJoint, NUM_JOINTS};
use crate::model_error::ModelError;
use crate::urdf_reading::{check_root, read_leg, read_shell, validate_links};

/// Name of the root link (the floating base).
pub const TRUNK_LINK: &str = "trunk";
/// Name of the belly-shell link, fixed under the trunk.
pub const SHELL_LINK: &str = "belly_shell";

/// The links of a leg from the trunk outwards; a leg's link is named `<leg>_<part>`.
pub const LEG_PARTS: [&str; 4] = ["hip", "thigh", "calf", "foot"];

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
    joint_dynamics: [JointDynamics; NUM_JOINTS],
    links: Vec<LinkInertia>,
    /// Per leg and part (in [`LEG_PARTS`] order), the index of its entry in `links`: looked
    /// up once here, since the walker's torque layer places every leg's links at every tick.
    leg_parts: [[Option<usize>; 4]; 4],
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
        let joint_dynamics = read_joint_dynamics(&description, text)?;
        let (shell_origin, shell_points) = read_shell(&mut description, &read_mesh)?;
        let legs: [LegGeometry; 4] = legs
            .try_into()
            .map_err(|_| ModelError::Parse("leg count".into()))?;
        let leg_parts = Leg::ALL.map(|leg| {
            LEG_PARTS.map(|part| {
                let name = format!("{}_{part}", leg.name());
                links.iter().position(|l| l.name == name)
            })
        });
        Ok(Self {
            description,
            legs,
            effort_limits,
            velocity_limits,
            joint_dynamics,
            links,
            leg_parts,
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

    /// The actuator figures of every joint, canonical order.
    pub fn joint_dynamics(&self) -> &[JointDynamics; NUM_JOINTS] {
        &self.joint_dynamics
    }

    /// The actuator figures of every joint under `preset`.
    pub fn actuator_dynamics(&self, preset: ActuatorPreset) -> [JointDynamics; NUM_JOINTS] {
        match preset {
            ActuatorPreset::Identified => self.joint_dynamics,
            ActuatorPreset::Ideal => [JointDynamics::IDEAL; NUM_JOINTS],
        }
    }

    /// This model with the actuators of `preset`: the description's figures
    /// (`Identified`), or every joint ideal.
    pub fn with_actuators(&self, preset: ActuatorPreset) -> Self {
        let mut model = self.clone();
        model.joint_dynamics = self.actuator_dynamics(preset);
        model
    }

    /// Mass properties of every link.
    pub fn links(&self) -> &[LinkInertia] {
        &self.links
    }

    /// The mass properties of `leg`'s link `part` (an index into [`LEG_PARTS`]), if the URDF
    /// has that link.
    pub fn leg_part(&self, leg: Leg, part: usize) -> Option<&LinkInertia> {
        self.leg_parts[leg.index()][part].map(|i| &self.links[i])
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

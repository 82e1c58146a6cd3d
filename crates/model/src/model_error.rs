//! Why a robot description was rejected: every variant names the URDF element to fix.

use std::path::PathBuf;

/// A robot description that [`crate::RobotModel`] cannot use.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read robot description `{path}`")]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A joint's actuator figures (`<dynamics damping friction armature>`) are unusable.
    #[error(
        "joint `{joint}`: <dynamics {attribute}=\"{value}\"> is invalid; allowed: a finite value >= 0 ({unit})"
    )]
    BadDynamics {
        /// The joint.
        joint: String,
        /// The attribute (`damping`, `friction` or `armature`).
        attribute: &'static str,
        /// Its value in the file.
        value: String,
        /// Its unit.
        unit: &'static str,
    },
    /// The text is not URDF that urdf-rs can parse.
    #[error("robot description is not valid URDF: {0}")]
    Parse(String),
    /// A joint glissade needs is absent.
    #[error(
        "joint `{joint}` is missing from the robot description (glissade needs the 12 joints LF/RF/LH/RH x HAA/HFE/KFE and the fixed joints {{leg}}_foot_fixed and belly_shell_fixed)"
    )]
    MissingJoint {
        /// The joint name that was looked for.
        joint: String,
    },
    /// A link glissade needs is absent.
    #[error("link `{link}` is missing from the robot description")]
    MissingLink {
        /// The link name that was looked for.
        link: String,
    },
    /// A joint exists but has the wrong type.
    #[error("joint `{joint}` is of type {found}; glissade needs a {expected} joint here")]
    WrongJointType {
        /// The joint.
        joint: String,
        /// Its type in the file.
        found: String,
        /// The type glissade needs.
        expected: &'static str,
    },
    /// A joint's frame, axis or parent does not fit the leg structure glissade solves in closed form.
    #[error("joint `{joint}` is not supported: {reason}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A joint's limits are unusable.
    #[error("joint `{joint}` has invalid limits: {reason}")]
    BadLimit {
        /// The joint.
        joint: String,
        /// What is wrong with them.
        reason: String,
    },
    /// A link has zero, negative or non-finite mass (a missing `<inertial>` reads as mass 0).
    #[error("link `{link}` has mass {mass} kg; every link needs a positive, finite mass")]
    NonPositiveMass {
        /// The link.
        link: String,
        /// Its mass in the file.
        mass: f64,
    },
    /// A link's inertia tensor is not physical.
    #[error("link `{link}` has a broken inertia tensor: {reason}")]
    BrokenInertia {
        /// The link.
        link: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A link's geometry is unusable (for example a foot that is not a sphere).
    #[error("link `{link}` is not supported: {reason}")]
    UnsupportedLink {
        /// The link.
        link: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The belly-shell mesh is missing or not a solid convex shape.
    #[error("belly shell mesh `{mesh}`: {reason}")]
    BadShell {
        /// The mesh file name from the URDF.
        mesh: String,
        /// What is wrong with it.
        reason: String,
    },
}

//! The robot model: the shipped Aliengo loads with the expected figures, and broken
//! descriptions are rejected with an error that names the offending element.

use glissade_model::{ActuatorPreset, JointDynamics, Leg, LegJoint, ModelError, RobotModel};

const URDF: &str = include_str!("../../../assets/aliengo.urdf");
const SHELL: &[u8] = include_bytes!("../../../assets/belly_shell.obj");

fn load(text: &str) -> Result<RobotModel, ModelError> {
    RobotModel::from_urdf_str(text, |_| Ok(SHELL.to_vec()))
}

fn broken(from: &str, to: &str) -> String {
    assert!(URDF.contains(from), "test pattern `{from}` not in the URDF");
    URDF.replacen(from, to, 1)
}

fn expect_error(text: &str, element: &str) -> ModelError {
    let err = load(text).expect_err("broken description must be rejected");
    assert!(
        err.to_string().contains(element),
        "error `{err}` does not name `{element}`"
    );
    err
}

#[test]
fn shipped_aliengo_has_the_unitree_figures() {
    let model = RobotModel::aliengo().expect("the shipped model is valid");
    assert!(
        (model.total_mass() - 25.536).abs() < 1e-3,
        "mass {}",
        model.total_mass()
    );
    assert_eq!(
        model.effort_limits()[Leg::RH.joint_index(LegJoint::Kfe)],
        44.4
    );
    assert_eq!(
        model.effort_limits()[Leg::LF.joint_index(LegJoint::Haa)],
        35.278
    );
    assert_eq!(model.foot_radius(), 0.0265);
    let lf = model.leg(Leg::LF);
    assert_eq!((lf.thigh_length, lf.calf_length), (0.25, 0.25));
    assert_eq!(lf.hip_offset_y, 0.0868);
    assert_eq!(model.leg(Leg::RH).hip_origin.x, -0.2407);
    assert_eq!(model.leg(Leg::RH).hip_offset_y, -0.0868);
    assert!((model.shell_depth_below_trunk() - 0.116).abs() < 1e-6);
    // The file on disk and the embedded copy are the same model.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/aliengo.urdf");
    let from_disk = RobotModel::from_urdf_file(&path).expect("file loads");
    assert_eq!(from_disk.total_mass(), model.total_mass());
    assert_eq!(from_disk.shell_points().len(), model.shell_points().len());
}

#[test]
fn unknown_file_is_an_io_error_naming_the_path() {
    let err = RobotModel::from_urdf_file(std::path::Path::new("/nonexistent/robot.urdf"))
        .expect_err("missing file");
    assert!(matches!(err, ModelError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/robot.urdf"));
}

#[test]
fn malformed_xml_is_a_parse_error() {
    let err = load("<robot name=\"x\"><link name=").expect_err("not XML");
    assert!(matches!(err, ModelError::Parse(_)), "{err}");
}

#[test]
fn missing_joint_is_named() {
    let text = broken(
        "<joint name=\"RF_KFE\" type=\"revolute\">",
        "<joint name=\"RF_KNEE\" type=\"revolute\">",
    );
    assert!(matches!(
        expect_error(&text, "RF_KFE"),
        ModelError::MissingJoint { .. }
    ));
}

#[test]
fn wrong_joint_type_is_named() {
    let text = broken(
        "<joint name=\"LH_HFE\" type=\"revolute\">",
        "<joint name=\"LH_HFE\" type=\"continuous\">",
    );
    let err = expect_error(&text, "LH_HFE");
    assert!(matches!(err, ModelError::WrongJointType { .. }), "{err}");
    assert!(err.to_string().contains("continuous"));
}

#[test]
fn non_positive_mass_is_named() {
    let text = broken("<mass value=\"0.207\"/>", "<mass value=\"-0.207\"/>");
    assert!(matches!(
        expect_error(&text, "LF_calf"),
        ModelError::NonPositiveMass { .. }
    ));
}

#[test]
fn broken_inertia_is_named() {
    // Triangle inequality: Ixx = 0.1 exceeds Iyy + Izz of the LF calf.
    let text = broken("ixx=\"0.002129279\"", "ixx=\"0.1\"");
    assert!(matches!(
        expect_error(&text, "LF_calf"),
        ModelError::BrokenInertia { .. }
    ));
    let negative = broken("ixx=\"0.002129279\"", "ixx=\"-0.002\"");
    assert!(matches!(
        expect_error(&negative, "LF_calf"),
        ModelError::BrokenInertia { .. }
    ));
}

#[test]
fn unsupported_axis_and_bad_limits_are_named() {
    let axis = URDF.replacen(
        "<joint name=\"LF_HAA\" type=\"revolute\">\n    <origin xyz=\"0.2407 0.051 0\" rpy=\"0 0 0\"/>\n    <parent link=\"trunk\"/>\n    <child link=\"LF_hip\"/>\n    <axis xyz=\"1 0 0\"/>",
        "<joint name=\"LF_HAA\" type=\"revolute\">\n    <origin xyz=\"0.2407 0.051 0\" rpy=\"0 0 0\"/>\n    <parent link=\"trunk\"/>\n    <child link=\"LF_hip\"/>\n    <axis xyz=\"0 0 1\"/>",
        1,
    );
    assert_ne!(axis, URDF);
    assert!(matches!(
        expect_error(&axis, "LF_HAA"),
        ModelError::UnsupportedJoint { .. }
    ));
    let limits = broken("effort=\"44.4\"", "effort=\"0\"");
    assert!(matches!(
        expect_error(&limits, "LF_KFE"),
        ModelError::BadLimit { .. }
    ));
}

#[test]
fn missing_belly_shell_mesh_is_reported() {
    let err = RobotModel::from_urdf_str(URDF, |name| Err(format!("no file {name}")))
        .expect_err("shell mesh missing");
    assert!(matches!(err, ModelError::BadShell { .. }));
    assert!(err.to_string().contains("belly_shell.obj"), "{err}");
    let flat = RobotModel::from_urdf_str(URDF, |_| {
        Ok(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n".to_vec())
    })
    .expect_err("a flat shell has no volume");
    assert!(matches!(flat, ModelError::BadShell { .. }), "{flat}");
}

#[test]
fn inverse_kinematics_recovers_forward_kinematics_over_each_workspace() {
    let model = RobotModel::aliengo().expect("model");
    for leg in Leg::ALL {
        let g = model.leg(leg);
        let mut checked = 0;
        for i in 0..9 {
            for j in 0..13 {
                for k in 0..9 {
                    let q = [
                        g.lower[0] + (g.upper[0] - g.lower[0]) * i as f64 / 8.0,
                        -1.6 + 3.2 * j as f64 / 12.0,
                        g.lower[2] + 0.02 + (g.upper[2] - g.lower[2] - 0.04) * k as f64 / 8.0,
                    ];
                    let p = g.foot_position(&q);
                    // The IK solves the branch with the foot below the hip flexion axis.
                    let local = p - g.hip_origin;
                    let (s1, c1) = q[0].sin_cos();
                    let pz = -s1 * local.y + c1 * local.z;
                    if pz > -0.02 {
                        continue;
                    }
                    let solved = g
                        .inverse(&p)
                        .unwrap_or_else(|e| panic!("{leg:?} {q:?}: {e:?}"));
                    let error = (0..3).map(|n| (solved[n] - q[n]).abs()).fold(0.0, f64::max);
                    assert!(error < 1e-7, "{leg:?}: IK({q:?}) = {solved:?}");
                    assert!((g.foot_position(&solved) - p).norm() < 1e-9);
                    checked += 1;
                }
            }
        }
        assert!(
            checked > 500,
            "{leg:?}: only {checked} grid points in the workspace"
        );
    }
}

#[test]
fn foot_jacobian_matches_finite_differences_on_every_leg() {
    let model = RobotModel::aliengo().expect("model");
    for leg in Leg::ALL {
        let g = model.leg(leg);
        for q in [[0.0, 0.9, -1.8], [0.4, -0.3, -0.9], [-0.6, 1.7, -2.5]] {
            let jac = g.foot_jacobian(&q);
            for j in 0..3 {
                let (mut plus, mut minus) = (q, q);
                plus[j] += 1e-6;
                minus[j] -= 1e-6;
                let fd = (g.foot_position(&plus) - g.foot_position(&minus)) / 2e-6;
                assert!(
                    (fd - jac.column(j)).norm() < 1e-8,
                    "{leg:?} {q:?} column {j}"
                );
            }
        }
    }
}

#[test]
fn shipped_aliengo_carries_the_identified_joint_losses() {
    let model = RobotModel::aliengo().expect("model");
    let d = model.joint_dynamics();
    let lf_haa = d[Leg::LF.joint_index(LegJoint::Haa)];
    assert_eq!(
        (lf_haa.armature, lf_haa.damping, lf_haa.friction),
        (0.00172, 0.275, 0.400)
    );
    let rh_haa = d[Leg::RH.joint_index(LegJoint::Haa)];
    assert_eq!(rh_haa.friction, 0.656);
    let lh_kfe = d[Leg::LH.joint_index(LegJoint::Kfe)];
    assert_eq!((lh_kfe.armature, lh_kfe.damping), (0.0144, 0.306));
    let ideal = model.with_actuators(ActuatorPreset::Ideal);
    assert!(
        ideal
            .joint_dynamics()
            .iter()
            .all(|j| *j == JointDynamics::IDEAL)
    );
    assert_eq!(
        model
            .with_actuators(ActuatorPreset::Identified)
            .joint_dynamics(),
        d
    );
}

#[test]
fn bad_joint_losses_are_rejected_naming_the_joint() {
    let line = r#"<dynamics damping="0.275" friction="0.4" armature="0.00172"/>"#;
    for (bad, attribute) in [
        (
            r#"<dynamics damping="-0.275" friction="0.4" armature="0.00172"/>"#,
            "damping",
        ),
        (
            r#"<dynamics damping="0.275" friction="-1" armature="0.00172"/>"#,
            "friction",
        ),
        (
            r#"<dynamics damping="0.275" friction="0.4" armature="NaN"/>"#,
            "armature",
        ),
        (
            r#"<dynamics damping="0.275" friction="0.4" armature="-0.1"/>"#,
            "armature",
        ),
    ] {
        let err = expect_error(&broken(line, bad), "LF_HAA");
        assert!(err.to_string().contains(attribute), "{err}");
    }
    // Absent figures are an ideal joint.
    let model = load(&broken(line, "")).expect("no dynamics is valid");
    assert_eq!(
        model.joint_dynamics()[Leg::LF.joint_index(LegJoint::Haa)],
        JointDynamics::IDEAL
    );
}

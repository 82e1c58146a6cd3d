//! Reading the joint actuators from the robot description: URDF's `<dynamics damping
//! friction>` through urdf-rs, and glissade's `armature` attribute on the same element
//! through quick-xml (urdf-rs does not read it); every figure checked, the errors naming
//! the joint and the attribute.

use crate::actuators::JointDynamics;
use crate::leg::{Leg, LegJoint, NUM_JOINTS, joint_name};
use crate::model_error::ModelError;
use crate::urdf_reading::find_joint;

/// The armature attribute of every joint's `<dynamics>` element, by joint name, as written
/// (urdf-rs reads only URDF's own `damping` and `friction`).
fn armature_attributes(text: &str) -> Result<Vec<(String, String)>, ModelError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut joint: Option<String> = None;
    let mut found = Vec::new();
    loop {
        let event = reader
            .read_event()
            .map_err(|e| ModelError::Parse(e.to_string()))?;
        match event {
            Event::Start(e) | Event::Empty(e) => {
                let attribute = |name: &str| -> Result<Option<String>, ModelError> {
                    match e.try_get_attribute(name) {
                        Ok(Some(a)) => a
                            .unescape_value()
                            .map(|v| Some(v.into_owned()))
                            .map_err(|err| ModelError::Parse(err.to_string())),
                        Ok(None) => Ok(None),
                        Err(err) => Err(ModelError::Parse(err.to_string())),
                    }
                };
                match e.local_name().as_ref() {
                    b"joint" => joint = attribute("name")?,
                    b"dynamics" => {
                        if let (Some(j), Some(value)) = (&joint, attribute("armature")?) {
                            found.push((j.clone(), value));
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) if e.local_name().as_ref() == b"joint" => joint = None,
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(found)
}

/// The actuator figures of the 12 actuated joints, canonical order: `damping` and
/// `friction` from URDF's `<dynamics>`, `armature` from glissade's attribute on it; absent
/// figures are zero, and negative or non-finite ones are rejected naming the joint.
pub(crate) fn read_joint_dynamics(
    robot: &urdf_rs::Robot,
    text: &str,
) -> Result<[JointDynamics; NUM_JOINTS], ModelError> {
    let armatures = armature_attributes(text)?;
    let mut out = [JointDynamics::IDEAL; NUM_JOINTS];
    for leg in Leg::ALL {
        for kind in LegJoint::ALL {
            let name = joint_name(leg, kind);
            let joint = find_joint(robot, &name)?;
            let check = |attribute: &'static str, value: String, unit: &'static str| {
                let parsed: Option<f64> = value.trim().parse().ok();
                match parsed {
                    Some(v) if v.is_finite() && v >= 0.0 => Ok(v),
                    _ => Err(ModelError::BadDynamics {
                        joint: name.clone(),
                        attribute,
                        value,
                        unit,
                    }),
                }
            };
            let (damping, friction) = joint
                .dynamics
                .as_ref()
                .map_or((0.0, 0.0), |d| (d.damping, d.friction));
            let armature = armatures
                .iter()
                .find(|(j, _)| *j == name)
                .map_or(Ok(0.0), |(_, v)| check("armature", v.clone(), "kg m^2"))?;
            out[leg.joint_index(kind)] = JointDynamics {
                armature,
                damping: check("damping", damping.to_string(), "N m s/rad")?,
                friction: check("friction", friction.to_string(), "N m")?,
            };
        }
    }
    Ok(out)
}

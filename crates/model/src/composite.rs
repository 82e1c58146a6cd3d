//! The whole robot as one rigid body at a given joint configuration: total mass, centre of
//! mass and inertia about it, in the base (trunk) frame. This is the single-rigid-body model
//! the walking MPC plans with.

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::leg::{Leg, LegJoint, NUM_JOINTS};
use crate::robot_model::{LinkInertia, RobotModel, SHELL_LINK, TRUNK_LINK};

/// Mass properties of the robot treated as one rigid body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeBody {
    /// Total mass, kg.
    pub mass: f64,
    /// Centre of mass in the base frame, m.
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, base axes, kg m^2.
    pub inertia: Matrix3<f64>,
}

/// Pose of every link frame of one leg in the base frame: hip, thigh, calf, foot.
pub fn leg_link_frames(
    model: &RobotModel,
    leg: Leg,
    q: &[f64; 3],
) -> [(Vector3<f64>, Rotation3<f64>); 4] {
    let g = model.leg(leg);
    let hip_rot = Rotation3::from_axis_angle(&Vector3::x_axis(), q[0]);
    let hip = (g.hip_origin, hip_rot);
    let thigh_rot = hip_rot * Rotation3::from_axis_angle(&Vector3::y_axis(), q[1]);
    let thigh = (
        g.hip_origin + hip_rot * Vector3::new(0.0, g.hip_offset_y, 0.0),
        thigh_rot,
    );
    let calf_rot = thigh_rot * Rotation3::from_axis_angle(&Vector3::y_axis(), q[2]);
    let calf = (
        thigh.0 + thigh_rot * Vector3::new(0.0, 0.0, -g.thigh_length),
        calf_rot,
    );
    let foot = (
        calf.0 + calf_rot * Vector3::new(0.0, 0.0, -g.calf_length),
        calf_rot,
    );
    [hip, thigh, calf, foot]
}

/// Mass properties of one link placed in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedLink {
    /// Which link: [`TRUNK_PART`] (trunk and belly shell), or `leg * 4 + part + 1` with part
    /// 0 hip, 1 thigh, 2 calf, 3 foot.
    pub part: usize,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the base frame, m.
    pub com: Vector3<f64>,
    /// Inertia about its own centre of mass, base axes, kg m^2.
    pub inertia: Matrix3<f64>,
}

/// Part index of the trunk (with the belly shell fixed to it).
pub const TRUNK_PART: usize = 0;

/// Every link with mass of `model` at joint angles `q`, in the base frame.
pub fn placed_links(model: &RobotModel, q: &[f64; NUM_JOINTS]) -> Vec<PlacedLink> {
    let find =
        |name: &str| -> Option<&LinkInertia> { model.links().iter().find(|l| l.name == name) };
    let mut parts = Vec::new();
    let mut add = |part: usize,
                   link: Option<&LinkInertia>,
                   origin: Vector3<f64>,
                   rotation: Rotation3<f64>| {
        if let Some(l) = link {
            let r = rotation.matrix();
            parts.push(PlacedLink {
                part,
                mass: l.mass,
                com: origin + r * l.com,
                inertia: r * l.inertia * r.transpose(),
            });
        }
    };
    add(
        TRUNK_PART,
        find(TRUNK_LINK),
        Vector3::zeros(),
        Rotation3::identity(),
    );
    add(
        TRUNK_PART,
        find(SHELL_LINK),
        model.shell_origin(),
        Rotation3::identity(),
    );
    for leg in Leg::ALL {
        let k = leg.joint_index(LegJoint::Haa);
        let frames = leg_link_frames(model, leg, &[q[k], q[k + 1], q[k + 2]]);
        for (p, (origin, rotation)) in frames.into_iter().enumerate() {
            add(
                1 + 4 * leg.index() + p,
                model.leg_part(leg, p),
                origin,
                rotation,
            );
        }
    }
    parts
}

/// The composite rigid body of `model` at joint angles `q` (canonical order).
pub fn composite_body(model: &RobotModel, q: &[f64; NUM_JOINTS]) -> CompositeBody {
    composite_of(&placed_links(model, q))
}

/// The composite rigid body of placed links.
pub fn composite_of(parts: &[PlacedLink]) -> CompositeBody {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let com = parts.iter().map(|p| p.mass * p.com).sum::<Vector3<f64>>() / mass;
    let mut inertia = Matrix3::zeros();
    for p in parts {
        let d = p.com - com;
        inertia +=
            p.inertia + p.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose());
    }
    CompositeBody { mass, com, inertia }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composite_mass_is_the_model_mass_and_feet_frames_match_the_kinematics() {
        let model = RobotModel::aliengo().expect("model");
        let mut q = [0.0; NUM_JOINTS];
        for leg in Leg::ALL {
            q[leg.joint_index(LegJoint::Hfe)] = 0.9;
            q[leg.joint_index(LegJoint::Kfe)] = -1.8;
        }
        let body = composite_body(&model, &q);
        assert!((body.mass - model.total_mass()).abs() < 1e-12);
        // Symmetric legs: the centre of mass sits near the trunk's own.
        assert!(body.com.norm() < 0.05, "{}", body.com);
        let e = body.inertia.symmetric_eigenvalues();
        assert!(e.iter().all(|&m| m > 0.0));
        let frames = leg_link_frames(&model, Leg::RH, &[0.2, 0.5, -1.1]);
        assert!((frames[3].0 - model.leg(Leg::RH).foot_position(&[0.2, 0.5, -1.1])).norm() < 1e-12);
    }
}

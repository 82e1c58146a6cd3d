//! A robot whose joints follow a prescribed trajectory exactly while its base is free in
//! six degrees of freedom, moved only by gravity and the contact forces on its links.
//!
//! The state is the centroidal momentum: the total linear momentum `P` and the angular
//! momentum `L` about the centre of mass. External forces change them (`P' = F + m g`,
//! `L' = sum (x - c) x F`, gravity exerting no moment about the centre of mass); the base
//! twist is then whatever twist, together with the prescribed joint velocities, carries
//! exactly that momentum:
//! `omega = I_c^-1 (L - L_joints)`, `v_com = P / m`.
//! This needs no joint accelerations and conserves momentum by construction, so a robot
//! lifted clear of everything moves its centre of mass on a parabola and keeps `L`, whatever
//! its legs do.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use glissade_model::composite::{
    PlacedLink, TRUNK_PART, composite_body, composite_of, leg_link_frames, placed_links,
};
use glissade_model::leg::{Leg, NUM_JOINTS};
use glissade_model::robot_model::RobotModel;

/// Number of link frames: the trunk and four parts (hip, thigh, calf, foot) per leg.
pub const LINK_FRAMES: usize = 17;

/// Pose of one link frame in the world (bed) frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkPose {
    /// Rotation from link to world.
    pub rotation: Rotation3<f64>,
    /// Origin, m.
    pub origin: Vector3<f64>,
}

/// Joint axes and origins of one leg, base frame: HAA, HFE, KFE.
#[derive(Clone, Copy, Debug, Default)]
struct LegAxes {
    axis: [Vector3<f64>; 3],
    origin: [Vector3<f64>; 3],
}

/// The free-base robot with prescribed joints.
#[derive(Clone, Debug)]
pub struct FloatingBase {
    model: RobotModel,
    mass: f64,
    /// Centre of mass, world, m.
    com: Vector3<f64>,
    /// Linear momentum, N s.
    momentum: Vector3<f64>,
    /// Angular momentum about the centre of mass, world, N m s.
    angular_momentum: Vector3<f64>,
    orientation: UnitQuaternion<f64>,
    q: [f64; NUM_JOINTS],
    qdot: [f64; NUM_JOINTS],
    // Derived from the above by `refresh`:
    base_position: Vector3<f64>,
    base_velocity: Vector3<f64>,
    base_spin: Vector3<f64>,
    com_local: Vector3<f64>,
    inertia_local_inverse: Matrix3<f64>,
    /// Linear and angular momentum of the joint motion with the base still, base axes.
    joint_momentum: (Vector3<f64>, Vector3<f64>),
    /// Leg link frames in the base frame (hip, thigh, calf, foot per leg).
    local_frames: [(Vector3<f64>, Rotation3<f64>); LINK_FRAMES - 1],
    axes: [LegAxes; 4],
    frames: [LinkPose; LINK_FRAMES],
}

impl FloatingBase {
    /// The robot with trunk origin at `position`, orientation `orientation`, joints at
    /// `q` moving at `qdot`, and the base at rest.
    pub fn at_rest(
        model: &RobotModel,
        position: Vector3<f64>,
        orientation: UnitQuaternion<f64>,
        q: [f64; NUM_JOINTS],
        qdot: [f64; NUM_JOINTS],
    ) -> Self {
        let mut base = Self {
            model: model.clone(),
            mass: model.total_mass(),
            com: Vector3::zeros(),
            momentum: Vector3::zeros(),
            angular_momentum: Vector3::zeros(),
            orientation,
            q,
            qdot,
            base_position: position,
            base_velocity: Vector3::zeros(),
            base_spin: Vector3::zeros(),
            com_local: Vector3::zeros(),
            inertia_local_inverse: Matrix3::zeros(),
            joint_momentum: (Vector3::zeros(), Vector3::zeros()),
            local_frames: [(Vector3::zeros(), Rotation3::identity()); LINK_FRAMES - 1],
            axes: [LegAxes::default(); 4],
            frames: [LinkPose {
                rotation: Rotation3::identity(),
                origin: Vector3::zeros(),
            }; LINK_FRAMES],
        };
        let com_local = composite_body(model, &q).com;
        base.com = position + orientation * com_local;
        let (p, l) = base.momentum_of(&Vector3::zeros(), &Vector3::zeros());
        base.momentum = p;
        base.angular_momentum = l;
        base.refresh_joints();
        base.refresh();
        base
    }

    /// Linear momentum and angular momentum about the centre of mass of the base twist
    /// (`v` of the trunk origin, `w`) with the current joints.
    fn momentum_of(&self, v: &Vector3<f64>, w: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.orientation;
        let links = placed_links(&self.model, &self.q);
        let axes = leg_axes(&self.model, &self.q);
        let com_local = links.iter().map(|l| l.mass * l.com).sum::<Vector3<f64>>() / self.mass;
        let (mut p, mut l) = (Vector3::zeros(), Vector3::zeros());
        for link in &links {
            let (spin_local, vel_local) = joint_motion(&axes, &self.qdot, link.part, &link.com);
            let lever = r * (link.com - com_local);
            let velocity = v + w.cross(&(r * link.com)) + r * vel_local;
            let spin = w + r * spin_local;
            let inertia = r.to_rotation_matrix().matrix()
                * link.inertia
                * r.to_rotation_matrix().matrix().transpose();
            p += link.mass * velocity;
            l += inertia * spin + link.mass * lever.cross(&velocity);
        }
        (p, l)
    }

    /// Recomputes what depends on the joints alone: link frames, joint axes, the composite
    /// body, and the momentum the joints carry with the base still (base axes).
    fn refresh_joints(&mut self) {
        let links: Vec<PlacedLink> = placed_links(&self.model, &self.q);
        self.axes = leg_axes(&self.model, &self.q);
        let body = composite_of(&links);
        let (mut p_j, mut l_j) = (Vector3::zeros(), Vector3::zeros());
        for link in &links {
            let (spin, vel) = joint_motion(&self.axes, &self.qdot, link.part, &link.com);
            p_j += link.mass * vel;
            l_j += link.inertia * spin + link.mass * (link.com - body.com).cross(&vel);
        }
        self.com_local = body.com;
        self.inertia_local_inverse = body.inertia.try_inverse().unwrap_or_else(Matrix3::zeros);
        self.joint_momentum = (p_j, l_j);
        for leg in Leg::ALL {
            let k = 3 * leg.index();
            let frames =
                leg_link_frames(&self.model, leg, &[self.q[k], self.q[k + 1], self.q[k + 2]]);
            for (part, frame) in frames.into_iter().enumerate() {
                self.local_frames[4 * leg.index() + part] = frame;
            }
        }
    }

    /// Recomputes the base pose and twist from the momentum state, the orientation and the
    /// joint terms of [`Self::refresh_joints`].
    fn refresh(&mut self) {
        let r = self.orientation.to_rotation_matrix();
        let (p_j, l_j) = self.joint_momentum;
        self.base_position = self.com - r * self.com_local;
        let local_l = r.inverse() * self.angular_momentum - l_j;
        self.base_spin = r * (self.inertia_local_inverse * local_l);
        let com_velocity = self.momentum / self.mass;
        self.base_velocity =
            com_velocity - self.base_spin.cross(&(r * self.com_local)) - r * (p_j / self.mass);
        self.frames[TRUNK_PART] = LinkPose {
            rotation: r,
            origin: self.base_position,
        };
        for (k, (origin, rotation)) in self.local_frames.iter().enumerate() {
            self.frames[1 + k] = LinkPose {
                rotation: r * rotation,
                origin: self.base_position + r * origin,
            };
        }
    }

    /// One step of `dt`: `force` (total contact force, world) and `moment` (contact moment
    /// about the centre of mass) act with `gravity`; the joints arrive at `q`, `qdot`.
    pub fn step(
        &mut self,
        dt: f64,
        force: &Vector3<f64>,
        moment: &Vector3<f64>,
        gravity: &Vector3<f64>,
        q: [f64; NUM_JOINTS],
        qdot: [f64; NUM_JOINTS],
    ) {
        self.momentum += dt * (force + self.mass * gravity);
        self.angular_momentum += dt * moment;
        self.q = q;
        self.qdot = qdot;
        // Spin for the new joints, then turn and move (semi-implicit Euler).
        self.refresh_joints();
        self.refresh();
        self.orientation = UnitQuaternion::from_scaled_axis(self.base_spin * dt) * self.orientation;
        self.com += dt * self.momentum / self.mass;
        self.refresh();
    }

    /// Total mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Centre of mass, world, m.
    pub fn com(&self) -> Vector3<f64> {
        self.com
    }

    /// Linear momentum, N s.
    pub fn momentum(&self) -> Vector3<f64> {
        self.momentum
    }

    /// Angular momentum about the centre of mass, N m s.
    pub fn angular_momentum(&self) -> Vector3<f64> {
        self.angular_momentum
    }

    /// Trunk origin, world, m.
    pub fn base_position(&self) -> Vector3<f64> {
        self.base_position
    }

    /// Trunk orientation (trunk to world).
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.orientation
    }

    /// Velocity of the trunk origin, world, m/s.
    pub fn base_velocity(&self) -> Vector3<f64> {
        self.base_velocity
    }

    /// Angular velocity of the trunk, world, rad/s.
    pub fn base_spin(&self) -> Vector3<f64> {
        self.base_spin
    }

    /// Joint angles now, rad.
    pub fn q(&self) -> &[f64; NUM_JOINTS] {
        &self.q
    }

    /// Pose of link frame `part` (see [`PlacedLink::part`]).
    pub fn frame(&self, part: usize) -> LinkPose {
        self.frames[part]
    }

    /// Velocity of the world point `x` carried by link `part`, and the link's angular
    /// velocity, world.
    pub fn point_velocity(&self, part: usize, x: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.orientation;
        let local = r.inverse() * (x - self.base_position);
        let (spin_local, vel_local) = joint_motion(&self.axes, &self.qdot, part, &local);
        (
            self.base_velocity + self.base_spin.cross(&(x - self.base_position)) + r * vel_local,
            self.base_spin + r * spin_local,
        )
    }

    /// Joint torques (canonical order) that a force `f` (world) at world point `x` on link
    /// `part` exerts, `tau_j = a_j . ((x - o_j) x f)`.
    pub fn generalised_force(
        &self,
        part: usize,
        x: &Vector3<f64>,
        f: &Vector3<f64>,
    ) -> [f64; NUM_JOINTS] {
        let mut tau = [0.0; NUM_JOINTS];
        if part == TRUNK_PART {
            return tau;
        }
        let leg = (part - 1) / 4;
        let link = (part - 1) % 4;
        let r = self.orientation.inverse();
        let (x, f) = (r * (x - self.base_position), r * f);
        let axes = &self.axes[leg];
        for j in 0..=link.min(2) {
            tau[3 * leg + j] = axes.axis[j].dot(&(x - axes.origin[j]).cross(&f));
        }
        tau
    }
}

/// Joint axes and origins of every leg at `q`, base frame.
fn leg_axes(model: &RobotModel, q: &[f64; NUM_JOINTS]) -> [LegAxes; 4] {
    std::array::from_fn(|l| {
        let leg = Leg::ALL[l];
        let k = 3 * l;
        let frames = leg_link_frames(model, leg, &[q[k], q[k + 1], q[k + 2]]);
        LegAxes {
            axis: [
                Vector3::x(),
                frames[1].1 * Vector3::y(),
                frames[2].1 * Vector3::y(),
            ],
            origin: [frames[0].0, frames[1].0, frames[2].0],
        }
    })
}

/// Angular velocity of link `part` and velocity of its (base-frame) point `x` caused by the
/// joint velocities alone, base frame.
fn joint_motion(
    axes: &[LegAxes; 4],
    qdot: &[f64; NUM_JOINTS],
    part: usize,
    x: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    if part == TRUNK_PART {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let leg = (part - 1) / 4;
    let link = (part - 1) % 4;
    let a = &axes[leg];
    let (mut spin, mut vel) = (Vector3::zeros(), Vector3::zeros());
    for j in 0..=link.min(2) {
        let w = qdot[3 * leg + j] * a.axis[j];
        spin += w;
        vel += w.cross(&(x - a.origin[j]));
    }
    (spin, vel)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crouch() -> [f64; NUM_JOINTS] {
        std::array::from_fn(|i| [0.1, 0.8, -1.6][i % 3])
    }

    #[test]
    fn base_twist_reproduces_the_momentum_it_came_from() {
        let model = RobotModel::aliengo().expect("model");
        let qdot: [f64; NUM_JOINTS] = std::array::from_fn(|i| 0.3 * (i as f64 - 5.0));
        let mut base = FloatingBase::at_rest(
            &model,
            Vector3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
            crouch(),
            qdot,
        );
        // A base at rest with moving legs carries the legs' momentum.
        assert!(base.base_velocity.norm() < 1e-12 && base.base_spin.norm() < 1e-12);
        base.momentum = Vector3::new(1.0, -2.0, 0.5);
        base.angular_momentum = Vector3::new(0.3, 0.1, -0.2);
        base.refresh();
        let (p, l) = base.momentum_of(&base.base_velocity, &base.base_spin);
        assert!((p - base.momentum).norm() < 1e-10, "{p}");
        assert!((l - base.angular_momentum).norm() < 1e-10, "{l}");
    }

    #[test]
    fn point_velocity_is_the_derivative_of_the_link_pose() {
        let model = RobotModel::aliengo().expect("model");
        let qdot: [f64; NUM_JOINTS] = std::array::from_fn(|i| 0.5 - 0.1 * i as f64);
        let q0 = crouch();
        let mut base = FloatingBase::at_rest(
            &model,
            Vector3::zeros(),
            UnitQuaternion::identity(),
            q0,
            qdot,
        );
        base.momentum = Vector3::new(3.0, 1.0, -1.0);
        base.angular_momentum = Vector3::new(0.2, -0.4, 0.1);
        base.refresh();
        let part = 1 + 4 * 2 + 2; // LH calf
        let before = base.frame(part);
        let local = Vector3::new(0.01, 0.0, -0.2);
        let x0 = before.origin + before.rotation * local;
        let (v, _) = base.point_velocity(part, &x0);
        let h = 1e-6;
        let q1: [f64; NUM_JOINTS] = std::array::from_fn(|i| q0[i] + h * qdot[i]);
        base.step(
            h,
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Vector3::zeros(),
            q1,
            qdot,
        );
        let after = base.frame(part);
        let x1 = after.origin + after.rotation * local;
        let fd = (x1 - x0) / h;
        assert!((fd - v).norm() < 1e-4 * v.norm().max(1.0), "fd {fd} vs {v}");
    }
}

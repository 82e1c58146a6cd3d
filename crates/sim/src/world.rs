//! The rapier world of one run: ramp or course, gravity, ground friction and the Aliengo
//! multibody.
//!
//! A step is three named stages, in the order MuJoCo's `mj_step1` / control / `mj_step2`
//! use: the controller reads [`World::observe`], hands torques to [`World::apply`], and
//! [`World::step`] applies them as pure joint torques, integrates, and updates the sensors.
//! A new `World` is built for every run; nothing carries over.

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d::prelude::*;

use crate::actuators::{apply_joint_torque, set_actuator};
use crate::contact_forces::ground_force_on;
use crate::convert::{quat_to_na, to_na};
use crate::friction::GroundFriction;
use crate::ground::RampPhysics;
use crate::robot_assembly::{RobotHandles, insert_robot};
use glissade_model::course::Course;
use glissade_model::leg::{Leg, NUM_JOINTS};
use glissade_model::observation::{BaseState, Contact, Imu, JointState, JointTorques, Observation};
use glissade_model::ramp::Ramp;
use glissade_model::robot_model::RobotModel;
use glissade_model::scenario::Scenario;
use glissade_model::start_state::StartState;
use glissade_model::{JointDynamics, TerrainKind};

mod regolith_contact;

use regolith_contact::RegolithGround;

/// Why a world could not be built.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The start state is not finite (joint angles outside the limits are clamped instead).
    #[error("start state: {0}")]
    BadStart(String),
    /// The robot description did not produce the expected rapier objects.
    #[error("robot description could not be turned into a multibody: {0}")]
    Assembly(String),
}

/// One simulated run.
pub struct World {
    physics: PhysicsWorld,
    friction: GroundFriction,
    robot: RobotHandles,
    ramp: Ramp,
    ground: ColliderHandle,
    gravity: Vector3<f64>,
    dt: f64,
    time: f64,
    effort_limits: [f64; NUM_JOINTS],
    actuators: [JointDynamics; NUM_JOINTS],
    applied: [f64; NUM_JOINTS],
    base_velocity_before: Vector3<f64>,
    base_acceleration: Vector3<f64>,
    feet: [Contact; 4],
    belly: Contact,
    /// The deformable ground, when the scenario's terrain is regolith.
    regolith: Option<RegolithGround>,
}

impl World {
    /// Builds the ramp world of `scenario` with the robot of `model` at `start`.
    pub fn new(
        model: &RobotModel,
        scenario: &Scenario,
        start: &StartState,
    ) -> Result<Self, WorldError> {
        let empty = RampPhysics::new(scenario);
        let ramp = empty.ramp;
        Self::build(model, scenario, empty, start, &Vector3::zeros(), &ramp)
    }

    /// Builds a world whose ground is `course`, with the gravity, friction and integration
    /// settings of `scenario` (its slope and ramp length are not used), and the robot of
    /// `model` at `start`, read in the course's local surface frame `arclength` m along its
    /// path (x downhill along the surface, z along its normal). [`World::ramp`] is then the
    /// course's tangent plane at that point.
    pub fn on_course(
        model: &RobotModel,
        scenario: &Scenario,
        course: &Course,
        arclength: f64,
        start: &StartState,
    ) -> Result<Self, WorldError> {
        if scenario.terrain() != TerrainKind::Rigid {
            return Err(WorldError::BadStart(
                "a course is rigid ground: regolith is laid over ramps only".into(),
            ));
        }
        let empty = RampPhysics::on_course(scenario, course, arclength);
        let ramp = empty.ramp;
        let origin = course.at(arclength).position;
        Self::build(model, scenario, empty, start, &origin, &ramp)
    }

    /// The world of `empty` with the robot placed at `start`, read in the frame of `frame`
    /// moved to `origin`.
    fn build(
        model: &RobotModel,
        scenario: &Scenario,
        mut empty: RampPhysics,
        start: &StartState,
        origin: &Vector3<f64>,
        frame: &Ramp,
    ) -> Result<Self, WorldError> {
        check_start(start)?;
        let robot = insert_robot(&mut empty.physics, model)?;
        let friction = empty.friction(scenario, robot.torso.clone());
        let RampPhysics {
            mut physics,
            ground,
            ramp,
        } = empty;
        let regolith = match scenario.terrain() {
            TerrainKind::Rigid => None,
            TerrainKind::Regolith => {
                // The soil carries the robot: the rigid ramp touches nothing.
                if let Some(collider) = physics.colliders.get_mut(ground) {
                    collider.set_collision_groups(InteractionGroups::none());
                }
                Some(RegolithGround::new(scenario, &ramp, model)?)
            }
        };
        let gravity = Vector3::new(0.0, 0.0, -scenario.gravity());
        let mut world = Self {
            physics,
            friction,
            robot,
            ramp,
            ground,
            gravity,
            dt: scenario.time_step(),
            time: 0.0,
            effort_limits: *model.effort_limits(),
            actuators: model.actuator_dynamics(scenario.actuators()),
            applied: [0.0; NUM_JOINTS],
            base_velocity_before: Vector3::zeros(),
            base_acceleration: Vector3::zeros(),
            feet: [Contact::default(); 4],
            belly: Contact::default(),
            regolith,
        };
        let base_position = origin + frame.to_world(&start.base_position);
        let base_orientation = frame.rotation() * start.base_orientation;
        world.place(
            &base_position,
            &base_orientation,
            &model.clamp_to_limits(&start.joint_positions),
        );
        world.set_base_velocity(&frame.to_world(&start.base_velocity));
        world.base_velocity_before = world.base_state().linear_velocity;
        Ok(world)
    }

    /// The ramp of this world (on a course: its tangent plane where the robot started).
    pub fn ramp(&self) -> &Ramp {
        &self.ramp
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Physics time step, s.
    pub fn time_step(&self) -> f64 {
        self.dt
    }

    /// Stores the torques for the next step, each clamped to its effort limit; non-finite
    /// torques are replaced by zero (the controller's failure is its own to report).
    pub fn apply(&mut self, torques: &JointTorques) {
        for (i, tau) in torques.0.iter().enumerate() {
            let limit = self.effort_limits[i];
            self.applied[i] = if tau.is_finite() {
                tau.clamp(-limit, limit)
            } else {
                0.0
            };
        }
    }

    /// The torques that the next (or the last) step applies, N m.
    pub fn applied_torques(&self) -> &[f64; NUM_JOINTS] {
        &self.applied
    }

    /// Advances the world by one time step.
    pub fn step(&mut self) {
        self.apply_joint_torques();
        self.apply_regolith();
        self.physics.step_with_events(&self.friction, &());
        self.time += self.dt;
        self.update_sensors();
    }

    /// What the robot senses now.
    pub fn observe(&self) -> Observation {
        let base = self.base_state();
        let rotation_inv = base.orientation.inverse();
        let imu = Imu {
            orientation: base.orientation,
            angular_velocity: rotation_inv * base.angular_velocity,
            linear_acceleration: rotation_inv * (self.base_acceleration - self.gravity),
        };
        Observation {
            time: self.time,
            joints: self.joint_state(),
            imu,
            feet: self.feet,
            belly: self.belly,
            base,
        }
    }

    /// Kinetic energy of the whole robot, J: its links, plus its geared rotors
    /// (`I_a qdot^2 / 2` per joint, the armature's share).
    pub fn kinetic_energy(&self) -> f64 {
        let joints = self.joint_state();
        let rotors: f64 = (0..NUM_JOINTS)
            .map(|i| 0.5 * self.actuators[i].armature * joints.qdot[i].powi(2))
            .sum();
        rotors
            + self
                .robot
                .bodies
                .iter()
                .map(|&h| {
                    let rb = &self.physics.bodies[h];
                    let (v, w) = self.link_twist(h);
                    let local = &rb.mass_properties().local_mprops;
                    let principal =
                        quat_to_na(rb.position().rotation * local.principal_inertia_local_frame);
                    let w_principal = principal.inverse() * w;
                    let moments = to_na(local.principal_inertia());
                    let rotational: f64 = (0..3).map(|i| moments[i] * w_principal[i].powi(2)).sum();
                    0.5 * rb.mass() as f64 * v.norm_squared() + 0.5 * rotational
                })
                .sum::<f64>()
    }

    /// Gravitational potential energy of the whole robot relative to z = 0, J.
    pub fn potential_energy(&self) -> f64 {
        self.robot
            .bodies
            .iter()
            .map(|&h| {
                let rb = &self.physics.bodies[h];
                -(rb.mass() as f64) * self.gravity.dot(&to_na(rb.center_of_mass()))
            })
            .sum()
    }

    /// Total mass of the simulated robot, kg.
    pub fn robot_mass(&self) -> f64 {
        self.robot
            .bodies
            .iter()
            .map(|&h| self.physics.bodies[h].mass() as f64)
            .sum()
    }

    /// World-frame centre of mass of the whole robot, m.
    pub fn robot_center_of_mass(&self) -> Vector3<f64> {
        let mut sum = Vector3::zeros();
        for &h in &self.robot.bodies {
            let rb = &self.physics.bodies[h];
            sum += rb.mass() as f64 * to_na(rb.center_of_mass());
        }
        sum / self.robot_mass()
    }

    fn multibody(&self) -> &Multibody {
        self.physics
            .multibody_joints
            .get_multibody(self.robot.multibody)
            .expect("robot multibody exists")
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        self.physics
            .multibody_joints
            .get_multibody_mut(self.robot.multibody)
            .expect("robot multibody exists")
    }

    /// Puts the trunk at `position`/`orientation` and the joints at `q`, before the first step.
    /// The multibody root starts at the identity and every joint at 0 (which is outside the
    /// Aliengo knee range): both are moved by one generalized displacement.
    fn place(
        &mut self,
        position: &Vector3<f64>,
        orientation: &UnitQuaternion<f64>,
        q: &[f64; NUM_JOINTS],
    ) {
        let joint_links = self.robot.joint_links;
        let actuators = self.actuators;
        let mb = self.multibody_mut();
        let mut displacement = vec![0.0; mb.ndofs()];
        let root_coords = mb.root().joint().coords();
        let rotation = orientation.scaled_axis();
        for k in 0..3 {
            displacement[k] = position[k] as Real - root_coords[k];
            displacement[3 + k] = rotation[k] as Real;
        }
        for (i, &link_id) in joint_links.iter().enumerate() {
            let link = mb.link(link_id).expect("joint link exists");
            let current = link.joint().coords()[3];
            displacement[link.assembly_id()] = q[i] as Real - current;
        }
        mb.apply_displacements(&displacement);
        // The loader's default damping (0.1 N m s/rad on every angular DoF, the floating base
        // included) is not part of the Aliengo description: the base has none, and each joint
        // gets its actuator's figures, all three implicit in rapier's multibody (armature on
        // the mass matrix's diagonal, damping as `b dt` on it, dry friction as a bounded
        // velocity constraint that holds the joint up to F_s: MuJoCo's `frictionloss`).
        mb.damping_mut().fill(0.0);
        for (i, &link_id) in joint_links.iter().enumerate() {
            let dof = mb.link(link_id).expect("joint link exists").assembly_id();
            set_actuator(mb, dof, &actuators[i]);
        }
        let bodies = &mut self.physics.bodies;
        let mb = self
            .physics
            .multibody_joints
            .get_multibody_mut(self.robot.multibody)
            .expect("robot multibody exists");
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);
        for &h in &self.robot.bodies {
            let colliders = &self.physics.colliders;
            self.physics.bodies[h].recompute_mass_properties_from_colliders(colliders);
        }
    }

    fn set_base_velocity(&mut self, velocity: &Vector3<f64>) {
        let mut v = self.multibody_mut().generalized_velocity_mut();
        v.fill(0.0);
        v[0] = velocity.x as Real;
        v[1] = velocity.y as Real;
        v[2] = velocity.z as Real;
    }

    fn apply_joint_torques(&mut self) {
        for &h in &self.robot.bodies {
            let rb = &mut self.physics.bodies[h];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        let Some(mb) = self
            .physics
            .multibody_joints
            .get_multibody(self.robot.multibody)
        else {
            return;
        };
        for i in 0..NUM_JOINTS {
            // The URDF axis is the X axis of the joint frame attached to the child link.
            apply_joint_torque(
                &mut self.physics.bodies,
                mb,
                self.robot.joint_links[i],
                self.robot.joint_bodies[i],
                self.applied[i],
            );
        }
    }

    fn update_sensors(&mut self) {
        let velocity = self.base_state().linear_velocity;
        self.base_acceleration = (velocity - self.base_velocity_before) / self.dt;
        self.base_velocity_before = velocity;
        if self.regolith.is_some() {
            // The feet's and belly's contacts are the soil's, set with its forces.
            return;
        }
        let np = &self.physics.narrow_phase;
        for leg in Leg::ALL {
            let (force, loaded) =
                ground_force_on(np, self.ground, &[self.robot.feet[leg.index()]], self.dt);
            self.feet[leg.index()] = Contact {
                in_contact: loaded,
                force,
            };
        }
        let (force, loaded) = ground_force_on(np, self.ground, &self.robot.torso, self.dt);
        self.belly = Contact {
            in_contact: loaded,
            force,
        };
    }

    fn joint_state(&self) -> JointState {
        let mb = self.multibody();
        let mut state = JointState {
            tau: self.applied,
            ..JointState::default()
        };
        for (i, &link_id) in self.robot.joint_links.iter().enumerate() {
            let link = mb.link(link_id).expect("joint link exists");
            state.q[i] = link.joint().coords()[3] as f64;
            state.qdot[i] = mb.joint_velocity(link)[0] as f64;
            let actuator = &self.actuators[i];
            state.tau_damping[i] = -actuator.damping * state.qdot[i];
            let slip = JointDynamics::slip_sign(state.qdot[i]);
            state.tau_friction[i] = if slip != 0.0 {
                -actuator.friction * slip
            } else {
                -self.applied[i].clamp(-actuator.friction, actuator.friction)
            };
        }
        state
    }

    /// Trunk pose and twist. Rapier's generalized root velocity is that of the trunk's centre
    /// of mass (link body velocities lag one substep, so they are not used).
    fn base_state(&self) -> BaseState {
        let mb = self.multibody();
        let root = mb.root();
        let trunk_pose = root.local_to_world();
        let v = mb.generalized_velocity();
        let v_com = Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        let omega = Vector3::new(v[3] as f64, v[4] as f64, v[5] as f64);
        let origin = to_na(trunk_pose.translation);
        let com = to_na(
            trunk_pose
                * self.physics.bodies[self.robot.trunk]
                    .mass_properties()
                    .local_mprops
                    .local_com,
        );
        BaseState {
            position: origin,
            orientation: quat_to_na(trunk_pose.rotation),
            linear_velocity: v_com + omega.cross(&(origin - com)),
            angular_velocity: omega,
        }
    }

    /// Centre-of-mass velocity and angular velocity of a robot body, from the generalized
    /// velocity (the link body's own velocity lags a substep).
    fn link_twist(&self, body: RigidBodyHandle) -> (Vector3<f64>, Vector3<f64>) {
        let mb = self.multibody();
        let Some(link_id) = self
            .physics
            .multibody_joints
            .rigid_body_link(body)
            .map(|l| l.id)
        else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        let vel = mb.body_jacobian(link_id) * mb.generalized_velocity();
        let f = |i: usize| vel[i] as f64;
        (
            Vector3::new(f(0), f(1), f(2)),
            Vector3::new(f(3), f(4), f(5)),
        )
    }
}

fn check_start(start: &StartState) -> Result<(), WorldError> {
    let finite = start.base_position.iter().all(|v| v.is_finite())
        && start.base_velocity.iter().all(|v| v.is_finite())
        && start.base_orientation.coords.iter().all(|v| v.is_finite())
        && start.joint_positions.iter().all(|v| v.is_finite());
    if !finite {
        return Err(WorldError::BadStart(
            "every coordinate must be finite".into(),
        ));
    }
    Ok(())
}

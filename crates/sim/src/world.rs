//! The rapier world of one run: ramp, gravity, ground friction and the Aliengo multibody.
//!
//! A step is three named stages, in the order MuJoCo's `mj_step1` / control / `mj_step2`
//! use: the controller reads [`World::observe`], hands torques to [`World::apply`], and
//! [`World::step`] applies them as pure joint torques, integrates, and updates the sensors.
//! A new `World` is built for every run; nothing carries over.

use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use crate::contact_forces::ground_force_on;
use crate::convert::{quat_to_na, to_na, to_rapier};
use crate::friction::GroundFriction;
use crate::ground::insert_ramp;
use crate::leg::{Leg, LegJoint, NUM_JOINTS, joint_name};
use crate::observation::{BaseState, Contact, Imu, JointState, JointTorques, Observation};
use crate::ramp::Ramp;
use crate::robot_model::{RobotModel, SHELL_LINK, TRUNK_LINK};
use crate::scenario::Scenario;
use crate::start_state::StartState;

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

/// Rapier handles of the robot's parts.
#[derive(Debug)]
struct RobotHandles {
    multibody: MultibodyIndex,
    /// Multibody link id of the child link of each actuated joint.
    joint_links: [usize; NUM_JOINTS],
    /// Parent and child bodies of each actuated joint.
    joint_bodies: [(RigidBodyHandle, RigidBodyHandle); NUM_JOINTS],
    trunk: RigidBodyHandle,
    bodies: Vec<RigidBodyHandle>,
    feet: [ColliderHandle; 4],
    /// Colliders of each leg except its foot (hip, thigh, calf).
    torso: Vec<ColliderHandle>,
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
    applied: [f64; NUM_JOINTS],
    base_velocity_before: Vector3<f64>,
    base_acceleration: Vector3<f64>,
    feet: [Contact; 4],
    belly: Contact,
}

impl World {
    /// Builds the ramp world of `scenario` with the robot of `model` at `start`.
    pub fn new(
        model: &RobotModel,
        scenario: &Scenario,
        start: &StartState,
    ) -> Result<Self, WorldError> {
        check_start(start)?;
        let ramp = Ramp::new(scenario.slope_rad(), scenario.config().ramp_length_m);
        let mut physics = PhysicsWorld::new();
        let gravity = Vector3::new(0.0, 0.0, -scenario.gravity());
        physics.gravity = to_rapier(&gravity);
        physics.integration_parameters.dt = scenario.time_step() as Real;
        physics.integration_parameters.num_solver_iterations = scenario.config().substeps;

        let ground = insert_ramp(&mut physics, &ramp);
        let robot = insert_robot(&mut physics, model)?;
        let friction = GroundFriction {
            ground,
            torso: robot.torso.clone(),
            mu_s: scenario.mu_s() as Real,
            mu_d: scenario.mu_d() as Real,
            foot: scenario.config().foot_friction as Real,
            slip_threshold: scenario.config().slip_threshold_mps as Real,
        };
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
            applied: [0.0; NUM_JOINTS],
            base_velocity_before: Vector3::zeros(),
            base_acceleration: Vector3::zeros(),
            feet: [Contact::default(); 4],
            belly: Contact::default(),
        };
        let base_position = ramp.to_world(&start.base_position);
        let base_orientation = ramp.rotation() * start.base_orientation;
        world.place(
            &base_position,
            &base_orientation,
            &model.clamp_to_limits(&start.joint_positions),
        );
        world.set_base_velocity(&ramp.to_world(&start.base_velocity));
        world.base_velocity_before = world.base_state().linear_velocity;
        Ok(world)
    }

    /// The ramp of this world.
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

    /// Kinetic energy of the whole robot, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.robot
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
            .sum()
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
        // included) is not part of the Aliengo description: its joints have zero damping.
        mb.damping_mut().fill(0.0);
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
        for i in 0..NUM_JOINTS {
            let link_id = self.robot.joint_links[i];
            let mb = self.multibody();
            let link = mb.link(link_id).expect("joint link exists");
            // The URDF axis is the X axis of the joint frame attached to the child link.
            let axis_child = link.joint().data.local_frame2.rotation * Vector::X;
            let axis = link.local_to_world().rotation * axis_child;
            let torque = axis * self.applied[i] as Real;
            let (parent, child) = self.robot.joint_bodies[i];
            self.physics.bodies[child].add_torque(torque, true);
            self.physics.bodies[parent].add_torque(-torque, true);
        }
    }

    fn update_sensors(&mut self) {
        let velocity = self.base_state().linear_velocity;
        self.base_acceleration = (velocity - self.base_velocity_before) / self.dt;
        self.base_velocity_before = velocity;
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

fn insert_robot(
    physics: &mut PhysicsWorld,
    model: &RobotModel,
) -> Result<RobotHandles, WorldError> {
    let options = UrdfLoaderOptions {
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        collider_blueprint: ColliderBuilder::default().density(0.0).restitution(0.0),
        ..UrdfLoaderOptions::default()
    };
    let description = model.description();
    let urdf_robot = UrdfRobot::from_robot(description, options, Path::new("."));
    let link_names: Vec<String> = urdf_robot
        .links
        .iter()
        .map(|l| description.links[l.urdf_link_index].name.clone())
        .collect();
    let joint_info: Vec<(String, usize, usize)> = urdf_robot
        .joints
        .iter()
        .map(|j| {
            (
                description.joints[j.urdf_joint_index].name.clone(),
                j.link1,
                j.link2,
            )
        })
        .collect();
    let handles = urdf_robot.insert_using_multibody_joints(
        &mut physics.bodies,
        &mut physics.colliders,
        &mut physics.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let body_of = |name: &str| -> Result<RigidBodyHandle, WorldError> {
        link_names
            .iter()
            .position(|n| n == name)
            .map(|i| handles.links[i].body)
            .ok_or_else(|| WorldError::Assembly(format!("link `{name}` was not created")))
    };
    let colliders_of = |name: &str| -> Result<Vec<ColliderHandle>, WorldError> {
        let i = link_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| WorldError::Assembly(format!("link `{name}` was not created")))?;
        Ok(handles.links[i]
            .colliders
            .iter()
            .map(|c| c.handle)
            .collect())
    };
    let trunk = body_of(TRUNK_LINK)?;
    let shell_body = body_of(SHELL_LINK)?;
    let hull: Vec<Vector> = model.shell_points().iter().map(to_rapier).collect();
    let shell_collider = ColliderBuilder::convex_hull(&hull)
        .ok_or_else(|| WorldError::Assembly("the belly shell hull could not be built".into()))?
        .density(0.0)
        .restitution(0.0)
        .build();
    let shell =
        physics
            .colliders
            .insert_with_parent(shell_collider, shell_body, &mut physics.bodies);
    let mut torso = colliders_of(TRUNK_LINK)?;
    torso.push(shell);

    let mut joint_links = [0usize; NUM_JOINTS];
    let mut joint_bodies = [(trunk, trunk); NUM_JOINTS];
    let multibody = physics
        .multibody_joints
        .rigid_body_link(trunk)
        .map(|l| l.multibody)
        .ok_or_else(|| WorldError::Assembly("the trunk is not part of a multibody".into()))?;
    for leg in Leg::ALL {
        for joint in LegJoint::ALL {
            let name = joint_name(leg, joint);
            let (_, link1, link2) = joint_info
                .iter()
                .find(|(n, _, _)| *n == name)
                .ok_or_else(|| WorldError::Assembly(format!("joint `{name}` was not created")))?;
            let (parent, child) = (handles.links[*link1].body, handles.links[*link2].body);
            let link_id = physics
                .multibody_joints
                .rigid_body_link(child)
                .map(|l| l.id)
                .ok_or_else(|| {
                    WorldError::Assembly(format!("joint `{name}` is not in the multibody"))
                })?;
            joint_links[leg.joint_index(joint)] = link_id;
            joint_bodies[leg.joint_index(joint)] = (parent, child);
        }
    }
    let mut feet = [shell; 4];
    for leg in Leg::ALL {
        let foot = colliders_of(&format!("{}_foot", leg.name()))?;
        feet[leg.index()] = *foot.first().ok_or_else(|| {
            WorldError::Assembly(format!("foot of {} has no collider", leg.name()))
        })?;
    }
    let bodies = handles.links.iter().map(|l| l.body).collect();
    Ok(RobotHandles {
        multibody,
        joint_links,
        joint_bodies,
        trunk,
        bodies,
        feet,
        torso,
    })
}

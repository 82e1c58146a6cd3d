//! The replay of a recorded joint trajectory on a granular bed: the robot's joints follow
//! the recording exactly, its base is free ([`FloatingBase`]), and its shell, legs and feet
//! ([`robot_bodies`]) push on the particles with the gravel-steel contact law while the
//! particles push back.
//!
//! Only the particles inside the robot's bounding box plus a margin move (the rest of the
//! bed stays where it settled); the region follows the robot. Forces on the robot are
//! averaged over each recorded sample interval (the DEM step is about ten times shorter)
//! and reported per sample: contact joint torques as an equivalent foot force (the force at
//! the foot that loads the leg's joints as all contacts on that leg together do:
//! `f = J^-T sum_k J_k^T f_k`), the shell force, and the base pose.

use nalgebra::{UnitQuaternion, Vector3};

use crate::bed::Bed;
use crate::contact_law::ContactLaw;
use crate::floating_base::FloatingBase;
use crate::robot_contacts::{Candidate, RobotLoad};
use crate::robot_shape::{RobotBody, ShapeError, robot_bodies};
use crate::system::{GranularSystem, Region};
use glissade_model::leg::{Leg, NUM_JOINTS};
use glissade_model::robot_model::RobotModel;

/// A recorded joint trajectory: samples in time order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointTrajectory {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Joint angles, rad.
    pub q: Vec<[f64; NUM_JOINTS]>,
    /// Joint velocities, rad/s.
    pub qdot: Vec<[f64; NUM_JOINTS]>,
}

impl JointTrajectory {
    /// Joint angles and velocities at `t` (linear between samples, held outside).
    pub fn at(&self, t: f64) -> ([f64; NUM_JOINTS], [f64; NUM_JOINTS]) {
        let n = self.time.len();
        if n == 0 {
            return ([0.0; NUM_JOINTS], [0.0; NUM_JOINTS]);
        }
        if t <= self.time[0] {
            return (self.q[0], self.qdot[0]);
        }
        if t >= self.time[n - 1] {
            return (self.q[n - 1], self.qdot[n - 1]);
        }
        let k = self.time.partition_point(|&s| s <= t).clamp(1, n - 1);
        let (t0, t1) = (self.time[k - 1], self.time[k]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        let mix = |a: &[f64; NUM_JOINTS], b: &[f64; NUM_JOINTS]| -> [f64; NUM_JOINTS] {
            std::array::from_fn(|i| a[i] + w * (b[i] - a[i]))
        };
        (
            mix(&self.q[k - 1], &self.q[k]),
            mix(&self.qdot[k - 1], &self.qdot[k]),
        )
    }
}

/// How the replay is set up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplaySettings {
    /// Time the robot lies on the bed with its joints held at the first sample before the
    /// trajectory starts, s.
    pub settle_time: f64,
    /// Trunk origin along the bed at the start, m from the upper wall.
    pub start_x: f64,
    /// Gap between the shell's lowest point and the bed surface at the start, m.
    pub drop_gap: f64,
    /// Margin of moving particles around the robot's bounding box, in particle diameters.
    pub active_margin_diameters: f64,
}

impl Default for ReplaySettings {
    fn default() -> Self {
        Self {
            settle_time: 1.0,
            start_x: 0.6,
            drop_gap: 0.001,
            active_margin_diameters: 2.0,
        }
    }
}

/// The robot's state and loads at one recorded sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplaySample {
    /// Trajectory time, s.
    pub time: f64,
    /// Joint angles, rad.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qdot: [f64; NUM_JOINTS],
    /// Equivalent ground force on each foot, trunk frame, N (mean over the interval).
    pub foot_force: [Vector3<f64>; 4],
    /// Force of the particles on the belly shell and trunk, bed frame, N (mean).
    pub torso_force: Vector3<f64>,
    /// Gravity in the trunk frame, m/s^2.
    pub gravity_base: Vector3<f64>,
    /// Trunk origin, bed frame, m.
    pub base_position: Vector3<f64>,
    /// Trunk orientation, trunk to bed frame.
    pub base_orientation: UnitQuaternion<f64>,
    /// Velocity of the trunk origin, bed frame, m/s.
    pub base_velocity: Vector3<f64>,
}

/// How a replay ended.
#[derive(Clone, Debug, PartialEq)]
pub enum ReplayEnd {
    /// The whole trajectory was replayed.
    Completed,
    /// The state became non-finite.
    Diverged(String),
    /// The trunk tipped over.
    Fell(String),
    /// The robot reached the bed's end wall or floor: the bed was too small.
    LeftTheBed(String),
}

/// Everything a replay produced.
#[derive(Clone, Debug)]
pub struct ReplayOutcome {
    /// One sample per trajectory sample.
    pub samples: Vec<ReplaySample>,
    /// How it ended.
    pub end: ReplayEnd,
    /// Smallest distance between the robot and the bed floor over the replay, m.
    pub min_floor_clearance: f64,
    /// Smallest distance between the robot and a side wall, m.
    pub min_side_clearance: f64,
    /// Sum over the steps of the moving particles.
    pub particle_steps: u64,
    /// Largest number of moving particles at once.
    pub max_active: usize,
}

/// The coupled robot and bed.
pub struct Replay<'a> {
    pub(crate) model: &'a RobotModel,
    pub(crate) system: GranularSystem,
    pub(crate) base: FloatingBase,
    pub(crate) bodies: Vec<RobotBody>,
    pub(crate) law: ContactLaw,
    /// Particles near each body, sorted, with their contact histories.
    pub(crate) candidates: Vec<Vec<Candidate>>,
    /// How far each body may have moved since its list was built, m.
    pub(crate) travel_since_build: Vec<f64>,
    pub(crate) rebuilds_at_build: u64,
    pub(crate) margin: f64,
    pub(crate) diameter: f64,
    /// Distance beyond contact at which a particle becomes a body's candidate, m.
    pub(crate) skin: f64,
}

impl<'a> Replay<'a> {
    /// The robot placed on `bed` in the pose of the trajectory's first sample, trunk level
    /// with the floor, `drop_gap` above the bed surface.
    pub fn new(
        model: &'a RobotModel,
        bed: &Bed,
        first_q: [f64; NUM_JOINTS],
        settings: &ReplaySettings,
        lift: f64,
    ) -> Result<Self, ShapeError> {
        let bodies = robot_bodies(model)?;
        // Sorted along x, the moving region is one contiguous index range (a bed that crept
        // while it settled on a slope is no longer quite in the order it was poured in).
        let particles = bed
            .particles
            .clone()
            .sorted_spatially(bed.spec.particle_diameter);
        let mut system = bed.spec.system(particles);
        let surface = bed.surface_height(settings.start_x, 0.0);
        let z = surface + model.shell_depth_below_trunk() + settings.drop_gap + lift;
        let bodies_count = bodies.len();
        let base = FloatingBase::at_rest(
            model,
            Vector3::new(settings.start_x, 0.0, z),
            UnitQuaternion::identity(),
            first_q,
            [0.0; NUM_JOINTS],
        );
        system.set_active_region(None);
        Ok(Self {
            model,
            law: bed.spec.steel_law(),
            system,
            base,
            bodies,
            candidates: vec![Vec::new(); bodies_count],
            travel_since_build: vec![f64::INFINITY; bodies_count],
            rebuilds_at_build: u64::MAX,
            margin: settings.active_margin_diameters * bed.spec.particle_diameter,
            diameter: bed.spec.particle_diameter,
            skin: 0.25 * bed.spec.particle_diameter,
        })
    }

    /// The robot's bounding box in the bed frame.
    fn robot_box(&self) -> Region {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for body in &self.bodies {
            let pose = self.base.frame(body.part);
            for k in 0..3 {
                let mut d = Vector3::zeros();
                d[k] = 1.0;
                hi[k] = hi[k].max(body.shape.support(&pose, &d));
                lo[k] = lo[k].min(-body.shape.support(&pose, &-d));
            }
        }
        Region { lo, hi }
    }

    /// The sample of trajectory row `k`: the state now and the robot's loads averaged over
    /// the `steps` DEM steps since the previous sample.
    fn sample(
        &self,
        trajectory: &JointTrajectory,
        k: usize,
        sum: &RobotLoad,
        steps: u32,
        gravity: &Vector3<f64>,
    ) -> ReplaySample {
        let scale = 1.0 / f64::from(steps.max(1));
        let rotation = self.base.orientation();
        let to_base = rotation.inverse();
        let mut foot_force = [Vector3::zeros(); 4];
        for leg in Leg::ALL {
            let j = 3 * leg.index();
            let q = [
                trajectory.q[k][j],
                trajectory.q[k][j + 1],
                trajectory.q[k][j + 2],
            ];
            let tau = Vector3::new(sum.joint[j], sum.joint[j + 1], sum.joint[j + 2]) * scale;
            let jt = self.model.leg(leg).foot_jacobian(&q).transpose();
            foot_force[leg.index()] = jt
                .try_inverse()
                .map_or_else(Vector3::zeros, |inv| inv * tau);
        }
        ReplaySample {
            time: trajectory.time[k],
            q: trajectory.q[k],
            qdot: trajectory.qdot[k],
            foot_force,
            torso_force: sum.torso * scale,
            gravity_base: to_base * gravity,
            base_position: self.base.base_position(),
            base_orientation: rotation,
            base_velocity: self.base.base_velocity(),
        }
    }

    /// The wall (or floor) the robot's box has come too close to: it must stay a margin
    /// away from the end and side walls and half a diameter above the floor, otherwise the
    /// bed was too small for the run.
    fn wall_reached(&self, bounds: &Region) -> Option<&'static str> {
        let width = self.system.container.width;
        let length = self.system.container.length;
        if bounds.hi.x + self.margin > length {
            Some("downhill end wall")
        } else if bounds.lo.x < self.margin {
            Some("uphill end wall")
        } else if bounds.hi.y.max(-bounds.lo.y) + self.margin > 0.5 * width {
            Some("side wall")
        } else if bounds.lo.z < 0.5 * self.diameter {
            Some("floor")
        } else {
            None
        }
    }

    /// Moves the moving region to the robot's box plus the margin, once the robot has used
    /// up half the margin, so that it changes (and the lists are rebuilt for it) rarely.
    fn follow_robot(&mut self, bounds: &Region, region: &mut Option<Region>) {
        let half = Vector3::repeat(0.5 * self.margin);
        let inside = region.is_some_and(|r: Region| {
            r.contains(&(bounds.lo - half)) && r.contains(&(bounds.hi + half))
        });
        if !inside {
            let m = Vector3::repeat(self.margin);
            *region = Some(Region {
                lo: Vector3::new(bounds.lo.x - m.x, bounds.lo.y - m.y, f64::NEG_INFINITY),
                hi: bounds.hi + m,
            });
            self.system.set_active_region(*region);
        }
    }

    /// How the replay fails at `clock`, if it does: a non-finite state, or a trunk tipped
    /// over.
    fn failure(&self, clock: f64) -> Option<ReplayEnd> {
        let state_ok = self.base.com().iter().all(|v| v.is_finite())
            && self.base.base_spin().iter().all(|v| v.is_finite());
        if !state_ok {
            return Some(ReplayEnd::Diverged(format!(
                "non-finite robot state at t = {clock:.3} s"
            )));
        }
        let up = self.base.orientation() * Vector3::z();
        (up.z < 0.5).then(|| {
            ReplayEnd::Fell(format!(
                "trunk tilted {:.0} degrees from the bed normal",
                up.z.clamp(-1.0, 1.0).acos().to_degrees()
            ))
        })
    }

    /// Runs the replay of `trajectory`; `progress` gets the fraction done now and then.
    ///
    /// Long on purpose: the coupled step loop (bounds, region, DEM stages, base, sampling) is one sequence per DEM step.
    pub fn run(
        mut self,
        trajectory: &JointTrajectory,
        settings: &ReplaySettings,
        progress: &mut dyn FnMut(f64),
    ) -> ReplayOutcome {
        let dt = self.system.dt;
        let g = self.system.gravity;
        let n = trajectory.time.len();
        let t0 = trajectory.time.first().copied().unwrap_or(0.0);
        let t_end = trajectory.time.last().copied().unwrap_or(0.0);
        let total = settings.settle_time + (t_end - t0);
        let mut outcome = ReplayOutcome {
            samples: Vec::with_capacity(n),
            end: ReplayEnd::Completed,
            min_floor_clearance: f64::INFINITY,
            min_side_clearance: f64::INFINITY,
            particle_steps: 0,
            max_active: 0,
        };
        let mut sum = RobotLoad::default();
        let mut sum_steps = 0u32;
        let mut next_sample = 0usize;
        let mut clock = 0.0;
        let width = self.system.container.width;
        let length = self.system.container.length;
        let mut last_report = 0.0;
        let mut region: Option<Region> = None;
        while next_sample < n {
            // Trajectory time of the state after this step.
            let t_next = t0 + (clock + dt - settings.settle_time);
            let (q, qdot) = if clock + dt < settings.settle_time {
                (trajectory.q[0], [0.0; NUM_JOINTS])
            } else {
                trajectory.at(t_next)
            };
            let bounds = self.robot_box();
            outcome.min_floor_clearance = outcome.min_floor_clearance.min(bounds.lo.z);
            outcome.min_side_clearance = outcome
                .min_side_clearance
                .min(0.5 * width - bounds.hi.y)
                .min(bounds.lo.y + 0.5 * width);
            if let Some(wall) = self.wall_reached(&bounds) {
                outcome.end = ReplayEnd::LeftTheBed(format!(
                    "at t = {clock:.2} s the robot reached the bed's {wall} (robot box x {:.3}..{:.3}, y {:.3}..{:.3} m in a {length} x {width} m bed, lowest point {:.4} m above the floor)",
                    bounds.lo.x, bounds.hi.x, bounds.lo.y, bounds.hi.y, bounds.lo.z
                ));
                break;
            }
            self.follow_robot(&bounds, &mut region);
            self.system.prepare();
            self.refresh_candidates(dt);
            self.system.compute_forces();
            let load = self.robot_contacts();
            self.system.integrate();
            self.base.step(dt, &load.force, &load.moment, &g, q, qdot);
            clock += dt;
            let active = self.system.active_count();
            outcome.particle_steps += active as u64;
            outcome.max_active = outcome.max_active.max(active);
            if clock >= settings.settle_time {
                sum.torso += load.torso;
                for (a, b) in sum.joint.iter_mut().zip(load.joint) {
                    *a += b;
                }
                sum_steps += 1;
            }
            if let Some(end) = self.failure(clock) {
                outcome.end = end;
                break;
            }
            while next_sample < n
                && clock >= settings.settle_time
                && t0 + clock - settings.settle_time + 0.5 * dt >= trajectory.time[next_sample]
            {
                let sample = self.sample(trajectory, next_sample, &sum, sum_steps, &g);
                outcome.samples.push(sample);
                sum = RobotLoad::default();
                sum_steps = 0;
                next_sample += 1;
            }
            if clock - last_report > 0.01 * total {
                last_report = clock;
                progress((clock / total).min(1.0));
            }
        }
        progress(1.0);
        outcome
    }

    /// The bed system (for inspection).
    pub fn system(&self) -> &GranularSystem {
        &self.system
    }
}

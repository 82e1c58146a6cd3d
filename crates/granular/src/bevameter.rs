//! A virtual bevameter on the DEM gravel: the two soil tests the Soil Contact Model's
//! parameters come from, run on a settled flat bed.
//!
//! - [`press`]: a rigid plate pushed straight down at a constant speed; the particles'
//!   normal force over the plate's area against its sinkage is the pressure-sinkage curve
//!   (Bekker's k and n).
//! - [`shear`]: the plate under a constant normal load (free to sink), then dragged across
//!   the bed at a constant speed; the tangential force over the area against the drag
//!   displacement is the shear curve (Mohr-Coulomb's friction and Janosi's K).
//!
//! The plate is a thick steel box with one surface pair for all its faces: the bed's
//! gravel-steel pair for the shell's interface, or the gravel-gravel pair for a plate
//! "coated with gravel", which shears the soil itself. Sinkage is measured from the bed's
//! surface under the plate (the mean of the highest particle tops over a grid of points on
//! its footprint) to the plate's bottom.

use nalgebra::{Rotation3, Vector3};
use rayon::prelude::*;

use crate::bed::Bed;
use crate::contact_law::{ContactHistory, ContactLaw, ContactState};
use crate::floating_base::LinkPose;
use crate::material::SurfacePair;
use crate::robot_shape::Shape;
use crate::system::GranularSystem;

/// Half height of the plate box, m: thick enough that no particle passes through it.
const PLATE_HALF_HEIGHT_M: f64 = 0.02;
/// Simulated time the bed rests before a test, s: a cached bed has no contact histories.
const REST_S: f64 = 0.05;
/// Simulated time the loaded plate settles before the drag starts, s.
const LOAD_SETTLE_S: f64 = 0.5;
/// Damping rate of the loaded plate's vertical motion about its own slow sinking, 1/s: it
/// keeps the plate from bouncing on the particles, and it damps only the motion faster than
/// [`SINKING_TIME_S`], so that a plate sinking steadily is held by the particles alone
/// (damping its whole velocity would carry part of the load).
const PLATE_DAMPING_PER_S: f64 = 60.0;
/// Time constant of the plate's mean sinking velocity, s.
const SINKING_TIME_S: f64 = 0.1;

/// The bevameter plate: its footprint and the surface pair of its faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    /// Length along the drag (bed x), m.
    pub length: f64,
    /// Width across it (bed y), m.
    pub width: f64,
    /// Friction, rolling resistance and restitution of the plate's contact with a particle.
    pub surface: SurfacePair,
}

impl Plate {
    /// Footprint area, m^2.
    pub fn area(&self) -> f64 {
        self.length * self.width
    }
}

/// One averaged sample of the pressing test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PressSample {
    /// Depth of the plate's bottom below the bed's surface, m.
    pub sinkage_m: f64,
    /// Normal force of the particles on the plate over its area, Pa.
    pub pressure_pa: f64,
}

/// One averaged sample of the shear test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearSample {
    /// Drag displacement since the drag started, m.
    pub displacement_m: f64,
    /// Tangential force of the particles against the drag over the plate's area, Pa.
    pub shear_pa: f64,
    /// Normal force of the particles over the area, Pa.
    pub normal_pa: f64,
    /// Depth of the plate's bottom below the bed's surface, m.
    pub sinkage_m: f64,
}

/// The plate in motion among the particles: its pose, velocity and the contact histories
/// of the particles it touches.
struct PlateBody {
    shape: Shape,
    half: Vector3<f64>,
    origin: Vector3<f64>,
    velocity: Vector3<f64>,
    law: ContactLaw,
    histories: Vec<ContactHistory>,
}

impl PlateBody {
    fn new(bed: &Bed, plate: &Plate, bottom_z: f64) -> Self {
        let half = Vector3::new(0.5 * plate.length, 0.5 * plate.width, PLATE_HALF_HEIGHT_M);
        Self {
            shape: Shape::Cuboid {
                centre: Vector3::zeros(),
                half,
            },
            half,
            origin: Vector3::new(0.5 * bed.spec.length, 0.0, bottom_z + half.z),
            velocity: Vector3::zeros(),
            law: ContactLaw::new(&bed.spec.gravel(), &bed.spec.steel(), plate.surface),
            histories: vec![ContactHistory::default(); bed.particles.len()],
        }
    }

    fn bottom_z(&self) -> f64 {
        self.origin.z - self.half.z
    }

    /// Adds the plate's contact forces to the particles of `sys` (after its own forces,
    /// before it integrates); returns the force of the particles on the plate, N.
    fn exchange(&mut self, sys: &mut GranularSystem) -> Vector3<f64> {
        let pose = LinkPose {
            rotation: Rotation3::identity(),
            origin: self.origin,
        };
        let (shape, half, origin, velocity, law, dt) = (
            &self.shape,
            self.half,
            self.origin,
            self.velocity,
            self.law,
            sys.dt,
        );
        let p = &sys.particles;
        let loads: Vec<(usize, Vector3<f64>, Vector3<f64>)> = self
            .histories
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .filter_map(|(i, history)| {
                let r = p.radius[i];
                let d = p.position[i] - origin;
                let far =
                    d.x.abs() > half.x + r || d.y.abs() > half.y + r || d.z.abs() > half.z + r;
                let touch = if far {
                    None
                } else {
                    shape.touch(&pose, &p.position[i], r)
                };
                let Some(touch) = touch else {
                    *history = ContactHistory::default();
                    return None;
                };
                let n = touch.normal;
                let arm = r - 0.5 * touch.overlap;
                let state = ContactState {
                    overlap: touch.overlap,
                    normal: n,
                    radius: r,
                    rolling_radius: arm,
                    mass: p.mass[i],
                    relative_velocity: p.velocity[i] + p.spin[i].cross(&(-arm * n)) - velocity,
                    relative_spin: p.spin[i],
                };
                let out = law.force(&state, history, dt);
                let torque = (-arm * n).cross(&out.tangential) + out.rolling_moment;
                Some((i, out.force, torque))
            })
            .collect();
        let mut on_plate = Vector3::zeros();
        for (i, force, torque) in loads {
            sys.add_load(i, force, torque);
            on_plate -= force;
        }
        on_plate
    }
}

/// The bed's surface height under the plate's footprint centred on the bed: the mean of
/// the highest particle tops over a 5 x 5 grid of points on it, m.
pub fn surface_under(bed: &Bed, plate: &Plate) -> f64 {
    let mut sum = 0.0;
    for i in 0..5 {
        for j in 0..5 {
            let x = 0.5 * bed.spec.length + plate.length * (i as f64 / 4.0 - 0.5);
            let y = plate.width * (j as f64 / 4.0 - 0.5);
            sum += bed.surface_height(x, y);
        }
    }
    sum / 25.0
}

/// A system of `bed`'s particles, rested for a moment so that its contacts have histories.
fn rested_system(bed: &Bed) -> GranularSystem {
    let mut sys = bed.spec.system(bed.particles.clone());
    sys.set_active_region(None);
    while sys.time < REST_S {
        sys.step();
    }
    sys
}

/// One step of `sys` with the plate among its particles; returns the force on the plate.
fn step_with(sys: &mut GranularSystem, plate: &mut PlateBody) -> Vector3<f64> {
    sys.prepare();
    sys.compute_forces();
    let force = plate.exchange(sys);
    sys.integrate();
    force
}

/// How far above the bed's surface the pressing starts, m: above the odd particle standing
/// proud of it, so that the first contact is in the curve.
const PRESS_START_ABOVE_M: f64 = 0.01;

/// Presses `plate` into the middle of `bed` at `speed` (m/s) from 1 cm above its surface
/// to `depth` below it; one sample per `resolution` (m) of travel, the force averaged over
/// it. `progress` gets the fraction done.
pub fn press(
    bed: &Bed,
    plate: &Plate,
    speed: f64,
    depth: f64,
    resolution: f64,
    progress: &mut dyn FnMut(f64),
) -> Vec<PressSample> {
    let surface = surface_under(bed, plate);
    let start = surface + PRESS_START_ABOVE_M;
    let mut sys = rested_system(bed);
    let mut body = PlateBody::new(bed, plate, start);
    body.velocity = Vector3::new(0.0, 0.0, -speed);
    let steps_per_sample = ((resolution / speed) / sys.dt).ceil().max(1.0) as usize;
    let total = ((start - (surface - depth)) / speed / sys.dt).ceil() as usize;
    let mut samples = Vec::new();
    let (mut sum, mut k) = (0.0, 0);
    for step in 0..total {
        let force = step_with(&mut sys, &mut body);
        body.origin += body.velocity * sys.dt;
        sum += force.z;
        k += 1;
        if k == steps_per_sample {
            samples.push(PressSample {
                sinkage_m: surface - body.bottom_z(),
                pressure_pa: sum / k as f64 / plate.area(),
            });
            (sum, k) = (0.0, 0);
            progress(step as f64 / total as f64);
        }
    }
    samples
}

/// Loads `plate` on the middle of `bed` with `normal_pressure` (Pa; the plate's weight
/// under the bed's gravity is the load, so it sinks freely), lets it settle, then drags it
/// along the bed at `speed` (m/s) over `distance` (m); one sample per `resolution` (m) of
/// drag, the forces averaged over it. `progress` gets the fraction done.
///
/// Long on purpose: the load, the settling and the drag, one sequence over one system.
pub fn shear(
    bed: &Bed,
    plate: &Plate,
    normal_pressure: f64,
    speed: f64,
    distance: f64,
    resolution: f64,
    progress: &mut dyn FnMut(f64),
) -> Vec<ShearSample> {
    let surface = surface_under(bed, plate);
    let mut sys = rested_system(bed);
    let mut body = PlateBody::new(bed, plate, surface + 0.002);
    let g = bed.spec.gravity_vector().norm();
    let load = normal_pressure * plate.area();
    let mass = load / g;
    let dt = sys.dt;
    // The plate's free vertical motion: m z'' = F_z - W - c (z' - <z'>).
    let mut sinking = 0.0;
    let mut fall = |body: &mut PlateBody, force_z: f64| {
        sinking += (body.velocity.z - sinking) * dt / SINKING_TIME_S;
        let accel = (force_z - load) / mass - PLATE_DAMPING_PER_S * (body.velocity.z - sinking);
        body.velocity.z += accel * dt;
        body.origin.z += body.velocity.z * dt;
    };
    let settle_steps = (LOAD_SETTLE_S / dt).ceil() as usize;
    let drag_steps = (distance / speed / dt).ceil() as usize;
    for _ in 0..settle_steps {
        let force = step_with(&mut sys, &mut body);
        fall(&mut body, force.z);
    }
    let start_x = body.origin.x;
    body.velocity.x = speed;
    let steps_per_sample = ((resolution / speed) / dt).ceil().max(1.0) as usize;
    let mut samples = Vec::new();
    let (mut fx, mut fz, mut k) = (0.0, 0.0, 0);
    for step in 0..drag_steps {
        let force = step_with(&mut sys, &mut body);
        fall(&mut body, force.z);
        body.origin.x += speed * dt;
        fx += -force.x;
        fz += force.z;
        k += 1;
        if k == steps_per_sample {
            samples.push(ShearSample {
                displacement_m: body.origin.x - start_x,
                shear_pa: fx / k as f64 / plate.area(),
                normal_pa: fz / k as f64 / plate.area(),
                sinkage_m: surface - body.bottom_z(),
            });
            (fx, fz, k) = (0.0, 0.0, 0);
            progress(step as f64 / drag_steps as f64);
        }
    }
    samples
}

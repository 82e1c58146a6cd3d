//! Granular beds: generated in a steel box on the ramp, settled under the given gravity, and
//! cached on disk keyed by every parameter that shapes them, so that repetitions and later
//! runs reuse the same bed.
//!
//! Generation: spheres of diameter `d (1 +- spread)` (seeded uniform draw) on a jittered
//! lattice filling the box to twice the target depth, poured under gravity tilted by the
//! slope (bed frame: x downhill, z normal to the floor) until the particles are at rest,
//! levelled at the target depth (particles whose top is above it are removed, like a
//! screeded bed), and settled again; every settling steps at [`SETTLING_STEP_FRACTION`] of
//! the Rayleigh step, coarser than the replays' step. A bed longer than its `tile_length`
//! is made of copies of a shorter settled tile end to end ([`crate::bed_tiles`]); a bed
//! with `wings` is that bed flanked by two copies of its interior ([`crate::bed_wings`]).

use std::path::PathBuf;

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::bed_tiles::{MIN_TILE_STRIPS, end_strip, make_tiled, tile_count};
use crate::bed_wings::{make_winged, period};
use crate::contact_law::ContactLaw;
use crate::container::Container;
use crate::material::{Material, SurfacePair};
use crate::particles::Particles;
use crate::system::GranularSystem;

/// The largest `time_step_fraction` [`BedSpec::validate`] allows.
pub const MAX_TIME_STEP_FRACTION: f64 = 0.4;

/// Fraction of the Rayleigh step at which a bed is poured and settled: the largest
/// allowed. How finely an impact is resolved matters to the robot's replay on the bed, which
/// steps at the spec's own `time_step_fraction`; the pour only has to come to rest, and a
/// bed at rest holds its weight at any stable step. At 0.4 a pour takes 0.63 of the steps
/// of the default 0.25, and the beds of the two are alike within what another seed changes
/// (README, "Bed").
pub const SETTLING_STEP_FRACTION: f64 = MAX_TIME_STEP_FRACTION;

/// Everything that determines a bed. Two equal specs give the same bed, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedSpec {
    /// Ramp inclination, degrees.
    pub slope_deg: f64,
    /// Gravity magnitude, m/s^2.
    pub gravity: f64,
    /// Inside length of the box along the slope, m.
    pub length: f64,
    /// Inside width of the settled bed, m (without its wings: see [`BedSpec::box_width`]).
    pub width: f64,
    /// Bed depth after levelling, m.
    pub depth: f64,
    /// Mean particle diameter, m.
    pub particle_diameter: f64,
    /// Relative half-width of the uniform diameter distribution.
    pub size_spread: f64,
    /// Young's modulus of the particles used in the simulation, Pa (steel is softened by
    /// the same factor relative to the real gravel's 29 GPa).
    pub youngs_modulus: f64,
    /// Time step as a fraction of the Rayleigh step of the smallest particle.
    pub time_step_fraction: f64,
    /// Seed of the size draw and the lattice jitter.
    pub seed: u64,
    /// Whether the settled bed is flanked on each side by a copy of its interior, the walls
    /// between them removed ([`crate::bed_wings`]). A file written without the field reads
    /// `false`, which is what it holds.
    #[serde(default)]
    pub wings: bool,
    /// The longest length along the slope settled at once, m: a longer bed is made of
    /// copies of a shorter settled tile end to end ([`crate::bed_tiles`]). `None` settles
    /// the whole length at once; a file written without the field reads `None`, which is
    /// what it holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tile_length: Option<f64>,
}

/// A bed parameter outside what the model supports.
#[derive(Debug, thiserror::Error)]
pub enum BedError {
    /// A parameter is out of range.
    #[error("granular bed: `{field}` = {value} is not allowed: {allowed}")]
    Invalid {
        /// Field name.
        field: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The cache could not be read or written.
    #[error("granular bed cache {path}: {message}")]
    Cache {
        /// The cache file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl Default for BedSpec {
    fn default() -> Self {
        Self {
            slope_deg: 5.0,
            gravity: 1.62,
            length: 6.5,
            width: 2.0,
            depth: 0.10,
            particle_diameter: 0.02,
            size_spread: 0.1,
            youngs_modulus: 29e6,
            time_step_fraction: 0.25,
            seed: 0,
            wings: false,
            tile_length: None,
        }
    }
}

impl BedSpec {
    /// Checks every field.
    ///
    /// One check per field, on purpose: each names its field and range.
    pub fn validate(&self) -> Result<(), BedError> {
        let check = |field: &'static str, value: f64, ok: bool, allowed: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(BedError::Invalid {
                    field,
                    value,
                    allowed,
                })
            }
        };
        let s = self;
        check(
            "slope_deg",
            s.slope_deg,
            (0.0..=30.0).contains(&s.slope_deg),
            "0 to 30 degrees (steel wall friction 0.45 holds the bed up to 24 degrees; beyond 30 it slides off)",
        )?;
        check(
            "gravity",
            s.gravity,
            s.gravity > 0.0 && s.gravity <= 30.0,
            "0 < g <= 30 m/s^2",
        )?;
        check(
            "particle_diameter",
            s.particle_diameter,
            (0.002..=0.1).contains(&s.particle_diameter),
            "2 mm to 100 mm",
        )?;
        check(
            "size_spread",
            s.size_spread,
            (0.0..0.5).contains(&s.size_spread),
            "0 <= spread < 0.5",
        )?;
        check(
            "depth",
            s.depth,
            s.depth >= 3.0 * s.particle_diameter && s.depth <= 1.0,
            "at least 3 particle diameters, at most 1 m",
        )?;
        check(
            "length",
            s.length,
            s.length >= 10.0 * s.particle_diameter && s.length <= 20.0,
            "at least 10 particle diameters, at most 20 m",
        )?;
        check(
            "width",
            s.width,
            s.width >= 10.0 * s.particle_diameter && s.width <= 5.0,
            "at least 10 particle diameters, at most 5 m",
        )?;
        check(
            "youngs_modulus",
            s.youngs_modulus,
            (1e5..=29e9).contains(&s.youngs_modulus),
            "0.1 MPa to the real 29 GPa",
        )?;
        check(
            "time_step_fraction",
            s.time_step_fraction,
            s.time_step_fraction > 0.0 && s.time_step_fraction <= MAX_TIME_STEP_FRACTION,
            "0 < fraction <= 0.4 of the Rayleigh step",
        )?;
        if let Some(t) = s.tile_length {
            check(
                "tile_length",
                t,
                // (less a rounding: 6 strips of 0.2 m are 1.2000000000000002 m)
                t >= MIN_TILE_STRIPS * end_strip(s) * (1.0 - 1e-12) && t <= 20.0,
                "at least 6 end strips of 20 particle diameters (2.4 m at 20 mm), at most 20 m",
            )?;
        }
        Ok(())
    }

    /// Gravity in the bed frame, m/s^2.
    pub fn gravity_vector(&self) -> Vector3<f64> {
        let a = self.slope_deg.to_radians();
        self.gravity * Vector3::new(a.sin(), 0.0, -a.cos())
    }

    /// Softening factor relative to SPEC's gravel (29 GPa).
    pub fn softening(&self) -> f64 {
        Material::GRAVEL.youngs_modulus / self.youngs_modulus
    }

    /// The gravel as simulated.
    pub fn gravel(&self) -> Material {
        Material::GRAVEL.softened(self.softening())
    }

    /// The steel as simulated (softened by the same factor).
    pub fn steel(&self) -> Material {
        Material::STEEL.softened(self.softening())
    }

    /// Time step, s.
    pub fn time_step(&self) -> f64 {
        self.time_step_fraction * self.rayleigh_time_step()
    }

    /// Rayleigh step of the smallest particle, s: the unit of every DEM step.
    fn rayleigh_time_step(&self) -> f64 {
        let r_min = 0.5 * self.particle_diameter * (1.0 - self.size_spread);
        self.gravel().rayleigh_time_step(r_min)
    }

    /// The settled bed a bed with wings is made from (this spec without them).
    pub fn core(&self) -> BedSpec {
        BedSpec {
            wings: false,
            ..*self
        }
    }

    /// Inside width of the box, m: with wings, the settled width and two periods of the
    /// tiling (three times the width less four wall strips).
    pub fn box_width(&self) -> f64 {
        if self.wings {
            self.width + 2.0 * period(self)
        } else {
            self.width
        }
    }

    /// The box.
    pub fn container(&self) -> Container {
        Container {
            length: self.length,
            width: self.box_width(),
        }
    }

    /// Gravel-steel contact law (walls and robot).
    pub fn steel_law(&self) -> ContactLaw {
        ContactLaw::new(&self.gravel(), &self.steel(), SurfacePair::GRAVEL_STEEL)
    }

    /// Neighbour-list skin: 20 % of the mean diameter.
    pub fn skin(&self) -> f64 {
        0.2 * self.particle_diameter
    }

    /// Time step of pouring and settling the bed, s: [`SETTLING_STEP_FRACTION`] of the
    /// Rayleigh step of the smallest particle (never finer than [`Self::time_step`], since
    /// no valid spec's fraction exceeds it).
    pub fn settling_time_step(&self) -> f64 {
        SETTLING_STEP_FRACTION * self.rayleigh_time_step()
    }

    /// A system of `particles` with this spec's laws and gravity, stepping at the settling
    /// step ([`Self::settling_time_step`]): for making the bed, not for moving on it.
    pub fn settling_system(&self, particles: Particles) -> GranularSystem {
        let mut system = self.system(particles);
        system.dt = self.settling_time_step();
        system
    }

    /// A system of `particles` with this spec's laws, gravity and step.
    pub fn system(&self, particles: Particles) -> GranularSystem {
        GranularSystem::new(
            particles,
            self.container(),
            ContactLaw::new(&self.gravel(), &self.gravel(), SurfacePair::GRAVEL_GRAVEL),
            self.steel_law(),
            self.gravity_vector(),
            self.time_step(),
            self.skin(),
        )
    }

    /// Name of the cache file of this bed.
    pub fn cache_name(&self) -> String {
        format!(
            "bed-v3{}{}_a{}_g{}_L{}_W{}_D{}_d{}_s{}_E{}_f{}_seed{}.bin",
            // "bed-v3": poured and settled at SETTLING_STEP_FRACTION (2026-12-25); "bed-v1"
            // beds were settled at their own step ("bed-v2" named a generator never
            // adopted). "-wings2": the seams topped up and levelled (2026-12-18); "-wings"
            // beds had a groove along each seam.
            if self.wings { "-wings2" } else { "" },
            match (tile_count(self), self.tile_length) {
                (2.., Some(longest)) => format!("-tiles{longest}"),
                _ => String::new(),
            },
            self.slope_deg,
            self.gravity,
            self.length,
            self.width,
            self.depth,
            self.particle_diameter,
            self.size_spread,
            self.youngs_modulus,
            self.time_step_fraction,
            self.seed
        )
    }
}

/// A settled bed and how it was made.
#[derive(Clone, Debug)]
pub struct Bed {
    /// Its parameters.
    pub spec: BedSpec,
    /// The settled particles, at rest.
    pub particles: Particles,
    /// Whether it came from the cache.
    pub from_cache: bool,
}

impl Bed {
    /// The bed of `spec` made of `particles` as they lie, their velocities and spins set to
    /// zero (the cache stores positions and radii only).
    pub fn at_rest(spec: &BedSpec, mut particles: Particles) -> Self {
        particles.velocity.fill(Vector3::zeros());
        particles.spin.fill(Vector3::zeros());
        Self {
            spec: *spec,
            particles,
            from_cache: false,
        }
    }

    /// Bulk packing fraction: solid volume of the particles whose centres lie in a core
    /// box away from the walls and the surface (x in the middle 60 %, y in the middle 60 %,
    /// z from one diameter above the floor to two below the levelled top), over its volume.
    pub fn packing_fraction(&self) -> f64 {
        let s = &self.spec;
        let d = s.particle_diameter;
        let (x0, x1) = (0.2 * s.length, 0.8 * s.length);
        let (y0, y1) = (-0.3 * s.width, 0.3 * s.width);
        let (z0, z1) = (d, s.depth - 2.0 * d);
        if z1 <= z0 {
            return 0.0;
        }
        let p = &self.particles;
        let solid: f64 = (0..p.len())
            .filter(|&i| {
                let c = p.position[i];
                c.x > x0 && c.x < x1 && c.y > y0 && c.y < y1 && c.z > z0 && c.z < z1
            })
            .map(|i| 4.0 / 3.0 * std::f64::consts::PI * p.radius[i].powi(3))
            .sum();
        solid / ((x1 - x0) * (y1 - y0) * (z1 - z0))
    }

    /// Height of the bed surface at `(x, y)`: the highest particle top within one diameter
    /// of it, m (0 where there is none).
    pub fn surface_height(&self, x: f64, y: f64) -> f64 {
        let d = self.spec.particle_diameter;
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| (p.position[i].x - x).abs() < d && (p.position[i].y - y).abs() < d)
            .map(|i| p.position[i].z + p.radius[i])
            .fold(0.0, f64::max)
    }
}

/// Settles `sys` until the mean speed of its moving particles, checked every `check_every`
/// steps, is below 1 mm/s (at least `min_time`, at most `max_time` simulated seconds).
/// Returns the simulated time spent.
pub(crate) fn settle(
    sys: &mut GranularSystem,
    (min_time, max_time): (f64, f64),
    check_every: u64,
    progress: &mut dyn FnMut(f64),
) -> f64 {
    let start = sys.time;
    let mut k = 0u64;
    loop {
        sys.step();
        k += 1;
        let elapsed = sys.time - start;
        if k.is_multiple_of(check_every) {
            progress((elapsed / max_time).min(1.0));
            let moving = sys.active_indices();
            let mean_speed = moving
                .iter()
                .map(|&i| sys.particles.velocity[i as usize].norm())
                .sum::<f64>()
                / moving.len().max(1) as f64;
            if elapsed >= min_time && mean_speed < 1e-3 {
                return elapsed;
            }
        }
        if elapsed >= max_time {
            return elapsed;
        }
    }
}

/// Generates and settles the bed of `spec` (no cache). `progress` gets the fraction done.
pub fn generate(spec: &BedSpec, progress: &mut dyn FnMut(f64)) -> Result<Bed, BedError> {
    spec.validate()?;
    if spec.wings {
        make_winged(spec, progress, generate)
    } else if tile_count(spec) > 1 {
        make_tiled(spec, progress, |tile, progress| {
            Ok(generate_settled(tile, progress))
        })
    } else {
        Ok(generate_settled(spec, progress))
    }
}

/// Pours, settles, levels and settles again the bed of `spec` (validated, no wings, one
/// tile).
///
/// Long on purpose: pour, settle, level, settle again, one sequence with its progress reports.
fn generate_settled(spec: &BedSpec, progress: &mut dyn FnMut(f64)) -> Bed {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let d_max = spec.particle_diameter * (1.0 + spec.size_spread);
    let spacing = 1.05 * d_max;
    let nx = ((spec.length - spacing) / spacing).floor().max(1.0) as usize;
    let ny = ((spec.width - spacing) / spacing).floor().max(1.0) as usize;
    // Poured loose (lattice packing 0.34), the column settles to about 60 % of its height;
    // twice the depth leaves enough to level off.
    let layers = ((2.0 * spec.depth) / spacing).ceil().max(1.0) as usize;
    let mut centres = Vec::with_capacity(nx * ny * layers);
    let mut radii = Vec::with_capacity(nx * ny * layers);
    let jitter = 0.5 * (spacing - d_max);
    for k in 0..layers {
        for j in 0..ny {
            for i in 0..nx {
                let r = 0.5
                    * spec.particle_diameter
                    * (1.0 + spec.size_spread * rng.random_range(-1.0..1.0));
                let mut c = Vector3::new(
                    (i as f64 + 1.0) * spacing,
                    (j as f64 + 1.0) * spacing - 0.5 * spec.width,
                    (k as f64 + 0.5) * spacing + 0.5 * d_max,
                );
                c.x += rng.random_range(-jitter..=jitter);
                c.y += rng.random_range(-jitter..=jitter);
                centres.push(c);
                radii.push(r);
            }
        }
    }
    let cell = spec.particle_diameter;
    let mut sys = spec
        .settling_system(Particles::at_rest(&spec.gravel(), centres, radii).sorted_spatially(cell));
    settle(&mut sys, (0.5, 3.0), 200, &mut |f| progress(0.8 * f));
    // Level at the target depth, then let the surface settle again.
    let keep: Vec<usize> = (0..sys.particles.len())
        .filter(|&i| sys.particles.position[i].z + sys.particles.radius[i] <= spec.depth)
        .collect();
    let p = &sys.particles;
    let levelled = Particles::at_rest(
        &spec.gravel(),
        keep.iter().map(|&i| p.position[i]).collect(),
        keep.iter().map(|&i| p.radius[i]).collect(),
    );
    let mut sys = spec.settling_system(levelled.sorted_spatially(cell));
    settle(&mut sys, (0.2, 1.0), 200, &mut |f| progress(0.8 + 0.2 * f));
    progress(1.0);
    Bed::at_rest(spec, sys.particles)
}

pub use crate::bed_cache::{decode_cache, encode_cache, load_or_generate};

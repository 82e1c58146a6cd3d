//! Copies of a settled bed side by side along one axis, and the seams between them filled
//! and settled: what a bed's wings ([`crate::bed_wings`], across the slope) and its tiles
//! ([`crate::bed_tiles`], along it) are both made of.
//!
//! Each copy owns an interval of the axis, between the seams on either side of it (the
//! outer copies' intervals are open towards the box's walls, so they keep the strip that
//! faces the wall). At a seam both copies first reach [`SEAM_OVERLAP_DIAMETERS`] past it,
//! so the band about it holds two layers of particles. They are then taken in order of how
//! far each lies on its own copy's side, and a particle is kept when it overlaps none kept
//! before it by more than [`MAX_SEAM_OVERLAP`] of the smaller radius: the seam is filled by
//! the particles that fit it best from either copy, not left with the gaps of two straight
//! cuts. The particles within [`SEAM_BAND_DIAMETERS`] of each seam then settle, one seam
//! at a time, with the rest of the bed frozen, and are topped up and levelled as the bed
//! was ([`Tiling::settle_seams`]).

use nalgebra::Vector3;

use crate::bed::{Bed, BedSpec, settle};
use crate::particles::Particles;
use crate::system::Region;

/// Half-width of the band of particles that settle about each seam, in mean diameters.
pub const SEAM_BAND_DIAMETERS: f64 = 4.0;
/// Shortest and longest simulated settling of one seam band, s (it is at rest when its
/// particles' mean speed is below 1 mm/s, the bed's own criterion).
const SEAM_SETTLE_S: (f64, f64) = (0.2, 1.5);
/// Largest overlap across a seam a particle may keep, as a fraction of the smaller radius.
pub const MAX_SEAM_OVERLAP: f64 = 0.02;
/// How far each copy first reaches past a seam, in mean diameters.
pub const SEAM_OVERLAP_DIAMETERS: f64 = 1.0;

/// One copy of the settled bed: its shift along the axis and the interval of the axis it
/// owns (infinite towards a wall it keeps).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TileCopy {
    /// Shift of the copy along the axis, m.
    pub offset: f64,
    /// Lower end of the interval it owns (a seam, or minus infinity), m.
    pub from: f64,
    /// Upper end (a seam, or infinity), m.
    pub to: f64,
}

/// A tiling of a settled bed along one axis.
#[derive(Clone, Debug)]
pub(crate) struct Tiling {
    /// 0 along the slope (x), 1 across it (y).
    pub axis: usize,
    /// The copies, in the order they are placed: that order settles ties between equally
    /// placed particles and is the order of the copies in the result.
    pub copies: Vec<TileCopy>,
}

impl Tiling {
    /// The seams: where each copy's interval starts, unless it reaches to a wall, in the
    /// copies' order (the order they settle in).
    pub fn seams(&self) -> Vec<f64> {
        self.copies
            .iter()
            .map(|copy| copy.from)
            .filter(|from| from.is_finite())
            .collect()
    }

    /// The particles of `core` and its copies, the seams filled but not yet relaxed (the
    /// copies one after another, each in the core's order).
    pub fn place(&self, core: &Particles, diameter: f64) -> Particles {
        let a = self.axis;
        let reach = SEAM_OVERLAP_DIAMETERS * diameter;
        // (position, core index, how far it lies past its own interval, copy).
        let mut placed: Vec<(Vector3<f64>, usize, f64, usize)> =
            Vec::with_capacity(self.copies.len() * core.len());
        for (i, c) in core.position.iter().enumerate() {
            for (k, copy) in self.copies.iter().enumerate() {
                let u = c[a] + copy.offset;
                if u >= copy.from - reach && u <= copy.to + reach {
                    let mut moved = *c;
                    moved[a] = u;
                    placed.push((moved, i, (copy.from - u).max(u - copy.to), k));
                }
            }
        }
        // Native particles first (those inside their own interval, deepest first), then
        // the ones past a seam by how little they are past it.
        placed.sort_by(|p, q| p.2.total_cmp(&q.2));
        let clearance = 2.0 * core.max_radius();
        let mut kept: Vec<(usize, usize, Vector3<f64>)> = Vec::with_capacity(placed.len());
        // Kept particles near each seam, for the overlap checks.
        let seams = self.seams();
        let mut near: Vec<Vec<(Vector3<f64>, f64)>> = vec![Vec::new(); seams.len()];
        for (c, i, _, copy) in placed {
            let r = core.radius[i];
            let Some((seam, distance)) = nearest_seam(&seams, c[a]) else {
                kept.push((copy, i, c));
                continue;
            };
            if distance < reach + clearance {
                let clash = near[seam]
                    .iter()
                    .any(|(o, ro)| r + ro - (c - o).norm() > MAX_SEAM_OVERLAP * r.min(*ro));
                if clash {
                    continue;
                }
                near[seam].push((c, r));
            }
            kept.push((copy, i, c));
        }
        // Copy by copy, each in the core's order.
        kept.sort_by_key(|&(copy, i, _)| (copy, i));
        Particles {
            position: kept.iter().map(|&(_, _, c)| c).collect(),
            velocity: vec![Vector3::zeros(); kept.len()],
            spin: vec![Vector3::zeros(); kept.len()],
            radius: kept.iter().map(|&(_, i, _)| core.radius[i]).collect(),
            mass: kept.iter().map(|&(_, i, _)| core.mass[i]).collect(),
        }
    }

    /// The bed of `spec` made of copies of `source` (a settled bed): placed, each seam
    /// settled, topped up and levelled. `progress` gets the fraction done.
    pub fn make_bed(
        &self,
        spec: &BedSpec,
        source: &Particles,
        progress: &mut dyn FnMut(f64),
    ) -> Bed {
        let placed = self.place(source, spec.particle_diameter);
        let particles = self.settle_seams(placed, spec, progress);
        progress(1.0);
        Bed::at_rest(spec, particles)
    }

    /// `particles` (the placed bed of `spec`'s box) with the band about each seam settled,
    /// one seam after another with the rest of the bed frozen, topped up and levelled.
    /// `progress` gets the fraction done.
    ///
    /// A seam band settles into the voids the cut left and sinks: by 3-4 mm at the surface,
    /// a groove along the seam (measured on the default beds). So, as the bed itself was
    /// made, it is then overfilled and levelled: its top layer is copied a largest diameter
    /// up (each copy kept when it overlaps nothing by more than [`MAX_SEAM_OVERLAP`]), the
    /// band settles again, and the particles whose top is above the bed's depth are taken
    /// off, within two diameters of the band (a copy that rolled out of it froze there).
    /// Taking particles off a bed at rest leaves it at rest.
    fn settle_seams(
        &self,
        mut particles: Particles,
        spec: &BedSpec,
        progress: &mut dyn FnMut(f64),
    ) -> Particles {
        let d = spec.particle_diameter;
        let band = SEAM_BAND_DIAMETERS * d;
        let half_width = 0.5 * spec.box_width();
        let seams = self.seams();
        let stages = 2.0 * seams.len() as f64;
        for (k, &seam) in seams.iter().enumerate() {
            let mut lo = Vector3::new(-d, -half_width - d, -d);
            let mut hi = Vector3::new(spec.length + d, half_width + d, spec.depth + 2.0 * d);
            lo[self.axis] = seam - band;
            hi[self.axis] = seam + band;
            let region = Region { lo, hi };
            for stage in 0..2 {
                let mut sys = spec.settling_system(particles);
                sys.set_active_region(Some(region));
                settle(&mut sys, SEAM_SETTLE_S, 100, &mut |f| {
                    progress((2.0 * k as f64 + stage as f64 + f) / stages)
                });
                particles = if stage == 0 {
                    topped_up(sys.particles, &region, spec)
                } else {
                    // A copy that rolled out of the band froze at its edge: levelled too.
                    let mut reach = region;
                    reach.lo[self.axis] -= 2.0 * d;
                    reach.hi[self.axis] += 2.0 * d;
                    levelled(sys.particles, &reach, spec.depth)
                };
            }
        }
        particles
    }
}

/// Which of `seams` is nearest to `u` (the first of two at the same distance), and how far.
fn nearest_seam(seams: &[f64], u: f64) -> Option<(usize, f64)> {
    seams
        .iter()
        .map(|s| (u - s).abs())
        .enumerate()
        .fold(None, |best, (k, distance)| match best {
            Some((_, d)) if d <= distance => best,
            _ => Some((k, distance)),
        })
}

/// `particles` and a copy, one largest diameter higher, of each particle of the top layer
/// inside `region` that overlaps none of them by more than [`MAX_SEAM_OVERLAP`] of the
/// smaller radius.
fn topped_up(mut particles: Particles, region: &Region, spec: &BedSpec) -> Particles {
    let d = spec.particle_diameter;
    // A copy a largest diameter up never overlaps its own original.
    let reach = 2.0 * particles.max_radius();
    let near_region = |c: &Vector3<f64>| {
        (0..3).all(|k| c[k] >= region.lo[k] - reach && c[k] <= region.hi[k] + reach)
            && c.z > spec.depth - 3.0 * d
    };
    // The particles a copy could touch: the top of the band and a margin about it.
    let mut neighbours: Vec<(Vector3<f64>, f64)> = (0..particles.len())
        .filter(|&i| near_region(&particles.position[i]))
        .map(|i| (particles.position[i], particles.radius[i]))
        .collect();
    let top_layer: Vec<usize> = (0..particles.len())
        .filter(|&i| {
            let c = particles.position[i];
            region.contains(&c) && c.z + particles.radius[i] > spec.depth - d
        })
        .collect();
    for i in top_layer {
        let (c, r) = (
            particles.position[i] + Vector3::new(0.0, 0.0, reach),
            particles.radius[i],
        );
        let clash = neighbours
            .iter()
            .any(|(o, ro)| r + ro - (c - o).norm() > MAX_SEAM_OVERLAP * r.min(*ro));
        if !clash {
            neighbours.push((c, r));
            particles.position.push(c);
            particles.velocity.push(Vector3::zeros());
            particles.spin.push(Vector3::zeros());
            particles.radius.push(r);
            particles.mass.push(particles.mass[i]);
        }
    }
    particles
}

/// `particles` less those inside `region` whose top is above `depth`, in their order.
fn levelled(particles: Particles, region: &Region, depth: f64) -> Particles {
    let keep: Vec<usize> = (0..particles.len())
        .filter(|&i| {
            let c = particles.position[i];
            !(region.contains(&c) && c.z + particles.radius[i] > depth)
        })
        .collect();
    particles.select(&keep)
}

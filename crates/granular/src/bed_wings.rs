//! Wings: a settled bed flanked on each side by a copy of its own interior, so that a
//! replay has about three times the width to drift sideways in for the cost of settling
//! one bed.
//!
//! An open-loop replay cannot steer: over the 26 s window of a 5 degree slide its heading
//! wanders by tens of degrees, and on a 2 m bed most replays reached a side wall (README,
//! "Granular terrain"). Settling a bed three times as wide would triple the preparation;
//! tiling the settled one costs seconds.
//!
//! How the tiles are cut. Next to a side wall a settled bed is ordered in layers against
//! the plane and held by the wall's friction, so the copies leave out a strip of
//! [`WALL_STRIP_DIAMETERS`] along each wall: they repeat the interior with the [`period`]
//! `w - 2 c` (the settled width less the two strips), and only the two outer copies keep
//! the strip that faces the box's wall. Where two copies meet, two unrelated cuts of the
//! packing face each other; [`tiled`] fills the seam with the particles that fit it best
//! from either copy, and the particles within [`SEAM_BAND_DIAMETERS`] of each seam then
//! settle, with the rest of the bed frozen, before the bed is cached.
//!
//! Tried first and dropped: mirror images across the walls. A particle and its image touch
//! with the wall's normal force, but by symmetry their contact carries no friction along
//! the seam, so the wall layer that the wall's friction had held up slumped (4 mm at the
//! surface of a 20 degree test bed) and the seam stayed a loose band of two wall layers (30 %
//! fewer particles). Two straight cuts without the fill left gaps, and the seam collapsed
//! by up to two diameters while it settled.

use nalgebra::Vector3;

use crate::bed::{Bed, BedSpec, settle};
use crate::particles::Particles;
use crate::system::Region;

/// Half-width of the band of particles that settle about each seam, in mean diameters.
pub const SEAM_BAND_DIAMETERS: f64 = 4.0;
/// Shortest and longest simulated settling of one seam band, s (it is at rest when its
/// particles' mean speed is below 1 mm/s, the bed's own criterion).
const SEAM_SETTLE_S: (f64, f64) = (0.2, 1.5);

/// The strip along each side wall that the copies leave out, in mean diameters.
pub const WALL_STRIP_DIAMETERS: f64 = 2.5;
/// Largest overlap across a seam a particle may keep, as a fraction of the smaller radius.
pub const MAX_SEAM_OVERLAP: f64 = 0.02;
/// How far each copy first reaches past a seam, in mean diameters.
pub const SEAM_OVERLAP_DIAMETERS: f64 = 1.0;

/// Where the middle copy meets a wing: y = +-seam, m (the settled bed's half-width less
/// its wall strip).
pub fn seam(spec: &BedSpec) -> f64 {
    0.5 * spec.width - WALL_STRIP_DIAMETERS * spec.particle_diameter
}

/// The period of the tiling across the slope (the settled width less its two wall strips),
/// m.
pub fn period(spec: &BedSpec) -> f64 {
    2.0 * seam(spec)
}

/// Share of a winged bed's progress that making its core takes.
const CORE_SHARE: f64 = 0.95;

/// The bed of `spec` (which has wings): its core from `make_core` (generated, or loaded
/// from the cache), then [`add_wings`]; `progress` gets the fraction done of both.
pub(crate) fn make_winged<E>(
    spec: &BedSpec,
    progress: &mut dyn FnMut(f64),
    make_core: impl FnOnce(&BedSpec, &mut dyn FnMut(f64)) -> Result<Bed, E>,
) -> Result<Bed, E> {
    let core = make_core(&spec.core(), &mut |f| progress(CORE_SHARE * f))?;
    Ok(add_wings(spec, &core, &mut |f| {
        progress(CORE_SHARE + (1.0 - CORE_SHARE) * f)
    }))
}

/// The particles of `core` (settled in a box of width `w` centred on y = 0) and the two
/// copies of it beside it, the seams not yet relaxed: the middle copy is the core less its
/// wall strips, each wing a copy shifted by one period that keeps its outer strip.
///
/// At a seam both copies first reach [`SEAM_OVERLAP_DIAMETERS`] past it, so the band about
/// it holds two layers of particles. They are then taken in order of how far each lies on
/// its own copy's side, and a particle is kept when it overlaps none kept before it by more
/// than [`MAX_SEAM_OVERLAP`] of the smaller radius: the seam is filled by the particles
/// that fit it best from either copy, not left with the gaps of two straight cuts.
pub fn tiled(core: &Particles, spec: &BedSpec) -> Particles {
    let seam = seam(spec);
    let shift = period(spec);
    let reach = SEAM_OVERLAP_DIAMETERS * spec.particle_diameter;
    // (position, core index, how far it lies past the seam on the other copy's side, copy:
    // 0 the middle, 1 the left wing, 2 the right one).
    let mut placed: Vec<(Vector3<f64>, usize, f64, u8)> = Vec::with_capacity(3 * core.len());
    for (i, c) in core.position.iter().enumerate() {
        if c.y.abs() <= seam + reach {
            placed.push((*c, i, c.y.abs() - seam, 0));
        }
        for (side, copy) in [(-1.0, 1), (1.0, 2)] {
            let y = c.y + side * shift;
            if side * y >= seam - reach {
                placed.push((Vector3::new(c.x, y, c.z), i, seam - side * y, copy));
            }
        }
    }
    // Native particles first (those on their own side, deepest first), then the ones past
    // the seam by how little they are past it.
    placed.sort_by(|a, b| a.2.total_cmp(&b.2));
    let clearance = 2.0 * core.max_radius();
    let mut kept: Vec<(u8, usize, Vector3<f64>)> = Vec::with_capacity(placed.len());
    // Kept particles near a seam, by seam, for the overlap checks.
    let mut near: [Vec<(Vector3<f64>, f64)>; 2] = [Vec::new(), Vec::new()];
    for (c, i, _, copy) in placed {
        let r = core.radius[i];
        let k = usize::from(c.y > 0.0);
        let at_seam = (c.y.abs() - seam).abs() < reach + clearance;
        if at_seam {
            let clash = near[k]
                .iter()
                .any(|(o, ro)| r + ro - (c - o).norm() > MAX_SEAM_OVERLAP * r.min(*ro));
            if clash {
                continue;
            }
            near[k].push((c, r));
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

/// The bed of `spec` (which has wings) made from `core`, the settled bed of `spec.core()`:
/// tiled, each seam settled. `progress` gets the fraction done.
pub fn add_wings(spec: &BedSpec, core: &Bed, progress: &mut dyn FnMut(f64)) -> Bed {
    let mut sys = spec.system(tiled(&core.particles, spec));
    let d = spec.particle_diameter;
    let band = SEAM_BAND_DIAMETERS * d;
    let seams = [-seam(spec), seam(spec)];
    for (k, seam) in seams.into_iter().enumerate() {
        sys.set_active_region(Some(Region {
            lo: Vector3::new(-d, seam - band, -d),
            hi: Vector3::new(spec.length + d, seam + band, spec.depth + d),
        }));
        settle(&mut sys, SEAM_SETTLE_S, 100, &mut |f| {
            progress((k as f64 + f) / seams.len() as f64)
        });
    }
    let mut particles = sys.particles;
    particles.velocity.fill(Vector3::zeros());
    particles.spin.fill(Vector3::zeros());
    progress(1.0);
    Bed {
        spec: *spec,
        particles,
        from_cache: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    /// A simple cubic lattice of 20 mm spheres, spacing `a`, filling `spec`'s box.
    fn lattice(spec: &BedSpec, a: f64) -> Particles {
        let r = 0.5 * spec.particle_diameter;
        let mut centres = Vec::new();
        let ny = (spec.width / a).round() as i64;
        for i in 0..(spec.length / a) as i64 {
            for j in 0..ny {
                for k in 0..(spec.depth / a) as i64 {
                    let y = -0.5 * spec.width + (j as f64 + 0.5) * a;
                    centres.push(Vector3::new((i as f64 + 0.5) * a, y, r + k as f64 * a));
                }
            }
        }
        let radii = vec![r; centres.len()];
        Particles::at_rest(&Material::GRAVEL, centres, radii)
    }

    fn spec() -> BedSpec {
        BedSpec {
            length: 0.2,
            width: 0.4,
            depth: 0.06,
            particle_diameter: 0.02,
            wings: true,
            ..BedSpec::default()
        }
    }

    #[test]
    fn a_lattice_whose_period_fits_tiles_without_a_clash() {
        // Spacing 20 mm: the period (0.4 - 0.1 = 0.3 m) is 15 spacings, so the wings'
        // particles land exactly on the lattice's continuation and nothing clashes.
        let spec = spec();
        let core = lattice(&spec, 0.02);
        let wide = tiled(&core, &spec);
        // One continuous lattice 0.4 + 2 * 0.3 m wide: 50 columns of 10 x 3 particles,
        // each once (where the copies overlap at a seam, their coinciding particles clash
        // and one of each pair is left out).
        assert_eq!(wide.len(), 50 * 10 * 3);
        let mut columns: Vec<i64> = wide
            .position
            .iter()
            .map(|c| (c.y / 0.02 - 0.5).round() as i64)
            .collect();
        columns.sort_unstable();
        columns.dedup();
        assert_eq!(columns.len(), 50);
        assert!(
            wide.position
                .iter()
                .all(|c| c.y.abs() < 0.5 * spec.box_width())
        );
    }

    #[test]
    fn particles_that_clash_across_a_seam_are_left_out_of_one_copy() {
        // Spacing 21 mm: the period is 14.3 spacings, so at each seam the two copies'
        // columns overlap; no two kept particles overlap by more than the bound.
        let spec = spec();
        let core = lattice(&spec, 0.021);
        let wide = tiled(&core, &spec);
        let r = 0.5 * spec.particle_diameter;
        for i in 0..wide.len() {
            for j in i + 1..wide.len() {
                let overlap = 2.0 * r - (wide.position[i] - wide.position[j]).norm();
                assert!(
                    overlap <= MAX_SEAM_OVERLAP * r + 1e-12,
                    "{i} {j}: {overlap}"
                );
            }
        }
        assert!(wide.len() < 3 * core.len());
        assert_eq!(wide.mass.len(), wide.len());
    }
}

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
//! the strip that faces the box's wall. The seams are filled and settled as every tiling's
//! are ([`crate::tiling`]).
//!
//! Tried first and dropped: mirror images across the walls. A particle and its image touch
//! with the wall's normal force, but by symmetry their contact carries no friction along
//! the seam, so the wall layer that the wall's friction had held up slumped (4 mm at the
//! surface of a 20 degree test bed) and the seam stayed a loose band of two wall layers (30 %
//! fewer particles). Two straight cuts without the fill left gaps, and the seam collapsed
//! by up to two diameters while it settled.

use crate::bed::{Bed, BedSpec};
use crate::particles::Particles;
use crate::tiling::{TileCopy, Tiling};

pub use crate::tiling::{MAX_SEAM_OVERLAP, SEAM_BAND_DIAMETERS, SEAM_OVERLAP_DIAMETERS};

/// The strip along each side wall that the copies leave out, in mean diameters.
pub const WALL_STRIP_DIAMETERS: f64 = 2.5;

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

/// The middle copy (the core less its wall strips) and a wing on each side, shifted by one
/// period, that keeps its outer strip.
fn wings_tiling(spec: &BedSpec) -> Tiling {
    let (seam, shift) = (seam(spec), period(spec));
    Tiling {
        axis: 1,
        copies: vec![
            TileCopy {
                offset: 0.0,
                from: -seam,
                to: seam,
            },
            TileCopy {
                offset: -shift,
                from: f64::NEG_INFINITY,
                to: -seam,
            },
            TileCopy {
                offset: shift,
                from: seam,
                to: f64::INFINITY,
            },
        ],
    }
}

/// The particles of `core` (settled in a box of width `w` centred on y = 0) and the two
/// copies of it beside it, the seams filled ([`Tiling::place`]) but not yet relaxed.
pub fn tiled(core: &Particles, spec: &BedSpec) -> Particles {
    wings_tiling(spec).place(core, spec.particle_diameter)
}

/// The bed of `spec` (which has wings) made from `core`, the settled bed of `spec.core()`:
/// tiled, each seam settled. `progress` gets the fraction done.
pub fn add_wings(spec: &BedSpec, core: &Bed, progress: &mut dyn FnMut(f64)) -> Bed {
    wings_tiling(spec).make_bed(spec, &core.particles, progress)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use nalgebra::Vector3;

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

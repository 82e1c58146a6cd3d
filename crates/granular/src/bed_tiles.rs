//! Tiles along the slope: a long bed made of copies of a shorter settled one, end to end,
//! so that preparing it costs the settling of one tile and of the seams between them.
//!
//! Settling costs what the poured particles cost, and the default bed is 6.5 m long (a 20
//! degree replay slides about 4 m on the gravel). Away from its end walls a bed on a ramp
//! is the same all along the slope: in 25 cm slices of the 6.5 m default beds settled whole,
//! the packing varies by +-1.5 % (one standard deviation) with no trend. Near the end walls
//! it is not: at 20 degrees the bed creeps off the uphill wall (its first 10 cm hold 40 % of
//! the bulk's particles), and the last 40 cm before the downhill wall hold 4-10 % fewer
//! particles than the bulk (in a 2.4 m tile as in the 6.5 m bed). So the copies leave out an
//! end strip of [`END_STRIP_DIAMETERS`] at each end wall: they repeat the tile's interior with
//! the period `t - 2 c` (the tile's length less its two strips), and only the first and the
//! last copy keep the strip that faces the box's end wall. The seams are filled and settled
//! as every tiling's are ([`crate::tiling`]).

use crate::bed::{Bed, BedSpec};
use crate::tiling::{TileCopy, Tiling};

/// The strip at each end wall that the copies leave out, in mean diameters (0.4 m at 20 mm).
pub const END_STRIP_DIAMETERS: f64 = 20.0;
/// The shortest `tile_length` allowed, in end strips. The tiles of a bed are then longer
/// than four strips ([`tile_length`] is more than half the longest allowed plus a strip),
/// and each copy repeats more than two strips of the tile's interior.
pub const MIN_TILE_STRIPS: f64 = 6.0;

/// The strip at each end wall that the copies leave out, m.
pub fn end_strip(spec: &BedSpec) -> f64 {
    END_STRIP_DIAMETERS * spec.particle_diameter
}

/// How many tiles `spec`'s bed is made of: the fewest whose length is at most its
/// `tile_length` (one when it has none, or when the whole bed is that short).
pub fn tile_count(spec: &BedSpec) -> usize {
    match spec.tile_length {
        Some(longest) if spec.length > longest => {
            let c = end_strip(spec);
            // Less a nanometre's share, so that a bed of exactly whole tiles (1 m of 0.6 m
            // tiles with 0.1 m strips) is not given one more for a rounding.
            let periods = (spec.length - 2.0 * c) / (longest - 2.0 * c);
            (periods - 1e-9).ceil() as usize
        }
        _ => 1,
    }
}

/// The length of one tile, m: `n` tiles overlap by two end strips at each of their `n - 1`
/// seams and make up the bed's length.
pub fn tile_length(spec: &BedSpec) -> f64 {
    let n = tile_count(spec) as f64;
    (spec.length + 2.0 * (n - 1.0) * end_strip(spec)) / n
}

/// The period of the tiling along the slope (a tile's length less its two end strips), m.
pub fn period(spec: &BedSpec) -> f64 {
    tile_length(spec) - 2.0 * end_strip(spec)
}

/// Where the copies meet along the slope, x, m (none for a bed of one tile).
pub fn seams(spec: &BedSpec) -> Vec<f64> {
    let (c, p) = (end_strip(spec), period(spec));
    (1..tile_count(spec)).map(|k| c + k as f64 * p).collect()
}

/// The tile a bed of several is made of: settled whole, in a box of its own length.
pub fn tile_spec(spec: &BedSpec) -> BedSpec {
    BedSpec {
        length: tile_length(spec),
        tile_length: None,
        wings: false,
        ..*spec
    }
}

/// Share of a tiled bed's progress that settling its tile takes.
const TILE_SHARE: f64 = 0.85;

/// The bed of `spec` (several tiles, no wings): its tile from `make_tile` (generated, or
/// loaded from the cache), then [`join_tiles`]; `progress` gets the fraction done of both.
pub(crate) fn make_tiled<E>(
    spec: &BedSpec,
    progress: &mut dyn FnMut(f64),
    make_tile: impl FnOnce(&BedSpec, &mut dyn FnMut(f64)) -> Result<Bed, E>,
) -> Result<Bed, E> {
    let tile = make_tile(&tile_spec(spec), &mut |f| progress(TILE_SHARE * f))?;
    Ok(join_tiles(spec, &tile, &mut |f| {
        progress(TILE_SHARE + (1.0 - TILE_SHARE) * f)
    }))
}

/// The copies of the tile end to end: copy `k` shifted by `k` periods owns the interval
/// between its seams, the first and the last reach to the end walls.
fn tiles_tiling(spec: &BedSpec) -> Tiling {
    let (seams, p) = (seams(spec), period(spec));
    let n = seams.len() + 1;
    Tiling {
        axis: 0,
        copies: (0..n)
            .map(|k| TileCopy {
                offset: k as f64 * p,
                from: if k == 0 {
                    f64::NEG_INFINITY
                } else {
                    seams[k - 1]
                },
                to: seams.get(k).copied().unwrap_or(f64::INFINITY),
            })
            .collect(),
    }
}

/// The bed of `spec` made from `tile`, the settled bed of [`tile_spec`]: its copies end to
/// end, each seam settled. `progress` gets the fraction done.
pub fn join_tiles(spec: &BedSpec, tile: &Bed, progress: &mut dyn FnMut(f64)) -> Bed {
    tiles_tiling(spec).make_bed(spec, &tile.particles, progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tiles_make_up_the_bed_and_are_at_most_the_longest_allowed() {
        for (length, longest) in [(6.5, 3.0), (6.5, 2.4), (2.9, 3.0), (20.0, 3.0), (4.6, 2.5)] {
            let spec = BedSpec {
                length,
                tile_length: Some(longest),
                ..BedSpec::default()
            };
            let (n, t, p) = (tile_count(&spec), tile_length(&spec), period(&spec));
            let c = end_strip(&spec);
            assert!(t <= longest + 1e-12 || n == 1, "{length} {longest}: {t}");
            assert!(
                n == 1 || t > 0.5 * longest + c,
                "{length} {longest}: {t}, {n} tiles"
            );
            assert!(t > 4.0 * c, "{length} {longest}: {t}");
            // The first copy and n - 1 periods reach from wall to wall.
            assert!((t + (n - 1) as f64 * p - length).abs() < 1e-12);
            let seams = seams(&spec);
            assert_eq!(seams.len(), n - 1);
            // Every seam lies a whole end strip inside each of the two tiles it joins.
            for (k, s) in seams.iter().enumerate() {
                let offset = k as f64 * p;
                assert!((s - (offset + t - c)).abs() < 1e-12);
            }
        }
        // Exactly two tiles of 2.5 m (4.2 = 2 x 2.5 - 2 x 0.4), not three for a rounding.
        let two = BedSpec {
            length: 4.2,
            tile_length: Some(2.5),
            ..BedSpec::default()
        };
        assert_eq!(tile_count(&two), 2);
        let whole = BedSpec::default();
        assert_eq!((tile_count(&whole), tile_length(&whole)), (1, whole.length));
    }
}

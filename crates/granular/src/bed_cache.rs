//! The on-disk cache of settled beds: one file per bed specification (named by every
//! parameter), written through a temporary file and a rename, and refused when it is
//! truncated, corrupt or made for other parameters.

use std::io::{Read, Write};
use std::path::Path;

use nalgebra::Vector3;

use crate::bed::{Bed, BedError, BedSpec, generate};
use crate::bed_tiles::{make_tiled, tile_count};
use crate::bed_wings::make_winged;
use crate::particles::Particles;

const MAGIC: &[u8; 16] = b"GLISSADE-BED-v1\n";

/// The bed of `spec` from `cache_dir`, generated (and stored there) when absent. A bed with
/// wings is made from its core's cached bed when there is one (and caches that too), and
/// a bed of several tiles from its tile's.
pub fn load_or_generate(
    spec: &BedSpec,
    cache_dir: &Path,
    progress: &mut dyn FnMut(f64),
) -> Result<Bed, BedError> {
    spec.validate()?;
    let path = cache_dir.join(spec.cache_name());
    if path.exists() {
        let particles = read_cache(&path, spec)?;
        return Ok(Bed {
            spec: *spec,
            particles,
            from_cache: true,
        });
    }
    let bed = if spec.wings {
        make_winged(spec, progress, |core, progress| {
            load_or_generate(core, cache_dir, progress)
        })?
    } else if tile_count(spec) > 1 {
        make_tiled(spec, progress, |tile, progress| {
            load_or_generate(tile, cache_dir, progress)
        })?
    } else {
        generate(spec, progress)?
    };
    write_cache(&path, &bed)?;
    Ok(bed)
}

fn cache_error(path: &Path, message: impl ToString) -> BedError {
    BedError::Cache {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// The cache file's bytes for `bed`: the magic line, the length-prefixed JSON of its
/// specification, the particle count, then per particle x, y, z and radius (f64, little
/// endian).
pub fn encode_cache(bed: &Bed) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(16 + 8 + 32 * bed.particles.len());
    bytes.extend_from_slice(MAGIC);
    // A BedSpec is plain numbers: serialising it cannot fail.
    let spec = serde_json::to_vec(&bed.spec).unwrap_or_default();
    bytes.extend_from_slice(&(spec.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&spec);
    bytes.extend_from_slice(&(bed.particles.len() as u64).to_le_bytes());
    for (c, r) in bed.particles.position.iter().zip(&bed.particles.radius) {
        for v in [c.x, c.y, c.z, *r] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    bytes
}

fn write_cache(path: &Path, bed: &Bed) -> Result<(), BedError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| cache_error(path, e))?;
    }
    let bytes = encode_cache(bed);
    let tmp = path.with_extension("bin.tmp");
    let mut file = std::fs::File::create(&tmp).map_err(|e| cache_error(&tmp, e))?;
    file.write_all(&bytes).map_err(|e| cache_error(&tmp, e))?;
    file.sync_all().map_err(|e| cache_error(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| cache_error(path, e))
}

fn read_cache(path: &Path, spec: &BedSpec) -> Result<Particles, BedError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|e| cache_error(path, e))?;
    decode_cache(&bytes, spec, path)
}

/// The particles of the cache file `bytes` (read from `path`, named in errors), refused
/// when truncated, corrupt or made for another `spec`.
pub fn decode_cache(bytes: &[u8], spec: &BedSpec, path: &Path) -> Result<Particles, BedError> {
    let bad = |what: &str| {
        cache_error(
            path,
            format!("{what}; delete the file to regenerate the bed"),
        )
    };
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8], BedError> {
        let end = at.checked_add(n).ok_or_else(|| bad("truncated"))?;
        let slice = bytes.get(at..end).ok_or_else(|| bad("truncated"))?;
        at = end;
        Ok(slice)
    };
    if take(16)? != MAGIC {
        return Err(bad("not a glissade bed file"));
    }
    let u64_of = |b: &[u8]| -> u64 { u64::from_le_bytes(b.try_into().unwrap_or([0; 8])) };
    let spec_len = u64_of(take(8)?) as usize;
    let stored: BedSpec =
        serde_json::from_slice(take(spec_len)?).map_err(|e| bad(&e.to_string()))?;
    if stored != *spec {
        return Err(bad("it was made for other bed parameters"));
    }
    let n = u64_of(take(8)?) as usize;
    // A corrupt count must not reserve memory the file cannot hold.
    if n > bytes.len() / 32 {
        return Err(bad("truncated: fewer particle records than the count says"));
    }
    let mut centres = Vec::with_capacity(n);
    let mut radii = Vec::with_capacity(n);
    for _ in 0..n {
        let chunk = take(32)?;
        let v: [f64; 4] = std::array::from_fn(|k| {
            f64::from_le_bytes(chunk[8 * k..8 * k + 8].try_into().unwrap_or([0; 8]))
        });
        if !v.iter().all(|x| x.is_finite()) || v[3] <= 0.0 {
            return Err(bad("corrupt particle record"));
        }
        centres.push(Vector3::new(v[0], v[1], v[2]));
        radii.push(v[3]);
    }
    Ok(Particles::at_rest(&spec.gravel(), centres, radii))
}

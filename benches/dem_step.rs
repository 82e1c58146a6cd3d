//! One DEM step of a settled gravel bed (every particle moving), to give the granular
//! model's throughput in particle-steps per second.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glissade::granular::bed::{BedSpec, generate};

fn dem_step(c: &mut Criterion) {
    // 1.2 x 0.8 x 0.1 m of 20 mm gravel, settled under lunar gravity on a 5 degree ramp:
    // about the moving region of a replay.
    let spec = BedSpec {
        length: 1.2,
        width: 0.8,
        depth: 0.1,
        ..BedSpec::default()
    };
    let bed = generate(&spec, &mut |_| {}).expect("bed");
    let mut system = spec.system(bed.particles.clone());
    for _ in 0..200 {
        system.step();
    }
    let mut group = c.benchmark_group("dem_step");
    group.throughput(Throughput::Elements(bed.particles.len() as u64));
    group.bench_function(format!("{}_particles", bed.particles.len()), |b| {
        b.iter(|| system.step())
    });
    group.finish();
}

criterion_group!(benches, dem_step);
criterion_main!(benches);

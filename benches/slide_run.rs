//! One whole sliding run (settle + 2 m on a flat ramp, mu_s 0.6, default gait), the unit of
//! work of the sliding half of the sweep. Real-time factor = simulated time / wall time.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glissade::control::slide::SlideParams;
use glissade::model::{RobotModel, Scenario, ScenarioConfig};
use glissade::study::rigid_run::run_slide;

fn slide_run(c: &mut Criterion) {
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        mu_s: 0.6,
        ..ScenarioConfig::default()
    })
    .expect("scenario");
    let simulated = {
        let e = run_slide(&model, &scenario, SlideParams::default()).expect("run");
        e.record.duration_s + SlideParams::default().settle_time_s
    };
    println!("simulated time per run: {simulated:.3} s");
    let mut group = c.benchmark_group("slide_run");
    group.sample_size(10);
    group.bench_function("flat_mu0.6_2m", |b| {
        b.iter(|| run_slide(&model, &scenario, SlideParams::default()).expect("run"))
    });
    group.finish();
}

criterion_group!(benches, slide_run);
criterion_main!(benches);

//! One whole walking run (stand-up, balance, speed ramp, one gait cycle, then the 2 m
//! window; 20 degree lunar ramp, 0.2 m/s, identified actuators), the unit of work of the
//! walking half of the sweep, with each walker preset in the same invocation. Real-time
//! factor = simulated time / wall time.

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glissade::control::walk::{WalkParams, WalkPreset};
use glissade::model::Mode;
use glissade::model::{RobotModel, Scenario, ScenarioConfig, TerrainKind};
use glissade::study::episode::EpisodeSpec;
use glissade::study::rigid_run::{BagLog, run_rigid, run_walk};
use glissade::study::run_config::ControllerParams;

fn walk_run(c: &mut Criterion) {
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: 20.0,
        // The sweep's walking runs: the walking mode's default substeps and time step.
        substeps: Mode::Walk.default_substeps(),
        time_step_s: Mode::Walk.default_time_step_s(TerrainKind::Rigid),
        ..ScenarioConfig::default()
    })
    .expect("scenario");
    for preset in WalkPreset::ALL {
        let episode = run_walk(&model, &scenario, WalkParams::preset(preset)).expect("run");
        let window_start = episode.log.signals.rows.first().map_or(0.0, |r| r.time);
        println!(
            "{preset}: simulated time per run: {:.3} s; MPC over the run: {:?}",
            window_start + episode.record.duration_s,
            episode.record.mpc
        );
    }
    let mut group = c.benchmark_group("walk_run");
    group.sample_size(10);
    // The efficient walker, then the reference one (the default, `20deg_...`), in one
    // invocation so that their ratio is measured on the same machine state.
    group.bench_function("efficient_20deg_0.2mps_2m", |b| {
        b.iter(|| {
            run_walk(&model, &scenario, WalkParams::preset(WalkPreset::Efficient)).expect("run")
        })
    });
    group.bench_function("20deg_0.2mps_2m", |b| {
        b.iter(|| run_walk(&model, &scenario, WalkParams::default()).expect("run"))
    });
    // The same run logged as a ROS 2 bag at every step: the logging overhead.
    let bag = std::env::temp_dir().join(format!("glissade-bench-{}.mcap", std::process::id()));
    let spec = EpisodeSpec::new(Mode::Walk, 0.2);
    let params = ControllerParams::default();
    group.bench_function("20deg_0.2mps_2m_logged", |b| {
        b.iter(|| {
            run_rigid(
                &model,
                &scenario,
                &params,
                &spec,
                Some(BagLog {
                    path: &bag,
                    every: 1,
                }),
            )
            .expect("run")
        })
    });
    let _ = std::fs::remove_file(&bag);
    group.finish();
}

criterion_group!(benches, walk_run);
criterion_main!(benches);

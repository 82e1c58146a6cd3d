//! A whole granular replay through the library path `glissade replay --granular` takes: a
//! short rigid sliding run re-simulated, its trajectory replayed on a small cached gravel
//! bed, and the run record of mode slide-granular with its Cartesian CoT.

use glissade::cli::episode::EpisodeSpec;
use glissade::cli::granular_run::{GranularOptions, replay_granular, rigid_source};
use glissade::cli::locomotion_run::ControllerParams;
use glissade::cli::run_record::{Mode, RunStatus};
use glissade::cot::run_cot::{cartesian_cot, joint_cot};
use glissade::sim::granular::bed::load_or_generate;
use glissade::sim::{RobotModel, Scenario, ScenarioConfig};

#[test]
fn a_short_sliding_run_replays_on_a_small_bed_with_a_consistent_record() {
    let dir = std::env::temp_dir().join(format!("glissade-granular-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: 20.0,
        mu_s: 0.6,
        seed: 3,
        ..ScenarioConfig::default()
    })
    .expect("scenario");
    let params = ControllerParams::default();
    let spec = EpisodeSpec::with_distance(Mode::Slide, params.slide.speed_mps, 0.3);
    let source = rigid_source(&model, &scenario, &params, &spec).expect("rigid run");
    let options = GranularOptions {
        bed_length: 2.0,
        bed_width: 1.0,
        bed_depth: 0.08,
        cache_dir: dir.clone(),
        ..GranularOptions::default()
    };
    let run = replay_granular(&model, &source, &options, &mut |_, _| {}).expect("replay");
    let record = &run.record;
    assert_eq!(record.mode, Mode::SlideGranular);
    assert_eq!(record.status, RunStatus::Ok, "{:?}", record.failure);
    let granular = record.granular.as_ref().expect("granular summary");
    // The record's CoT is the Cartesian CoT of its own signal table, and the table's torque
    // column (filled from that reconstruction) gives the same on the joint path.
    let cartesian = cartesian_cot(&model, &run.signals, None).expect("cartesian");
    let joint = joint_cot(&run.signals, None).expect("joint");
    let cot = record.cot.expect("cot");
    assert!((cartesian.cot.expect("cot") - cot).abs() < 1e-9 * cot);
    assert!((joint.energy_j - cartesian.energy_j).abs() < 1e-6 * cartesian.energy_j);
    assert!(cot.is_finite() && cot > 0.0);
    assert!(
        record.distance_m > 0.0 && record.distance_m < 1.0,
        "{}",
        record.distance_m
    );
    // The same window as the rigid run, one row per rigid sample.
    assert_eq!(run.signals.rows.len(), source.signals.rows.len());
    assert!(
        (record.duration_s - joint_cot(&source.signals, None).expect("rigid").duration_s).abs()
            < 1e-9
    );
    // The robot stayed clear of the walls and the floor.
    assert!(
        granular.min_floor_clearance_m > 0.01,
        "{}",
        granular.min_floor_clearance_m
    );
    assert!(granular.min_side_clearance_m > 0.0);
    assert!(granular.max_active_particles > 100);
    // The shell carries weight: the particles push it up (bed normal, +z).
    assert!(
        granular.mean_torso_force_n[2] > 0.0,
        "{:?}",
        granular.mean_torso_force_n
    );
    // The bed was cached: loading it again reads the same particles from disk.
    let bed_spec = options.bed_spec(20.0, source.signals.gravity);
    let again = load_or_generate(&bed_spec, &dir, &mut |_| {}).expect("cached bed");
    assert!(again.from_cache);
    assert_eq!(again.particles.len(), granular.particles);
    let _ = std::fs::remove_dir_all(&dir);
}

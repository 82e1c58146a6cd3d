//! A whole granular replay through the library path `glissade replay --granular --from
//! RUN.mcap` takes: a short rigid sliding run at a non-default speed logged as a bag, read
//! back with the configuration stored in it, its trajectory replayed on a small cached gravel
//! bed, and the run record of mode slide-granular with its Cartesian CoT, checked against an
//! independent joint-path estimate of the same energy.

use glissade::cot::TableError;
use glissade::cot::energy::joint_energy;
use glissade::cot::run_cot::{cartesian_cot, joint_cot};
use glissade::cot::signals::Signals;
use glissade::granular::bed::load_or_generate;
use glissade::granular::replay::ReplaySample;
use glissade::model::leg_dynamics::{leg_coriolis_torque, leg_gravity_torque, leg_mass_matrix};
use glissade::model::{Leg, Mode, NUM_JOINTS, RobotModel, Scenario, ScenarioConfig};
use glissade::study::episode::EpisodeSpec;
use glissade::study::granular_run::{GranularOptions, RigidSource, replay_granular};
use glissade::study::rigid_run::{BagLog, run_rigid};
use glissade::study::run_config::ControllerParams;
use glissade::study::run_record::RunStatus;
use nalgebra::Vector3;

/// A commanded sliding speed other than the default 0.2 m/s.
const SPEED: f64 = 0.25;

/// Joint energy of the replay from the prescribed joint velocities and torques from the
/// leg's own dynamics, tau = M qddot + C + G(g - a_trunk) - J^T f, plus the motor's share of
/// its actuator (I_a qddot + b qdot + F_s sign qdot, as the Cartesian path charges it):
/// unlike the Cartesian path of SPEC 6, it uses the prescribed qdot itself rather than
/// J^-1 xdot, and it counts the trunk's acceleration on the bed (a fixed-base leg on an
/// accelerating trunk feels gravity minus that acceleration), which the Cartesian path
/// neglects.
fn joint_path_energy(model: &RobotModel, signals: &Signals, samples: &[ReplaySample]) -> f64 {
    let rows = &signals.rows;
    let n = rows.len();
    let tau: Vec<[f64; NUM_JOINTS]> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = rows[b].time - rows[a].time;
            let accel_bed = (samples[b].base_velocity - samples[a].base_velocity) / dt;
            let accel_trunk = samples[i].base_orientation.inverse() * accel_bed;
            let r = &rows[i];
            let mut out = [0.0; NUM_JOINTS];
            for leg in Leg::ALL {
                let k = 3 * leg.index();
                let q = [r.q[k], r.q[k + 1], r.q[k + 2]];
                let qd = Vector3::new(r.qdot[k], r.qdot[k + 1], r.qdot[k + 2]);
                let qdd = Vector3::from_fn(|j, _| (rows[b].qdot[k + j] - rows[a].qdot[k + j]) / dt);
                let effective_gravity = r.gravity_base - accel_trunk;
                let actuator = Vector3::from_fn(|j, _| {
                    let a = &model.joint_dynamics()[k + j];
                    let sign = if qd[j].abs() > 1e-3 {
                        qd[j].signum()
                    } else {
                        0.0
                    };
                    a.armature * qdd[j] + a.damping * qd[j] + a.friction * sign
                });
                let t = leg_mass_matrix(model, leg, &q) * qdd
                    + leg_coriolis_torque(model, leg, &q, &qd)
                    + leg_gravity_torque(model, leg, &q, &effective_gravity)
                    - model.leg(leg).foot_jacobian(&q).transpose() * r.foot_force[leg.index()]
                    + actuator;
                out[k..k + 3].copy_from_slice(t.as_slice());
            }
            out
        })
        .collect();
    let time: Vec<f64> = rows.iter().map(|r| r.time).collect();
    let qdot: Vec<[f64; NUM_JOINTS]> = rows.iter().map(|r| r.qdot).collect();
    joint_energy(&time, &tau, &qdot).expect("energy")
}

/// Long on purpose: every property is checked on one costly replay.
#[test]
fn a_logged_sliding_run_replays_on_a_small_bed_at_its_own_speed() {
    let dir = std::env::temp_dir().join(format!("glissade-granular-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch");
    let model = RobotModel::aliengo().expect("model");
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: 20.0,
        mu_s: 0.6,
        seed: 3,
        ..ScenarioConfig::default()
    })
    .expect("scenario");
    let params = ControllerParams::at_speed(SPEED);
    let spec = EpisodeSpec::with_distance(Mode::Slide, SPEED, 0.3);
    let bag = dir.join("slide.mcap");
    let log = Some(BagLog {
        path: &bag,
        every: 1,
    });
    let rigid = run_rigid(&model, &scenario, &params, &spec, log).expect("rigid run");

    // The bag gives back the run's configuration and its measured window.
    let source = RigidSource::from_bag(&model, &bag).expect("source from the bag");
    assert_eq!(source.config.speed_mps, SPEED);
    assert_eq!(source.config.controllers.slide.speed_mps, SPEED);
    assert_eq!(source.signals.rows.len(), rigid.log.signals.rows.len());
    for (from_bag, own) in source.signals.rows.iter().zip(&rigid.log.signals.rows) {
        // The bag's stamps are whole nanoseconds; the states are stored as f64.
        assert!((from_bag.time - own.time).abs() < 1e-9);
        assert_eq!(
            (from_bag.q, from_bag.qdot, from_bag.tau),
            (own.q, own.qdot, own.tau)
        );
    }
    let simulated = RigidSource::simulate(&model, &scenario, &params, &spec).expect("re-run");
    assert_eq!(
        simulated.signals, rigid.log.signals,
        "re-simulation is deterministic"
    );
    assert_eq!(simulated.config, source.config);

    let options = GranularOptions {
        bed_length: 2.0,
        bed_width: 1.0,
        bed_depth: 0.08,
        cache_dir: dir.clone(),
        ..GranularOptions::default()
    };
    let run = replay_granular(&model, &source, &options, &mut |_, _| {}).expect("replay");
    let record = &run.record;
    assert_eq!(record.conditions.mode, Mode::SlideGranular);
    assert_eq!(record.status, RunStatus::Ok, "{:?}", record.failure);
    assert_eq!(
        record.conditions.speed_mps, SPEED,
        "the replay records the run's own speed"
    );
    let granular = record.granular.as_ref().expect("granular summary");

    // The record's CoT is the Cartesian CoT of its own table; the table has no motor torques
    // (the replay prescribes the joints), so the joint path refuses it.
    let cartesian = cartesian_cot(&model, &run.signals, None).expect("cartesian");
    let cot = record.cot.expect("cot");
    assert!((cartesian.cot.expect("cot") - cot).abs() < 1e-9 * cot);
    assert!(matches!(
        joint_cot(&run.signals, None),
        Err(TableError::NoMotorTorque)
    ));
    // An exported table reads back without torques, and still gives the Cartesian CoT.
    let csv = dir.join("replay.csv");
    run.signals.write(&csv).expect("csv");
    let back = Signals::read(&csv).expect("read back");
    assert!(back.rows.iter().all(|r| r.tau.is_none()));
    let again = cartesian_cot(&model, &back, None).expect("cartesian");
    assert!((again.energy_j - cartesian.energy_j).abs() < 1e-6 * cartesian.energy_j);

    // The independent joint-path estimate agrees within 5 %: what the Cartesian path
    // neglects (the trunk's acceleration on the bed) is small next to the thrust.
    let independent = joint_path_energy(&model, &run.signals, &run.samples);
    let difference = (independent - record.energy_j).abs() / record.energy_j;
    eprintln!(
        "granular replay energy: Cartesian {:.4} J, joint path {independent:.4} J ({:.2} %)",
        record.energy_j,
        100.0 * difference
    );
    assert!(
        difference < 0.05,
        "joint path {independent} J vs Cartesian {} J ({:.1} %)",
        record.energy_j,
        100.0 * difference
    );
    assert!(cot.is_finite() && cot > 0.0);
    assert!(
        record.distance_m > 0.0 && record.distance_m < 1.0,
        "{}",
        record.distance_m
    );
    // The same window as the rigid run, one row per rigid sample.
    assert_eq!(run.signals.rows.len(), source.signals.rows.len());
    assert!((record.duration_s - rigid.record.duration_s).abs() < 1e-9);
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

//! Fuzzing every reader of a file a user hands glissade: the robot description (URDF), the
//! sweep configuration (TOML), the signal table (CSV and Parquet), the run bag (MCAP) and the
//! cached granular bed. Each starts from a valid file and applies, from a fixed seed, bit
//! flips, truncations, splices, and duplicated or deleted lines or chunks; no mutation grows
//! a file beyond twice its size, so every case is bounded. A reader must return a value or an
//! error with a message, never panic. `GLISSADE_FUZZ_CASES` sets the cases per reader
//! (default 5000); with `GLISSADE_FUZZ_DUMP` set, each case is first written to
//! `/tmp/fuzz-<reader>-last.bin`, so that a case that aborts the process can be inspected.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::Instant;

use glissade::cot::signals::{SignalRow, Signals, read_frame_bytes, write_frame};
use glissade::granular::bed::{Bed, BedSpec, decode_cache, encode_cache};
use glissade::granular::particles::Particles;
use glissade::model::{RobotModel, StartState};
use glissade::sim::World;
use glissade::sim::bag::messages::ControllerStateMsg;
use glissade::sim::bag::{BagWriter, decode_bag};
use glissade::study::sweep::config::SweepConfig;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const URDF: &str = include_str!("../assets/aliengo.urdf");
const SHELL: &[u8] = include_bytes!("../assets/belly_shell.obj");

fn cases() -> usize {
    std::env::var("GLISSADE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000)
}

/// One mutation of `valid`, chosen by `rng`; text files also get line edits.
fn mutate(valid: &[u8], rng: &mut ChaCha8Rng, text: bool) -> Vec<u8> {
    if valid.is_empty() {
        return Vec::new();
    }
    let mut b = valid.to_vec();
    let n = b.len();
    match rng.random_range(0..6) {
        0 => {
            for _ in 0..rng.random_range(1..9) {
                let i = rng.random_range(0..n).min(b.len().saturating_sub(1));
                if let Some(byte) = b.get_mut(i) {
                    *byte ^= 1 << rng.random_range(0..8);
                }
            }
        }
        1 => b.truncate(rng.random_range(0..n)),
        2 => {
            // Splice: a chunk of the file copied over another place.
            let len = rng.random_range(1..=256.min(n));
            let from = rng.random_range(0..=n - len);
            let to = rng.random_range(0..=n - len);
            let chunk = valid[from..from + len].to_vec();
            b[to..to + len].copy_from_slice(&chunk);
        }
        3 | 4 if text => {
            let mut lines: Vec<&[u8]> = valid.split(|&c| c == b'\n').collect();
            let i = rng.random_range(0..lines.len());
            if rng.random_bool(0.5) {
                lines.insert(i, lines[i]);
            } else {
                lines.remove(i);
            }
            b = lines.join(&b'\n');
        }
        3 => {
            let len = rng.random_range(1..=256.min(n));
            let at = rng.random_range(0..=n - len);
            let chunk = valid[at..at + len].to_vec();
            b.splice(at..at, chunk);
        }
        4 => {
            let len = rng.random_range(1..=256.min(n));
            let at = rng.random_range(0..=n - len);
            b.drain(at..at + len);
        }
        _ => {
            // Two mutations at once.
            b = mutate(&mutate(valid, rng, text), rng, text);
            b.truncate(2 * valid.len());
        }
    }
    b
}

/// Runs `read` on `cases()` mutations of `valid`: no panic, every error says something.
fn fuzz(name: &str, valid: &[u8], text: bool, read: &dyn Fn(&[u8]) -> Result<(), String>) {
    assert!(read(valid).is_ok(), "{name}: the valid file must read");
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed ^ name.len() as u64);
    let (mut accepted, mut rejected) = (0, 0);
    let started = Instant::now();
    for case in 0..cases() {
        let bytes = mutate(valid, &mut rng, text);
        if std::env::var("GLISSADE_FUZZ_DUMP").is_ok() {
            std::fs::write(format!("/tmp/fuzz-{name}-last.bin"), &bytes).expect("dump");
        }
        match catch_unwind(AssertUnwindSafe(|| read(&bytes))) {
            Ok(Ok(())) => accepted += 1,
            Ok(Err(message)) => {
                assert!(
                    !message.trim().is_empty(),
                    "{name} case {case}: empty error"
                );
                rejected += 1;
            }
            Err(_) => panic!("{name} case {case} panicked ({} bytes)", bytes.len()),
        }
    }
    eprintln!(
        "{name}: {} cases ({accepted} read, {rejected} rejected) in {:.2} s",
        accepted + rejected,
        started.elapsed().as_secs_f64()
    );
}

#[test]
fn the_urdf_reader_survives_mutations() {
    fuzz("urdf", URDF.as_bytes(), true, &|b| {
        RobotModel::from_urdf_str(&String::from_utf8_lossy(b), |_| Ok(SHELL.to_vec()))
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

#[test]
fn the_sweep_configuration_reader_survives_mutations() {
    fuzz("toml", SweepConfig::default_text().as_bytes(), true, &|b| {
        SweepConfig::from_toml(&String::from_utf8_lossy(b))
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

fn small_table() -> Signals {
    Signals {
        rows: (0..12)
            .map(|k| SignalRow {
                time: k as f64 * 1e-3,
                q: [0.1 * k as f64; 12],
                qdot: [0.2; 12],
                tau: Some([1.5; 12]),
                tau_friction: Some([-0.3; 12]),
                tau_damping: Some([-0.05; 12]),
                base_displacement: Vector3::new(1e-3 * k as f64, 0.0, 0.0),
                ..SignalRow::default()
            })
            .collect(),
        mass: 25.5,
        gravity: 1.625,
    }
}

fn table_bytes(extension: &str) -> Vec<u8> {
    let path =
        std::env::temp_dir().join(format!("glissade-fuzz-{}.{extension}", std::process::id()));
    write_frame(&mut small_table().to_frame().expect("frame"), &path).expect("write");
    let bytes = std::fs::read(&path).expect("read");
    let _ = std::fs::remove_file(&path);
    bytes
}

#[test]
fn the_signal_table_readers_survive_mutations() {
    for (extension, parquet) in [("csv", false), ("parquet", true)] {
        fuzz(extension, &table_bytes(extension), !parquet, &|b| {
            let frame =
                read_frame_bytes(b.to_vec(), parquet, extension).map_err(|e| e.to_string())?;
            Signals::from_frame(&frame)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
    }
}

#[test]
fn the_bag_reader_survives_mutations() {
    let model = RobotModel::aliengo().expect("model");
    let scenario = common::scenario(|_| {});
    let start = StartState::on_ramp(0.0, 0.4, common::standing_joints());
    let mut world = World::new(&model, &scenario, &start).expect("world");
    let path = std::env::temp_dir().join(format!("glissade-fuzz-{}.mcap", std::process::id()));
    let mut bag = BagWriter::create(&path, &Default::default(), 1).expect("bag");
    for _ in 0..10 {
        world.step();
        bag.record(&world.observe(), &ControllerStateMsg::default())
            .expect("record");
    }
    bag.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read");
    let _ = std::fs::remove_file(&path);
    fuzz("mcap", &bytes, false, &|b| {
        decode_bag(b, "fuzz.mcap")
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

#[test]
fn the_bed_cache_reader_survives_mutations() {
    let spec = BedSpec::default();
    let centres: Vec<Vector3<f64>> = (0..40)
        .map(|i| Vector3::new(0.02 * i as f64, 0.0, 0.01))
        .collect();
    let radii = vec![0.01; centres.len()];
    let bed = Bed {
        spec,
        particles: Particles::at_rest(&spec.gravel(), centres, radii),
        from_cache: false,
    };
    fuzz("bed", &encode_cache(&bed), false, &|b| {
        decode_cache(b, &spec, Path::new("fuzz-bed.bin"))
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

/// The mutation that aborted the process inside polars (a data page claiming a negative
/// number of values, read as 2^64 - n) is refused by the layout check, with the count named.
#[test]
fn a_page_claiming_negative_values_is_refused_before_polars() {
    let bytes = include_bytes!("fixtures/parquet_negative_page_count.parquet").to_vec();
    let error = glissade::cot::parquet_layout::check_parquet_layout(bytes.clone())
        .expect_err("the layout check must refuse the file");
    assert!(error.contains("count -"), "{error}");
    let message = read_frame_bytes(bytes, true, "bad.parquet")
        .expect_err("the reader must refuse the file")
        .to_string();
    assert!(
        message.contains("bad.parquet") && message.contains("count -"),
        "{message}"
    );
}

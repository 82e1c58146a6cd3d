//! `glissade sweep`: every run of the configured grid, in parallel, each record saved at once
//! (atomically) so that an interrupted sweep resumes without redoing finished runs.
//!
//! - [`config`]: the configuration (TOML, the embedded default protocol);
//! - [`plan`]: every run of a configuration, with its stable identifier;
//! - [`shard`] and [`merge`]: one deterministic part of the plan per task of a cluster job
//!   array, and the parts combined into one sweep folder;
//! - [`traverse_block`]: every traverse policy on the crater wall, beside the grid;
//! - `work_queue`: the order in which the workers take beds and runs.

pub mod config;
mod config_checks;
pub mod folder_lock;
pub mod merge;
pub mod plan;
pub mod shard;
pub mod traverse_block;
mod work_queue;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use glissade_granular::bed::load_or_generate;
use glissade_model::{Mode, RobotModel, Scenario, ScenarioConfig};
use serde::{Deserialize, Serialize};

use crate::atomic_file::write_atomically;
use crate::episode::EpisodeSpec;
use crate::error::StudyError;
use crate::granular_run::{RigidSource, replay_granular};
use crate::rigid_run::{BagLog, run_rigid};
use crate::run_config::ControllerParams;
use crate::run_record::{RunRecord, RunStatus};
use config::SweepConfig;
use folder_lock::FolderLock;
use plan::{PlannedRun, plan};
use shard::{Shard, ShardMarker};
use work_queue::{Next, Task, WorkQueue};

/// A finished run as saved: the plan's identity plus the record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedRun {
    /// Identifier.
    pub run_id: String,
    /// Repetition index.
    pub repetition: usize,
    /// The record.
    #[serde(flatten)]
    pub record: RunRecord,
}

/// What a sweep reports while it runs (the command line draws a progress bar; a library
/// caller may ignore it: every method has a no-op default).
pub trait SweepProgress: Sync {
    /// The sweep has `pending` runs to do.
    fn start(&self, _pending: usize) {}
    /// A stage before the runs (preparing a granular bed), in words.
    fn stage(&self, _what: &str) {}
    /// One run finished; `failed` runs have failed so far.
    fn run_done(&self, _failed: usize) {}
    /// Every run finished.
    fn finish(&self) {}
}

/// A sweep that reports nothing.
pub struct Silent;

impl SweepProgress for Silent {}

/// Options of one sweep invocation.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Continue a sweep whose records are already in `out`.
    pub resume: bool,
    /// Stop after this many new runs (for staged sweeps).
    pub stop_after: Option<usize>,
    /// Keep every run's ROS 2 bag (MCAP) under `out/logs/`.
    pub keep_logs: bool,
    /// Run only this shard of the plan (a task of a cluster job array).
    pub shard: Option<Shard>,
}

/// Folder of the per-run records.
pub fn runs_dir(out: &Path) -> PathBuf {
    out.join("runs")
}

fn record_path(runs_dir: &Path, id: &str) -> PathBuf {
    runs_dir.join(format!("{id}.json"))
}

/// Checks that `options.out` can take this sweep: a fresh folder, or with `--resume` one
/// that holds the same configuration.
fn check_folder(config: &SweepConfig, options: &SweepOptions) -> Result<(), StudyError> {
    let runs_dir = runs_dir(&options.out);
    let config_path = options.out.join("config.toml");
    let existing = std::fs::read_dir(&runs_dir).map(|d| d.count()).unwrap_or(0);
    if options.resume {
        if let Ok(text) = std::fs::read_to_string(&config_path) {
            let saved = SweepConfig::from_toml(&text).map_err(|e| StudyError::Corrupt {
                path: config_path.clone(),
                what: "sweep configuration",
                message: e.to_string(),
            })?;
            if &saved != config {
                return Err(StudyError::SweepFolder(format!(
                    "{} holds a sweep with another configuration; resume it with that configuration or choose another --out",
                    options.out.display()
                )));
            }
        }
    } else if existing > 0 {
        return Err(StudyError::SweepFolder(format!(
            "{} already holds {existing} run records; pass --resume to continue that sweep or choose another --out",
            runs_dir.display()
        )));
    }
    let saved_shard = ShardMarker::read(&options.out)?.map(|m| m.shard);
    if existing > 0 && saved_shard != options.shard {
        let name =
            |s: Option<Shard>| s.map_or("the whole plan".to_string(), |s| format!("shard {s}"));
        return Err(StudyError::SweepFolder(format!(
            "{} holds {} of this sweep, not {}; resume it with the same --shard or choose another --out",
            options.out.display(),
            name(saved_shard),
            name(options.shard)
        )));
    }
    Ok(())
}

/// Runs the sweep; returns the number of runs done by this invocation.
///
/// Long on purpose: folder, lock, repairs, plan, beds and the parallel runs, one sequence.
pub fn run_sweep(
    config: &SweepConfig,
    options: &SweepOptions,
    progress: &dyn SweepProgress,
) -> Result<usize, StudyError> {
    check_folder(config, options)?;
    let runs_dir = runs_dir(&options.out);
    std::fs::create_dir_all(&runs_dir).map_err(StudyError::io(&runs_dir))?;
    let lock = FolderLock::acquire(&options.out)?;
    if let Some(owner) = &lock.took_over_from {
        note_resume(
            &options.out,
            &format!("took over the stale lock of {owner}"),
        )?;
    }
    remove_partial_files(&runs_dir)?;
    let damaged = damaged_records(config, &runs_dir);
    for (id, why) in &damaged {
        let path = record_path(&runs_dir, id);
        std::fs::remove_file(&path).map_err(StudyError::io(&path))?;
        note_resume(
            &options.out,
            &format!("re-running {id}: its record was {why}"),
        )?;
    }
    if options.keep_logs {
        let logs = options.out.join("logs");
        std::fs::create_dir_all(&logs).map_err(StudyError::io(&logs))?;
    }
    let config_text = config.to_toml()?;
    write_atomically(&options.out.join("config.toml"), config_text.as_bytes())?;
    let planned = match options.shard {
        Some(shard) => {
            let part = shard::select(config, plan(config), shard);
            ShardMarker::new(shard, &part).write(&options.out)?;
            part
        }
        None => plan(config),
    };
    let mut pending: Vec<PlannedRun> = planned
        .into_iter()
        .filter(|r| !record_path(&runs_dir, &r.id).exists())
        .collect();
    if let Some(limit) = options.stop_after {
        pending.truncate(limit);
    }
    let model = RobotModel::aliengo()?;
    progress.start(pending.len());
    let failed = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()?;
    // Longest expected runs first, each worker taking the next from one queue: the long
    // granular replays start as soon as their bed has settled, and the rigid runs fill the
    // cores until then.
    let mut order: Vec<usize> = (0..pending.len()).collect();
    let cost: Vec<f64> = pending
        .iter()
        .map(|r| shard::expected_cost(config, r))
        .collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then(a.cmp(&b)));
    let beds = bed_slopes(&pending);
    let bed_of_run: Vec<Option<usize>> = pending
        .iter()
        .map(|r| {
            (r.mode == Mode::SlideGranular)
                .then(|| beds.iter().position(|&a| a == r.slope_deg))
                .flatten()
        })
        .collect();
    // With runs that need no bed, the other worker has those to take while a bed settles
    // (the default sweep never runs out of them first), so each bed settles on a thread of
    // its own, where the DEM takes its one-thread path: the same bed, about a sixth faster
    // (BENCHMARKS.md). A worker that runs out before a bed has settled then waits instead
    // of helping. Without such runs, a worker with nothing to start helps with the bed's
    // parallel loops.
    let beds_on_one_thread = bed_of_run.iter().any(Option::is_none);
    let queue = WorkQueue::new(beds.len(), bed_of_run, &order);
    let bed_results: Vec<std::sync::Mutex<Option<Result<(), StudyError>>>> =
        beds.iter().map(|_| std::sync::Mutex::new(None)).collect();
    let results: Vec<std::sync::Mutex<Option<Result<(), StudyError>>>> = pending
        .iter()
        .map(|_| std::sync::Mutex::new(None))
        .collect();
    let run_one = |run: &PlannedRun| -> Result<(), StudyError> {
        let saved = execute(&model, config, run, options)?;
        let failures = if saved.record.status == RunStatus::Ok {
            failed.load(Ordering::Relaxed)
        } else {
            failed.fetch_add(1, Ordering::Relaxed) + 1
        };
        let json = serde_json::to_vec_pretty(&saved).map_err(|e| StudyError::Serialise {
            what: "a run record",
            message: e.to_string(),
        })?;
        write_atomically(&record_path(&runs_dir, &run.id), &json)?;
        progress.run_done(failures);
        Ok(())
    };
    let store = |slot: &std::sync::Mutex<Option<Result<(), StudyError>>>, outcome| {
        if let Ok(mut slot) = slot.lock() {
            *slot = Some(outcome);
        }
    };
    pool.scope(|scope| {
        for _ in 0..options.jobs.max(1) {
            scope.spawn(|_| {
                loop {
                    match queue.next() {
                        Next::Done => break,
                        Next::Wait => {
                            // Run a chunk of the settling bed's parallel loops; when none is
                            // pending (the bed is between two loops), pause briefly rather
                            // than spin on the queue's lock.
                            if rayon::yield_now() != Some(rayon::Yield::Executed) {
                                std::thread::sleep(std::time::Duration::from_millis(2));
                            }
                        }
                        Next::Task(Task::Bed(k)) => {
                            let outcome = if beds_on_one_thread {
                                prepare_bed_on_one_thread(config, beds[k], progress)
                            } else {
                                prepare_bed(config, beds[k], progress)
                            };
                            // A bed that failed is never marked ready: its replays must not
                            // start (they would settle it again), and the stopped queue
                            // hands out nothing more.
                            match outcome {
                                Ok(()) => queue.bed_done(k),
                                Err(_) => queue.stop(),
                            }
                            store(&bed_results[k], outcome);
                        }
                        Next::Task(Task::Run(k)) => store(&results[k], run_one(&pending[k])),
                    }
                }
            });
        }
    });
    for slot in bed_results {
        slot.into_inner().ok().flatten().transpose()?;
    }
    let results: Vec<Result<(), StudyError>> = results
        .into_iter()
        .map(|slot| {
            slot.into_inner()
                .ok()
                .flatten()
                .unwrap_or_else(|| Err(StudyError::SweepFolder("a sweep worker stopped".into())))
        })
        .collect();
    results.into_iter().collect::<Result<Vec<()>, _>>()?;
    // The traverse block, after the grid: in the whole sweep, or in shard 1 of a cluster's;
    // not in a sweep stopped early (--stop-after counts the grid's runs).
    let traverses = if options.shard.is_none_or(|s| s.index == 1) && options.stop_after.is_none() {
        traverse_block::run_traverse_block(config, &options.out, options.jobs, &|done, total| {
            progress.stage(&format!("traverse block: {done} of {total} traverses"))
        })?
    } else {
        0
    };
    progress.finish();
    Ok(pending.len() + traverses)
}

/// The saved records of `config`'s plan that cannot be read back (truncated by a crash, or
/// corrupt), with the reason.
fn damaged_records(config: &SweepConfig, runs_dir: &Path) -> Vec<(String, String)> {
    plan(config)
        .into_iter()
        .filter_map(|run| {
            let path = record_path(runs_dir, &run.id);
            let text = std::fs::read_to_string(&path).ok()?;
            serde_json::from_str::<SavedRun>(&text)
                .err()
                .map(|e| (run.id, format!("unreadable ({e})")))
        })
        .collect()
}

/// Removes the temporary files of records a killed sweep was writing (a record is written to
/// `<id>.json.tmp` and renamed; the rename is what makes it count).
fn remove_partial_files(runs_dir: &Path) -> Result<(), StudyError> {
    let entries = std::fs::read_dir(runs_dir).map_err(StudyError::io(runs_dir))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "tmp") {
            std::fs::remove_file(&path).map_err(StudyError::io(&path))?;
        }
    }
    Ok(())
}

/// Name of the file that lists what resumes repaired (read by `summary.md`).
pub const RESUME_LOG: &str = "resume.log";

/// Appends `line` to the folder's resume log.
fn note_resume(out: &Path, line: &str) -> Result<(), StudyError> {
    use std::io::Write;
    let path = out.join(RESUME_LOG);
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(StudyError::io(&path))?;
    writeln!(file, "{line}").map_err(StudyError::io(&path))
}

/// Prepares (settles and caches) every granular bed of `config`'s plan, so that the tasks of
/// a cluster sweep find them in the cache (`glissade sweep --prepare-beds`). Returns how many
/// beds the plan needs.
pub fn prepare_granular_beds(
    config: &SweepConfig,
    progress: &dyn SweepProgress,
) -> Result<usize, StudyError> {
    prepare_beds(config, &plan(config), progress)
}

/// The slopes of the granular beds that `pending` runs need, in plan order.
fn bed_slopes(pending: &[PlannedRun]) -> Vec<f64> {
    let mut slopes: Vec<f64> = Vec::new();
    for run in pending.iter().filter(|r| r.mode == Mode::SlideGranular) {
        if !slopes.contains(&run.slope_deg) {
            slopes.push(run.slope_deg);
        }
    }
    slopes
}

/// Granular beds are generated once per slope, before the replays that share them.
fn prepare_beds(
    config: &SweepConfig,
    pending: &[PlannedRun],
    progress: &dyn SweepProgress,
) -> Result<usize, StudyError> {
    let slopes = bed_slopes(pending);
    for &slope in &slopes {
        prepare_bed(config, slope, progress)?;
    }
    Ok(slopes.len())
}

/// [`prepare_bed`] in a rayon pool of one thread.
fn prepare_bed_on_one_thread(
    config: &SweepConfig,
    slope_deg: f64,
    progress: &dyn SweepProgress,
) -> Result<(), StudyError> {
    on_one_thread(|| prepare_bed(config, slope_deg, progress))?
}

/// Runs `task` in a rayon pool of one thread, called from an OS thread of its own while the
/// sweep's worker waits for it. A worker that called the pool's `install` itself would, while
/// it waited, take queued jobs of its own pool (rayon's cross-pool wait steals): another
/// worker's queue loop, which may wait for this very task to finish, and never would.
fn on_one_thread<T: Send>(task: impl FnOnce() -> T + Send) -> Result<T, StudyError> {
    let one_core = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    Ok(std::thread::scope(|scope| {
        scope
            .spawn(|| one_core.install(task))
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    }))
}

/// Loads the granular bed at `slope_deg` from the cache, or settles and caches it.
fn prepare_bed(
    config: &SweepConfig,
    slope_deg: f64,
    progress: &dyn SweepProgress,
) -> Result<(), StudyError> {
    let spec = config.granular.bed.bed_spec(slope_deg, config.gravity_mps2);
    let what = format!("preparing the granular bed at {slope_deg} deg");
    progress.stage(&what);
    let mut shown = 0;
    load_or_generate(&spec, &config.granular.bed.cache_dir, &mut |fraction| {
        let percent = (100.0 * fraction) as u32;
        if percent > shown {
            shown = percent;
            progress.stage(&format!("{what}: {percent} %"));
        }
    })?;
    Ok(())
}

fn execute(
    model: &RobotModel,
    config: &SweepConfig,
    run: &PlannedRun,
    options: &SweepOptions,
) -> Result<SavedRun, StudyError> {
    // The engine's fidelity is the run's grid's.
    let (substeps, mass_matrix_every_substep) = match run.mode {
        Mode::Walk => (config.walk.substeps, config.walk.mass_matrix_every_substep),
        Mode::Slide | Mode::SlideGranular => (
            config.slide.substeps,
            config.slide.mass_matrix_every_substep,
        ),
    };
    let time_step_s = config.time_step_s(run.mode, run.setup.terrain);
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: run.slope_deg,
        gravity_mps2: config.gravity_mps2,
        mu_s: run.mu_s,
        seed: run.seed,
        actuators: run.setup.actuators,
        substeps,
        time_step_s,
        mass_matrix_every_substep,
        composite_mass_matrix: config.composite_mass_matrix,
        // Room for the settle phase, the window and the timeout's worth of slow progress.
        ramp_length_m: (config.distance_m + 4.0).max(6.0),
        terrain: run.setup.terrain,
        soil: run.setup.soil.unwrap_or_default(),
        ..ScenarioConfig::default()
    })?;
    let params =
        ControllerParams::with_walker(run.setup.walker.unwrap_or(config.walker), run.speed_mps);
    let spec = EpisodeSpec::with_distance(run.mode, run.speed_mps, config.distance_m);
    let record = if run.mode == Mode::SlideGranular {
        let source = RigidSource::simulate(model, &scenario, &params, &spec)?;
        // A replay on a core of its own: the other workers are busy with runs of their own,
        // so splitting its loops would only add hand-offs, and with one thread the DEM sums
        // each pair's load as it goes (`GranularSystem::compute_forces`: the same numbers).
        on_one_thread(|| replay_granular(model, &source, &config.granular.bed, &mut |_, _| {}))??
            .record
    } else {
        let bag_path = options.out.join("logs").join(format!("{}.mcap", run.id));
        let log = options.keep_logs.then_some(BagLog {
            path: &bag_path,
            every: 1,
        });
        run_rigid(model, &scenario, &params, &spec, log)?.record
    };
    Ok(SavedRun {
        run_id: run.id.clone(),
        repetition: run.repetition,
        record,
    })
}

/// The saved runs of `config` that exist in `out`, in plan order.
pub fn load_runs(config: &SweepConfig, out: &Path) -> Result<Vec<SavedRun>, StudyError> {
    let dir = runs_dir(out);
    let mut runs = Vec::new();
    for planned in plan(config) {
        let path = record_path(&dir, &planned.id);
        if !path.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(StudyError::io(&path))?;
        let saved: SavedRun = serde_json::from_str(&text).map_err(|e| StudyError::Corrupt {
            path: path.clone(),
            what: "run record",
            message: e.to_string(),
        })?;
        runs.push(saved);
    }
    Ok(runs)
}

/// The configuration saved in the sweep folder `dir`.
pub fn load_config(dir: &Path) -> Result<SweepConfig, StudyError> {
    let path = dir.join("config.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        StudyError::SweepFolder(format!(
            "{} is not a sweep folder (no readable config.toml: {e})",
            dir.display()
        ))
    })?;
    SweepConfig::from_toml(&text).map_err(|e| StudyError::Corrupt {
        path,
        what: "sweep configuration",
        message: e.to_string(),
    })
}

//! `glissade sweep`: every run of the configured grid, in parallel, each record saved at once
//! (atomically) so that an interrupted sweep resumes without redoing finished runs, then the
//! analysis and the figures.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, bail};
use glissade_control::slide::SlideParams;
use glissade_control::walk::WalkParams;
use glissade_sim::{RobotModel, Scenario, ScenarioConfig};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::episode::EpisodeSpec;
use crate::granular_run::{replay_granular, rigid_source};
use crate::locomotion_run::{BagLog, ControllerParams, run_mode_logged};
use crate::run_record::{Mode, RunRecord, RunStatus};
use crate::sweep_config::SweepConfig;
use glissade_sim::granular::bed::load_or_generate;

/// One planned run.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Stable identifier, also the record's file name.
    pub id: String,
    /// Mode.
    pub mode: Mode,
    /// Slope, degrees.
    pub slope_deg: f64,
    /// Commanded speed, m/s.
    pub speed_mps: f64,
    /// Torso static friction (the scenario default 0.6 for walking, where it plays no part).
    pub mu_s: f64,
    /// Repetition index.
    pub repetition: usize,
    /// Seed of the run.
    pub seed: u64,
}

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

/// Walking runs carry the scenario's default torso friction.
const WALK_MU_S: f64 = 0.6;

/// Every run of `config`, walking first, in a fixed order.
pub fn plan(config: &SweepConfig) -> Vec<PlannedRun> {
    let mut runs = Vec::new();
    for &slope in &config.walk.slopes_deg {
        for &speed in &config.walk.speeds_mps {
            for r in 0..config.repetitions {
                runs.push(PlannedRun {
                    id: format!("walk-a{slope:04.1}-v{speed:.2}-r{r:02}"),
                    mode: Mode::Walk,
                    slope_deg: slope,
                    speed_mps: speed,
                    mu_s: WALK_MU_S,
                    repetition: r,
                    seed: config.seed + r as u64,
                });
            }
        }
    }
    for &slope in &config.slide.slopes_deg {
        for &mu in &config.slide.mu_s {
            for r in 0..config.repetitions {
                runs.push(PlannedRun {
                    id: format!("slide-a{slope:04.1}-mu{mu:.2}-r{r:02}"),
                    mode: Mode::Slide,
                    slope_deg: slope,
                    speed_mps: config.slide.speed_mps,
                    mu_s: mu,
                    repetition: r,
                    seed: config.seed + r as u64,
                });
            }
        }
    }
    if config.granular.enabled {
        for &slope in &config.granular.slopes_deg {
            for &mu in &config.granular.mu_s {
                for r in 0..config.granular.repetitions {
                    runs.push(PlannedRun {
                        id: format!("granular-a{slope:04.1}-mu{mu:.2}-r{r:02}"),
                        mode: Mode::SlideGranular,
                        slope_deg: slope,
                        speed_mps: config.slide.speed_mps,
                        mu_s: mu,
                        repetition: r,
                        seed: config.seed + r as u64,
                    });
                }
            }
        }
    }
    runs
}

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
    /// Show a progress bar.
    pub progress: bool,
}

/// Folder of the per-run records.
pub fn runs_dir(out: &Path) -> PathBuf {
    out.join("runs")
}

/// Runs the sweep; returns the number of runs done by this invocation.
pub fn run_sweep(config: &SweepConfig, options: &SweepOptions) -> anyhow::Result<usize> {
    let runs_dir = runs_dir(&options.out);
    let config_path = options.out.join("config.toml");
    let existing = std::fs::read_dir(&runs_dir).map(|d| d.count()).unwrap_or(0);
    if options.resume {
        if let Ok(saved) = std::fs::read_to_string(&config_path) {
            let saved =
                SweepConfig::from_toml(&saved).context("the configuration saved with the sweep")?;
            if &saved != config {
                bail!(
                    "{} holds a sweep with another configuration; resume it with that configuration or choose another --out",
                    options.out.display()
                );
            }
        }
    } else if existing > 0 {
        bail!(
            "{} already holds {existing} run records; pass --resume to continue that sweep or choose another --out",
            runs_dir.display()
        );
    }
    std::fs::create_dir_all(&runs_dir)
        .with_context(|| format!("creating {}", runs_dir.display()))?;
    if options.keep_logs {
        std::fs::create_dir_all(options.out.join("logs"))?;
    }
    write_atomically(&config_path, config.to_toml().as_bytes())?;
    let mut pending: Vec<PlannedRun> = plan(config)
        .into_iter()
        .filter(|r| !record_path(&runs_dir, &r.id).exists())
        .collect();
    if let Some(limit) = options.stop_after {
        pending.truncate(limit);
    }
    let model = RobotModel::aliengo().context("built-in robot model")?;
    let bar = if options.progress {
        ProgressBar::new(pending.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta_precise}, {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("0 failed");
    // Granular beds are generated once per slope, before the replays that share them.
    let mut beds_ready: Vec<f64> = Vec::new();
    for run in pending.iter().filter(|r| r.mode == Mode::SlideGranular) {
        if beds_ready.contains(&run.slope_deg) {
            continue;
        }
        beds_ready.push(run.slope_deg);
        let spec = config
            .granular
            .bed
            .bed_spec(run.slope_deg, config.gravity_mps2);
        bar.set_message(format!(
            "preparing the granular bed at {} deg",
            run.slope_deg
        ));
        load_or_generate(&spec, &config.granular.bed.cache_dir, &mut |_| {})?;
        bar.set_message("0 failed");
    }
    let failed = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()?;
    let results: Vec<anyhow::Result<()>> = pool.install(|| {
        pending
            .par_iter()
            .map(|run| {
                let saved = execute(&model, config, run, options)?;
                if saved.record.status != RunStatus::Ok {
                    let n = failed.fetch_add(1, Ordering::Relaxed) + 1;
                    bar.set_message(format!("{n} failed"));
                }
                let json = serde_json::to_vec_pretty(&saved)?;
                write_atomically(&record_path(&runs_dir, &run.id), &json)?;
                bar.inc(1);
                Ok(())
            })
            .collect()
    });
    bar.finish();
    for r in results {
        r?;
    }
    Ok(pending.len())
}

fn record_path(runs_dir: &Path, id: &str) -> PathBuf {
    runs_dir.join(format!("{id}.json"))
}

fn execute(
    model: &RobotModel,
    config: &SweepConfig,
    run: &PlannedRun,
    options: &SweepOptions,
) -> anyhow::Result<SavedRun> {
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: run.slope_deg,
        gravity_mps2: config.gravity_mps2,
        mu_s: run.mu_s,
        seed: run.seed,
        // Room for the settle phase, the window and the timeout's worth of slow progress.
        ramp_length_m: (config.distance_m + 4.0).max(6.0),
        ..ScenarioConfig::default()
    })?;
    let params = ControllerParams {
        walk: WalkParams {
            speed_mps: run.speed_mps,
            ..WalkParams::default()
        },
        slide: SlideParams {
            speed_mps: run.speed_mps,
            ..SlideParams::default()
        },
    };
    let spec = EpisodeSpec::with_distance(run.mode, run.speed_mps, config.distance_m);
    if run.mode == Mode::SlideGranular {
        let source = rigid_source(model, &scenario, &params, &spec)
            .with_context(|| format!("rigid run of {}", run.id))?;
        let replay = replay_granular(model, &source, &config.granular.bed, &mut |_, _| {})
            .with_context(|| format!("run {}", run.id))?;
        return Ok(SavedRun {
            run_id: run.id.clone(),
            repetition: run.repetition,
            record: replay.record,
        });
    }
    let bag_path = options.out.join("logs").join(format!("{}.mcap", run.id));
    let log = options.keep_logs.then(|| BagLog {
        path: &bag_path,
        every: 1,
    });
    let episode = run_mode_logged(model, &scenario, &params, &spec, log)
        .with_context(|| format!("run {}", run.id))?;
    Ok(SavedRun {
        run_id: run.id.clone(),
        repetition: run.repetition,
        record: episode.record,
    })
}

/// Writes `bytes` to a temporary file beside `path`, then renames it into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}

/// The saved runs of `config` that exist in `out`, in plan order.
pub fn load_runs(config: &SweepConfig, out: &Path) -> anyhow::Result<Vec<SavedRun>> {
    let dir = runs_dir(out);
    let mut runs = Vec::new();
    for planned in plan(config) {
        let path = record_path(&dir, &planned.id);
        if !path.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let saved: SavedRun = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a run record", path.display()))?;
        runs.push(saved);
    }
    Ok(runs)
}

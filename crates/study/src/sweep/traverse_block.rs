//! The sweep's traverse block: every policy on the default course at each torso friction,
//! with repetitions (seeds seed .. seed + repetitions - 1). Each traverse's record is saved
//! at once (atomically) under `traverse/`, so an interrupted sweep resumes without redoing
//! it; the table `traverse.csv`, the figure `traverse.png`/`.svg` and the section of
//! `summary.md` are made from the saved records.
//!
//! A sharded sweep runs the block in shard 1 (the traverses are few and long); `merge`
//! copies its records.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glissade_cot::stats::mean_interval;
use glissade_model::RobotModel;
use serde::{Deserialize, Serialize};

use crate::atomic_file::write_atomically;
use crate::error::StudyError;
use crate::run_record::RunStatus;
use crate::sweep::config::SweepConfig;
use crate::traverse::figure::draw_traverse_figure;
use crate::traverse::locomotion_map::LocomotionMap;
use crate::traverse::policy::PolicyKind;
use crate::traverse::profile_file::default_course;
use crate::traverse::record::TraverseRecord;
use crate::traverse::{TraverseSettings, run_traverse};

/// The block's configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraverseBlock {
    /// Whether the sweep runs it (`glissade sweep --traverse` also turns it on).
    pub enabled: bool,
    /// Torso static friction of each traverse.
    pub mu_s: Vec<f64>,
    /// Repetitions of every policy at every friction.
    pub repetitions: usize,
}

impl Default for TraverseBlock {
    /// The acceptance block (mu_s 0.4, 0.6, 0.8; 5 repetitions), disabled.
    fn default() -> Self {
        Self {
            enabled: false,
            mu_s: vec![0.4, 0.6, 0.8],
            repetitions: 5,
        }
    }
}

/// One planned traverse.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedTraverse {
    /// Identifier, also the record's file name.
    pub id: String,
    /// The policy.
    pub policy: PolicyKind,
    /// Torso friction.
    pub mu_s: f64,
    /// Repetition index.
    pub repetition: usize,
    /// Seed.
    pub seed: u64,
}

/// Every traverse of `config`'s block (none when it is disabled).
pub fn plan_traverses(config: &SweepConfig) -> Vec<PlannedTraverse> {
    let block = &config.traverse;
    if !block.enabled {
        return Vec::new();
    }
    let mut out = Vec::new();
    for &mu_s in &block.mu_s {
        for repetition in 0..block.repetitions {
            for policy in PolicyKind::ALL {
                out.push(PlannedTraverse {
                    id: format!("traverse-{}-mu{mu_s:.2}-r{repetition:02}", policy.label()),
                    policy,
                    mu_s,
                    repetition,
                    seed: config.seed + repetition as u64,
                });
            }
        }
    }
    out
}

/// Folder of the traverse records.
pub fn traverse_dir(out: &Path) -> PathBuf {
    out.join("traverse")
}

fn record_path(out: &Path, id: &str) -> PathBuf {
    traverse_dir(out).join(format!("{id}.json"))
}

/// Runs the block's traverses that have no record yet in `out`, on `jobs` threads; calls
/// `done(finished, total)` after each. Returns how many it ran.
pub fn run_traverse_block(
    config: &SweepConfig,
    out: &Path,
    jobs: usize,
    done: &(dyn Fn(usize, usize) + Sync),
) -> Result<usize, StudyError> {
    let planned = plan_traverses(config);
    if planned.is_empty() {
        return Ok(0);
    }
    let dir = traverse_dir(out);
    std::fs::create_dir_all(&dir).map_err(StudyError::io(&dir))?;
    let pending: Vec<&PlannedTraverse> = planned
        .iter()
        .filter(|t| !record_path(out, &t.id).exists())
        .collect();
    let model = RobotModel::aliengo()?;
    let course = default_course()?;
    let map = LocomotionMap::embedded()?;
    let finished = std::sync::atomic::AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()?;
    pool.install(|| {
        use rayon::prelude::*;
        pending.par_iter().try_for_each(|t| {
            let mut settings = TraverseSettings::new(t.mu_s, t.seed);
            settings.gravity_mps2 = config.gravity_mps2;
            let record = run_traverse(&model, &course, &map, t.policy, &settings, None)?;
            let json = serde_json::to_vec_pretty(&record).map_err(|e| StudyError::Serialise {
                what: "a traverse record",
                message: e.to_string(),
            })?;
            write_atomically(&record_path(out, &t.id), &json)?;
            let n = finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            done(n, pending.len());
            Ok::<(), StudyError>(())
        })
    })?;
    Ok(pending.len())
}

/// The saved traverse records of `config`'s block in `out`, in plan order.
pub fn load_traverses(config: &SweepConfig, out: &Path) -> Result<Vec<TraverseRecord>, StudyError> {
    let mut records = Vec::new();
    for t in plan_traverses(config) {
        let path = record_path(out, &t.id);
        if !path.exists() {
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(StudyError::io(&path))?;
        let record = serde_json::from_str(&text).map_err(|e| StudyError::Corrupt {
            path: path.clone(),
            what: "traverse record",
            message: e.to_string(),
        })?;
        records.push(record);
    }
    Ok(records)
}

/// One line of the block's summary: a policy at a friction.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicySummary {
    /// The policy.
    pub policy: PolicyKind,
    /// Torso friction.
    pub mu_s: f64,
    /// Traverses that reached the end, and those that failed.
    pub n_ok: usize,
    /// Failed traverses.
    pub n_failed: usize,
    /// Energy of the successful traverses: mean and 95 % interval, J.
    pub energy_mean_j: Option<f64>,
    /// 95 % interval of the mean energy, J.
    pub energy_ci95_j: Option<(f64, f64)>,
    /// Mean CoT.
    pub cot_mean: Option<f64>,
    /// Mean number of transitions.
    pub transitions_mean: f64,
    /// The failures' causes.
    pub failures: Vec<String>,
}

/// The per-policy, per-friction statistics of `records`.
pub fn summarise_traverses(records: &[TraverseRecord]) -> Vec<PolicySummary> {
    let mut frictions: Vec<f64> = records.iter().map(|r| r.mu_s).collect();
    frictions.sort_by(f64::total_cmp);
    frictions.dedup();
    let mut out = Vec::new();
    for &mu_s in &frictions {
        for policy in PolicyKind::ALL {
            let runs: Vec<&TraverseRecord> = records
                .iter()
                .filter(|r| r.policy == policy && r.mu_s == mu_s)
                .collect();
            if runs.is_empty() {
                continue;
            }
            let ok: Vec<&&TraverseRecord> =
                runs.iter().filter(|r| r.status == RunStatus::Ok).collect();
            let energy = mean_interval(&ok.iter().map(|r| r.energy_j).collect::<Vec<_>>());
            let cot = mean_interval(&ok.iter().filter_map(|r| r.cot).collect::<Vec<_>>());
            out.push(PolicySummary {
                policy,
                mu_s,
                n_ok: ok.len(),
                n_failed: runs.len() - ok.len(),
                energy_mean_j: energy.mean,
                energy_ci95_j: energy.ci95,
                cot_mean: cot.mean,
                transitions_mean: runs.iter().map(|r| r.transitions as f64).sum::<f64>()
                    / runs.len() as f64,
                failures: runs
                    .iter()
                    .filter_map(|r| {
                        r.failure
                            .as_ref()
                            .map(|f| format!("seed {}: {} ({f})", r.seed, r.status.label()))
                    })
                    .collect(),
            });
        }
    }
    out
}

/// Writes `traverse.csv` (one row per traverse) and the figure (repetition 0 of every policy
/// at every friction) into `out`.
pub fn write_traverse_outputs(config: &SweepConfig, out: &Path) -> Result<(), StudyError> {
    let records = load_traverses(config, out)?;
    if records.is_empty() {
        return Ok(());
    }
    let mut csv = String::from(
        "policy,mu_s,seed,status,energy_j,distance_m,duration_s,cot,transitions,transition_energy_j,mu_s_estimate,failure\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for r in &records {
        writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},\"{}\"",
            r.policy.label(),
            r.mu_s,
            r.seed,
            r.status.label(),
            r.energy_j,
            r.distance_m,
            r.duration_s,
            opt(r.cot),
            r.transitions,
            r.transition_energy_j,
            opt(r.mu_s_estimate),
            r.failure.as_deref().unwrap_or("").replace('"', "'")
        )?;
    }
    write_atomically(&out.join("traverse.csv"), csv.as_bytes())?;
    let first = config.seed;
    let shown: Vec<TraverseRecord> = records.into_iter().filter(|r| r.seed == first).collect();
    if !shown.is_empty() {
        draw_traverse_figure(&out.join("traverse.png"), &default_course()?, &shown)?;
    }
    Ok(())
}

/// The block's section of `summary.md` (empty when the block has no record).
pub fn traverse_section(config: &SweepConfig, out: &Path) -> Result<String, StudyError> {
    let records = load_traverses(config, out)?;
    let mut s = String::new();
    if records.is_empty() {
        return Ok(s);
    }
    let summary = summarise_traverses(&records);
    writeln!(s, "## Traverse of the crater wall\n")?;
    writeln!(
        s,
        "Every policy on the default course (configs/crater_wall.toml), {} repetitions at each torso friction; energy over the traverse, mean and 95 % interval of the traverses that reached the end (failures are counted, never averaged). Figure: `traverse.png` (repetition 0). Table: `traverse.csv`.\n",
        config.traverse.repetitions
    )?;
    writeln!(
        s,
        "| mu_s | policy | ok / failed | energy (J) | 95 % interval (J) | CoT | transitions |"
    )?;
    writeln!(s, "|---|---|---|---|---|---|---|")?;
    let fmt =
        |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    for p in &summary {
        writeln!(
            s,
            "| {} | {} | {} / {} | {} | {} | {} | {:.1} |",
            p.mu_s,
            p.policy.label(),
            p.n_ok,
            p.n_failed,
            fmt(p.energy_mean_j, 0),
            p.energy_ci95_j
                .map_or("-".to_string(), |(lo, hi)| format!("{lo:.0} to {hi:.0}")),
            fmt(p.cot_mean, 3),
            p.transitions_mean
        )?;
    }
    writeln!(s)?;
    let frictions: Vec<f64> = {
        let mut v: Vec<f64> = summary.iter().map(|p| p.mu_s).collect();
        v.dedup();
        v
    };
    for mu_s in frictions {
        let energy = |policy: PolicyKind| {
            summary
                .iter()
                .find(|p| p.mu_s == mu_s && p.policy == policy && p.n_failed == 0)
                .and_then(|p| p.energy_mean_j)
        };
        let best_fixed = match (energy(PolicyKind::Walk), energy(PolicyKind::Slide)) {
            (Some(w), Some(sl)) if w <= sl => Some(("walk", w)),
            (Some(_), Some(sl)) => Some(("slide", sl)),
            (Some(w), None) => Some(("walk", w)),
            (None, Some(sl)) => Some(("slide", sl)),
            (None, None) => None,
        };
        if let (Some(a), Some(o), Some((name, b))) = (
            energy(PolicyKind::Adaptive),
            energy(PolicyKind::Oracle),
            best_fixed,
        ) {
            writeln!(
                s,
                "- mu_s {mu_s}: adaptive {a:.0} J is {:+.1} % against the oracle ({o:.0} J) and {:+.1} % against the better fixed mode ({name}, {b:.0} J).",
                100.0 * (a / o - 1.0),
                100.0 * (a / b - 1.0)
            )?;
        }
    }
    let failures: Vec<String> = summary
        .iter()
        .flat_map(|p| {
            p.failures
                .iter()
                .map(move |f| format!("- {} at mu_s {}: {f}", p.policy.label(), p.mu_s))
        })
        .collect();
    if !failures.is_empty() {
        writeln!(s, "\nFailed traverses:\n")?;
        for f in failures {
            writeln!(s, "{f}")?;
        }
    }
    writeln!(s)?;
    Ok(s)
}

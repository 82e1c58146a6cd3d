//! `glissade analyze`: the saved runs of a sweep turned into the results tables
//! (`runs.parquet`, `runs.csv`, `conditions.csv`, `crossings.csv`).

use std::path::Path;

use glissade_cot::crossing::{Crossing, SlopeSeries, Verdict, transition_angles};
use glissade_cot::signals::write_frame;
use glissade_cot::stats::{ConditionStats, RunOutcome, condition_stats, stats_frame};
use glissade_model::{Mode, RunSetup};
use polars::prelude::*;

use crate::error::StudyError;
use crate::run_record::{GranularSummary, MpcSummary, RunStatus};
use crate::sweep::SavedRun;
use crate::sweep::config::SweepConfig;

/// Delta CoT of one (speed, mu_s) pair over the shared slopes, for one walking setup (and
/// the sliding runs on the same actuators and ground).
#[derive(Clone, Debug)]
pub struct PairResult {
    /// The walking setup (walker preset and actuators).
    pub setup: RunSetup,
    /// Walking speed, m/s.
    pub speed_mps: f64,
    /// Sliding mu_s.
    pub mu_s: f64,
    /// Slopes where both modes have ok runs, degrees.
    pub slopes: Vec<f64>,
    /// Mean Delta CoT at those slopes.
    pub delta: Vec<f64>,
    /// Half width of its 95 % interval (the two modes' half widths in quadrature).
    pub delta_half_width: Vec<f64>,
    /// The verdict with the transition angles.
    pub verdict: Verdict,
}

/// Everything the figures and the summary need.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The main walking setup (the figures show it; `summary.md` compares the others).
    pub main_setup: RunSetup,
    /// The main walking setup on regolith, when the sweep has a regolith block (it has its
    /// own figures and its own section of `summary.md`).
    pub regolith_setup: Option<RunSetup>,
    /// Per-condition statistics.
    pub conditions: Vec<ConditionStats>,
    /// The comparison pairs.
    pub pairs: Vec<PairResult>,
    /// Number of runs in the table, and of failed ones.
    pub runs: usize,
    /// Failed runs.
    pub failed: usize,
}

fn frame_error(what: &'static str) -> impl FnOnce(PolarsError) -> StudyError {
    move |e| StudyError::Output {
        what: what.into(),
        message: e.to_string(),
    }
}

/// The runs table: one row per run, every record field.
///
/// Long on purpose: one column per record field, in the table's column order.
pub fn runs_frame(runs: &[SavedRun]) -> Result<DataFrame, StudyError> {
    let f = |get: fn(&SavedRun) -> f64| -> Vec<f64> { runs.iter().map(get).collect() };
    let mpc = |get: fn(&MpcSummary) -> f64| -> Vec<Option<f64>> {
        runs.iter()
            .map(|r| r.record.mpc.as_ref().map(get))
            .collect()
    };
    let granular = |get: fn(&GranularSummary) -> f64| -> Vec<Option<f64>> {
        runs.iter()
            .map(|r| r.record.granular.as_ref().map(get))
            .collect()
    };
    let frame = DataFrame::new(vec![
        Column::new(
            "run_id".into(),
            runs.iter().map(|r| r.run_id.clone()).collect::<Vec<_>>(),
        ),
        Column::new(
            "mode".into(),
            runs.iter()
                .map(|r| r.record.conditions.mode.label())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "walker".into(),
            runs.iter()
                .map(|r| r.record.conditions.setup.walker.map(|w| w.label()))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "actuators".into(),
            runs.iter()
                .map(|r| r.record.conditions.setup.actuators.label())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "terrain".into(),
            runs.iter()
                .map(|r| r.record.conditions.setup.terrain.label())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "soil".into(),
            runs.iter()
                .map(|r| r.record.conditions.setup.soil.map(|s| s.label()))
                .collect::<Vec<_>>(),
        ),
        Column::new("slope_deg".into(), f(|r| r.record.conditions.slope_deg)),
        Column::new("speed_mps".into(), f(|r| r.record.conditions.speed_mps)),
        Column::new("mu_s".into(), f(|r| r.record.conditions.mu_s)),
        Column::new("mu_d".into(), f(|r| r.record.conditions.mu_d)),
        Column::new(
            "gravity_mps2".into(),
            f(|r| r.record.conditions.gravity_mps2),
        ),
        Column::new(
            "repetition".into(),
            runs.iter().map(|r| r.repetition as u32).collect::<Vec<_>>(),
        ),
        Column::new(
            "seed".into(),
            runs.iter()
                .map(|r| r.record.conditions.seed)
                .collect::<Vec<_>>(),
        ),
        Column::new("energy_j".into(), f(|r| r.record.energy_j)),
        Column::new("distance_m".into(), f(|r| r.record.distance_m)),
        Column::new("duration_s".into(), f(|r| r.record.duration_s)),
        Column::new("mean_speed_mps".into(), f(|r| r.record.mean_speed_mps)),
        Column::new(
            "cot".into(),
            runs.iter().map(|r| r.record.cot).collect::<Vec<_>>(),
        ),
        Column::new(
            "friction_heat_j".into(),
            runs.iter()
                .map(|r| r.record.friction_heat_j)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "damping_heat_j".into(),
            runs.iter()
                .map(|r| r.record.damping_heat_j)
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "status".into(),
            runs.iter()
                .map(|r| r.record.status.label())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "failure".into(),
            runs.iter()
                .map(|r| r.record.failure.clone())
                .collect::<Vec<_>>(),
        ),
        Column::new("mass_kg".into(), f(|r| r.record.mass_kg)),
        Column::new("mpc_solves".into(), mpc(|m| m.solves as f64)),
        Column::new("mpc_failures".into(), mpc(|m| m.failures as f64)),
        Column::new("mpc_inaccurate".into(), mpc(|m| m.inaccurate as f64)),
        Column::new(
            "granular_particle_diameter_m".into(),
            granular(|g| g.particle_diameter_m),
        ),
        Column::new(
            "granular_youngs_modulus_pa".into(),
            granular(|g| g.youngs_modulus_pa),
        ),
        Column::new(
            "granular_particles".into(),
            granular(|g| g.particles as f64),
        ),
        Column::new(
            "granular_max_active".into(),
            granular(|g| g.max_active_particles as f64),
        ),
        Column::new(
            "granular_min_floor_clearance_m".into(),
            granular(|g| g.min_floor_clearance_m),
        ),
        Column::new(
            "granular_min_side_clearance_m".into(),
            granular(|g| g.min_side_clearance_m),
        ),
        Column::new(
            "granular_torso_force_normal_n".into(),
            granular(|g| g.mean_torso_force_n[2]),
        ),
        Column::new(
            "granular_rigid_cot".into(),
            runs.iter()
                .map(|r| r.record.granular.as_ref().and_then(|g| g.rigid_cot))
                .collect::<Vec<_>>(),
        ),
    ])
    .map_err(frame_error("runs table"))?;
    Ok(frame)
}

/// Wall-clock MPC solve times per walking run. They are measurements of this machine, not
/// results, so they live apart from the runs table (which is identical for any `--jobs` and
/// after a resume).
pub fn timing_frame(runs: &[SavedRun]) -> Result<DataFrame, StudyError> {
    let walking: Vec<&SavedRun> = runs.iter().filter(|r| r.record.mpc.is_some()).collect();
    let get = |f: fn(&MpcSummary) -> f64| -> Vec<f64> {
        walking
            .iter()
            .filter_map(|r| r.record.mpc.as_ref().map(f))
            .collect()
    };
    DataFrame::new(vec![
        Column::new(
            "run_id".into(),
            walking.iter().map(|r| r.run_id.clone()).collect::<Vec<_>>(),
        ),
        Column::new("mpc_solve_ms_median".into(), get(|m| m.solve_ms_median)),
        Column::new("mpc_solve_ms_p99".into(), get(|m| m.solve_ms_p99)),
        Column::new("mpc_mean_iterations".into(), get(|m| m.mean_iterations)),
    ])
    .map_err(frame_error("MPC timing table"))
}

fn series(
    conditions: &[ConditionStats],
    slopes: &[f64],
    pick: impl Fn(&ConditionStats) -> bool,
) -> SlopeSeries {
    let mut sorted = slopes.to_vec();
    sorted.sort_by(f64::total_cmp);
    let samples = sorted
        .iter()
        .map(|s| {
            conditions
                .iter()
                .find(|c| c.slope_deg == *s && pick(c))
                .map(|c| c.samples.clone())
                .unwrap_or_default()
        })
        .collect();
    SlopeSeries {
        slopes: sorted,
        samples,
    }
}

fn half_width(
    conditions: &[ConditionStats],
    slope: f64,
    pick: impl Fn(&ConditionStats) -> bool,
) -> f64 {
    conditions
        .iter()
        .find(|c| c.slope_deg == slope && pick(c))
        .and_then(|c| Some(c.cot_ci95_high? - c.cot_mean?))
        .unwrap_or(0.0)
}

/// Delta CoT of the pair (`v`, `mu`) for the walking setup `walk_setup`, against the
/// sliding runs on the same actuators and ground.
fn pair(
    config: &SweepConfig,
    conditions: &[ConditionStats],
    walk_setup: RunSetup,
    (v, mu): (f64, f64),
) -> PairResult {
    let slide_setup = walk_setup.without_walker();
    let is_walk =
        |c: &ConditionStats| c.mode == Mode::Walk && c.setup == walk_setup && c.speed_mps == v;
    let is_slide =
        |c: &ConditionStats| c.mode == Mode::Slide && c.setup == slide_setup && c.mu_s == mu;
    let walk = series(conditions, &config.walk.slopes_deg, is_walk);
    let slide = series(conditions, &config.slide.slopes_deg, is_slide);
    let seed = config.seed ^ ((v * 1000.0) as u64) << 16 ^ ((mu * 1000.0) as u64) << 32;
    let verdict = transition_angles(&walk, &slide, config.comparison.bootstrap_replicates, seed);
    let mut slopes = Vec::new();
    let mut delta = Vec::new();
    let mut half = Vec::new();
    for (i, s) in walk.slopes.iter().enumerate() {
        let Some(j) = slide.slopes.iter().position(|t| t == s) else {
            continue;
        };
        if walk.samples[i].is_empty() || slide.samples[j].is_empty() {
            continue;
        }
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        slopes.push(*s);
        delta.push(mean(&slide.samples[j]) - mean(&walk.samples[i]));
        half.push(half_width(conditions, *s, is_walk).hypot(half_width(conditions, *s, is_slide)));
    }
    PairResult {
        setup: walk_setup,
        speed_mps: v,
        mu_s: mu,
        slopes,
        delta,
        delta_half_width: half,
        verdict,
    }
}

/// Statistics and transition angles of the saved runs: the pairs of the main walking setup
/// first, then those of the comparison's other setups.
pub fn analyse(config: &SweepConfig, runs: &[SavedRun]) -> Analysis {
    let outcomes: Vec<RunOutcome> = runs
        .iter()
        .map(|r| RunOutcome {
            mode: r.record.conditions.mode,
            setup: r.record.conditions.setup,
            slope_deg: r.record.conditions.slope_deg,
            speed_mps: r.record.conditions.speed_mps,
            mu_s: r.record.conditions.mu_s,
            cot: if r.record.status == RunStatus::Ok {
                r.record.cot
            } else {
                None
            },
        })
        .collect();
    let conditions = condition_stats(&outcomes);
    let mut pairs = Vec::new();
    for setup in config.walk_setups() {
        for &v in &config.comparison.speeds_mps {
            for &mu in &config.comparison.mu_s {
                pairs.push(pair(config, &conditions, setup, (v, mu)));
            }
        }
    }
    let failed = runs
        .iter()
        .filter(|r| r.record.status != RunStatus::Ok)
        .count();
    Analysis {
        main_setup: config.walk_setups()[0],
        regolith_setup: config.regolith_setup(),
        conditions,
        pairs,
        runs: runs.len(),
        failed,
    }
}

/// The crossings table: one row per transition angle, or one verdict row per pair.
pub fn crossings_frame(pairs: &[PairResult]) -> Result<DataFrame, StudyError> {
    let mut walker = Vec::new();
    let mut actuators = Vec::new();
    let mut terrain = Vec::new();
    let mut soil = Vec::new();
    let mut speed = Vec::new();
    let mut mu = Vec::new();
    let mut verdict = Vec::new();
    let mut angle: Vec<Option<f64>> = Vec::new();
    let mut direction: Vec<Option<String>> = Vec::new();
    let mut std: Vec<Option<f64>> = Vec::new();
    let mut low: Vec<Option<f64>> = Vec::new();
    let mut high: Vec<Option<f64>> = Vec::new();
    let mut support: Vec<Option<f64>> = Vec::new();
    for p in pairs {
        let crossings: &[Crossing] = match &p.verdict {
            Verdict::Crossings(c) => c,
            _ => &[],
        };
        let rows: Vec<Option<&Crossing>> = if crossings.is_empty() {
            vec![None]
        } else {
            crossings.iter().map(Some).collect()
        };
        for c in rows {
            walker.push(p.setup.walker.map(|w| w.label()));
            actuators.push(p.setup.actuators.label());
            terrain.push(p.setup.terrain.label());
            soil.push(p.setup.soil.map(|s| s.label()));
            speed.push(p.speed_mps);
            mu.push(p.mu_s);
            verdict.push(p.verdict.label().to_string());
            angle.push(c.map(|c| c.angle_deg));
            direction.push(c.map(|c| {
                serde_json::to_value(c.direction)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default()
            }));
            std.push(c.and_then(|c| c.std_deg));
            low.push(c.and_then(|c| c.ci95_low_deg));
            high.push(c.and_then(|c| c.ci95_high_deg));
            support.push(c.map(|c| c.support));
        }
    }
    DataFrame::new(vec![
        Column::new("walker".into(), walker),
        Column::new("actuators".into(), actuators),
        Column::new("terrain".into(), terrain),
        Column::new("soil".into(), soil),
        Column::new("speed_mps".into(), speed),
        Column::new("mu_s".into(), mu),
        Column::new("verdict".into(), verdict),
        Column::new("alpha_star_deg".into(), angle),
        Column::new("direction".into(), direction),
        Column::new("alpha_star_std_deg".into(), std),
        Column::new("alpha_star_ci95_low_deg".into(), low),
        Column::new("alpha_star_ci95_high_deg".into(), high),
        Column::new("bootstrap_support".into(), support),
    ])
    .map_err(frame_error("crossings table"))
}

/// Writes the tables of `analysis` into `out`.
pub fn write_tables(out: &Path, runs: &[SavedRun], analysis: &Analysis) -> Result<(), StudyError> {
    let mut frame = runs_frame(runs)?;
    write_frame(&mut frame, &out.join("runs.parquet"))?;
    write_frame(&mut frame, &out.join("runs.csv"))?;
    write_frame(&mut timing_frame(runs)?, &out.join("mpc_timing.csv"))?;
    write_frame(
        &mut stats_frame(&analysis.conditions)?,
        &out.join("conditions.csv"),
    )?;
    write_frame(
        &mut crossings_frame(&analysis.pairs)?,
        &out.join("crossings.csv"),
    )?;
    Ok(())
}

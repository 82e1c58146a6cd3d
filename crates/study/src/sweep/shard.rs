//! Sharding a sweep over the tasks of a cluster job array: `glissade sweep --shard K/N` runs
//! the K-th of N deterministic subsets of the plan, balanced by each run's expected cost so
//! that the shards finish together, and marks its folder so that `glissade merge` can check
//! what it combines.
//!
//! The split depends on the configuration alone (never on the machine, the time or what is
//! already done): every task of an array computes the same assignment independently.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::SweepConfig;
use super::plan::PlannedRun;
use crate::atomic_file::write_atomically;
use crate::error::StudyError;
use glissade_model::{Mode, TerrainKind};

/// One shard of N: `index` in `1..=count` (Slurm's array task ids start at 1 in the
/// project's scripts; `--shard 1/3` is the first of three).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 1-based.
    pub index: usize,
    /// How many shards the plan is split into.
    pub count: usize,
}

/// Most shards a plan may be split into (more than runs is allowed: the extra shards are
/// empty).
pub const MAX_SHARDS: usize = 10_000;

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "`{text}` is not a shard: write K/N with 1 <= K <= N <= {MAX_SHARDS}, for example 2/8"
            )
        };
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count || count > MAX_SHARDS {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Expected length of a sliding run's window, s: the distance over a mean speed fitted to
/// the rigid sliding grid of the default sweep (400 runs, 2026-12-17; README, "Running on a
/// cluster"). The fit is `ln v = -1.843 + 2.569 sin a - 1.518 mu_s cos a + 2.307 sin^2 a` (v
/// in m/s, a the slope, the gait commanded at 0.2 m/s), over 0-35 degrees and mu_s 0.4-0.8:
/// its windows are within 12 % of the measured means (root mean square over the 40
/// conditions, at most 27 %), where they range from 2.7 s (35 degrees, mu_s 0.4) to 33 s
/// (level, mu_s 0.8). The gait's amplitudes scale with its commanded speed, and so, to first
/// order, does the mean speed.
fn expected_slide_window(config: &SweepConfig, run: &PlannedRun) -> f64 {
    const FITTED_AT_SPEED_MPS: f64 = 0.2;
    let (sin, cos) = run.slope_deg.to_radians().sin_cos();
    let ln_speed = -1.843 + 2.569 * sin - 1.518 * run.mu_s * cos + 2.307 * sin * sin;
    let speed = ln_speed.exp() * run.speed_mps.max(1e-3) / FITTED_AT_SPEED_MPS;
    config.distance_m / speed
}

/// Expected wall-clock cost of a run, in seconds of one core of the 2-core reference machine
/// (BENCHMARKS.md): simulated time times the measured cost of a simulated second. Only the
/// ratios between runs matter for the split; the figures are rounded measurements.
pub fn expected_cost(config: &SweepConfig, run: &PlannedRun) -> f64 {
    // Stand-up, balance, speed ramp and one gait cycle before a walking window; the belly
    // settle before a sliding one, s.
    const WALK_LEAD_IN_S: f64 = 3.5;
    const SLIDE_LEAD_IN_S: f64 = 1.0;
    // Wall seconds per simulated second at 1 ms steps: walking with the reference walker at
    // 1 substep (real-time factor 10), a rapier step per extra substep adds about 60 % of
    // one; the MPC's 100 solves a second are the rest, whatever the step (a 2 ms step
    // costs 0.78 of a 1 ms one, measured on a 20 degree walk).
    const WALK_S_PER_S: f64 = 0.1;
    const SLIDE_S_PER_S_PER_SUBSTEP: f64 = 0.06;
    // A granular replay on the 20 mm default bed with its wings, one per core, at DEM steps
    // of a quarter of the Rayleigh step: 368 s for the 26 s of a 5 degree replay, 103 s for
    // the 10 s of a 20 degree one (the sweep of 2026-12-18), about 12 wall seconds per
    // simulated second; the DEM's steps scale with the inverse of the step's fraction.
    const REPLAY_S_PER_S: f64 = 12.0;
    const REPLAY_FRACTION: f64 = 0.25;
    const REGOLITH_FACTOR: f64 = 1.15;
    // The rigid sliding run of `slide_time` simulated seconds (a replay re-simulates its own
    // first, and replays its window).
    let slide_time = || SLIDE_LEAD_IN_S + expected_slide_window(config, run);
    let steps_per_ms = |mode: Mode| 1e-3 / config.time_step_s(mode, run.setup.terrain);
    let rigid_slide = |slide_time: f64| {
        slide_time
            * SLIDE_S_PER_S_PER_SUBSTEP
            * config.slide.substeps as f64
            * steps_per_ms(Mode::Slide)
    };
    // A run on regolith: the soil's forces on top of the rigid run's step (the regolith
    // block costs 1.15 times the rigid grid it repeats, BENCHMARKS.md).
    let ground = match run.setup.terrain {
        TerrainKind::Rigid => 1.0,
        TerrainKind::Regolith => REGOLITH_FACTOR,
    };
    match run.mode {
        Mode::Walk => {
            let window = config.distance_m / run.speed_mps.max(1e-3);
            let substep_factor = 0.4 + 0.6 * config.walk.substeps as f64 * steps_per_ms(Mode::Walk);
            (WALK_LEAD_IN_S + window) * WALK_S_PER_S * substep_factor * ground
        }
        Mode::Slide => rigid_slide(slide_time()) * ground,
        Mode::SlideGranular => {
            // Moving particles scale with the robot's footprint over the particle's area.
            let d = config.granular.bed.particle_diameter;
            let particle_factor = (0.02 / d).powi(2);
            let step_factor = REPLAY_FRACTION / config.granular.bed.time_step_fraction;
            let slide_time = slide_time();
            rigid_slide(slide_time) + slide_time * REPLAY_S_PER_S * particle_factor * step_factor
        }
    }
}

/// The shard (0-based) of every run of `runs`, by longest-expected-run-first onto the least
/// loaded shard: no shard ends later than the others by more than its last run's cost.
/// Ties break by plan position and shard index, so the split is the same on every machine.
pub fn assign(config: &SweepConfig, runs: &[PlannedRun], count: usize) -> Vec<usize> {
    let count = count.max(1);
    let cost: Vec<f64> = runs.iter().map(|r| expected_cost(config, r)).collect();
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then(a.cmp(&b)));
    let mut load = vec![0.0f64; count];
    let mut shard_of = vec![0usize; runs.len()];
    for k in order {
        let lightest = (0..count)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .unwrap_or(0);
        load[lightest] += cost[k];
        shard_of[k] = lightest;
    }
    shard_of
}

/// The runs of `runs` that belong to `shard`, in plan order.
pub fn select(config: &SweepConfig, runs: Vec<PlannedRun>, shard: Shard) -> Vec<PlannedRun> {
    let shard_of = assign(config, &runs, shard.count);
    runs.into_iter()
        .zip(shard_of)
        .filter(|(_, s)| *s + 1 == shard.index)
        .map(|(r, _)| r)
        .collect()
}

/// What a shard's folder says about itself (`shard.json`), written when the shard starts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardMarker {
    /// Which shard.
    pub shard: Shard,
    /// The glissade version that ran it.
    pub version: String,
    /// Identifiers of the shard's runs, in plan order.
    pub runs: Vec<String>,
}

/// File name of the marker in a shard's folder.
pub const SHARD_MARKER: &str = "shard.json";

/// This build's version, as recorded in a shard's marker.
pub fn this_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

impl ShardMarker {
    /// The marker of `shard` with `runs` for this build.
    pub fn new(shard: Shard, runs: &[PlannedRun]) -> Self {
        Self {
            shard,
            version: this_version(),
            runs: runs.iter().map(|r| r.id.clone()).collect(),
        }
    }

    /// Writes it into the folder `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), StudyError> {
        let json = serde_json::to_vec_pretty(self).map_err(|e| StudyError::Serialise {
            what: "a shard marker",
            message: e.to_string(),
        })?;
        write_atomically(&dir.join(SHARD_MARKER), &json)
    }

    /// The marker of the folder `dir`, `None` if it has none (a sweep that is no shard).
    pub fn read(dir: &Path) -> Result<Option<Self>, StudyError> {
        let path = dir.join(SHARD_MARKER);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(StudyError::Io { path, source: e }),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| StudyError::Corrupt {
                path,
                what: "shard marker",
                message: e.to_string(),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::plan::plan;

    #[test]
    fn parses_k_of_n_and_refuses_the_rest() {
        assert_eq!("2/3".parse::<Shard>(), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "1/10001", "-1/3", "1/3/4"] {
            let err = bad.parse::<Shard>().expect_err(bad);
            assert!(err.contains(bad) && err.contains("K/N"), "{err}");
        }
    }

    #[test]
    fn shards_partition_the_plan_and_finish_together() {
        let config = SweepConfig::default_protocol();
        let runs = plan(&config);
        for count in [1, 2, 3, 7, 64] {
            let mut seen: Vec<String> = Vec::new();
            let mut loads = Vec::new();
            for index in 1..=count {
                let part = select(&config, runs.clone(), Shard { index, count });
                loads.push(part.iter().map(|r| expected_cost(&config, r)).sum::<f64>());
                seen.extend(part.into_iter().map(|r| r.id));
            }
            seen.sort();
            let mut all: Vec<String> = runs.iter().map(|r| r.id.clone()).collect();
            all.sort();
            assert_eq!(seen, all, "{count} shards: every run exactly once");
            // Longest first onto the lightest: the spread is at most one run's cost.
            let largest = runs
                .iter()
                .map(|r| expected_cost(&config, r))
                .fold(0.0, f64::max);
            let (lo, hi) = loads
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &l| (a.min(l), b.max(l)));
            assert!(hi - lo <= largest + 1e-9, "{count} shards: {loads:?}");
        }
    }

    #[test]
    fn the_split_is_the_same_every_time_and_costlier_runs_cost_more() {
        let config = SweepConfig::default_protocol();
        let runs = plan(&config);
        assert_eq!(assign(&config, &runs, 5), assign(&config, &runs, 5));
        let cost = |prefix: &str| {
            runs.iter()
                .find(|r| r.id.starts_with(prefix))
                .map(|r| expected_cost(&config, r))
                .expect(prefix)
        };
        // A slower walk lasts longer; a granular replay outweighs every rigid run.
        assert!(cost("walk-a00.0-v0.10") > cost("walk-a00.0-v0.30"));
        assert!(cost("granular-") > 10.0 * cost("walk-a00.0-v0.10"));
        // The belly creeps on level ground and slides away on a steep ramp: 28.7 s against
        // 3.1 s of window in the default sweep, and more friction holds it back.
        assert!(cost("slide-a00.0-mu0.60") > 5.0 * cost("slide-a35.0-mu0.60"));
        assert!(cost("slide-a10.0-mu0.80") > 1.5 * cost("slide-a10.0-mu0.40"));
        // A 5 degree replay runs a 26 s window, a 20 degree one 9 s (the sweep of 2026-12-18
        // measured 368 s against 103 s of wall time).
        let ratio = cost("granular-a05.0") / cost("granular-a20.0");
        assert!((2.0..4.0).contains(&ratio), "{ratio}");
        // Shorter physics steps cost more, walking and sliding, on regolith and on gravel.
        let mut fine = config.clone();
        fine.walk.time_step_s *= 0.5;
        fine.slide.time_step_s *= 0.5;
        fine.regolith.time_step_s *= 0.5;
        fine.granular.bed.time_step_fraction *= 0.5;
        for run in &runs {
            assert!(
                expected_cost(&fine, run) > expected_cost(&config, run),
                "{}",
                run.id
            );
        }
    }

    /// The fitted window against the default sweep's measured means (2026-12-17) at the
    /// grid's corners and centre: within the fit's largest error, 27 %.
    #[test]
    fn the_slide_window_follows_the_measured_sweep() {
        let config = SweepConfig::default_protocol();
        let runs = plan(&config);
        let measured = [
            ("slide-a00.0-mu0.40", 23.42),
            ("slide-a00.0-mu0.80", 33.48),
            ("slide-a35.0-mu0.40", 2.70),
            ("slide-a35.0-mu0.80", 3.78),
            ("slide-a20.0-mu0.60", 8.17),
            ("slide-a05.0-mu0.60", 26.66),
        ];
        for (prefix, seconds) in measured {
            let run = runs
                .iter()
                .find(|r| r.id.starts_with(prefix))
                .expect(prefix);
            let window = expected_slide_window(&config, run);
            assert!(
                (window / seconds - 1.0).abs() < 0.28,
                "{prefix}: {window} s against {seconds} s"
            );
        }
    }
}

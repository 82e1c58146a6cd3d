//! From the run table to per-condition statistics: mean, standard deviation and 95 %
//! confidence interval (Student t) of the CoT over the runs that succeeded; failed runs are
//! counted, never averaged.

use glissade_model::{Mode, RunSetup};
use polars::prelude::*;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::table_error::TableError;

/// One run as the statistics see it.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Mode.
    pub mode: Mode,
    /// Walker preset and actuators.
    pub setup: RunSetup,
    /// Ramp inclination, degrees.
    pub slope_deg: f64,
    /// Commanded speed, m/s.
    pub speed_mps: f64,
    /// Torso static friction.
    pub mu_s: f64,
    /// CoT of an ok run; `None` for a failed one.
    pub cot: Option<f64>,
}

/// Statistics of one condition (mode, setup, slope, speed, mu_s).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionStats {
    /// Mode.
    pub mode: Mode,
    /// Walker preset and actuators.
    pub setup: RunSetup,
    /// Slope, degrees.
    pub slope_deg: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Torso static friction.
    pub mu_s: f64,
    /// Runs with status ok.
    pub n_ok: usize,
    /// Runs that failed.
    pub n_failed: usize,
    /// Mean CoT of the ok runs.
    pub cot_mean: Option<f64>,
    /// Sample standard deviation (n - 1).
    pub cot_std: Option<f64>,
    /// Lower end of the 95 % confidence interval of the mean.
    pub cot_ci95_low: Option<f64>,
    /// Upper end.
    pub cot_ci95_high: Option<f64>,
    /// The ok runs' CoT values, in run order (for the bootstrap).
    #[serde(skip)]
    pub samples: Vec<f64>,
}

/// Groups the runs by condition (in order of first appearance) and summarises each.
pub fn condition_stats(runs: &[RunOutcome]) -> Vec<ConditionStats> {
    let mut out: Vec<ConditionStats> = Vec::new();
    for run in runs {
        let found = out.iter_mut().find(|c| {
            c.mode == run.mode
                && c.setup == run.setup
                && c.slope_deg == run.slope_deg
                && c.speed_mps == run.speed_mps
                && c.mu_s == run.mu_s
        });
        let entry = match found {
            Some(e) => e,
            None => {
                out.push(ConditionStats {
                    mode: run.mode,
                    setup: run.setup,
                    slope_deg: run.slope_deg,
                    speed_mps: run.speed_mps,
                    mu_s: run.mu_s,
                    n_ok: 0,
                    n_failed: 0,
                    cot_mean: None,
                    cot_std: None,
                    cot_ci95_low: None,
                    cot_ci95_high: None,
                    samples: Vec::new(),
                });
                let last = out.len() - 1;
                &mut out[last]
            }
        };
        match run.cot {
            Some(c) => {
                entry.n_ok += 1;
                entry.samples.push(c);
            }
            None => entry.n_failed += 1,
        }
    }
    for c in &mut out {
        summarise(c);
    }
    out
}

/// Mean, sample standard deviation and 95 % confidence interval of the mean.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeanInterval {
    /// Mean (`None` without samples).
    pub mean: Option<f64>,
    /// Sample standard deviation (`None` below two samples).
    pub std: Option<f64>,
    /// 95 % interval of the mean, Student t (`None` below two samples).
    pub ci95: Option<(f64, f64)>,
}

/// The mean of `samples` with its 95 % Student-t interval.
pub fn mean_interval(samples: &[f64]) -> MeanInterval {
    let n = samples.len();
    if n == 0 {
        return MeanInterval::default();
    }
    let mean = samples.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return MeanInterval {
            mean: Some(mean),
            ..MeanInterval::default()
        };
    }
    let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let std = var.sqrt();
    let ci95 = StudentsT::new(0.0, 1.0, (n - 1) as f64).ok().map(|t| {
        let half = t.inverse_cdf(0.975) * std / (n as f64).sqrt();
        (mean - half, mean + half)
    });
    MeanInterval {
        mean: Some(mean),
        std: Some(std),
        ci95,
    }
}

fn summarise(c: &mut ConditionStats) {
    let m = mean_interval(&c.samples);
    c.cot_mean = m.mean;
    c.cot_std = m.std;
    c.cot_ci95_low = m.ci95.map(|i| i.0);
    c.cot_ci95_high = m.ci95.map(|i| i.1);
}

/// The statistics as a DataFrame (one row per condition).
pub fn stats_frame(stats: &[ConditionStats]) -> Result<DataFrame, TableError> {
    let opt = |f: fn(&ConditionStats) -> Option<f64>| -> Vec<Option<f64>> {
        stats.iter().map(f).collect()
    };
    DataFrame::new(vec![
        Column::new(
            "mode".into(),
            stats.iter().map(|c| c.mode.label()).collect::<Vec<_>>(),
        ),
        Column::new(
            "walker".into(),
            stats
                .iter()
                .map(|c| c.setup.walker.map(|w| w.label()))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "actuators".into(),
            stats
                .iter()
                .map(|c| c.setup.actuators.label())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "terrain".into(),
            stats
                .iter()
                .map(|c| c.setup.terrain.label())
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "soil".into(),
            stats
                .iter()
                .map(|c| c.setup.soil.map(|s| s.label()))
                .collect::<Vec<_>>(),
        ),
        Column::new(
            "slope_deg".into(),
            stats.iter().map(|c| c.slope_deg).collect::<Vec<_>>(),
        ),
        Column::new(
            "speed_mps".into(),
            stats.iter().map(|c| c.speed_mps).collect::<Vec<_>>(),
        ),
        Column::new(
            "mu_s".into(),
            stats.iter().map(|c| c.mu_s).collect::<Vec<_>>(),
        ),
        Column::new(
            "n_ok".into(),
            stats.iter().map(|c| c.n_ok as u32).collect::<Vec<_>>(),
        ),
        Column::new(
            "n_failed".into(),
            stats.iter().map(|c| c.n_failed as u32).collect::<Vec<_>>(),
        ),
        Column::new("cot_mean".into(), opt(|c| c.cot_mean)),
        Column::new("cot_std".into(), opt(|c| c.cot_std)),
        Column::new("cot_ci95_low".into(), opt(|c| c.cot_ci95_low)),
        Column::new("cot_ci95_high".into(), opt(|c| c.cot_ci95_high)),
    ])
    .map_err(|e| TableError::Io {
        path: "<conditions>".into(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(mode: Mode, slope: f64, cot: Option<f64>) -> RunOutcome {
        RunOutcome {
            mode,
            setup: RunSetup::default(),
            slope_deg: slope,
            speed_mps: 0.2,
            mu_s: 0.6,
            cot,
        }
    }

    #[test]
    fn failed_runs_are_counted_not_averaged() {
        let runs = vec![
            run(Mode::Walk, 0.0, Some(1.0)),
            run(Mode::Walk, 0.0, None),
            run(Mode::Walk, 0.0, Some(3.0)),
            run(Mode::Slide, 0.0, Some(2.0)),
        ];
        let stats = condition_stats(&runs);
        assert_eq!(stats.len(), 2);
        let walk = &stats[0];
        assert_eq!((walk.n_ok, walk.n_failed), (2, 1));
        assert_eq!(walk.cot_mean, Some(2.0));
        assert!((walk.cot_std.expect("two samples") - 2f64.sqrt()).abs() < 1e-12);
        // t(0.975, 1 dof) = 12.706: half width 12.706 * sqrt(2) / sqrt(2).
        assert!((walk.cot_ci95_high.expect("ci") - 2.0 - 12.7062).abs() < 1e-3);
        assert_eq!(stats[1].cot_std, None, "one sample has no spread");
    }
}

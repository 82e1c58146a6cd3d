//! Delta CoT(alpha) = CoT_slide - CoT_walk for a (speed, mu_s) pair, the slopes where it
//! changes sign (linear interpolation between adjacent grid slopes), and their uncertainty
//! from a seeded bootstrap over the repetitions.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The CoT samples (ok runs) of one mode at each grid slope, in increasing slope order.
#[derive(Clone, Debug, PartialEq)]
pub struct SlopeSeries {
    /// Slopes, degrees.
    pub slopes: Vec<f64>,
    /// CoT samples per slope (may be empty where every run failed).
    pub samples: Vec<Vec<f64>>,
}

/// Which mode is cheaper on the uphill side of a crossing... expressed as what happens above it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Delta goes from positive to negative: sliding is cheaper above alpha*.
    SlidingCheaperAbove,
    /// Delta goes from negative to positive: walking is cheaper above alpha*.
    WalkingCheaperAbove,
}

/// One sign change.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    /// Interpolated transition angle of the mean curve, degrees.
    pub angle_deg: f64,
    /// Direction of the change.
    pub direction: Direction,
    /// Standard deviation of the bootstrap angles, degrees.
    pub std_deg: Option<f64>,
    /// 2.5 % bootstrap percentile, degrees.
    pub ci95_low_deg: Option<f64>,
    /// 97.5 % bootstrap percentile, degrees.
    pub ci95_high_deg: Option<f64>,
    /// Fraction of bootstrap replicates that show this crossing.
    pub support: f64,
}

/// The verdict for one pair.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Verdict {
    /// One or more sign changes.
    Crossings(Vec<Crossing>),
    /// Delta CoT < 0 at every compared slope.
    SlidingAlwaysCheaper,
    /// Delta CoT > 0 at every compared slope.
    WalkingAlwaysCheaper,
    /// Fewer than two slopes have ok runs in both modes.
    InsufficientData,
}

impl Verdict {
    /// Short text for tables.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Crossings(c) if c.len() == 1 => "crossing",
            Verdict::Crossings(_) => "several crossings",
            Verdict::SlidingAlwaysCheaper => "sliding always cheaper",
            Verdict::WalkingAlwaysCheaper => "walking always cheaper",
            Verdict::InsufficientData => "insufficient data",
        }
    }
}

/// Sign changes of `delta` over `slopes` by linear interpolation (an exact zero at a grid
/// slope counts once).
pub fn sign_changes(slopes: &[f64], delta: &[f64]) -> Vec<(f64, Direction)> {
    let mut out = Vec::new();
    for i in 0..delta.len().saturating_sub(1) {
        let (a, b) = (delta[i], delta[i + 1]);
        let direction = if a > 0.0 && b <= 0.0 {
            Direction::SlidingCheaperAbove
        } else if a < 0.0 && b >= 0.0 {
            Direction::WalkingCheaperAbove
        } else {
            continue;
        };
        if b == 0.0 && i + 2 < delta.len() && delta[i + 2].signum() == a.signum() {
            continue; // touches zero and turns back: not a change
        }
        let angle = slopes[i] + (slopes[i + 1] - slopes[i]) * a / (a - b);
        out.push((angle, direction));
    }
    out
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The slopes where both modes have ok runs, and Delta of the means there.
fn common(walk: &SlopeSeries, slide: &SlopeSeries) -> Vec<(f64, usize, usize)> {
    walk.slopes
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let j = slide.slopes.iter().position(|t| t == s)?;
            (!walk.samples[i].is_empty() && !slide.samples[j].is_empty()).then_some((*s, i, j))
        })
        .collect()
}

/// Transition angles of one (speed, mu_s) pair with a bootstrap of `replicates` (seeded).
///
/// Long on purpose: the point estimate and its bootstrap share the slope series and read as one procedure.
pub fn transition_angles(
    walk: &SlopeSeries,
    slide: &SlopeSeries,
    replicates: usize,
    seed: u64,
) -> Verdict {
    let shared = common(walk, slide);
    if shared.len() < 2 {
        return Verdict::InsufficientData;
    }
    let slopes: Vec<f64> = shared.iter().map(|s| s.0).collect();
    let delta: Vec<f64> = shared
        .iter()
        .map(|&(_, i, j)| mean(&slide.samples[j]) - mean(&walk.samples[i]))
        .collect();
    let changes = sign_changes(&slopes, &delta);
    if changes.is_empty() {
        return if delta.iter().all(|d| *d < 0.0) {
            Verdict::SlidingAlwaysCheaper
        } else {
            Verdict::WalkingAlwaysCheaper
        };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let resample = |rng: &mut ChaCha8Rng, v: &[f64]| -> f64 {
        (0..v.len())
            .map(|_| v[rng.random_range(0..v.len())])
            .sum::<f64>()
            / v.len() as f64
    };
    let step = slopes
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let mut matched: Vec<Vec<f64>> = vec![Vec::new(); changes.len()];
    for _ in 0..replicates {
        let boot: Vec<f64> = shared
            .iter()
            .map(|&(_, i, j)| {
                resample(&mut rng, &slide.samples[j]) - resample(&mut rng, &walk.samples[i])
            })
            .collect();
        for (angle, direction) in sign_changes(&slopes, &boot) {
            // Attribute a replicate's crossing to the nearest mean crossing of the same
            // direction within one grid step.
            let nearest = changes
                .iter()
                .enumerate()
                .filter(|(_, c)| c.1 == direction && (c.0 - angle).abs() <= step)
                .min_by(|a, b| (a.1.0 - angle).abs().total_cmp(&(b.1.0 - angle).abs()));
            if let Some((k, _)) = nearest {
                matched[k].push(angle);
            }
        }
    }
    let crossings = changes
        .iter()
        .zip(matched)
        .map(|(&(angle, direction), mut boot)| {
            boot.sort_by(f64::total_cmp);
            let support = boot.len() as f64 / replicates.max(1) as f64;
            let pct = |q: f64| -> Option<f64> {
                (!boot.is_empty()).then(|| boot[((boot.len() - 1) as f64 * q).round() as usize])
            };
            let std = (boot.len() > 1).then(|| {
                let m = mean(&boot);
                (boot.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (boot.len() - 1) as f64).sqrt()
            });
            Crossing {
                angle_deg: angle,
                direction,
                std_deg: std,
                ci95_low_deg: pct(0.025),
                ci95_high_deg: pct(0.975),
                support,
            }
        })
        .collect();
    Verdict::Crossings(crossings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn a_linear_delta_crosses_where_it_should() {
        let slopes: Vec<f64> = (0..8).map(|k| 5.0 * k as f64).collect();
        let delta: Vec<f64> = slopes.iter().map(|a| 0.7 - 0.04 * a).collect();
        let changes = sign_changes(&slopes, &delta);
        assert_eq!(changes.len(), 1);
        assert!((changes[0].0 - 17.5).abs() < 1e-12);
        assert_eq!(changes[0].1, Direction::SlidingCheaperAbove);
        let up: Vec<f64> = delta.iter().map(|d| -d).collect();
        assert_eq!(
            sign_changes(&slopes, &up)[0].1,
            Direction::WalkingCheaperAbove
        );
    }

    fn series(
        slopes: &[f64],
        f: impl Fn(f64) -> f64,
        sigma: f64,
        rng: &mut ChaCha8Rng,
    ) -> SlopeSeries {
        let noise = Normal::new(0.0, sigma).expect("sigma");
        SlopeSeries {
            slopes: slopes.to_vec(),
            samples: slopes
                .iter()
                .map(|&a| (0..10).map(|_| f(a) + noise.sample(rng)).collect())
                .collect(),
        }
    }

    #[test]
    fn bootstrap_interval_covers_the_true_crossing_of_a_noisy_experiment() {
        // Walk CoT 0.5 + 0.02 a, slide CoT 2.0 - 0.05 a: they cross at a* = 1.5 / 0.07.
        let truth = 1.5 / 0.07;
        let slopes: Vec<f64> = (0..8).map(|k| 5.0 * k as f64).collect();
        let mut covered = 0;
        for experiment in 0..20u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(100 + experiment);
            let walk = series(&slopes, |a| 0.5 + 0.02 * a, 0.1, &mut rng);
            let slide = series(&slopes, |a| 2.0 - 0.05 * a, 0.1, &mut rng);
            let Verdict::Crossings(c) = transition_angles(&walk, &slide, 1000, experiment) else {
                panic!("a crossing exists");
            };
            assert_eq!(c.len(), 1);
            let (lo, hi) = (
                c[0].ci95_low_deg.expect("ci"),
                c[0].ci95_high_deg.expect("ci"),
            );
            if lo <= truth && truth <= hi {
                covered += 1;
            }
        }
        // A 95 % interval should cover the truth in about 19 of 20 experiments.
        assert!(
            covered >= 17,
            "covered the true crossing in {covered} of 20 experiments"
        );
    }

    #[test]
    fn pairs_without_a_sign_change_get_a_verdict() {
        let slopes = vec![0.0, 5.0, 10.0];
        let walk = SlopeSeries {
            slopes: slopes.clone(),
            samples: vec![vec![1.0]; 3],
        };
        let cheap = SlopeSeries {
            slopes: slopes.clone(),
            samples: vec![vec![0.5]; 3],
        };
        let dear = SlopeSeries {
            slopes: slopes.clone(),
            samples: vec![vec![2.0]; 3],
        };
        assert_eq!(
            transition_angles(&walk, &cheap, 10, 0),
            Verdict::SlidingAlwaysCheaper
        );
        assert_eq!(
            transition_angles(&walk, &dear, 10, 0),
            Verdict::WalkingAlwaysCheaper
        );
        let empty = SlopeSeries {
            slopes,
            samples: vec![vec![], vec![], vec![1.0]],
        };
        assert_eq!(
            transition_angles(&walk, &empty, 10, 0),
            Verdict::InsufficientData
        );
    }
}

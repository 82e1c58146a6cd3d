//! The sweep's plan: every run of a configuration, in a fixed order, each with a stable
//! identifier that is also its record's file name.

use glissade_model::Mode;

use super::config::SweepConfig;

/// Walking runs carry the scenario's default torso friction, where it plays no part.
const WALK_MU_S: f64 = 0.6;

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

/// Every run of `config`: walking, sliding, then the granular replays.
pub fn plan(config: &SweepConfig) -> Vec<PlannedRun> {
    let mut runs = Vec::new();
    let mut add =
        |mode: Mode, slope: f64, speed: f64, mu: f64, reps: usize, id: &dyn Fn(usize) -> String| {
            for r in 0..reps {
                runs.push(PlannedRun {
                    id: id(r),
                    mode,
                    slope_deg: slope,
                    speed_mps: speed,
                    mu_s: mu,
                    repetition: r,
                    seed: config.seed + r as u64,
                });
            }
        };
    for &slope in &config.walk.slopes_deg {
        for &speed in &config.walk.speeds_mps {
            add(
                Mode::Walk,
                slope,
                speed,
                WALK_MU_S,
                config.repetitions,
                &|r| format!("walk-a{slope:04.1}-v{speed:.2}-r{r:02}"),
            );
        }
    }
    let slide_speed = config.slide.speed_mps;
    for &slope in &config.slide.slopes_deg {
        for &mu in &config.slide.mu_s {
            add(
                Mode::Slide,
                slope,
                slide_speed,
                mu,
                config.repetitions,
                &|r| format!("slide-a{slope:04.1}-mu{mu:.2}-r{r:02}"),
            );
        }
    }
    if config.granular.enabled {
        for &slope in &config.granular.slopes_deg {
            for &mu in &config.granular.mu_s {
                let reps = config.granular.repetitions;
                add(Mode::SlideGranular, slope, slide_speed, mu, reps, &|r| {
                    format!("granular-a{slope:04.1}-mu{mu:.2}-r{r:02}")
                });
            }
        }
    }
    runs
}

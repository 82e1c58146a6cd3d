//! The sweep's plan: every run of a configuration, in a fixed order, each with a stable
//! identifier that is also its record's file name.

use glissade_model::{Mode, RunSetup, TerrainKind};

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
    /// Walker preset (walking runs) and actuators.
    pub setup: RunSetup,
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

/// The part of a run's identifier that names a setup other than the main one
/// (`efficient-ideal-`, `ideal-`, `regolith-`); empty for the main setup, whose runs keep
/// the plain names.
fn setup_tag(setup: &RunSetup, main: &RunSetup) -> String {
    let on_rigid = RunSetup {
        terrain: TerrainKind::Rigid,
        soil: None,
        ..*setup
    };
    let mut tag = if on_rigid == *main {
        String::new()
    } else {
        match setup.walker {
            Some(w) => format!("{}-{}-", w.label(), setup.actuators.label()),
            None => format!("{}-", setup.actuators.label()),
        }
    };
    if setup.terrain != TerrainKind::Rigid {
        tag.insert_str(0, &format!("{}-", setup.terrain.label()));
    }
    tag
}

/// Every run of `config`: walking (each setup), sliding (each actuator preset and ground),
/// then the granular replays (the main setup).
///
/// Long on purpose: the plan's blocks (walking, sliding, granular) in their fixed order.
pub fn plan(config: &SweepConfig) -> Vec<PlannedRun> {
    let walk_setups = config.walk_setups();
    let slide_setups = config.slide_setups();
    let mut runs = Vec::new();
    let mut add = |mode: Mode,
                   setup: RunSetup,
                   (slope, speed, mu): (f64, f64, f64),
                   reps: usize,
                   id: &dyn Fn(usize) -> String| {
        for r in 0..reps {
            runs.push(PlannedRun {
                id: id(r),
                mode,
                setup,
                slope_deg: slope,
                speed_mps: speed,
                mu_s: mu,
                repetition: r,
                seed: config.seed + r as u64,
            });
        }
    };
    for setup in &walk_setups {
        let tag = setup_tag(setup, &walk_setups[0]);
        for &slope in &config.walk.slopes_deg {
            for &speed in &config.walk.speeds_mps {
                add(
                    Mode::Walk,
                    *setup,
                    (slope, speed, WALK_MU_S),
                    config.repetitions_of(setup),
                    &|r| format!("walk-{tag}a{slope:04.1}-v{speed:.2}-r{r:02}"),
                );
            }
        }
    }
    let slide_speed = config.slide.speed_mps;
    for setup in &slide_setups {
        let tag = setup_tag(setup, &slide_setups[0]);
        for &slope in &config.slide.slopes_deg {
            for &mu in &config.slide.mu_s {
                add(
                    Mode::Slide,
                    *setup,
                    (slope, slide_speed, mu),
                    config.repetitions_of(setup),
                    &|r| format!("slide-{tag}a{slope:04.1}-mu{mu:.2}-r{r:02}"),
                );
            }
        }
    }
    if config.granular.enabled {
        for &slope in &config.granular.slopes_deg {
            for &mu in &config.granular.mu_s {
                let reps = config.granular.repetitions;
                add(
                    Mode::SlideGranular,
                    slide_setups[0],
                    (slope, slide_speed, mu),
                    reps,
                    &|r| format!("granular-a{slope:04.1}-mu{mu:.2}-r{r:02}"),
                );
            }
        }
    }
    runs
}

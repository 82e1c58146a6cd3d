//! A granular replay as a run: the rigid-ramp sliding run (re-simulated from its scenario
//! and seed, or read from its bag with the configuration it was made with), its joint
//! trajectory replayed on the cached gravel bed, the Cartesian CoT of the replay, and a run
//! record of mode `slide-granular` from the one record builder.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glissade_cot::run_cot::{cartesian_cot, joint_cot};
use glissade_cot::signals::Signals;
use glissade_granular::bed::{BedSpec, load_or_generate};
use glissade_granular::replay::{JointTrajectory, Replay, ReplayEnd, ReplaySample, ReplaySettings};
use glissade_model::{Mode, Ramp, RobotModel, Scenario};
use glissade_sim::bag::read_bag;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::bag_signals::signals_from_bag;
use crate::episode::EpisodeSpec;
use crate::error::StudyError;
use crate::rigid_run::run_rigid;
use crate::run_config::{ControllerParams, RunConfig};
use crate::run_log::{RobotSample, SignalRowBuilder};
use crate::run_record::{GranularSummary, RunConditions, RunOutcome, RunRecord, RunStatus};

/// The granular model's parameters a user may change.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GranularOptions {
    /// Mean particle diameter, m.
    pub particle_diameter: f64,
    /// Simulated Young's modulus of the gravel, Pa.
    pub youngs_modulus: f64,
    /// Bed length along the slope, m.
    pub bed_length: f64,
    /// Bed width, m.
    pub bed_width: f64,
    /// Bed depth, m.
    pub bed_depth: f64,
    /// Whether the settled bed is flanked on each side by a copy of its interior (a box
    /// about three times `bed_width` wide, settled at the cost of one;
    /// `glissade_granular::bed_wings`). On by default: an open-loop replay cannot steer,
    /// and on the bare 2 m bed most 5 degree replays reached a side wall. A configuration
    /// written without the key reads `false`, which is how it ran.
    #[serde(default)]
    pub bed_wings: bool,
    /// The longest length along the slope settled at once, m: a longer bed is made of
    /// copies of a shorter settled tile end to end, at the cost of settling one tile
    /// (`glissade_granular::bed_tiles`). On by default (3 m: the 6.5 m bed is three tiles
    /// of 2.7 m). A configuration written without the key reads `None` (the whole
    /// length settled at once), which is how it ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bed_tile_length: Option<f64>,
    /// The DEM time step as a fraction of the Rayleigh step of the smallest particle (of
    /// the bed's settling and of the replays on it). A configuration written without the
    /// key reads 0.25, which is how it ran.
    #[serde(default = "time_step_fraction_before_the_key")]
    pub time_step_fraction: f64,
    /// Where settled beds are cached.
    pub cache_dir: PathBuf,
}

impl Default for GranularOptions {
    fn default() -> Self {
        let bed = BedSpec::default();
        Self {
            particle_diameter: bed.particle_diameter,
            youngs_modulus: bed.youngs_modulus,
            bed_length: bed.length,
            bed_width: bed.width,
            bed_depth: bed.depth,
            bed_wings: true,
            bed_tile_length: Some(3.0),
            time_step_fraction: STUDY_TIME_STEP_FRACTION,
            cache_dir: PathBuf::from("cache/granular"),
        }
    }
}

impl GranularOptions {
    /// The bed these options give on `slope_deg` under `gravity`.
    pub fn bed_spec(&self, slope_deg: f64, gravity: f64) -> BedSpec {
        BedSpec {
            slope_deg,
            gravity,
            length: self.bed_length,
            width: self.bed_width,
            depth: self.bed_depth,
            particle_diameter: self.particle_diameter,
            youngs_modulus: self.youngs_modulus,
            wings: self.bed_wings,
            // A bed no longer than a tile is settled whole whatever the tile length: one
            // name and one cache file for it. (A length that is not a number is passed on,
            // for the bed's own check to refuse.)
            tile_length: self
                .bed_tile_length
                .filter(|&t| t.is_nan() || self.bed_length > t),
            time_step_fraction: self.time_step_fraction,
            ..BedSpec::default()
        }
    }
}

/// The study's DEM time step as a fraction of the Rayleigh step of the smallest particle: a
/// quarter, at which a steel-gravel impact rebounds within 2 % of its restitution at 0.1-1
/// m/s. At 0.4 the impacts still did (within 4 %), in 0.63 of the steps, but the 20 degree
/// replays scattered seven times as widely, eight of ten below the quarter step's interval
/// and one stopped short (README, "Granular terrain", "Time step"), so the study
/// keeps 0.25.
pub const STUDY_TIME_STEP_FRACTION: f64 = 0.25;

/// What a configuration without a `time_step_fraction` key ran with.
fn time_step_fraction_before_the_key() -> f64 {
    0.25
}

/// The rigid-ramp run a replay starts from: its measured window and how it was made.
#[derive(Clone, Debug)]
pub struct RigidSource {
    /// Its measured window.
    pub signals: Signals,
    /// Its whole configuration (scenario, speed, controllers).
    pub config: RunConfig,
}

impl RigidSource {
    /// Re-simulates the rigid sliding run of `scenario` with `params` over `spec` (its mode
    /// is taken as sliding).
    pub fn simulate(
        model: &RobotModel,
        scenario: &Scenario,
        params: &ControllerParams,
        spec: &EpisodeSpec,
    ) -> Result<Self, StudyError> {
        let spec = EpisodeSpec {
            mode: Mode::Slide,
            ..*spec
        };
        let episode = run_rigid(model, scenario, params, &spec, None)?;
        Ok(Self {
            signals: episode.log.signals,
            config: RunConfig::new(scenario, &spec, params, model.total_mass(), 1),
        })
    }

    /// The sliding run logged in the bag at `path`.
    pub fn from_bag(model: &RobotModel, path: &Path) -> Result<Self, StudyError> {
        let bag = read_bag(path)?;
        let config = RunConfig::from_bag(&bag, path)?;
        if config.mode != Mode::Slide {
            return Err(StudyError::RunConfig {
                path: path.to_path_buf(),
                message: format!(
                    "not a sliding run (mode `{}`); replay takes `glissade run --mode slide --log` bags",
                    config.mode
                ),
            });
        }
        let signals = signals_from_bag(model, &bag, &config)?;
        Ok(Self { signals, config })
    }
}

/// A finished replay: its record and its signal table.
#[derive(Clone, Debug)]
pub struct GranularRun {
    /// The run record (mode `slide-granular`).
    pub record: RunRecord,
    /// The replay's signals. Its joints are prescribed, so the table has no motor torques:
    /// its CoT is the Cartesian one.
    pub signals: Signals,
    /// The replay's own samples (bed-frame base pose and velocity, particle loads), one per
    /// row of `signals`.
    pub samples: Vec<ReplaySample>,
}

/// The replayed trajectory of `signals`.
fn trajectory(signals: &Signals) -> JointTrajectory {
    let rows = &signals.rows;
    JointTrajectory {
        time: rows.iter().map(|r| r.time).collect(),
        q: rows.iter().map(|r| r.q).collect(),
        qdot: rows.iter().map(|r| r.qdot).collect(),
    }
}

/// The replay's samples as a signal table, through the run log's row builder (the bed frame
/// is the ramp frame: x downhill, z normal).
fn replay_signals(model: &RobotModel, samples: &[ReplaySample], gravity: f64) -> Signals {
    let Some(first) = samples.first() else {
        return Signals {
            rows: Vec::new(),
            mass: model.total_mass(),
            gravity,
        };
    };
    let gravity_bed = first.base_orientation * first.gravity_base;
    let builder = SignalRowBuilder::new(model, gravity_bed, Ramp::new(0.0, 1.0));
    let origin = first.base_position;
    let rows = samples
        .iter()
        .map(|s| {
            let sample = RobotSample {
                time: s.time,
                q: s.q,
                qdot: s.qdot,
                tau: None,
                joint_losses: None,
                base_position: s.base_position,
                base_orientation: s.base_orientation,
                foot_force: s.foot_force.map(|f| s.base_orientation * f),
                belly_contact: s.torso_force.norm() > 0.0,
            };
            builder.row(&sample, &origin)
        })
        .collect();
    Signals {
        rows,
        mass: model.total_mass(),
        gravity,
    }
}

fn mean_torso_force(samples: &[ReplaySample]) -> Vector3<f64> {
    if samples.is_empty() {
        return Vector3::zeros();
    }
    samples.iter().map(|s| s.torso_force).sum::<Vector3<f64>>() / samples.len() as f64
}

/// Replays `source` on the bed of `options`; `progress(stage, fraction)` reports the bed
/// preparation ("bed") and the replay ("replay").
///
/// Long on purpose: bed, replay, table, record and summary, one sequence.
pub fn replay_granular(
    model: &RobotModel,
    source: &RigidSource,
    options: &GranularOptions,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<GranularRun, StudyError> {
    let gravity = source.signals.gravity;
    let spec = options.bed_spec(source.config.scenario.slope_deg, gravity);
    let bed = load_or_generate(&spec, &options.cache_dir, &mut |f| progress("bed", f))?;
    let started = Instant::now();
    let first = source
        .signals
        .rows
        .first()
        .ok_or_else(|| StudyError::Invalid {
            field: "rigid run",
            value: "an empty measured window".into(),
            allowed: "a run whose measured window has rows".into(),
        })?;
    let settings = ReplaySettings::default();
    let replay = Replay::new(model, &bed, first.q, &settings, 0.0)?;
    let outcome = replay.run(&trajectory(&source.signals), &settings, &mut |f| {
        progress("replay", f)
    });
    let signals = replay_signals(model, &outcome.samples, gravity);
    let run_outcome = match &outcome.end {
        ReplayEnd::Completed => RunOutcome::ok(),
        ReplayEnd::Diverged(why) => RunOutcome::failed(RunStatus::Diverged, why.clone()),
        ReplayEnd::Fell(why) => RunOutcome::failed(RunStatus::Fell, why.clone()),
        ReplayEnd::LeftTheBed(why) => RunOutcome::failed(RunStatus::LeftBed, why.clone()),
    };
    let scenario = source.config.scenario()?;
    let conditions = RunConditions::of(
        &scenario,
        Mode::SlideGranular,
        source.config.speed_mps,
        None,
    );
    let mut record = RunRecord::build(
        conditions,
        model.total_mass(),
        run_outcome,
        cartesian_cot(model, &signals, None),
    );
    let rigid = joint_cot(&source.signals, None);
    let torso = mean_torso_force(&outcome.samples);
    record.granular = Some(GranularSummary {
        particle_diameter_m: spec.particle_diameter,
        youngs_modulus_pa: spec.youngs_modulus,
        bed_size_m: [spec.length, spec.box_width(), spec.depth],
        particles: bed.particles.len(),
        packing_fraction: bed.packing_fraction(),
        time_step_s: spec.time_step(),
        max_active_particles: outcome.max_active,
        particle_steps: outcome.particle_steps,
        min_floor_clearance_m: outcome.min_floor_clearance,
        min_side_clearance_m: outcome.min_side_clearance,
        mean_torso_force_n: [torso.x, torso.y, torso.z],
        rigid_cot: rigid.as_ref().ok().and_then(|r| r.cot),
        rigid_distance_m: rigid.as_ref().map_or(0.0, |r| r.distance_m),
        wall_time_s: started.elapsed().as_secs_f64(),
    });
    Ok(GranularRun {
        record,
        signals,
        samples: outcome.samples,
    })
}

//! The command line: every subcommand and its arguments (clap). Values are parsed here and
//! validated where they are used (the scenario, the sweep configuration, the bed), so that
//! every error names the field and its allowed range.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};
use glissade_study::control::walk::WalkPreset;
use glissade_study::granular_run::GranularOptions;
use glissade_study::model::scenario::LUNAR_GRAVITY;
use glissade_study::model::{ActuatorPreset, Mode, SoilPreset, TerrainKind};
use glissade_study::sweep::shard::Shard;

/// The joint actuator presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ActuatorArg {
    /// The robot description's armature, damping and Coulomb friction (identified on the real
    /// Aliengo).
    Identified,
    /// Ideal joints: no rotor inertia, damping or friction.
    Ideal,
}

impl From<ActuatorArg> for ActuatorPreset {
    fn from(a: ActuatorArg) -> Self {
        match a {
            ActuatorArg::Identified => ActuatorPreset::Identified,
            ActuatorArg::Ideal => ActuatorPreset::Ideal,
        }
    }
}

/// The walker presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum WalkerArg {
    /// The study's torque layer (Quadruped-PyMPC: Cartesian swing impedance, damping
    /// compensation, MPC at 100 Hz).
    Reference,
    /// glissade's lighter walker (joint-PD swing, MPC at 50 Hz).
    Efficient,
}

impl From<WalkerArg> for WalkPreset {
    fn from(w: WalkerArg) -> Self {
        match w {
            WalkerArg::Reference => WalkPreset::Reference,
            WalkerArg::Efficient => WalkPreset::Efficient,
        }
    }
}

/// The grounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TerrainArg {
    /// The rigid ramp.
    Rigid,
    /// Deformable regolith over the ramp (the Soil Contact Model).
    Regolith,
}

impl From<TerrainArg> for TerrainKind {
    fn from(t: TerrainArg) -> Self {
        match t {
            TerrainArg::Rigid => TerrainKind::Rigid,
            TerrainArg::Regolith => TerrainKind::Regolith,
        }
    }
}

/// The regolith soils.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SoilArg {
    /// Apollo-derived lunar soil.
    Lunar,
    /// Toyoura sand.
    Toyoura,
    /// Dry sand (LLL).
    DrySand,
    /// glissade's DEM gravel, fitted by `glissade calibrate-soil` (with its own shell
    /// interface: the run's mu_s does not act on the belly).
    DemGravel,
}

impl From<SoilArg> for SoilPreset {
    fn from(s: SoilArg) -> Self {
        match s {
            SoilArg::Lunar => SoilPreset::Lunar,
            SoilArg::Toyoura => SoilPreset::Toyoura,
            SoilArg::DrySand => SoilPreset::DrySand,
            SoilArg::DemGravel => SoilPreset::DemGravel,
        }
    }
}

/// The modes `glissade run` can simulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RunMode {
    /// Lying on the belly shell, front legs pushing.
    Slide,
    /// Trotting under the convex MPC.
    Walk,
}

impl From<RunMode> for Mode {
    fn from(mode: RunMode) -> Self {
        match mode {
            RunMode::Slide => Mode::Slide,
            RunMode::Walk => Mode::Walk,
        }
    }
}

/// Walk or slide? Energy cost of quadruped locomotion on lunar slopes.
#[derive(Debug, Parser)]
#[command(name = "glissade", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the robot model's figures (masses, joint limits, belly shell).
    Model {
        /// A URDF file to validate instead of the built-in Aliengo.
        #[arg(long)]
        urdf: Option<std::path::PathBuf>,
    },
    /// Simulate one run and print its record.
    Run(RunArgs),
    /// Energy, distance and CoT of a run's signal table (CSV or Parquet).
    Cot(CotArgs),
    /// Run the whole experiment (default: the embedded SPEC protocol) and write the tables,
    /// figures and summary.
    Sweep(SweepArgs),
    /// Export a run's bag as the signal table (one row per logged step of the measured window).
    Export(ExportArgs),
    /// Rebuild the tables and the summary from a sweep's saved runs.
    Analyze {
        /// The sweep's output folder.
        dir: PathBuf,
    },
    /// Replay a rigid-ramp sliding run's joint trajectory on a granular (DEM gravel) bed and
    /// print its record (mode slide-granular, Cartesian CoT).
    Replay(ReplayArgs),
    /// Redraw the figures (and the summary) from a sweep's saved runs.
    Plot {
        /// The sweep's output folder.
        dir: PathBuf,
    },
    /// Combine the folders of a sharded sweep (`sweep --shard K/N`) into one sweep folder
    /// with its tables, figures and summary.
    Merge {
        /// The merged sweep folder (new).
        out: PathBuf,
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
    /// Cross a course of changing slope (default: the crater wall) walking, sliding, or
    /// deciding on the way, and print the record of each policy.
    Traverse(TraverseArgs),
    /// Fit the regolith's soil to the DEM gravel with a virtual bevameter (a plate pressed
    /// into a flat bed, then dragged across it) and print the fitted parameters.
    CalibrateSoil {
        /// Where the settled flat bed is cached.
        #[arg(long, default_value = "cache/granular")]
        cache: PathBuf,
        /// Print one JSON object (the soil, the interface and the three curves).
        #[arg(long)]
        json: bool,
    },
}

/// The traverse policies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PolicyArg {
    /// Walk the whole course.
    Walk,
    /// Slide the whole course.
    Slide,
    /// Decide on the way from proprioception and the locomotion map.
    Adaptive,
    /// Plan every segment knowing the profile and the friction.
    Oracle,
    /// The four, one after the other (a JSON array with --json).
    All,
}

/// Arguments of `glissade traverse`.
#[derive(Debug, clap::Args)]
pub struct TraverseArgs {
    /// The course's TOML profile (default: the embedded crater wall, configs/crater_wall.toml).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Which policy.
    #[arg(long, value_enum, default_value_t = PolicyArg::All)]
    pub policy: PolicyArg,
    /// A sweep folder whose conditions.csv is the locomotion map (default: the embedded map
    /// of the default sweep).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Torso static friction of the ground (mu_d = 0.85 mu_s).
    #[arg(long = "mu-s", default_value_t = 0.6)]
    pub mu_s: f64,
    /// Seed of the start perturbation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Log the traverse as a ROS 2 bag (MCAP) here (one policy only).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Draw the figure (profile coloured by mode, cumulative energy) to this PNG, and the
    /// same as SVG next to it.
    #[arg(long)]
    pub figure: Option<PathBuf>,
    /// Print JSON (an object, or an array of the four with --policy all).
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `glissade export`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct ExportArgs {
    /// The run's bag (`glissade run --log`).
    pub bag: PathBuf,
    /// Write CSV here.
    #[arg(long, required_unless_present = "parquet")]
    pub csv: Option<PathBuf>,
    /// Write Parquet here.
    #[arg(long)]
    pub parquet: Option<PathBuf>,
}

/// Arguments of `glissade replay`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct ReplayArgs {
    /// Replay on the granular bed (the only terrain replay supports; required so that the
    /// command says what it does).
    #[arg(long, required = true)]
    pub granular: bool,
    /// The rigid sliding run's bag (`glissade run --mode slide --log`).
    #[arg(long, conflicts_with_all = ["slope", "mu_s", "seed", "distance"])]
    pub from: Option<PathBuf>,
    /// Re-simulate the rigid sliding run on this slope, degrees.
    #[arg(long, required_unless_present = "from")]
    pub slope: Option<f64>,
    /// Torso static friction of the rigid run.
    #[arg(long = "mu-s", default_value_t = 0.6)]
    pub mu_s: f64,
    /// Seed of the rigid run.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Distance of the re-simulated rigid run's measured window, m (SPEC: 2).
    #[arg(long, default_value_t = 2.0)]
    pub distance: f64,
    /// Mean particle diameter, m.
    #[arg(long, default_value_t = GranularOptions::default().particle_diameter)]
    pub particle_diameter: f64,
    /// Simulated Young's modulus of the gravel, Pa (SPEC's gravel: 29e9).
    #[arg(long, default_value_t = GranularOptions::default().youngs_modulus)]
    pub youngs_modulus: f64,
    /// Bed length along the slope, m.
    #[arg(long, default_value_t = GranularOptions::default().bed_length)]
    pub bed_length: f64,
    /// Width of the settled bed, m (the box is about three times as wide with its wings).
    #[arg(long, default_value_t = GranularOptions::default().bed_width)]
    pub bed_width: f64,
    /// Replay on the settled bed alone, without the two copies of its interior beside it.
    #[arg(long)]
    pub no_bed_wings: bool,
    /// The longest length settled at once, m: a longer bed is made of copies of a shorter
    /// settled tile end to end (at least 120 particle diameters).
    #[arg(long, default_value_t = GranularOptions::default().bed_tile_length.unwrap_or(3.0))]
    pub bed_tile_length: f64,
    /// Settle the whole bed length at once instead of tiling it.
    #[arg(long, conflicts_with = "bed_tile_length")]
    pub no_bed_tiles: bool,
    /// Bed depth, m.
    #[arg(long, default_value_t = GranularOptions::default().bed_depth)]
    pub bed_depth: f64,
    /// DEM time step as a fraction of the Rayleigh step of the smallest particle, in
    /// (0, 0.4] (README, "Granular terrain").
    #[arg(long, default_value_t = GranularOptions::default().time_step_fraction)]
    pub time_step_fraction: f64,
    /// Folder of cached settled beds.
    #[arg(long, default_value = "cache/granular")]
    pub cache: PathBuf,
    /// Write the replay's signal table here (.csv or .parquet).
    #[arg(long)]
    pub signals: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `glissade sweep`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct SweepArgs {
    /// A sweep configuration (TOML; see configs/sweep.toml) instead of the embedded default.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Repetitions per condition, granular and regolith blocks included (overrides the
    /// configuration).
    #[arg(long)]
    pub reps: Option<usize>,
    /// Skip the granular block (SPEC section 8 replays on a gravel bed, the slow part).
    #[arg(long)]
    pub no_granular: bool,
    /// Skip the regolith block (the walking and sliding grids again, closed loop on
    /// deformable lunar regolith).
    #[arg(long)]
    pub no_regolith: bool,
    /// Add the traverse block: every traverse policy on the crater wall at each of its
    /// torso frictions, with its repetitions (the configuration's [traverse], off by
    /// default; about 7.5 minutes on two cores).
    #[arg(long)]
    pub traverse: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// A small smoke grid (2 slopes, 2 repetitions, 0.5 m).
    #[arg(long, conflicts_with = "config")]
    pub quick: bool,
    /// Continue an interrupted sweep in --out without redoing finished runs.
    #[arg(long)]
    pub resume: bool,
    /// Keep every run's ROS 2 bag under OUT/logs/ (MCAP, every step).
    #[arg(long)]
    pub log: bool,
    /// Stop after this many new runs (a staged sweep; continue with --resume).
    #[arg(long)]
    pub stop_after: Option<usize>,
    /// Joint actuators of every run (overrides the configuration's `actuators`).
    #[arg(long, value_enum)]
    pub actuators: Option<ActuatorArg>,
    /// rapier solver substeps of every run, 1 to 16 (overrides the configuration's
    /// `walk.substeps` and `slide.substeps`).
    #[arg(long)]
    pub substeps: Option<usize>,
    /// Physics time step of every run, s, 0 < dt <= 0.01 (overrides the configuration's
    /// `walk.`, `slide.` and `regolith.time_step_s`).
    #[arg(long)]
    pub time_step: Option<f64>,
    /// Build the mass matrix anew at every substep instead of once per physics step
    /// (overrides the configuration's `walk.` and `slide.mass_matrix_every_substep`).
    #[arg(long)]
    pub mass_matrix_every_substep: bool,
    /// Assemble the mass matrices link by link, as stock rapier does, instead of from
    /// composite inertias (overrides the configuration's `composite_mass_matrix`).
    #[arg(long)]
    pub link_sum_mass_matrix: bool,
    /// Run only shard K of N of the plan (K/N, 1 <= K <= N), split by expected cost so that
    /// the shards finish together; the tables come from `glissade merge` (README, "Running
    /// on a cluster").
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Only prepare (settle and cache) the granular beds the sweep needs, then stop: the
    /// first job of a cluster sweep, so that the shards share one cache.
    #[arg(long, conflicts_with_all = ["shard", "resume", "stop_after", "log"])]
    pub prepare_beds: bool,
}

fn parse_shard(text: &str) -> Result<Shard, String> {
    text.parse()
}

/// Arguments of `glissade cot`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct CotArgs {
    /// Signal table written by `glissade run --signals` or `export`, or the run's `.mcap` bag.
    pub file: std::path::PathBuf,
    /// Rebuild joint torques and velocities from the foot forces and velocities
    /// (tau = J^T F + tau_free, qdot = J^-1 xdot) instead of using the joint signals.
    #[arg(long)]
    pub cartesian: bool,
    /// Time window T0:T1 in seconds (default: the whole table).
    #[arg(long, value_parser = parse_window, allow_hyphen_values = true)]
    pub window: Option<(f64, f64)>,
    /// Joint actuators the Cartesian path charges the motors for (the run's own preset).
    #[arg(long, value_enum, default_value_t = ActuatorArg::Identified)]
    pub actuators: ActuatorArg,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn parse_window(text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| format!("`{text}` is not T0:T1"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("`{v}` is not a number of seconds"))
    };
    let (t0, t1) = (parse(a)?, parse(b)?);
    if !(t0.is_finite() && t1.is_finite() && t0 < t1) {
        return Err(format!("window {t0}:{t1} must have T0 < T1"));
    }
    Ok((t0, t1))
}

/// Arguments of `glissade run`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct RunArgs {
    /// Locomotion mode.
    #[arg(long, value_enum)]
    pub mode: RunMode,
    /// Ramp inclination, degrees, in [0, 60).
    #[arg(long)]
    pub slope: f64,
    /// Torso static friction coefficient (mu_d = 0.85 mu_s); walking runs record it too.
    #[arg(long = "mu-s", default_value_t = 0.6)]
    pub mu_s: f64,
    /// Commanded forward speed, m/s.
    #[arg(long, default_value_t = 0.2)]
    pub speed: f64,
    /// Gravity, m/s^2 (default lunar).
    #[arg(long, default_value_t = LUNAR_GRAVITY)]
    pub gravity: f64,
    /// Seed of the run's perturbation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Joint actuators.
    #[arg(long, value_enum, default_value_t = ActuatorArg::Identified)]
    pub actuators: ActuatorArg,
    /// rapier solver substeps per physics step, 1 to 16 (default: the mode's, walking 1
    /// and sliding 2; README, "Physics fidelity").
    #[arg(long)]
    pub substeps: Option<usize>,
    /// Physics time step, s, 0 < dt <= 0.01 (default: the mode's; README, "Physics
    /// fidelity").
    #[arg(long)]
    pub time_step: Option<f64>,
    /// Build the mass matrix anew at every substep instead of once per physics step (README,
    /// "Physics fidelity").
    #[arg(long)]
    pub mass_matrix_every_substep: bool,
    /// Assemble the mass matrices link by link, as stock rapier does, instead of from
    /// composite inertias (README, "Physics fidelity").
    #[arg(long)]
    pub link_sum_mass_matrix: bool,
    /// Walker preset (walking runs).
    #[arg(long, value_enum, default_value_t = WalkerArg::Reference)]
    pub walker: WalkerArg,
    /// The ground: the rigid ramp, or deformable regolith over it.
    #[arg(long, value_enum, default_value_t = TerrainArg::Rigid)]
    pub terrain: TerrainArg,
    /// The regolith's soil (with --terrain regolith).
    #[arg(long, value_enum, default_value_t = SoilArg::Lunar)]
    pub soil: SoilArg,
    /// Write the measured window's signal table here (.csv or .parquet).
    #[arg(long)]
    pub signals: Option<std::path::PathBuf>,
    /// Log the whole run as a ROS 2 bag (MCAP) here.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Log one physics step in this many (default 1: every step; energy is always
    /// integrated at the full rate).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub log_every: u64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

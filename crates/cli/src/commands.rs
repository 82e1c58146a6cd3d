//! Command-line interface definition and dispatch.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};
use glissade_control::slide::SlideParams;
use glissade_control::walk::WalkParams;
use glissade_sim::{Leg, LegJoint, RobotModel, Scenario, ScenarioConfig, joint_name};

use crate::episode::EpisodeSpec;
use crate::locomotion_run::{BagLog, ControllerParams, run_mode_logged};
use glissade_cot::bag_signals::signals_from_bag;
use glissade_cot::run_cot::{cartesian_cot, joint_cot};
use glissade_cot::signals::Signals;
use glissade_sim::bag::read_bag;

use crate::analysis::{Analysis, analyse, write_tables};
use crate::episode::Episode;
use crate::figures::draw_figures;
use crate::granular_run::{
    GranularOptions, GranularRun, RigidSource, replay_granular, rigid_source,
};
use crate::run_record::{Mode, RunRecord};
use crate::summary::write_summary;
use crate::sweep::{SweepOptions, load_runs, run_sweep};
use crate::sweep_config::SweepConfig;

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
}

/// Arguments of `glissade export`.
#[derive(Debug, clap::Args)]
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
    /// Bed width, m.
    #[arg(long, default_value_t = GranularOptions::default().bed_width)]
    pub bed_width: f64,
    /// Bed depth, m.
    #[arg(long, default_value_t = GranularOptions::default().bed_depth)]
    pub bed_depth: f64,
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
pub struct SweepArgs {
    /// A sweep configuration (TOML; see configs/sweep.toml) instead of the embedded default.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Repetitions per condition, granular block included (overrides the configuration).
    #[arg(long)]
    pub reps: Option<usize>,
    /// Skip the granular block (SPEC section 8 replays on a gravel bed, the slow part).
    #[arg(long)]
    pub no_granular: bool,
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
}

/// Arguments of `glissade cot`.
#[derive(Debug, clap::Args)]
pub struct CotArgs {
    /// Signal table written by `glissade run --signals` or `export`, or the run's `.mcap` bag.
    pub file: std::path::PathBuf,
    /// Rebuild joint torques and velocities from the foot forces and velocities
    /// (tau = J^T F + tau_free, qdot = J^-1 xdot) instead of using the joint signals.
    #[arg(long)]
    pub cartesian: bool,
    /// Time window T0:T1 in seconds (default: the whole table).
    #[arg(long, value_parser = parse_window)]
    pub window: Option<(f64, f64)>,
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
pub struct RunArgs {
    /// Locomotion mode.
    #[arg(long, value_enum)]
    pub mode: Mode,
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
    #[arg(long, default_value_t = glissade_sim::scenario::LUNAR_GRAVITY)]
    pub gravity: f64,
    /// Seed of the run's perturbation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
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

/// Runs a parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Model { urdf } => {
            let model = match urdf {
                Some(path) => RobotModel::from_urdf_file(&path)?,
                None => RobotModel::aliengo()?,
            };
            print_model(&model);
            Ok(())
        }
        Command::Run(args) => {
            let episode = simulate(&args)?;
            if let Some(path) = &args.signals {
                episode.log.signals.write(path)?;
            }
            let record = episode.record;
            if args.json {
                println!("{}", serde_json::to_string(&record)?);
            } else {
                print_record(&record);
            }
            Ok(())
        }
        Command::Sweep(args) => sweep(&args),
        Command::Replay(args) => {
            let run = replay(&args)?;
            if let Some(path) = &args.signals {
                run.signals.write(path)?;
            }
            if args.json {
                println!("{}", serde_json::to_string(&run.record)?);
            } else {
                print_record(&run.record);
            }
            Ok(())
        }
        Command::Analyze { dir } => {
            let (config, runs, analysis) = load_and_analyse(&dir)?;
            write_tables(&dir, &runs, &analysis)?;
            write_summary(&dir, &config, &analysis)?;
            println!(
                "{} runs ({} failed) analysed into {}",
                analysis.runs,
                analysis.failed,
                dir.display()
            );
            Ok(())
        }
        Command::Plot { dir } => {
            let (config, _, analysis) = load_and_analyse(&dir)?;
            draw_figures(&dir, &analysis)?;
            write_summary(&dir, &config, &analysis)?;
            println!("figures written to {}", dir.display());
            Ok(())
        }
        Command::Export(args) => {
            let model = RobotModel::aliengo().context("built-in robot model")?;
            let signals = signals_from_bag(&model, &read_bag(&args.bag)?)?;
            for path in args.csv.iter().chain(args.parquet.iter()) {
                signals.write(path)?;
                println!("{} rows written to {}", signals.rows.len(), path.display());
            }
            Ok(())
        }
        Command::Cot(args) => {
            let is_bag = args
                .file
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
            let signals = if is_bag {
                let model = RobotModel::aliengo().context("built-in robot model")?;
                signals_from_bag(&model, &read_bag(&args.file)?)?
            } else {
                Signals::read(&args.file)?
            };
            let result = if args.cartesian {
                let model = RobotModel::aliengo().context("built-in robot model")?;
                cartesian_cot(&model, &signals, args.window)?
            } else {
                joint_cot(&signals, args.window)?
            };
            if args.json {
                println!("{}", serde_json::to_string(&result)?);
            } else {
                println!("energy             {:.4} J", result.energy_j);
                println!("distance           {:.4} m", result.distance_m);
                println!("duration           {:.3} s", result.duration_s);
                println!(
                    "CoT                {}",
                    result.cot.map_or("-".to_string(), |c| format!("{c:.4}"))
                );
            }
            Ok(())
        }
    }
}

fn sweep(args: &SweepArgs) -> anyhow::Result<()> {
    let mut config = if args.quick {
        SweepConfig::quick()
    } else if let Some(path) = &args.config {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        SweepConfig::from_toml(&text)?
    } else {
        SweepConfig::default_protocol()
    };
    if let Some(reps) = args.reps {
        config.repetitions = reps;
        config.granular.repetitions = reps;
    }
    if args.no_granular {
        config.granular.enabled = false;
    }
    config.validate()?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let options = SweepOptions {
        out: args.out.clone(),
        jobs,
        resume: args.resume,
        stop_after: args.stop_after,
        keep_logs: args.log,
        progress: true,
    };
    let started = std::time::Instant::now();
    let done = run_sweep(&config, &options)?;
    let (_, runs, analysis) = load_and_analyse(&args.out)?;
    write_tables(&args.out, &runs, &analysis)?;
    draw_figures(&args.out, &analysis)?;
    write_summary(&args.out, &config, &analysis)?;
    println!(
        "{done} runs in {:.0} s; {} of {} planned runs saved ({} failed); results in {}",
        started.elapsed().as_secs_f64(),
        analysis.runs,
        crate::sweep::plan(&config).len(),
        analysis.failed,
        args.out.display()
    );
    Ok(())
}

fn load_and_analyse(
    dir: &std::path::Path,
) -> anyhow::Result<(SweepConfig, Vec<crate::sweep::SavedRun>, Analysis)> {
    let path = dir.join("config.toml");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{} is not a sweep folder (no config.toml)", dir.display()))?;
    let config = SweepConfig::from_toml(&text)?;
    let runs = load_runs(&config, dir)?;
    let analysis = analyse(&config, &runs);
    Ok((config, runs, analysis))
}

fn replay(args: &ReplayArgs) -> anyhow::Result<GranularRun> {
    let model = RobotModel::aliengo().context("built-in robot model")?;
    let options = GranularOptions {
        particle_diameter: args.particle_diameter,
        youngs_modulus: args.youngs_modulus,
        bed_length: args.bed_length,
        bed_width: args.bed_width,
        bed_depth: args.bed_depth,
        cache_dir: args.cache.clone(),
    };
    let source = match (&args.from, args.slope) {
        (Some(path), _) => {
            let bag = read_bag(path)?;
            let meta = |key: &str| -> anyhow::Result<f64> {
                bag.metadata
                    .get(key)
                    .and_then(|v| v.parse::<f64>().ok())
                    .with_context(|| format!("{}: bag metadata `{key}` missing", path.display()))
            };
            if bag.metadata.get("mode").map(String::as_str) != Some("slide") {
                anyhow::bail!(
                    "{}: not a sliding run (mode `{}`); replay takes `glissade run --mode slide --log` bags",
                    path.display(),
                    bag.metadata.get("mode").map_or("?", String::as_str)
                );
            }
            RigidSource {
                signals: signals_from_bag(&model, &bag)?,
                slope_deg: meta("slope_deg")?,
                mu_s: meta("mu_s")?,
                mu_d: meta("mu_d")?,
                seed: meta("seed")? as u64,
                speed: SlideParams::default().speed_mps,
            }
        }
        (None, Some(slope)) => {
            // Bad bed options are reported before the rigid run is simulated.
            options
                .bed_spec(slope, glissade_sim::scenario::LUNAR_GRAVITY)
                .validate()?;
            let scenario = Scenario::new(ScenarioConfig {
                slope_deg: slope,
                mu_s: args.mu_s,
                seed: args.seed,
                ..ScenarioConfig::default()
            })?;
            eprintln!(
                "re-simulating the rigid sliding run (slope {slope} deg, mu_s {}, seed {})",
                args.mu_s, args.seed
            );
            let params = ControllerParams::default();
            if !(args.distance.is_finite() && args.distance > 0.0 && args.distance <= 20.0) {
                anyhow::bail!("--distance {} is not allowed: 0 < d <= 20 m", args.distance);
            }
            let spec =
                EpisodeSpec::with_distance(Mode::Slide, params.slide.speed_mps, args.distance);
            rigid_source(&model, &scenario, &params, &spec)?
        }
        (None, None) => anyhow::bail!("give --from RUN.mcap or --slope DEG"),
    };
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>7} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
        )
        .map_err(|e| anyhow::anyhow!("progress bar template: {e}"))?,
    );
    let mut stage = String::new();
    let run = replay_granular(&model, &source, &options, &mut |name, f| {
        if stage != name {
            stage = name.to_string();
            bar.reset();
            bar.set_message(stage.clone());
        }
        bar.set_position((f * 1000.0) as u64);
    })?;
    bar.finish_and_clear();
    Ok(run)
}

fn simulate(args: &RunArgs) -> anyhow::Result<Episode> {
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: args.slope,
        gravity_mps2: args.gravity,
        mu_s: args.mu_s,
        seed: args.seed,
        ..ScenarioConfig::default()
    })?;
    let model = RobotModel::aliengo().context("built-in robot model")?;
    let params = ControllerParams {
        walk: WalkParams {
            speed_mps: args.speed,
            ..WalkParams::default()
        },
        slide: SlideParams {
            speed_mps: args.speed,
            ..SlideParams::default()
        },
    };
    let spec = EpisodeSpec::new(args.mode, args.speed);
    let log = args.log.as_deref().map(|path| BagLog {
        path,
        every: args.log_every as usize,
    });
    run_mode_logged(&model, &scenario, &params, &spec, log)
}

fn print_record(r: &RunRecord) {
    let cot = r.cot.map_or("-".to_string(), |c| format!("{c:.4}"));
    let rows = [
        ("mode", r.mode.label().to_string()),
        ("slope", format!("{} deg", r.slope_deg)),
        ("speed (commanded)", format!("{} m/s", r.speed_mps)),
        ("mu_s / mu_d", format!("{} / {:.4}", r.mu_s, r.mu_d)),
        ("gravity", format!("{} m/s^2", r.gravity_mps2)),
        ("seed", r.seed.to_string()),
        ("energy", format!("{:.4} J", r.energy_j)),
        ("distance", format!("{:.4} m", r.distance_m)),
        ("duration", format!("{:.3} s", r.duration_s)),
        ("mean speed", format!("{:.4} m/s", r.mean_speed_mps)),
        ("CoT", cot),
        ("status", r.status.label().to_string()),
    ];
    for (name, value) in rows {
        println!("{name:<18} {value}");
    }
    if let Some(f) = &r.failure {
        println!("{:<18} {f}", "failure");
    }
    if let Some(g) = &r.granular {
        let rigid = g.rigid_cot.map_or("-".to_string(), |c| format!("{c:.4}"));
        println!(
            "{:<18} {} particles of {} mm, E {:.3e} Pa, bed {} x {} x {} m, packing {:.3}",
            "bed",
            g.particles,
            g.particle_diameter_m * 1e3,
            g.youngs_modulus_pa,
            g.bed_size_m[0],
            g.bed_size_m[1],
            g.bed_size_m[2],
            g.packing_fraction
        );
        println!(
            "{:<18} dt {:.1} us, up to {} moving, {:.3e} particle-steps in {:.1} s ({:.3e} /s)",
            "DEM",
            g.time_step_s * 1e6,
            g.max_active_particles,
            g.particle_steps as f64,
            g.wall_time_s,
            g.particle_steps as f64 / g.wall_time_s.max(1e-9)
        );
        println!(
            "{:<18} floor {:.4} m, side walls {:.4} m",
            "clearance", g.min_floor_clearance_m, g.min_side_clearance_m
        );
        println!(
            "{:<18} CoT {rigid}, distance {:.4} m",
            "rigid run", g.rigid_distance_m
        );
    }
    if let Some(m) = &r.mpc {
        println!(
            "{:<18} {} solves, {} inaccurate, {} failed; median {:.3} ms, p99 {:.3} ms",
            "MPC", m.solves, m.inaccurate, m.failures, m.solve_ms_median, m.solve_ms_p99
        );
    }
}

fn print_model(model: &RobotModel) {
    println!("total mass        {:.3} kg", model.total_mass());
    println!("foot radius       {:.4} m", model.foot_radius());
    println!(
        "shell depth       {:.3} m below the trunk origin",
        model.shell_depth_below_trunk()
    );
    println!(
        "{:<8} {:>10} {:>10} {:>10}",
        "joint", "lower", "upper", "effort"
    );
    for leg in Leg::ALL {
        for joint in LegJoint::ALL {
            let i = leg.joint_index(joint);
            let (lo, hi) = model.position_limits(i);
            println!(
                "{:<8} {:>10.4} {:>10.4} {:>10.3}",
                joint_name(leg, joint),
                lo,
                hi,
                model.effort_limits()[i]
            );
        }
    }
}

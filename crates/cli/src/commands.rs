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

/// Arguments of `glissade sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// A sweep configuration (TOML; see configs/sweep.toml) instead of the embedded default.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Repetitions per condition (overrides the configuration).
    #[arg(long)]
    pub reps: Option<usize>,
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
        ("mode", format!("{:?}", r.mode).to_lowercase()),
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
        ("status", format!("{:?}", r.status).to_lowercase()),
    ];
    for (name, value) in rows {
        println!("{name:<18} {value}");
    }
    if let Some(f) = &r.failure {
        println!("{:<18} {f}", "failure");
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

//! Dispatch: each subcommand parsed by [`crate::args`] calls the study pipeline and prints
//! what it returns. No physics, control or pipeline logic lives here.

use std::path::{Path, PathBuf};

use anyhow::Context;
use glissade_study::analysis::{Analysis, analyse, write_tables};
use glissade_study::bag_signals::signals_from_bag;
use glissade_study::cot::run_cot::{cartesian_cot, joint_cot};
use glissade_study::cot::signals::Signals;
use glissade_study::episode::{Episode, EpisodeSpec};
use glissade_study::figures::draw_figures;
use glissade_study::granular_run::{GranularOptions, GranularRun, RigidSource, replay_granular};
use glissade_study::model::scenario::LUNAR_GRAVITY;
use glissade_study::model::{Mode, RobotModel, Scenario, ScenarioConfig};
use glissade_study::rigid_run::{BagLog, run_rigid};
use glissade_study::run_config::{ControllerParams, RunConfig};
use glissade_study::sim::bag::{BagWriter, read_bag};
use glissade_study::soil_calibration::{CalibrationSettings, calibrate};
use glissade_study::summary::write_summary;
use glissade_study::sweep::config::SweepConfig;
use glissade_study::sweep::merge::merge_shards;
use glissade_study::sweep::plan::plan;
use glissade_study::sweep::traverse_block::write_traverse_outputs;
use glissade_study::sweep::{
    SavedRun, SweepOptions, load_config, load_runs, prepare_granular_beds, run_sweep,
};

use glissade_study::traverse::figure::draw_traverse_figure;
use glissade_study::traverse::locomotion_map::LocomotionMap;
use glissade_study::traverse::policy::PolicyKind;
use glissade_study::traverse::profile_file::load_course;
use glissade_study::traverse::{TraverseSettings, bag_metadata, run_policies, run_traverse};

use crate::args::{
    Cli, Command, CotArgs, ExportArgs, PolicyArg, ReplayArgs, RunArgs, SweepArgs, TraverseArgs,
};
use crate::print::{print_cot, print_model, print_record, print_traverses};
use crate::progress::{ReplayBar, SweepBar};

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
            print_record(&episode.record, args.json)
        }
        Command::Sweep(args) => sweep(&args),
        Command::Replay(args) => {
            let run = replay(&args)?;
            if let Some(path) = &args.signals {
                run.signals.write(path)?;
            }
            print_record(&run.record, args.json)
        }
        Command::Analyze { dir } => {
            let (config, runs, analysis) = load_and_analyse(&dir)?;
            write_tables(&dir, &runs, &analysis)?;
            write_traverse_outputs(&config, &dir)?;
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
            write_traverse_outputs(&config, &dir)?;
            write_summary(&dir, &config, &analysis)?;
            println!("figures written to {}", dir.display());
            Ok(())
        }
        Command::Merge { out, dirs } => merge(&out, &dirs),
        Command::Export(args) => export(&args),
        Command::Cot(args) => cot(&args),
        Command::Traverse(args) => traverse(&args),
        Command::CalibrateSoil { cache, json } => calibrate_soil(cache, json),
    }
}

/// `glissade traverse`: the policies over the course, their records, and the figure.
fn traverse(args: &TraverseArgs) -> anyhow::Result<()> {
    let model = RobotModel::aliengo()?;
    let course = load_course(args.profile.as_deref())?;
    let map = match &args.map {
        Some(dir) => LocomotionMap::from_dir(dir)?,
        None => LocomotionMap::embedded()?,
    };
    let policies: Vec<PolicyKind> = match args.policy {
        PolicyArg::Walk => vec![PolicyKind::Walk],
        PolicyArg::Slide => vec![PolicyKind::Slide],
        PolicyArg::Adaptive => vec![PolicyKind::Adaptive],
        PolicyArg::Oracle => vec![PolicyKind::Oracle],
        PolicyArg::All => PolicyKind::ALL.to_vec(),
    };
    let settings = TraverseSettings::new(args.mu_s, args.seed);
    let records = match (&args.log, policies.as_slice()) {
        (Some(path), &[policy]) => {
            let mut bag = BagWriter::create(path, &bag_metadata(&course, policy, &settings)?, 1)?;
            let record = run_traverse(&model, &course, &map, policy, &settings, Some(&mut bag))?;
            bag.finish()?;
            vec![record]
        }
        (Some(_), _) => anyhow::bail!(
            "--log records one traverse: choose one --policy (walk, slide, adaptive or oracle)"
        ),
        (None, _) => run_policies(&model, &course, &map, &policies, &settings)?,
    };
    if let Some(path) = &args.figure {
        draw_traverse_figure(path, &course, &records)?;
    }
    print_traverses(
        &records,
        args.json && args.policy == PolicyArg::All,
        args.json,
    )
}

fn builtin_model() -> anyhow::Result<RobotModel> {
    RobotModel::aliengo().context("built-in robot model")
}

/// The signal table of a run's bag, through the configuration stored in it.
fn bag_signals(model: &RobotModel, path: &Path) -> anyhow::Result<Signals> {
    let bag = read_bag(path)?;
    let config = RunConfig::from_bag(&bag, path)?;
    Ok(signals_from_bag(model, &bag, &config)?)
}

fn export(args: &ExportArgs) -> anyhow::Result<()> {
    let model = builtin_model()?;
    let signals = bag_signals(&model, &args.bag)?;
    for path in args.csv.iter().chain(args.parquet.iter()) {
        signals.write(path)?;
        println!("{} rows written to {}", signals.rows.len(), path.display());
    }
    Ok(())
}

fn cot(args: &CotArgs) -> anyhow::Result<()> {
    let model = builtin_model()?;
    let is_bag = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
    let signals = if is_bag {
        bag_signals(&model, &args.file)?
    } else {
        Signals::read(&args.file)?
    };
    let result = if args.cartesian {
        let model = model.with_actuators(args.actuators.into());
        cartesian_cot(&model, &signals, args.window)?
    } else {
        joint_cot(&signals, args.window)?
    };
    print_cot(&result, args.json)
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
        config.regolith.repetitions = reps;
    }
    if args.no_granular {
        config.granular.enabled = false;
    }
    if args.no_regolith {
        config.regolith.enabled = false;
    }
    if args.traverse {
        config.traverse.enabled = true;
    }
    if let Some(actuators) = args.actuators {
        config.actuators = actuators.into();
    }
    if let Some(substeps) = args.substeps {
        config.walk.substeps = substeps;
        config.slide.substeps = substeps;
    }
    if let Some(time_step_s) = args.time_step {
        config.walk.time_step_s = time_step_s;
        config.slide.time_step_s = time_step_s;
        config.regolith.time_step_s = time_step_s;
    }
    if args.mass_matrix_every_substep {
        config.walk.mass_matrix_every_substep = true;
        config.slide.mass_matrix_every_substep = true;
    }
    if args.link_sum_mass_matrix {
        config.composite_mass_matrix = false;
    }
    config.validate()?;
    if args.prepare_beds {
        let beds = prepare_granular_beds(&config, &SweepBar::new())?;
        println!(
            "{beds} granular beds ready in {}",
            config.granular.bed.cache_dir.display()
        );
        return Ok(());
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let options = SweepOptions {
        out: args.out.clone(),
        jobs,
        resume: args.resume,
        stop_after: args.stop_after,
        keep_logs: args.log,
        shard: args.shard,
    };
    let started = std::time::Instant::now();
    let done = run_sweep(&config, &options, &SweepBar::new())?;
    if let Some(shard) = args.shard {
        // A shard's tables would cover part of the grid: they come from the merge.
        println!(
            "shard {shard}: {done} runs in {:.0} s, saved in {}; combine the shards with `glissade merge OUT DIR...`",
            started.elapsed().as_secs_f64(),
            args.out.display()
        );
        return Ok(());
    }
    let analysis = write_outputs(&args.out, &config)?;
    println!(
        "{done} runs in {:.0} s; {} of {} planned runs saved ({} failed); results in {}",
        started.elapsed().as_secs_f64(),
        analysis.runs,
        plan(&config).len(),
        analysis.failed,
        args.out.display()
    );
    Ok(())
}

/// Writes the tables, figures and summary of the sweep folder `dir`; returns its analysis.
fn write_outputs(dir: &Path, config: &SweepConfig) -> anyhow::Result<Analysis> {
    let (_, runs, analysis) = load_and_analyse(dir)?;
    write_tables(dir, &runs, &analysis)?;
    draw_figures(dir, &analysis)?;
    write_traverse_outputs(config, dir)?;
    write_summary(dir, config, &analysis)?;
    Ok(analysis)
}

fn merge(out: &Path, dirs: &[std::path::PathBuf]) -> anyhow::Result<()> {
    let (config, report) = merge_shards(out, dirs)?;
    write_outputs(out, &config)?;
    for (id, from) in &report.duplicates {
        eprintln!(
            "duplicate run {id} in {} folders (identical records; one kept)",
            from.len()
        );
    }
    if !report.repeated_shards.is_empty() {
        eprintln!("shards given more than once: {:?}", report.repeated_shards);
    }
    if !report.missing_shards.is_empty() {
        eprintln!("shards not given: {:?}", report.missing_shards);
    }
    if !report.missing.is_empty() {
        let shown: Vec<&str> = report.missing.iter().take(10).map(String::as_str).collect();
        eprintln!(
            "{} planned runs are missing (the tables leave them out): {}{}",
            report.missing.len(),
            shown.join(", "),
            if report.missing.len() > 10 {
                ", ..."
            } else {
                ""
            }
        );
    }
    println!(
        "{} of {} planned runs merged from {} shard folders into {} (account in merge.log)",
        report.runs,
        plan(&config).len(),
        dirs.len(),
        out.display()
    );
    Ok(())
}

fn load_and_analyse(dir: &Path) -> anyhow::Result<(SweepConfig, Vec<SavedRun>, Analysis)> {
    let config = load_config(dir)?;
    let runs = load_runs(&config, dir)?;
    let analysis = analyse(&config, &runs);
    Ok((config, runs, analysis))
}

fn replay(args: &ReplayArgs) -> anyhow::Result<GranularRun> {
    let model = builtin_model()?;
    let options = GranularOptions {
        particle_diameter: args.particle_diameter,
        youngs_modulus: args.youngs_modulus,
        bed_length: args.bed_length,
        bed_width: args.bed_width,
        bed_depth: args.bed_depth,
        bed_wings: !args.no_bed_wings,
        bed_tile_length: (!args.no_bed_tiles).then_some(args.bed_tile_length),
        time_step_fraction: args.time_step_fraction,
        cache_dir: args.cache.clone(),
    };
    let source = match (&args.from, args.slope) {
        (Some(path), _) => RigidSource::from_bag(&model, path)?,
        (None, Some(slope)) => {
            // Bad bed options are reported before the rigid run is simulated.
            options.bed_spec(slope, LUNAR_GRAVITY).validate()?;
            let scenario = Scenario::new(ScenarioConfig {
                slope_deg: slope,
                mu_s: args.mu_s,
                seed: args.seed,
                ..ScenarioConfig::default()
            })?;
            if !(args.distance.is_finite() && args.distance > 0.0 && args.distance <= 20.0) {
                anyhow::bail!("--distance {} is not allowed: 0 < d <= 20 m", args.distance);
            }
            eprintln!(
                "re-simulating the rigid sliding run (slope {slope} deg, mu_s {}, seed {})",
                args.mu_s, args.seed
            );
            let params = ControllerParams::default();
            let spec =
                EpisodeSpec::with_distance(Mode::Slide, params.slide.speed_mps, args.distance);
            RigidSource::simulate(&model, &scenario, &params, &spec)?
        }
        (None, None) => anyhow::bail!("give --from RUN.mcap or --slope DEG"),
    };
    let bar = ReplayBar::new()?;
    let run = replay_granular(&model, &source, &options, &mut |stage, f| {
        bar.show(stage, f)
    })?;
    bar.finish();
    Ok(run)
}

fn simulate(args: &RunArgs) -> anyhow::Result<Episode> {
    let scenario = Scenario::new(ScenarioConfig {
        slope_deg: args.slope,
        gravity_mps2: args.gravity,
        mu_s: args.mu_s,
        seed: args.seed,
        actuators: args.actuators.into(),
        substeps: args
            .substeps
            .unwrap_or_else(|| Mode::from(args.mode).default_substeps()),
        time_step_s: args
            .time_step
            .unwrap_or_else(|| Mode::from(args.mode).default_time_step_s(args.terrain.into())),
        mass_matrix_every_substep: args.mass_matrix_every_substep,
        composite_mass_matrix: !args.link_sum_mass_matrix,
        terrain: args.terrain.into(),
        soil: args.soil.into(),
        ..ScenarioConfig::default()
    })?;
    let model = builtin_model()?;
    let params = ControllerParams::with_walker(args.walker.into(), args.speed);
    let spec = EpisodeSpec::new(args.mode.into(), args.speed);
    let log = args.log.as_deref().map(|path| BagLog {
        path,
        every: args.log_every as usize,
    });
    Ok(run_rigid(&model, &scenario, &params, &spec, log)?)
}

/// `glissade calibrate-soil`: the bevameter tests on the DEM gravel and the fitted soil.
fn calibrate_soil(cache: PathBuf, json: bool) -> anyhow::Result<()> {
    let settings = CalibrationSettings {
        cache_dir: cache,
        ..CalibrationSettings::default()
    };
    let bar = ReplayBar::new()?;
    let calibration = calibrate(&settings, &mut |stage, f| bar.show(stage, f))?;
    bar.finish();
    if json {
        println!("{}", serde_json::to_string_pretty(&calibration)?);
        return Ok(());
    }
    let s = &calibration.soil;
    let i = &calibration.shell_interface;
    println!("DEM gravel ({} particles), fitted:", calibration.particles);
    println!(
        "  k_c                {:.4e} N/m^(n+1) (cohesionless)",
        s.k_c
    );
    println!("  k_phi              {:.4e} N/m^(n+2)", s.k_phi);
    println!("  n                  {:.4}", s.n);
    println!("  cohesion           {:.1} Pa", s.cohesion);
    println!("  friction angle     {:.2} deg", s.friction_angle_deg);
    println!("  K (soil)           {:.5} m", s.shear_modulus);
    println!(
        "  shell interface    friction {:.4}, K {:.5} m",
        i.friction, i.shear_modulus
    );
    Ok(())
}

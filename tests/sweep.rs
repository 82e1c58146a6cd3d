//! The sweep end to end on the quick grid: every output exists and parses, the figures are
//! real images, the crossings agree with the conditions, and the runs table is the same for
//! one worker or two and after an interruption and a resume.

use std::path::{Path, PathBuf};

use glissade::cot::signals::{float_column, read_frame};
use glissade::study::analysis::{analyse, write_tables};
use glissade::study::figures::{FIGURES, draw_figures};
use glissade::study::summary::write_summary;
use glissade::study::sweep::config::SweepConfig;
use glissade::study::sweep::plan::plan;
use glissade::study::sweep::{Silent, SweepOptions, load_runs, run_sweep};

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glissade-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn sweep(out: &Path, jobs: usize, resume: bool, stop_after: Option<usize>) {
    let options = SweepOptions {
        out: out.to_path_buf(),
        jobs,
        resume,
        stop_after,
        keep_logs: false,
        shard: None,
    };
    run_sweep(&SweepConfig::quick(), &options, &Silent).expect("sweep");
    let config = SweepConfig::quick();
    let runs = load_runs(&config, out).expect("runs");
    let analysis = analyse(&config, &runs);
    write_tables(out, &runs, &analysis).expect("tables");
    draw_figures(out, &analysis).expect("figures");
    write_summary(out, &config, &analysis).expect("summary");
}

/// A fresh sweep into `out` on two workers.
fn two_workers(out: &Path) -> SweepOptions {
    SweepOptions {
        out: out.to_path_buf(),
        jobs: 2,
        resume: false,
        stop_after: None,
        keep_logs: false,
        shard: None,
    }
}

/// crossings.csv agrees with conditions.csv on the ground `terrain`: for every compared
/// pair, Delta CoT from the conditions' means at the shared slopes, its sign changes
/// interpolated linearly, are exactly the reported transition angles, and a pair without a
/// sign change says so.
///
/// Long on purpose: one comparison of two tables, pair by pair.
fn assert_crossings_follow_the_conditions(dir: &Path, config: &SweepConfig, terrain: &str) {
    let conditions = read_frame(&dir.join("conditions.csv")).expect("conditions.csv");
    let crossings = read_frame(&dir.join("crossings.csv")).expect("crossings.csv");
    let text = |frame: &polars::prelude::DataFrame, name: &str| -> Vec<String> {
        frame
            .column(name)
            .expect("column")
            .str()
            .expect("text")
            .into_iter()
            .map(|v| v.unwrap_or("").to_string())
            .collect()
    };
    let mode = text(&conditions, "mode");
    let ground = text(&conditions, "terrain");
    let slope = float_column(&conditions, "slope_deg").expect("slope");
    let speed = float_column(&conditions, "speed_mps").expect("speed");
    let mu = float_column(&conditions, "mu_s").expect("mu");
    let mean = float_column(&conditions, "cot_mean").expect("mean");
    let mean_of = |m: &str, s: f64, pick: &dyn Fn(usize) -> bool| -> Option<f64> {
        (0..mode.len())
            .find(|&i| mode[i] == m && ground[i] == terrain && slope[i] == s && pick(i))
            .map(|i| mean[i])
    };
    let verdict = text(&crossings, "verdict");
    let pair_ground = text(&crossings, "terrain");
    let pair_speed = float_column(&crossings, "speed_mps").expect("speed");
    let pair_mu = float_column(&crossings, "mu_s").expect("mu");
    let alpha = crossings
        .column("alpha_star_deg")
        .expect("alpha*")
        .f64()
        .expect("f64")
        .clone();
    let mut slopes = config.walk.slopes_deg.clone();
    slopes.sort_by(f64::total_cmp);
    for &v in &config.comparison.speeds_mps {
        for &m in &config.comparison.mu_s {
            let shared: Vec<(f64, f64)> = slopes
                .iter()
                .filter_map(|&s| {
                    let slide = mean_of("slide", s, &|i| mu[i] == m)?;
                    let walk = mean_of("walk", s, &|i| speed[i] == v)?;
                    Some((s, slide - walk))
                })
                .collect();
            let expected: Vec<f64> = shared
                .windows(2)
                .filter(|w| w[0].1 * w[1].1 < 0.0)
                .map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1))
                .collect();
            let rows: Vec<usize> = (0..crossings.height())
                .filter(|&r| pair_ground[r] == terrain && pair_speed[r] == v && pair_mu[r] == m)
                .collect();
            let reported: Vec<f64> = rows.iter().filter_map(|&r| alpha.get(r)).collect();
            assert_eq!(
                reported.len(),
                expected.len(),
                "pair v {v} mu {m}: reported {reported:?}, conditions give {expected:?}"
            );
            for (got, want) in reported.iter().zip(&expected) {
                assert!(
                    (got - want).abs() < 1e-9,
                    "pair v {v} mu {m}: {got} vs {want}"
                );
            }
            if expected.is_empty() {
                let always = if shared.iter().all(|p| p.1 < 0.0) {
                    "sliding always cheaper"
                } else {
                    "walking always cheaper"
                };
                assert_eq!(rows.len(), 1, "one verdict row for pair v {v} mu {m}");
                assert_eq!(verdict[rows[0]], always, "pair v {v} mu {m}");
            }
        }
    }
}

/// Long on purpose: the sweeps are costly, so each output is checked on the same ones.
#[test]
fn quick_sweep_writes_every_output_and_is_reproducible() {
    let config = SweepConfig::quick();
    let planned = plan(&config).len();
    let two = out_dir("two");
    sweep(&two, 2, false, None);

    // Tables parse and have the planned rows.
    let runs = read_frame(&two.join("runs.parquet")).expect("runs.parquet");
    assert_eq!(runs.height(), planned);
    assert_eq!(
        read_frame(&two.join("runs.csv"))
            .expect("runs.csv")
            .height(),
        planned
    );
    let conditions = read_frame(&two.join("conditions.csv")).expect("conditions.csv");
    assert_eq!(
        conditions.height(),
        2 + 4,
        "2 walking and 4 sliding conditions"
    );
    for f in FIGURES {
        let png = std::fs::read(two.join(format!("{f}.png"))).expect("png");
        assert!(
            png.starts_with(b"\x89PNG") && png.len() > 10_000,
            "{f}.png is not a drawn image"
        );
        let svg = std::fs::read_to_string(two.join(format!("{f}.svg"))).expect("svg");
        assert!(
            svg.contains("<svg") && svg.contains("ramp slope (deg)"),
            "{f}.svg lacks its axis"
        );
    }
    let summary = std::fs::read_to_string(two.join("summary.md")).expect("summary");
    assert!(
        summary.contains("Transition angles")
            && summary.contains("walk_cot.png")
            && summary.contains("[walk]")
    );

    assert_crossings_follow_the_conditions(&two, &config, "rigid");

    // One worker gives the same table.
    let one = out_dir("one");
    sweep(&one, 1, false, None);
    let table = |dir: &Path| std::fs::read_to_string(dir.join("runs.csv")).expect("runs.csv");
    assert_eq!(table(&one), table(&two), "--jobs 1 and --jobs 2 differ");

    // An interrupted sweep, resumed, gives the same table too.
    let staged = out_dir("staged");
    sweep(&staged, 2, false, Some(5));
    assert_eq!(
        read_frame(&staged.join("runs.csv"))
            .expect("partial")
            .height(),
        5
    );
    sweep(&staged, 2, true, None);
    assert_eq!(table(&staged), table(&two), "the resumed sweep differs");

    // Starting over in a folder that holds runs is refused without --resume.
    let options = SweepOptions {
        out: two.clone(),
        jobs: 1,
        resume: false,
        stop_after: None,
        keep_logs: false,
        shard: None,
    };
    let err = run_sweep(&config, &options, &Silent).expect_err("existing runs");
    assert!(err.to_string().contains("--resume"), "{err}");
    for dir in [two, one, staged] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// A sweep split into shards and merged is the one-machine sweep: the same records, the same
/// runs table to the byte; a merge refuses shards of another configuration or version, and
/// reports missing and duplicate runs.
///
/// Long on purpose: one sharded sweep, then each refusal and report in turn.
#[test]
fn shards_merge_into_the_one_machine_sweep() {
    use glissade::study::sweep::merge::merge_shards;
    use glissade::study::sweep::shard::{SHARD_MARKER, Shard};

    let config = SweepConfig::quick();
    let whole = out_dir("whole");
    sweep(&whole, 2, false, None);
    // The folder of shard k (out_dir would empty it).
    let shard_dir = |k: usize| {
        std::env::temp_dir().join(format!("glissade-sweep-{}-shard{k}", std::process::id()))
    };
    let run_shard = |k: usize, count: usize, config: &SweepConfig| {
        let options = SweepOptions {
            out: out_dir(&format!("shard{k}")),
            jobs: 1,
            resume: false,
            stop_after: None,
            keep_logs: false,
            shard: Some(Shard { index: k, count }),
        };
        run_sweep(config, &options, &Silent).expect("shard");
    };
    for k in 1..=3 {
        run_shard(k, 3, &config);
    }
    let dirs: Vec<PathBuf> = (1..=3).map(shard_dir).collect();
    let merged = out_dir("merged");
    let (merged_config, report) = merge_shards(&merged, &dirs).expect("merge");
    assert_eq!(merged_config, config);
    assert_eq!(report.runs, plan(&config).len());
    assert!(report.missing.is_empty() && report.duplicates.is_empty());
    let runs = load_runs(&config, &merged).expect("merged runs");
    let analysis = analyse(&config, &runs);
    write_tables(&merged, &runs, &analysis).expect("tables");
    let bytes = |dir: &Path| std::fs::read(dir.join("runs.csv")).expect("runs.csv");
    assert!(bytes(&merged) == bytes(&whole), "merged runs.csv differs");

    // Into a folder that holds a sweep: refused.
    let err = merge_shards(&merged, &dirs).expect_err("existing sweep");
    assert!(err.to_string().contains("already holds a sweep"), "{err}");

    // Two shards only: the third's runs are reported missing, the shard too.
    let partial = out_dir("partial");
    let (_, report) = merge_shards(&partial, &dirs[..2]).expect("partial merge");
    assert_eq!(report.missing_shards, vec![3]);
    let third = std::fs::read_dir(shard_dir(3).join("runs"))
        .expect("shard 3")
        .count();
    assert_eq!(report.missing.len(), third);
    assert!(third > 0);

    // The same shard twice: identical duplicates, reported and kept once.
    let twice = out_dir("twice");
    let given = [
        dirs[0].clone(),
        dirs[0].clone(),
        dirs[1].clone(),
        dirs[2].clone(),
    ];
    let (_, report) = merge_shards(&twice, &given).expect("duplicate merge");
    assert_eq!(report.repeated_shards, vec![1]);
    assert!(!report.duplicates.is_empty());
    assert_eq!(report.runs, plan(&config).len());

    // A record that differs between two copies: refused, naming the run.
    let edited = out_dir("edited");
    let copy = out_dir("copy");
    std::fs::create_dir_all(copy.join("runs")).expect("copy");
    for name in ["config.toml", SHARD_MARKER] {
        std::fs::copy(dirs[0].join(name), copy.join(name)).expect("copy file");
    }
    let record = std::fs::read_dir(dirs[0].join("runs"))
        .expect("runs")
        .flatten()
        .next()
        .expect("a record")
        .path();
    let text = std::fs::read_to_string(&record).expect("record");
    let changed = text.replacen("\"repetition\"", "\"repetition\" ", 1);
    std::fs::write(
        copy.join("runs").join(record.file_name().expect("name")),
        changed,
    )
    .expect("write");
    let err = merge_shards(&edited, &[dirs[0].clone(), copy.clone()]).expect_err("differs");
    let id = record.file_stem().and_then(|s| s.to_str()).expect("id");
    assert!(
        err.to_string().contains(id) && err.to_string().contains("different records"),
        "{err}"
    );

    // Another version: refused.
    let marker = copy.join(SHARD_MARKER);
    let text = std::fs::read_to_string(&marker).expect("marker");
    std::fs::write(
        &marker,
        text.replace(env!("CARGO_PKG_VERSION"), "0.0.1-other"),
    )
    .expect("w");
    let _ = std::fs::remove_dir_all(&edited);
    let err = merge_shards(&edited, &[dirs[1].clone(), copy.clone()]).expect_err("version");
    assert!(err.to_string().contains("0.0.1-other"), "{err}");

    // Another configuration: refused, naming the key that differs.
    let mut other = config.clone();
    other.repetitions = 1;
    run_shard(4, 5, &other);
    let err = merge_shards(&edited, &[dirs[0].clone(), shard_dir(4)]).expect_err("config");
    assert!(err.to_string().contains("repetitions"), "{err}");

    // A folder that is no shard: refused.
    let err = merge_shards(&edited, std::slice::from_ref(&whole)).expect_err("no shard");
    assert!(err.to_string().contains("not a shard folder"), "{err}");

    // Resuming a shard folder as another shard: refused.
    let options = SweepOptions {
        out: shard_dir(1),
        jobs: 1,
        resume: true,
        stop_after: None,
        keep_logs: false,
        shard: Some(Shard { index: 2, count: 3 }),
    };
    let err = run_sweep(&config, &options, &Silent).expect_err("other shard");
    assert!(err.to_string().contains("shard 1/3"), "{err}");

    for dir in [whole, merged, partial, twice, edited, copy]
        .into_iter()
        .chain((1..=4).map(shard_dir))
    {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn the_traverse_block_runs_every_policy_resumes_and_reports() {
    use glissade::study::sweep::traverse_block::{
        load_traverses, traverse_section, write_traverse_outputs,
    };
    let mut config = SweepConfig::quick();
    config.traverse.enabled = true;
    config.traverse.mu_s = vec![0.6];
    config.traverse.repetitions = 1;
    let out = out_dir("traverse");
    let options = two_workers(&out);
    let grid = plan(&config).len();
    let done = run_sweep(&config, &options, &Silent).expect("sweep");
    assert_eq!(done, grid + 4, "the grid's runs and the four traverses");
    let records = load_traverses(&config, &out).expect("records");
    assert_eq!(records.len(), 4);
    for r in &records {
        assert_eq!(
            r.status,
            glissade::study::run_record::RunStatus::Ok,
            "{}: {:?}",
            r.policy.label(),
            r.failure
        );
    }
    write_traverse_outputs(&config, &out).expect("outputs");
    let table = std::fs::read_to_string(out.join("traverse.csv")).expect("table");
    assert_eq!(table.lines().count(), 5, "{table}");
    assert!(out.join("traverse.png").exists() && out.join("traverse.svg").exists());
    let section = traverse_section(&config, &out).expect("section");
    assert!(
        section.contains("| 0.6 | oracle |") && section.contains("adaptive"),
        "{section}"
    );
    // Resuming finds every record and runs nothing again.
    let resumed = SweepOptions {
        resume: true,
        ..options
    };
    assert_eq!(run_sweep(&config, &resumed, &Silent).expect("resume"), 0);
    let _ = std::fs::remove_dir_all(&out);
}

/// The regolith block: the quick grid again on lunar regolith, every run recorded on its
/// soil, its transition angles computed from its own conditions only, its own figures and
/// its section of summary.md next to the rigid angles.
#[test]
fn the_regolith_block_runs_the_grid_on_soil_and_reports_it_beside_the_rigid_ramp() {
    use glissade::model::{SoilPreset, TerrainKind};
    use glissade::study::figures::REGOLITH_PREFIX;
    let mut config = SweepConfig::quick();
    config.regolith.enabled = true;
    let rigid_only = {
        let mut c = config.clone();
        c.regolith.enabled = false;
        plan(&c)
    };
    let planned = plan(&config);
    assert_eq!(planned.len(), 2 * rigid_only.len(), "the grid twice");
    let out = out_dir("regolith");
    let options = two_workers(&out);
    run_sweep(&config, &options, &Silent).expect("sweep");
    let runs = load_runs(&config, &out).expect("runs");
    assert_eq!(runs.len(), planned.len());
    for run in &runs {
        let setup = run.record.conditions.setup;
        let on_soil = run.run_id.contains("regolith-");
        assert_eq!(
            (setup.terrain, setup.soil),
            if on_soil {
                (TerrainKind::Regolith, Some(SoilPreset::Lunar))
            } else {
                (TerrainKind::Rigid, None)
            },
            "{}",
            run.run_id
        );
        // On level regolith at mu_s 0.8 the belly can bog down for good: a run then ends
        // labelled a timeout, with its distance, and counts in no mean (README, "Deformable
        // regolith": the default sweep's level slides at mu_s 0.7 and 0.8 time out so).
        // Every other run of the block completes.
        use glissade::study::run_record::RunStatus;
        if run.record.status == RunStatus::Timeout {
            assert!(
                run.run_id.starts_with("slide-regolith-a00.0-mu0.80-"),
                "{}: {:?}",
                run.run_id,
                run.record.failure
            );
            assert!(
                run.record
                    .failure
                    .as_deref()
                    .is_some_and(|f| f.contains("covered")),
                "{:?}",
                run.record.failure
            );
        } else {
            assert_eq!(
                run.record.status,
                RunStatus::Ok,
                "{}: {:?}",
                run.run_id,
                run.record.failure
            );
        }
    }
    // The same seed and condition on the two grounds are two different runs.
    let cot_of = |id: &str| {
        runs.iter()
            .find(|r| r.run_id == id)
            .and_then(|r| r.record.cot)
            .expect("ok run")
    };
    let rigid = cot_of("slide-a30.0-mu0.40-r00");
    let soil = cot_of("slide-regolith-a30.0-mu0.40-r00");
    assert!((rigid - soil).abs() > 1e-3 * rigid, "{rigid} vs {soil}");
    let analysis = analyse(&config, &runs);
    write_tables(&out, &runs, &analysis).expect("tables");
    draw_figures(&out, &analysis).expect("figures");
    write_summary(&out, &config, &analysis).expect("summary");
    assert_crossings_follow_the_conditions(&out, &config, "rigid");
    assert_crossings_follow_the_conditions(&out, &config, "regolith");
    for f in FIGURES {
        for ext in ["png", "svg"] {
            let path = out.join(format!("{REGOLITH_PREFIX}{f}.{ext}"));
            assert!(
                std::fs::metadata(&path).is_ok_and(|m| m.len() > 1000),
                "{}",
                path.display()
            );
        }
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).expect("summary");
    let section = &summary[summary
        .find("## On lunar regolith, next to the rigid ramp")
        .expect("regolith section")..];
    for mu in &config.comparison.mu_s {
        assert!(section.contains(&format!("| 0.2 | {mu} |")), "{section}");
    }
    assert!(section.contains("reference / identified / lunar regolith"));
    let _ = std::fs::remove_dir_all(&out);
}

/// A sweep with a granular block on two workers finishes, and its runs table is one
/// worker's: the bed settles and the replay runs each on a thread of their own while the
/// other worker takes the rigid runs (a worker that waited inside rayon for them could take
/// the other worker's queue loop and never return), and the one-thread DEM gives the same
/// numbers. A 1.0 x 0.6 m bed, one 20 degree replay of 0.2 m.
#[test]
fn a_sweep_with_a_granular_block_finishes_and_two_workers_give_one_workers_runs() {
    let mut config = SweepConfig::quick();
    config.repetitions = 1;
    config.distance_m = 0.2;
    config.walk.slopes_deg = vec![0.0];
    config.slide.slopes_deg = vec![0.0, 20.0];
    config.slide.mu_s = vec![0.6];
    config.comparison.mu_s = vec![0.6];
    config.granular.enabled = true;
    config.granular.slopes_deg = vec![20.0];
    config.granular.mu_s = vec![0.6];
    config.granular.repetitions = 1;
    config.granular.bed.bed_length = 1.0;
    config.granular.bed.bed_width = 0.6;
    let mut tables = Vec::new();
    for jobs in [2, 1] {
        let out = out_dir(&format!("granular-{jobs}"));
        // A cold cache each time, so that both settle the bed.
        config.granular.bed.cache_dir = out.join("beds");
        let options = SweepOptions {
            jobs,
            ..two_workers(&out)
        };
        run_sweep(&config, &options, &Silent).expect("sweep");
        let runs = load_runs(&config, &out).expect("runs");
        assert_eq!(runs.len(), plan(&config).len(), "jobs {jobs}");
        let replay = runs
            .iter()
            .find(|r| r.run_id.starts_with("granular-"))
            .expect("the replay's record");
        assert!(
            replay.record.granular.is_some(),
            "jobs {jobs}: {:?}",
            replay.record
        );
        write_tables(&out, &runs, &analyse(&config, &runs)).expect("tables");
        tables.push(std::fs::read_to_string(out.join("runs.csv")).expect("runs.csv"));
    }
    assert_eq!(tables[0], tables[1], "--jobs 2 and --jobs 1 differ");
}

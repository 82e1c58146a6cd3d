//! The sweep end to end on the quick grid: every output exists and parses, the figures are
//! real images, the crossings agree with the conditions, and the runs table is the same for
//! one worker or two and after an interruption and a resume.

use std::path::{Path, PathBuf};

use glissade::cli::analysis::{analyse, write_tables};
use glissade::cli::figures::{FIGURES, draw_figures};
use glissade::cli::summary::write_summary;
use glissade::cli::sweep::{SweepOptions, load_runs, plan, run_sweep};
use glissade::cli::sweep_config::SweepConfig;
use glissade::cot::signals::{float_column, read_frame};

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
        progress: false,
    };
    run_sweep(&SweepConfig::quick(), &options).expect("sweep");
    let config = SweepConfig::quick();
    let runs = load_runs(&config, out).expect("runs");
    let analysis = analyse(&config, &runs);
    write_tables(out, &runs, &analysis).expect("tables");
    draw_figures(out, &analysis).expect("figures");
    write_summary(out, &config, &analysis).expect("summary");
}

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
    let crossings = read_frame(&two.join("crossings.csv")).expect("crossings.csv");
    assert_eq!(
        crossings.height(),
        2,
        "one row per pair without several crossings"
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

    // crossings.csv agrees with conditions.csv: interpolating the conditions' means between
    // the slopes around each reported alpha* gives that alpha*.
    let mode: Vec<String> = conditions
        .column("mode")
        .expect("mode")
        .str()
        .expect("text")
        .into_no_null_iter()
        .map(String::from)
        .collect();
    let slope = float_column(&conditions, "slope_deg").expect("slope");
    let speed = float_column(&conditions, "speed_mps").expect("speed");
    let mu = float_column(&conditions, "mu_s").expect("mu");
    let mean = float_column(&conditions, "cot_mean").expect("mean");
    let find = |m: &str, s: f64, pick: &dyn Fn(usize) -> bool| -> f64 {
        (0..mode.len())
            .find(|&i| mode[i] == m && slope[i] == s && pick(i))
            .map(|i| mean[i])
            .expect("condition")
    };
    let alpha = float_column(&crossings, "alpha_star_deg").expect("alpha*");
    let pair_speed = float_column(&crossings, "speed_mps").expect("speed");
    let pair_mu = float_column(&crossings, "mu_s").expect("mu");
    for row in 0..crossings.height() {
        let delta = |s: f64| {
            find("slide", s, &|i| mu[i] == pair_mu[row])
                - find("walk", s, &|i| speed[i] == pair_speed[row])
        };
        let (a, b) = (delta(0.0), delta(30.0));
        assert!(
            a * b < 0.0,
            "row {row}: a reported crossing needs a sign change"
        );
        let expected = 30.0 * a / (a - b);
        assert!(
            (alpha[row] - expected).abs() < 1e-9,
            "row {row}: {} vs {expected}",
            alpha[row]
        );
    }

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
        progress: false,
    };
    let err = run_sweep(&config, &options).expect_err("existing runs");
    assert!(err.to_string().contains("--resume"), "{err}");
    for dir in [two, one, staged] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

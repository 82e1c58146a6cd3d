//! The sweep's regolith block on the command line: `--no-regolith` turns it off and
//! `--reps` sets its repetitions (read back from the folder's saved configuration), and a
//! bad `[regolith]` table is refused with its key named, exit code 2, nothing written.

mod common;

use std::path::{Path, PathBuf};

use common::glissade;
use glissade_study::model::SoilPreset;
use glissade_study::sweep::config::{RegolithBlock, SweepConfig};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glissade-regolith-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    dir
}

/// The regolith block of the configuration a sweep saved in `out`.
fn saved_regolith(out: &Path) -> RegolithBlock {
    let text = std::fs::read_to_string(out.join("config.toml")).expect("saved configuration");
    SweepConfig::from_toml(&text).expect("valid").regolith
}

#[test]
fn no_regolith_and_reps_reach_the_regolith_block() {
    let dir = temp("flags");
    for (flags, enabled, reps) in [
        (vec!["--no-regolith"], false, 10),
        (vec!["--reps", "3"], true, 3),
    ] {
        let out = dir.join(flags.join(""));
        let mut args = vec![
            "sweep",
            "--no-granular",
            "--stop-after",
            "0",
            "--out",
            out.to_str().expect("utf8"),
        ];
        args.extend(flags.iter().copied());
        let (code, stderr) = glissade(&args);
        assert_eq!(code, 0, "{stderr}");
        let block = saved_regolith(&out);
        assert_eq!(
            (block.enabled, block.repetitions, block.soil),
            (enabled, reps, SoilPreset::Lunar),
            "{flags:?}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_bad_regolith_table_names_its_key_and_exits_two() {
    let dir = temp("bad");
    let default = include_str!("../../../configs/sweep.toml");
    for (from, to, key) in [
        ("soil = \"lunar\"", "soil = \"mud\"", "mud"),
        (
            "soil = \"lunar\"\nrepetitions = 10",
            "soil = \"lunar\"\nrepetitions = 0",
            "regolith.repetitions",
        ),
    ] {
        assert!(default.contains(from), "the default has {from}");
        let config = dir.join("bad.toml");
        std::fs::write(&config, default.replace(from, to)).expect("write");
        let out = dir.join("out");
        let (code, stderr) = glissade(&[
            "sweep",
            "--config",
            config.to_str().expect("utf8"),
            "--out",
            out.to_str().expect("utf8"),
        ]);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains(key), "{key}: {stderr}");
        assert!(
            !out.exists(),
            "nothing written for a rejected configuration"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

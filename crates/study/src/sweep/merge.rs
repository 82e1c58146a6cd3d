//! `glissade merge OUT DIR...`: the folders of a sharded sweep combined into one sweep folder,
//! as if one machine had run the whole plan. It refuses folders of different configurations
//! or versions, and reports the runs that are missing or that two shards both hold.
//!
//! Records are copied byte for byte, so the merged tables are those a one-machine sweep of the
//! same configuration writes (runs are deterministic; wall times stay out of the tables).

use std::path::{Path, PathBuf};

use super::config::SweepConfig;
use super::plan::plan;
use super::shard::{SHARD_MARKER, ShardMarker};
use super::traverse_block::{plan_traverses, traverse_dir};
use super::{SavedRun, load_config, record_path, runs_dir};
use crate::atomic_file::write_atomically;
use crate::error::StudyError;

/// What a merge found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MergeReport {
    /// Records copied into the merged folder.
    pub runs: usize,
    /// Planned runs that no shard holds.
    pub missing: Vec<String>,
    /// Runs that more than one shard holds, with the folders (the records were identical;
    /// one copy is kept).
    pub duplicates: Vec<(String, Vec<PathBuf>)>,
    /// Shard indices of the array that no folder holds (`1..=N`).
    pub missing_shards: Vec<usize>,
    /// Shard indices given by more than one folder.
    pub repeated_shards: Vec<usize>,
}

fn refuse(message: String) -> StudyError {
    StudyError::Merge(message)
}

/// The first line where two configurations differ, for the refusal message.
fn first_difference(a: &SweepConfig, b: &SweepConfig) -> String {
    let (a, b) = (
        a.to_toml().unwrap_or_default(),
        b.to_toml().unwrap_or_default(),
    );
    let mut section = String::new();
    for (x, y) in a.lines().zip(b.lines()) {
        if x.starts_with('[') {
            section = x.to_string();
        }
        if x != y {
            return format!("{section} `{x}` against `{y}`");
        }
    }
    "their lengths".to_string()
}

/// One shard folder as read for the merge.
struct ShardFolder {
    dir: PathBuf,
    config: SweepConfig,
    marker: ShardMarker,
}

fn read_shard(dir: &Path) -> Result<ShardFolder, StudyError> {
    let marker = ShardMarker::read(dir)?.ok_or_else(|| {
        refuse(format!(
            "{} is not a shard folder (no {SHARD_MARKER}; shards are made by `glissade sweep --shard K/N --out DIR`)",
            dir.display()
        ))
    })?;
    let config = load_config(dir)?;
    Ok(ShardFolder {
        dir: dir.to_path_buf(),
        config,
        marker,
    })
}

/// Checks that the shards belong to one sweep: same configuration, same version, same N.
fn check_same_sweep(shards: &[ShardFolder]) -> Result<(), StudyError> {
    let first = &shards[0];
    for other in &shards[1..] {
        if other.config != first.config {
            return Err(refuse(format!(
                "{} and {} hold different sweep configurations ({}); merge shards of one sweep only",
                first.dir.display(),
                other.dir.display(),
                first_difference(&first.config, &other.config)
            )));
        }
        if other.marker.version != first.marker.version {
            return Err(refuse(format!(
                "{} was run by glissade {} and {} by glissade {}; rerun the shards with one version",
                first.dir.display(),
                first.marker.version,
                other.dir.display(),
                other.marker.version
            )));
        }
        if other.marker.shard.count != first.marker.shard.count {
            return Err(refuse(format!(
                "{} is shard {} and {} is shard {}: they split the plan differently",
                first.dir.display(),
                first.marker.shard,
                other.dir.display(),
                other.marker.shard
            )));
        }
    }
    Ok(())
}

/// Merges the shard folders `dirs` into the new sweep folder `out` (which must not hold a
/// sweep): its configuration, every run record, and `merge.log`. Returns the configuration
/// and what was found; the caller writes the tables, figures and summary.
///
/// Long on purpose: read and check the shards, gather every planned run's copies, copy, log.
pub fn merge_shards(
    out: &Path,
    dirs: &[PathBuf],
) -> Result<(SweepConfig, MergeReport), StudyError> {
    if dirs.is_empty() {
        return Err(refuse("give at least one shard folder to merge".into()));
    }
    let shards = dirs
        .iter()
        .map(|d| read_shard(d))
        .collect::<Result<Vec<_>, _>>()?;
    check_same_sweep(&shards)?;
    if out.join("config.toml").exists() || runs_dir(out).exists() {
        return Err(StudyError::SweepFolder(format!(
            "{} already holds a sweep; merge into a new folder",
            out.display()
        )));
    }
    let config = shards[0].config.clone();
    let count = shards[0].marker.shard.count;
    let mut report = MergeReport::default();
    let mut indices: Vec<usize> = shards.iter().map(|s| s.marker.shard.index).collect();
    indices.sort_unstable();
    report.repeated_shards = indices
        .windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0])
        .collect();
    report.repeated_shards.dedup();
    report.missing_shards = (1..=count)
        .filter(|k| indices.binary_search(k).is_err())
        .collect();

    let out_runs = runs_dir(out);
    std::fs::create_dir_all(&out_runs).map_err(StudyError::io(&out_runs))?;
    for run in plan(&config) {
        let mut copies: Vec<(PathBuf, Vec<u8>)> = Vec::new();
        for shard in &shards {
            let path = record_path(&runs_dir(&shard.dir), &run.id);
            match std::fs::read(&path) {
                Ok(bytes) => copies.push((shard.dir.clone(), bytes)),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(StudyError::Io { path, source: e }),
            }
        }
        let Some((first_dir, bytes)) = copies.first() else {
            report.missing.push(run.id);
            continue;
        };
        // A record must read back as a run (a shard killed mid-write leaves none, but a
        // damaged disk might).
        serde_json::from_slice::<SavedRun>(bytes).map_err(|e| StudyError::Corrupt {
            path: record_path(&runs_dir(first_dir), &run.id),
            what: "run record",
            message: e.to_string(),
        })?;
        if copies.len() > 1 {
            if let Some((dir, _)) = copies.iter().find(|(_, b)| b != bytes) {
                return Err(refuse(format!(
                    "run {} is in {} and {} with different records: the shards did not compute the same run (different machines' floating point, or edited records); rerun one of them",
                    run.id,
                    first_dir.display(),
                    dir.display()
                )));
            }
            report.duplicates.push((
                run.id.clone(),
                copies.iter().map(|(d, _)| d.clone()).collect(),
            ));
        }
        write_atomically(&record_path(&out_runs, &run.id), bytes)?;
        report.runs += 1;
    }
    copy_traverses(&config, &shards, out)?;
    let config_text = config.to_toml()?;
    write_atomically(&out.join("config.toml"), config_text.as_bytes())?;
    write_atomically(
        &out.join("merge.log"),
        merge_log(&shards, &report).as_bytes(),
    )?;
    Ok((config, report))
}

/// Copies the traverse block's records (shard 1 runs the block) byte for byte.
fn copy_traverses(
    config: &SweepConfig,
    shards: &[ShardFolder],
    out: &Path,
) -> Result<(), StudyError> {
    for t in plan_traverses(config) {
        let name = format!("{}.json", t.id);
        for shard in shards {
            let path = traverse_dir(&shard.dir).join(&name);
            match std::fs::read(&path) {
                Ok(bytes) => {
                    let dir = traverse_dir(out);
                    std::fs::create_dir_all(&dir).map_err(StudyError::io(&dir))?;
                    write_atomically(&dir.join(&name), &bytes)?;
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(StudyError::Io { path, source: e }),
            }
        }
    }
    Ok(())
}

/// The merge's account, kept in the merged folder.
fn merge_log(shards: &[ShardFolder], report: &MergeReport) -> String {
    let mut log = String::new();
    for s in shards {
        log += &format!(
            "shard {} ({} runs planned, glissade {}): {}\n",
            s.marker.shard,
            s.marker.runs.len(),
            s.marker.version,
            s.dir.display()
        );
    }
    log += &format!("{} run records merged\n", report.runs);
    if !report.missing_shards.is_empty() {
        log += &format!("shards not given: {:?}\n", report.missing_shards);
    }
    if !report.repeated_shards.is_empty() {
        log += &format!("shards given twice: {:?}\n", report.repeated_shards);
    }
    for id in &report.missing {
        log += &format!("missing: {id}\n");
    }
    for (id, dirs) in &report.duplicates {
        let dirs: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        log += &format!(
            "duplicate (identical, one kept): {id} in {}\n",
            dirs.join(", ")
        );
    }
    log
}

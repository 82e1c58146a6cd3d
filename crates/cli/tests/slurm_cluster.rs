//! The sweep on a real Slurm cluster, not a mock: `scripts/slurm/local_cluster.sh` installs
//! `slurm-wlm` and `munge` from Debian's packages if they are missing and starts `munged`,
//! `slurmctld` and `slurmd` on this machine (one node, 2 CPUs, as root); the quick sweep is
//! submitted with `scripts/slurm/sweep.sh` as the bed job, a 3-task array and the merge
//! job; the merged `runs.csv` must be byte-identical to a one-machine quick sweep's. The
//! daemons the test started are stopped by their process ids, whatever the outcome.

use std::path::{Path, PathBuf};
use std::process::Command;

const GLISSADE: &str = env!("CARGO_BIN_EXE_glissade");

/// The checkout's root (this crate is `crates/cli`).
fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The local cluster, stopped when dropped (also when an assertion fails).
struct Cluster {
    state: PathBuf,
}

impl Cluster {
    fn start(state: &Path) -> Self {
        let status = Command::new(repo().join("scripts/slurm/local_cluster.sh"))
            .arg("start")
            .arg(state)
            .status()
            .expect("run local_cluster.sh");
        let cluster = Self {
            state: state.to_path_buf(),
        };
        assert!(
            status.success(),
            "the local Slurm cluster did not start (logs in {})",
            state.join("log").display()
        );
        cluster
    }

    fn conf(&self) -> PathBuf {
        self.state.join("slurm.conf")
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(repo().join("scripts/slurm/local_cluster.sh"))
            .arg("stop")
            .arg(&self.state)
            .status();
    }
}

fn pid_in(file: &Path) -> Option<u32> {
    std::fs::read_to_string(file).ok()?.trim().parse().ok()
}

#[test]
fn quick_sweep_as_a_slurm_job_array_matches_one_machine() {
    let root =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("slurm-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).expect("test folder");

    let one = root.join("one-machine");
    let status = Command::new(GLISSADE)
        .args(["sweep", "--quick", "--jobs", "2", "--out"])
        .arg(&one)
        .current_dir(&root)
        .status()
        .expect("one-machine sweep");
    assert!(status.success());

    let daemons = ["munged", "slurmctld", "slurmd"];
    let pids = {
        let cluster = Cluster::start(&root.join("cluster"));
        // munged has no pid file here if one was already running (the script then uses it).
        let pids: Vec<(&str, u32)> = daemons
            .iter()
            .filter_map(|&d| Some((d, pid_in(&cluster.state.join(format!("{d}.pid")))?)))
            .collect();
        assert!(pids.len() >= 2, "slurmctld and slurmd pid files: {pids:?}");
        let out = root.join("cluster-sweep");
        // `timeout`: a stuck scheduler fails the test instead of hanging it.
        let output = Command::new("timeout")
            .arg("900")
            .arg(repo().join("scripts/slurm/sweep.sh"))
            .args(["--tasks", "3", "--cpus-per-task", "1", "--wait", "--out"])
            .arg(&out)
            .args(["--", "--quick"])
            .env("SLURM_CONF", cluster.conf())
            .env("GLISSADE", GLISSADE)
            .current_dir(&root)
            .output()
            .expect("sweep.sh");
        let logs: String = std::fs::read_dir(out.join("slurm"))
            .map(|d| {
                d.flatten()
                    .map(|e| {
                        let text = std::fs::read_to_string(e.path()).unwrap_or_default();
                        format!("--- {}\n{text}", e.path().display())
                    })
                    .collect()
            })
            .unwrap_or_default();
        assert!(
            output.status.success(),
            "the Slurm sweep failed: {}\n{}\njob logs:\n{logs}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );

        // Three tasks shared the twelve runs, and the merge found all of them.
        let mut shard_runs = Vec::new();
        for k in 1..=3 {
            let runs = std::fs::read_dir(out.join("shards").join(k.to_string()).join("runs"))
                .expect("shard runs")
                .count();
            shard_runs.push(runs);
        }
        assert!(shard_runs.iter().all(|&n| n > 0), "{shard_runs:?}");
        assert_eq!(shard_runs.iter().sum::<usize>(), 12, "{shard_runs:?}");
        let log = std::fs::read_to_string(out.join("merge.log")).expect("merge.log");
        assert!(log.contains("12 run records merged"), "{log}");
        assert!(!log.contains("missing"), "{log}");

        let merged = std::fs::read(out.join("runs.csv")).expect("merged runs.csv");
        let single = std::fs::read(one.join("runs.csv")).expect("one-machine runs.csv");
        assert!(
            merged == single,
            "the merged runs.csv differs from one machine's"
        );
        for file in ["conditions.csv", "crossings.csv", "summary.md"] {
            assert!(out.join(file).exists(), "{file}");
        }
        pids
    };
    // Dropping the cluster stopped exactly the daemons it started.
    for (daemon, pid) in pids {
        assert!(
            !Path::new("/proc").join(pid.to_string()).exists(),
            "{daemon} (process {pid}) still runs"
        );
    }
    let _ = std::fs::remove_dir_all(&root);
}

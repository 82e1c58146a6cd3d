//! Nothing lost when a sweep is killed: the real binary, SIGKILLed at three moments of a
//! quick sweep and resumed each time, ends with the `runs.csv` and `conditions.csv` of an
//! uninterrupted sweep; a truncated record is found at resume, re-run and reported; and a
//! second sweep cannot run in a folder a live one holds.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

fn glissade() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_glissade"));
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("glissade-crash-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn sweep(out: &Path, resume: bool) -> std::process::Output {
    let mut c = glissade();
    c.args(["sweep", "--quick", "--out"]).arg(out);
    if resume {
        c.arg("--resume");
    }
    c.output().expect("sweep runs")
}

fn table(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Long on purpose: one uninterrupted reference sweep, compared with every damaged one.
#[test]
fn killed_resumed_and_repaired_sweeps_give_the_uninterrupted_tables() {
    let reference = scratch("reference");
    assert!(sweep(&reference, false).status.success());

    for (k, after) in [1.0, 2.0, 3.0].into_iter().enumerate() {
        let out = scratch(&format!("killed-{k}"));
        let mut child = glissade()
            .args(["sweep", "--quick", "--out"])
            .arg(&out)
            .spawn()
            .expect("spawn");
        std::thread::sleep(Duration::from_secs_f64(after));
        child.kill().expect("SIGKILL");
        let _ = child.wait();
        let resumed = sweep(&out, true);
        assert!(
            resumed.status.success(),
            "resume after {after} s: {}",
            String::from_utf8_lossy(&resumed.stderr)
        );
        for name in ["runs.csv", "conditions.csv"] {
            assert_eq!(
                table(&out, name),
                table(&reference, name),
                "{name} after a kill at {after} s"
            );
        }
        assert!(
            !out.join("sweep.lock").exists(),
            "the resumed sweep released its lock"
        );
        let _ = std::fs::remove_dir_all(&out);
    }

    // A record truncated (as a crash of an older writer, or a copy, would leave it) is found
    // at resume, re-run and reported in the summary.
    let damaged = scratch("damaged");
    assert!(sweep(&damaged, false).status.success());
    let runs = damaged.join("runs");
    let victim = std::fs::read_dir(&runs)
        .expect("runs")
        .map(|e| e.expect("entry").path())
        .find(|p| p.extension().is_some_and(|e| e == "json"))
        .expect("a record");
    let text = std::fs::read(&victim).expect("record");
    std::fs::write(&victim, &text[..text.len() / 2]).expect("truncate");
    let repaired = sweep(&damaged, true);
    assert!(
        repaired.status.success(),
        "{}",
        String::from_utf8_lossy(&repaired.stderr)
    );
    assert_eq!(table(&damaged, "runs.csv"), table(&reference, "runs.csv"));
    let id = victim.file_stem().and_then(|s| s.to_str()).expect("id");
    let summary = table(&damaged, "summary.md");
    assert!(
        summary.contains("## Resumes") && summary.contains(&format!("re-running {id}")),
        "the summary does not report the repair of {id}"
    );

    // Two sweeps in one folder: the second is refused while the first runs.
    let shared = scratch("shared");
    let mut first = glissade()
        .args(["sweep", "--quick", "--out"])
        .arg(&shared)
        .spawn()
        .expect("spawn");
    // The second starts once the first holds the folder's lock (polled, not timed).
    while !shared.join("sweep.lock").exists() {
        let ended = first.try_wait().expect("first sweep").is_some();
        assert!(!ended, "the first sweep ended before it took the lock");
        std::thread::sleep(Duration::from_millis(10));
    }
    let second = sweep(&shared, true);
    assert_eq!(second.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&second.stderr).contains("in use by another sweep"),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    assert!(first.wait().expect("first").success());
    assert_eq!(table(&shared, "runs.csv"), table(&reference, "runs.csv"));
    for dir in [reference, damaged, shared] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

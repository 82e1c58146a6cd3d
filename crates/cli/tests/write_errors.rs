//! Writing where it cannot: on a full disk (a 64 KiB tmpfs) and in a read-only folder (a
//! read-only tmpfs), `run --signals`, `run --log` and `sweep` stop with an error that names
//! the path, exit code 2, and leave no partial file. The test mounts its own filesystems
//! (it runs as root, as CI does) and unmounts them whatever happens.

mod common;

use common::glissade;

use std::path::{Path, PathBuf};
use std::process::Command;

/// A tmpfs mounted for the test, unmounted when dropped.
struct Mount(PathBuf);

impl Mount {
    fn tmpfs(name: &str, options: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("glissade-mnt-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("mount point");
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(&dir)
            .status()
            .expect("mount runs");
        assert!(
            status.success(),
            "mounting a tmpfs at {} failed: this test needs root (CI runs as root)",
            dir.display()
        );
        Self(dir)
    }
}

impl Drop for Mount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

/// Every file below `dir` whose name marks it as temporary.
fn partial_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().contains(".tmp") {
                found.push(p);
            }
        }
    }
    found
}

#[test]
fn a_full_disk_is_a_clear_error_and_leaves_nothing_half_written() {
    let full = Mount::tmpfs("full", "size=64k");
    let dir = full.0.display().to_string();
    for (args, path) in [
        (
            vec![
                "run",
                "--mode",
                "slide",
                "--slope",
                "20",
                "--signals",
                &format!("{dir}/run.csv"),
            ],
            format!("{dir}/run.csv"),
        ),
        (
            vec![
                "run",
                "--mode",
                "slide",
                "--slope",
                "20",
                "--log",
                &format!("{dir}/run.mcap"),
            ],
            format!("{dir}/run.mcap"),
        ),
        (
            vec!["sweep", "--quick", "--out", &format!("{dir}/sweep")],
            format!("{dir}/sweep"),
        ),
    ] {
        let (code, stderr) = glissade(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(
            stderr.contains(&path) && stderr.contains("No space left"),
            "{args:?}: `{stderr}` names neither {path} nor the full disk"
        );
        assert!(
            partial_files(&full.0).is_empty(),
            "{args:?} left {:?}",
            partial_files(&full.0)
        );
        assert!(!full.0.join("run.csv").exists() && !full.0.join("run.mcap").exists());
    }
}

#[test]
fn a_read_only_folder_is_a_clear_error() {
    let ro = Mount::tmpfs("ro", "ro,size=64k");
    let dir = ro.0.display().to_string();
    for args in [
        vec![
            "run",
            "--mode",
            "slide",
            "--slope",
            "20",
            "--signals",
            &format!("{dir}/run.csv"),
        ],
        vec!["sweep", "--quick", "--out", &format!("{dir}/sweep")],
    ] {
        let (code, stderr) = glissade(&args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(
            stderr.contains(&dir) && stderr.contains("Read-only file system"),
            "{args:?}: `{stderr}` does not name the folder and the cause"
        );
    }
    assert_eq!(std::fs::read_dir(&ro.0).expect("dir").count(), 0);
}

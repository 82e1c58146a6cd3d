//! One sweep per folder: a lock file `DIR/sweep.lock` holding the owner's process id, made
//! with an exclusive create so that two sweeps started together cannot both take it. A lock
//! whose process no longer runs (a sweep killed with SIGKILL leaves one) is stale: it is
//! taken over, and the takeover is reported.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::StudyError;

/// The lock of a sweep folder, released when dropped.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    /// The owner of a stale lock that was taken over, in words (`process 1234`, or `an
    /// unreadable lock`), if one was.
    pub took_over_from: Option<String>,
}

/// Whether process `pid` is running (Linux: it has a `/proc` entry).
fn running(pid: u32) -> bool {
    Path::new("/proc").join(pid.to_string()).exists()
}

impl FolderLock {
    /// Takes the lock of `dir` for this process.
    pub fn acquire(dir: &Path) -> Result<Self, StudyError> {
        let path = dir.join("sweep.lock");
        let mut took_over_from = None;
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut file) => {
                    writeln!(file, "{}", std::process::id()).map_err(StudyError::io(&path))?;
                    return Ok(Self {
                        path,
                        took_over_from,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let owner: Option<u32> = text.trim().parse().ok();
                    match owner {
                        Some(pid) if running(pid) && pid != std::process::id() => {
                            return Err(StudyError::SweepFolder(format!(
                                "{} is in use by another sweep (process {pid}, lock {}); wait for it or choose another --out",
                                dir.display(),
                                path.display()
                            )));
                        }
                        // Stale (its process is gone) or unreadable: take it over.
                        _ => {
                            took_over_from = Some(owner.map_or_else(
                                || "an unreadable lock".to_string(),
                                |pid| format!("process {pid}"),
                            ));
                            std::fs::remove_file(&path).map_err(StudyError::io(&path))?;
                        }
                    }
                }
                Err(e) => return Err(StudyError::Io { path, source: e }),
            }
        }
        Err(StudyError::SweepFolder(format!(
            "{}: the lock file keeps reappearing; another sweep is starting in this folder",
            path.display()
        )))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_live_lock_is_refused_and_a_stale_one_taken_over() {
        let dir = std::env::temp_dir().join(format!("glissade-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        // A lock held by a live process (pid 1 always runs) is refused.
        std::fs::write(dir.join("sweep.lock"), "1\n").expect("lock");
        let err = FolderLock::acquire(&dir).expect_err("in use");
        assert!(err.to_string().contains("in use by another sweep"), "{err}");
        // A lock of a process that is gone is stale.
        std::fs::write(dir.join("sweep.lock"), "4000000000\n").expect("lock");
        let lock = FolderLock::acquire(&dir).expect("stale lock taken over");
        assert_eq!(lock.took_over_from.as_deref(), Some("process 4000000000"));
        drop(lock);
        assert!(!dir.join("sweep.lock").exists(), "released on drop");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

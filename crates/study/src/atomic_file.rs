//! Files written whole or not at all: a temporary file beside the target, then a rename, so
//! that a reader (or a resumed sweep) never sees half a file.

use crate::error::StudyError;

/// Writes `bytes` to a temporary file beside `path`, then renames it into place, so that a
/// reader never sees half a file.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<(), StudyError> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    let written = std::fs::write(&tmp, bytes)
        .map_err(StudyError::io(path))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(StudyError::io(path)));
    if written.is_err() {
        // Nothing half-written stays behind (a full disk, a vanished folder).
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

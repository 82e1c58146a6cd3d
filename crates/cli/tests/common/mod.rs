//! Shared helper of the binary's tests: run `glissade` with arguments.

use std::process::Command;

/// Runs the binary with `args`; returns its exit code and standard error.
pub fn glissade(args: &[&str]) -> (i32, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_glissade"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

//! Progress bars (indicatif) for the long commands: the sweep's runs and a granular replay's
//! bed preparation and replay.

use std::cell::RefCell;

use glissade_study::sweep::SweepProgress;
use indicatif::{ProgressBar, ProgressStyle};

/// The sweep's bar: runs done, failures, and the stage before the runs.
pub struct SweepBar(ProgressBar);

impl SweepBar {
    /// A bar on standard error.
    pub fn new() -> Self {
        let bar = ProgressBar::new(0);
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta_precise}, {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        Self(bar)
    }
}

impl Default for SweepBar {
    fn default() -> Self {
        Self::new()
    }
}

impl SweepProgress for SweepBar {
    fn start(&self, pending: usize) {
        self.0.set_length(pending as u64);
        self.0.set_message("0 failed");
    }

    fn stage(&self, what: &str) {
        self.0.set_message(what.to_string());
    }

    fn run_done(&self, failed: usize) {
        self.0.set_message(format!("{failed} failed"));
        self.0.inc(1);
    }

    fn finish(&self) {
        self.0.finish();
    }
}

/// A replay's bar: one pass per stage ("bed", then "replay").
pub struct ReplayBar {
    bar: ProgressBar,
    stage: RefCell<String>,
}

impl ReplayBar {
    /// A bar on standard error.
    pub fn new() -> anyhow::Result<Self> {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template(
                "{msg:>7} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
            )
            .map_err(|e| anyhow::anyhow!("progress bar template: {e}"))?,
        );
        Ok(Self {
            bar,
            stage: RefCell::new(String::new()),
        })
    }

    /// `fraction` of `stage` is done.
    pub fn show(&self, stage: &str, fraction: f64) {
        let mut current = self.stage.borrow_mut();
        if current.as_str() != stage {
            *current = stage.to_string();
            self.bar.reset();
            self.bar.set_message(stage.to_string());
        }
        self.bar.set_position((fraction * 1000.0) as u64);
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

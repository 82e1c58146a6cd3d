//! The locomotion mode of a run, one closed set used by every table, figure and record.

use serde::{Deserialize, Serialize};

/// Locomotion mode of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Lying on the belly shell, front legs pushing.
    Slide,
    /// Trotting under the convex MPC.
    Walk,
    /// A rigid-ramp sliding run's joint trajectory replayed on a granular bed
    /// (`glissade replay --granular`; not a mode a controller runs).
    SlideGranular,
}

impl Mode {
    /// Every mode, in table order.
    pub const ALL: [Mode; 3] = [Mode::Slide, Mode::Walk, Mode::SlideGranular];

    /// The mode's name in tables and logs.
    pub fn label(self) -> &'static str {
        match self {
            Mode::Slide => "slide",
            Mode::Walk => "walk",
            Mode::SlideGranular => "slide-granular",
        }
    }

    /// The mode named `label` (the inverse of [`Mode::label`]).
    pub fn from_label(label: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.label() == label)
    }
}

impl std::fmt::Display for Mode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip_and_match_serde() {
        for mode in Mode::ALL {
            assert_eq!(Mode::from_label(mode.label()), Some(mode));
            let json = serde_json_like(mode);
            assert_eq!(json, mode.label());
        }
        assert_eq!(Mode::from_label("crawl"), None);
    }

    /// The serde name of `mode`, read through the TOML serializer (a dev-dependency).
    fn serde_json_like(mode: Mode) -> String {
        #[derive(Serialize)]
        struct Wrap {
            mode: Mode,
        }
        let text = toml::to_string(&Wrap { mode }).expect("toml");
        text.trim()
            .trim_start_matches("mode = ")
            .trim_matches('"')
            .to_string()
    }
}

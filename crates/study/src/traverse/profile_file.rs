//! Reading a traverse profile from TOML into a validated [`Course`]: unknown keys refused,
//! every error naming the segment (counted from 1) and what is allowed.

use std::path::Path;

use glissade_model::{Course, Profile};

use crate::error::StudyError;

/// The default course, `configs/crater_wall.toml`, embedded in the binary.
pub const DEFAULT_PROFILE: &str = include_str!("../../../../configs/crater_wall.toml");

/// The course of the TOML text `text`; `source_name` names it in errors.
pub fn parse_profile(text: &str, source_name: &str) -> Result<Course, StudyError> {
    let error = |message: String| StudyError::Profile {
        source_name: source_name.to_string(),
        message,
    };
    let profile: Profile = toml::from_str(text).map_err(|e| error(e.to_string()))?;
    Course::new(profile).map_err(|e| error(e.to_string()))
}

/// The embedded default course.
pub fn default_course() -> Result<Course, StudyError> {
    parse_profile(DEFAULT_PROFILE, "embedded crater wall")
}

/// The course of the profile file at `path`, or the default when `None`.
pub fn load_course(path: Option<&Path>) -> Result<Course, StudyError> {
    let Some(path) = path else {
        return default_course();
    };
    let text = std::fs::read_to_string(path).map_err(StudyError::io(path))?;
    parse_profile(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_profile_is_the_crater_wall() {
        let course = default_course().expect("valid");
        assert_eq!(course.profile(), &Profile::crater_wall());
    }

    #[test]
    fn bad_profiles_are_refused_with_the_segment_named() {
        let steep = DEFAULT_PROFILE.replacen("slope_deg = 35.0", "slope_deg = 55.0", 1);
        let err = parse_profile(&steep, "steep.toml").unwrap_err().to_string();
        assert!(
            err.contains("steep.toml") && err.contains("segment 4") && err.contains("0 to 45"),
            "{err}"
        );
        let unknown = format!("{DEFAULT_PROFILE}\nfriction = 0.5\n");
        let err = parse_profile(&unknown, "u.toml").unwrap_err().to_string();
        assert!(err.contains("friction"), "{err}");
        let negative = DEFAULT_PROFILE.replacen("length_m = 3.0", "length_m = -1.0", 1);
        let err = parse_profile(&negative, "n.toml").unwrap_err().to_string();
        assert!(err.contains("segment 2: length_m = -1"), "{err}");
    }
}

//! The locomotion map: the CoT of each mode against slope and speed (walking) or slope and
//! torso friction (sliding), read from a sweep's `conditions.csv` and interpolated
//! bilinearly on its grid (clamped at its edges: the map never extrapolates).
//!
//! Rows used: `walk` with the `reference` walker and `identified` actuators (the defaults),
//! `slide` with `identified` actuators, both on the rigid ramp; rows without a successful run are left out, and
//! every cell of the grid must be present. The map shipped with the binary is
//! `assets/locomotion_map.csv`, the `conditions.csv` of the default sweep.

use std::path::Path;

use glissade_cot::signals::{float_column, read_frame, read_frame_bytes};
use polars::prelude::DataFrame;

use crate::error::StudyError;

const EMBEDDED_MAP: &[u8] = include_bytes!("../../../../assets/locomotion_map.csv");

/// A CoT table on a rectangular grid.
#[derive(Clone, Debug, PartialEq)]
struct Grid {
    rows: Vec<f64>,
    columns: Vec<f64>,
    /// `values[i * columns.len() + j]` at (`rows[i]`, `columns[j]`).
    values: Vec<f64>,
}

impl Grid {
    fn from_points(
        points: &[(f64, f64, f64)],
        what: &str,
        source: &str,
    ) -> Result<Self, StudyError> {
        let axis = |pick: fn(&(f64, f64, f64)) -> f64| {
            let mut v: Vec<f64> = points.iter().map(pick).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let rows = axis(|p| p.0);
        let columns = axis(|p| p.1);
        if rows.is_empty() {
            return Err(map_error(
                source,
                format!("it has no {what} condition with a successful run"),
            ));
        }
        let mut values = vec![f64::NAN; rows.len() * columns.len()];
        for &(r, c, v) in points {
            let i = rows.partition_point(|&x| x < r);
            let j = columns.partition_point(|&x| x < c);
            values[i * columns.len() + j] = v;
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(map_error(
                source,
                format!(
                    "its {what} grid lacks the cell ({}, {}): every combination of its values is needed",
                    rows[k / columns.len()],
                    columns[k % columns.len()]
                ),
            ));
        }
        Ok(Self {
            rows,
            columns,
            values,
        })
    }

    fn at(&self, r: f64, c: f64) -> f64 {
        let (i, u) = bracket(&self.rows, r);
        let (j, v) = bracket(&self.columns, c);
        let n = self.columns.len();
        let value = |i: usize, j: usize| self.values[i * n + j];
        let i1 = (i + 1).min(self.rows.len() - 1);
        let j1 = (j + 1).min(n - 1);
        (1.0 - u) * ((1.0 - v) * value(i, j) + v * value(i, j1))
            + u * ((1.0 - v) * value(i1, j) + v * value(i1, j1))
    }
}

/// The lower grid index of `x` and the fraction towards the next, clamped to the grid.
fn bracket(axis: &[f64], x: f64) -> (usize, f64) {
    if axis.len() < 2 || x <= axis[0] {
        return (0, 0.0);
    }
    let last = axis.len() - 1;
    if x >= axis[last] {
        return (last, 0.0);
    }
    let k = axis.partition_point(|&a| a <= x) - 1;
    (k, (x - axis[k]) / (axis[k + 1] - axis[k]))
}

fn map_error(source: &str, message: String) -> StudyError {
    StudyError::Corrupt {
        path: source.into(),
        what: "locomotion map (a sweep's conditions.csv)",
        message,
    }
}

/// The CoT of walking and sliding, as a sweep measured them.
#[derive(Clone, Debug, PartialEq)]
pub struct LocomotionMap {
    /// Walking: slope (deg) x speed (m/s).
    walk: Grid,
    /// Sliding: slope (deg) x mu_s.
    slide: Grid,
    source: String,
}

impl LocomotionMap {
    /// The map shipped with the binary (the default sweep's conditions).
    pub fn embedded() -> Result<Self, StudyError> {
        let frame = read_frame_bytes(EMBEDDED_MAP.to_vec(), false, "embedded locomotion map")?;
        Self::from_frame(&frame, "embedded locomotion map")
    }

    /// The map of the sweep folder `dir` (its `conditions.csv`).
    pub fn from_dir(dir: &Path) -> Result<Self, StudyError> {
        let path = dir.join("conditions.csv");
        if !path.is_file() {
            return Err(StudyError::Invalid {
                field: "--map",
                value: dir.display().to_string(),
                allowed: "a sweep folder holding conditions.csv".into(),
            });
        }
        let frame = read_frame(&path)?;
        Self::from_frame(&frame, &path.display().to_string())
    }

    fn from_frame(frame: &DataFrame, source: &str) -> Result<Self, StudyError> {
        let text = |name: &str| -> Result<Vec<String>, StudyError> {
            let column = frame
                .column(name)
                .map_err(|_| map_error(source, format!("it has no column `{name}`")))?;
            let series = column.as_materialized_series();
            Ok(match series.str() {
                Ok(strings) => strings
                    .into_iter()
                    .map(|s| s.unwrap_or("").to_string())
                    .collect(),
                // A column of nulls only (no walker on any row) is read as another type.
                Err(_) => vec![String::new(); series.len()],
            })
        };
        let mode = text("mode")?;
        let walker = text("walker")?;
        let actuators = text("actuators")?;
        // Tables written before regolith existed have no terrain column: all rigid.
        let terrain = if frame.column("terrain").is_ok() {
            text("terrain")?
        } else {
            vec!["rigid".to_string(); mode.len()]
        };
        let slope = float_column(frame, "slope_deg")?;
        let speed = float_column(frame, "speed_mps")?;
        let mu = float_column(frame, "mu_s")?;
        let n_ok = float_column(frame, "n_ok")?;
        let cot = float_column(frame, "cot_mean")?;
        let mut walk = Vec::new();
        let mut slide = Vec::new();
        for k in 0..mode.len() {
            if n_ok[k] < 1.0
                || !cot[k].is_finite()
                || actuators[k] != "identified"
                || terrain[k] != "rigid"
            {
                continue;
            }
            match (mode[k].as_str(), walker[k].as_str()) {
                ("walk", "reference") => walk.push((slope[k], speed[k], cot[k])),
                ("slide", _) => slide.push((slope[k], mu[k], cot[k])),
                _ => {}
            }
        }
        Ok(Self {
            walk: Grid::from_points(&walk, "walking", source)?,
            slide: Grid::from_points(&slide, "sliding", source)?,
            source: source.to_string(),
        })
    }

    /// Where the map came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// CoT of walking at `slope_deg` and `speed_mps`.
    pub fn walk_cot(&self, slope_deg: f64, speed_mps: f64) -> f64 {
        self.walk.at(slope_deg, speed_mps)
    }

    /// CoT of sliding at `slope_deg` with torso friction `mu_s`.
    pub fn slide_cot(&self, slope_deg: f64, mu_s: f64) -> f64 {
        self.slide.at(slope_deg, mu_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_map_reproduces_its_grid_and_interpolates_between() {
        let map = LocomotionMap::embedded().expect("the shipped map is complete");
        let frame = read_frame_bytes(EMBEDDED_MAP.to_vec(), false, "embedded").expect("readable");
        let slope = float_column(&frame, "slope_deg").expect("slopes");
        let mu = float_column(&frame, "mu_s").expect("mu");
        let cot = float_column(&frame, "cot_mean").expect("cot");
        let mode = frame.column("mode").expect("mode");
        let mode = mode.as_materialized_series().str().expect("text");
        for (k, m) in mode.into_iter().enumerate() {
            if m == Some("slide") {
                assert!((map.slide_cot(slope[k], mu[k]) - cot[k]).abs() < 1e-12);
            }
        }
        // Linear between grid points, clamped outside.
        let (a, b) = (map.slide_cot(20.0, 0.6), map.slide_cot(25.0, 0.6));
        assert!((map.slide_cot(22.5, 0.6) - 0.5 * (a + b)).abs() < 1e-12);
        assert_eq!(map.slide_cot(50.0, 0.6), map.slide_cot(35.0, 0.6));
        assert_eq!(map.walk_cot(10.0, 0.05), map.walk_cot(10.0, 0.1));
        // The study's finding at 0.6: walking is cheaper on the level, sliding on steep slopes.
        assert!(map.walk_cot(0.0, 0.2) < map.slide_cot(0.0, 0.6));
        assert!(map.walk_cot(35.0, 0.2) > map.slide_cot(35.0, 0.6));
    }

    #[test]
    fn a_map_with_a_hole_names_the_missing_cell() {
        let err = Grid::from_points(
            &[(0.0, 0.4, 1.0), (5.0, 0.4, 1.0), (0.0, 0.6, 1.0)],
            "sliding",
            "x.csv",
        )
        .unwrap_err();
        assert!(err.to_string().contains("(5, 0.6)"), "{err}");
    }
}

//! The signal table of one run, one row per logged step: the format `glissade run --signals`
//! writes and the CoT stage reads.
//!
//! Columns (units in the names): `time_s`; per joint (`LF_HAA` ... `RH_KFE`) `q_<j>_rad`,
//! `qdot_<j>_radps`, `tau_<j>_Nm` (the torque the motor delivered, after the effort clamp;
//! empty (null) in a granular replay's table, whose joints are prescribed and have no motor); per foot (`LF` ... `RH`) the ground force
//! on the foot `force_<leg>_{x,y,z}_N` and the foot velocity relative to the trunk
//! `footvel_<leg>_{x,y,z}_mps`, both in the trunk frame; gravity in the trunk frame
//! `gravity_base_{x,y,z}_mps2`; the trunk displacement from the start in the ramp frame
//! `base_along_m` (downhill), `base_across_m`, `base_normal_m`; and the constants `mass_kg`
//! and `gravity_mps2`.

use std::path::Path;

use glissade_model::leg::joint_names;
use glissade_model::{Leg, NUM_JOINTS};
use nalgebra::Vector3;
use polars::prelude::*;

use crate::parquet_layout::check_parquet_layout;
use crate::table_error::TableError;

/// One row of the signal table.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SignalRow {
    /// Time, s.
    pub time: f64,
    /// Joint angles, rad.
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities, rad/s.
    pub qdot: [f64; NUM_JOINTS],
    /// Torques the motors delivered, N m; `None` where the joints had no motor (a granular
    /// replay prescribes them: its torques exist only as the Cartesian reconstruction).
    pub tau: Option<[f64; NUM_JOINTS]>,
    /// Torque of each joint's Coulomb friction on it, N m (`None` where not measured).
    pub tau_friction: Option<[f64; NUM_JOINTS]>,
    /// Torque of each joint's viscous damping on it, N m (`None` where not measured).
    pub tau_damping: Option<[f64; NUM_JOINTS]>,
    /// Ground force on each foot, trunk frame, N.
    pub foot_force: [Vector3<f64>; 4],
    /// Foot velocity relative to the trunk, trunk frame, m/s.
    pub foot_velocity: [Vector3<f64>; 4],
    /// Gravity in the trunk frame, m/s^2.
    pub gravity_base: Vector3<f64>,
    /// Trunk displacement from the start: along (downhill), across, normal to the ramp, m.
    pub base_displacement: Vector3<f64>,
}

/// A whole signal table with its constants.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Signals {
    /// The rows, in time order.
    pub rows: Vec<SignalRow>,
    /// Robot mass, kg.
    pub mass: f64,
    /// Gravity magnitude, m/s^2.
    pub gravity: f64,
}

const AXES: [&str; 3] = ["x", "y", "z"];

fn vector_columns(prefix: &str, leg: Leg, unit: &str) -> [String; 3] {
    AXES.map(|a| format!("{prefix}_{}_{a}_{unit}", leg.name()))
}

/// Names of every column, in the order they are written.
pub fn column_names() -> Vec<String> {
    let joints = joint_names();
    let mut names = vec!["time_s".to_string()];
    names.extend(joints.iter().map(|j| format!("q_{j}_rad")));
    names.extend(joints.iter().map(|j| format!("qdot_{j}_radps")));
    names.extend(joints.iter().map(|j| format!("tau_{j}_Nm")));
    for leg in Leg::ALL {
        names.extend(vector_columns("force", leg, "N"));
    }
    for leg in Leg::ALL {
        names.extend(vector_columns("footvel", leg, "mps"));
    }
    names.extend(AXES.map(|a| format!("gravity_base_{a}_mps2")));
    names.extend(
        [
            "base_along_m",
            "base_across_m",
            "base_normal_m",
            "mass_kg",
            "gravity_mps2",
        ]
        .map(String::from),
    );
    names
}

/// Names of the joint-loss columns, written after [`column_names`]: the friction torque
/// `taufric_<j>_Nm` and the damping torque `taudamp_<j>_Nm` of every joint. They are
/// optional on reading (a table without them, or with them empty, has no loss breakdown).
pub fn loss_column_names() -> Vec<String> {
    let joints = joint_names();
    let mut names: Vec<String> = joints.iter().map(|j| format!("taufric_{j}_Nm")).collect();
    names.extend(joints.iter().map(|j| format!("taudamp_{j}_Nm")));
    names
}

fn loss_values(row: &SignalRow) -> Vec<Option<f64>> {
    let group = |g: Option<[f64; NUM_JOINTS]>| -> Vec<Option<f64>> {
        match g {
            Some(values) => values.into_iter().map(Some).collect(),
            None => vec![None; NUM_JOINTS],
        }
    };
    let mut v = group(row.tau_friction);
    v.extend(group(row.tau_damping));
    v
}

/// Index of the first torque column in [`column_names`].
const TAU_COLUMN: usize = 1 + 2 * NUM_JOINTS;

fn row_values(row: &SignalRow, mass: f64, gravity: f64) -> Vec<Option<f64>> {
    let mut v = vec![row.time];
    v.extend(row.q);
    v.extend(row.qdot);
    v.extend(row.tau.unwrap_or([0.0; NUM_JOINTS]));
    for f in &row.foot_force {
        v.extend(f.iter());
    }
    for f in &row.foot_velocity {
        v.extend(f.iter());
    }
    v.extend(row.gravity_base.iter());
    v.extend(row.base_displacement.iter());
    v.extend([mass, gravity]);
    let torque = TAU_COLUMN..TAU_COLUMN + NUM_JOINTS;
    v.into_iter()
        .enumerate()
        .map(|(c, x)| (row.tau.is_some() || !torque.contains(&c)).then_some(x))
        .collect()
}

impl Signals {
    /// The table as a polars DataFrame.
    pub fn to_frame(&self) -> Result<DataFrame, TableError> {
        let mut names = column_names();
        names.extend(loss_column_names());
        let values: Vec<Vec<Option<f64>>> = self
            .rows
            .iter()
            .map(|r| {
                let mut v = row_values(r, self.mass, self.gravity);
                v.extend(loss_values(r));
                v
            })
            .collect();
        let columns: Vec<Column> = names
            .iter()
            .enumerate()
            .map(|(c, name)| {
                Column::new(
                    name.as_str().into(),
                    values
                        .iter()
                        .map(|row| row[c])
                        .collect::<Vec<Option<f64>>>(),
                )
            })
            .collect();
        DataFrame::new(columns).map_err(|e| TableError::Io {
            path: "<frame>".into(),
            message: e.to_string(),
        })
    }

    /// Reads and validates a DataFrame: every column present, Float64, finite, time strictly
    /// increasing. The torque columns are either all null (a table without motor torques)
    /// or all finite.
    pub fn from_frame(frame: &DataFrame) -> Result<Self, TableError> {
        if frame.height() == 0 {
            return Err(TableError::Empty { rows: 0 });
        }
        let names = column_names();
        let torque_names = &names[TAU_COLUMN..TAU_COLUMN + NUM_JOINTS];
        let has_torque = !torque_names.iter().all(|name| column_is_null(frame, name));
        let mut columns: Vec<Vec<f64>> = Vec::with_capacity(names.len());
        for (c, name) in names.iter().enumerate() {
            let is_torque = (TAU_COLUMN..TAU_COLUMN + NUM_JOINTS).contains(&c);
            if is_torque && !has_torque {
                columns.push(vec![0.0; frame.height()]);
            } else {
                columns.push(float_column(frame, name)?);
            }
        }
        let losses = read_losses(frame)?;
        let time = &columns[0];
        for row in 1..time.len() {
            if time[row] <= time[row - 1] {
                return Err(TableError::NonMonotonicTime { row });
            }
        }
        let rows = (0..frame.height())
            .map(|r| {
                let get = |c: usize| columns[c][r];
                let j =
                    |base: usize| -> [f64; NUM_JOINTS] { std::array::from_fn(|i| get(base + i)) };
                let v = |base: usize| Vector3::new(get(base), get(base + 1), get(base + 2));
                let force0 = 1 + 3 * NUM_JOINTS;
                let vel0 = force0 + 12;
                let grav0 = vel0 + 12;
                SignalRow {
                    time: get(0),
                    q: j(1),
                    qdot: j(1 + NUM_JOINTS),
                    tau: has_torque.then(|| j(TAU_COLUMN)),
                    tau_friction: losses
                        .as_ref()
                        .map(|(f, _)| std::array::from_fn(|i| f[i][r])),
                    tau_damping: losses
                        .as_ref()
                        .map(|(_, d)| std::array::from_fn(|i| d[i][r])),
                    foot_force: std::array::from_fn(|i| v(force0 + 3 * i)),
                    foot_velocity: std::array::from_fn(|i| v(vel0 + 3 * i)),
                    gravity_base: v(grav0),
                    base_displacement: v(grav0 + 3),
                }
            })
            .collect();
        let n = names.len();
        Ok(Self {
            rows,
            mass: columns[n - 2][0],
            gravity: columns[n - 1][0],
        })
    }

    /// Writes the table as CSV or Parquet (by extension), atomically (temporary file, rename).
    pub fn write(&self, path: &Path) -> Result<(), TableError> {
        let mut frame = self.to_frame()?;
        write_frame(&mut frame, path)
    }

    /// Reads a CSV or Parquet signal table (by extension).
    pub fn read(path: &Path) -> Result<Self, TableError> {
        Self::from_frame(&read_frame(path)?)
    }
}

/// The friction and damping torque columns, when the table has them (absent or all
/// null: none).
type LossColumns = (Vec<Vec<f64>>, Vec<Vec<f64>>);

fn read_losses(frame: &DataFrame) -> Result<Option<LossColumns>, TableError> {
    let names = loss_column_names();
    let absent = names
        .iter()
        .all(|n| frame.column(n).is_err() || column_is_null(frame, n));
    if absent {
        return Ok(None);
    }
    let mut columns = Vec::with_capacity(names.len());
    for name in &names {
        columns.push(float_column(frame, name)?);
    }
    let damping = columns.split_off(NUM_JOINTS);
    Ok(Some((columns, damping)))
}

/// Whether `name` is present and holds only nulls (CSV reads such a column as text or
/// null-typed; Parquet keeps it Float64 with every value missing).
fn column_is_null(frame: &DataFrame, name: &str) -> bool {
    frame
        .column(name)
        .is_ok_and(|c| !c.is_empty() && c.null_count() == c.len())
}

/// A column as f64 values; integer columns (a CSV with whole numbers) are widened.
pub fn float_column(frame: &DataFrame, name: &str) -> Result<Vec<f64>, TableError> {
    let column = frame.column(name).map_err(|_| TableError::MissingColumn {
        column: name.to_string(),
    })?;
    let series = column.as_materialized_series();
    let dtype = series.dtype().clone();
    if !dtype.is_primitive_numeric() {
        return Err(TableError::WrongType {
            column: name.to_string(),
            found: dtype.to_string(),
            expected: "a number",
        });
    }
    let cast = series
        .cast(&DataType::Float64)
        .map_err(|e| TableError::WrongType {
            column: name.to_string(),
            found: e.to_string(),
            expected: "f64",
        })?;
    let values = cast.f64().map_err(|_| TableError::WrongType {
        column: name.to_string(),
        found: dtype.to_string(),
        expected: "f64",
    })?;
    values
        .into_iter()
        .enumerate()
        .map(|(row, v)| match v {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(TableError::NotFinite {
                column: name.to_string(),
                row,
            }),
        })
        .collect()
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> TableError {
    TableError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn is_parquet(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

/// Writes a frame as CSV or Parquet (by extension) through a temporary file and a rename, so
/// that a reader never sees half a file.
pub fn write_frame(frame: &mut DataFrame, path: &Path) -> Result<(), TableError> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("out")
    ));
    let written = (|| {
        let file = std::fs::File::create(&tmp).map_err(|e| io_error(path, e))?;
        if is_parquet(path) {
            ParquetWriter::new(file)
                .finish(frame)
                .map_err(|e| io_error(path, e))?;
        } else {
            let mut file = file;
            CsvWriter::new(&mut file)
                .include_header(true)
                .finish(frame)
                .map_err(|e| io_error(path, e))?;
            file.sync_all().map_err(|e| io_error(path, e))?;
        }
        std::fs::rename(&tmp, path).map_err(|e| io_error(path, e))
    })();
    if written.is_err() {
        // Nothing half-written stays behind (a full disk, a vanished folder).
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Reads a Parquet table. Its layout is checked first ([`check_parquet_layout`]): polars 0.52
/// aborts the process on some impossible counts. polars also panics on other corrupt files
/// (an out-of-range slice while it maps a column chunk, found by `tests/fuzz_readers.rs`): the
/// panic is caught here and reported as the corrupt file it is.
fn read_parquet_guarded(bytes: Vec<u8>, path: &Path) -> Result<DataFrame, TableError> {
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        check_parquet_layout(bytes.clone())
            .map_err(|reason| format!("corrupt Parquet file: {reason}"))?;
        ParquetReader::new(std::io::Cursor::new(bytes))
            .finish()
            .map_err(|e| e.to_string())
    }));
    match read {
        Ok(frame) => frame.map_err(|e| io_error(path, e)),
        Err(_) => Err(io_error(
            path,
            "corrupt Parquet file (the reader failed on it)",
        )),
    }
}

/// Reads the bytes of a CSV or Parquet table (`parquet`) into a frame; `name` is the source
/// named in errors.
pub fn read_frame_bytes(
    bytes: Vec<u8>,
    parquet: bool,
    name: &str,
) -> Result<DataFrame, TableError> {
    if parquet {
        return read_parquet_guarded(bytes, Path::new(name));
    }
    CsvReadOptions::default()
        .with_has_header(true)
        .into_reader_with_file_handle(std::io::Cursor::new(bytes))
        .finish()
        .map_err(|e| io_error(Path::new(name), e))
}

/// Reads a CSV or Parquet file (by extension) into a frame.
pub fn read_frame(path: &Path) -> Result<DataFrame, TableError> {
    if is_parquet(path) {
        let bytes = std::fs::read(path).map_err(|e| io_error(path, e))?;
        read_parquet_guarded(bytes, path)
    } else {
        CsvReadOptions::default()
            .with_has_header(true)
            .try_into_reader_with_file_path(Some(path.to_path_buf()))
            .and_then(|r| r.finish())
            .map_err(|e| io_error(path, e))
    }
}

//! Why a signal or run table was rejected: every variant names the column and, where it
//! applies, the row.

/// A table that the CoT stage cannot use.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// A required column is absent.
    #[error("column `{column}` is missing")]
    MissingColumn {
        /// The column.
        column: String,
    },
    /// A column has the wrong type.
    #[error("column `{column}` has type {found}, expected {expected}")]
    WrongType {
        /// The column.
        column: String,
        /// Its type.
        found: String,
        /// The type needed.
        expected: &'static str,
    },
    /// The table has no rows (or fewer than two inside the window).
    #[error("the table has {rows} rows in the window; at least 2 are needed")]
    Empty {
        /// Rows found.
        rows: usize,
    },
    /// A null, NaN or infinite value.
    #[error("column `{column}` holds a missing or non-finite value at row {row}")]
    NotFinite {
        /// The column.
        column: String,
        /// The row (0-based data row).
        row: usize,
    },
    /// The time column does not increase.
    #[error("column `time_s` is not strictly increasing at row {row}")]
    NonMonotonicTime {
        /// First offending row.
        row: usize,
    },
    /// The requested window lies outside the table.
    #[error("window {start}:{end} s is invalid for a table spanning {first}:{last} s")]
    BadWindow {
        /// Window start.
        start: f64,
        /// Window end.
        end: f64,
        /// First time stamp.
        first: f64,
        /// Last time stamp.
        last: f64,
    },
    /// The joint path needs the motor torques, and the table has none (the `tau_*` columns
    /// of a granular replay's table are empty: its joints are prescribed).
    #[error(
        "the table has no motor torques (its `tau_*` columns are empty, as in a granular replay's table); use the Cartesian path (`--cartesian`)"
    )]
    NoMotorTorque,
    /// Reading or writing failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

//! Why a figure was not written: the figure's file or the input problem, named.

use std::path::PathBuf;

/// Why a figure was not written; every variant names the figure or file concerned.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The data cannot be drawn (nothing was written).
    #[error("cannot draw {}: {problem}", stem.display())]
    Input {
        /// The figure's path stem (the `.png` / `.svg` paths without extension).
        stem: PathBuf,
        /// What is wrong with the data.
        problem: InputError,
    },
    /// A figure file (or its folder) could not be written.
    #[error("cannot write {}: {source}", file.display())]
    Io {
        /// The figure file.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// Drawing or encoding a file failed (including writing it).
    #[error("cannot render {}: {message}", file.display())]
    Render {
        /// The figure file.
        file: PathBuf,
        /// plotters' (or the font registry's) description of the failure.
        message: String,
    },
}

/// What is wrong with figure input; `item` describes the trial, e.g. "PID at 0.051 m/s, trial 2".
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// No data at all.
    #[error("no {what} given")]
    Empty {
        /// The kind of data expected.
        what: &'static str,
    },
    /// A trial has an empty vector.
    #[error("{item}: {field} is empty")]
    EmptyField {
        /// The trial.
        item: String,
        /// The empty field.
        field: &'static str,
    },
    /// A trial's vectors have different lengths.
    #[error("{item}: {field} has {len} samples but time_s has {expected}")]
    LengthMismatch {
        /// The trial.
        item: String,
        /// The field whose length differs from `time_s`.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The length of `time_s`.
        expected: usize,
    },
    /// A grid whose rows or columns do not match its axes.
    #[error("{item}: {field} has {len} entries, its axis {expected}")]
    ShapeMismatch {
        /// The figure's data.
        item: String,
        /// The rows, or a row.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The axis's length.
        expected: usize,
    },
    /// NaN or infinity.
    #[error("{item}: {field} is not finite ({value})")]
    NotFinite {
        /// The trial.
        item: String,
        /// The field, with the index for vectors, e.g. `envelope_rad[17]`.
        field: String,
        /// The value found.
        value: f64,
    },
    /// Time does not increase.
    #[error("{item}: time_s is not increasing at index {index} ({previous} s, then {value} s)")]
    TimeNotIncreasing {
        /// The trial.
        item: String,
        /// The first index whose time is not above the previous one.
        index: usize,
        /// The previous time \[s\].
        previous: f64,
        /// The time at `index` \[s\].
        value: f64,
    },
    /// A quantity that cannot be negative is.
    #[error("{item}: {field} is negative ({value})")]
    Negative {
        /// The trial.
        item: String,
        /// The field.
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// The controller name is empty.
    #[error("{item}: the controller name is empty")]
    EmptyController {
        /// The trial.
        item: String,
    },
    /// More conditions than a readable figure (and a sane bitmap size) allows.
    #[error("{count} {what} exceed the {max} one figure can show")]
    TooMany {
        /// What is counted ("flow speeds", "controllers").
        what: &'static str,
        /// How many were given.
        count: usize,
        /// The most allowed.
        max: usize,
    },
    /// The same (flow speed, controller, trial) appears twice.
    #[error("{item} is given twice")]
    Duplicate {
        /// The trial.
        item: String,
    },
}

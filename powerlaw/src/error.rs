//! The one error type of the crate. Every message names where the problem is:
//! the file line and column for CSV input, the variable and sample for a
//! [`Trajectory`](crate::Trajectory) built in code.

use std::fmt;
use std::path::PathBuf;

/// Where in the input a value sits.
#[derive(Debug, Clone, PartialEq)]
pub enum Location {
    /// A line of a CSV file, 1-based as an editor shows it.
    Line(u64),
    /// A sample of an in-memory trajectory, 0-based, with its time if known.
    Sample { index: usize, time: Option<f64> },
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Sample {
                index,
                time: Some(t),
            } => write!(f, "sample {index} (t = {t} s)"),
            Location::Sample { index, time: None } => write!(f, "sample {index}"),
        }
    }
}

/// Everything that can go wrong between reading a file and reporting a fit.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be opened or read.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The CSV layer itself failed (bad quoting, invalid UTF-8, ...).
    Csv { line: Option<u64>, message: String },
    /// No header row (empty file, or only blank lines).
    NoHeader,
    /// A column that is needed is not in the header.
    MissingColumn {
        column: String,
        available: Vec<String>,
    },
    /// A needed column name appears more than once in the header.
    DuplicateColumn { column: String },
    /// A data row has a different number of fields than the header.
    RowLength {
        line: u64,
        expected: usize,
        found: usize,
    },
    /// A field that should be a number is not one.
    BadNumber {
        line: u64,
        column: String,
        value: String,
    },
    /// A value is NaN or infinite.
    NonFinite {
        at: Location,
        column: String,
        value: String,
    },
    /// Time does not strictly increase.
    TimeNotIncreasing {
        at: Location,
        previous: f64,
        value: f64,
    },
    /// The vectors of a trajectory differ in length.
    LengthMismatch {
        variable: &'static str,
        expected: usize,
        found: usize,
    },
    /// Savitzky–Golay needs a constant sampling step.
    NonUniformSampling {
        at: Location,
        step: f64,
        mean_step: f64,
    },
    /// Not enough points for the requested operation.
    TooFewPoints {
        needed: usize,
        found: usize,
        detail: String,
    },
    /// The data admit no power-law fit (constant curvature, constant speed).
    Degenerate(String),
    /// An option value that cannot be used.
    InvalidOption(String),
    /// Writing the SVG plot failed.
    Plot(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io { path, source } => write!(f, "cannot read {}: {source}", path.display()),
            Error::Csv {
                line: Some(l),
                message,
            } => write!(f, "CSV error at line {l}: {message}"),
            Error::Csv {
                line: None,
                message,
            } => write!(f, "CSV error: {message}"),
            Error::NoHeader => write!(f, "no header row: the file is empty or only blank lines"),
            Error::MissingColumn { column, available } => write!(
                f,
                "missing column \"{column}\"; available columns: {}",
                available
                    .iter()
                    .map(|c| format!("\"{c}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Error::DuplicateColumn { column } => {
                write!(
                    f,
                    "column \"{column}\" appears more than once in the header"
                )
            }
            Error::RowLength {
                line,
                expected,
                found,
            } => write!(
                f,
                "line {line}: {found} fields, but the header has {expected} columns"
            ),
            Error::BadNumber {
                line,
                column,
                value,
            } => {
                if value.is_empty() {
                    write!(
                        f,
                        "line {line}, column \"{column}\": empty field, expected a number"
                    )
                } else {
                    write!(
                        f,
                        "line {line}, column \"{column}\": \"{value}\" is not a number"
                    )
                }
            }
            Error::NonFinite { at, column, value } => {
                write!(f, "{at}, column \"{column}\": non-finite value {value}")
            }
            Error::TimeNotIncreasing {
                at,
                previous,
                value,
            } => write!(
                f,
                "{at}: time {value} s does not increase (previous sample: {previous} s); \
                 remove duplicated or unsorted rows"
            ),
            Error::LengthMismatch {
                variable,
                expected,
                found,
            } => write!(
                f,
                "trajectory variable \"{variable}\" has {found} samples, time has {expected}"
            ),
            Error::NonUniformSampling {
                at,
                step,
                mean_step,
            } => write!(
                f,
                "Savitzky-Golay differentiation needs uniform sampling, but the step before {at} \
                 is {step} s while the mean step is {mean_step} s; use central differences \
                 (the default) or resample the data"
            ),
            Error::TooFewPoints {
                needed,
                found,
                detail,
            } => write!(
                f,
                "too few points: {found}, at least {needed} needed ({detail})"
            ),
            Error::Degenerate(msg) => write!(f, "degenerate: {msg}"),
            Error::InvalidOption(msg) => write!(f, "invalid option: {msg}"),
            Error::Plot(msg) => write!(f, "cannot write plot: {msg}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

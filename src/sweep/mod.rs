//! Parameter sweeps and batch runs over any [`CycleModel`](crate::model::CycleModel).
//!
//! A sweep is a [`Grid`] of axes in a fixed order (the last varies
//! fastest); each point is decoded from its index alone, evaluated in
//! parallel in index-ordered blocks ([`sweep`]), and handed on in order,
//! so the output is the same for any thread count and a [`Shard`] of the
//! grid is a contiguous slice of it. A batch ([`run_batch`]) streams JSON
//! cases through the same block machinery. Formatting rows is the
//! caller's (see `io::rows`): this module knows no file formats.

pub mod axis;
pub mod batch;
pub mod engine;
pub mod grid;

pub use axis::{Axis, AxisKind, parse_values};
pub use batch::{BatchCase, BatchStats, CaseOutcome, ModelCache, Outcome, run_batch};
pub use engine::{SweepRow, blocks_per_chunk, run_ordered, sweep};
pub use grid::{Grid, GridPoint, Shard, SpeedMode};

/// Why one batch case (or one value of it) cannot be evaluated; the run
/// writes it on the case's line and goes on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// A value outside its axis's range (the caller names the flag).
    #[error("value {value} must be a finite number in [{lo}, {hi}]")]
    OutOfRange {
        /// The value.
        value: f64,
        /// Smallest value allowed.
        lo: f64,
        /// Largest value allowed.
        hi: f64,
    },
    /// A field of a case outside its axis's range.
    #[error("field `{field}`: value {value} must be a finite number in [{lo}, {hi}]")]
    FieldOutOfRange {
        /// The field, e.g. `speed_mps`.
        field: &'static str,
        /// The value.
        value: f64,
        /// Smallest value allowed.
        lo: f64,
        /// Largest value allowed.
        hi: f64,
    },
    /// A dive deeper than the model's density table reaches.
    #[error("field `depth_m`: {depth_m} is beyond the density table's last row ({max_m} m)")]
    BeyondDensityTable {
        /// The case's depth, m.
        depth_m: f64,
        /// The table's last row, m.
        max_m: f64,
    },
    /// A line that is not a case: invalid JSON, or a field missing, unknown
    /// or of the wrong type.
    #[error("{}{}{message} (column {column})", json_prefix(*.syntax), field_prefix(.path))]
    Parse {
        /// Whether the JSON itself is malformed (not just a field).
        syntax: bool,
        /// JSON path of the field (empty at the top level).
        path: String,
        /// serde's message, without its position.
        message: String,
        /// 1-based column of the error.
        column: usize,
    },
    /// A line that fails to parse but parses with path tracking.
    #[error("malformed case")]
    Malformed,
}

fn json_prefix(syntax: bool) -> &'static str {
    if syntax { "invalid JSON: " } else { "" }
}

fn field_prefix(path: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!("field `{path}`: ")
    }
}

/// The message, for callers that report errors as text (the Python bindings).
impl From<CaseError> for String {
    fn from(e: CaseError) -> Self {
        e.to_string()
    }
}

/// Errors of sweeps and batch runs.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A flag (or axis) value that cannot describe a sweep.
    #[error("{flag}: {message}")]
    BadFlag {
        /// The flag, e.g. `--gamma`.
        flag: String,
        /// What is wrong.
        message: String,
    },
    /// Reading the input failed.
    #[error("cannot read input: {source}")]
    Read {
        /// The cause.
        source: std::io::Error,
    },
    /// Writing the output failed.
    #[error("cannot write output: {source}")]
    Write {
        /// The cause.
        source: std::io::Error,
    },
}

impl SweepError {
    /// A [`SweepError::BadFlag`].
    pub fn bad(flag: &str, message: impl Into<String>) -> Self {
        SweepError::BadFlag {
            flag: flag.to_string(),
            message: message.into(),
        }
    }
}

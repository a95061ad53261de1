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

//! What a use case can fail with, one enum for the whole layer; the CLI
//! maps it to exit codes, the Python bindings to exceptions.

use crate::io::IoError;
use crate::model::ModelError;
use crate::plan::PlanStatus;

/// Why a use case stopped.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// An input file, or a value in it, is bad; or an output could not be
    /// written ([`IoError::Write`]).
    #[error(transparent)]
    Io(#[from] IoError),
    /// The mission's vehicle cannot be modelled with its margins.
    #[error("{file}: vehicle: {source}")]
    Vehicle {
        /// The mission file.
        file: String,
        /// What the model says.
        source: ModelError,
    },
    /// A vehicle given beside a plan cannot be modelled.
    #[error("vehicle: {0}")]
    VehicleModel(ModelError),
    /// The command files made from a plan did not read back as written.
    #[error("export check failed: {0}")]
    ExportCheck(crate::io::export::ExportError),
    /// A command-line or call argument is out of its range.
    #[error("{flag} {message}")]
    Argument {
        /// The flag or argument (`--resolution-km`).
        flag: String,
        /// What is wrong, with the value.
        message: String,
    },
    /// A command-line or call argument cannot be read.
    #[error("{flag}: {message}")]
    Unreadable {
        /// The flag or argument (`--time`).
        flag: String,
        /// Why it cannot be read.
        message: String,
    },
    /// The mission asks for something its outputs cannot give (a route on
    /// the globe of x/y waypoints without an origin, a route with no
    /// lattice); `file` is the mission.
    #[error("{file}: {message}")]
    Mission {
        /// The mission file.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The deadline or battery allocation could not be solved.
    #[error("allocation failed: {0}")]
    Allocation(String),
    /// No route joins the waypoints (land, or no setting flies).
    #[error("{0}")]
    NoRoute(String),
    /// An output could not be made (a report, a document).
    #[error("{file}: {message}")]
    Output {
        /// The output file, or what it is.
        file: String,
        /// What failed.
        message: String,
    },
    /// Planned, and the plan is written, but it is not optimal: infeasible
    /// legs, a missed deadline or a short battery.
    #[error("plan status {}: {reason}", status.name())]
    Infeasible {
        /// How the plan came out.
        status: PlanStatus,
        /// Why.
        reason: String,
    },
}

impl AppError {
    /// The process exit code: 3 for a plan that came out infeasible or
    /// short, 2 for everything else (bad input, or an output that could
    /// not be written: the run's files are then left as they were).
    pub fn exit_code(&self) -> i32 {
        match self {
            AppError::Infeasible { .. } | AppError::NoRoute(_) => 3,
            _ => 2,
        }
    }

    /// Whether the error is an output's, not the input's.
    pub fn is_output(&self) -> bool {
        matches!(
            self,
            AppError::Io(IoError::Write { .. })
                | AppError::Output { .. }
                | AppError::Allocation(_)
                | AppError::ExportCheck(_)
        )
    }
}

/// A plan's status as a result: `Ok` when optimal, else
/// [`AppError::Infeasible`] with its reason.
pub fn status_result(status: PlanStatus, reason: Option<&str>) -> Result<(), AppError> {
    match status {
        PlanStatus::Optimal => Ok(()),
        _ => Err(AppError::Infeasible {
            status,
            reason: reason.unwrap_or_default().to_string(),
        }),
    }
}

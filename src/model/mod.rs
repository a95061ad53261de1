//! The physics: vehicle, seawater, steady glide and cycle energy. Plain Rust
//! over `f64`: no files, no CLI, no threads, so any planner can call it as a
//! cost function.

pub mod energy;
pub mod glide;
pub mod ocean;
pub mod vehicle;

pub use energy::{
    CycleConditions, CycleModel, CycleResult, CycleSetting, CycleTimes, Ecm, EnergyBreakdown,
    PhaseSetting, PhaseTerms,
};
pub use glide::{GlideModel, Limit, Phase, PhaseGlide, SteadyGlide, Violation, Violations};
pub use ocean::{DensityModel, DensityPolynomial, DensityTable};
pub use vehicle::Vehicle;

/// Set-up errors of the model: a parameter that cannot describe a glider.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A parameter is out of its domain; `path` is its JSON path.
    #[error("{path}: {message}")]
    InvalidParameter {
        /// JSON path of the parameter, e.g. `mass.moving_mass_kg`.
        path: String,
        /// What is wrong with it.
        message: String,
    },
}

impl ModelError {
    /// The JSON path of the offending field.
    pub fn path(&self) -> &str {
        match self {
            ModelError::InvalidParameter { path, .. } => path,
        }
    }

    /// What is wrong, without the path.
    pub fn message(&self) -> &str {
        match self {
            ModelError::InvalidParameter { message, .. } => message,
        }
    }

    /// The same error with `prefix.` put before its path.
    pub fn prefixed(self, prefix: &str) -> Self {
        match self {
            ModelError::InvalidParameter { path, message } => ModelError::InvalidParameter {
                path: format!("{prefix}.{path}"),
                message,
            },
        }
    }
}

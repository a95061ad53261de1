//! The physics: vehicle, seawater, steady glide and cycle energy. Plain Rust
//! over `f64`: no files, no CLI, no threads, so any planner can call it as a
//! cost function.

pub mod batch;
pub mod dynamics;
pub mod energy;
pub mod envelope;
pub mod glide;
pub mod grid;
pub mod margins;
pub mod ocean;
pub mod ranges;
pub mod report;
pub mod vehicle;

pub use batch::{Column, CycleColumns, CycleLanes, LANES, PhaseColumns, PhaseLanes};
pub use energy::{
    BrokenLimits, CycleConditions, CycleCost, CycleModel, CycleResult, CycleSetting, CycleTimes,
    Ecm, EnergyBreakdown, PhaseSetting, PhaseTerms,
};
pub use envelope::{
    DiveFlight, Envelope, EnvelopeKept, EnvelopeLimit, EnvelopeViolation, PhaseFlight,
};
pub use glide::{
    GlideModel, Limit, LocalGlide, Phase, PhaseGlide, SteadyGlide, Violation, Violations,
};
pub use grid::{AngleTerms, CycleGrid, DepthTerms, Pairing, PhaseBlockAt};
pub use margins::{Margins, MarginsKept};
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

/// Which cycle model answers `evaluate`, `sweep` and `optimize`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CycleModelKind {
    /// The paper's steady-state ECM: every phase at its final speed.
    #[default]
    Paper,
    /// The same open-loop settings with the steady glide solved at every
    /// depth ([`dynamics::DepthResolved`]).
    DepthResolved,
}

impl CycleModelKind {
    /// Every model, in the order `--model` lists them.
    pub const ALL: [CycleModelKind; 2] = [CycleModelKind::Paper, CycleModelKind::DepthResolved];

    /// The name `--model` takes and reports print (`paper`, `depth-resolved`).
    pub fn name(self) -> &'static str {
        match self {
            CycleModelKind::Paper => "paper",
            CycleModelKind::DepthResolved => "depth-resolved",
        }
    }

    /// The model of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// One of the cycle models, chosen at run time; implements [`CycleModel`]
/// by static dispatch, so generic planners take it as they take [`Ecm`].
#[derive(Debug, Clone)]
pub enum AnyCycleModel {
    /// The paper's model.
    Paper(Ecm),
    /// The depth-resolved model.
    DepthResolved(dynamics::DepthResolved),
}

impl AnyCycleModel {
    /// Builds the chosen model for a vehicle, with its density profile
    /// unless `density` overrides it.
    pub fn new(
        kind: CycleModelKind,
        vehicle: &Vehicle,
        density: Option<DensityModel>,
    ) -> Result<Self, ModelError> {
        Ok(match kind {
            CycleModelKind::Paper => AnyCycleModel::Paper(Ecm::with_density(vehicle, density)?),
            CycleModelKind::DepthResolved => {
                AnyCycleModel::DepthResolved(dynamics::DepthResolved::new(vehicle, density)?)
            }
        })
    }

    /// As [`AnyCycleModel::new`], planning against the vehicle's limits
    /// tightened by `margins` (see [`Ecm::with_margins`]).
    pub fn with_margins(
        kind: CycleModelKind,
        vehicle: &Vehicle,
        density: Option<DensityModel>,
        margins: Margins,
    ) -> Result<Self, ModelError> {
        let ecm = Ecm::with_margins(vehicle, density, margins)?;
        Ok(match kind {
            CycleModelKind::Paper => AnyCycleModel::Paper(ecm),
            CycleModelKind::DepthResolved => {
                AnyCycleModel::DepthResolved(dynamics::DepthResolved::from_ecm(ecm))
            }
        })
    }

    /// Which model this is.
    pub fn kind(&self) -> CycleModelKind {
        match self {
            AnyCycleModel::Paper(_) => CycleModelKind::Paper,
            AnyCycleModel::DepthResolved(_) => CycleModelKind::DepthResolved,
        }
    }
}

impl CycleModel for AnyCycleModel {
    #[inline]
    fn evaluate_cycle(&self, setting: &CycleSetting, cond: &CycleConditions) -> CycleResult {
        match self {
            AnyCycleModel::Paper(m) => m.evaluate(setting, cond),
            AnyCycleModel::DepthResolved(m) => m.evaluate_cycle(setting, cond),
        }
    }
    #[inline]
    fn cycle_cost(
        &self,
        setting: &CycleSetting,
        cond: &CycleConditions,
    ) -> Result<CycleCost, BrokenLimits> {
        match self {
            AnyCycleModel::Paper(m) => m.cycle_cost(setting, cond),
            AnyCycleModel::DepthResolved(m) => m.cycle_cost(setting, cond),
        }
    }
    fn ecm(&self) -> &Ecm {
        match self {
            AnyCycleModel::Paper(m) => m,
            AnyCycleModel::DepthResolved(m) => m.ecm(),
        }
    }
}

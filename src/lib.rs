//! # glider-plan
//!
//! Energy-optimal mission planning for ocean underwater gliders, built on
//! the energy consumption model (ECM) of "Energy Consumption Modeling for
//! Underwater Gliders Considering Ocean Currents and Seawater Density
//! Variation" (see `docs/model.md` for the equation-to-code map).
//!
//! The crate is layered (docs/architecture.md): [`model`] is the physics
//! (vehicle, seawater, steady glide, cycle energy) and knows nothing of
//! files; [`current`] holds the water ([`Ocean`]); [`plan`] holds the
//! mission ([`Mission`]), the leg cost, the search and the routes, and
//! the plan document ([`PlanDoc`]); [`app`] is the use cases the command
//! line and the Python bindings call; [`io`] and [`cli`] stay at the
//! edges. The types most users need are re-exported here.
//!
//! ```
//! use glider_plan::{CycleConditions, CycleSetting, Ecm, Vehicle};
//! let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
//! let r = ecm.evaluate(&CycleSetting::symmetric(0.4, 25.0, 500.0), &CycleConditions::default());
//! assert!(r.feasible());
//! assert!(r.energy.unwrap().total > 0.0);
//! ```
//!
//! A mission file planned as `glider-plan optimize` plans it:
//!
//! ```
//! use glider_plan::{CycleModelKind, WaterUse, app};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/scs-transect.json");
//! let loaded = app::load_mission(&path, WaterUse::Track).unwrap();
//! let model = app::optimize::mission_model(&loaded, CycleModelKind::Paper, "scs-transect").unwrap();
//! let (plan, doc) = app::optimize::plan_document(&loaded, &model, &|| {}).unwrap();
//! assert_eq!(plan.legs.len(), loaded.mission.legs.len());
//! assert_eq!(doc.legs.len(), plan.legs.len());
//! ```
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: it also catches NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod app;
pub mod cli;
pub mod current;
pub mod io;
pub mod logs;
pub mod model;
pub mod plan;
pub mod render;
pub mod sweep;

pub use app::{AppError, LoadedMission};
pub use current::{CurrentField, Ocean};
pub use model::{
    AnyCycleModel, CycleConditions, CycleModel, CycleModelKind, CycleSetting, Ecm, Margins, Vehicle,
};
pub use plan::doc::PlanDoc;
pub use plan::route::{RouteProblem, RouteSettings, route_mission};
pub use plan::{
    Leg, Mission, Objective, Plan, PlanStatus, Position, SearchSettings, WaterUse, optimize_leg,
    plan_mission,
};

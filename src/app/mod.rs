//! The use cases, as the command line and the Python bindings call them:
//! typed inputs in, typed results out, one error enum ([`AppError`]), no
//! printing. Each sits on the readers and writers (`io`) and the planner
//! (`plan`); the CLI (`cli`) only parses flags, calls these and prints.

mod error;
pub mod mission;
pub mod optimize;

pub use error::{AppError, status_result};
pub use mission::{LoadedMission, load_mission, parse_mission};

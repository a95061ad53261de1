//! The use cases, as the command line and the Python bindings call them:
//! typed inputs in, typed results out, one error enum ([`AppError`]), no
//! printing. Each sits on the readers and writers (`io`) and the planner
//! (`plan`); the CLI (`cli`) only parses flags, calls these and prints.

pub mod agreement;
pub mod correct;
pub mod currents;
pub mod diff;
pub mod ensemble;
mod error;
pub mod export;
pub mod merge;
pub mod mission;
pub mod optimize;
pub mod reach;
pub mod replan;
pub mod replay;
pub mod route;
pub mod vehicle;
pub mod watch;

pub use error::{AppError, status_result};
pub use mission::{LoadedMission, load_mission, parse_mission};

pub use crate::io::IoError;

/// The columns of a cycle's and of a leg flight's numbers and flags, named
/// as the CLI's tables, CSV rows and plan.json name them (the Python
/// bindings' arrays carry the same names).
pub mod columns {
    pub use crate::model::report::{
        CYCLE_FLAGS, CYCLE_NUMBERS, cycle_flags, cycle_numbers, lanes_flag_column,
        lanes_number_column,
    };
    pub use crate::plan::doc::{FLIGHT_NUMBERS, flight_json, flight_numbers};
}

/// Vehicle files and JSON read as the CLI reads them: errors name the
/// file, line and field.
pub mod read {
    pub use crate::io::json::parse_explained;
    pub use crate::io::{load_vehicle_file, parse_vehicle};
}

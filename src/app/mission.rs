//! Loading a mission: the file parsed and checked into a spec (`io`), the
//! area its water must cover computed by the planner (`plan`), the water
//! read over it (`io`), the legs built in it (`plan`).

use std::path::{Path, PathBuf};

use super::AppError;
use crate::io::IoError;
use crate::io::mission::{MissionSpec, parse_mission_spec, read_mission_spec};
use crate::model::{DensityModel, Margins, Vehicle};
use crate::plan::{Mission, WaterArea, WaterUse};

/// A mission read from a file: the plan input, its water inside, and the
/// vehicle it flies.
#[derive(Debug, Clone)]
pub struct LoadedMission {
    /// Ready to plan: legs, caps, route mode, origin and the ocean.
    pub mission: Mission,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The density override, if the mission gives one.
    pub density: Option<DensityModel>,
    /// The margins the plan keeps (build the model with
    /// [`AnyCycleModel::with_margins`](crate::model::AnyCycleModel::with_margins)).
    pub margins: Margins,
    /// What the current (and bathymetry) were read from, for plan.json.
    pub current_source: serde_json::Value,
    /// Values that are legal but look like a slip (knots for m/s, radians
    /// for degrees), each with the field and a "did you mean"; then what
    /// the current reader says (assumed units, a start past the forecast).
    pub warnings: Vec<String>,
    /// The other files the mission read (its vehicle and grid files), so
    /// that no output overwrites them.
    pub files: Vec<PathBuf>,
    /// The route's turn penalty, metres of still-water track per degree
    /// (the mission's `route.turn_penalty_m_per_deg`; 0: none).
    pub turn_penalty_m_per_deg: f64,
    /// With an ensemble current: its members, each with the mission's
    /// legs built in its own ocean (`mission.ocean` is their mean).
    pub ensemble: Option<LoadedEnsemble>,
}

/// An ensemble mission's members as the planner asks them.
#[derive(Debug, Clone)]
pub struct LoadedEnsemble {
    /// The members (names, weights, oceans).
    pub members: crate::current::Ensemble,
    /// The mission in each member's ocean, in member order.
    pub missions: Vec<Mission>,
    /// What the plan asks of the members.
    pub goal: crate::plan::ensemble::RobustGoal,
}

impl LoadedEnsemble {
    /// The members' names, in order.
    pub fn names(&self) -> Vec<String> {
        self.members
            .members()
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }
}

impl LoadedMission {
    /// What the current (and bathymetry) were read from, as plan.json
    /// states it.
    pub fn current_source_doc(&self) -> Result<crate::plan::doc::CurrentSource, AppError> {
        crate::plan::doc::current_source_doc(&self.current_source).map_err(|e| AppError::Output {
            file: "current_source".into(),
            message: e.to_string(),
        })
    }
}

/// Reads a mission file (`-`: standard input) with its water read for `use_`.
pub fn load_mission(path: &Path, use_: WaterUse) -> Result<LoadedMission, IoError> {
    build(read_mission_spec(path)?, use_)
}

/// [`load_mission`] from text; `file` names it in errors, `base` resolves
/// its relative paths.
pub fn parse_mission(
    text: &str,
    file: &str,
    base: &Path,
    use_: WaterUse,
) -> Result<LoadedMission, IoError> {
    build(parse_mission_spec(text, file, base)?, use_)
}

/// The mission of a checked spec: its water over the area `use_` needs,
/// then its legs.
pub fn build(spec: MissionSpec, use_: WaterUse) -> Result<LoadedMission, IoError> {
    build_with(spec, use_, |_| Ok(()))
}

/// [`build`], with `edit` given the water as read before the legs are
/// built in it (`replan` corrects the current there).
pub fn build_with(
    spec: MissionSpec,
    use_: WaterUse,
    edit: impl FnOnce(&mut crate::current::Ocean) -> Result<(), IoError>,
) -> Result<LoadedMission, IoError> {
    let area = WaterArea::of(&spec.positions(), use_, spec.route);
    let mut water = spec.read_water(&area)?;
    edit(&mut water.ocean)?;
    let ensemble = match water.ensemble.take() {
        Some(members) => Some(member_missions(&spec, members)?),
        None => None,
    };
    let mission = Mission::build(spec.mission_input(water.ocean)).map_err(|e| spec.explain(e))?;
    spec.check_built(&mission)?;
    let MissionSpec {
        vehicle,
        density,
        margins,
        mut warnings,
        mut files,
        turn_penalty_m_per_deg,
        ..
    } = spec;
    warnings.extend(water.warnings);
    files.extend(water.files);
    Ok(LoadedMission {
        mission,
        vehicle,
        density,
        margins,
        current_source: water.source,
        warnings,
        files,
        turn_penalty_m_per_deg,
        ensemble,
    })
}

/// The mission's legs built in each member's ocean; a member that does
/// not cover them is an error naming it.
fn member_missions(
    spec: &MissionSpec,
    members: crate::current::Ensemble,
) -> Result<LoadedEnsemble, IoError> {
    let missions = members
        .members()
        .iter()
        .enumerate()
        .map(|(k, m)| {
            Mission::build(spec.mission_input((*m.ocean).clone())).map_err(|e| {
                match spec.explain(e) {
                    IoError::Invalid {
                        file,
                        line,
                        message,
                        ..
                    } => IoError::Invalid {
                        file,
                        line,
                        path: format!("current.ensemble[{k}]"),
                        message: format!("current.ensemble[{k}] ({}): {message}", m.name),
                    },
                    other => other,
                }
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(LoadedEnsemble {
        goal: spec.goal.unwrap_or_default(),
        members,
        missions,
    })
}

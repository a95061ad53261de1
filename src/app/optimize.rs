//! `optimize`: the least-energy plan of a loaded mission (or least energy
//! within a deadline, or least time on a battery), its plan.json document
//! and the files that show it (GeoJSON, KML, map, report).

use std::path::PathBuf;

use super::{AppError, LoadedMission};
use crate::io::route_out::{RouteGeo, route_geojson, route_gpx, route_kml};
use crate::model::{AnyCycleModel, CycleModelKind};
use crate::plan::doc::{PlanDoc, plan_doc};
use crate::plan::{Plan, SearchSettings, plan_mission};
use crate::render::map::{PlanMap, leg_colours};
use crate::render::plot::encode;
use crate::render::report_html::{ReportInput, plan_report};

/// The cycle model of kind `kind` for a loaded mission (its vehicle,
/// density and margins); `file` names the mission in the error.
pub fn mission_model(
    loaded: &LoadedMission,
    kind: CycleModelKind,
    file: &str,
) -> Result<AnyCycleModel, AppError> {
    AnyCycleModel::with_margins(
        kind,
        &loaded.vehicle,
        loaded.density.clone(),
        loaded.margins,
    )
    .map_err(|source| AppError::Vehicle {
        file: file.to_string(),
        source,
    })
}

/// Plans a loaded mission: the plan and the plan.json document `--output`
/// writes (the same for the Python bindings' `plan`). `progress` is called
/// once per finished leg.
pub fn plan_document(
    loaded: &LoadedMission,
    model: &AnyCycleModel,
    progress: &(dyn Fn() + Sync),
) -> Result<(Plan, PlanDoc), AppError> {
    refuse_crossing(loaded)?;
    if loaded.ensemble.is_some() {
        // Against the members: the mean field's plan is one candidate.
        let g = super::ensemble::optimize_generators(model, loaded, progress);
        let (chosen, d) = super::ensemble::choose_all(model, loaded, &g)?;
        return document(loaded, model, chosen.plan, Some(d));
    }
    let mut plan = plan_mission(model, &loaded.mission, &SearchSettings::default(), progress)
        .map_err(|e| AppError::Allocation(e.to_string()))?;
    // The loader's warnings (assumed units, a start past the forecast) first.
    super::ensemble::with_loader_warnings(loaded, &mut plan);
    document(loaded, model, plan, None)
}

/// `optimize --members K/N`: the share's candidates flown in every member.
pub fn plan_share(
    loaded: &LoadedMission,
    model: &AnyCycleModel,
    share: super::ensemble::Share,
) -> Result<Vec<super::ensemble::Judged>, AppError> {
    refuse_crossing(loaded)?;
    let g = super::ensemble::optimize_generators(model, loaded, &|| {});
    super::ensemble::judge_share(model, loaded, &g, share)
}

/// `merge` of `optimize` shares: the plan and plan.json [`plan_document`]
/// gives, from every share's judged candidates.
pub fn plan_merged(
    loaded: &LoadedMission,
    model: &AnyCycleModel,
    judged: &[super::ensemble::Judged],
) -> Result<(Plan, PlanDoc), AppError> {
    refuse_crossing(loaded)?;
    let g = super::ensemble::optimize_generators(model, loaded, &|| {});
    let (chosen, d) = super::ensemble::choose_merged(model, loaded, &g, judged)?;
    document(loaded, model, chosen.plan, Some(d))
}

/// A straight leg through a no-go zone is no plan to fly: refused (exit
/// 3, a result with its reason), nothing planned or written.
fn refuse_crossing(loaded: &LoadedMission) -> Result<(), AppError> {
    match crate::plan::zones::straight_leg_crossing(&loaded.mission.legs, &loaded.mission.zones) {
        Some(why) => Err(AppError::NoRoute(why)),
        None => Ok(()),
    }
}

/// The plan and its plan.json document.
fn document(
    loaded: &LoadedMission,
    model: &AnyCycleModel,
    plan: Plan,
    ensemble: Option<crate::plan::doc::ensemble::EnsembleDoc>,
) -> Result<(Plan, PlanDoc), AppError> {
    let mut doc = plan_doc(&plan, &loaded.vehicle.name, model.kind().name());
    doc.current_source = Some(loaded.current_source_doc()?);
    doc.ensemble = ensemble;
    Ok((plan, doc))
}

/// Which files to make of a plan, beside plan.json itself.
#[derive(Debug, Clone, Default)]
pub struct PlanFiles {
    /// The route as GeoJSON.
    pub geojson: bool,
    /// The route as KML.
    pub kml: bool,
    /// The route as GPX.
    pub gpx: bool,
    /// The map, drawn as this file's extension says (.svg or .png).
    pub plot: Option<PathBuf>,
    /// The HTML report, to this file.
    pub report: Option<PathBuf>,
    /// The mission's name in the report and in errors.
    pub mission_file: String,
    /// Shade the map where an ensemble's members disagree (`--agreement`).
    pub agreement: Option<crate::render::map::AgreementShade>,
}

/// What [`plan_files`] made, in the order it was asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanFile {
    /// The route as GeoJSON.
    Geojson,
    /// The route as KML.
    Kml,
    /// The route as GPX.
    Gpx,
    /// The map.
    Plot,
    /// The HTML report.
    Report,
}

/// The bytes of every file `want` asks for, of `plan` and its document `json`.
pub fn plan_files(
    want: &PlanFiles,
    loaded: &LoadedMission,
    plan: &Plan,
    json: &serde_json::Value,
) -> Result<Vec<(PlanFile, Vec<u8>)>, AppError> {
    let names = &loaded.mission.waypoint_names;
    let mut map = PlanMap::new(plan, names, &loaded.mission.ocean.field);
    if !loaded.mission.zones.is_empty() {
        map = map.with_overlays(crate::render::map::Overlays {
            zones: map_zones(&loaded.mission),
            ..Default::default()
        });
    }
    if let Some(shade) = &want.agreement {
        map = map.with_agreement(shade.clone());
    }
    map_files(want, loaded, &map, json)
}

/// The mission's no-go zones as its maps draw them.
pub fn map_zones(m: &crate::plan::Mission) -> Vec<crate::render::map::MapZone> {
    let latlon = m
        .legs
        .first()
        .is_some_and(|l| matches!(l.start, crate::plan::Position::LatLon { .. }));
    m.zones.outlines(latlon)
}

/// [`plan_files`] of the plan a map draws (its plan, its waypoint names):
/// `route` hands its own map, with the straight legs and the shoals.
pub fn map_files(
    want: &PlanFiles,
    loaded: &LoadedMission,
    map: &PlanMap<'_>,
    json: &serde_json::Value,
) -> Result<Vec<(PlanFile, Vec<u8>)>, AppError> {
    let plan = map.plan;
    let mut files = Vec::new();
    if want.geojson || want.kml || want.gpx {
        let route = RouteGeo::new(plan, map.names, loaded.mission.origin)
            .map_err(|e| AppError::Mission {
                file: want.mission_file.clone(),
                message: e.to_string(),
            })?
            .with_leg_colours(leg_colours(plan))
            .with_zones(&map.overlays.zones);
        if want.geojson {
            let g = serde_json::to_string_pretty(&route_geojson(&route)).map_err(|e| {
                AppError::Output {
                    file: "GeoJSON".into(),
                    message: e.to_string(),
                }
            })?;
            files.push((PlanFile::Geojson, (g + "\n").into_bytes()));
        }
        if want.kml {
            files.push((PlanFile::Kml, route_kml(&route).into_bytes()));
        }
        if want.gpx {
            files.push((PlanFile::Gpx, route_gpx(&route).into_bytes()));
        }
    }
    if let Some(p) = &want.plot {
        files.push((PlanFile::Plot, encode(map, p)?));
    }
    if let Some(p) = &want.report {
        let html = plan_report(&ReportInput {
            plan,
            plan_json: json,
            map,
            mission_file: &want.mission_file,
        })
        .map_err(|e| AppError::Output {
            file: p.display().to_string(),
            message: e.to_string(),
        })?;
        files.push((PlanFile::Report, html.into_bytes()));
    }
    Ok(files)
}

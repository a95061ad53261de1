//! `glider-plan optimize MISSION`: the energy-optimal plan of a mission.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::Args;

use super::{CliError, ModelKind, print_stdout};
use crate::io::mission::{LoadedMission, load_mission};
use crate::io::plan_out::{plan_json, plan_table};
use crate::io::route_out::{RouteGeo, route_geojson, route_kml};
use crate::io::write::{OutputId, Outputs};
use crate::model::{AnyCycleModel, CycleModelKind};
use crate::plan::{Plan, PlanStatus, SearchSettings, plan_mission};
use crate::render::map::PlanMap;
use crate::render::plot::{check_figure_path, encode};
use crate::render::report_html::{ReportInput, plan_report};

/// Flags of `optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// The mission file (JSON; see docs/mission-format.md); `-` reads it
    /// from standard input (its relative paths then resolve against the
    /// working directory).
    pub mission: PathBuf,
    /// Write the plan as JSON here (atomically).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write the route as GeoJSON here: legs (cut at the antimeridian) with
    /// their settings, waypoints as points. x/y missions need an `origin`.
    #[arg(long, value_name = "FILE")]
    pub geojson: Option<PathBuf>,
    /// Write the route as KML here (Google Earth): legs with their settings
    /// in the description, named waypoints. x/y missions need an `origin`.
    #[arg(long, value_name = "FILE")]
    pub kml: Option<PathBuf>,
    /// Draw the map of the plan (.svg or .png): true aspect, legs coloured
    /// by energy per km, current arrows at the planned depth, land, scale bar.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write a self-contained HTML report (summary, map, leg table,
    /// energy by leg); it loads nothing from the network.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,
    /// Print the plan JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Which cycle model costs the legs: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
}

/// Checks the outputs that can be refused before any planning: figure
/// extensions, and a globe for GeoJSON and KML.
fn check_outputs(a: &OptimizeArgs, loaded: &LoadedMission) -> Result<(), CliError> {
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    let local = loaded
        .mission
        .legs
        .first()
        .is_some_and(|l| matches!(l.start, crate::plan::Position::Local { .. }));
    if local && loaded.origin.is_none() {
        for (flag, p) in [("--geojson", &a.geojson), ("--kml", &a.kml)] {
            if p.is_some() {
                return Err(CliError::BadInput(format!(
                    "{flag}: {}: {}",
                    a.mission.display(),
                    crate::io::route_out::RouteError::NoOrigin
                )));
            }
        }
    }
    Ok(())
}

/// The cycle model of kind `kind` for a loaded mission (its vehicle,
/// density and margins); `file` names the mission in the error.
pub fn mission_model(
    loaded: &LoadedMission,
    kind: CycleModelKind,
    file: &str,
) -> Result<AnyCycleModel, CliError> {
    AnyCycleModel::with_margins(
        kind,
        &loaded.vehicle,
        loaded.density.clone(),
        loaded.margins,
    )
    .map_err(|e| CliError::BadInput(format!("{file}: vehicle: {e}")))
}

/// Plans a loaded mission: the plan and the JSON document `--output`
/// writes (the same for the Python bindings' `plan`). `progress` is called
/// once per finished leg.
pub fn plan_document(
    loaded: &LoadedMission,
    model: &AnyCycleModel,
    progress: &(dyn Fn() + Sync),
) -> Result<(Plan, serde_json::Value), CliError> {
    let mut plan = plan_mission(model, &loaded.mission, &SearchSettings::default(), progress)
        .map_err(|e| CliError::Output(format!("allocation failed: {e}")))?;
    // The loader's warnings (assumed units, a start past the forecast) first.
    plan.warnings.splice(0..0, loaded.warnings.iter().cloned());
    let mut json = plan_json(&plan, &loaded.vehicle.name, model.kind().name());
    json["current_source"] = loaded.current_source.clone();
    Ok((plan, json))
}

/// Runs `optimize`.
pub fn run(a: &OptimizeArgs) -> Result<(), CliError> {
    let loaded = load_mission(&a.mission)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    check_outputs(a, &loaded)?;
    // Every output is checked before the work and all are committed
    // together at the end (or none changes).
    let mut outs = Outputs::new();
    outs.input(&a.mission);
    for f in &loaded.files {
        outs.input(f);
    }
    let mut ids: Vec<(&str, OutputId)> = Vec::new();
    for (flag, p) in [
        ("--output", &a.output),
        ("--geojson", &a.geojson),
        ("--kml", &a.kml),
        ("--plot", &a.plot),
        ("--report", &a.report),
    ] {
        if let Some(id) = outs.reserve_opt(flag, p.as_deref())? {
            ids.push((flag, id));
        }
    }
    let model = mission_model(&loaded, a.model.into(), &a.mission.display().to_string())?;
    let n = loaded.mission.legs.len() as u64;
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(n);
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} legs {pos}/{len} [{bar:40}] {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let (plan, json) = plan_document(&loaded, &model, &tick)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let text =
        serde_json::to_string_pretty(&json).map_err(|e| CliError::Output(e.to_string()))? + "\n";
    for (flag, bytes) in build_outputs(a, &loaded, &plan, &json, &text)? {
        if let Some((_, id)) = ids.iter().find(|(f, _)| *f == flag) {
            outs.put(*id, &bytes)?;
        }
    }
    outs.commit()?;
    if a.json {
        print_stdout(&text)?;
    } else {
        print_stdout(&plan_table(&plan, &loaded.vehicle.name))?;
    }
    match plan.status {
        PlanStatus::Optimal => Ok(()),
        _ => Err(CliError::Infeasible(format!(
            "plan status {}: {}",
            plan.status.name(),
            plan.reason.unwrap_or_default()
        ))),
    }
}

/// The bytes of every requested output file, by its flag, in flag order.
fn build_outputs(
    a: &OptimizeArgs,
    loaded: &LoadedMission,
    plan: &Plan,
    json: &serde_json::Value,
    text: &str,
) -> Result<Vec<(&'static str, Vec<u8>)>, CliError> {
    let names = &loaded.waypoint_names;
    let mut files = Vec::new();
    if a.output.is_some() {
        files.push(("--output", text.as_bytes().to_vec()));
    }
    if a.geojson.is_some() || a.kml.is_some() {
        let route = RouteGeo::new(plan, names, loaded.origin)
            .map_err(|e| CliError::BadInput(format!("{}: {e}", a.mission.display())))?;
        if a.geojson.is_some() {
            let g = serde_json::to_string_pretty(&route_geojson(&route))
                .map_err(|e| CliError::Output(e.to_string()))?;
            files.push(("--geojson", (g + "\n").into_bytes()));
        }
        if a.kml.is_some() {
            files.push(("--kml", route_kml(&route).into_bytes()));
        }
    }
    let map = PlanMap::new(plan, names, &loaded.field);
    if let Some(p) = &a.plot {
        files.push(("--plot", encode(&map, p)?));
    }
    if let Some(p) = &a.report {
        let html = plan_report(&ReportInput {
            plan,
            plan_json: json,
            map: &map,
            mission_file: &display_name(&a.mission),
        })
        .map_err(|e| CliError::Output(format!("{}: {e}", p.display())))?;
        files.push(("--report", html.into_bytes()));
    }
    Ok(files)
}

fn display_name(p: &Path) -> String {
    if p.as_os_str() == crate::io::mission::STDIN_PATH {
        "<stdin>".into()
    } else {
        p.display().to_string()
    }
}

//! `glider-plan reach MISSION --hours 24,48,72`: where the glider can be by
//! each time (forward from a waypoint), or with `--to` from where it can
//! reach a point by a time (backward: pickup planning).

use std::path::PathBuf;

use clap::Args;

use super::route::ObjectiveArg;
use super::{CliError, ModelKind, print_stdout, say_wrote};
use crate::app::load_mission;
use crate::app::reach::{
    ReachRequest, Reached, reach_geojson_text, reach_json, reach_map, reach_mission,
};
use crate::io::write::Outputs;
use crate::plan::WaterUse;
use crate::plan::route::RouteObjective;
use crate::render::plot::{check_figure_path, encode};

/// Flags of `reach`.
#[derive(Debug, Clone, Args)]
pub struct ReachArgs {
    /// The mission file (JSON; see docs/mission-format.md).
    pub mission: PathBuf,
    /// The horizons, hours, comma-separated (each in (0, 1000]).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "24,48,72",
        value_name = "H,..",
        allow_negative_numbers = true
    )]
    pub hours: Vec<f64>,
    /// Forward from this waypoint (default: the mission's first), at the
    /// mission's start time.
    #[arg(long, value_name = "WAYPOINT")]
    pub from: Option<String>,
    /// Backward: the places from which the glider reaches this point (a
    /// waypoint's name, or LAT,LON; X,Y metres for an x/y mission) by `--by`.
    #[arg(long, value_name = "WAYPOINT|LAT,LON", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// With `--to`: when the point must be reached, hours after the
    /// mission's start (default: the longest of `--hours`).
    #[arg(long, value_name = "HOURS", allow_negative_numbers = true)]
    pub by: Option<f64>,
    /// What each place's label minimises: the least time (the reachable
    /// set) or the least energy (where the glider gets flying economically).
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Time)]
    pub objective: ObjectiveArg,
    /// Draw the isochrones over the current field, land and zones (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write the isochrones as GeoJSON here: one MultiPolygon per hour,
    /// the point, the zones.
    #[arg(long, value_name = "FILE")]
    pub geojson: Option<PathBuf>,
    /// Print the fronts' figures as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Lattice spacing, km (default: the field's grid spacing, coarsened
    /// to at most 400 nodes a side).
    #[arg(long, value_name = "K")]
    pub resolution_km: Option<f64>,
    /// Headings per lattice node: 16 or 32.
    #[arg(long, default_value_t = 16, value_name = "N")]
    pub headings: usize,
    /// Which cycle model costs the edges.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
    /// Quiet: no progress messages, no table.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `reach`.
pub fn run(a: &ReachArgs) -> Result<(), CliError> {
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    let loaded = load_mission(&a.mission, WaterUse::Route)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    let mut outs = Outputs::new();
    outs.input(&a.mission);
    for f in &loaded.files {
        outs.input(f);
    }
    let plot = outs.reserve_opt("--plot", a.plot.as_deref())?;
    let geojson = outs.reserve_opt("--geojson", a.geojson.as_deref())?;
    let req = ReachRequest {
        model: a.model.into(),
        hours: a.hours.clone(),
        from: a.from.clone(),
        to: a.to.clone(),
        by_hours: a.by,
        objective: match a.objective {
            ObjectiveArg::Energy => RouteObjective::Energy,
            ObjectiveArg::Time => RouteObjective::Time,
        },
        resolution_km: a.resolution_km,
        headings: a.headings,
        mission_file: a.mission.display().to_string(),
    };
    let say = |m: &str| {
        if !a.quiet {
            eprintln!("{m}");
        }
    };
    let r = reach_mission(&loaded, &req, &say)?;
    for w in r.warnings.iter().skip(loaded.warnings.len()) {
        eprintln!("warning: {w}");
    }
    if let Some(id) = geojson {
        outs.put(id, reach_geojson_text(&r, &loaded)?.as_bytes())?;
    }
    if let (Some(id), Some(p)) = (plot, &a.plot) {
        let map = reach_map(&r, &loaded);
        outs.put(id, &encode(&map, p)?)?;
    }
    outs.commit()?;
    if a.json {
        let text = serde_json::to_string_pretty(&reach_json(&r))
            .map_err(|e| CliError::Output(e.to_string()))?;
        print_stdout(&(text + "\n"))?;
    } else if !a.quiet {
        print_stdout(&table(&r))?;
    }
    say_wrote(a.quiet, &[&a.plot, &a.geojson]);
    Ok(())
}

/// The table: one line per hour.
fn table(r: &Reached) -> String {
    let (p0, p1) = r.point.coords();
    let head = if r.backward {
        format!(
            "reach: from where the glider reaches {} ({p0:.5}, {p1:.5}) by {} h after the mission's start",
            r.point_name,
            r.by_hours.unwrap_or(0.0)
        )
    } else {
        format!(
            "reach: where the glider can be after leaving {} ({p0:.5}, {p1:.5}) at the mission's start",
            r.point_name
        )
    };
    let what = match r.objective {
        RouteObjective::Time => "least time",
        RouteObjective::Energy => "least energy (each place's time is its least-energy path's)",
    };
    let mut o = format!(
        "{head}\n{what}; lattice {} x {} nodes, {:.2} x {:.2} km, {} nodes expanded\n",
        r.lattice.rows,
        r.lattice.cols,
        r.spacing_m.0 / 1e3,
        r.spacing_m.1 / 1e3,
        r.expanded
    );
    o += &format!(
        "{:>7} {:>11} {:>12} {:>7} {:>7} {:>24}\n",
        "hours", "area km2", "farthest km", "nodes", "pieces", "front energy kJ"
    );
    for f in &r.fronts {
        let e = f.front_energy_j.map_or("-".to_string(), |(lo, hi)| {
            format!("{:.1} - {:.1}", lo / 1e3, hi / 1e3)
        });
        o += &format!(
            "{:>7} {:>11.1} {:>12.1} {:>7} {:>7} {:>24}\n",
            f.hours,
            f.area_km2,
            f.farthest_km,
            f.nodes,
            f.polygons.len(),
            e
        );
    }
    o
}

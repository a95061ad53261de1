//! `glider-plan route MISSION`: the least-energy (or least-time) route
//! through the current field, as a normal plan, with the straight legs'
//! energy and the saving, and what a fixed-depth least-time (GGS2-style)
//! route would cost.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::args::{PlanOutputArgs, TrackFileArgs};
use super::{CliError, ModelKind, print_stdout};
use crate::app::optimize::PlanFiles;
use crate::app::route::{RouteRequest, route, route_files, saving};
use crate::app::{load_mission, status_result};
use crate::cli::table::plan_table;
use crate::io::write::Outputs;
use crate::plan::route::{FixedDepthGlider, RouteObjective, RoutedMission};
use crate::plan::{Plan, PlanStatus, WaterUse};

/// `--objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObjectiveArg {
    /// Least energy.
    Energy,
    /// Least time.
    Time,
}

/// Flags of `route`.
#[derive(Debug, Clone, Args)]
pub struct RouteArgs {
    /// The mission file (JSON; see docs/mission-format.md). With
    /// `"route": "free"` only its first and last waypoints are kept.
    pub mission: PathBuf,
    /// The plan (`-o`), its map (`--plot`: the route coloured by energy per
    /// km, the straight legs dashed, the GGS2-style route, land, shoals,
    /// current arrows) and its HTML report.
    #[command(flatten)]
    pub out: PlanOutputArgs,
    /// The route as GeoJSON, KML, GPX.
    #[command(flatten)]
    pub track: TrackFileArgs,
    /// Lattice spacing, km (default: the field's grid spacing).
    #[arg(long, value_name = "K")]
    pub resolution_km: Option<f64>,
    /// Headings per lattice node: 16 or 32.
    #[arg(long, default_value_t = 16, value_name = "N")]
    pub headings: usize,
    /// What the route minimises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Energy)]
    pub objective: ObjectiveArg,
    /// Turn penalty, metres per degree (0-1000): each degree of heading
    /// change costs what this many metres of track cost in still water
    /// (overrides the mission's `route.turn_penalty_m_per_deg`).
    #[arg(long, value_name = "M_PER_DEG", allow_negative_numbers = true)]
    pub turn_penalty: Option<f64>,
    /// Print the plan JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Quiet: no progress messages, no table, no summary line (`--json`
    /// still prints the plan).
    #[arg(long, short)]
    pub quiet: bool,
    /// Every column of the table (default: the columns that fit 100
    /// characters).
    #[arg(long)]
    pub wide: bool,
    /// Which cycle model costs the legs: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
}

/// Runs `route`.
pub fn run(a: &RouteArgs) -> Result<(), CliError> {
    a.out.check()?;
    // A NetCDF field is read over the lattice's area, not only the track,
    // so the route can go round what lies on the track.
    let loaded = load_mission(&a.mission, WaterUse::Route)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    // Every output is checked before the work and all are committed
    // together at the end (or none changes).
    let mut outs = Outputs::new();
    outs.input(&a.mission);
    for f in &loaded.files {
        outs.input(f);
    }
    let ids = a.out.reserve(&mut outs, Some(&a.track))?;
    let file = a.mission.display().to_string();
    let req = RouteRequest {
        model: a.model.into(),
        resolution_km: a.resolution_km,
        headings: a.headings,
        objective: match a.objective {
            ObjectiveArg::Energy => RouteObjective::Energy,
            ObjectiveArg::Time => RouteObjective::Time,
        },
        turn_penalty_m_per_deg: a.turn_penalty,
        mission_file: file.clone(),
    };
    let say = |m: &str| {
        if !a.quiet {
            eprintln!("{m}");
        }
    };
    let r = route(&loaded, &req, &say)?;
    let text = r
        .doc
        .to_text()
        .map_err(|e| CliError::Output(e.to_string()))?;
    let json = serde_json::to_value(&r.doc).map_err(|e| CliError::Output(e.to_string()))?;
    let want = PlanFiles {
        geojson: a.track.geojson.is_some(),
        kml: a.track.kml.is_some(),
        gpx: a.track.gpx.is_some(),
        plot: a.out.plot.clone(),
        report: a.out.report.clone(),
        mission_file: file.clone(),
    };
    let mut files = vec![("--output", text.as_bytes().to_vec())];
    for (kind, bytes) in route_files(&want, &r, &loaded, &json)? {
        files.push((super::plan_file_flag(kind), bytes));
    }
    for (flag, bytes) in files {
        ids.put(&mut outs, flag, &bytes)?;
    }
    outs.commit()?;
    if a.json {
        print_stdout(&text)?;
    } else if !a.quiet {
        print_stdout(
            &(plan_table(&r.plan, &loaded.vehicle.name, a.wide)
                + &summary(&r.plan, &r.straight, &r.routed)
                + &fixed_summary(&r.plan, &r.fixed)
                + &r.doc
                    .ensemble
                    .as_ref()
                    .map(|e| e.table_lines())
                    .unwrap_or_default()),
        )?;
    }
    a.out.say_wrote(a.quiet, Some(&a.track));
    Ok(status_result(r.plan.status, r.plan.reason.as_deref())?)
}

/// The lines under the plan table: the straight legs and the saving.
fn summary(plan: &Plan, straight: &Plan, routed: &RoutedMission) -> String {
    let added = routed.waypoint_of.iter().filter(|w| w.is_none()).count();
    let mut o = format!(
        "route: {} legs, {} waypoints added; ",
        routed.mission.legs.len(),
        added
    );
    if straight.status == PlanStatus::Infeasible {
        o += &format!(
            "the straight legs cannot be flown ({})\n",
            straight.reason.clone().unwrap_or_default()
        );
        return o;
    }
    o + "straight legs " + &compared(straight, plan)
}

/// `E kJ, t h, d km` of a plan flown for comparison and, where the route
/// can be flown, what it saves against it; one line.
fn compared(other: &Plan, plan: &Plan) -> String {
    let mut o = format!(
        "{:.1} kJ, {:.1} h, {:.1} km",
        other.energy_j.unwrap_or(f64::NAN) / 1e3,
        other.time_s.unwrap_or(f64::NAN) / 3600.0,
        other.distance_m / 1e3
    );
    if plan.status != PlanStatus::Infeasible {
        o += &format!(
            "; the route saves {:.1}% energy, {:.1}% time",
            saving(other.energy_j, plan.energy_j).unwrap_or(0.0),
            saving(other.time_s, plan.time_s).unwrap_or(0.0)
        );
    }
    o + "\n"
}

/// The line under the summary: the fixed-depth least-time route and what
/// the route saves against it.
fn fixed_summary(plan: &Plan, fixed: &Result<(Plan, FixedDepthGlider), String>) -> String {
    let (f, g) = match fixed {
        Err(why) => return format!("fixed-depth least-time route (GGS2-style): none ({why})\n"),
        Ok(x) => x,
    };
    let head = format!(
        "fixed-depth least-time route (GGS2-style, {:.0} m at {:.2} m/s): ",
        g.depth_m, g.speed_mps
    );
    if f.status == PlanStatus::Infeasible {
        return head
            + &format!(
                "cannot be flown ({})\n",
                f.reason.clone().unwrap_or_default()
            );
    }
    head + &format!("{} legs, ", f.legs.len()) + &compared(f, plan)
}

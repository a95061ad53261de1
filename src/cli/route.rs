//! `glider-plan route MISSION`: the least-energy (or least-time) route
//! through the current field, as a normal plan, with the straight legs'
//! energy and the saving, and what a fixed-depth least-time (GGS2-style)
//! route would cost.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::args::PlanShowArgs;
use super::optimize::{PlanOutputs, Reserved};
use super::{CliError, ModelKind};
use crate::app::route::{RouteRequest, Routed, route, route_files, saving};
use crate::app::{LoadedMission, load_mission, status_result};
use crate::cli::table::plan_table;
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
    /// The plan's files (`-o`, `--plot`: the route coloured by energy per
    /// km, the straight legs dashed, the GGS2-style route, land, shoals,
    /// current arrows; `--report`, track files) and prints (`--json`,
    /// `--quiet`, `--wide`, `--agreement`).
    #[command(flatten)]
    pub show: PlanShowArgs,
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
    /// Which cycle model costs the legs: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
    /// An ensemble mission's share K of N (1 <= K <= N <= members): route
    /// only members K's own candidates (share 1 also the mean field's
    /// route and the straight legs), each flown in every member, and write
    /// the share report to -o for `glider-plan merge` (docs/sweeps.md).
    #[arg(long, value_name = "K/N")]
    pub members: Option<String>,
}

impl RouteArgs {
    /// The request, as a share report records it.
    pub(super) fn request(&self) -> RouteRequest {
        RouteRequest {
            model: self.model.into(),
            resolution_km: self.resolution_km,
            headings: self.headings,
            objective: match self.objective {
                ObjectiveArg::Energy => RouteObjective::Energy,
                ObjectiveArg::Time => RouteObjective::Time,
            },
            turn_penalty_m_per_deg: self.turn_penalty,
            mission_file: self.mission.display().to_string(),
        }
    }
}

/// Runs `route`.
pub fn run(a: &RouteArgs) -> Result<(), CliError> {
    a.show.out.check()?;
    // A NetCDF field is read over the lattice's area, not only the track,
    // so the route can go round what lies on the track.
    let loaded = load_mission(&a.mission, WaterUse::Route)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", a.mission.display());
    }
    let req = a.request();
    let say = |m: &str| {
        if !a.show.quiet {
            eprintln!("{m}");
        }
    };
    let o = a.show.outputs(&a.mission);
    if let Some(spec) = &a.members {
        let share = super::merge::share_of(&loaded, spec, &o)?;
        let command = crate::app::merge::route_command(&req);
        return super::merge::write_share(&o, &loaded, command, share, |s| {
            Ok(crate::app::route::route_share(&loaded, &req, &say, s)?)
        });
    }
    o.check_agreement(&loaded)?;
    // Every output is checked before the work and all are committed
    // together at the end (or none changes).
    let reserved = o.reserve(&loaded, &[])?;
    let r = route(&loaded, &req, &say)?;
    emit(&o, reserved, &loaded, &r)
}

/// Writes and prints a route as `route` does (`merge` too), and exits as
/// its plan's status says.
pub(super) fn emit(
    o: &PlanOutputs<'_>,
    reserved: Reserved,
    loaded: &LoadedMission,
    r: &Routed,
) -> Result<(), CliError> {
    let text = r
        .doc
        .to_text()
        .map_err(|e| CliError::Output(e.to_string()))?;
    let json = serde_json::to_value(&r.doc).map_err(|e| CliError::Output(e.to_string()))?;
    let files = route_files(&o.want(loaded)?, r, loaded, &json)?;
    o.finish(reserved, &text, files, || {
        plan_table(&r.plan, &loaded.vehicle.name, o.wide)
            + &summary(&r.plan, &r.straight, &r.routed)
            + &fixed_summary(&r.plan, &r.fixed)
            + &r.doc
                .ensemble
                .as_ref()
                .map(|e| e.table_lines())
                .unwrap_or_default()
    })?;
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

//! `glider-plan route MISSION`: the least-energy (or least-time) route
//! through the current field, as a normal plan, with the straight legs'
//! energy and the saving, and what a fixed-depth least-time (GGS2-style)
//! route would cost.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use serde_json::{Value, json};

use super::{CliError, ModelKind, check_range, print_stdout};
use crate::app::{LoadedMission, load_mission};
use crate::current::{Current, Ocean};
use crate::io::plan_out::{plan_json, plan_table};
use crate::io::plot::{check_figure_path, draw_bytes};
use crate::io::route_map::{RouteMap, Walls, route_figure};
use crate::io::route_out::{RouteGeo, route_geojson};
use crate::io::write::Outputs;
use crate::model::AnyCycleModel;
use crate::plan::route::{
    FixedDepthGlider, MARGIN_FRACTION, RouteError, RouteField, RouteObjective, RouteProblem,
    RouteSettings, RoutedMission, fixed_depth_time_route, fly_straight, fly_waypoints, plan_routed,
    route_mission,
};
use crate::plan::{
    Objective, Plan, PlanStatus, Position, RouteMode, SearchSettings, WaterUse, plan_mission,
};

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
    /// Write the plan as JSON here (atomically).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write the route as GeoJSON here (atomically).
    #[arg(long, value_name = "FILE")]
    pub geojson: Option<PathBuf>,
    /// Draw the route, the straight legs and the currents (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Lattice spacing, km (default: the field's grid spacing).
    #[arg(long, value_name = "K")]
    pub resolution_km: Option<f64>,
    /// Headings per lattice node: 16 or 32.
    #[arg(long, default_value_t = 16, value_name = "N")]
    pub headings: usize,
    /// What the route minimises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Energy)]
    pub objective: ObjectiveArg,
    /// Print the plan JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// No progress messages.
    #[arg(long, short)]
    pub quiet: bool,
    /// Which cycle model costs the legs: the paper's (final speeds) or depth-resolved.
    #[arg(long, value_enum, default_value_t = ModelKind::Paper)]
    pub model: ModelKind,
}

/// Runs `route`.
pub fn run(a: &RouteArgs) -> Result<(), CliError> {
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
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
    let out_plan = outs.reserve_opt("--output", a.output.as_deref())?;
    let out_geo = outs.reserve_opt("--geojson", a.geojson.as_deref())?;
    let out_plot = outs.reserve_opt("--plot", a.plot.as_deref())?;
    let model = AnyCycleModel::with_margins(
        a.model.into(),
        &loaded.vehicle,
        loaded.density.clone(),
        loaded.margins,
    )
    .map_err(|e| CliError::BadInput(format!("{}: vehicle: {e}", a.mission.display())))?;
    let resolution_m = a
        .resolution_km
        .map(|k| check_range("--resolution-km", k, 0.01, 1000.0).map(|k| k * 1e3))
        .transpose()?;
    if a.headings != 16 && a.headings != 32 {
        return Err(CliError::BadInput(format!(
            "--headings {}: the lattice has 16 or 32 headings",
            a.headings
        )));
    }
    let st = RouteSettings {
        resolution_m,
        headings: a.headings,
        // The lattice's walls keep the clearance the legs keep.
        altitude_m: loaded.mission.ocean.altitude_m,
        objective: match a.objective {
            ObjectiveArg::Energy => RouteObjective::Energy,
            ObjectiveArg::Time => RouteObjective::Time,
        },
        ..RouteSettings::default()
    };
    let problem = RouteProblem::of_mission(&model, &loaded.mission);
    let say = |m: &str| {
        if !a.quiet {
            eprintln!("{m}");
        }
    };
    say("route: searching the lattice");
    let routed = route_mission(&problem, loaded.mission.route == RouteMode::Free, &st).map_err(
        |e| match e {
            RouteError::Lattice(m) => CliError::BadInput(format!("{}: {m}", a.mission.display())),
            e @ RouteError::TooLarge { .. } => CliError::BadInput(match a.resolution_km {
                Some(k) => format!("--resolution-km {k}: {e}"),
                None => format!("{}: {e} (with --resolution-km)", a.mission.display()),
            }),
            e @ RouteError::NoRoute { .. } => CliError::Infeasible(e.to_string()),
        },
    )?;
    say("route: flying the straight legs for comparison");
    let straight = fly_straight(&problem, &st).map_err(|e| CliError::BadInput(e.to_string()))?;
    let (mut plan, straight_plan) = plans(&model, &loaded, &routed, &straight, &st)?;
    // The loader's warnings (assumed units, a start past the forecast)
    // first, as `optimize` puts them.
    plan.warnings.splice(0..0, loaded.warnings.iter().cloned());
    say("route: a fixed-depth least-time (GGS2-style) route for comparison");
    let fixed_routed = fixed_depth_route(&problem, &loaded, &straight, &st);
    let fixed = match &fixed_routed {
        Ok((r, glider)) => Ok((plan_of(&model, &loaded, r, &st)?, *glider)),
        Err(e) => Err(e.clone()),
    };
    let text = plan_text(&plan, &straight_plan, &fixed, &routed, &loaded, a)?;
    if let Some(id) = out_plan {
        outs.put(id, text.as_bytes())?;
    }
    if let Some(id) = out_geo {
        let names = vec![String::new(); plan.legs.len() + 1];
        let route = RouteGeo::new(&plan, &names, loaded.mission.origin)
            .map_err(|e| CliError::BadInput(format!("{}: {e}", a.mission.display())))?;
        let g = serde_json::to_string_pretty(&route_geojson(&route))
            .map_err(|e| CliError::Output(e.to_string()))?;
        outs.put(id, (g + "\n").as_bytes())?;
    }
    if let (Some(id), Some(p)) = (out_plot, &a.plot) {
        let fixed = fixed_routed.as_ref().ok();
        outs.put(id, &plot(&loaded, &routed, fixed, p)?)?;
    }
    outs.commit()?;
    if a.json {
        print_stdout(&text)?;
    } else {
        print_stdout(
            &(plan_table(&plan, &loaded.vehicle.name)
                + &summary(&plan, &straight_plan, &routed)
                + &fixed_summary(&plan, &fixed)),
        )?;
    }
    match plan.status {
        PlanStatus::Optimal => Ok(()),
        _ => Err(CliError::Infeasible(format!(
            "plan status {}: {}",
            plan.status.name(),
            plan.reason.clone().unwrap_or_default()
        ))),
    }
}

/// The route's plan and the straight legs' plan: flown at the settings the
/// leg cost chose, or (a deadline or battery with the energy objective)
/// allocated by `plan_mission` on the routed legs and on the mission's own.
fn plans(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    routed: &RoutedMission,
    straight: &RoutedMission,
    st: &RouteSettings,
) -> Result<(Plan, Plan), CliError> {
    let straight = if allocates(loaded, st) {
        plan_of_mission(model, &loaded.mission)?
    } else {
        plan_routed(model, straight)
    };
    Ok((plan_of(model, loaded, routed, st)?, straight))
}

/// Whether plans are allocated by `plan_mission` (a deadline or a battery
/// with the energy objective) rather than flown at the leg cost's settings.
fn allocates(loaded: &LoadedMission, st: &RouteSettings) -> bool {
    !matches!(loaded.mission.objective, Objective::Energy) && st.objective == RouteObjective::Energy
}

/// One routed mission's plan, as [`plans`] makes it.
fn plan_of(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    r: &RoutedMission,
    st: &RouteSettings,
) -> Result<Plan, CliError> {
    if allocates(loaded, st) {
        return plan_of_mission(model, &r.mission);
    }
    Ok(plan_routed(model, r))
}

fn plan_of_mission(model: &AnyCycleModel, m: &crate::plan::Mission) -> Result<Plan, CliError> {
    plan_mission(model, m, &SearchSettings::default(), &|| {})
        .map_err(|e| CliError::Output(format!("allocation failed: {e}")))
}

/// The route a fixed-depth, least-time planner (GGS2-style) would give:
/// A* on travel time over the depth-averaged current to the mission's
/// baseline dive depth at the baseline's horizontal speed, on the lattice
/// glider-plan's route uses, for each pair it routes (leaving when the
/// straight legs do); its waypoints then flown by the same leg cost as the
/// straight legs. `Err` says why there is none.
fn fixed_depth_route(
    problem: &RouteProblem<'_, AnyCycleModel, Ocean>,
    loaded: &LoadedMission,
    straight: &RoutedMission,
    st: &RouteSettings,
) -> Result<(RoutedMission, FixedDepthGlider), String> {
    let m = &loaded.mission;
    let b = &m.baseline;
    let glider = FixedDepthGlider {
        least_depth_m: m.bounds.depth_m.0,
        depth_m: b.depth_m.min(m.bounds.depth_m.1),
        speed_mps: b.descent.speed_mps * b.descent.gamma_rad.cos(),
    };
    let (Some(first), Some(last)) = (m.legs.first(), m.legs.last()) else {
        return Err("the mission has no legs".into());
    };
    let t0 = m.start_s.unwrap_or(0.0);
    let pairs: Vec<(Position, Position, f64, f64)> = if loaded.mission.route == RouteMode::Free {
        let cap = loaded
            .mission
            .leg_caps_m
            .iter()
            .copied()
            .fold(0.0, f64::max);
        vec![(first.start, last.end, cap, t0)]
    } else {
        m.legs
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let cap = loaded
                    .mission
                    .leg_caps_m
                    .get(k)
                    .copied()
                    .unwrap_or(l.depth_cap_m);
                (
                    l.start,
                    l.end,
                    cap,
                    straight.depart_s.get(k).copied().unwrap_or(t0),
                )
            })
            .collect()
    };
    let mut waypoints = vec![first.start];
    let mut caps = Vec::new();
    for (from, to, cap, t) in pairs {
        let path = fixed_depth_time_route(problem.field, from, to, &glider, t, st)
            .map_err(|e| e.to_string())?;
        // The lattice's end nodes stand for the exact waypoints.
        let inner = &path[1..path.len().saturating_sub(1).max(1)];
        waypoints.extend_from_slice(inner);
        waypoints.push(to);
        caps.extend(std::iter::repeat_n(cap, inner.len() + 1));
    }
    let flown = fly_waypoints(problem, &waypoints, &caps, st).map_err(|e| e.to_string())?;
    Ok((flown, glider))
}

fn saving(straight: Option<f64>, route: Option<f64>) -> Option<f64> {
    let (s, r) = (straight?, route?);
    (s > 0.0).then(|| 100.0 * (s - r) / s)
}

/// The plan JSON with a `route` object: the straight legs and the saving,
/// the routed waypoints and what the search did.
fn plan_text(
    plan: &Plan,
    straight: &Plan,
    fixed: &Result<(Plan, FixedDepthGlider), String>,
    routed: &RoutedMission,
    loaded: &LoadedMission,
    a: &RouteArgs,
) -> Result<String, CliError> {
    let mut json = plan_json(plan, &loaded.vehicle.name, a.model.name());
    // Which forecast the route was searched in: the files, the box and
    // the time steps read, as `optimize` states it.
    json["current_source"] = loaded.current_source.clone();
    let waypoints: Vec<Value> = routed
        .mission
        .legs
        .iter()
        .map(|l| l.start)
        .chain(routed.mission.legs.last().map(|l| l.end))
        .zip(&routed.waypoint_of)
        .map(|(p, of)| {
            let name = of
                .and_then(|k| loaded.mission.waypoint_names.get(k))
                .filter(|n| !n.is_empty());
            let mut v = match p {
                Position::LatLon { lat_deg, lon_deg } => json!({"lat": lat_deg, "lon": lon_deg}),
                Position::Local { x_m, y_m } => json!({"x_m": x_m, "y_m": y_m}),
            };
            v["name"] = json!(name);
            v["mission_waypoint"] = json!(of);
            v
        })
        .collect();
    let searches: Vec<Value> = routed
        .pairs
        .iter()
        .map(|r| {
            let s = &r.stats;
            json!({
                "lattice_rows": s.rows,
                "lattice_cols": s.cols,
                "spacing_m": [s.spacing_m.0, s.spacing_m.1],
                "walls": s.walls,
                "nodes_expanded": s.expanded,
                "edges_costed": s.edges_costed,
                "lattice_edges": s.lattice_edges,
                "legs": r.route.waypoints.len() - 1,
                "table_cost": s.table_cost,
                "lattice_cost": s.lattice_cost,
                "route_cost": s.route_cost,
                "heuristic_per_m": s.lower_bound_per_m,
                "smoothed": s.smoothed,
            })
        })
        .collect();
    json["route"] = json!({
        "objective": match a.objective { ObjectiveArg::Energy => "energy", ObjectiveArg::Time => "time" },
        "free": loaded.mission.route == RouteMode::Free,
        "headings": a.headings,
        "waypoints": waypoints,
        "straight": {
            "status": straight.status.name(),
            "energy_j": straight.energy_j,
            "time_s": straight.time_s,
            "distance_m": straight.distance_m,
        },
        "energy_saving_percent": saving(straight.energy_j, plan.energy_j),
        "time_saving_percent": saving(straight.time_s, plan.time_s),
        "fixed_depth": match fixed {
            Ok((f, g)) => json!({
                "planner": "least time at one dive depth and one speed (GGS2-style), flown by the same leg cost",
                "depth_m": g.depth_m,
                "speed_mps": g.speed_mps,
                "status": f.status.name(),
                "legs": f.legs.len(),
                "energy_j": f.energy_j,
                "time_s": f.time_s,
                "distance_m": f.distance_m,
                "energy_saving_percent": saving(f.energy_j, plan.energy_j),
                "time_saving_percent": saving(f.time_s, plan.time_s),
            }),
            Err(why) => json!({"status": "none", "reason": why}),
        },
        "searches": searches,
    });
    Ok(serde_json::to_string_pretty(&json).map_err(|e| CliError::Output(e.to_string()))? + "\n")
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

/// The route map: land and water too shallow to dive on a 100-cell grid
/// along the longer side of the routes' box, arrows of the depth-averaged
/// current (to the deepest allowed dive, or the clearance above the floor
/// where the water is shallower; at the start) 25 along the longer side.
fn plot(
    loaded: &LoadedMission,
    routed: &RoutedMission,
    fixed: Option<&(RoutedMission, FixedDepthGlider)>,
    path: &std::path::Path,
) -> Result<Vec<u8>, CliError> {
    let m = &loaded.mission;
    let track = |legs: &[crate::plan::Leg]| -> Vec<Position> {
        let mut pts: Vec<Position> = legs.iter().map(|l| l.start).collect();
        pts.extend(legs.last().map(|l| l.end));
        pts
    };
    let straight = track(&m.legs);
    let route = track(&routed.mission.legs);
    let fixed_track = fixed.map_or_else(Vec::new, |(r, _)| track(&r.mission.legs));
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in straight.iter().chain(&route).chain(&fixed_track) {
        let (a, b) = p.coords();
        lo = (lo.0.min(a), lo.1.min(b));
        hi = (hi.0.max(a), hi.1.max(b));
    }
    // Metres per frame unit on each axis, so the box can be made squarer.
    let unit = match straight[0] {
        Position::LatLon { lat_deg, .. } => {
            let m = crate::plan::route::lattice::metres_per_degree();
            (m, m * lat_deg.to_radians().cos().max(0.05))
        }
        Position::Local { .. } => (1.0, 1.0),
    };
    let (w0, w1) = ((hi.0 - lo.0) * unit.0, (hi.1 - lo.1) * unit.1);
    let side = 0.5 * w0.max(w1).max(1.0);
    // Pad each side by a tenth, and the narrow axis up to half the wide one.
    let pad = |w: f64, u: f64| (0.1 * w).max(0.5 * (side - w)).max(0.0) / u;
    let (p0, p1) = (pad(w0, unit.0), pad(w1, unit.1));
    let track = (lo, hi);
    let (mut lo, mut hi) = ((lo.0 - p0, lo.1 - p1), (hi.0 + p0, hi.1 + p1));
    let depth = m.bounds.depth_m.1;
    let t = m.start_s.unwrap_or(0.0);
    let make = |a: f64, b: f64| match straight[0] {
        Position::LatLon { .. } => Position::LatLon {
            lat_deg: a,
            lon_deg: b,
        },
        Position::Local { .. } => Position::Local { x_m: a, y_m: b },
    };
    let ocean = &*loaded.mission.ocean;
    let least_m = m.bounds.depth_m.0 + loaded.mission.ocean.altitude_m;
    // The map shows the field as far as the route search's lattice
    // reaches (its default margin beyond the tracks), so land and shoals
    // the search went around are drawn whole, not cut at the tracks' box;
    // a field larger than that (a basin-wide grid) is not drawn whole.
    let extent = RouteField::extent(ocean);
    if let Some(((a0, a1), (b0, b1))) = extent {
        let reach = MARGIN_FRACTION * w0.max(w1);
        let (r0, r1) = (reach / unit.0, reach / unit.1);
        let (t_lo, t_hi) = track;
        let (c0, c1) = (a0.max(t_lo.0 - r0), a1.min(t_hi.0 + r0));
        let (d0, d1) = (b0.max(t_lo.1 - r1), b1.min(t_hi.1 + r1));
        (lo, hi) = ((c0.min(lo.0), d0.min(lo.1)), (c1.max(hi.0), d1.max(hi.1)));
    }
    // Cells: square in metres, 100 along the longer side.
    let cell_m = ((hi.0 - lo.0) * unit.0).max((hi.1 - lo.1) * unit.1) / 100.0;
    let cell = (cell_m / unit.0, cell_m / unit.1);
    let inside = |a: f64, b: f64| {
        extent.is_none_or(|((a0, a1), (b0, b1))| a >= a0 && a <= a1 && b >= b0 && b <= b1)
    };
    let (mut land, mut shallow) = (Vec::new(), Vec::new());
    let n = |w: f64, c: f64| ((w / c).ceil() as usize).max(1);
    for i in 0..n(hi.0 - lo.0, cell.0) {
        for j in 0..n(hi.1 - lo.1, cell.1) {
            let (a, b) = (
                lo.0 + (i as f64 + 0.5) * cell.0,
                lo.1 + (j as f64 + 0.5) * cell.1,
            );
            let p = make(a, b);
            if !inside(a, b) {
                continue;
            }
            match (ocean.local(&p), ocean.water_depth_m(&p)) {
                (None, _) => land.push(p),
                (Some(_), Some(d)) if d < least_m => shallow.push(p),
                _ => {}
            }
        }
    }
    let mut arrows: Vec<(Position, Current)> = Vec::new();
    // Arrows 25 along the longer side, as far apart on the shorter.
    let step_m = cell_m * 100.0 / 24.0;
    let count = |w: f64, u: f64| ((w * u / step_m).round() as usize).max(1);
    let (k0, k1) = (count(hi.0 - lo.0, unit.0), count(hi.1 - lo.1, unit.1));
    for i in 0..=k0 {
        for j in 0..=k1 {
            let a = lo.0 + (hi.0 - lo.0) * i as f64 / k0 as f64;
            let b = lo.1 + (hi.1 - lo.1) * j as f64 / k1 as f64;
            let p = make(a, b);
            let water = ocean.water_depth_m(&p).unwrap_or(f64::INFINITY);
            if let Some(l) = ocean.local(&p)
                && water >= least_m
            {
                let dive = depth.min(water - loaded.mission.ocean.altitude_m);
                arrows.push((p, l.dac_at(dive, t)));
            }
        }
    }
    let fig = route_figure(&RouteMap {
        title: format!("{}: route and straight legs", m.name),
        straight: &straight,
        route: &route,
        fixed_depth: &fixed_track,
        fixed_depth_label: fixed.map_or_else(String::new, |(_, g)| {
            format!(
                "fixed-depth least-time route (GGS2-style, {:.0} m)",
                g.depth_m
            )
        }),
        arrows: &arrows,
        arrow_label: format!("depth-averaged current to {depth:.0} m or the floor, at the start"),
        walls: Walls {
            land: &land,
            shallow: &shallow,
            cell,
        },
    });
    draw_bytes(&fig, path).map_err(CliError::from)
}

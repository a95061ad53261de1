//! The comparisons of docs/routing.md: on synthetic fields with a known
//! answer, (a) the straight leg, (b) a GGS2-style route (time-optimal A*
//! over the depth-averaged current of one fixed dive depth at one fixed
//! speed) and (c) glider-plan's route, each re-flown by the same leg cost
//! (every leg at its least-energy setting). Prints the Markdown tables:
//! the synthetic fields, then missions/netcdf-route.json over its NetCDF
//! forecast fixture.
//!
//! Run: `cargo run --example route_comparison [synthetic|netcdf]`

use glider_plan::app::load_mission;
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
use glider_plan::plan::route::synthetic::{self, Synthetic};
use glider_plan::plan::route::*;
use glider_plan::plan::{Mission, Objective, Plan, PlanStatus, Position, SearchBounds};
use glider_plan::plan::{RouteMode, WaterUse};

const LENGTH_M: f64 = 60_000.0;
/// GGS2-style planning: dives to 1000 m at 0.3 m/s through the water.
const GGS2_DEPTH_M: f64 = 1000.0;
const GGS2_SPEED_MPS: f64 = 0.3;

fn mission(s: &Synthetic) -> Mission {
    let a = Position::Local { x_m: 0.0, y_m: 0.0 };
    let b = Position::Local {
        x_m: 0.0,
        y_m: LENGTH_M,
    };
    Mission {
        name: s.name.clone(),
        legs: vec![s.ocean().leg(0, a, b, 1000.0, 0.0).expect("field covers")],
        cond: CycleConditions {
            current_down_mps: 0.0,
            t_add_s: 600.0,
            t_com_s: 300.0,
        },
        bounds: SearchBounds {
            speed_mps: (0.1, 0.8),
            gamma_rad: (15f64.to_radians(), 45f64.to_radians()),
            depth_m: (50.0, 1000.0),
        },
        symmetric: false,
        objective: Objective::Energy,
        baseline: CycleSetting::symmetric(0.35, 25.0, 1000.0),
        start_s: None,
        ocean: Default::default(),
        leg_caps_m: Default::default(),
        route: Default::default(),
        origin: Default::default(),
        waypoint_names: Default::default(),
        zones: Default::default(),
    }
}

/// The GGS2-style route's waypoints: A* on travel time at one depth and
/// speed; its lattice nodes are the waypoints.
fn ggs2(s: &Synthetic, m: &Mission, st: &RouteSettings) -> Vec<Position> {
    let (a, b) = (m.legs[0].start, m.legs[0].end);
    let glider = FixedDepthGlider {
        least_depth_m: m.bounds.depth_m.0,
        depth_m: GGS2_DEPTH_M,
        speed_mps: GGS2_SPEED_MPS,
    };
    fixed_depth_time_route(&s.ocean(), a, b, &glider, 0.0, st).expect("GGS2-style path")
}

fn cell(p: &Plan) -> String {
    if p.status == PlanStatus::Infeasible {
        return "infeasible".into();
    }
    format!(
        "{:.1} kJ, {:.1} h",
        p.energy_j.unwrap() / 1e3,
        p.time_s.unwrap() / 3600.0
    )
}

fn main() {
    // `synthetic` or `netcdf` runs one table; no argument runs both.
    let which = std::env::args().nth(1).unwrap_or_default();
    if which != "netcdf" {
        synthetic_table();
    }
    if which != "synthetic" {
        netcdf_table();
    }
}

/// Signed percentage of `b` over `a`'s energy, or "-" if either is infeasible.
fn pct(a: &Plan, b: &Plan) -> String {
    pct_of(a, b, RouteObjective::Energy)
}

/// The five synthetic fields: a 60 km route due east.
fn synthetic_table() {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let st = RouteSettings {
        resolution_m: Some(2_000.0),
        margin_m: Some(24_000.0),
        ..RouteSettings::default()
    };
    let fields = [
        synthetic::jet_across(LENGTH_M, 0.45),
        synthetic::eddy(LENGTH_M, 0.3, 0.0),
        synthetic::deep_counter_current(LENGTH_M),
        synthetic::sea_mount(LENGTH_M),
        synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0),
    ];
    println!(
        "| field | (a) straight leg | (b) GGS2-style ({GGS2_DEPTH_M:.0} m, {GGS2_SPEED_MPS} m/s, least time) | (c) glider-plan route | (c) vs (a) | (c) vs (b) | legs (c) | lattice -> route, J |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for s in &fields {
        let m = mission(s);
        let ocean = s.ocean();
        let p = RouteProblem {
            model: &ecm,
            field: &ocean,
            mission: &m,
            leg_caps_m: Some(&[1000.0]),
        };
        let straight = plan_routed(&ecm, &fly_straight(&p, &st).unwrap());
        let g_wp = ggs2(s, &m, &st);
        let caps: Vec<f64> = vec![1000.0; g_wp.len() - 1];
        let g = plan_routed(&ecm, &fly_waypoints(&p, &g_wp, &caps, &st).unwrap());
        let r = route_mission(&p, true, &st).unwrap();
        let route = plan_routed(&ecm, &r);
        let st_r = &r.pairs[0].stats;
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.0} -> {:.0} |",
            s.name,
            cell(&straight),
            cell(&g),
            cell(&route),
            pct(&straight, &route),
            pct(&g, &route),
            r.mission.legs.len(),
            st_r.lattice_cost,
            st_r.route_cost
        );
    }
}

/// Signed percentage of `b` over `a` in energy (or time), or "-" if
/// either is infeasible.
fn pct_of(a: &Plan, b: &Plan, objective: RouteObjective) -> String {
    if a.status == PlanStatus::Infeasible || b.status == PlanStatus::Infeasible {
        return "-".to_string();
    }
    let f = |p: &Plan| match objective {
        RouteObjective::Energy => p.energy_j.unwrap(),
        RouteObjective::Time => p.time_s.unwrap(),
    };
    format!("{:+.1}%", 100.0 * (f(b) - f(a)) / f(a))
}

/// missions/netcdf-route.json over its NetCDF fixture, at `glider-plan
/// route`'s default settings (so (c) is what the command prints, and with
/// `--objective time` the second row); the GGS2-style route dives to the
/// mission's deepest allowed depth. Each row flies all three routes by the
/// leg cost of its objective (least energy, or least time).
fn netcdf_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/netcdf-route.json");
    let loaded = load_mission(&path, WaterUse::Route).expect("the mission loads");
    let ecm = Ecm::with_margins(&loaded.vehicle, loaded.density.clone(), loaded.margins).unwrap();
    let m = &loaded.mission;
    let p = RouteProblem::of_mission(&ecm, m);
    let depth_m = m.bounds.depth_m.1;
    let (a, b) = (m.legs[0].start, m.legs[m.legs.len() - 1].end);
    let glider = FixedDepthGlider {
        least_depth_m: m.bounds.depth_m.0,
        depth_m,
        speed_mps: GGS2_SPEED_MPS,
    };
    let g_wp = fixed_depth_time_route(
        &*m.ocean,
        a,
        b,
        &glider,
        m.start_s.unwrap_or(0.0),
        &RouteSettings::default(),
    )
    .expect("GGS2-style path");
    println!();
    println!(
        "| field | flown for least | (a) straight leg | (b) GGS2-style ({depth_m:.0} m, {GGS2_SPEED_MPS} m/s, least time) | (c) glider-plan route | (c) vs (a) | (c) vs (b) | legs (b) | legs (c) | lattice -> route |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for objective in [RouteObjective::Energy, RouteObjective::Time] {
        let st = RouteSettings {
            altitude_m: loaded.mission.ocean.altitude_m,
            objective,
            ..RouteSettings::default()
        };
        let straight = plan_routed(&ecm, &fly_straight(&p, &st).unwrap());
        let caps = vec![depth_m; g_wp.len() - 1];
        let g = plan_routed(&ecm, &fly_waypoints(&p, &g_wp, &caps, &st).unwrap());
        let r = route_mission(&p, loaded.mission.route == RouteMode::Free, &st).unwrap();
        let route = plan_routed(&ecm, &r);
        let s = &r.pairs[0].stats;
        let (name, unit, k) = match objective {
            RouteObjective::Energy => ("energy", "J", 1.0),
            RouteObjective::Time => ("time", "h", 1.0 / 3600.0),
        };
        println!(
            "| {} ({} x {} lattice at {:.2} km) | {name} | {} | {} | {} | {} | {} | {} | {} | {:.1} -> {:.1} {unit} |",
            m.name,
            s.rows,
            s.cols,
            s.spacing_m.0 / 1e3,
            cell(&straight),
            cell(&g),
            cell(&route),
            pct_of(&straight, &route, objective),
            pct_of(&g, &route, objective),
            g_wp.len() - 1,
            r.mission.legs.len(),
            s.lattice_cost * k,
            s.route_cost * k
        );
    }
}

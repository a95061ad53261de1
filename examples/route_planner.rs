//! Embedding the route planner: route a mission through its current field
//! with `plan::route`, and compare the energy with the straight legs, both
//! flown by the same leg cost, as `glider-plan route` does (the same route,
//! straight legs and saving for a least-energy mission).
//!
//! Run: `cargo run --release --example route_planner -- missions/counter-current-grid.json`

use std::path::PathBuf;

use glider_plan::app::load_mission;
use glider_plan::model::Ecm;
use glider_plan::plan::route::{
    RouteProblem, RouteSettings, fly_straight, plan_routed, route_mission,
};
use glider_plan::plan::{Mission, Objective, RouteMode, SearchSettings, WaterUse, plan_mission};

fn main() {
    let path = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "missions/counter-current-grid.json".into()),
    );
    // A NetCDF field is read over the lattice's area, not only the track.
    let loaded = match load_mission(&path, WaterUse::Route) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let ecm = Ecm::with_margins(&loaded.vehicle, loaded.density.clone(), loaded.margins)
        .expect("validated vehicle");
    // The mission in its own water (field and sea floor): land and
    // shallow water are walls.
    let problem = RouteProblem::of_mission(&ecm, &loaded.mission);
    // Waypoint to waypoint, or start to goal only where the mission says
    // `"route": "free"`, as `glider-plan route` routes it.
    let st = RouteSettings {
        altitude_m: loaded.mission.ocean.altitude_m,
        ..RouteSettings::default()
    };
    let routed = match route_mission(&problem, loaded.mission.route == RouteMode::Free, &st) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(3);
        }
    };
    // Least energy: both flown at the leg cost's settings. A deadline or a
    // battery: both allocated by the planner, on the routed legs and on the
    // mission's own (what the command does too).
    let (plan, straight) = if matches!(loaded.mission.objective, Objective::Energy) {
        let straight = fly_straight(&problem, &st).expect("the straight legs fly");
        (plan_routed(&ecm, &routed), plan_routed(&ecm, &straight))
    } else {
        let ss = SearchSettings::default();
        let plan = |m: &Mission| plan_mission(&ecm, m, &ss, &|| {}).expect("allocation");
        (plan(&routed.mission), plan(&loaded.mission))
    };
    for pair in &routed.pairs {
        let s = &pair.stats;
        println!(
            "lattice {}x{} ({:.1} x {:.1} km cells), {} nodes expanded, {} edge costs, {} lattice edges -> {} legs",
            s.rows,
            s.cols,
            s.spacing_m.0 / 1e3,
            s.spacing_m.1 / 1e3,
            s.expanded,
            s.edges_costed,
            s.lattice_edges,
            pair.route.waypoints.len() - 1
        );
    }
    for l in &routed.mission.legs {
        let (a, b) = l.end.coords();
        println!("  waypoint {a:10.5} {b:10.5}");
    }
    println!(
        "route {:.1} kJ, {:.1} h; straight legs {:.1} kJ, {:.1} h: the route saves {:.1}%",
        plan.energy_j.unwrap() / 1e3,
        plan.time_s.unwrap() / 3600.0,
        straight.energy_j.unwrap() / 1e3,
        straight.time_s.unwrap() / 3600.0,
        100.0 * (straight.energy_j.unwrap() - plan.energy_j.unwrap()) / straight.energy_j.unwrap()
    );
}

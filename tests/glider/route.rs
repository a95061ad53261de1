//! Route search: exactness against exhaustive search, the leg cost
//! re-flown, smoothing, determinism and the physics of synthetic fields.

use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
use glider_plan::plan::WaterUse;
use glider_plan::plan::route::synthetic::{self, Synthetic};
use glider_plan::plan::route::*;
use glider_plan::plan::{
    Mission, Objective, PlanStatus, Position, SearchBounds, SearchSettings, fly_leg, plan_mission,
};

pub(super) const LENGTH_M: f64 = 60_000.0;

pub(super) fn ecm() -> Ecm {
    Ecm::new(&Vehicle::petrel_ii()).unwrap()
}

fn local(x: f64, y: f64) -> Position {
    Position::Local { x_m: x, y_m: y }
}

fn bounds(max_depth_m: f64) -> SearchBounds {
    SearchBounds {
        speed_mps: (0.1, 0.8),
        gamma_rad: (15f64.to_radians(), 45f64.to_radians()),
        depth_m: (50.0, max_depth_m),
    }
}

pub(super) fn mission(s: &Synthetic, max_depth_m: f64) -> Mission {
    let leg = s
        .ocean()
        .leg(0, local(0.0, 0.0), local(0.0, LENGTH_M), max_depth_m, 0.0)
        .unwrap();
    Mission {
        name: s.name.clone(),
        legs: vec![leg],
        cond: CycleConditions {
            current_down_mps: 0.0,
            t_add_s: 600.0,
            t_com_s: 300.0,
        },
        bounds: bounds(max_depth_m),
        symmetric: false,
        objective: Objective::Energy,
        baseline: CycleSetting::symmetric(0.35, 25.0, max_depth_m),
        start_s: None,
        ocean: Default::default(),
        leg_caps_m: Default::default(),
        route: Default::default(),
        origin: Default::default(),
        waypoint_names: Default::default(),
        zones: Default::default(),
    }
}

/// Light settings so debug-build tests stay quick.
pub(super) fn settings(resolution_m: f64) -> RouteSettings {
    RouteSettings {
        resolution_m: Some(resolution_m),
        margin_m: Some(20_000.0),
        table_step_mps: 0.02,
        table_grid: SearchSettings {
            grid_speed: 12,
            grid_gamma: 12,
            grid_depth: 8,
            ..SearchSettings::default()
        },
        leg_search: LIGHT_SEARCH,
        // The same light optimiser for the legs flown as given, so the
        // comparisons run fast in the test profile.
        flight_search: LIGHT_SEARCH,
        ..RouteSettings::default()
    }
}

/// A light leg optimiser for tests.
const LIGHT_SEARCH: SearchSettings = SearchSettings {
    grid_speed: 10,
    grid_gamma: 10,
    grid_depth: 8,
    starts: 1,
    max_iters: 60,
    rounds: 1,
};

/// The lattice, graph, currents and table cost of a field's route.
pub(super) struct Setup {
    pub(super) graph: RouteGraph,
    pub(super) currents: NodeCurrents,
    pub(super) table: CostTable,
    pub(super) start: usize,
    pub(super) goal: usize,
}

pub(super) fn setup(
    syn: &Synthetic,
    m: &Mission,
    st: &RouteSettings,
    objective: RouteObjective,
) -> Setup {
    let field = &syn.ocean();
    let (a, b) = (local(0.0, 0.0), local(0.0, LENGTH_M));
    let lat = Lattice::between(
        &a,
        &b,
        st.resolution_m.unwrap(),
        st.margin_m.unwrap(),
        16,
        field.extent(),
    )
    .unwrap();
    let depth = (0..lat.len())
        .map(|n| {
            let p = lat.position(n);
            field
                .local(&p)
                .map(|_| field.water_depth_m(&p).unwrap_or(f64::INFINITY))
        })
        .collect();
    let graph = RouteGraph::new(lat, depth, m.bounds.depth_m, st.altitude_m);
    let depths: Vec<f64> = (0..st.table_grid.grid_depth)
        .map(|i| {
            50.0 + (m.bounds.depth_m.1 - 50.0) * i as f64 / (st.table_grid.grid_depth - 1) as f64
        })
        .collect();
    let currents = NodeCurrents::new(field, &graph.lattice, &graph.water, &depths).unwrap();
    let table = CostTable::new(
        &ecm(),
        &m.cond,
        &m.bounds,
        false,
        objective,
        &st.table_grid,
        &currents.max_speed_mps,
        st.table_step_mps,
    );
    let start = graph.lattice.node_at(&a).unwrap();
    let goal = graph.lattice.node_at(&b).unwrap();
    Setup {
        graph,
        currents,
        table,
        start,
        goal,
    }
}

/// Every open edge of the lattice as the search queries it, leaving at 0 s.
pub(super) fn open_edges(s: &Setup) -> Vec<EdgeQuery> {
    let lat = &s.graph.lattice;
    let mut out = Vec::new();
    for n in 0..lat.len() {
        for m in 0..lat.moves.len() {
            let (Some(cap), Some(nb)) = (s.graph.edge_cap_m(n, m), lat.neighbour(n, m)) else {
                continue;
            };
            let (length_m, bearing_rad) = s.graph.edge_geometry(n, m);
            out.push(EdgeQuery {
                from: n,
                to: nb,
                from_pos: lat.position(n),
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: 0.0,
            });
        }
    }
    out
}

/// Exhaustive label-correcting search (Bellman-Ford to a fixed point) over
/// every edge of the lattice: the least cost to the goal, independent of
/// the search under test. Steady edge costs only.
fn exhaustive(s: &Setup, cost: &dyn EdgeCost) -> f64 {
    let lat = &s.graph.lattice;
    let mut best = vec![f64::INFINITY; lat.len()];
    best[s.start] = 0.0;
    let mut edges = Vec::new();
    for q in open_edges(s) {
        if let Some(v) = cost.cost(&q) {
            // The heuristic is admissible on every edge.
            assert!(cost.lower_bound_per_m() * q.length_m <= v.cost * (1.0 + 1e-12));
            edges.push((q.from, q.to, v.cost));
        }
    }
    loop {
        let mut changed = false;
        for &(a, b, c) in &edges {
            if best[a] + c < best[b] {
                best[b] = best[a] + c;
                changed = true;
            }
        }
        if !changed {
            return best[s.goal];
        }
    }
}

#[test]
fn astar_equals_exhaustive_search_on_the_same_edge_costs() {
    for field in [
        synthetic::eddy(LENGTH_M, 0.3, 0.0),
        synthetic::sea_mount(LENGTH_M),
    ] {
        let m = mission(&field, 1000.0);
        let st = settings(5000.0);
        let s = setup(&field, &m, &st, RouteObjective::Energy);
        let cost = TableCost {
            table: &s.table,
            currents: &s.currents,
        };
        let brute = exhaustive(&s, &cost);
        let a = search(&s.graph, &cost, s.start, s.goal, 0.0, true).unwrap();
        let d = search(&s.graph, &cost, s.start, s.goal, 0.0, false).unwrap();
        assert!(
            (a.cost - brute).abs() <= 1e-12 * brute,
            "{}: {} vs {brute}",
            field.name,
            a.cost
        );
        assert!((d.cost - brute).abs() <= 1e-12 * brute);
        // The heuristic prunes: A* expands fewer nodes than Dijkstra.
        assert!(a.expanded < d.expanded, "{} vs {}", a.expanded, d.expanded);
        // The path's cost is its edges' costs.
        assert!(a.cost > 0.0 && a.nodes[0] == s.start && *a.nodes.last().unwrap() == s.goal);
    }
}

#[test]
fn astar_over_the_real_leg_cost_equals_exhaustive_search() {
    // Each edge a leg optimised by optimize_leg: the search is exact for
    // any edge cost, not only the table.
    let field = synthetic::eddy(LENGTH_M, 0.3, 0.0);
    let m = mission(&field, 600.0);
    let mut st = settings(12_000.0);
    st.margin_m = Some(12_000.0);
    let s = setup(&field, &m, &st, RouteObjective::Energy);
    let ecm = ecm();
    let ocean = field.ocean();
    let real = LegCost {
        model: &ecm,
        field: &ocean,
        cond: m.cond,
        bounds: m.bounds,
        symmetric: false,
        objective: RouteObjective::Energy,
        settings: st.leg_search,
    };
    let brute = exhaustive(&s, &real);
    let a = search(&s.graph, &real, s.start, s.goal, 0.0, true).unwrap();
    assert!(
        (a.cost - brute).abs() <= 1e-12 * brute,
        "{} vs {brute}",
        a.cost
    );
}

#[test]
fn time_dependent_astar_equals_dijkstra() {
    let field = synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0);
    for objective in [RouteObjective::Energy, RouteObjective::Time] {
        let m = mission(&field, 1000.0);
        let st = settings(4000.0);
        let s = setup(&field, &m, &st, objective);
        assert!(!s.currents.is_steady());
        let cost = TableCost {
            table: &s.table,
            currents: &s.currents,
        };
        let a = search(&s.graph, &cost, s.start, s.goal, 3600.0, true).unwrap();
        let d = search(&s.graph, &cost, s.start, s.goal, 3600.0, false).unwrap();
        assert!((a.cost - d.cost).abs() <= 1e-12 * d.cost);
        // Arrival times are carried: the path's time is the sum of its edges'.
        assert!((a.arrive_s.last().unwrap() - 3600.0 - a.time_s).abs() < 1e-6);
        if objective == RouteObjective::Time {
            assert!((a.cost - a.time_s).abs() < 1e-6 * a.time_s);
        }
    }
}

#[test]
fn edges_are_fifo_in_the_drifting_eddy() {
    // Time-dependent Dijkstra on time is exact when leaving later never
    // arrives earlier: check t + d(t) increases on every edge of a lattice.
    let field = synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0);
    let m = mission(&field, 1000.0);
    let st = settings(6000.0);
    let s = setup(&field, &m, &st, RouteObjective::Time);
    let cost = TableCost {
        table: &s.table,
        currents: &s.currents,
    };
    let lat = &s.graph.lattice;
    let mut worst = f64::INFINITY;
    for n in (0..lat.len()).step_by(3) {
        for mv in 0..lat.moves.len() {
            let (Some(cap), Some(nb)) = (s.graph.edge_cap_m(n, mv), lat.neighbour(n, mv)) else {
                continue;
            };
            let (length_m, bearing_rad) = s.graph.edge_geometry(n, mv);
            let q = |t: f64| EdgeQuery {
                from: n,
                to: nb,
                from_pos: lat.position(n),
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: t,
            };
            let mut prev: Option<f64> = None;
            for k in 0..60 {
                let t = k as f64 * 7200.0;
                if let Some(v) = cost.cost(&q(t)) {
                    if let Some(p) = prev {
                        worst = worst.min((t + v.time_s - p) / 7200.0);
                    }
                    prev = Some(t + v.time_s);
                } else {
                    prev = None;
                }
            }
        }
    }
    assert!(
        worst > 0.0,
        "arrival time fell by {worst} s per s of departure"
    );
}

pub(super) fn route(
    field: &Synthetic,
    max_depth_m: f64,
    st: &RouteSettings,
) -> (RoutedMission, Mission) {
    let ecm = ecm();
    let m = mission(field, max_depth_m);
    let ocean = field.ocean();
    let p = RouteProblem {
        model: &ecm,
        field: &ocean,
        mission: &m,
        leg_caps_m: Some(&[max_depth_m]),
    };
    (route_mission(&p, true, st).unwrap(), m)
}

#[test]
fn route_energy_reflown_by_fly_leg_equals_the_reported_energy() {
    let ecm = ecm();
    for field in [
        synthetic::eddy(LENGTH_M, 0.3, 0.0),
        synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0),
    ] {
        let st = settings(4000.0);
        let (r, _) = route(&field, 1000.0, &st);
        let plan = plan_routed(&ecm, &r);
        let pair = &r.pairs[0];
        let mut reflown = 0.0;
        for (k, lp) in plan.legs.iter().enumerate() {
            let f = &lp.parts.as_ref().unwrap()[0].flight;
            // Rebuild the leg from the field at its departure time.
            let leg = field
                .ocean()
                .leg(
                    k,
                    lp.leg.start,
                    lp.leg.end,
                    pair.route.caps_m[k],
                    pair.route.depart_s[k],
                )
                .unwrap();
            reflown += fly_leg(&ecm, &leg, &f.setting, &m_cond())
                .unwrap()
                .energy_j
                .total;
        }
        assert!((reflown - plan.energy_j.unwrap()).abs() <= 1e-9 * plan.energy_j.unwrap());
        // The route's own figure is the plan's (same leg cost).
        assert!((pair.route.cost - plan.energy_j.unwrap()).abs() <= 1e-9 * plan.energy_j.unwrap());
    }
}

fn m_cond() -> CycleConditions {
    CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    }
}

#[test]
fn smoothing_never_raises_the_cost_and_leaves_few_waypoints() {
    let (mut legs, mut edges) = (0, 0);
    for field in [
        synthetic::jet_across(LENGTH_M, 0.45),
        synthetic::eddy(LENGTH_M, 0.3, 0.0),
        synthetic::deep_counter_current(LENGTH_M),
        synthetic::sea_mount(LENGTH_M),
        synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0),
    ] {
        let (r, _) = route(&field, 1000.0, &settings(4000.0));
        let s = &r.pairs[0].stats;
        assert!(
            s.route_cost <= s.lattice_cost * (1.0 + 1e-12),
            "{}: {} > {}",
            field.name,
            s.route_cost,
            s.lattice_cost
        );
        assert!(r.mission.legs.len() <= s.lattice_edges);
        legs += r.mission.legs.len();
        edges += s.lattice_edges;
    }
    // Measured: 34 legs from 56 edges at 4 km (curved routes keep bends).
    assert!(
        3 * legs <= 2 * edges,
        "{legs} legs from {edges} lattice edges"
    );
}

#[test]
fn uniform_current_gives_the_straight_line() {
    for (n, e) in [(0.0, 0.0), (0.1, -0.15), (-0.2, 0.05)] {
        let field = synthetic::uniform_field(LENGTH_M, n, e);
        let (r, m) = route(&field, 1000.0, &settings(4000.0));
        assert_eq!(r.mission.legs.len(), 1, "{n} {e}");
        assert_eq!(r.mission.legs[0].start, m.legs[0].start);
        assert_eq!(r.mission.legs[0].end, m.legs[0].end);
    }
}

#[test]
fn symmetric_eddy_gives_a_symmetric_route() {
    // An eddy centred on the route's midpoint is symmetric under the
    // mirror y -> L - y with the route reversed: the lattice path is its
    // own mirror image, and it rides the eddy's eastward southern side.
    let field = synthetic::eddy(LENGTH_M, 0.3, 0.0);
    let m = mission(&field, 1000.0);
    let st = settings(3000.0);
    let s = setup(&field, &m, &st, RouteObjective::Energy);
    let cost = TableCost {
        table: &s.table,
        currents: &s.currents,
    };
    let p = search(&s.graph, &cost, s.start, s.goal, 0.0, true).unwrap();
    let lat = &s.graph.lattice;
    let pts: Vec<(usize, usize)> = p.nodes.iter().map(|&n| lat.ij(n)).collect();
    let mirrored: Vec<(usize, usize)> = pts
        .iter()
        .rev()
        .map(|&(i, j)| (i, lat.cols - 1 - j))
        .collect();
    assert_eq!(pts, mirrored);
    let (i0, _) = lat.ij(s.start);
    assert!(pts.iter().all(|&(i, _)| i <= i0));
    assert!(pts.iter().any(|&(i, _)| i < i0));
}

#[test]
fn a_current_at_depth_is_used_only_when_diving_to_it_pays() {
    let field = synthetic::deep_counter_current(LENGTH_M);
    let ecm = ecm();
    let st = settings(4000.0);
    // Dives to 1000 m reach the band's counter-current: the route bends
    // into the band and dives below 400 m there, and saves energy.
    let (deep, m) = route(&field, 1000.0, &st);
    let plan = plan_routed(&ecm, &deep);
    let straight = plan_mission(&ecm, &m, &st.leg_search, &|| {}).unwrap();
    let in_band = |p: &Position| (8_000.0..=20_000.0).contains(&p.coords().0);
    assert!(
        deep.mission
            .legs
            .iter()
            .any(|l| in_band(&l.end) || in_band(&l.start))
    );
    let deepest = plan
        .legs
        .iter()
        .map(|l| l.parts.as_ref().unwrap()[0].flight.setting.depth_m)
        .fold(0.0, f64::max);
    assert!(deepest > 400.0, "{deepest}");
    assert!(plan.energy_j.unwrap() < 0.97 * straight.energy_j.unwrap());
    // Dives capped at 150 m never reach it: the straight line it is.
    let (shallow, _) = route(&field, 150.0, &st);
    assert_eq!(shallow.mission.legs.len(), 1);
    // A band whose deep current only weakens the head current (to 0.10
    // m/s) does not pay for the detour: the straight line again.
    let weak = synthetic::deep_counter_current_with(LENGTH_M, -0.10);
    let (r, _) = route(&weak, 1000.0, &st);
    assert_eq!(r.mission.legs.len(), 1);
}

#[test]
fn the_sea_mount_is_a_wall_and_shallow_water_caps_the_dives() {
    let field = synthetic::sea_mount(LENGTH_M);
    let (r, _) = route(&field, 1000.0, &settings(3000.0));
    let s = &r.pairs[0].stats;
    assert!(s.walls > 0);
    for l in &r.mission.legs {
        // The whole leg stays over water deep enough for the cap plus clearance.
        for k in 0..=20 {
            let p = glider_plan::plan::geometry::interpolate(&l.start, &l.end, k as f64 / 20.0);
            let d = field.ocean().water_depth_m(&p).unwrap();
            assert!(d - 20.0 >= 50.0, "leg crosses {d} m water");
        }
    }
}

#[test]
fn routes_are_identical_for_any_thread_count() {
    let field = synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0);
    let st = settings(4000.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (r, _) = route(&field, 1000.0, &st);
            format!("{:?}", r)
        })
    };
    assert_eq!(run(1), run(2));
}

fn run_route(args: &[&str], threads: &str) -> std::process::Output {
    std::process::Command::new(crate::common::bin())
        .arg("route")
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn route_cli_writes_a_plan_with_the_saving_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let mission = crate::common::repo().join("missions/counter-current-grid.json");
    // The free variant: only the first and last waypoints.
    let text = std::fs::read_to_string(&mission).unwrap();
    let free = dir.path().join("free.json");
    let text = text.replacen("\"objective\"", "\"route\": \"free\",\n  \"objective\"", 1);
    let text = text.replace(
        "grids/counter-current.json",
        &crate::common::repo()
            .join("missions/grids/counter-current.json")
            .display()
            .to_string(),
    );
    std::fs::write(&free, text).unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("plan{threads}.json"));
        let geo = dir.path().join(format!("route{threads}.geojson"));
        let map = dir.path().join(format!("map{threads}.svg"));
        let o = run_route(
            &[
                free.to_str().unwrap(),
                "--output",
                out.to_str().unwrap(),
                "--geojson",
                geo.to_str().unwrap(),
                "--plot",
                map.to_str().unwrap(),
            ],
            threads,
        );
        assert!(o.status.success(), "{}", crate::common::stderr(&o));
        assert!(crate::common::stdout(&o).contains("the route saves"));
        assert!(std::fs::read_to_string(&map).unwrap().contains("<svg"));
        outs.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(outs[0], outs[1]);
    let v: serde_json::Value = serde_json::from_slice(&outs[0]).unwrap();
    let route = &v["route"];
    assert_eq!(route["free"], true);
    let e = v["total"]["energy_j"].as_f64().unwrap();
    let s = route["straight"]["energy_j"].as_f64().unwrap();
    let saving = route["energy_saving_percent"].as_f64().unwrap();
    assert!((saving - 100.0 * (s - e) / s).abs() < 1e-9);
    // Free of the middle waypoints, the route costs less than the legs
    // through them.
    assert!(e < s, "{e} > {s}");
    // The plan's energy is the sum of its legs'.
    let legs: f64 = v["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["energy_j"].as_f64().unwrap())
        .sum();
    assert!((legs - e).abs() <= 1e-9 * e);
    let wp = route["waypoints"].as_array().unwrap();
    assert_eq!(wp.len(), v["legs"].as_array().unwrap().len() + 1);
    assert_eq!(wp[0]["name"], "west");
    assert_eq!(wp[wp.len() - 1]["name"], "east");
}

#[test]
fn route_cli_refuses_bad_flags_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mission = crate::common::repo().join("missions/counter-current-grid.json");
    let out = dir.path().join("plan.json");
    for bad in [
        vec!["--resolution-km", "0"],
        vec!["--resolution-km", "nan"],
        vec!["--headings", "8"],
        vec!["--plot", "map.pdf"],
    ] {
        let mut args = vec![mission.to_str().unwrap(), "--output", out.to_str().unwrap()];
        args.extend(bad.iter().copied());
        let o = run_route(&args, "2");
        assert_eq!(
            o.status.code(),
            Some(2),
            "{bad:?}: {}",
            crate::common::stderr(&o)
        );
        assert!(!out.exists());
    }
}

// --- The NetCDF forecast fixture (tests/data/netcdf/routing-eddy.nc) ---

/// The fixture's land, as tests/data/netcdf/make_fixtures.py lays it (its
/// ISLAND box and COAST_LAT): nodes inside are fill values at every level.
const ISLAND_LAT: (f64, f64) = (36.08, 36.17);
const ISLAND_LON: (f64, f64) = (14.79, 14.92);
const COAST_LAT: f64 = 36.4;
/// The eddy's centre at the field's first step (2025-12-23T00:00Z) and its
/// drift northward, m/s (make_fixtures.py's EDDY_LAT0, EDDY_DRIFT_MPS).
const EDDY_LAT0: f64 = 35.93;
const EDDY_NORTH_MPS: f64 = 0.03;
const FIELD_T0_S: f64 = 1_766_448_000.0;

fn netcdf_mission(area: WaterUse) -> glider_plan::app::LoadedMission {
    let path = crate::common::repo().join("missions/netcdf-route.json");
    glider_plan::app::load_mission(&path, area).unwrap()
}

/// The NetCDF mission with its waypoints moved to `waypoints` (lat, lon).
fn netcdf_mission_between(waypoints: &[(f64, f64)]) -> glider_plan::app::LoadedMission {
    let dir = crate::common::repo().join("missions");
    let text = std::fs::read_to_string(dir.join("netcdf-route.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["waypoints"] = waypoints
        .iter()
        .map(|&(lat, lon)| serde_json::json!({"lat": lat, "lon": lon}))
        .collect();
    glider_plan::app::parse_mission(&v.to_string(), "moved.json", &dir, route_area()).unwrap()
}

fn route_area() -> WaterUse {
    WaterUse::Route
}

/// The tests' light settings at a 5 km lattice, the margin the CLI's.
fn netcdf_settings(objective: RouteObjective) -> RouteSettings {
    RouteSettings {
        margin_m: None,
        objective,
        ..settings(5_000.0)
    }
}

/// The three routes of docs/routing.md's NetCDF comparison, each flown by
/// the leg cost of `objective`: (a) the straight leg, (b) the GGS2-style
/// route (least time over the DAC to 1000 m at 0.3 m/s), (c) the route.
struct Compared {
    straight: RoutedMission,
    ggs2: RoutedMission,
    route: RoutedMission,
}

fn compare(
    loaded: &glider_plan::app::LoadedMission,
    ecm: &Ecm,
    objective: RouteObjective,
) -> Compared {
    let ocean = &*loaded.mission.ocean;
    let m = &loaded.mission;
    let p = RouteProblem::of_mission(ecm, m);
    let st = netcdf_settings(objective);
    let (a, b) = (m.legs[0].start, m.legs[0].end);
    let glider = FixedDepthGlider {
        least_depth_m: m.bounds.depth_m.0,
        depth_m: m.bounds.depth_m.1,
        speed_mps: 0.3,
    };
    let wp = fixed_depth_time_route(ocean, a, b, &glider, m.start_s.unwrap(), &st).unwrap();
    let caps = vec![m.bounds.depth_m.1; wp.len() - 1];
    Compared {
        straight: fly_straight(&p, &st).unwrap(),
        ggs2: fly_waypoints(&p, &wp, &caps, &st).unwrap(),
        route: route_mission(&p, false, &st).unwrap(),
    }
}

/// Each leg rebuilt from the field at its departure time and flown by
/// `fly_leg` at the plan's setting: the total energy, J.
fn reflown_energy_j(loaded: &glider_plan::app::LoadedMission, ecm: &Ecm, r: &RoutedMission) -> f64 {
    let ocean = &*loaded.mission.ocean;
    r.mission
        .legs
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let leg = ocean
                .leg(k, l.start, l.end, l.depth_cap_m, r.depart_s[k])
                .unwrap();
            let s = r.settings[k].as_ref().unwrap();
            fly_leg(ecm, &leg, s, &loaded.mission.cond)
                .unwrap()
                .energy_j
                .total
        })
        .sum()
}

#[test]
fn netcdf_route_beats_the_straight_leg_and_the_ggs2_style_route() {
    let loaded = netcdf_mission(route_area());
    let ecm = Ecm::with_margins(&loaded.vehicle, loaded.density.clone(), loaded.margins).unwrap();
    let e = compare(&loaded, &ecm, RouteObjective::Energy);
    let plans: Vec<_> = [&e.straight, &e.ggs2, &e.route]
        .iter()
        .map(|r| plan_routed(&ecm, r))
        .collect();
    let energy: Vec<f64> = plans.iter().map(|p| p.energy_j.unwrap()).collect();
    // Least energy: (c) under both, by more than the table's error
    // (measured at 5 km: 1060.7 kJ against 1191.5 and 1097.5 kJ).
    assert!(energy[2] < 0.95 * energy[0], "{energy:?}");
    assert!(energy[2] < 0.98 * energy[1], "{energy:?}");
    // Every figure is the leg cost's own: re-flown leg by leg with fly_leg.
    for (r, p) in [&e.straight, &e.ggs2, &e.route].iter().zip(&plans) {
        let again = reflown_energy_j(&loaded, &ecm, r);
        let reported = p.energy_j.unwrap();
        assert!(
            (again - reported).abs() <= 1e-9 * reported,
            "{again} vs {reported}"
        );
    }
    let pair = &e.route.pairs[0];
    assert!((pair.route.cost - energy[2]).abs() <= 1e-9 * energy[2]);
    assert!(pair.stats.route_cost <= pair.stats.lattice_cost * (1.0 + 1e-12));
    // The physics: a cyclonic eddy south of the line heads the straight leg
    // on its northern flank; the route crosses to its eastward southern
    // flank, south of where the drifting centre is when it passes.
    let south_of_centre = e
        .route
        .mission
        .legs
        .iter()
        .zip(&e.route.depart_s)
        .any(|(l, &t)| {
            let centre_lat = EDDY_LAT0 + EDDY_NORTH_MPS * (t - FIELD_T0_S) / 111_195.0;
            l.start.coords().0 < centre_lat - 0.03
        });
    assert!(south_of_centre, "{:?}", e.route.mission.legs);
    // Least time: each flown at its least-time setting, glider-plan's
    // least-time route is faster than both (measured: 60.7 h against 64.6
    // and 61.8 h).
    let t = compare(&loaded, &ecm, RouteObjective::Time);
    let time: Vec<f64> = [&t.straight, &t.ggs2, &t.route]
        .iter()
        .map(|r| plan_routed(&ecm, r).time_s.unwrap())
        .collect();
    assert!(time[2] < 0.98 * time[0], "{time:?}");
    assert!(time[2] < time[1], "{time:?}");
}

/// Every leg of `r` sampled every fortieth: off the fixture's land (by
/// its own boxes) and over water as the reader sees it; with `floor_known`
/// also over water deep enough to dive, and its dives capped above the
/// shallowest water it crosses.
fn assert_over_water(
    loaded: &glider_plan::app::LoadedMission,
    name: &str,
    r: &RoutedMission,
    floor_known: bool,
) {
    let ocean = &*loaded.mission.ocean;
    let least_m = loaded.mission.bounds.depth_m.0 + loaded.mission.ocean.altitude_m;
    {
        for l in &r.mission.legs {
            if floor_known {
                let (shallowest, _) = l.shallowest.unwrap();
                assert!(
                    l.depth_cap_m <= shallowest - loaded.mission.ocean.altitude_m + 1e-9,
                    "{name}: {l:?}"
                );
            }
            for k in 0..=40 {
                let p = glider_plan::plan::geometry::interpolate(&l.start, &l.end, k as f64 / 40.0);
                let (lat, lon) = p.coords();
                // Off the fixture's land, by its own boxes.
                let on_island = (ISLAND_LAT.0..=ISLAND_LAT.1).contains(&lat)
                    && (ISLAND_LON.0..=ISLAND_LON.1).contains(&lon);
                assert!(
                    !on_island && lat < COAST_LAT,
                    "{name} crosses land at {p:?}"
                );
                // And over water, as the reader sees it; glider-plan's
                // route also over water deep enough to dive.
                assert!(
                    ocean.local(&p).is_some(),
                    "{name} leaves the water at {p:?}"
                );
                if floor_known {
                    let d = ocean.water_depth_m(&p).unwrap();
                    assert!(d >= least_m, "{name} crosses {d} m of water at {p:?}");
                }
            }
        }
    }
}

#[test]
fn netcdf_routes_stay_over_water_deep_enough_and_off_the_land() {
    let loaded = netcdf_mission(route_area());
    let ecm = Ecm::with_margins(&loaded.vehicle, loaded.density.clone(), loaded.margins).unwrap();
    let e = compare(&loaded, &ecm, RouteObjective::Energy);
    assert_over_water(&loaded, "ggs2", &e.ggs2, false);
    assert_over_water(&loaded, "route", &e.route, true);
    // The route crosses the edge of the 130 m bank: dives capped there.
    let capped = e
        .route
        .mission
        .legs
        .iter()
        .filter(|l| l.depth_cap_m < 120.0)
        .count();
    assert!(capped > 0, "{:?}", e.route.mission.legs);
    // Waypoints either side of the island: the straight leg crosses it
    // and cannot be flown; the route goes round, over water all along.
    let across = netcdf_mission_between(&[(36.125, 14.6), (36.125, 15.1)]);
    let a = compare(&across, &ecm, RouteObjective::Energy);
    assert!(a.straight.mission.legs[0].blocked.is_some());
    assert_eq!(
        plan_routed(&ecm, &a.straight).status,
        PlanStatus::Infeasible
    );
    assert!(a.route.pairs[0].stats.walls > 0);
    assert_over_water(&across, "route round the island", &a.route, true);
    assert_over_water(&across, "ggs2 round the island", &a.ggs2, false);
    assert_eq!(plan_routed(&ecm, &a.route).status, PlanStatus::Optimal);
}

#[test]
fn netcdf_route_reads_the_lattice_area_and_is_identical_for_any_thread_count() {
    let st = netcdf_settings(RouteObjective::Energy);
    let run = |area: WaterUse, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let loaded = netcdf_mission(area);
            let ecm =
                Ecm::with_margins(&loaded.vehicle, loaded.density.clone(), loaded.margins).unwrap();
            let p = RouteProblem::of_mission(&ecm, &loaded.mission);
            route_mission(&p, false, &st).unwrap()
        })
    };
    let (one, two) = (run(route_area(), 1), run(route_area(), 2));
    assert_eq!(format!("{one:?}"), format!("{two:?}"));
    // The lattice reaches 40 % of the 99 km distance north and south
    // (ceil(39.6 km / 5 km) = 8 rows each side): the field was read over
    // it. Read over the track's box alone, it is clipped to a few rows.
    let s = &two.pairs[0].stats;
    assert_eq!(s.rows, 2 * 8 + 1, "{s:?}");
    let track = run(WaterUse::Track, 2);
    assert!(track.pairs[0].stats.rows < 8, "{:?}", track.pairs[0].stats);
}

#[test]
fn route_cli_on_the_netcdf_forecast_saves_energy_and_maps_the_land() {
    let dir = tempfile::tempdir().unwrap();
    let mission = crate::common::repo().join("missions/netcdf-route.json");
    let (out, map) = (dir.path().join("plan.json"), dir.path().join("map.svg"));
    let o = run_route(
        &[
            mission.to_str().unwrap(),
            "--resolution-km",
            "5",
            "--output",
            out.to_str().unwrap(),
            "--plot",
            map.to_str().unwrap(),
            "--quiet",
        ],
        "2",
    );
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    let e = v["total"]["energy_j"].as_f64().unwrap();
    let s = v["route"]["straight"]["energy_j"].as_f64().unwrap();
    assert!(e < 0.95 * s, "{e} vs {s}");
    // The forecast it was searched in, read over the lattice's area (wider
    // than the track's box `optimize` reads).
    let src = &v["current_source"];
    assert_eq!(src["kind"], "netcdf", "{src}");
    assert!(
        src["files"][0]
            .as_str()
            .unwrap()
            .ends_with("routing-eddy.nc")
    );
    assert_eq!(src["time_steps"], 6);
    let lat = src["box"]["lat"].as_array().unwrap();
    let span = lat[1].as_f64().unwrap() - lat[0].as_f64().unwrap();
    assert!(span > 0.5, "latitude span {span} deg: the track's box only");
    // The fixed-depth least-time (GGS2-style) route at the baseline's
    // 1000 m and V_r cos(gamma) = 0.35 cos 25 deg, flown by the same leg
    // cost: a lattice path of many legs, cheaper than the straight leg
    // and dearer than glider-plan's route.
    let f = &v["route"]["fixed_depth"];
    assert_eq!(f["status"], "optimal", "{f}");
    assert_eq!(f["depth_m"], 1000.0);
    let g_mps = f["speed_mps"].as_f64().unwrap();
    assert!(
        (g_mps - 0.35 * 25f64.to_radians().cos()).abs() < 1e-12,
        "{g_mps}"
    );
    let fe = f["energy_j"].as_f64().unwrap();
    assert!(
        e < 0.97 * fe && fe < s,
        "route {e}, fixed depth {fe}, straight {s}"
    );
    let pct = f["energy_saving_percent"].as_f64().unwrap();
    assert!((pct - 100.0 * (fe - e) / fe).abs() < 1e-9, "{pct}");
    assert!(f["legs"].as_u64().unwrap() > v["legs"].as_array().unwrap().len() as u64);
    // The island north of the line is in the map's box: drawn as land
    // cells (the map's land colour, as optimize's map draws it), and named
    // in the legend.
    let svg = std::fs::read_to_string(&map).unwrap();
    let land = svg.matches(r##"fill="#C4C1B8""##).count();
    assert!(land > 50, "{land} land cells");
    assert!(svg.contains(">\nland"), "no legend entry");
    // The GGS2-style route it is compared with is drawn too.
    assert!(
        svg.contains("GGS2-style") && svg.contains("fixed-depth least-time"),
        "no fixed-depth route on the map"
    );
    // A field with no land draws none.
    let grid = crate::common::repo().join("missions/counter-current-grid.json");
    let o = run_route(
        &[
            grid.to_str().unwrap(),
            "--plot",
            map.to_str().unwrap(),
            "-q",
        ],
        "2",
    );
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
    assert!(
        !std::fs::read_to_string(&map)
            .unwrap()
            .contains(r##"fill="#C4C1B8""##)
    );
}

/// The cost table's error against the leg optimiser it stands in for
/// (issue 14's alternative to a faster `optimize_leg`): every 23rd
/// lattice edge of two steady fields, the default table grid against
/// `optimize`'s own search on the same edge. The table is the exact
/// Dinkelbach optimum over its (V_r, |gamma|) grid and depth levels at
/// bilinearly interpolated currents; the optimiser is continuous.
#[test]
fn cost_table_error_against_the_leg_optimiser_is_bounded() {
    let (mut worst_over, mut worst_under, mut sum, mut count) = (0.0f64, 0.0f64, 0.0, 0usize);
    for field in [
        synthetic::eddy(LENGTH_M, 0.3, 0.0),
        synthetic::jet_across(LENGTH_M, 0.45),
    ] {
        let m = mission(&field, 1000.0);
        // At the fields' own grid spacing (2 km), the CLI's default: the
        // table takes an edge's current as the mean of its two nodes', the
        // leg cost integrates it along the edge, so a coarser lattice
        // across a narrow jet errs more (tens of per cent at 6 km).
        let mut st = settings(2000.0);
        st.margin_m = Some(6000.0);
        st.table_grid = RouteSettings::default().table_grid;
        let s = setup(&field, &m, &st, RouteObjective::Energy);
        let ocean = field.ocean();
        let ecm = ecm();
        let real = LegCost {
            model: &ecm,
            field: &ocean,
            cond: m.cond,
            bounds: m.bounds,
            symmetric: false,
            objective: RouteObjective::Energy,
            settings: SearchSettings::default(),
        };
        let table = TableCost {
            table: &s.table,
            currents: &s.currents,
        };
        for q in open_edges(&s).into_iter().skip(22).step_by(23) {
            let (Some(t), Some(r)) = (table.cost(&q), real.cost(&q)) else {
                // Both agree on which edges can be flown.
                assert_eq!(
                    table.cost(&q).is_some(),
                    real.cost(&q).is_some(),
                    "edge {}->{}",
                    q.from,
                    q.to
                );
                continue;
            };
            let rel = (t.cost - r.cost) / r.cost;
            worst_over = worst_over.max(rel);
            worst_under = worst_under.min(rel);
            sum += rel;
            count += 1;
        }
    }
    let mean = sum / count as f64;
    println!(
        "cost table vs optimize_leg over {count} edges: mean {:+.3} %, from {:+.3} % to {:+.3} %",
        100.0 * mean,
        100.0 * worst_under,
        100.0 * worst_over
    );
    assert!(count > 200, "{count}");
    // Measured: mean +0.14 %, from -18.2 % to +8.2 % (docs/routing.md).
    assert!(mean.abs() < 0.01, "mean {mean}");
    assert!(
        worst_under > -0.25 && worst_over < 0.12,
        "{worst_under} .. {worst_over}"
    );
    // The table is a grid optimum: it cannot beat the continuous optimiser
    // by much where the current is smooth, and on most edges it does not.
    assert!(worst_over > 0.0);
}

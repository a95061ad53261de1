//! The helpers the route search, the penalised search, reach (and the
//! ensemble search) share: the A* heuristic, the lattice's node spacing,
//! the nodes' water depths and the currents sampled at the table's depth
//! levels. Each is checked against the figure worked out here by hand.

use super::route::{LENGTH_M, mission, settings, setup};
use glider_plan::plan::Position;
use glider_plan::plan::route::search::heuristic;
use glider_plan::plan::route::synthetic;
use glider_plan::plan::route::turns::search_turning;
use glider_plan::plan::route::*;

#[test]
fn the_shared_heuristic_is_lambda_times_the_distance_to_the_goal_and_consistent() {
    let field = synthetic::eddy(LENGTH_M, 0.3, 0.0);
    let m = mission(&field, 1000.0);
    let s = setup(&field, &m, &settings(4000.0), RouteObjective::Energy);
    let cost = TableCost {
        table: &s.table,
        currents: &s.currents,
    };
    let lambda = cost.lower_bound_per_m();
    assert!(lambda.is_finite() && lambda > 0.0, "{lambda}");
    let h = heuristic(&s.graph, lambda, s.goal, true);
    // Start (0, 0) and goal (0, 60 km) of a local lattice: 60 km apart.
    assert_eq!(h(s.goal), 0.0);
    let want = lambda * LENGTH_M;
    assert!(
        (h(s.start) - want).abs() <= 1e-9 * want,
        "{} {want}",
        h(s.start)
    );
    // Dijkstra, and no bound (NaN, negative, zero): zero everywhere.
    for (l, astar) in [(lambda, false), (f64::NAN, true), (-1.0, true), (0.0, true)] {
        let z = heuristic(&s.graph, l, s.goal, astar);
        assert!(
            (0..s.graph.lattice.len()).all(|n| z(n) == 0.0),
            "{l} {astar}"
        );
    }
    // Consistent on every open edge: h(u) <= c(u, v) + h(v).
    let mut checked = 0;
    for q in super::route::open_edges(&s) {
        if let Some(v) = cost.cost(&q) {
            assert!(h(q.from) <= v.cost + h(q.to) + 1e-9 * v.cost, "{q:?}");
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked} edges");
    // Both searches use it: A* finds Dijkstra's cost with fewer nodes, and
    // the penalised search with no penalty finds the plain search's cost.
    let a = search(&s.graph, &cost, s.start, s.goal, 0.0, true).unwrap();
    let d = search(&s.graph, &cost, s.start, s.goal, 0.0, false).unwrap();
    assert!(
        (a.cost - d.cost).abs() <= 1e-9 * d.cost,
        "{} {}",
        a.cost,
        d.cost
    );
    assert!(a.expanded < d.expanded, "{} {}", a.expanded, d.expanded);
    let t = search_turning(&s.graph, &cost, s.start, s.goal, 0.0, true, 0.0).unwrap();
    assert!(
        (t.cost - a.cost).abs() <= 1e-9 * a.cost,
        "{} {}",
        t.cost,
        a.cost
    );
}

#[test]
fn lattice_spacing_water_depths_and_node_currents_are_the_hand_worked_ones() {
    // A local lattice: the spacing is the step itself, 4 km.
    let field = synthetic::sea_mount(LENGTH_M);
    let m = mission(&field, 1000.0);
    let st = settings(4000.0);
    let s = setup(&field, &m, &st, RouteObjective::Energy);
    let (a, b) = s.graph.lattice.spacing_m();
    assert!(
        (a - 4000.0).abs() < 1e-6 && (b - 4000.0).abs() < 1e-6,
        "{a} {b}"
    );
    // A lat/lon lattice near 60 N: a step of latitude is its degrees times
    // the metres per degree, a step of longitude that times the cosine of
    // node 0's latitude (about half).
    let (p, q) = (
        Position::LatLon {
            lat_deg: 60.0,
            lon_deg: 5.0,
        },
        Position::LatLon {
            lat_deg: 60.5,
            lon_deg: 5.0,
        },
    );
    let ll = Lattice::between(&p, &q, 5000.0, 10_000.0, 16, None).unwrap();
    let (s0, s1) = ll.spacing_m();
    let per_deg = lattice::metres_per_degree();
    let (i0, j0) = ll.coords_at(0.0, 0.0);
    let (i1, j1) = ll.coords_at(1.0, 1.0);
    let want0 = (i1 - i0) * per_deg;
    let want1 = (j1 - j0) * per_deg * i0.to_radians().cos();
    assert!((s0 - want0).abs() <= 1e-3 * want0, "{s0} {want0}");
    assert!((s1 - want1).abs() <= 1e-3 * want1, "{s1} {want1}");
    // Near the 5 km asked for (a whole number of steps fits each way).
    for s in [s0, s1] {
        assert!((s - 5000.0).abs() <= 0.02 * 5000.0, "{s0} {s1}");
    }
    // The water depths: the field's own, node by node, and the sea mount
    // makes some nodes shallower than others.
    let ocean = field.ocean();
    let depths = node_water_depths(&ocean, &s.graph.lattice);
    assert_eq!(depths.len(), s.graph.lattice.len());
    for (n, d) in depths.iter().enumerate() {
        let pos = s.graph.lattice.position(n);
        let want = ocean
            .local(&pos)
            .map(|_| ocean.water_depth_m(&pos).unwrap_or(f64::INFINITY));
        assert_eq!(*d, want, "node {n}");
    }
    let finite: Vec<f64> = depths
        .iter()
        .flatten()
        .copied()
        .filter(|d| d.is_finite())
        .collect();
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
    assert!(lo < hi, "{lo} {hi}");
    // The currents at the table's depth levels: 8 levels evenly from 50 m
    // to the 1000 m cap, as the test's own set-up samples them.
    let c = sample_node_currents(&ocean, &s.graph, &m.bounds, &st).unwrap();
    let levels: Vec<f64> = (0..8).map(|i| 50.0 + 950.0 * i as f64 / 7.0).collect();
    assert_eq!(c.depths_m, levels);
    assert_eq!(c.max_speed_mps, s.currents.max_speed_mps);
    for n in (0..s.graph.lattice.len()).filter(|&n| s.graph.water[n]) {
        for k in 0..levels.len() {
            assert_eq!(
                c.at(n, k, 0.0),
                s.currents.at(n, k, 0.0),
                "node {n} level {k}"
            );
        }
    }
}

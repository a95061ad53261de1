//! Reachability (plan::route::reach): the lattice search's front held to
//! Zermelo's exact answer in a uniform current.

use glider_plan::plan::Position;
use glider_plan::plan::route::reach::reach;
use glider_plan::plan::route::synthetic;
use glider_plan::plan::route::*;

fn local(x: f64, y: f64) -> Position {
    Position::Local { x_m: x, y_m: y }
}

/// Zermelo's least time from the origin to `d` (north, east m) at speed
/// `v` through the water in a uniform current `w`: the t with |d - w t| = v t.
fn zermelo_uniform_s(d: (f64, f64), w: (f64, f64), v: f64) -> f64 {
    let dw = d.0 * w.0 + d.1 * w.1;
    let dd = d.0 * d.0 + d.1 * d.1;
    let a = v * v - (w.0 * w.0 + w.1 * w.1);
    (-dw + (dw * dw + a * dd).sqrt()) / a
}

#[test]
fn uniform_current_fronts_are_circles_displaced_by_the_drift_within_one_cell() {
    let (w, v, cell) = ((0.1, 0.2), 0.5, 1_000.0);
    let syn = synthetic::uniform_field(60_000.0, w.0, w.1);
    let ocean = syn.ocean();
    let lat = Lattice::between(
        &local(0.0, 0.0),
        &local(0.0, 60_000.0),
        cell,
        30_000.0,
        16,
        ocean.extent(),
    )
    .unwrap();
    let depth = vec![Some(f64::INFINITY); lat.len()];
    let g = RouteGraph::new(lat, depth, (50.0, 1000.0), 20.0);
    let currents = NodeCurrents::new(&ocean, &g.lattice, &g.water, &[500.0]).unwrap();
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: v,
    };
    let s = g.lattice.node_at(&local(0.0, 20_000.0)).unwrap();
    for hours in [6.0, 10.0] {
        let horizon = hours * 3600.0;
        let r = reach(&g, &cost, s, 0.0, horizon);
        let (mut inside, mut checked) = (0, 0);
        for n in 0..g.lattice.len() {
            let (x, y) = g.lattice.position(n).coords();
            let d = (x, y - 20_000.0);
            let exact = zermelo_uniform_s(d, w, v);
            let t = r.arrive_s[n];
            // No lattice path beats the exact least time (to rounding: a
            // path along one lattice direction is exact, 1e-9 apart).
            assert!(
                t >= exact * (1.0 - 1e-6),
                "node {d:?}: lattice {t} s < exact {exact} s"
            );
            // The front: the disc of radius v T round the start plus the
            // drift w T. Every node a cell or more inside it is reached by T.
            let c = (w.0 * horizon, w.1 * horizon);
            let from_centre = (d.0 - c.0).hypot(d.1 - c.1);
            if from_centre <= v * horizon - cell {
                checked += 1;
                assert!(
                    t <= horizon,
                    "node {d:?}, {from_centre:.0} m from the centre, reached at {t:.0} s > {horizon} s"
                );
            }
            if t <= horizon {
                inside += 1;
                assert!(from_centre <= v * horizon + 1e-6);
            }
        }
        // pi (V T - cell)^2 / cell^2 nodes: 302 at 6 h, 909 at 10 h.
        assert!(checked > 250 && inside >= checked, "{checked} {inside}");
    }
}

//! Reachability (plan::route::reach): the lattice search's front held to
//! Zermelo's exact answer in a uniform current.

use glider_plan::plan::Position;
use glider_plan::plan::route::isochrone;
use glider_plan::plan::route::reach::{reach, reach_back};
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
    let (g, currents, s) = uniform_graph(w);
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: v,
    };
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

/// The lattice of these tests over `ocean`: 1 km nodes over x in [-30,
/// 30] km, y in [-30, 90] km, 16 headings.
fn uniform_lattice(ocean: &impl RouteField) -> Lattice {
    Lattice::between(
        &local(0.0, 0.0),
        &local(0.0, 60_000.0),
        1_000.0,
        30_000.0,
        16,
        ocean.extent(),
    )
    .unwrap()
}

/// The lattice of [`uniform_lattice`] in the uniform current `w` (m/s,
/// east and north), open water everywhere, its currents at 500 m, and the
/// start node at (0, 20 km).
fn uniform_graph(w: (f64, f64)) -> (RouteGraph, NodeCurrents, usize) {
    let syn = synthetic::uniform_field(60_000.0, w.0, w.1);
    let ocean = syn.ocean();
    let lat = uniform_lattice(&ocean);
    let depth = vec![Some(f64::INFINITY); lat.len()];
    let g = RouteGraph::new(lat, depth, (50.0, 1000.0), 20.0);
    let currents = NodeCurrents::new(&ocean, &g.lattice, &g.water, &[500.0]).unwrap();
    let s = g.lattice.node_at(&local(0.0, 20_000.0)).unwrap();
    (g, currents, s)
}

/// Every vertex of the `limit_s` isochrone of `time_s` lies within one
/// cell inside Zermelo's circle (centre `c`, radius `r`, m) and at most a
/// tenth of a cell outside it; the set is one piece without holes whose
/// area is the disc's to within the ring one cell wide.
fn assert_circle_front(g: &RouteGraph, time_s: &[f64], limit_s: f64, c: (f64, f64), r: f64) {
    let cell = 1_000.0;
    let polys = isochrone::isochrone(&g.lattice, time_s, limit_s);
    assert_eq!(polys.len(), 1, "one piece");
    assert_eq!(polys[0].len(), 1, "no holes");
    let ring = &polys[0][0];
    assert!(ring.len() > 40, "{} vertices", ring.len());
    for &(x, y) in ring {
        let d = (x - c.0).hypot(y - c.1);
        assert!(
            d <= r + 0.1 * cell && d >= r - cell,
            "vertex ({x:.0}, {y:.0}) is {d:.0} m from the centre, radius {r:.0} m"
        );
    }
    let area = isochrone::area_m2(g.lattice.frame, &polys);
    let disc = std::f64::consts::PI * r * r;
    assert!(
        area <= disc * 1.01 && area >= std::f64::consts::PI * (r - cell).powi(2),
        "area {area:.0} m2, disc {disc:.0} m2"
    );
}

#[test]
fn forward_fronts_are_zermelo_circles_displaced_by_the_drift() {
    let (w, v) = ((0.1, 0.2), 0.5);
    let (g, currents, s) = uniform_graph(w);
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: v,
    };
    let horizon = 10.0 * 3600.0;
    let r = reach(&g, &cost, s, 0.0, horizon);
    for hours in [4.0, 7.0, 10.0] {
        let t = hours * 3600.0;
        // Centre w t from the start, radius V t.
        assert_circle_front(&g, &r.arrive_s, t, (w.0 * t, 20_000.0 + w.1 * t), v * t);
    }
}

#[test]
fn backward_fronts_are_the_mirror_displaced_against_the_drift() {
    let (w, v) = ((0.1, 0.2), 0.5);
    let (g, currents, s) = uniform_graph(w);
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: v,
    };
    let by = 10.0 * 3600.0;
    let b = reach_back(&g, &cost, s, by, by);
    let to_target: Vec<f64> = b
        .depart_s
        .iter()
        .map(|d| if d.is_nan() { f64::INFINITY } else { by - d })
        .collect();
    for (n, &t) in to_target.iter().enumerate() {
        let (x, y) = g.lattice.position(n).coords();
        // From (x, y) to the start: d = start - node, drift w.
        let exact = zermelo_uniform_s((-x, 20_000.0 - y), w, v);
        assert!(t >= exact * (1.0 - 1e-6), "node ({x}, {y})");
    }
    for hours in [4.0, 10.0] {
        let t = hours * 3600.0;
        assert_circle_front(&g, &to_target, t, (-w.0 * t, 20_000.0 - w.1 * t), v * t);
    }
}

#[test]
fn in_still_water_forward_and_backward_agree_node_by_node() {
    let (g, currents, s) = uniform_graph((0.0, 0.0));
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: 0.4,
    };
    let h = 8.0 * 3600.0;
    let f = reach(&g, &cost, s, 0.0, h);
    let b = reach_back(&g, &cost, s, h, h);
    let mut reached = 0;
    for n in 0..g.lattice.len() {
        let tf = f.arrive_s[n];
        let tb = if b.depart_s[n].is_nan() {
            f64::INFINITY
        } else {
            h - b.depart_s[n]
        };
        assert_eq!(
            tf <= h,
            tb <= h,
            "node {n}: forward {tf} s, backward {tb} s"
        );
        if tf <= h {
            reached += 1;
            assert!((tf - tb).abs() < 1e-6, "node {n}: {tf} vs {tb}");
        }
    }
    // pi (0.4 m/s x 8 h)^2 / 1 km^2 = 417 nodes, less the lattice's loss.
    assert!(reached > 360 && reached < 430, "{reached}");
}

#[test]
fn land_and_a_zone_cut_the_set() {
    let (w, v) = ((0.0, 0.0), 0.5);
    let syn = synthetic::uniform_field(60_000.0, w.0, w.1);
    let ocean = syn.ocean();
    let lat = uniform_lattice(&ocean);
    // An island 3 x 3 km with its centre 8 km north of the start.
    let s_pos = (0.0, 20_000.0);
    let mut depth = vec![Some(f64::INFINITY); lat.len()];
    for (n, d) in depth.iter_mut().enumerate() {
        let (x, y) = lat.position(n).coords();
        if (x - 8_000.0).abs() <= 1_000.0 && (y - s_pos.1).abs() <= 1_000.0 {
            *d = None;
        }
    }
    // A zone: the square 6 km on a side whose centre is 12 km east.
    let sq = vec![
        (-3_000.0, 29_000.0),
        (-3_000.0, 35_000.0),
        (3_000.0, 35_000.0),
        (3_000.0, 29_000.0),
        (-3_000.0, 29_000.0),
    ];
    let zones = glider_plan::plan::Zones::new(
        vec![glider_plan::plan::zones::Zone {
            name: "box".into(),
            polygons: vec![vec![sq]],
            buffer_m: 0.0,
        }],
        false,
    )
    .unwrap();
    let g =
        RouteGraph::new(lat, depth, (50.0, 1000.0), 20.0).with_zones(std::sync::Arc::new(zones));
    let currents = NodeCurrents::new(&ocean, &g.lattice, &g.water, &[500.0]).unwrap();
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: v,
    };
    let s = g.lattice.node_at(&local(s_pos.0, s_pos.1)).unwrap();
    let h = 10.0 * 3600.0; // 18 km round the start
    let r = reach(&g, &cost, s, 0.0, h);
    let at = |x: f64, y: f64| r.arrive_s[g.lattice.node_at(&local(x, y)).unwrap()];
    // Land and the zone's inside are never reached.
    assert!(!at(8_000.0, s_pos.1).is_finite());
    assert!(at(0.0, 32_000.0) > h);
    // Behind the island (10 km north) the glider goes round it: later than
    // the straight 10 km at 0.5 m/s (20,000 s).
    assert!(at(10_000.0, s_pos.1) > 20_000.0 * 1.01);
    // Open water as far away is reached in the straight-line time (a
    // lattice direction: exact).
    assert!((at(-10_000.0, s_pos.1) - 20_000.0).abs() < 1e-6);
    // The set at 10 h: one piece whose holes are the island (inside it)
    // and none for the zone, which cuts into its edge (12 km east, 3 km
    // half-width: its near side 9 km from the start, its far side at 15 km
    // inside the 18 km front).
    let polys = isochrone::isochrone(&g.lattice, &r.arrive_s, h);
    assert_eq!(polys.len(), 1);
    let holes = &polys[0][1..];
    assert!(!holes.is_empty());
    assert!(
        holes
            .iter()
            .any(|h| isochrone::inside(h, (8_000.0, s_pos.1)))
    );
    assert!(
        holes.iter().any(|h| isochrone::inside(h, (0.0, 32_000.0)))
            || !isochrone::inside(&polys[0][0], (0.0, 32_000.0))
    );
    // No vertex of the front lies inside the zone.
    for ring in &polys[0] {
        for &(x, y) in ring {
            assert!(
                !(x.abs() < 2_999.0 && (y - 32_000.0).abs() < 2_999.0),
                "vertex ({x}, {y}) inside the zone"
            );
        }
    }
}

/// missions/netcdf-route.json with its NetCDF path made absolute, written
/// into `dir`.
fn mission_file(dir: &std::path::Path) -> std::path::PathBuf {
    use crate::common::repo;
    let text = std::fs::read_to_string(repo().join("missions/netcdf-route.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["current"]["netcdf"]["path"] = serde_json::json!(
        repo()
            .join("tests/data/netcdf/routing-eddy.nc")
            .to_str()
            .unwrap()
    );
    let p = dir.join("m.json");
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

#[test]
fn reach_cli_refuses_bad_input_naming_the_flag_and_writes_nothing() {
    use crate::common::{run, stderr};
    let dir = tempfile::tempdir().unwrap();
    let m = mission_file(dir.path());
    let m = m.to_str().unwrap();
    let geo = dir.path().join("r.geojson");
    let g = geo.to_str().unwrap();
    for (args, flag) in [
        (vec!["--from", "Nowhere"], "--from"),
        (vec!["--to", "Nowhere"], "--to"),
        (vec!["--hours", "0"], "--hours"),
        (vec!["--hours", "24,1001"], "--hours"),
        (vec!["--hours=-5"], "--hours"),
        (vec!["--to", "10.0,10.0"], "--to"),
        (vec!["--to", "East", "--by", "24", "--hours", "48"], "--by"),
        (vec!["--by", "24"], "--by"),
    ] {
        let mut a = vec!["reach", m, "--geojson", g, "-q"];
        a.extend(args.iter().copied());
        let o = run(&a);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(flag), "{args:?}: {e}");
        assert!(!geo.exists(), "{args:?} wrote the GeoJSON");
    }
}

#[test]
fn reach_cli_writes_fronts_that_grow_and_the_same_bytes_every_run() {
    use crate::common::{run, stdout};
    let dir = tempfile::tempdir().unwrap();
    let m = mission_file(dir.path());
    let m = m.to_str().unwrap();
    let one = dir.path().join("a.geojson");
    let two = dir.path().join("b.geojson");
    let go = |out: &std::path::Path, threads: &str| {
        let o = std::process::Command::new(crate::common::bin())
            .args([
                "reach",
                m,
                "--hours",
                "12,24",
                "--geojson",
                out.to_str().unwrap(),
                "--json",
                "-q",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        stdout(&o)
    };
    let j1 = go(&one, "1");
    let j2 = go(&two, "2");
    assert_eq!(j1, j2);
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    let v: serde_json::Value = serde_json::from_str(&j1).unwrap();
    let f = v["fronts"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    let area = |k: usize| f[k]["area_km2"].as_f64().unwrap();
    let far = |k: usize| f[k]["farthest_km"].as_f64().unwrap();
    // Petrel II tops at 0.8 m/s through the water here; the field's
    // currents are under 0.6 m/s: 12 h reach at most 12 x 3600 x 1.4 m.
    assert!(area(0) > 0.0 && area(1) > area(0));
    assert!(far(1) > far(0) && far(1) <= 24.0 * 3.6 * 1.4);
    let g: serde_json::Value = serde_json::from_slice(&std::fs::read(&one).unwrap()).unwrap();
    let feats = g["features"].as_array().unwrap();
    assert_eq!(feats[0]["properties"]["hours"], 12.0);
    assert_eq!(feats[0]["geometry"]["type"], "MultiPolygon");
    assert_eq!(feats[2]["geometry"]["type"], "Point");
    assert_eq!(feats[2]["properties"]["name"], "West");
    // Backward to East by 24 h: the start West (99 km away) is not within
    // 12 h of it, and the set holds East itself.
    let o = run(&[
        "reach", m, "--to", "East", "--hours", "12,24", "--json", "-q",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let b: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(b["direction"], "backward");
    assert!(b["fronts"][0]["area_km2"].as_f64().unwrap() > 0.0);
    assert!(b["fronts"][0]["farthest_km"].as_f64().unwrap() < 99.0);
}

//! The turn penalty (plan::route::turns, `RouteSettings::turn_penalty_m_per_deg`):
//! the search labelled per node and incoming heading is exact for the
//! penalised cost (against Bellman-Ford over the same states), it turns
//! less at little cost, and a zero penalty is today's route bit for bit.

use super::route::{LENGTH_M, Setup, mission, route, settings, setup};
use glider_plan::plan::route::synthetic::{self, Synthetic};
use glider_plan::plan::route::turns::{path_turning_rad, search_turning, turn_rad};
use glider_plan::plan::route::*;

/// Bellman-Ford to a fixed point over (node, incoming move) states: the
/// least edge cost plus `per_rad` per radian of turning from the start to
/// the goal, independent of the search under test. Steady costs only.
fn exhaustive_turning(s: &Setup, cost: &dyn EdgeCost, per_rad: f64) -> f64 {
    let g = &s.graph;
    let lat = &g.lattice;
    let nm = lat.moves.len();
    let mut arcs = Vec::new();
    for n in 0..lat.len() {
        for m in 0..nm {
            let (Some(cap), Some(nb)) = (g.edge_cap_m(n, m), lat.neighbour(n, m)) else {
                continue;
            };
            let (length_m, bearing_rad) = g.edge_geometry(n, m);
            let q = EdgeQuery {
                from: n,
                to: nb,
                from_pos: lat.position(n),
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: 0.0,
            };
            if let Some(v) = cost.cost(&q) {
                arcs.push((n, m, nb, v.cost, bearing_rad));
            }
        }
    }
    let mut best = vec![f64::INFINITY; lat.len() * (nm + 1)];
    best[s.start * (nm + 1) + nm] = 0.0;
    loop {
        let mut changed = false;
        for &(n, m, nb, c, b) in &arcs {
            for k in 0..=nm {
                let from = best[n * (nm + 1) + k];
                if !from.is_finite() {
                    continue;
                }
                let turn = if k == nm {
                    0.0
                } else {
                    turn_rad(g.edge_geometry(n, k).1, b)
                };
                let v = from + c + per_rad * turn;
                let to = &mut best[nb * (nm + 1) + m];
                if v < *to {
                    *to = v;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    best[s.goal * (nm + 1)..(s.goal + 1) * (nm + 1)]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

/// The lattice path's heading changes: (count, total, degrees).
fn turns(g: &RouteGraph, nodes: &[usize]) -> (usize, f64) {
    let count = nodes
        .windows(3)
        .filter(|w| path_turning_rad(g, w) > 1e-9)
        .count();
    (count, path_turning_rad(g, nodes).to_degrees())
}

fn table_setup(field: &Synthetic, res_m: f64) -> Setup {
    let m = mission(field, 1000.0);
    setup(field, &m, &settings(res_m), RouteObjective::Energy)
}

#[test]
fn penalised_search_is_exact_against_bellman_ford_over_node_and_heading() {
    let field = synthetic::eddy(LENGTH_M, 0.3, 0.0);
    let s = table_setup(&field, 4000.0);
    let cost = TableCost {
        table: &s.table,
        currents: &s.currents,
    };
    let plain = search(&s.graph, &cost, s.start, s.goal, 0.0, true).unwrap();
    let unit = s.table.still_water_per_m();
    assert!(unit.is_finite() && unit > 0.0, "{unit}");
    for m_per_deg in [0.0, 20.0, 200.0] {
        let per_rad = f64::to_degrees(m_per_deg) * unit;
        let want = exhaustive_turning(&s, &cost, per_rad);
        for astar in [true, false] {
            let p = search_turning(&s.graph, &cost, s.start, s.goal, 0.0, astar, per_rad).unwrap();
            let got = p.cost + per_rad * path_turning_rad(&s.graph, &p.nodes);
            assert!(
                (got - want).abs() <= 1e-9 * want,
                "{m_per_deg} m/deg, astar {astar}: search {got}, exhaustive {want}"
            );
            assert_eq!(p.nodes.first(), Some(&s.start));
            assert_eq!(p.nodes.last(), Some(&s.goal));
        }
        if m_per_deg == 0.0 {
            // No penalty: the plain search's least cost.
            assert!((want - plain.cost).abs() <= 1e-9 * plain.cost);
        }
    }
}

#[test]
fn turn_penalty_straightens_the_lattice_path_at_little_cost() {
    let (mut plain_deg, mut pen_deg) = (0.0, 0.0);
    for field in [
        synthetic::eddy(LENGTH_M, 0.3, 0.0),
        synthetic::jet_across(LENGTH_M, 0.45),
    ] {
        let s = table_setup(&field, 2000.0);
        let cost = TableCost {
            table: &s.table,
            currents: &s.currents,
        };
        let plain = search(&s.graph, &cost, s.start, s.goal, 0.0, true).unwrap();
        let per_rad = f64::to_degrees(50.0) * s.table.still_water_per_m();
        let pen = search_turning(&s.graph, &cost, s.start, s.goal, 0.0, true, per_rad).unwrap();
        let (a, b) = (turns(&s.graph, &plain.nodes), turns(&s.graph, &pen.nodes));
        eprintln!(
            "{}: plain {} turns {:.0} deg {:.1} J; 50 m/deg {} turns {:.0} deg {:.1} J",
            field.name, a.0, a.1, plain.cost, b.0, b.1, pen.cost
        );
        // The penalised optimum never turns more than the plain one (the
        // plain path is a candidate), and its edges cost at most 3 % more
        // (measured: eddy 2 turns, 53 deg either way; jet 4 turns, 117 deg,
        // 817.9 kJ -> 3 turns, 80 deg, 840.4 kJ: +2.7 %).
        assert!(b.1 <= a.1 + 1e-9, "{}: {a:?} -> {b:?}", field.name);
        assert!(
            pen.cost <= 1.03 * plain.cost,
            "{}: {} -> {}",
            field.name,
            plain.cost,
            pen.cost
        );
        assert!(pen.cost >= plain.cost * (1.0 - 1e-12));
        plain_deg += a.1;
        pen_deg += b.1;
    }
    eprintln!("total turning: plain {plain_deg:.0} deg, 50 m/deg {pen_deg:.0} deg");
    assert!(pen_deg < plain_deg, "{plain_deg} -> {pen_deg}");
}

#[test]
fn zero_penalty_is_todays_route_bit_for_bit_and_a_penalty_smooths_to_no_more_legs() {
    let field = synthetic::eddy(LENGTH_M, 0.3, 0.0);
    let st = settings(4000.0);
    let (today, _) = route(&field, 1000.0, &st);
    let zero = RouteSettings {
        turn_penalty_m_per_deg: 0.0,
        ..st
    };
    assert_eq!(st.turn_penalty_m_per_deg, 0.0, "the default is no penalty");
    assert_eq!(route(&field, 1000.0, &zero).0, today);
    let pen = RouteSettings {
        turn_penalty_m_per_deg: 50.0,
        ..st
    };
    let (r, _) = route(&field, 1000.0, &pen);
    let (e0, e1) = (today.pairs[0].route.cost, r.pairs[0].route.cost);
    eprintln!(
        "eddy route: {} legs {:.1} kJ ({} lattice edges); 50 m/deg: {} legs {:.1} kJ ({} lattice edges)",
        today.mission.legs.len(),
        e0 / 1e3,
        today.pairs[0].stats.lattice_edges,
        r.mission.legs.len(),
        e1 / 1e3,
        r.pairs[0].stats.lattice_edges
    );
    assert!(r.mission.legs.len() <= today.mission.legs.len());
    assert!((e1 - e0).abs() <= 0.01 * e0, "{e0} -> {e1}");
}

/// missions/netcdf-route.json with `route` replaced, parsed.
fn parse_with_route(route: serde_json::Value) -> Result<glider_plan::app::LoadedMission, String> {
    let repo = crate::common::repo();
    let text = std::fs::read_to_string(repo.join("missions/netcdf-route.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["route"] = route;
    glider_plan::app::parse_mission(
        &v.to_string(),
        "turns.json",
        &repo.join("missions"),
        glider_plan::plan::WaterUse::Route,
    )
    .map_err(|e| e.to_string())
}

#[test]
fn the_mission_route_object_sets_the_turn_penalty_and_refuses_bad_values() {
    use glider_plan::plan::RouteMode;
    use serde_json::json;
    let l = parse_with_route(json!({"mode": "free", "turn_penalty_m_per_deg": 20})).unwrap();
    assert_eq!(l.mission.route, RouteMode::Free);
    assert_eq!(l.turn_penalty_m_per_deg, 20.0);
    let l = parse_with_route(json!({"turn_penalty_m_per_deg": 5.5})).unwrap();
    assert_eq!(l.mission.route, RouteMode::Waypoints);
    assert_eq!(l.turn_penalty_m_per_deg, 5.5);
    let l = parse_with_route(json!("free")).unwrap();
    assert_eq!(
        (l.mission.route, l.turn_penalty_m_per_deg),
        (RouteMode::Free, 0.0)
    );
    for bad in [
        json!({"turn_penalty_m_per_deg": 5000}),
        json!({"turn_penalty_m_per_deg": -1}),
        json!({"turn_penalty_deg": 5}),
        json!({"mode": "sideways"}),
    ] {
        let e = parse_with_route(bad.clone()).unwrap_err();
        eprintln!("{bad}: {e}");
        assert!(e.contains("turns.json"), "{bad}: {e}");
    }
}

/// `route MISSION -o plan.json` on a 5 km lattice (quick) plus `extra`:
/// (exit code, plan.json or Null, stderr).
fn route_cli(
    mission: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> (i32, serde_json::Value, String) {
    let _ = std::fs::remove_file(out);
    let mut args = vec![
        "route",
        mission.to_str().unwrap(),
        "-q",
        "-o",
        out.to_str().unwrap(),
        "--resolution-km",
        "5",
    ];
    args.extend_from_slice(extra);
    let o = crate::common::run(&args);
    let doc = std::fs::read_to_string(out)
        .map(|t| serde_json::from_str(&t).unwrap())
        .unwrap_or(serde_json::Value::Null);
    (
        o.status.code().unwrap_or(-1),
        doc,
        crate::common::stderr(&o),
    )
}

#[test]
fn route_turn_penalty_flag_overrides_the_mission_and_is_in_plan_json() {
    let repo = crate::common::repo();
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo.join("missions/counter-current-grid.json"))
        .unwrap()
        .replace(
            "grids/counter-current.json",
            &repo
                .join("missions/grids/counter-current.json")
                .display()
                .to_string(),
        );
    let plain = dir.path().join("plain.json");
    std::fs::write(&plain, &text).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["route"] = serde_json::json!({"mode": "waypoints", "turn_penalty_m_per_deg": 50});
    let penalised = dir.path().join("penalised.json");
    std::fs::write(&penalised, v.to_string()).unwrap();
    let out = dir.path().join("plan.json");
    let penalty = |d: &serde_json::Value| d["route"]["turn_penalty_m_per_deg"].as_f64();
    // No penalty anywhere: plan.json says 0.
    let (code, base, e) = route_cli(&plain, &out, &[]);
    assert_eq!(code, 0, "{e}");
    assert_eq!(penalty(&base), Some(0.0));
    // The mission's 50 m/deg, and the same from the flag: the same route.
    let (code, m50, e) = route_cli(&penalised, &out, &[]);
    assert_eq!(code, 0, "{e}");
    assert_eq!(penalty(&m50), Some(50.0));
    let (code, f50, e) = route_cli(&plain, &out, &["--turn-penalty", "50"]);
    assert_eq!(code, 0, "{e}");
    assert_eq!(penalty(&f50), Some(50.0));
    assert_eq!(f50["legs"], m50["legs"]);
    assert_eq!(f50["route"]["waypoints"], m50["route"]["waypoints"]);
    // The flag's 0 overrides the mission's 50: the plain route, bit for bit.
    let (code, f0, e) = route_cli(&penalised, &out, &["--turn-penalty", "0"]);
    assert_eq!(code, 0, "{e}");
    assert_eq!(penalty(&f0), Some(0.0));
    assert_eq!(f0["legs"], base["legs"]);
    assert_eq!(f0["route"], base["route"]);
    // The penalty changes the search: the penalised lattice path costs
    // more by the table than the plain one (it trades edge cost for fewer
    // turns), or it is the same path.
    let cost = |d: &serde_json::Value| d["route"]["searches"][0]["table_cost"].as_f64().unwrap();
    assert!(
        cost(&f50) >= cost(&base) * (1.0 - 1e-12),
        "{} {}",
        cost(&f50),
        cost(&base)
    );
    // Out of the mission field's range [0, 1000]: exit 2 naming the flag,
    // nothing written.
    for bad in ["1000.5", "-1", "nan", "inf"] {
        std::fs::write(&out, "before\n").unwrap();
        let o = crate::common::run(&[
            "route",
            plain.to_str().unwrap(),
            "-q",
            "-o",
            out.to_str().unwrap(),
            "--turn-penalty",
            bad,
        ]);
        let e = crate::common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{bad}: {e}");
        assert!(
            e.contains("--turn-penalty") && e.contains("1000"),
            "{bad}: {e}"
        );
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "before\n");
    }
}

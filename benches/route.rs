//! Speed of the route search: a 2000 km x 2000 km box at 10 km (201 x 201
//! nodes, 16 headings) in a depth-varying field that changes in time
//! (daily grids over 10 days), routed end to end on two threads; and the
//! parts: the node currents and cost table, the A* search alone, one edge
//! of the cost table; the A* with a turn penalty; 72 h of
//! reachability from the start; and the search against a 50-member
//! ensemble on the same lattice.

use criterion::{Criterion, criterion_group, criterion_main};
use glider_plan::current::{CurrentField, CurrentGrid, DepthProfile, FieldSeries, Frame};
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
use glider_plan::plan::ensemble::Robust;
use glider_plan::plan::route::*;
use glider_plan::plan::{Mission, Objective, Position, SearchBounds};

const HALF_M: f64 = 1_000_000.0;

/// Eddies on a 20 km grid over the box plus a margin, drifting east a
/// little every day, surface-intensified (4 depths), 11 daily steps.
fn field() -> CurrentField {
    field_shifted(0.0, 0.0)
}

/// [`field`] with every eddy's centre moved `dx`, `dy` m: an ensemble
/// member.
fn field_shifted(dx: f64, dy: f64) -> CurrentField {
    let axis: Vec<f64> = (0..=120)
        .map(|i| -1_200_000.0 + 20_000.0 * i as f64)
        .collect();
    let depth = vec![0.0, 200.0, 500.0, 1000.0];
    let eddies = [
        (-400e3, -300e3, 0.5, 150e3),
        (250e3, 100e3, -0.4, 200e3),
        (-100e3, 500e3, 0.35, 120e3),
        (500e3, -500e3, -0.3, 180e3),
    ];
    let steps: Vec<CurrentField> = (0..=10)
        .map(|day| {
            let shift = 8_000.0 * day as f64;
            let mut nodes = Vec::new();
            for &x in &axis {
                for &y in &axis {
                    let (mut n, mut e) = (0.0, 0.05);
                    for &(cx, cy, v, r) in &eddies {
                        let (dn, de) = (x - cx - dx, y - cy - dy - shift);
                        let k = v / r * (0.5 * (1.0 - (dn * dn + de * de) / (r * r))).exp();
                        n += k * de;
                        e -= k * dn;
                    }
                    let decay: Vec<f64> = depth.iter().map(|d: &f64| (-d / 600.0).exp()).collect();
                    nodes.push(
                        DepthProfile::new(
                            depth.clone(),
                            decay.iter().map(|w| n * w).collect(),
                            decay.iter().map(|w| e * w).collect(),
                            "bench",
                        )
                        .unwrap(),
                    );
                }
            }
            CurrentField::Grid(CurrentGrid {
                frame: Frame::Local,
                axis0: axis.clone(),
                axis1: axis.clone(),
                nodes,
                land: Vec::new(),
            })
        })
        .collect();
    let times = (0..=10).map(|d| d as f64 * 86_400.0).collect();
    CurrentField::Series(FieldSeries::new(times, steps, "bench").unwrap())
}

fn mission(f: &CurrentField) -> Mission {
    let a = Position::Local {
        x_m: -HALF_M / 2.0,
        y_m: -HALF_M / 2.0,
    };
    let b = Position::Local {
        x_m: HALF_M / 2.0,
        y_m: HALF_M / 2.0,
    };
    Mission {
        name: "bench".into(),
        legs: vec![RouteField::leg(f, 0, a, b, 1000.0, 0.0).unwrap()],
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

fn settings() -> RouteSettings {
    RouteSettings {
        resolution_m: Some(10_000.0),
        // 1000 km between the ends plus 500 km each side: 201 x 201 nodes.
        margin_m: Some(500_000.0),
        ..RouteSettings::default()
    }
}

fn bench(c: &mut Criterion) {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let f = field();
    let m = mission(&f);
    let st = settings();
    let p = RouteProblem {
        model: &ecm,
        field: &f,
        mission: &m,
        leg_caps_m: None,
    };
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // The parts, to see where the time goes.
    let (a, b) = (m.legs[0].start, m.legs[0].end);
    let lat = Lattice::between(&a, &b, 10_000.0, 500_000.0, 16, RouteField::extent(&f)).unwrap();
    assert_eq!((lat.rows, lat.cols), (201, 201));
    let depth = (0..lat.len()).map(|_| Some(f64::INFINITY)).collect();
    let graph = RouteGraph::new(lat, depth, m.bounds.depth_m, 20.0);
    let levels: Vec<f64> = (0..16).map(|i| 50.0 + 950.0 * i as f64 / 15.0).collect();
    // The energy cost table for currents up to `vmax` per depth level.
    let table_of = |vmax: &[f64]| {
        CostTable::new(
            &ecm,
            &m.cond,
            &m.bounds,
            false,
            RouteObjective::Energy,
            &st.table_grid,
            vmax,
            st.table_step_mps,
        )
    };
    let mut g = c.benchmark_group("route");
    g.sample_size(10);
    g.bench_function("node_currents_and_table_201x201_2_threads", |bch| {
        bch.iter(|| {
            two.install(|| {
                let cur = NodeCurrents::new(&f, &graph.lattice, &graph.water, &levels).unwrap();
                let t = table_of(&cur.max_speed_mps);
                t.min_per_m()
            })
        })
    });
    let cur = two.install(|| NodeCurrents::new(&f, &graph.lattice, &graph.water, &levels).unwrap());
    let table = two.install(|| table_of(&cur.max_speed_mps));
    let cost = TableCost {
        table: &table,
        currents: &cur,
    };
    let (s, t) = (
        graph.lattice.node_at(&a).unwrap(),
        graph.lattice.node_at(&b).unwrap(),
    );
    let t_goal = t;
    g.bench_function("astar_201x201_one_core", |bch| {
        bch.iter(|| one.install(|| search(&graph, &cost, s, t, 0.0, true).unwrap().cost))
    });
    // The turn penalty (20 m of still-water track per degree): labels per
    // node and incoming heading, 17 times the states of the plain search.
    let per_rad = f64::to_degrees(20.0) * table.still_water_per_m();
    g.bench_function("astar_turn_penalty_201x201_one_core", |bch| {
        bch.iter(|| {
            one.install(|| {
                turns::search_turning(&graph, &cost, s, t, 0.0, true, per_rad)
                    .unwrap()
                    .cost
            })
        })
    });
    g.bench_function("dijkstra_201x201_one_core", |bch| {
        bch.iter(|| one.install(|| search(&graph, &cost, s, t, 0.0, false).unwrap().cost))
    });
    // Where the glider can be within 72 h (the least-energy labels of
    // every node, the front's times): the search to no goal.
    g.bench_function("reach_72h_201x201_one_core", |bch| {
        bch.iter(|| one.install(|| reach::reach(&graph, &cost, s, 0.0, 72.0 * 3600.0).expanded))
    });
    g.bench_function("route_201x201_time_varying_2_threads", |bch| {
        bch.iter(|| two.install(|| route_mission(&p, true, &st).unwrap().mission.legs.len()))
    });
    // 50 members, each the field with its eddies moved up to 60 km
    // (deterministic), on the same 201 x 201 lattice: the members' node
    // currents, the cost table and the search against all of them (mean,
    // one setting per edge shared by the members, as `route` searches),
    // on two threads. Building the members' fields is outside the timing;
    // smoothing (in the mean field, as a single-source route's) is not in.
    let members: Vec<CurrentField> = (0..50)
        .map(|k| {
            let a = k as f64 * 2.399_963; // the golden angle, rad
            let r = 60_000.0 * ((k as f64 + 0.5) / 50.0).sqrt();
            field_shifted(r * a.cos(), r * a.sin())
        })
        .collect();
    let refs: Vec<&CurrentField> = members.iter().collect();
    let w = vec![1.0 / 50.0; 50];
    g.bench_function("ensemble_50_members_201x201_2_threads", |bch| {
        bch.iter(|| {
            two.install(|| {
                let cur = ensemble::member_currents(&refs, &graph, &levels).unwrap();
                let mut vmax = vec![0.0f64; levels.len()];
                for c in &cur {
                    for (a, b) in vmax.iter_mut().zip(&c.max_speed_mps) {
                        *a = a.max(*b);
                    }
                }
                let t = table_of(&vmax);
                // One setting per edge shared by every member, as `route`
                // searches (not each member's own best: the relaxation).
                let costs = ensemble::SharedTableCost {
                    members: cur
                        .iter()
                        .map(|c| TableCost {
                            table: &t,
                            currents: c,
                        })
                        .collect(),
                };
                let obj = ensemble::MemberObjective::new(w.clone(), Robust::Mean, 0.9);
                ensemble::search_members(&graph, &costs, &obj, s, t_goal, 0.0, true)
                    .unwrap()
                    .score
            })
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

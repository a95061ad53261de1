//! Planning across an ensemble (issue 24) on the fixture of
//! tests/data/ensemble (a jet north of the route in members 0-3, south in
//! 4-7; the separate files jets-m0.nc ... jets-m7.nc): bad ensembles
//! refused naming the member, per-member figures equal to the planner's
//! own in that member alone, a one-member ensemble equal to the single
//! source, and the robust route against the mean field's.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::common::{repo, run, stderr};
use glider_plan::app::optimize::{mission_model, plan_document};
use glider_plan::app::{LoadedMission, load_mission};
use glider_plan::model::CycleModelKind;
use glider_plan::plan::WaterUse;
use glider_plan::plan::ensemble::{RobustGoal, spreads};

/// The fixture's member `k` as a current source.
fn member(k: usize) -> Value {
    let p = repo().join(format!("tests/data/ensemble/jets-m{k}.nc"));
    json!({"netcdf": {"path": p.to_str().unwrap()}})
}

/// A netcdf source of the fixture file `name`.
fn file(name: &str) -> Value {
    let p = repo().join("tests/data/ensemble").join(name);
    json!({"netcdf": {"path": p.to_str().unwrap()}})
}

/// The fixture's mission (missions/ensemble-jets.json) with `current` and
/// `objective` replaced, written into `dir`.
fn mission(dir: &Path, name: &str, current: Value, objective: Value) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("missions/ensemble-jets.json")).unwrap();
    let mut m: Value = serde_json::from_str(&text).unwrap();
    m["current"] = current;
    m["objective"] = objective;
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    p
}

fn energy() -> Value {
    json!({"minimize": "energy"})
}

#[test]
fn bad_ensembles_exit_2_naming_the_member_and_change_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let m = |k| member(k);
    let cases: Vec<(Value, Value, &[&str])> = vec![
        (
            json!({"ensemble": [m(0), m(1), m(2), file("jets-salinity.nc")]}),
            energy(),
            &[
                "current.ensemble[3].netcdf.path",
                "jets-salinity.nc",
                "no eastward velocity",
            ],
        ),
        (
            json!({"ensemble": [m(0), m(1), m(2), file("jets-short.nc")]}),
            energy(),
            &[
                "current.ensemble[3]",
                "jets-short.nc",
                "2025-12-24T00:00:00Z",
                "before the other members'",
            ],
        ),
        (
            json!({"ensemble": [m(0), m(1)], "weights": [1, 0]}),
            energy(),
            &["current.weights[1]", "outside the physical range"],
        ),
        (
            json!({"ensemble": [m(0), m(1)], "weights": [1, -2]}),
            energy(),
            &["current.weights[1]"],
        ),
        (
            json!({"ensemble": [m(0), m(1)], "weights": [1, 1, 1]}),
            energy(),
            &["current.weights", "3 weights for 2 members"],
        ),
        (
            json!({"ensemble": [m(0), {"ensemble": [m(1)]}]}),
            energy(),
            &["current.ensemble[1]"],
        ),
        (json!({"ensemble": []}), energy(), &["current.ensemble"]),
        (
            m(0),
            json!({"minimize": "energy", "robust": "p90"}),
            &["objective.robust", "ensemble"],
        ),
        (
            json!({"ensemble": [m(0), m(1)]}),
            json!({"minimize": "energy", "deadline_h": 80, "p_arrive_min": 1.5}),
            &[
                "objective.p_arrive_min",
                "outside the physical range [0, 1]",
            ],
        ),
        (
            json!({"ensemble": [m(0), m(1)]}),
            json!({"minimize": "energy", "p_arrive_min": 0.9}),
            &["objective.p_arrive_min", "needs objective.deadline_h"],
        ),
        (
            json!({"ensemble": [m(0), m(1)]}),
            json!({"minimize": "energy", "alpha": 0.8}),
            &["objective.alpha", "cvar"],
        ),
        (
            json!({"uniform": {"north_mps": "fast", "east_mps": 0}}),
            energy(),
            &["current.uniform.north_mps"],
        ),
    ];
    for (current, objective, want) in cases {
        let p = mission(dir.path(), "bad.json", current, objective);
        let out = dir.path().join("plan.json");
        std::fs::write(&out, "old plan\n").unwrap();
        let o = run(&[
            "optimize",
            p.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "-q",
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{want:?}: {err}");
        for w in want {
            assert!(err.contains(w), "expected `{w}` in: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old plan\n");
    }
}

/// Loads a mission for `optimize`.
fn load(p: &Path) -> LoadedMission {
    load_mission(p, WaterUse::Track).unwrap()
}

#[test]
fn each_member_flies_the_plan_as_the_planner_does_in_that_member_alone() {
    let dir = tempfile::tempdir().unwrap();
    let deadline = json!({"minimize": "energy", "deadline_h": 85});
    let ens_path = mission(
        dir.path(),
        "ens.json",
        json!({"ensemble": [member(0), member(5), member(2)], "weights": [2, 1, 1]}),
        deadline.clone(),
    );
    let ens = load(&ens_path);
    let e = ens.ensemble.as_ref().unwrap();
    assert_eq!(e.names(), ["jets-m0.nc", "jets-m5.nc", "jets-m2.nc"]);
    let w: Vec<f64> = e.members.members().iter().map(|m| m.weight).collect();
    assert_eq!(w, [0.5, 0.25, 0.25]);
    let model = mission_model(&ens, CycleModelKind::Paper, "ens").unwrap();
    for (k, file) in [0usize, 5, 2].into_iter().enumerate() {
        // The plan of member `file` alone, by the single-source planner.
        let single = load(&mission(
            dir.path(),
            "one.json",
            member(file),
            deadline.clone(),
        ));
        let (plan, _) = plan_document(&single, &model, &|| {}).unwrap();
        let s = spreads(
            &model,
            &[&plan],
            &ens.mission.cond,
            &e.members,
            &RobustGoal::default(),
        );
        let run = &s[0].members[k];
        let (pe, pt) = (plan.energy_j.unwrap(), plan.time_s.unwrap());
        assert!(
            (run.energy_j.unwrap() - pe).abs() <= 1e-9 * pe,
            "member {k}"
        );
        assert!((run.time_s.unwrap() - pt).abs() <= 1e-9 * pt, "member {k}");
        assert!(run.arrives && run.reserve_kept);
    }
}

#[test]
fn a_one_member_ensemble_is_the_single_source_plan() {
    let dir = tempfile::tempdir().unwrap();
    let obj = json!({"minimize": "energy", "deadline_h": 80});
    let one = mission(
        dir.path(),
        "one.json",
        json!({"ensemble": [member(0)]}),
        obj.clone(),
    );
    let single = mission(dir.path(), "single.json", member(0), obj);
    let plan_of = |m: &Path, out: &str| -> Value {
        let o = dir.path().join(out);
        let r = run(&[
            "optimize",
            m.to_str().unwrap(),
            "-o",
            o.to_str().unwrap(),
            "-q",
        ]);
        assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
        serde_json::from_str(&std::fs::read_to_string(o).unwrap()).unwrap()
    };
    let mut a = plan_of(&one, "a.json");
    let mut b = plan_of(&single, "b.json");
    let ens = a.as_object_mut().unwrap().remove("ensemble").unwrap();
    assert_eq!(ens["members"].as_array().unwrap().len(), 1);
    assert_eq!(ens["p_arrive"], 1.0);
    assert_eq!(ens["members"][0]["energy_j"], a["total"]["energy_j"]);
    let src = a["current_source"].clone();
    assert_eq!(src["kind"], "ensemble");
    assert_eq!(src["members"][0], b["current_source"]);
    a.as_object_mut().unwrap().remove("current_source");
    b.as_object_mut().unwrap().remove("current_source");
    assert_eq!(a, b);
}

#[test]
fn the_robust_route_arrives_in_90_percent_of_members_the_mean_fields_in_half() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plan.json");
    let m = repo().join("missions/ensemble-jets.json");
    let r = run(&[
        "route",
        m.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
    let e = &plan["ensemble"];
    // The route searched against the members wins by itself once its
    // legs' settings are chosen against the members too (docs/routing.md:
    // 1176.4 kJ mean, every member arriving; the straight leg tightened
    // 2 %, the best before, 1261.5 kJ).
    assert_eq!(
        e["chosen"], "the route searched against the members, settings against the members",
        "{e}"
    );
    assert_eq!(e["p_arrive"], 1.0, "{e}");
    let straight_2 = 1261.5e3;
    assert!(
        e["energy_mean_j"].as_f64().unwrap() < 0.95 * straight_2,
        "{e}"
    );
    let members = e["members"].as_array().unwrap();
    assert_eq!(members.len(), 8);
    let arrive = members.iter().filter(|m| m["arrives"] == true).count();
    assert!(arrive >= 8 * 9 / 10, "{e}");
    assert!(e["p_arrive"].as_f64().unwrap() >= 0.9, "{e}");
    // The mean field's route rides a half-strength jet that exists in
    // half the members: it arrives in those only.
    let mean = e["mean_field"]["p_arrive"].as_f64().unwrap();
    assert!(mean <= 0.625, "{e}");
    // The members' figures: the plan's weighted mean is theirs.
    let mean_e: f64 = members
        .iter()
        .map(|m| m["energy_j"].as_f64().unwrap() / 8.0)
        .sum();
    let got = e["energy_mean_j"].as_f64().unwrap();
    assert!((mean_e - got).abs() <= 1e-9 * got);
    // p90 of eight equal members is the largest (7/8 < 0.9).
    let most = members
        .iter()
        .map(|m| m["energy_j"].as_f64().unwrap())
        .fold(f64::MIN, f64::max);
    assert_eq!(e["energy_p90_j"].as_f64().unwrap(), most);
    assert_eq!(plan["current_source"]["names"][7], "jets-m7.nc");
    assert_eq!(plan["status"], "optimal");
}

/// The lattice search against members (plan::route::ensemble) on the
/// synthetic fields of tests/glider/route.rs: one member is `search`
/// exactly; `mean` equals the single-source A* on the members' weighted
/// mean edge cost (steady fields, where the mean is additive); each
/// member's figures are its own edges flown on its own clock; the same
/// on 1 and 2 threads.
mod lattice {
    use super::super::route::{LENGTH_M, Setup, mission, settings, setup};
    use glider_plan::plan::ensemble::Robust;
    use glider_plan::plan::route::ensemble::{
        MemberCosts, MemberObjective, SharedTableCost, search_members,
    };
    use glider_plan::plan::route::synthetic::{self, Synthetic};
    use glider_plan::plan::route::*;

    /// Each field's lattice set-up (the same lattice: the synthetic
    /// fields share their grid).
    fn setups(fields: &[Synthetic]) -> Vec<Setup> {
        let m = mission(&fields[0], 1000.0);
        let st = settings(5000.0);
        fields
            .iter()
            .map(|f| setup(f, &m, &st, RouteObjective::Energy))
            .collect()
    }

    fn costs(s: &[Setup]) -> Vec<TableCost<'_>> {
        s.iter()
            .map(|s| TableCost {
                table: &s.table,
                currents: &s.currents,
            })
            .collect()
    }

    /// The weighted mean of the members' edge costs, as one edge cost.
    struct MeanCost<'a> {
        members: Vec<TableCost<'a>>,
        weights: Vec<f64>,
    }

    impl EdgeCost for MeanCost<'_> {
        fn cost(&self, e: &EdgeQuery) -> Option<EdgeValue> {
            let mut out = EdgeValue {
                cost: 0.0,
                energy_j: 0.0,
                time_s: 0.0,
                setting: None,
            };
            for (c, w) in self.members.iter().zip(&self.weights) {
                let v = c.cost(e)?;
                out.cost += w * v.cost;
                out.energy_j += w * v.energy_j;
                out.time_s += w * v.time_s;
            }
            Some(out)
        }
        fn lower_bound_per_m(&self) -> f64 {
            self.members
                .iter()
                .map(|c| c.lower_bound_per_m())
                .fold(f64::INFINITY, f64::min)
        }
    }

    #[test]
    fn one_member_is_the_single_source_search_exactly() {
        for field in [
            synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0),
            synthetic::eddy(LENGTH_M, 0.3, 0.0),
        ] {
            let s = setups(std::slice::from_ref(&field));
            let c = costs(&s);
            for astar in [true, false] {
                let one = search(&s[0].graph, &c[0], s[0].start, s[0].goal, 3600.0, astar).unwrap();
                let obj = MemberObjective::new(vec![1.0], Robust::Mean, 0.9);
                let e = search_members(&s[0].graph, &c, &obj, s[0].start, s[0].goal, 3600.0, astar)
                    .unwrap();
                assert_eq!(e.nodes, one.nodes, "{}", field.name);
                assert_eq!(e.score, one.cost);
                assert_eq!(e.cost, [one.cost]);
                assert_eq!(e.energy_j, [one.energy_j]);
                assert_eq!(e.time_s, [one.time_s]);
                assert_eq!(e.arrive_s, std::slice::from_ref(&one.arrive_s));
                assert_eq!(e.expanded, one.expanded);
                assert!(e.nodes.len() > 2);
                // One setting shared by one member is its own best.
                let shared = SharedTableCost { members: costs(&s) };
                let sh = search_members(
                    &s[0].graph,
                    &shared,
                    &obj,
                    s[0].start,
                    s[0].goal,
                    3600.0,
                    astar,
                )
                .unwrap();
                assert_eq!(sh, e);
            }
        }
    }

    /// Five steady eddies, 12 km apart north to south, weights 1..5.
    fn five_eddies() -> (Vec<Synthetic>, Vec<f64>) {
        let fields = (0..5)
            .map(|k| synthetic::eddy(LENGTH_M, 0.3, -24_000.0 + 12_000.0 * k as f64))
            .collect();
        let w: Vec<f64> = (1..=5).map(|k| k as f64 / 15.0).collect();
        (fields, w)
    }

    #[test]
    fn the_mean_is_a_search_on_the_mean_edge_cost_and_members_keep_their_own_figures() {
        let (fields, w) = five_eddies();
        let s = setups(&fields);
        let c = costs(&s);
        let g = &s[0].graph;
        let obj = MemberObjective::new(w.clone(), Robust::Mean, 0.9);
        let e = search_members(g, &c, &obj, s[0].start, s[0].goal, 0.0, true).unwrap();
        let mean = MeanCost {
            members: costs(&s),
            weights: w.clone(),
        };
        let one = search(g, &mean, s[0].start, s[0].goal, 0.0, true).unwrap();
        // Exact: the same least cost (the sums in another order).
        assert!(
            (e.score - one.cost).abs() <= 1e-12 * one.cost,
            "{} vs {}",
            e.score,
            one.cost
        );
        let wsum: f64 = e.cost.iter().zip(&w).map(|(c, w)| c * w).sum();
        assert!((wsum - e.score).abs() <= 1e-12 * e.score);
        // Each member's figures are the path's edges flown in that member
        // alone, on its own clock.
        let lat = &g.lattice;
        for (m, cm) in c.iter().enumerate() {
            let (mut t, mut energy) = (0.0, 0.0);
            for (k, p) in e.nodes.windows(2).enumerate() {
                assert_eq!(t, e.arrive_s[m][k]);
                let mv = (0..lat.moves.len())
                    .find(|&mv| lat.neighbour(p[0], mv) == Some(p[1]))
                    .unwrap();
                let (length_m, bearing_rad) = g.edge_geometry(p[0], mv);
                let v = cm
                    .cost(&EdgeQuery {
                        from: p[0],
                        to: p[1],
                        from_pos: lat.position(p[0]),
                        to_pos: lat.position(p[1]),
                        length_m,
                        bearing_rad,
                        depth_cap_m: g.edge_cap_m(p[0], mv).unwrap(),
                        depart_s: t,
                    })
                    .unwrap();
                t += v.time_s;
                energy += v.energy_j;
            }
            assert_eq!(e.time_s[m], t);
            assert_eq!(e.energy_j[m], energy);
        }
        // The members disagree: the path is not the heaviest member's own.
        let own = search(g, &c[4], s[0].start, s[0].goal, 0.0, true).unwrap();
        assert_ne!(own.nodes, e.nodes);
        // The worst member's cost under `worst` is at most under `mean`.
        let worst = MemberObjective::new(w, Robust::Worst, 0.9);
        let ew = search_members(g, &c, &worst, s[0].start, s[0].goal, 0.0, true).unwrap();
        let max = |v: &[f64]| v.iter().copied().fold(f64::MIN, f64::max);
        assert_eq!(ew.score, max(&ew.cost));
        assert!(ew.score <= max(&e.cost) * (1.0 + 1e-12));
    }

    /// A lattice edge out of `from` by move `mv`, leaving at `t`.
    fn edge_query(g: &RouteGraph, from: usize, mv: usize, t: f64) -> Option<EdgeQuery> {
        let lat = &g.lattice;
        let to = lat.neighbour(from, mv)?;
        let (length_m, bearing_rad) = g.edge_geometry(from, mv);
        Some(EdgeQuery {
            from,
            to,
            from_pos: lat.position(from),
            to_pos: lat.position(to),
            length_m,
            bearing_rad,
            depth_cap_m: g.edge_cap_m(from, mv)?,
            depart_s: t,
        })
    }

    #[test]
    fn a_shared_edge_flies_the_one_member_setting_best_for_all_members() {
        // Brute force over the candidates (each member's own best pair,
        // flown exactly in every member): the edge's values are one
        // candidate's in every member, the one with the least statistic
        // of the members' partial costs.
        let (fields, w) = five_eddies();
        let s = setups(&fields);
        let c = costs(&s);
        let g = &s[0].graph;
        let shared = SharedTableCost { members: costs(&s) };
        let so_far = [1e5, 2e5, 0.0, 3e5, 5e4];
        let at = [0.0, 600.0, 1200.0, 0.0, 300.0];
        let (mut edges, mut compromises) = (0, 0);
        for robust in [Robust::Mean, Robust::Worst] {
            let obj = MemberObjective::new(w.clone(), robust, 0.9);
            for from in (0..g.lattice.len()).step_by(97) {
                for mv in 0..g.lattice.moves.len() {
                    let Some(q) = edge_query(g, from, mv, 0.0) else {
                        continue;
                    };
                    let got = shared.edge(&q, &at, &so_far, &obj);
                    let qs: Vec<EdgeQuery> =
                        at.iter().map(|&t| EdgeQuery { depart_s: t, ..q }).collect();
                    let own: Option<Vec<_>> =
                        c.iter().zip(&qs).map(|(cm, q)| cm.best_pair(q)).collect();
                    let Some(own) = own else {
                        assert!(got.is_none());
                        continue;
                    };
                    let mut best: Option<(f64, Vec<f64>)> = None;
                    for (p, _) in &own {
                        let v: Option<Vec<f64>> = c
                            .iter()
                            .zip(&qs)
                            .map(|(cm, q)| {
                                let (ca, cc) = cm.along_cross(q, p.level);
                                Some(q.length_m * cm.table.fly_pair(*p, ca, cc)?[0])
                            })
                            .collect();
                        let Some(v) = v else { continue };
                        let part: Vec<f64> = v.iter().zip(&so_far).map(|(a, b)| a + b).collect();
                        let sc = obj.score(&part);
                        if best.as_ref().is_none_or(|b| sc < b.0) {
                            best = Some((sc, v));
                        }
                    }
                    let got: Option<Vec<f64>> = got.map(|g| g.iter().map(|v| v.cost).collect());
                    assert_eq!(got, best.as_ref().map(|b| b.1.clone()), "edge {from} {mv}");
                    if let Some((_, v)) = best {
                        edges += 1;
                        // Some member flies another member's setting.
                        let other = (0..c.len()).any(|m| {
                            let (p, q) = (own[m].0, &qs[m]);
                            let (ca, cc) = c[m].along_cross(q, p.level);
                            c[m].table.fly_pair(p, ca, cc).map(|x| q.length_m * x[0]) != Some(v[m])
                        });
                        compromises += usize::from(other);
                    }
                }
            }
        }
        assert!(edges >= 40, "{edges}");
        assert!(compromises > 0, "{compromises} of {edges}");
        // A path against the shared setting: each member's cost at least
        // the members' relaxed (own best per edge) path's statistic, less
        // the table's interpolation (1 %).
        let obj = MemberObjective::new(w.clone(), Robust::Mean, 0.9);
        let sh = search_members(g, &shared, &obj, s[0].start, s[0].goal, 0.0, true).unwrap();
        let relaxed = search_members(g, &c, &obj, s[0].start, s[0].goal, 0.0, true).unwrap();
        assert!(
            sh.score >= 0.99 * relaxed.score,
            "{} vs {}",
            sh.score,
            relaxed.score
        );
        assert!(sh.nodes.len() > 2);
    }

    #[test]
    fn the_search_against_members_is_the_same_on_1_and_2_threads() {
        let fields: Vec<Synthetic> = (0..5)
            .map(|k| {
                synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0 + 5000.0 * k as f64, 0.1, 6.0)
            })
            .collect();
        let s = setups(&fields);
        let w = vec![0.2; 5];
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let c = costs(&s);
                let obj = MemberObjective::new(w.clone(), Robust::P90, 0.9);
                search_members(&s[0].graph, &c, &obj, s[0].start, s[0].goal, 0.0, true).unwrap()
            })
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a, b);
        assert_eq!(a.cost.len(), 5);
        assert!(a.score.is_finite() && a.nodes.len() > 2);
    }

    #[test]
    fn members_node_currents_past_the_memory_limit_are_refused_naming_it() {
        let field = synthetic::eddy(LENGTH_M, 0.3, 0.0);
        let s = setups(std::slice::from_ref(&field));
        let depths = s[0].currents.depths_m.clone();
        // 4 GB over 8 bytes per node, depth and step: members enough to pass it.
        let per_member = s[0].graph.lattice.len() * depths.len() * 8;
        let many = vec![&field.field; (4usize << 30) / per_member + 1];
        let e = glider_plan::plan::route::ensemble::member_currents(&many, &s[0].graph, &depths)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("limit 4096 MB") && e.contains(&format!("{} members", many.len())),
            "{e}"
        );
        // Just under it: sampled (one member stands for the rest).
        assert!(
            glider_plan::plan::route::ensemble::member_currents(&many[..1], &s[0].graph, &depths)
                .is_ok()
        );
    }

    /// The turn penalty in the members' search: one member is the
    /// single-source penalised search (`turns::search_turning`) bit for
    /// bit; with two members a penalty straightens the path.
    mod turning {
        use super::super::super::route::LENGTH_M;
        use super::{costs, setups};
        use glider_plan::plan::ensemble::Robust;
        use glider_plan::plan::route::ensemble::{
            MemberObjective, SharedTableCost, search_members, search_members_turning,
        };
        use glider_plan::plan::route::synthetic;
        use glider_plan::plan::route::turns::{path_turning_rad, search_turning};

        #[test]
        fn one_member_with_a_turn_penalty_is_the_single_source_penalised_search_exactly() {
            for field in [
                synthetic::drifting_eddy(LENGTH_M, 0.3, -20_000.0, 0.1, 6.0),
                synthetic::jet_across(LENGTH_M, 0.45),
            ] {
                let s = setups(std::slice::from_ref(&field));
                let (g, c) = (&s[0].graph, costs(&s));
                let per_rad = f64::to_degrees(50.0) * s[0].table.still_water_per_m();
                assert!(per_rad.is_finite() && per_rad > 0.0);
                let obj = MemberObjective::new(vec![1.0], Robust::Mean, 0.9);
                let shared = SharedTableCost { members: costs(&s) };
                for astar in [true, false] {
                    let one =
                        search_turning(g, &c[0], s[0].start, s[0].goal, 3600.0, astar, per_rad)
                            .unwrap();
                    let e = search_members_turning(
                        g, &shared, &obj, s[0].start, s[0].goal, 3600.0, astar, per_rad,
                    )
                    .unwrap();
                    assert_eq!(e.nodes, one.nodes, "{}", field.name);
                    assert_eq!(e.cost, [one.cost]);
                    assert_eq!(e.energy_j, [one.energy_j]);
                    assert_eq!(e.time_s, [one.time_s]);
                    assert_eq!(e.arrive_s, std::slice::from_ref(&one.arrive_s));
                    assert_eq!(e.expanded, one.expanded);
                    // The score is the penalised cost: the edges' plus
                    // the turns' penalty.
                    let turned = per_rad * path_turning_rad(g, &e.nodes);
                    assert!((e.score - (one.cost + turned)).abs() <= 1e-9 * e.score);
                }
            }
        }

        #[test]
        fn with_two_members_a_turn_penalty_changes_the_path_and_turns_less() {
            let pairs = [
                [
                    synthetic::jet_across(LENGTH_M, 0.35),
                    synthetic::jet_across(LENGTH_M, 0.5),
                ],
                [
                    synthetic::eddy(LENGTH_M, 0.3, -24_000.0),
                    synthetic::eddy(LENGTH_M, 0.3, -12_000.0),
                ],
                [
                    synthetic::eddy(LENGTH_M, 0.3, 0.0),
                    synthetic::jet_across(LENGTH_M, 0.45),
                ],
            ];
            let mut changed = 0;
            for fields in &pairs {
                let s = setups(fields);
                let g = &s[0].graph;
                let shared = SharedTableCost { members: costs(&s) };
                let obj = MemberObjective::new(vec![0.5, 0.5], Robust::Mean, 0.9);
                let plain =
                    search_members(g, &shared, &obj, s[0].start, s[0].goal, 0.0, true).unwrap();
                let a = path_turning_rad(g, &plain.nodes).to_degrees();
                let mean = |p: &[f64]| 0.5 * p[0] + 0.5 * p[1];
                for m_per_deg in [50.0, 200.0] {
                    let per_rad = f64::to_degrees(m_per_deg) * s[0].table.still_water_per_m();
                    let pen = search_members_turning(
                        g, &shared, &obj, s[0].start, s[0].goal, 0.0, true, per_rad,
                    )
                    .unwrap();
                    let b = path_turning_rad(g, &pen.nodes).to_degrees();
                    eprintln!(
                        "{} + {}: plain {a:.0} deg {:.1} kJ; {m_per_deg} m/deg {b:.0} deg {:.1} kJ",
                        fields[0].name,
                        fields[1].name,
                        mean(&plain.cost) / 1e3,
                        mean(&pen.cost) / 1e3
                    );
                    // The penalised path never turns more (the plain
                    // path is a candidate).
                    assert!(b <= a + 1e-9, "{a} deg -> {b} deg");
                    changed += usize::from(pen.nodes != plain.nodes && b < a);
                    // Its score carries the turns' penalty.
                    let turned = per_rad * b.to_radians();
                    assert!((pen.score - (mean(&pen.cost) + turned)).abs() <= 1e-9 * pen.score);
                }
            }
            // Measured: eddy + jet 98 -> 80 deg (782.1 -> 786.8 kJ) at 50
            // and 200 m/deg; two eddies 90 -> 53 deg (975.2 -> 1050.2 kJ)
            // at 200 m/deg; the two jets' path is already straight enough.
            assert!(changed >= 3, "the penalty changes {changed} of 6 paths");
            let s = setups(&pairs[0]);
            let g = &s[0].graph;
            let shared = SharedTableCost { members: costs(&s) };
            let obj = MemberObjective::new(vec![0.5, 0.5], Robust::Mean, 0.9);
            let plain = search_members(g, &shared, &obj, s[0].start, s[0].goal, 0.0, true).unwrap();
            // A zero penalty over the same states: the plain search's cost.
            let zero =
                search_members_turning(g, &shared, &obj, s[0].start, s[0].goal, 0.0, true, 0.0)
                    .unwrap();
            assert!((zero.score - plain.score).abs() <= 1e-9 * plain.score);
        }
    }
}

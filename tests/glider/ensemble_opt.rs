//! `optimize` against an ensemble's members, per leg (issue 24): the
//! scenario allocation (plan::ensemble_alloc) on a small steady ensemble
//! of three uniform currents over three legs — the LP against a brute
//! force over every per-leg single-setting choice, the deadline met in
//! every member with p_arrive_min 1, a one-member ensemble's energy equal
//! to the single source's, and the members' figures of the plan equal to
//! flying it in each member alone.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::common::repo;
use glider_plan::app::optimize::{mission_model, plan_document};
use glider_plan::app::{LoadedMission, load_mission};
use glider_plan::model::{AnyCycleModel, CycleModelKind};
use glider_plan::plan::ensemble::{Robust, RobustGoal, fly_plan_in, spreads, weighted_cvar};
use glider_plan::plan::ensemble_alloc::{LegTable, ScenarioPlan, scenario_plan};
use glider_plan::plan::{SearchSettings, WaterUse, plan_mission};

/// The three members: east, north-west and south currents, m/s.
const MEMBERS: [(f64, f64); 3] = [(0.15, 0.0), (-0.05, 0.12), (0.0, -0.15)];

fn uniform((east, north): (f64, f64)) -> Value {
    json!({"uniform": {"east_mps": east, "north_mps": north}})
}

/// The jet mission's vehicle and bounds with three ~9 km legs (east,
/// north, west), `current` and `objective`, written into `dir`.
fn mission(dir: &Path, name: &str, current: Value, objective: Value) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("missions/ensemble-jets.json")).unwrap();
    let mut m: Value = serde_json::from_str(&text).unwrap();
    // p_arrive_min is for an ensemble only: a single source flies without.
    let mut objective = objective;
    if current.get("ensemble").is_none() {
        objective.as_object_mut().unwrap().remove("p_arrive_min");
    }
    m["current"] = current;
    m["objective"] = objective;
    m["waypoints"] = json!([
        {"name": "A", "lat": 36.0, "lon": 14.2},
        {"name": "B", "lat": 36.0, "lon": 14.3},
        {"name": "C", "lat": 36.08, "lon": 14.3},
        {"name": "D", "lat": 36.08, "lon": 14.2}
    ]);
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    p
}

fn ensemble() -> Value {
    json!({"ensemble": MEMBERS.iter().map(|&c| uniform(c)).collect::<Vec<_>>(),
           "weights": [2, 1, 1]})
}

fn load(p: &Path) -> LoadedMission {
    load_mission(p, WaterUse::Track).unwrap()
}

/// The scenario allocation of a loaded ensemble mission for `goal`.
fn scenario(l: &LoadedMission, model: &AnyCycleModel, goal: &RobustGoal) -> ScenarioPlan {
    let e = l.ensemble.as_ref().unwrap();
    let st = SearchSettings::default();
    let reference = plan_mission(model, &l.mission, &st, &|| {}).unwrap();
    scenario_plan(
        model,
        &l.mission,
        &e.missions,
        &e.members,
        goal,
        &[&reference],
        &st,
    )
    .unwrap()
}

/// Per member (energy, time) of one single-setting choice `pick`.
fn single(tables: &[LegTable], pick: &[usize], m: usize) -> (f64, f64) {
    tables
        .iter()
        .zip(pick)
        .map(|(t, &k)| t.flown[k][m])
        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// Every per-leg single-setting choice, in order.
fn choices(tables: &[LegTable]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    for t in tables {
        out = out
            .into_iter()
            .flat_map(|c| {
                (0..t.settings.len()).map(move |k| {
                    let mut c = c.clone();
                    c.push(k);
                    c
                })
            })
            .collect();
    }
    out
}

/// A goal with every member arriving.
fn goal(robust: Robust, p: Option<f64>) -> RobustGoal {
    RobustGoal {
        robust,
        alpha: 0.75,
        p_arrive_min: p,
        p_reserve_min: None,
    }
}

/// The statistic of per-member energies.
fn stat(robust: Robust, w: &[f64], e: &[f64]) -> f64 {
    let v: Vec<Option<f64>> = e.iter().map(|&x| Some(x)).collect();
    match robust {
        Robust::Mean => e.iter().zip(w).map(|(e, w)| e * w).sum(),
        Robust::Worst => e.iter().copied().fold(f64::MIN, f64::max),
        _ => weighted_cvar(w, &v, 0.75),
    }
}

#[test]
fn the_lp_is_no_worse_than_every_single_setting_choice_and_meets_the_deadline_in_every_member() {
    let dir = tempfile::tempdir().unwrap();
    let free = load(&mission(
        dir.path(),
        "free.json",
        ensemble(),
        json!({"minimize": "energy"}),
    ));
    let model = mission_model(&free, CycleModelKind::Paper, "ens").unwrap();
    let w = [0.5, 0.25, 0.25];
    // Unconstrained: the LP is the per-leg least mean energy exactly.
    let s0 = scenario(&free, &model, &goal(Robust::Mean, None));
    let tables = &s0.tables;
    let sizes: Vec<usize> = tables.iter().map(|t| t.settings.len()).collect();
    assert_eq!(sizes.len(), 3);
    assert!(sizes.iter().all(|&k| (2..=60).contains(&k)), "{sizes:?}");
    let mean_e = |t: &LegTable, k: usize| (0..3).map(|m| w[m] * t.flown[k][m].0).sum::<f64>();
    let bound: f64 = tables
        .iter()
        .map(|t| {
            (0..t.settings.len())
                .map(|k| mean_e(t, k))
                .fold(f64::MAX, f64::min)
        })
        .sum();
    assert!(
        (s0.lp_value - bound).abs() <= 1e-6 * bound,
        "{} {bound}",
        s0.lp_value
    );
    // A deadline between the least-energy choice's worst member time and
    // the fastest choice's: the least-energy choice misses it somewhere.
    let all = choices(tables);
    let worst_t = |c: &[usize]| (0..3).map(|m| single(tables, c, m).1).fold(0.0, f64::max);
    let least_e = all
        .iter()
        .min_by(|a, b| {
            let e = |c: &[usize]| (0..3).map(|m| w[m] * single(tables, c, m).0).sum::<f64>();
            e(a).total_cmp(&e(b))
        })
        .unwrap();
    let fastest = all.iter().map(|c| worst_t(c)).fold(f64::MAX, f64::min);
    let d = 0.5 * (worst_t(least_e) + fastest);
    assert!(worst_t(least_e) > d * 1.01 && fastest < d * 0.99);
    let timed = load(&mission(
        dir.path(),
        "deadline.json",
        ensemble(),
        json!({"minimize": "energy", "deadline_h": d / 3600.0, "p_arrive_min": 1.0}),
    ));
    for robust in [Robust::Mean, Robust::Worst, Robust::Cvar] {
        let g = goal(robust, Some(1.0));
        let s = scenario(&timed, &model, &g);
        assert_eq!(s.tables, *tables, "steady: the same candidates");
        // Brute force over every single-setting choice meeting the deadline
        // in every member.
        let best = all
            .iter()
            .filter(|c| worst_t(c) <= d)
            .map(|c| {
                let e: Vec<f64> = (0..3).map(|m| single(tables, c, m).0).collect();
                stat(robust, &w, &e)
            })
            .fold(f64::MAX, f64::min);
        // Hand bound: the least of each leg's mean energy (mean <= cvar <= worst).
        assert!(best < f64::MAX);
        assert!(
            s.lp_value <= best * (1.0 + 1e-7),
            "{robust:?}: LP {} > brute force {best}",
            s.lp_value
        );
        assert!(s.lp_value >= bound * (1.0 - 1e-7), "{robust:?}");
        // Flown in every member, the plan arrives by the deadline (the
        // planner's 1e-6 slack) and its statistic is the LP's value.
        let sp = spreads(
            &model,
            &[&s.plan],
            &timed.mission.cond,
            &timed.ensemble.as_ref().unwrap().members,
            &g,
        );
        assert_eq!(sp[0].p_arrive, 1.0, "{robust:?}");
        let e: Vec<f64> = sp[0].members.iter().map(|r| r.energy_j.unwrap()).collect();
        let got = stat(robust, &w, &e);
        // At least the LP's value (the plan is one of its points, less the
        // solver's tolerance) and no worse than the brute force.
        assert!(
            got >= s.lp_value * (1.0 - 1e-6),
            "{robust:?}: {got} {}",
            s.lp_value
        );
        assert!(got <= best * (1.0 + 1e-7), "{robust:?}: {got} > {best}");
        eprintln!(
            "{robust:?}: LP {:.1} J, plan {got:.1} J, best single {best:.1} J, bound {bound:.1} J, deadline {:.2} h, settings {sizes:?}",
            s.lp_value,
            d / 3600.0
        );
    }
    // `optimize` itself: the allocation is the chosen candidate, and every
    // member arrives.
    let (_, doc) = plan_document(&timed, &model, &|| {}).unwrap();
    let e = doc.ensemble.unwrap();
    assert_eq!(e.chosen, "the per-leg allocation against the members");
    assert_eq!(e.p_arrive, 1.0);
    assert!(e.members.iter().all(|m| m.arrives));
    assert!(
        e.mean_field.p_arrive < 1.0,
        "the mean field's plan misses it"
    );
}

#[test]
fn the_members_figures_of_the_plan_are_its_flight_in_each_member_alone() {
    let dir = tempfile::tempdir().unwrap();
    let obj = json!({"minimize": "energy", "deadline_h": 30, "p_arrive_min": 0.7});
    let l = load(&mission(dir.path(), "ens.json", ensemble(), obj.clone()));
    let model = mission_model(&l, CycleModelKind::Paper, "ens").unwrap();
    let s = scenario(&l, &model, &goal(Robust::Mean, Some(0.7)));
    let ens = l.ensemble.as_ref().unwrap();
    let sp = spreads(
        &model,
        &[&s.plan],
        &l.mission.cond,
        &ens.members,
        &goal(Robust::Mean, Some(0.7)),
    );
    for (m, &c) in MEMBERS.iter().enumerate() {
        let alone = load(&mission(dir.path(), "one.json", uniform(c), obj.clone()));
        let (e, t) =
            fly_plan_in(&model, &s.plan, &alone.mission.cond, &*alone.mission.ocean).unwrap();
        // The LP's own figures: each leg's parts' fractions of its table.
        let (mut le, mut lt) = (0.0, 0.0);
        for (tab, mix) in s.tables.iter().zip(&s.mix) {
            for &(k, f) in mix {
                le += f * tab.flown[k][m].0;
                lt += f * tab.flown[k][m].1;
            }
        }
        let run = &sp[0].members[m];
        for (a, b) in [
            (e, le),
            (t, lt),
            (e, run.energy_j.unwrap()),
            (t, run.time_s.unwrap()),
        ] {
            assert!((a - b).abs() <= 1e-9 * a, "member {m}: {a} {b}");
        }
    }
}

#[test]
fn a_one_member_ensemble_allocates_the_single_source_plans_energy() {
    let dir = tempfile::tempdir().unwrap();
    let free = json!({"minimize": "energy"});
    let alone = load(&mission(
        dir.path(),
        "free.json",
        uniform(MEMBERS[1]),
        free.clone(),
    ));
    let model = mission_model(&alone, CycleModelKind::Paper, "one").unwrap();
    let t = plan_document(&alone, &model, &|| {})
        .unwrap()
        .0
        .time_s
        .unwrap();
    // A deadline 10 % short of the least-energy plan's time binds.
    let h = 0.9 * t / 3600.0;
    for obj in [
        free,
        json!({"minimize": "energy", "deadline_h": h, "p_arrive_min": 1.0}),
    ] {
        let one = load(&mission(
            dir.path(),
            "one.json",
            json!({"ensemble": [uniform(MEMBERS[1])]}),
            obj.clone(),
        ));
        let single = load(&mission(
            dir.path(),
            "single.json",
            uniform(MEMBERS[1]),
            obj.clone(),
        ));
        let s = scenario(
            &one,
            &model,
            &goal(
                Robust::Mean,
                one.ensemble.as_ref().unwrap().goal.p_arrive_min,
            ),
        );
        let (p, _) = plan_document(&single, &model, &|| {}).unwrap();
        let (a, b) = (s.plan.energy_j.unwrap(), p.energy_j.unwrap());
        let tol = if obj.get("deadline_h").is_some() {
            1e-7
        } else {
            1e-9
        };
        assert!((a - b).abs() <= tol * b, "{obj}: {a} against {b}");
    }
}

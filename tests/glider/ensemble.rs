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

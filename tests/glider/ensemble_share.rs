//! An ensemble plan past one machine (issue 24): `--members K/N` shares
//! merged by `glider-plan merge` give the one-machine plan.json byte for
//! byte (optimize and route, 2 and 3 shares); bad shares exit 2 naming
//! the file and change no file; and a routed plan's per-member figures
//! equal the planner's own in that member alone.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::common::{repo, run, stderr};
use glider_plan::app::optimize::mission_model;
use glider_plan::app::route::{RouteRequest, route};
use glider_plan::app::{LoadedMission, load_mission};
use glider_plan::model::CycleModelKind;
use glider_plan::plan::WaterUse;
use glider_plan::plan::ensemble::{RobustGoal, spreads};
use glider_plan::plan::route::RouteObjective;

/// `missions/NAME` written into `dir` as `as_`, its NetCDF paths made
/// absolute and `edit` applied.
pub fn mission(dir: &Path, name: &str, as_: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("missions").join(name)).unwrap();
    let mut m: Value = serde_json::from_str(&text).unwrap();
    let abs = |v: &mut Value| {
        let p = v["netcdf"]["path"].as_str().unwrap();
        v["netcdf"]["path"] = json!(repo().join("missions").join(p).to_str().unwrap());
    };
    // `get_mut`: indexing a missing key would insert a null there.
    match m["current"].get_mut("ensemble") {
        Some(Value::Array(list)) => list.iter_mut().for_each(abs),
        _ => abs(&mut m["current"]),
    }
    edit(&mut m);
    let p = dir.join(as_);
    std::fs::write(&p, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    p
}

/// Runs the binary; its exit code and stderr.
fn go(args: &[&str]) -> (Option<i32>, String) {
    let o = run(args);
    (o.status.code(), stderr(&o))
}

/// `cmd MISSION` in one run, then for each `n` of `ns` in `n` shares
/// merged: the one run's plan.json text, and per `n` the merged text and
/// the share files.
fn one_and_merged(
    cmd: &str,
    m: &Path,
    ns: &[usize],
    dir: &Path,
) -> (String, Vec<(String, Vec<PathBuf>)>) {
    let ms = m.to_str().unwrap();
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    let whole = dir.join(format!("{cmd}-whole.json"));
    let (code, err) = go(&[cmd, ms, "-o", whole.to_str().unwrap(), "-q"]);
    assert_eq!(code, Some(0), "{err}");
    let mut merges = Vec::new();
    for &n in ns {
        let mut shares = Vec::new();
        for k in 1..=n {
            let s = dir.join(format!("{cmd}-share-{k}-of-{n}.json"));
            let spec = format!("{k}/{n}");
            let (code, err) = go(&[cmd, ms, "--members", &spec, "-o", s.to_str().unwrap(), "-q"]);
            assert_eq!(code, Some(0), "{spec}: {err}");
            shares.push(s);
        }
        let merged = dir.join(format!("{cmd}-merged-{n}.json"));
        // Shares in any order: the last first.
        let mut args = vec!["merge", ms];
        args.extend(shares.iter().rev().map(|s| s.to_str().unwrap()));
        args.extend(["-o", merged.to_str().unwrap(), "-q"]);
        let (code, err) = go(&args);
        assert_eq!(code, Some(0), "merge of {n}: {err}");
        merges.push((read(&merged), shares));
    }
    (read(&whole), merges)
}

#[test]
fn merged_optimize_shares_are_the_one_machine_plan_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    // The jets ensemble with its 80 h deadline and p_arrive_min 0.9: 13
    // candidates (the mean field's plan, the per-leg allocation against
    // the members, the mean field's plan tightened 2, 5 and 10 %, the
    // eight members' own plans), the chosen one the allocation.
    let m = mission(dir.path(), "ensemble-jets.json", "jets.json", |_| {});
    let (whole, merges) = one_and_merged("optimize", &m, &[2, 3], dir.path());
    for (merged, shares) in merges {
        let n = shares.len();
        assert_eq!(merged, whole, "{n} shares");
        let plan: Value = serde_json::from_str(&whole).unwrap();
        assert_eq!(plan["ensemble"]["candidates"], 13);
        assert_eq!(
            plan["ensemble"]["chosen"], "the per-leg allocation against the members",
            "{n} shares"
        );
        // Share 1 holds the mean field's five and its members' own plans;
        // the others only their members'.
        let counts: Vec<usize> = shares
            .iter()
            .map(|s| {
                let r: Value = serde_json::from_str(&std::fs::read_to_string(s).unwrap()).unwrap();
                assert_eq!(r["kind"], "glider-plan/ensemble-share/1");
                r["candidates"].as_array().unwrap().len()
            })
            .collect();
        let want: Vec<usize> = if n == 2 { vec![9, 4] } else { vec![7, 3, 3] };
        assert_eq!(counts, want, "{n} shares");
    }
}

#[test]
fn merged_route_shares_are_the_one_machine_plan_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    // One NetCDF file with a member dimension (eight members), no
    // deadline: the mean field's route, the route searched against the
    // members and the same with its legs' settings chosen against the
    // members, the straight legs and the eight members' own routes.
    let m = mission(dir.path(), "ensemble-members.json", "members.json", |_| {});
    let (whole, merges) = one_and_merged("route", &m, &[2], dir.path());
    assert_eq!(merges[0].0, whole);
    let plan: Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(plan["ensemble"]["candidates"], 12);
    assert_eq!(
        plan["ensemble"]["chosen"],
        "the route searched against the members, settings against the members"
    );
    assert!(plan["route"]["waypoints"].as_array().unwrap().len() >= 2);
}

#[test]
fn bad_shares_exit_2_naming_the_file_and_change_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = mission(d, "ensemble-jets.json", "jets.json", |_| {});
    let ms = m.to_str().unwrap();
    let share = |k: usize, n: usize, mission: &str| {
        let s = d.join(format!(
            "s{k}of{n}-{}",
            Path::new(mission).file_name().unwrap().to_str().unwrap()
        ));
        let spec = format!("{k}/{n}");
        let (code, err) = go(&[
            "optimize",
            mission,
            "--members",
            &spec,
            "-o",
            s.to_str().unwrap(),
            "-q",
        ]);
        assert_eq!(code, Some(0), "{err}");
        s.to_str().unwrap().to_string()
    };
    let (a1, a2) = (share(1, 2, ms), share(2, 2, ms));
    let b3 = share(3, 3, ms);
    // The same mission with another deadline: another hash.
    let other = mission(d, "ensemble-jets.json", "other.json", |v| {
        v["objective"]["deadline_h"] = json!(81)
    });
    let o2 = share(2, 2, other.to_str().unwrap());
    let plan = d.join("plan.json");
    let ps = plan.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec![&a1], vec!["share 2/2 missing"]),
        (vec![&a1, &a2, &a2], vec![&a2, "share 2/2 given twice"]),
        (vec![&a1, &o2], vec![&o2, "another mission", "jets.json"]),
        (vec![&a1, &a2, &b3], vec![&b3, "share 3/3", "same N"]),
        (vec![&a1, ms], vec![ms, "not a share report"]),
    ];
    for (shares, want) in cases {
        std::fs::write(&plan, "old plan\n").unwrap();
        let mut args = vec!["merge", ms];
        args.extend(shares.iter().copied());
        args.extend(["-o", ps]);
        let (code, err) = go(&args);
        assert_eq!(code, Some(2), "{shares:?}: {err}");
        for w in want {
            assert!(err.contains(w), "expected `{w}` in: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(std::fs::read_to_string(&plan).unwrap(), "old plan\n");
    }
    // A merge against the other mission refuses the first mission's shares.
    let (code, err) = go(&["merge", other.to_str().unwrap(), &a1, &a2, "-o", ps]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&a1) && err.contains("another mission"),
        "{err}"
    );
    // --members itself: shares of an ensemble only, 1 <= K <= N <= members.
    let single = mission(d, "ensemble-jets.json", "single.json", |v| {
        v["current"] = v["current"]["ensemble"][0].clone();
        v["objective"] = json!({"minimize": "energy"});
    });
    for (mission, spec, extra, want) in [
        (ms, "0/2", None, "expected K/N with 1 <= K <= N"),
        (ms, "3/2", None, "expected K/N"),
        (ms, "1/9", None, "9 shares of an ensemble of 8 members"),
        (ms, "x", None, "expected K/N"),
        (ms, "1/2", Some("--plot"), "--plot is for the whole plan"),
        (single.to_str().unwrap(), "1/2", None, "not an ensemble"),
    ] {
        std::fs::write(&plan, "old plan\n").unwrap();
        let mut args = vec!["optimize", mission, "--members", spec, "-o", ps];
        let map = d.join("map.png");
        if let Some(flag) = extra {
            args.extend([flag, map.to_str().unwrap()]);
        }
        let (code, err) = go(&args);
        assert_eq!(code, Some(2), "{spec}: {err}");
        assert!(
            err.contains("--members") && err.contains(want),
            "{want}: {err}"
        );
        assert_eq!(std::fs::read_to_string(&plan).unwrap(), "old plan\n");
        assert!(!map.exists());
    }
    let (code, err) = go(&["optimize", ms, "--members", "1/2", "-q"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("-o FILE is needed"), "{err}");
}

/// Loads a mission for `route`.
fn load(p: &Path) -> LoadedMission {
    load_mission(p, WaterUse::Route).unwrap()
}

#[test]
fn each_member_flies_a_routed_plan_as_the_router_does_in_that_member_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let files = [0usize, 5, 2];
    let req = RouteRequest {
        model: CycleModelKind::Paper,
        resolution_km: Some(4.0),
        headings: 16,
        objective: RouteObjective::Energy,
        turn_penalty_m_per_deg: None,
        mission_file: "m".into(),
    };
    let member = |k: usize| {
        let p = repo().join(format!("tests/data/ensemble/jets-m{k}.nc"));
        json!({"netcdf": {"path": p.to_str().unwrap()}})
    };
    // Energy alone (legs flown at the leg cost's settings) and a deadline
    // (the routed legs allocated by the planner): two ways a routed plan
    // is made.
    for objective in [
        json!({"minimize": "energy"}),
        json!({"minimize": "energy", "deadline_h": 85}),
    ] {
        let ens = load(&mission(d, "ensemble-jets.json", "ens.json", |v| {
            v["current"] = json!({"ensemble": files.map(member), "weights": [2, 1, 1]});
            v["objective"] = objective.clone();
        }));
        let e = ens.ensemble.as_ref().unwrap();
        let model = mission_model(&ens, CycleModelKind::Paper, "ens").unwrap();
        for (k, file) in files.into_iter().enumerate() {
            // Member `file`'s own route, by the single-source router.
            let single = load(&mission(d, "ensemble-jets.json", "one.json", |v| {
                v["current"] = member(file);
                v["objective"] = objective.clone();
            }));
            let plan = route(&single, &req, &|_| {}).unwrap().plan;
            assert!(
                plan.legs.len() >= 2,
                "member {file}: a route, not the straight leg"
            );
            let s = spreads(
                &model,
                &[&plan],
                &ens.mission.cond,
                &e.members,
                &RobustGoal::default(),
            );
            let run = &s[0].members[k];
            let (pe, pt) = (plan.energy_j.unwrap(), plan.time_s.unwrap());
            let (re, rt) = (run.energy_j.unwrap(), run.time_s.unwrap());
            assert!(
                (re - pe).abs() <= 1e-9 * pe,
                "member {file}: {re} J vs {pe} J"
            );
            assert!(
                (rt - pt).abs() <= 1e-9 * pt,
                "member {file}: {rt} s vs {pt} s"
            );
            assert!(run.arrives && run.reserve_kept, "member {file} {objective}");
        }
    }
}

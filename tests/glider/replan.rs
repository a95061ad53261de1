//! `replan` and `endurance` on SG561's real dives: replayed one at a time
//! into a folder, each re-plan starts at that dive's surfacing fix and
//! time, drops the waypoints reached and carries the battery used from the
//! dive's own counters; bad input exits 2 naming the file and leaves the
//! export folder as it was.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::common::{exit_2_saying, repo, run, shared_data, stderr, stdout};

pub(super) fn sg561() -> PathBuf {
    shared_data().join("seaglider-sg561")
}

/// The Norwegian Sea mission with its vehicle path made absolute, and
/// `objective` as given.
pub(super) fn mission(dir: &Path, objective: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("missions/norwegian-sea-seaglider.json"))
        .unwrap()
        .replace(
            "../vehicles/seaglider.json",
            &repo().join("vehicles/seaglider.json").display().to_string(),
        )
        .replace(r#"{"minimize": "energy"}"#, objective);
    let p = dir.join("mission.json");
    std::fs::write(&p, text).unwrap();
    p
}

/// (dive, end fix lat, lon, time RFC 3339, 24V used Ah) of each SG561 dive,
/// from its `.log` ($GPS DDMM.MMM, $24V_AH) by hand.
const DIVES: [(u32, f64, f64, &str, f64); 8] = [
    (
        2,
        70.0 + 18.273 / 60.0,
        8.0 + 34.164 / 60.0,
        "2016-05-04T17:47:19Z",
        1.182,
    ),
    (
        3,
        70.0 + 18.048 / 60.0,
        8.0 + 35.862 / 60.0,
        "2016-05-04T18:43:09Z",
        1.261,
    ),
    (
        4,
        70.0 + 17.186 / 60.0,
        8.0 + 37.762 / 60.0,
        "2016-05-04T20:18:13Z",
        1.390,
    ),
    (
        5,
        70.0 + 16.197 / 60.0,
        8.0 + 39.033 / 60.0,
        "2016-05-04T21:52:53Z",
        1.518,
    ),
    (
        6,
        70.0 + 14.016 / 60.0,
        8.0 + 39.008 / 60.0,
        "2016-05-05T01:05:00Z",
        1.693,
    ),
    (
        7,
        70.0 + 11.709 / 60.0,
        8.0 + 38.379 / 60.0,
        "2016-05-05T04:02:18Z",
        1.865,
    ),
    (
        8,
        70.0 + 9.145 / 60.0,
        8.0 + 38.006 / 60.0,
        "2016-05-05T07:01:29Z",
        2.037,
    ),
    (
        9,
        70.0 + 5.700 / 60.0,
        8.0 + 37.002 / 60.0,
        "2016-05-05T11:44:35Z",
        2.319,
    ),
];

pub(super) fn copy_dive(id: u32, to: &Path) {
    for ext in ["eng", "log"] {
        let name = format!("p56100{id:02}.{ext}");
        std::fs::copy(sg561().join(&name), to.join(&name)).unwrap();
    }
}

/// A new folder `dir/name` holding SG561's dives `ids`.
pub(super) fn dives_in(dir: &Path, name: &str, ids: &[u32]) -> PathBuf {
    let logs = dir.join(name);
    std::fs::create_dir(&logs).unwrap();
    for &id in ids {
        copy_dive(id, &logs);
    }
    logs
}

/// Another glider's log: SG561's dive 9 in `dir/other` with its `$ID`
/// made 562, so reading it is an error naming p5610009.log and SG562.
pub(super) fn other_gliders_log(dir: &Path) -> PathBuf {
    let other = dives_in(dir, "other", &[9]);
    let log = other.join("p5610009.log");
    let t = std::fs::read_to_string(&log)
        .unwrap()
        .replace("$ID,561", "$ID,562");
    std::fs::write(&log, t).unwrap();
    other
}

/// `replan M --logs LOGS --quiet` with `extra` flags.
pub(super) fn replan(m: &Path, logs: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "replan",
        m.to_str().unwrap(),
        "--logs",
        logs.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    run(&args)
}

fn metres(lat_a: f64, lon_a: f64, lat_b: f64, lon_b: f64) -> f64 {
    let r = 6_371_000.0;
    let n = (lat_b - lat_a).to_radians() * r;
    let e = (lon_b - lon_a).to_radians() * r * (0.5 * (lat_a + lat_b)).to_radians().cos();
    n.hypot(e)
}

/// Every file under `dir` (its folders walked) with its bytes, sorted: to
/// show a run changed nothing.
pub(super) fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = walk(dir)
        .into_iter()
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

/// The files under `dir`, its folders walked.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn sg561_replayed_dive_by_dive() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path().join("logs");
    let exp = dir.path().join("export");
    std::fs::create_dir(&logs).unwrap();
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let out = dir.path().join("plan.json");
    for (i, &(id, lat, lon, time, used)) in DIVES.iter().enumerate() {
        copy_dive(id, &logs);
        let o = replan(
            &m,
            &logs,
            &[
                "--output",
                out.to_str().unwrap(),
                "--export",
                exp.to_str().unwrap(),
                "--format",
                "seaglider",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "dive {id}: {}", stderr(&o));
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let from = &doc["replanned_from"];
        assert_eq!(from["dive"], id);
        assert_eq!(from["time"], time);
        assert_eq!(doc["start_time"], time);
        let (flat, flon) = (
            from["fix"]["lat_deg"].as_f64().unwrap(),
            from["fix"]["lon_deg"].as_f64().unwrap(),
        );
        assert!(metres(flat, flon, lat, lon) < 1.0, "dive {id}");
        // The first leg starts at the fix.
        let start = &doc["legs"][0]["from"];
        let d = metres(
            start["lat"].as_f64().unwrap(),
            start["lon"].as_f64().unwrap(),
            lat,
            lon,
        );
        assert!(d < 1.0, "dive {id}: first leg starts {d} m from the fix");
        let pack = &from["packs"][0];
        assert_eq!(pack["pack"], "24V");
        assert_eq!(pack["used_ah"].as_f64().unwrap(), used);
        assert_eq!(pack["capacity_ah"].as_f64().unwrap(), 350.0);
        // 10 % reserve: 315 Ah less the used.
        assert!((pack["left_ah"].as_f64().unwrap() - (315.0 - used)).abs() < 1e-9);
        // M1 (70.105 N, 8.64 E, radius 1500 m) is first within 1500 m at
        // dive 9 (1.42 km from it); the earlier fixes are 2.5 km or more off.
        let reached: Vec<&str> = from["reached"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        let legs = doc["legs"].as_array().unwrap().len();
        if id == 9 {
            assert_eq!(reached, ["M1"]);
            assert_eq!(legs, 3);
        } else {
            assert!(reached.is_empty(), "dive {id}: {reached:?}");
            assert_eq!(legs, 4);
        }
        let e = &doc["endurance"];
        if i == 0 {
            assert!(e["measured"].is_null());
        } else {
            assert!(e["measured"][0]["days"].as_f64().unwrap() > 0.0);
        }
        assert!(e["plan"][0]["days"].as_f64().unwrap() > 0.0);
        let targets = std::fs::read_to_string(exp.join("targets")).unwrap();
        assert!(targets.contains("surfacing lat="), "{targets}");
        if i > 0 {
            // The start moved: the diff says so per value.
            assert!(
                stdout(&o).contains("changed: targets: surfacing lat:"),
                "{}",
                stdout(&o)
            );
        }
    }
}

/// The endurance predicted after the first third of the dives (2..4),
/// against the battery the glider actually used by its last dive (9); the
/// numbers docs/validation.md states.
#[test]
fn endurance_after_a_third_against_the_last_dive() {
    let dir = tempfile::tempdir().unwrap();
    for &(id, ..) in &DIVES[..3] {
        copy_dive(id, dir.path());
    }
    let o = run(&[
        "endurance",
        dir.path().to_str().unwrap(),
        "--vehicle",
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["dive"], 4);
    let rate_ah_per_day = v["measured"][0]["ah_per_day"].as_f64().unwrap();
    // (1.390 - 1.182) Ah over 2 h 30 min 54 s.
    let hand = 0.208 / (9054.0 / 86_400.0);
    assert!((rate_ah_per_day - hand).abs() < 1e-9, "{rate_ah_per_day}");
    // Dive 9 surfaced 55 582 s after dive 4: the rate predicts 1.390 +
    // 1.276 = 2.666 Ah used; the counter says 2.319: 0.347 Ah (37 % of the
    // 0.929 Ah used since dive 4) too many. The first dives were shallow
    // trim dives, pumping more per hour than the deep ones after.
    let predicted = 1.390 + rate_ah_per_day * 55_582.0 / 86_400.0;
    assert!((predicted - 2.6669).abs() < 1e-3, "{predicted}");
    let err = (predicted - 2.319) / (2.319 - 1.390);
    assert!((err - 0.374).abs() < 0.005, "{err}");
    let days = v["measured"][0]["days"].as_f64().unwrap();
    // 313.61 Ah left above the reserve at that rate.
    assert!((days - 313.61 / hand).abs() < 1e-6, "{days}");
}

#[test]
fn battery_objective_takes_the_battery_left() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dives_in(dir.path(), "logs", &[8, 9]);
    let m = mission(dir.path(), r#"{"minimize": "time", "battery_j": 1000000}"#);
    let o = replan(&m, &logs, &["--json", "--reserve", "0.2"]);
    let doc: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let pack = &doc["replanned_from"]["packs"][0];
    // (350 * 0.8 - 2.319) Ah at 12.9 V.
    let left_j = (280.0 - 2.319) * 12.9 * 3600.0;
    assert!((pack["left_j"].as_f64().unwrap() - left_j).abs() < 1e-3);
    assert_eq!(doc["replanned_from"]["reserve_fraction"], 0.2);
    // 12.9 MJ is far more than the legs need: the fastest plan is optimal.
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(doc["status"], "optimal");
}

#[test]
fn bad_input_names_the_file_and_changes_no_export() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dives_in(dir.path(), "logs", &[8]);
    let exp = dir.path().join("export");
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let ex = ["--export", exp.to_str().unwrap(), "--format", "seaglider"];
    let o = replan(&m, &logs, &ex);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&exp);
    assert_eq!(before.len(), 5);

    let other = other_gliders_log(dir.path());
    let o = replan(&m, &other, &ex);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("p5610009.log") && e.contains("SG562"), "{e}");
    assert_eq!(snapshot(&exp), before);

    // A dive older than the plan: the mission starts after it.
    let late = std::fs::read_to_string(&m).unwrap().replacen(
        "\"waypoints\"",
        "\"start_time\": \"2016-06-01T00:00:00Z\", \"waypoints\"",
        1,
    );
    let m2 = dir.path().join("late.json");
    std::fs::write(&m2, late).unwrap();
    let o = replan(&m2, &logs, &ex);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("p5610008.log") && e.contains("older than the plan"),
        "{e}"
    );
    assert_eq!(snapshot(&exp), before);

    // A dive older than the plan.json an earlier re-plan wrote.
    let plan = dir.path().join("plan.json");
    let newer = dives_in(dir.path(), "newer", &[9]);
    let o = replan(&m, &newer, &["--output", plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = replan(&m, &logs, &["--output", plan.to_str().unwrap()]);
    exit_2_saying(&o, "p5610008.log");

    // No fix.
    let nofix = dives_in(dir.path(), "nofix", &[9]);
    let log = nofix.join("p5610009.log");
    let t: String = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("$GPS,"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&log, t).unwrap();
    let o = replan(&m, &nofix, &ex);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("p5610009.log") && e.contains("$GPS"), "{e}");
    assert_eq!(snapshot(&exp), before);
}

#[test]
fn basestation_nc_gives_the_same_start_and_battery() {
    let dir = tempfile::tempdir().unwrap();
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let o = replan(&m, &sg561().join("nc"), &["--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let from = &doc["replanned_from"];
    assert_eq!(from["dive"], 9);
    assert!(from["file"].as_str().unwrap().ends_with("p5610009.nc"));
    assert_eq!(from["packs"][0]["used_ah"].as_f64().unwrap(), 2.319);
    assert_eq!(from["packs"][0]["capacity_ah"].as_f64().unwrap(), 350.0);
    let (_, lat, lon, ..) = DIVES[7];
    let d = metres(
        from["fix"]["lat_deg"].as_f64().unwrap(),
        from["fix"]["lon_deg"].as_f64().unwrap(),
        lat,
        lon,
    );
    // The basestation's final GPS is the .log's $GPS.
    assert!(d < 1.0, "{d} m");
}

/// A grid file over the Norwegian Sea mission (69.8..70.5 N, 8..10.2 E)
/// of `f(lat, lon)` = (north, east), m/s.
fn grid_file(path: &Path, f: impl Fn(f64, f64) -> (f64, f64)) {
    let lat: Vec<f64> = (0..=14).map(|i| 69.8 + 0.05 * i as f64).collect();
    let lon: Vec<f64> = (0..=22).map(|j| 8.0 + 0.1 * j as f64).collect();
    let layer = |k: usize| -> Vec<Vec<f64>> {
        lat.iter()
            .map(|&a| {
                lon.iter()
                    .map(|&o| {
                        let c = f(a, o);
                        if k == 0 { c.0 } else { c.1 }
                    })
                    .collect()
            })
            .collect()
    };
    let v =
        serde_json::json!({"lat": lat, "lon": lon, "north_mps": layer(0), "east_mps": layer(1)});
    std::fs::write(path, v.to_string()).unwrap();
}

/// The energy of `plan`'s settings flown on `truth`'s legs (the same
/// geometry, the true current), J.
fn energy_in(
    plan: &glider_plan::plan::Plan,
    truth: &glider_plan::app::LoadedMission,
    model: &glider_plan::model::AnyCycleModel,
) -> f64 {
    let mut e = 0.0;
    for (p, leg) in plan.legs.iter().zip(&truth.mission.legs) {
        for part in p.parts.as_ref().unwrap() {
            let f = glider_plan::plan::leg::fly_leg(
                model,
                leg,
                &part.flight.setting,
                &truth.mission.cond,
            )
            .unwrap();
            e += part.fraction * f.energy_j.total;
        }
    }
    e
}

/// On a forecast that is the truth plus a smooth bias, the forecast
/// corrected by SG561's dives 6-8 plans legs that cost less in the truth
/// than the plan made in the raw forecast. The truth is SG561's own mean
/// DAC over those dives (-0.168, -0.030) m/s (the `dac` command's
/// dead-reckoned estimates), so each dive measures it to within 4 cm/s.
#[test]
fn corrected_forecast_plans_cheaper_legs_in_the_truth() {
    use glider_plan::app::replan::{ReplanRequest, replan};
    let dir = tempfile::tempdir().unwrap();
    let logs = dives_in(dir.path(), "logs", &[6, 7, 8]);
    let truth = |_: f64, _: f64| (-0.168, -0.030);
    // The bias: about 0.15 m/s north-east, turning over ~100 km.
    let bias = |lat: f64, lon: f64| {
        (
            0.12 + 0.03 * ((lat - 70.0) * 10.0).sin(),
            0.10 + 0.02 * ((lon - 9.0) * 3.0).cos(),
        )
    };
    grid_file(&dir.path().join("truth.json"), truth);
    grid_file(&dir.path().join("forecast.json"), |a, o| {
        let (t, b) = (truth(a, o), bias(a, o));
        (t.0 + b.0, t.1 + b.1)
    });
    let base = std::fs::read_to_string(mission(dir.path(), r#"{"minimize": "energy"}"#)).unwrap();
    let with = |grid: &str| {
        let p = dir.path().join(format!("m-{grid}"));
        let t = base.replace(
            r#"{"uniform": {"north_mps": 0.04, "east_mps": 0.08}}"#,
            &format!(r#"{{"grid": {{"file": "{grid}"}}}}"#),
        );
        assert!(t.contains(grid));
        std::fs::write(&p, t).unwrap();
        p
    };
    let req = |m: PathBuf, correct: bool| ReplanRequest {
        mission: m,
        logs: logs.clone(),
        reserve_fraction: 0.1,
        dives_measured: 5,
        model: glider_plan::model::CycleModelKind::Paper,
        previous: None,
        correct,
    };
    let quiet = |_: &str| {};
    let corrected = replan(&req(with("forecast.json"), true), &quiet).unwrap();
    let raw = replan(&req(with("forecast.json"), false), &quiet).unwrap();
    let truth_m = replan(&req(with("truth.json"), false), &quiet).unwrap();
    let c = &corrected
        .doc
        .replanned_from
        .as_ref()
        .unwrap()
        .current_correction;
    assert!(c.applied && c.dives_used == 3, "{c:?}");
    assert_eq!((c.length_km, c.time_days), (20.0, 2.0));
    let r = &raw.doc.replanned_from.as_ref().unwrap().current_correction;
    assert!(!r.applied && r.not_applied.is_some());
    assert_eq!(corrected.plan.legs.len(), 4);
    let model = glider_plan::app::optimize::mission_model(
        &truth_m.loaded,
        glider_plan::model::CycleModelKind::Paper,
        "truth",
    )
    .unwrap();
    let (e_raw, e_corr) = (
        energy_in(&raw.plan, &truth_m.loaded, &model),
        energy_in(&corrected.plan, &truth_m.loaded, &model),
    );
    let e_best = energy_in(&truth_m.plan, &truth_m.loaded, &model);
    eprintln!("in the truth: raw {e_raw} J, corrected {e_corr} J, truth's own plan {e_best} J");
    assert!(e_corr < e_raw, "corrected {e_corr} J, raw {e_raw} J");
    // No plan beats the one made in the truth itself.
    assert!(e_best <= e_corr * (1.0 + 1e-9));
}

/// The plan.json at `out` once it says it was re-planned from dive `id`:
/// waits on the file (a bounded loop, 240 s at most: generous on a loaded
/// machine, never a measure of speed).
fn plan_from_dive(out: &Path, id: u32, child: &mut std::process::Child) -> Value {
    for _ in 0..2400 {
        if let Ok(t) = std::fs::read_to_string(out)
            && let Ok(doc) = serde_json::from_str::<Value>(&t)
            && doc["replanned_from"]["dive"] == id
        {
            return doc;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the watch ended before dive {id}"
        );
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    panic!("no re-plan from dive {id} in 240 s");
}

/// `replan --watch` on SG561's dives landing one at a time (each file
/// renamed into the folder, as a whole): every re-plan starts at that
/// dive's fix and time, drops the waypoints reached, carries the battery
/// from the counters, rewrites the export, and SIGTERM stops it cleanly
/// with one summary line per surfacing.
#[test]
fn watch_replans_at_each_surfacing_and_stops_on_sigterm() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path().join("logs");
    let staging = dir.path().join("staging");
    let exp = dir.path().join("export");
    std::fs::create_dir(&logs).unwrap();
    std::fs::create_dir(&staging).unwrap();
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let out = dir.path().join("plan.json");
    let land = |id: u32| {
        copy_dive(id, &staging);
        for ext in ["eng", "log"] {
            let name = format!("p56100{id:02}.{ext}");
            std::fs::rename(staging.join(&name), logs.join(&name)).unwrap();
        }
    };
    land(DIVES[0].0);
    let err_file = std::fs::File::create(dir.path().join("stderr")).unwrap();
    let mut child = std::process::Command::new(super::common::bin())
        .args([
            "replan",
            m.to_str().unwrap(),
            "--logs",
            logs.to_str().unwrap(),
            "--watch",
            "--quiet",
            "--output",
            out.to_str().unwrap(),
            "--export",
            exp.to_str().unwrap(),
            "--format",
            "seaglider",
        ])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(err_file)
        .spawn()
        .unwrap();
    for (i, &(id, lat, lon, time, used)) in DIVES.iter().enumerate() {
        if i > 0 {
            land(id);
        }
        let doc = plan_from_dive(&out, id, &mut child);
        let from = &doc["replanned_from"];
        assert_eq!(from["time"], time);
        assert_eq!(doc["start_time"], time);
        let f = &from["fix"];
        let d = metres(
            f["lat_deg"].as_f64().unwrap(),
            f["lon_deg"].as_f64().unwrap(),
            lat,
            lon,
        );
        assert!(d < 1.0, "dive {id}: {d} m from the fix");
        let start = &doc["legs"][0]["from"];
        let d = metres(
            start["lat"].as_f64().unwrap(),
            start["lon"].as_f64().unwrap(),
            lat,
            lon,
        );
        assert!(d < 1.0, "dive {id}: first leg starts {d} m from the fix");
        assert_eq!(from["packs"][0]["used_ah"].as_f64().unwrap(), used);
        let reached = from["reached"].as_array().unwrap().len();
        assert_eq!(reached, usize::from(id == 9), "dive {id}");
        assert_eq!(doc["legs"].as_array().unwrap().len(), 4 - reached);
    }
    let killed = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let mut status = None;
    for _ in 0..2400 {
        status = child.try_wait().unwrap();
        if status.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let status = status.expect("the watch stops within 240 s of SIGTERM");
    let err = std::fs::read_to_string(dir.path().join("stderr")).unwrap();
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.contains("watch stopped"), "{err}");
    let mut text = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut text).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), DIVES.len(), "{text}");
    for (l, &(id, ..)) in lines.iter().zip(&DIVES) {
        assert!(l.starts_with(&format!("replan: dive {id} ")), "{l}");
        assert!(l.contains("; plan: "), "{l}");
    }
    // The export is there; no temporary is left behind.
    let targets = std::fs::read_to_string(exp.join("targets")).unwrap();
    assert!(targets.contains("surfacing lat="), "{targets}");
    for d in [&exp, &logs, &dir.path().to_path_buf()] {
        for e in std::fs::read_dir(d).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!n.contains(".tmp-"), "{n} left in {}", d.display());
        }
    }
}

/// `currents --logs`: the mission's uniform forecast (0.08 E, 0.04 N)
/// corrected by SG561's eight dives at its 25 x 25 nodes; the map is drawn.
#[test]
fn currents_with_logs_shows_the_corrected_field() {
    let dir = tempfile::tempdir().unwrap();
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let (csv, png) = (dir.path().join("c.csv"), dir.path().join("c.png"));
    let o = run(&[
        "currents",
        m.to_str().unwrap(),
        "--logs",
        sg561().to_str().unwrap(),
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("corrected by 8 dives (L 20 km, T 2 d)"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 625);
    // The newest surfacing's moment, and a correction of up to 0.29 m/s
    // (toward SG561's southward DACs of -0.1 to -0.2 m/s north).
    assert!(rows.iter().all(|r| r[2] == "2016-05-05T11:44:35Z"));
    let off = rows
        .iter()
        .map(|r| {
            let (e, n): (f64, f64) = (r[3].parse().unwrap(), r[4].parse().unwrap());
            (e - 0.08).hypot(n - 0.04)
        })
        .fold(0.0, f64::max);
    assert!(off > 0.2 && off < 0.35, "{off}");
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
}

/// `replan --report --plot`: the report of the re-plan is the one
/// `optimize` writes (it fits 1280 px, energy first), with the re-plan's
/// warnings in it; the map is a PNG; both are written with the plan.
#[test]
fn replan_writes_the_report_and_map_of_the_replan() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dives_in(dir.path(), "logs", &DIVES.map(|d| d.0));
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let (plan, html, png) = (
        dir.path().join("plan.json"),
        dir.path().join("r.html"),
        dir.path().join("map.png"),
    );
    let o = replan(
        &m,
        &logs,
        &[
            "--output",
            plan.to_str().unwrap(),
            "--report",
            html.to_str().unwrap(),
            "--plot",
            png.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let text = std::fs::read_to_string(&html).unwrap();
    super::pictures::check_report_fits(&text);
    let html_doc = super::pictures::parse(&text);
    // The report's leg table is the re-plan's: one row per leg of plan.json,
    // the first from the surfacing.
    let legs = doc["legs"].as_array().unwrap();
    let rows = html_doc
        .descendants()
        .find(|n| n.attribute("class") == Some("legs"))
        .expect("leg table")
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .count();
    assert_eq!(rows, legs.len() + 1, "a header row and one per leg");
    assert!(
        text.contains("surfacing"),
        "the first leg starts at the surfacing"
    );
    // The summary says where the re-plan starts, what it dropped and the
    // battery (SG561 dive 9: M1 reached, 2.319 of 350 Ah used by its log).
    let from = &doc["replanned_from"];
    assert_eq!(from["dive"], 9);
    assert!(
        text.contains("<td>re-planned from</td><td>dive 9 ("),
        "{text}"
    );
    assert!(text.contains("<td>waypoints reached</td><td>M1</td>"));
    assert!(text.contains("24V: used 2.319 of 350 Ah"));
    let warnings = doc["warnings"].as_array().unwrap();
    // The report's warning box lists exactly the plan's warnings, in order.
    // (SG561's re-plan warns of nothing: then there is no box at all; the
    // box's text is tested on the forecast reports in pictures.rs.)
    let shown: Vec<&str> = html_doc
        .descendants()
        .find(|n| n.attribute("id") == Some("warnings"))
        .map(|b| {
            b.descendants()
                .filter(|n| n.has_tag_name("li"))
                .map(|n| n.text().unwrap_or(""))
                .collect()
        })
        .unwrap_or_default();
    let want: Vec<&str> = warnings.iter().map(|w| w.as_str().unwrap()).collect();
    assert_eq!(shown, want);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

//! `replan` and `endurance` on SG561's real dives: replayed one at a time
//! into a folder, each re-plan starts at that dive's surfacing fix and
//! time, drops the waypoints reached and carries the battery used from the
//! dive's own counters; bad input exits 2 naming the file and leaves the
//! export folder as it was.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::common::{repo, run, shared_data, stderr, stdout};

fn sg561() -> PathBuf {
    shared_data().join("seaglider-sg561")
}

/// The Norwegian Sea mission with its vehicle path made absolute, and
/// `objective` as given.
fn mission(dir: &Path, objective: &str) -> PathBuf {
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

fn copy_dive(id: u32, to: &Path) {
    for ext in ["eng", "log"] {
        let name = format!("p56100{id:02}.{ext}");
        std::fs::copy(sg561().join(&name), to.join(&name)).unwrap();
    }
}

fn replan(m: &Path, logs: &Path, extra: &[&str]) -> std::process::Output {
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

fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (p.display().to_string(), std::fs::read(&p).unwrap())
        })
        .collect();
    v.sort();
    v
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
    let logs = dir.path().join("logs");
    std::fs::create_dir(&logs).unwrap();
    copy_dive(8, &logs);
    copy_dive(9, &logs);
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
    let logs = dir.path().join("logs");
    let exp = dir.path().join("export");
    std::fs::create_dir(&logs).unwrap();
    copy_dive(8, &logs);
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    let ex = ["--export", exp.to_str().unwrap(), "--format", "seaglider"];
    let o = replan(&m, &logs, &ex);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = snapshot(&exp);
    assert_eq!(before.len(), 5);

    // Another glider's log.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    copy_dive(9, &other);
    let log = other.join("p5610009.log");
    let t = std::fs::read_to_string(&log)
        .unwrap()
        .replace("$ID,561", "$ID,562");
    std::fs::write(&log, t).unwrap();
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
    let newer = dir.path().join("newer");
    std::fs::create_dir(&newer).unwrap();
    copy_dive(9, &newer);
    let o = replan(&m, &newer, &["--output", plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = replan(&m, &logs, &["--output", plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("p5610008.log"), "{}", stderr(&o));

    // No fix.
    let nofix = dir.path().join("nofix");
    std::fs::create_dir(&nofix).unwrap();
    copy_dive(9, &nofix);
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

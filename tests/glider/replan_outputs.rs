//! `replan`'s outputs are reserved before it plans (a bad `--plot` exits 2
//! before the logs are read, nothing changed), and a Slocum segment with
//! no GPS fix is left out with a warning naming its file.

use std::time::{Duration, Instant};

use super::common::{bin, exit_2_saying, repo, run, stderr, stdout};
use super::replan::{copy_dive, mission, other_gliders_log, replan, snapshot};
use glider_plan::io::logs::ReadOptions;
use glider_plan::io::logs::surfacing::read_surfacings;
use serde_json::Value;

#[test]
fn replan_refuses_a_bad_plot_before_reading_the_logs_and_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    // Logs of another glider: reading them is an error naming the log, so
    // an error naming --plot instead shows the outputs came first.
    let other = other_gliders_log(dir.path());
    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, "an earlier plan\n").unwrap();
    let before = snapshot(dir.path());
    let missing = dir.path().join("no-such-folder/map.png");
    let as_txt = dir.path().join("map.txt");
    // `replan M --logs OTHER -o plan.json --plot` and the plot's file.
    let (m, other, plan_s) = (
        m.to_str().unwrap(),
        other.to_str().unwrap(),
        plan.to_str().unwrap(),
    );
    let base = ["replan", m, "--logs", other, "-o", plan_s, "--plot"];
    for (plot, needle) in [(&missing, "no-such-folder"), (&as_txt, ".svg or .png")] {
        for watch in [false, true] {
            let mut args = base.to_vec();
            args.push(plot.to_str().unwrap());
            if watch {
                args.push("--watch");
            }
            // With --watch too: refused at once, not at every surfacing
            // (a watch that started would never exit).
            let mut child = std::process::Command::new(bin())
                .args(&args)
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            let start = Instant::now();
            while child.try_wait().unwrap().is_none() {
                if start.elapsed() > Duration::from_secs(120) {
                    child.kill().unwrap();
                    panic!("replan {args:?} did not exit");
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let o = child.wait_with_output().unwrap();
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
            assert!(e.contains("--plot") && e.contains(needle), "{e}");
            assert!(!e.contains("p5610009.log"), "the logs were read first: {e}");
            assert_eq!(snapshot(dir.path()), before, "{args:?}");
        }
    }
    // The same logs with a good --plot: now the logs' error, the plan
    // still as it was.
    let good = dir.path().join("map.png");
    let mut args = base.to_vec();
    args.push(good.to_str().unwrap());
    let o = run(&args);
    exit_2_saying(&o, "p5610009.log");
    assert_eq!(snapshot(dir.path()), before);
}

/// The comet's segments with no GPS fix, from its segments_summary.csv
/// (`n_gps_fixes` 0: the short surface-only files between dives).
const NO_FIX: [&str; 4] = [
    "comet-2016-174-05-003",
    "comet-2016-174-05-005",
    "comet-2016-174-05-007",
    "comet-2016-174-05-009",
];

#[test]
fn slocum_segments_with_no_fix_are_warned_naming_their_files() {
    let raw = repo().join("tests/data/slocum-comet/raw");
    let (all, warnings) = read_surfacings(&raw, &ReadOptions::default()).unwrap();
    // Ten segments, four without a fix: six surfacings, four warnings.
    assert_eq!(
        all.len(),
        6,
        "{:?}",
        all.iter().map(|s| &s.file).collect::<Vec<_>>()
    );
    assert_eq!(warnings.len(), 4, "{warnings:#?}");
    for (w, stem) in warnings.iter().zip(NO_FIX) {
        assert!(
            w.contains(&format!("{stem}.dbd")) && w.contains("no valid GPS fix"),
            "{w}"
        );
    }
    // The newest is segment 008's last fix (segments_summary.csv:
    // gps_last_lat 54.7430367, gps_last_lon 15.1027833), not 009's.
    let newest = all.last().unwrap();
    assert!(
        newest.file.ends_with("comet-2016-174-05-008.dbd"),
        "{:?}",
        newest.file
    );
    let f = newest.dive.end_fix;
    assert!((f.lat_deg - 54.7430367).abs() < 1e-6, "{}", f.lat_deg);
    assert!((f.lon_deg - 15.1027833).abs() < 1e-6, "{}", f.lon_deg);
    // A Seaglider folder has no such warning.
    let sg = tempfile::tempdir().unwrap();
    copy_dive(8, sg.path());
    let (sg_all, sg_warn) = read_surfacings(sg.path(), &ReadOptions::default()).unwrap();
    assert_eq!((sg_all.len(), sg_warn.len()), (1, 0));

    // The re-plan and the endurance say them on stderr, and plan.json
    // carries them among its warnings.
    let dir = tempfile::tempdir().unwrap();
    let (vehicle, _) = super::slocum_vehicle::make_vehicle(dir.path());
    let m = super::slocum_vehicle::mission(dir.path(), vehicle.to_str().unwrap());
    let o = replan(&m, &raw, &["--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let listed: Vec<&str> = doc["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str())
        .filter(|w| w.contains("no valid GPS fix"))
        .collect();
    assert_eq!(listed.len(), 4, "{:#?}", doc["warnings"]);
    let e = stderr(&o);
    for stem in NO_FIX {
        assert!(e.contains(&format!("{stem}.dbd")), "{e}");
    }
    let o = run(&[
        "endurance",
        raw.to_str().unwrap(),
        "--vehicle",
        vehicle.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.matches("no valid GPS fix").count(), 4, "{e}");
}

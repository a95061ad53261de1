//! `replan`'s outputs are reserved before it plans (a bad `--plot` exits 2
//! before the logs are read, nothing changed).

use std::path::Path;
use std::time::{Duration, Instant};

use super::common::{bin, run, stderr};
use super::replan::{copy_dive, mission};

/// Every file under `dir` with its bytes, sorted.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = walk(dir)
        .into_iter()
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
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
fn replan_refuses_a_bad_plot_before_reading_the_logs_and_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = mission(dir.path(), r#"{"minimize": "energy"}"#);
    // Logs of another glider: reading them is an error naming the log, so
    // an error naming --plot instead shows the outputs came first.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    copy_dive(9, &other);
    let log = other.join("p5610009.log");
    let t = std::fs::read_to_string(&log)
        .unwrap()
        .replace("$ID,561", "$ID,562");
    std::fs::write(&log, t).unwrap();
    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, "an earlier plan\n").unwrap();
    let before = snapshot(dir.path());
    let missing = dir.path().join("no-such-folder/map.png");
    let as_txt = dir.path().join("map.txt");
    for (plot, needle) in [(&missing, "no-such-folder"), (&as_txt, ".svg or .png")] {
        for watch in [false, true] {
            let mut args = vec![
                "replan",
                m.to_str().unwrap(),
                "--logs",
                other.to_str().unwrap(),
                "-o",
                plan.to_str().unwrap(),
                "--plot",
                plot.to_str().unwrap(),
            ];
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
    let o = run(&[
        "replan",
        m.to_str().unwrap(),
        "--logs",
        other.to_str().unwrap(),
        "-o",
        plan.to_str().unwrap(),
        "--plot",
        good.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("p5610009.log"), "{}", stderr(&o));
    assert_eq!(snapshot(dir.path()), before);
}

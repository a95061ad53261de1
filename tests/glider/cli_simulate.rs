//! `glider-plan simulate` and `evaluate --model` from the outside.

use crate::common::*;

#[test]
fn simulate_writes_csv_json_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let svg = dir.path().join("run.svg");
    let o = run(&[
        "simulate",
        "--speed",
        "0.4",
        "--gamma",
        "25",
        "--depth",
        "200",
        "--current-north",
        "0.1",
        "--sample-interval",
        "10",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let c = &v["cycles"][0];
    for p in ["descent_end", "ascent_end"] {
        for k in ["speed_mps", "gamma_deg", "pitch_deg", "time_s"] {
            assert!(c[p][k].is_number(), "{p}.{k}");
        }
        assert!(rel(c[p]["speed_mps"].as_f64().unwrap(), 0.4) < 0.02);
    }
    let nav = c["time_s"]["navigation_s"].as_f64().unwrap();
    let north = c["ground_displacement"]["north_m"].as_f64().unwrap();
    assert!(nav > 1000.0 && north > 0.1 * nav);
    let e = &c["energy_j"];
    let sum: f64 = ["buoyancy", "pitch", "control", "sensors", "comms"]
        .iter()
        .map(|k| e[k].as_f64().unwrap())
        .sum();
    assert!(rel(sum, e["total"].as_f64().unwrap()) < 1e-9);
    assert_eq!(v["plan"]["feasible"], true);

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, glider_plan::io::simulation::CSV_COLUMNS);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // One row every 10 s over the navigation time.
    assert_eq!(rows.len(), (nav / 10.0).floor() as usize + 1);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Cycles count from 1, as legs do: the CSV column and the JSON agree.
    assert!(rows.iter().all(|r| r[col("cycle")] == "1"));
    assert_eq!(c["cycle"], 1);
    let modes: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[col("mode")]).collect();
    assert_eq!(modes.len(), 3, "{modes:?}");
    let max_depth = rows
        .iter()
        .map(|r| r[col("depth_m")].parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(max_depth > 200.0 && max_depth < 230.0, "{max_depth}");
    let e_last: f64 = rows.last().unwrap()[col("energy_total_j")].parse().unwrap();
    assert!(e_last > 0.5 * e["total"].as_f64().unwrap());
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("<svg") && svg_text.contains("V_r (m/s)"));
}

#[test]
fn simulate_refuses_bad_input_and_reports_infeasible() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("x.csv");
    for (args, flag) in [
        (vec!["--step", "0"], "--step"),
        (vec!["--roll", "120"], "--roll"),
        (vec!["--cycles", "0"], "--cycles"),
        (vec!["--plot", "x.jpg"], "--plot"),
        (vec!["--integrator", "euler"], "--integrator"),
    ] {
        let mut a = vec![
            "simulate", "--speed", "0.4", "--gamma", "25", "--depth", "200",
        ];
        a.extend(args);
        a.extend(["--output", csv.to_str().unwrap()]);
        let o = run(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{}", stderr(&o));
    }
    // Beyond the battery's travel: exit 3 with the reason, nothing written.
    let o = run(&[
        "simulate",
        "--speed",
        "0.3",
        "--gamma",
        "30",
        "--depth",
        "500",
        "--output",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("r_p1"), "{}", stderr(&o));
    assert!(!csv.exists());
}

#[test]
fn evaluate_takes_the_depth_resolved_model() {
    let args = [
        "evaluate", "--speed", "0.35", "--gamma", "25", "--depth", "500", "--json",
    ];
    let p = run(&[&args[..], &["--model", "paper"]].concat());
    let d = run(&[&args[..], &["--model", "depth-resolved"]].concat());
    assert!(p.status.success() && d.status.success(), "{}", stderr(&d));
    let p: serde_json::Value = serde_json::from_str(&stdout(&p)).unwrap();
    let d: serde_json::Value = serde_json::from_str(&stdout(&d)).unwrap();
    assert_eq!(p["model"], "paper");
    assert_eq!(d["model"], "depth-resolved");
    let tp = p["time_s"]["navigation"].as_f64().unwrap();
    let td = d["time_s"]["navigation"].as_f64().unwrap();
    assert!(td < 0.9 * tp, "{td} vs {tp}");
    assert_eq!(p["energy_j"]["buoyancy"], d["energy_j"]["buoyancy"]);
    let o = run(&[&args[..], &["--model", "exact"]].concat());
    exit_2_saying(&o, "--model");
}

#[test]
fn simulate_flies_in_a_missions_current() {
    // Leg `leg` of `mission` at 0.35 m/s, 25 deg, 500 m, with `more` flags.
    let fly = |mission: &str, leg: &str, more: &[&str]| {
        let path = repo().join("missions").join(mission).display().to_string();
        let args = [
            "simulate",
            "--speed",
            "0.35",
            "--gamma",
            "25",
            "--depth",
            "500",
            "--mission",
            &path,
            "--leg",
            leg,
        ];
        run(&[&args[..], more].concat())
    };
    let sim = |mission: &str, leg: &str| {
        let o = fly(mission, leg, &["--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()
    };
    let still = run(&[
        "simulate", "--speed", "0.35", "--gamma", "25", "--depth", "500", "--json",
    ]);
    let still: serde_json::Value = serde_json::from_str(&stdout(&still)).unwrap();
    let track = still["cycles"][0]["ground_displacement"]["north_m"]
        .as_f64()
        .unwrap();
    // Uniform current (-0.1 N, 0.05 E): the track, turned to the leg's
    // bearing, plus current x time.
    let v = sim("scs-transect.json", "2");
    let c = &v["cycles"][0];
    let t = c["time_s"]["navigation_s"].as_f64().unwrap();
    let n = c["ground_displacement"]["north_m"].as_f64().unwrap() + 0.1 * t;
    let e = c["ground_displacement"]["east_m"].as_f64().unwrap() - 0.05 * t;
    assert!(rel(n.hypot(e), track) < 1e-6, "{n} {e} vs {track}");
    assert!(n > 0.0 && e > 0.0, "leg 2 heads north-east: {n} {e}");
    // The mission's surface times are charged.
    assert!(rel(c["energy_j"]["comms"].as_f64().unwrap(), 900.0) < 1e-12);
    // A gridded, depth-varying field (a westward jet over an eastward leg):
    // flown through, and the leg still makes way east.
    let g = sim("counter-current-grid.json", "1");
    let east = g["cycles"][0]["ground_displacement"]["east_m"]
        .as_f64()
        .unwrap();
    assert!(east > 0.0 && east.is_finite());
    let o = fly("scs-transect.json", "7", &[]);
    exit_2_saying(&o, "--leg");
    // Legs are numbered from 1 everywhere: there is no leg 0.
    let o = fly("scs-transect.json", "0", &[]);
    exit_2_saying(&o, "legs 1 to 5");
}

#[test]
fn simulate_numbers_cycles_from_one_in_text_csv_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let base = [
        "simulate",
        "--speed",
        "0.4",
        "--gamma",
        "25",
        "--depth",
        "100",
        "--cycles",
        "2",
        "--sample-interval",
        "30",
    ];
    let o = run(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("  cycle 1: ") && text.contains("  cycle 2: "),
        "{text}"
    );
    assert!(!text.contains("  cycle 0: "), "{text}");
    let mut a = base.to_vec();
    a.extend(["--output", csv.to_str().unwrap(), "--json"]);
    let o = run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let numbers: Vec<u64> = v["cycles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["cycle"].as_u64().unwrap())
        .collect();
    assert_eq!(numbers, [1, 2]);
    let body = std::fs::read_to_string(&csv).unwrap();
    let cycles: std::collections::BTreeSet<&str> = body
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(cycles.into_iter().collect::<Vec<_>>(), ["1", "2"]);
}

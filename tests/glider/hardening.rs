//! Hostile and absurd input (issue 12): every class refused with exit 2, a
//! message naming the file, line and field, and no file changed; outputs
//! committed together or not at all.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::common::{bin, exit_2_saying, repo, run, shared_data, stderr, stdout};

const BASE: &str = r#"{
  "name": "hardening",
  "bounds": {"speed_mps": [0.1, 0.8], "gamma_deg": [15, 45], "depth_m": [50, 1000]},
  "current": {"uniform": {"north_mps": -0.1, "east_mps": 0.05}},
  "waypoints": [{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}],
  "objective": {"minimize": "energy"}
}"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `evaluate` at 0.4 m/s, 25 deg, 200 m with the vehicle file `v`.
fn evaluate_with(v: &Path) -> std::process::Output {
    let v = v.to_str().unwrap();
    run(&[
        "evaluate",
        "--speed",
        "0.4",
        "--gamma",
        "25",
        "--depth",
        "200",
        "--vehicle",
        v,
    ])
}

/// Every file of `dir` with its bytes, to show a run changed nothing.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), b)
        })
        .collect();
    v.sort();
    v
}

/// Runs each of `runs`: exit 2 with `needle` in the message, and every
/// file of `d` as it was before the first.
fn each_refused_leaving(d: &Path, runs: &[Vec<String>], needle: &str) {
    let before = snapshot(d);
    for args in runs {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(needle), "{a:?}: {err}");
        assert_eq!(snapshot(d), before, "{a:?} changed a file");
    }
}

/// Runs `optimize` on `text` written to `bad.json` with an existing
/// `plan.json` as output: exit 2, the file and each of `want` in the
/// message, and the folder unchanged.
fn refused_mission(text: &str, want: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "bad.json", text);
    let out = write(dir.path(), "plan.json", "old plan\n");
    let before = snapshot(dir.path());
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{want:?}: {err}");
    assert!(err.contains("bad.json"), "{want:?}: {err}");
    for w in want {
        assert!(err.contains(w), "expected `{w}` in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(snapshot(dir.path()), before, "{want:?}: a file changed");
    err
}

#[test]
fn coordinates_and_lengths_that_would_exhaust_memory_are_refused() {
    let local = |a: &str, b: &str| {
        BASE.replace(
            r#"[{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}]"#,
            &format!(r#"[{a}, {b}]"#),
        )
    };
    for (a, b, field) in [
        (
            r#"{"x_m": 0, "y_m": 0}"#,
            r#"{"x_m": 1e300, "y_m": 0}"#,
            "waypoints[1].x_m",
        ),
        (
            r#"{"x_m": -1e308, "y_m": 0}"#,
            r#"{"x_m": 1e308, "y_m": 0}"#,
            "waypoints[0].x_m",
        ),
        (
            r#"{"x_m": 0, "y_m": 0}"#,
            r#"{"x_m": 0, "y_m": 1e12}"#,
            "waypoints[1].y_m",
        ),
        (
            r#"{"x_m": 0, "y_m": -2e7}"#,
            r#"{"x_m": 0, "y_m": 0}"#,
            "waypoints[0].y_m",
        ),
    ] {
        let err = refused_mission(&local(a, b), &[field, "outside the physical range"]);
        assert!(err.contains(":5:"), "line of the waypoints: {err}");
    }
}

#[test]
fn a_leg_in_a_uniform_or_profile_current_is_one_segment() {
    use glider_plan::app::parse_mission;
    for current in [
        r#"{"uniform": {"north_mps": 0.1, "east_mps": 0}}"#,
        r#"{"profile": {"depth_m": [0, 500], "north_mps": [0.1, 0], "east_mps": [0, 0.1]}}"#,
    ] {
        let text = BASE
            .replace(
                r#"[{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}]"#,
                r#"[{"x_m": -9e6, "y_m": 0}, {"x_m": 9e6, "y_m": 0}]"#,
            )
            .replace(
                r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
                current,
            );
        let m = parse_mission(
            &text,
            "m.json",
            Path::new("."),
            glider_plan::plan::WaterUse::Track,
        )
        .unwrap();
        let leg = &m.mission.legs[0];
        assert_eq!(leg.length_m, 1.8e7);
        assert_eq!(leg.segments.len(), 1, "{current}");
        assert_eq!(leg.segments[0].length_m, 1.8e7);
    }
}

#[test]
fn mission_and_grid_currents_are_capped_like_the_flags() {
    for (current, field) in [
        (
            r#"{"uniform": {"north_mps": 1e6, "east_mps": 0}}"#,
            "current.uniform.north_mps",
        ),
        (
            r#"{"uniform": {"north_mps": 0, "east_mps": -5.5}}"#,
            "current.uniform.east_mps",
        ),
        (
            r#"{"profile": {"depth_m": [0, 100], "north_mps": [0, 0], "east_mps": [0, 1e300]}}"#,
            "current.profile.east_mps[1]",
        ),
    ] {
        let text = BASE.replace(
            r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
            current,
        );
        refused_mission(&text, &[field]);
        // `simulate --mission` reads the same loader: no endless run.
        let dir = tempfile::tempdir().unwrap();
        let m = write(dir.path(), "bad.json", &text);
        let o = run(&[
            "simulate",
            "--speed",
            "0.4",
            "--gamma",
            "25",
            "--depth",
            "200",
            "--mission",
            m.to_str().unwrap(),
            "--leg",
            "1",
        ]);
        exit_2_saying(&o, field);
    }
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "g.json",
        "{\"lat\": [17.0, 19.0], \"lon\": [111.0, 113.0],\n \"north_mps\": [[0, 1e6], [0, 0]], \"east_mps\": [[0, 0], [0, 0]]}",
    );
    let text = BASE.replace(
        r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
        r#"{"grid": {"file": "g.json"}}"#,
    );
    let m = write(dir.path(), "m.json", &text);
    let o = run(&["optimize", m.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("g.json:2: field `north_mps[0][1]`"), "{err}");
}

#[test]
fn json_inputs_are_read_with_a_size_cap() {
    let dir = tempfile::tempdir().unwrap();
    let huge = dir.path().join("huge.json");
    let f = std::fs::File::create(&huge).unwrap();
    f.set_len(17 << 20).unwrap();
    for args in [
        vec!["optimize", "/dev/zero"],
        vec!["optimize", huge.to_str().unwrap()],
        vec![
            "evaluate",
            "--speed",
            "0.4",
            "--gamma",
            "25",
            "--depth",
            "200",
            "--vehicle",
            "/dev/zero",
        ],
        vec!["batch", "/dev/zero"],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("MiB") && (err.contains("/dev/zero") || err.contains("huge.json")),
            "{args:?}: {err}"
        );
    }
    // A grid named by a mission, too.
    let text = BASE.replace(
        r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
        r#"{"grid": {"file": "/dev/zero"}}"#,
    );
    let m = write(dir.path(), "m.json", &text);
    let o = run(&["optimize", m.to_str().unwrap(), "--quiet"]);
    exit_2_saying(&o, "/dev/zero: cannot read: larger than");
}

#[test]
fn absurd_mission_numbers_are_refused_not_planned() {
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            BASE.replace("[50, 1000]", "[1e-320, 1000]"),
            vec!["bounds.depth_m[0]"],
        ),
        (
            BASE.replace("[50, 1000]", "[50, 1e5]"),
            vec!["bounds.depth_m[1]"],
        ),
        (
            BASE.replace("[15, 45]", "[0.001, 45]"),
            vec!["bounds.gamma_deg[0]"],
        ),
        (
            BASE.replace(
                "\"bounds\"",
                "\"surface\": {\"t_add_s\": 1e308},\n  \"bounds\"",
            ),
            vec!["surface.t_add_s"],
        ),
        (
            BASE.replace(
                "\"bounds\"",
                "\"surface\": {\"t_add_s\": 100, \"t_com_s\": 300},\n  \"bounds\"",
            ),
            vec!["surface.t_com_s", "cannot exceed surface.t_add_s"],
        ),
        (
            BASE.replace("\"bounds\"", "\"current_down_mps\": 0.9,\n  \"bounds\""),
            vec!["current_down_mps"],
        ),
        (
            BASE.replace("\"bounds\"", "\"current_down_mps\": -0.6,\n  \"bounds\""),
            vec![
                "current_down_mps",
                "vertical current -0.6 m/s",
                "could not dive",
            ],
        ),
        (
            BASE.replace(
                "\"objective\": {\"minimize\": \"energy\"}",
                "\"objective\": {\"minimize\": \"energy\", \"deadline_h\": 1e300}",
            ),
            vec!["objective.deadline_h"],
        ),
        (
            BASE.replace(
                "\"objective\": {\"minimize\": \"energy\"}",
                "\"objective\": {\"minimize\": \"time\", \"battery_j\": 1e-320}",
            ),
            vec!["objective.battery_j"],
        ),
    ];
    for (text, want) in cases {
        refused_mission(&text, &want);
    }
}

#[test]
fn the_same_point_written_two_ways_is_a_zero_length_leg() {
    for (a, b) in [
        (r#"{"lat": 10, "lon": 180}"#, r#"{"lat": 10, "lon": -180}"#),
        (r#"{"lat": -3, "lon": 0}"#, r#"{"lat": -3, "lon": 360}"#),
        (r#"{"lat": 90, "lon": 0}"#, r#"{"lat": 90, "lon": 100}"#),
        (r#"{"lat": -90, "lon": -170}"#, r#"{"lat": -90, "lon": 20}"#),
        (r#"{"x_m": 5, "y_m": 5}"#, r#"{"x_m": 5.0000001, "y_m": 5}"#),
    ] {
        let text = BASE.replace(
            r#"[{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}]"#,
            &format!("[{a}, {b}]"),
        );
        refused_mission(&text, &["waypoints[1]", "zero length"]);
    }
}

#[test]
fn densities_that_leave_seawater_are_refused() {
    let table = |rho: &str| {
        BASE.replace(
            "\"bounds\"",
            &format!("\"density\": {{\"table\": {{\"depth_m\": [0, 2000], \"density_kg_per_m3\": [{rho}, 1030]}}}},\n  \"bounds\""),
        )
    };
    refused_mission(&table("1"), &["density.table.density_kg_per_m3[0]"]);
    refused_mission(&table("1e9"), &["density.table.density_kg_per_m3[0]"]);
    // The paper's quartic fit runs away past about 2,500 m.
    let poly = BASE.replace("[50, 1000]", "[50, 5000]");
    refused_mission(
        &poly,
        &["vehicle", "kg/m^3 at", "does not hold down to 5000 m"],
    );
    let poly = BASE.replace(
        "\"bounds\"",
        "\"density\": {\"polynomial\": {\"p1_kg_per_m7\": 0, \"p2_kg_per_m6\": 0, \"p3_kg_per_m5\": 0, \"p4_kg_per_m4\": -0.5, \"p5_kg_per_m3\": 1025}},\n  \"bounds\"",
    );
    refused_mission(&poly, &["density.polynomial", "at 151 m"]);
}

/// Petrel-II as JSON with `path` (dotted, with [i]) set to `v`.
fn petrel_with(path: &str, v: serde_json::Value) -> String {
    let mut doc: serde_json::Value =
        serde_json::from_str(glider_plan::model::vehicle::PETREL_II_JSON).unwrap();
    let mut cur = &mut doc;
    for part in path.split('.') {
        let (key, idx) = match part.split_once('[') {
            Some((k, i)) => (k, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
            None => (part, None),
        };
        cur = &mut cur[key];
        if let Some(i) = idx {
            cur = &mut cur[i];
        }
    }
    *cur = v;
    serde_json::to_string_pretty(&doc).unwrap()
}

/// Every numeric leaf of a JSON document, by path.
fn numeric_paths(v: &serde_json::Value, path: String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Number(_) => out.push(path),
        serde_json::Value::Object(o) => {
            for (k, c) in o {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                numeric_paths(c, p, out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                numeric_paths(c, format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_vehicle_number_has_a_physical_range_the_loader_enforces() {
    use glider_plan::io::parse_vehicle;
    use glider_plan::model::{Vehicle, ranges::unbounded_numbers};
    assert_eq!(unbounded_numbers::<Vehicle>(), Vec::<String>::new());
    let doc: serde_json::Value =
        serde_json::from_str(glider_plan::model::vehicle::PETREL_II_JSON).unwrap();
    let mut paths = Vec::new();
    numeric_paths(&doc, String::new(), &mut paths);
    assert!(paths.len() > 50, "{}", paths.len());
    for p in &paths {
        for v in [1e308, -1e308] {
            let text = petrel_with(p, serde_json::json!(v));
            let e = parse_vehicle(&text, "v.json").unwrap_err().to_string();
            assert!(e.contains(&format!("field `{p}`")), "{p} = {v}: {e}");
            assert!(e.starts_with("v.json:"), "{e}");
        }
    }
    // Tiny flows and huge powers, as the fuzzing found.
    for (p, v) in [
        ("power.valve_flow_m3_per_s", 1e-320),
        ("power.pump_flow.intercept_m3_per_s", 1e-320),
        ("power.control_power_w", 1e308),
        ("sensors[1].power_w", 5e3),
    ] {
        let e = parse_vehicle(&petrel_with(p, serde_json::json!(v)), "v.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains(p) && e.contains("physical range"), "{e}");
    }
    // The CLI says the same, with exit 2.
    let dir = tempfile::tempdir().unwrap();
    let v = write(
        dir.path(),
        "v.json",
        &petrel_with("power.comms_power_w", serde_json::json!(1e308)),
    );
    let o = evaluate_with(&v);
    exit_2_saying(&o, "field `power.comms_power_w`");
}

#[test]
fn the_schema_tells_an_editor_the_ranges() {
    use glider_plan::io::mission::MissionFile;
    use glider_plan::model::ranges::unbounded_numbers;
    assert_eq!(unbounded_numbers::<MissionFile>(), Vec::<String>::new());
    let o = run(&["schema", "vehicle"]);
    let s: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let m = &s["$defs"]["Power"]["properties"]["valve_flow_m3_per_s"];
    assert_eq!(m["minimum"], 1e-9);
    assert_eq!(m["maximum"], 1e-2);
    let o = run(&["schema", "mission"]);
    let s = stdout(&o);
    assert!(s.contains("\"maximum\": 86400.0"), "{s}");
}

#[test]
fn json_syntax_errors_say_what_was_expected() {
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            format!("{BASE}}}garbage"),
            vec!["text after the end of the JSON document"],
        ),
        (
            format!("{BASE}\n{BASE}"),
            vec!["text after the end of the JSON document", "bad.json:8:1:"],
        ),
        (
            BASE.replace(
                r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
                "{}",
            ),
            vec!["field `current`", "expected", "\"uniform\"", "\"grid\""],
        ),
        (
            BASE.replace(
                r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
                r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}, "grid": {"file": "g"}}"#,
            ),
            vec!["field `current`", "\"profile\""],
        ),
        (
            BASE.replace("\"bounds\"", "\"density\": {},\n  \"bounds\""),
            vec!["field `density`", "\"table\"", "\"polynomial\""],
        ),
        (
            BASE.replace("{\"minimize\": \"energy\"}", "{\"minimize\": null}"),
            vec![
                "field `objective.minimize`",
                "null is not allowed",
                "\"energy\" or \"time\"",
            ],
        ),
        (
            BASE.replace("-0.1", "NaN"),
            vec![
                "current.uniform.north_mps",
                "NaN and Infinity are not JSON numbers",
                "a number",
            ],
        ),
        (
            BASE.replace("[0.1, 0.8]", "[0.1, 0.5, 0.8]"),
            vec!["field `bounds.speed_mps`", "an array of 2 numbers"],
        ),
        (
            String::new(),
            vec!["the file is empty", "an object with fields"],
        ),
    ];
    for (text, want) in cases {
        let err = refused_mission(&text, &want);
        assert!(!err.contains("expected value"), "{err}");
        assert!(!err.contains("trailing characters"), "{err}");
    }
    // An inline vehicle's top-level error names `vehicle`, not `vehicle.`.
    let err = refused_mission(
        &BASE.replace("\"bounds\"", "\"vehicle\": {},\n  \"bounds\""),
        &["field `vehicle`: missing field"],
    );
    assert!(!err.contains("`vehicle.`"), "{err}");
    let err = refused_mission(
        &BASE.replace("\"bounds\"", "\"vehicle\": 7,\n  \"bounds\""),
        &["field `vehicle`"],
    );
    assert!(!err.contains("``"), "{err}");
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let v = write(
        dir.path(),
        "v.json",
        &format!("\u{feff}{}", glider_plan::model::vehicle::PETREL_II_JSON),
    );
    let o = evaluate_with(&v);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let m = write(dir.path(), "m.json", &format!("\u{feff}{BASE}"));
    let o = run(&["optimize", m.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Errors still find their line after the mark.
    let bad = BASE.replace("[50, 1000]", "[50, 1e5]");
    let err = refused_mission(&format!("\u{feff}{bad}"), &["bad.json:3:"]);
    assert!(err.contains("bounds.depth_m[1]"), "{err}");
}

#[test]
fn grid_errors_name_their_field_once() {
    let dir = tempfile::tempdir().unwrap();
    let text = BASE.replace(
        r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
        r#"{"grid": {"file": "g.json"}}"#,
    );
    let m = write(dir.path(), "m.json", &text);
    for (grid, want) in [
        (
            r#"{"north_mps": [], "east_mps": []}"#,
            "g.json:1: a grid needs axes",
        ),
        (
            r#"{"lat": [17, 19], "lon": [111, 113], "depth_m": [0, 100, 50], "north_mps": [[[0,0],[0,0]],[[0,0],[0,0]],[[0,0],[0,0]]], "east_mps": [[[0,0],[0,0]],[[0,0],[0,0]],[[0,0],[0,0]]]}"#,
            "field `depth_m[2]`: axis must increase",
        ),
        (
            r#"{"lat": [17, 95], "lon": [111, 113], "north_mps": [[0,0],[0,0]], "east_mps": [[0,0],[0,0]]}"#,
            "field `lat[1]`: 95 is outside",
        ),
    ] {
        write(dir.path(), "g.json", grid);
        let o = run(&["optimize", m.to_str().unwrap(), "--quiet"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "expected `{want}` in: {err}");
        assert!(
            !err.contains("``") && !err.contains("depth_m.depth_m"),
            "{err}"
        );
    }
}

#[test]
fn negative_numbers_parse_as_values() {
    for (flag, v) in [
        ("--gamma", "-10"),
        ("--speed", "-0.4"),
        ("--depth", "-1e3"),
        ("--t-add", "-5"),
    ] {
        let mut args = vec!["evaluate"];
        for (f, d) in [("--speed", "0.4"), ("--gamma", "25"), ("--depth", "200")] {
            if f != flag {
                args.extend([f, d]);
            }
        }
        args.extend([flag, v]);
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!("{flag} {}", v.parse::<f64>().unwrap())),
            "{err}"
        );
        assert!(!err.contains("unexpected argument"), "{err}");
    }
}

#[test]
fn a_failed_run_changes_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = write(d, "m.json", BASE);
    let plan = write(d, "plan.json", "old plan\n");
    let csv = write(d, "rows.csv", "old rows\n");
    let missing = d.join("missing-dir").join("x.svg");
    let (csv_s, missing_s) = (csv.display().to_string(), missing.display().to_string());
    let strings = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<String>>();
    let runs: Vec<Vec<String>> = vec![
        vec![
            "optimize".into(),
            m.display().to_string(),
            "--output".into(),
            plan.display().to_string(),
            "--geojson".into(),
            d.join("missing-dir/x.geojson").display().to_string(),
            "--quiet".into(),
        ],
        strings(&[
            "sweep",
            "--speed",
            "0.2:0.4:0.1",
            "--gamma",
            "25",
            "--depth",
            "200",
            "-o",
            &csv_s,
            "--plot",
            &missing_s,
        ]),
        strings(&[
            "simulate", "--speed", "0.4", "--gamma", "25", "--depth", "100", "--output", &csv_s,
            "--plot", &missing_s,
        ]),
        vec![
            "dac".into(),
            shared_data().join("seaglider-sg561").display().to_string(),
            "--output".into(),
            csv.display().to_string(),
            "--plot".into(),
            missing.display().to_string(),
        ],
        vec![
            "optimize".into(),
            m.display().to_string(),
            "--output".into(),
            d.display().to_string(),
            "--quiet".into(),
        ],
        vec![
            "optimize".into(),
            m.display().to_string(),
            "--output".into(),
            plan.display().to_string(),
            "--geojson".into(),
            plan.display().to_string(),
            "--quiet".into(),
        ],
    ];
    each_refused_leaving(d, &runs, "cannot write");
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "g.json",
        r#"{"lat": [17.0, 19.0], "lon": [111.0, 113.0], "north_mps": [[0, 0], [0, 0]], "east_mps": [[0, 0.1], [0, 0]]}"#,
    );
    let text = BASE.replace(
        r#"{"uniform": {"north_mps": -0.1, "east_mps": 0.05}}"#,
        r#"{"grid": {"file": "g.json"}}"#,
    );
    let m = write(d, "m.json", &text);
    let cases = cases_for_inputs(d, &m);
    each_refused_leaving(d, &cases, "refusing to overwrite it");
}

fn cases_for_inputs(d: &Path, m: &Path) -> Vec<Vec<String>> {
    let s = |p: &Path| p.display().to_string();
    let lines = write(
        d,
        "cases.jsonl",
        "{\"speed_mps\": 0.4, \"gamma_deg\": 25, \"depth_m\": 200}\n",
    );
    vec![
        vec![
            "optimize".into(),
            s(m),
            "--output".into(),
            s(m),
            "--quiet".into(),
        ],
        vec![
            "optimize".into(),
            s(m),
            "--geojson".into(),
            s(&d.join("./m.json")),
            "--quiet".into(),
        ],
        vec![
            "optimize".into(),
            s(m),
            "--output".into(),
            s(&d.join("g.json")),
            "--quiet".into(),
        ],
        vec!["batch".into(), s(&lines), "-o".into(), s(&lines)],
        vec![
            "simulate".into(),
            "--speed".into(),
            "0.4".into(),
            "--gamma".into(),
            "25".into(),
            "--depth".into(),
            "100".into(),
            "--mission".into(),
            s(m),
            "--leg".into(),
            "1".into(),
            "--output".into(),
            s(&d.join("g.json")),
        ],
    ]
}

#[test]
fn a_full_disk_is_an_error() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    for args in [
        vec![
            "evaluate", "--speed", "0.4", "--gamma", "25", "--depth", "200", "--json",
        ],
        vec!["schema", "mission"],
        vec![
            "sweep",
            "--speed",
            "0.2:0.4:0.1",
            "--gamma",
            "25",
            "--depth",
            "200",
        ],
    ] {
        let o = Command::new(bin())
            .args(&args)
            .stdin(Stdio::null())
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
    }
    let m = repo().join("missions/scs-transect.json");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--output",
        "/dev/full",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn long_file_names_and_leftover_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = write(d, "m.json", BASE);
    let long = d.join("p".repeat(245) + ".json");
    let leftover = write(
        d,
        ".glider-plan-plan.json.Ab3xYz.tmp-999999999",
        "half a plan",
    );
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--output",
        long.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(long.exists());
    assert!(!leftover.exists(), "a dead run's temporary is removed");
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn an_interrupted_sweep_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.csv");
    for signal in ["INT", "TERM"] {
        let mut child = Command::new(bin())
            .args([
                "sweep",
                "--speed",
                "0.1:0.8:0.00001",
                "--gamma",
                "15:45:0.5",
                "--depth",
                "100:1000:100",
                "-o",
            ])
            .arg(&out)
            .arg("--quiet")
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait for the temporary to appear, then interrupt.
        let t0 = std::time::Instant::now();
        let temp = loop {
            let found = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .find(|n| n.starts_with(".glider-plan-big.csv."));
            if let Some(n) = found {
                break n;
            }
            assert!(t0.elapsed().as_secs() < 60, "no temporary appeared");
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        assert!(temp.ends_with(&format!(".tmp-{}", child.id())), "{temp}");
        std::thread::sleep(std::time::Duration::from_millis(200));
        let k = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(k.success());
        let status = child.wait().unwrap();
        assert!(!status.success(), "{signal}");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{signal}: {left:?}");
    }
}

#[test]
fn batch_keeps_a_null_id_and_refuses_lone_surrogates() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "cases.jsonl",
        concat!(
            "{\"speed_mps\": 0.4, \"gamma_deg\": 25, \"depth_m\": 200, \"id\": null}\n",
            "{\"speed_mps\": 0.4, \"gamma_deg\": 25, \"depth_m\": 200, \"id\": \"\\ud800\"}\n",
            "{\"speed_mps\": 0.4, \"gamma_deg\": 25, \"depth_m\": 200, \"id\": [\"\\udfff x\"]}\n",
            "{\"speed_mps\": 0.4, \"gamma_deg\": 25, \"depth_m\": 200, \"id\": \"\\ud83d\\ude00\"}\n",
        ),
    );
    let o = run(&["batch", input.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).expect("strict JSON"))
        .collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].as_object().unwrap().contains_key("id"));
    assert!(lines[0]["id"].is_null());
    assert!(lines[0]["energy_j"].is_object(), "{}", lines[0]);
    for l in &lines[1..3] {
        assert!(l["error"].as_str().unwrap().contains("field `id`"), "{l}");
    }
    assert_eq!(lines[3]["id"], "\u{1f600}");
}

#[test]
fn an_oil_volume_limit_and_a_fit_past_its_depth_make_a_cycle_infeasible() {
    use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Limit, Vehicle};
    let c = CycleConditions::default();
    let has = |r: &glider_plan::model::CycleResult, l: Limit| {
        r.descent.violations.as_slice().iter().any(|x| x.limit == l)
            || r.ascent.violations.as_slice().iter().any(|x| x.limit == l)
    };
    let mut v = Vehicle::petrel_ii();
    let s = CycleSetting::symmetric(0.4, 25.0, 500.0);
    let free = Ecm::new(&v).unwrap().evaluate(&s, &c);
    assert!(free.feasible());
    let oil = free.oil_volume_m3.unwrap();
    assert!(oil > 1e-4 && oil < 2e-3, "{oil}");
    v.limits.oil_volume_max_m3 = Some(oil / 4.0);
    let r = Ecm::new(&v).unwrap().evaluate(&s, &c);
    assert!(!r.feasible() && has(&r, Limit::OilVolume));
    v.limits.oil_volume_max_m3 = Some(oil);
    assert!(Ecm::new(&v).unwrap().evaluate(&s, &c).feasible());
    // Refused outside its range, as every vehicle number.
    v.limits.oil_volume_max_m3 = Some(65.0);
    assert!(
        v.validate()
            .unwrap_err()
            .to_string()
            .contains("limits.oil_volume_max_m3")
    );
    // The paper's quartic density fit stays in [950, 1100] kg/m^3 to 3,043 m
    // (rho(3000 m) = 957.4 by hand), not beyond, even without the fitted
    // range Petrel-II's file states (1000 m).
    let mut v = Vehicle::petrel_ii();
    assert_eq!(v.environment.density.valid_depth_m(), 1000.0);
    if let glider_plan::model::DensityModel::Polynomial(p) = &mut v.environment.density {
        p.max_depth_m = None;
    }
    let valid = v.environment.density.valid_depth_m();
    assert_eq!(valid, 3043.0);
    let ecm = Ecm::new(&v).unwrap();
    assert!(!has(
        &ecm.evaluate(&CycleSetting::symmetric(0.4, 25.0, valid), &c),
        Limit::DensityDepth
    ));
    let deep = ecm.evaluate(&CycleSetting::symmetric(0.4, 25.0, valid + 1.0), &c);
    assert!(!deep.feasible() && has(&deep, Limit::DensityDepth));
}

#[test]
fn inline_vehicle_errors_are_on_the_mission_line() {
    let text = BASE.replace(
        "\"bounds\"",
        &format!(
            "\"vehicle\": {},\n  \"bounds\"",
            petrel_with("power.valve_power_w", serde_json::json!("x"))
        ),
    );
    let line = text
        .lines()
        .position(|l| l.contains("\"valve_power_w\""))
        .unwrap()
        + 1;
    refused_mission(
        &text,
        &[
            &format!("bad.json:{line}:"),
            "field `vehicle.power.valve_power_w`",
        ],
    );
}

#[test]
fn sweep_axes_and_grids_are_sized_before_they_are_built() {
    for (args, want) in [
        (
            vec!["--speed", "0.1:0.8:1e-9", "--gamma", "25", "--depth", "200"],
            "--speed: `0.1:0.8:1e-9`: 700000001 values, more than 1000000",
        ),
        (
            vec![
                "--speed",
                "0.2",
                "--gamma",
                "1e-6:89:1e-7",
                "--depth",
                "200",
            ],
            "--gamma",
        ),
        (
            vec![
                "--speed",
                "0.1:0.8:1e-6",
                "--gamma",
                "15:45:1e-4",
                "--depth",
                "200:1000:1",
            ],
            "more than 1000000000000 points",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("s.csv");
        let mut a = vec!["sweep"];
        a.extend(args);
        a.extend(["-o", out.to_str().unwrap()]);
        let o = run(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "expected `{want}` in: {err}");
        assert!(!out.exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}

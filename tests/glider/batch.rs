//! `glider-plan batch` and the batch library: reports equal `evaluate
//! --json`, ids, order, error lines with line numbers, vehicles, threads.

use std::io::Write;
use std::process::{Command, Stdio};

use glider_plan::io::rows::write_batch_line;
use glider_plan::model::{Ecm, Vehicle};
use glider_plan::sweep::{ModelCache, run_batch};
use serde_json::Value;

use crate::common::*;

/// Runs `batch` with `input` on stdin and extra `args`.
fn batch_stdin(input: &str, args: &[&str], threads: &str) -> std::process::Output {
    let mut child = Command::new(bin())
        .arg("batch")
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let text = input.to_string();
    // Write on another thread: the child's stdout may fill before stdin is read.
    let w = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let o = child.wait_with_output().unwrap();
    w.join().unwrap().unwrap();
    o
}

fn lines(o: &std::process::Output) -> Vec<Value> {
    stdout(o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

#[test]
fn each_line_is_evaluates_report() {
    let input = concat!(
        r#"{"speed_mps":0.4,"gamma_deg":25,"depth_m":500}"#,
        "\n",
        r#"{"speed_mps":0.35,"gamma_deg":30,"depth_m":800,"speed_ascent_mps":0.3,"gamma_ascent_deg":35,"current_down_mps":0.01,"t_add_s":600,"t_com_s":300,"id":"b"}"#,
        "\n"
    );
    let o = batch_stdin(input, &[], "2");
    assert!(o.status.success(), "{}", stderr(&o));
    let got = lines(&o);
    assert_eq!(got.len(), 2);
    let ev = |args: &[&str]| -> Value {
        let mut a = vec!["evaluate", "--json"];
        a.extend(args);
        let o = run(&a);
        assert!(o.status.success());
        // Both name their model (`--model`, default paper).
        serde_json::from_str::<Value>(&stdout(&o)).unwrap()
    };
    assert_eq!(
        got[0],
        ev(&["--speed", "0.4", "--gamma", "25", "--depth", "500"])
    );
    let mut second = got[1].clone();
    assert_eq!(
        second.as_object_mut().unwrap().remove("id"),
        Some("b".into())
    );
    assert_eq!(
        second,
        ev(&[
            "--speed",
            "0.35",
            "--gamma",
            "30",
            "--depth",
            "800",
            "--speed-ascent",
            "0.3",
            "--gamma-ascent",
            "35",
            "--current-down",
            "0.01",
            "--t-add",
            "600",
            "--t-com",
            "300",
        ])
    );
    // The model and the id come first, the id verbatim.
    assert!(
        stdout(&o)
            .lines()
            .nth(1)
            .unwrap()
            .starts_with(r#"{"model":"paper","id":"b","feasible":"#)
    );
}

#[test]
fn bad_lines_give_error_objects_and_the_run_goes_on() {
    let input = [
        r#"{"speed_mps":0.4,"gamma_deg":25,"depth_m":500,"id":1}"#,
        "",
        r#"{"speed_mps":0.4,"gamma_deg":25}"#,
        "not json",
        r#"{"speed_mps":"fast","gamma_deg":25,"depth_m":500,"id":{"run":4}}"#,
        r#"{"speed_mps":0.4,"gamma_deg":95,"depth_m":500,"id":"x"}"#,
        r#"{"speed_mps":0.4,"gamma_deg":25,"depth_m":500,"vehicle":"no-such-glider"}"#,
        r#"{"speed_mps":0.4,"gamma_deg":25,"depth_m":500,"colour":"red"}"#,
        r#"{"speed_mps":0.3,"gamma_deg":15,"depth_m":500,"id":9}"#,
    ]
    .join("\n");
    let o = batch_stdin(&input, &[], "2");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6 of 8 cases were not valid"),
        "{}",
        stderr(&o)
    );
    let got = lines(&o);
    // The blank line is skipped, but counted in the line numbers.
    assert_eq!(got.len(), 8);
    assert_eq!(got[0]["id"], 1);
    assert_eq!(got[0]["feasible"], true);
    let err = |i: usize, line: u64, needle: &str| {
        assert_eq!(got[i]["line"], line, "{}", got[i]);
        let e = got[i]["error"].as_str().unwrap();
        assert!(e.contains(needle), "line {line}: {e}");
    };
    err(1, 3, "missing field `depth_m`");
    err(2, 4, "invalid JSON");
    err(3, 5, "field `speed_mps`: invalid type");
    err(4, 6, "field `gamma_deg`: value 95 must be");
    assert_eq!(got[4]["id"], "x");
    err(5, 7, "no-such-glider");
    err(6, 8, "unknown field `colour`");
    // Infeasible is a result, not an error.
    assert_eq!(got[7]["id"], 9);
    assert_eq!(got[7]["feasible"], false);
    assert!(got[7]["energy_j"]["total"].is_null());
    assert_eq!(got[7]["descent"]["violations"][0]["limit"], "steady_glide");
}

#[test]
fn file_to_file_with_vehicles_by_name_and_path() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("cases.jsonl");
    let file = repo().join("vehicles").join("petrel-ii.json");
    let case = r#"{"speed_mps":0.4,"gamma_deg":30,"depth_m":600"#;
    let text = format!(
        "{case}}}\n{case},\"vehicle\":\"petrel-ii\"}}\r\n{case},\"vehicle\":{}}}\n",
        serde_json::to_string(file.to_str().unwrap()).unwrap()
    );
    std::fs::write(&input, text).unwrap();
    let out = dir.path().join("out.jsonl");
    let o = run(&[
        "batch",
        input.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
    let text = std::fs::read_to_string(&out).unwrap();
    let l: Vec<&str> = text.lines().collect();
    assert_eq!(l.len(), 3);
    // The vehicle file is the built-in Petrel-II: the same bytes.
    assert_eq!(l[0], l[1]);
    assert_eq!(l[0], l[2]);
    // Only the input and the output: no temporary file left.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn input_order_and_bytes_do_not_depend_on_threads() {
    // More bytes than one chunk (some lines padded with 0.9 MB of spaces),
    // with a bad line now and then.
    let pad = " ".repeat(900_000);
    let mut input = String::new();
    for i in 0..20_000u32 {
        if i % 997 == 0 {
            input += "{\"speed_mps\":}\n";
        } else {
            let v = 0.2 + (i % 50) as f64 * 0.01;
            let g = 16 + i % 30;
            let z = 100 + (i % 9) * 100;
            let sp = if i % 1000 == 500 { pad.as_str() } else { "" };
            input += &format!(
                "{{\"id\":{i},{sp}\"speed_mps\":{v},\"gamma_deg\":{g},\"depth_m\":{z}}}\n"
            );
        }
    }
    assert!(input.len() > glider_plan::sweep::batch::CHUNK_BYTES);
    let one = batch_stdin(&input, &["--quiet"], "1");
    let two = batch_stdin(&input, &["--quiet"], "2");
    assert!(one.status.success() && two.status.success());
    assert!(one.stdout == two.stdout, "thread count changed the output");
    let text = stdout(&one);
    let mut n = 0;
    for (i, l) in text.lines().enumerate() {
        let prefix = if i % 997 == 0 {
            format!("{{\"model\":\"paper\",\"line\":{},\"error\":", i + 1)
        } else {
            format!("{{\"model\":\"paper\",\"id\":{i},\"feasible\":")
        };
        assert!(l.starts_with(&prefix), "{i}: {}", &l[..60.min(l.len())]);
        n += 1;
    }
    assert_eq!(n, 20_000);
}

#[test]
fn bad_invocations_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.jsonl");
    for args in [
        vec!["batch", "/no/such/cases.jsonl"],
        vec!["batch", "--vehicle", "no-such-glider"],
        vec!["batch", "--bogus"],
    ] {
        let mut a = args.clone();
        a.extend(["--output", out.to_str().unwrap()]);
        let o = run(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
        assert!(!out.exists());
    }
}

#[test]
fn library_builds_each_vehicle_once_and_caps_long_lines() {
    let mut built = Vec::new();
    let mut cache = ModelCache::new("petrel-ii", |name: &str| {
        built.push(name.to_string());
        match name {
            "petrel-ii" | "other" => Ok(Ecm::new(&Vehicle::petrel_ii()).unwrap()),
            _ => Err(format!("unknown {name}")),
        }
    })
    .unwrap();
    let case = r#"{"speed_mps":0.4,"gamma_deg":30,"depth_m":600"#;
    let mut input = String::new();
    for v in ["other", "bad", "other", "bad", "petrel-ii"] {
        input += &format!("{case},\"vehicle\":\"{v}\"}}\n");
    }
    input += &"x".repeat(glider_plan::sweep::batch::MAX_LINE_BYTES + 10);
    input += "\n";
    input += &format!("{case}}}\n");
    let mut bufs = vec![Vec::new(); 3];
    let mut out = Vec::new();
    let stats = run_batch(
        input.as_bytes(),
        &mut cache,
        &mut bufs,
        write_batch_line,
        |b| {
            out.append(b);
            Ok(())
        },
        &mut |_, _| {},
    )
    .unwrap();
    drop(cache);
    assert_eq!(built, ["petrel-ii", "other", "bad"]);
    assert_eq!((stats.lines, stats.cases, stats.errors), (7, 4, 3));
    let text = String::from_utf8(out).unwrap();
    let l: Vec<&str> = text.lines().collect();
    assert_eq!(l.len(), 7);
    assert_eq!(l[0], l[2]);
    assert_eq!(l[0], l[6]);
    assert!(
        l[1].starts_with(r#"{"line":2,"error":"field `vehicle`: unknown bad"#),
        "{}",
        l[1]
    );
    assert!(
        l[5].starts_with(r#"{"line":6,"error":"line longer than"#),
        "{}",
        l[5]
    );
}

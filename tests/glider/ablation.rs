//! Issue 20's per-cause table (docs/validation.md, "What each cause was
//! worth"; `tests/data/ablation.sh` re-makes it): each fix turned off
//! alone (`vehicle from-seaglider --without FIX`, `validate --without
//! accounting`, `calibrate --without bands`) moves the uncalibrated MAPE of
//! a vehicle made from the glider's own files by the documented amount, to
//! 0.01 %, on the real SG561 and SG249 files.

use crate::common::*;

/// Validation of one vehicle: MAPE with DAC, without, dives used, read, exit.
#[derive(Debug)]
struct Row {
    dac: f64,
    no_dac: f64,
    used: u64,
    read: u64,
    code: i32,
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("{e}: {s}"))
}

/// SG561's `sg_calib_constants.m`.
fn sg561_m() -> String {
    shared_data()
        .join("seaglider-sg561/sg_calib_constants.m")
        .display()
        .to_string()
}

/// `vehicle from-seaglider`'s inputs for SG561: its `.m` and the dive file
/// `nc` (in its nc/ folder).
fn sg561_with(nc: &str) -> Vec<String> {
    let d = shared_data().join("seaglider-sg561/nc").join(nc);
    vec![sg561_m(), "--log".into(), d.display().to_string()]
}

/// SG561 made from its `.m` and dive 9.
fn sg561() -> Vec<String> {
    sg561_with("p5610009.nc")
}

/// `--log` and SG249's dive file `nc` (in its nc/ folder).
fn sg249_with(nc: &str) -> Vec<String> {
    let d = shared_data().join("seaglider-sg249/nc").join(nc);
    vec!["--log".into(), d.display().to_string()]
}

/// SG249 made from dive 15 alone (it has no `.m`).
fn sg249() -> Vec<String> {
    sg249_with("p2490015.nc")
}

fn logs(glider: &str) -> String {
    let d = match glider {
        "SG561" => "seaglider-sg561/nc",
        _ => "seaglider-sg249/nc",
    };
    shared_data().join(d).display().to_string()
}

/// `glider`'s own files, as the documented table makes its vehicle.
fn own_files(glider: &str) -> Vec<String> {
    if glider == "SG561" { sg561() } else { sg249() }
}

/// `vehicle from-seaglider MAKE --without WITHOUT` into `dir/v.json`.
fn make(dir: &std::path::Path, make: &[String], without: &str) -> std::path::PathBuf {
    let out = dir.join("v.json");
    let mut a: Vec<&str> = vec!["vehicle", "from-seaglider"];
    a.extend(make.iter().map(String::as_str));
    if !without.is_empty() {
        a.extend(["--without", without]);
    }
    a.extend(["--output", out.to_str().unwrap()]);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    if !without.is_empty() {
        assert!(
            stdout(&o).contains("research: fixes turned off"),
            "{}",
            stdout(&o)
        );
    }
    out
}

/// `validate LOGS --vehicle V --json` with `extra` flags.
fn validate(logs: &str, v: &std::path::Path, extra: &[&str]) -> Row {
    let mut a = vec!["validate", logs, "--vehicle", v.to_str().unwrap(), "--json"];
    a.extend_from_slice(extra);
    let o = run(&a);
    let j = json(&stdout(&o));
    Row {
        dac: j["mape_dac_pct"].as_f64().unwrap(),
        no_dac: j["mape_no_dac_pct"].as_f64().unwrap(),
        used: j["dives_used"].as_u64().unwrap(),
        read: j["dives_read"].as_u64().unwrap(),
        code: o.status.code().unwrap(),
    }
}

/// The row of `glider` with `without` turned off in the vehicle.
fn row(glider: &str, without: &str) -> Row {
    let dir = tempfile::tempdir().unwrap();
    let v = make(dir.path(), &own_files(glider), without);
    validate(&logs(glider), &v, &[])
}

/// `r`'s MAPEs are (dac, no_dac) to 0.01 % (the table's rounding), with
/// every usable dive used.
fn assert_row(what: &str, r: &Row, dac: f64, no_dac: f64) {
    assert!(
        (r.dac - dac).abs() < 0.006 && (r.no_dac - no_dac).abs() < 0.006,
        "{what}: {r:?}, documented {dac} % / {no_dac} %"
    );
    assert_eq!((r.code, r.used + 1), (0, r.read), "{what}: {r:?}");
}

/// Each `(without, dac, no_dac)` of `rows`: `glider`'s vehicle made with
/// that fix turned off validates to those MAPEs ([`assert_row`]).
fn assert_rows(glider: &str, rows: &[(&str, f64, f64)]) {
    for &(without, dac, no_dac) in rows {
        let r = row(glider, without);
        assert_row(&format!("{glider} without {without}"), &r, dac, no_dac);
    }
}

/// Each switch of `unchanged` turned off changes `glider`'s MAPEs not at
/// all, bit for bit (a fix that does not apply to that glider's files).
fn assert_unchanged(glider: &str, unchanged: &[&str]) {
    let all = row(glider, "");
    for without in unchanged {
        let r = row(glider, without);
        assert_eq!(
            (r.dac, r.no_dac),
            (all.dac, all.no_dac),
            "{glider} {without}"
        );
    }
}

#[test]
fn sg249_each_fix_turned_off_alone() {
    assert_rows(
        "SG249",
        &[
            ("", 7.00, 10.21),
            ("sensor-duty", 15.81, 19.93),
            ("own-density", 8.04, 6.80),
            ("pump-gc", 9.40, 5.85),
            ("hd-s", 27.22, 28.25),
            ("nc-flight-model", 14.20, 15.13),
        ],
    );
}

#[test]
fn sg249_switches_that_change_nothing_there() {
    assert_unchanged(
        "SG249",
        &[
            "two-packs",
            "own-stall",
            "own-depth",
            "neutral-cap",
            "assignments",
        ],
    );
}

#[test]
fn sg561_each_fix_turned_off_alone() {
    assert_rows(
        "SG561",
        &[
            ("", 13.46, 71.16),
            ("sensor-duty", 13.43, 71.53),
            ("own-density", 18.43, 99.51),
            ("assignments", 13.47, 71.11),
            ("pump-span", 38.74, 139.32),
            ("sheet-order", 16.46, 96.16),
        ],
    );
}

#[test]
fn sg561_switches_that_change_nothing_there() {
    assert_unchanged("SG561", &["two-packs", "pump-gc", "hd-s", "neutral-cap"]);
}

#[test]
fn sg249_without_its_own_files_and_all_fixes_off() {
    let dir = tempfile::tempdir().unwrap();
    // Cause 5: before, SG249 borrowed SG561's .m.
    let mut m = vec![sg561_m()];
    m.extend(sg249());
    let v = make(dir.path(), &m, "");
    assert_row(
        "SG249 with SG561's .m",
        &validate(&logs("SG249"), &v, &[]),
        45.18,
        46.12,
    );
    let v = make(dir.path(), &m, "all");
    let r = validate(&logs("SG249"), &v, &["--without", "accounting"]);
    assert_row("SG249 all off", &r, 28.49, 32.08);
    // Every switch off is the code before issue 20 (1bc3e03) for real: on
    // the dive files its table was measured on, its very numbers.
    let mut m12 = vec![sg561_m()];
    m12.extend(sg249_with("p2490012.nc"));
    let v = make(dir.path(), &m12, "all");
    let r = validate(&logs("SG249"), &v, &["--without", "accounting"]);
    assert_row("SG249 all off, p2490012.nc", &r, 34.00, 36.60);
    let v = make(dir.path(), &sg561_with("p5610005.nc"), "all");
    let r = validate(&logs("SG561"), &v, &["--without", "accounting"]);
    assert_row("SG561 all off, p5610005.nc", &r, 19.39, 245.95);
    // A name that is not a vehicle's fix is refused, naming the choices.
    let o = run(&[
        "vehicle",
        "from-seaglider",
        "--log",
        &sg249()[1],
        "--without",
        "bands",
        "-o",
        dir.path().join("x.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`bands`") && stderr(&o).contains("pilot-hd"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.path().join("x.json").exists());
}

#[test]
fn all_off_and_the_pilots_flight_model() {
    assert_row("SG561 all off", &row("SG561", "all"), 31.80, 120.05);
    assert_row("SG249 all off", &row("SG249", "all"), 14.62, 18.21);
    // Without the pilot's $HD_* SG561's .m gives its last commented-out
    // regression (hd_c 2.53e-12, line 34): no valid vehicle, exit 2.
    let dir = tempfile::tempdir().unwrap();
    let mut a: Vec<String> = ["vehicle", "from-seaglider"].map(String::from).to_vec();
    a.extend(sg561());
    a.extend(["--without", "pilot-hd", "-o"].map(String::from));
    a.push(dir.path().join("x.json").display().to_string());
    let o = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(2), "{}", stdout(&o));
    assert!(stderr(&o).contains("k_d_kg_per_m_rad2"), "{}", stderr(&o));
    // With the first assignment (line 16's 9.85e-6) as before, it flies.
    let v = make(dir.path(), &sg561(), "pilot-hd,assignments");
    assert_row(
        "SG561 without pilot-hd,assignments",
        &validate(&logs("SG561"), &v, &[]),
        13.47,
        71.11,
    );
}

/// `calibrate --train-dives N --json` held-out MAPE and fitted control power.
fn hold_out(glider: &str, n: &str, without: &[&str]) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let v = make(dir.path(), &own_files(glider), "");
    let out = dir.path().join("c.json");
    let mut a = vec![
        "calibrate",
        &logs(glider),
        "--vehicle",
        v.to_str().unwrap(),
        "--train-dives",
        n,
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    a.extend(without.iter().map(|s| s.to_string()));
    let o = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let j = json(&stdout(&o));
    let control = j["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["path"] == "power.control_power_w")
        .unwrap()["fitted"]
        .as_f64()
        .unwrap();
    (j["mape_held_out_pct"].as_f64().unwrap(), control)
}

#[test]
fn the_bands_turned_off_give_the_unbounded_hold_out() {
    // SG561 fit on dives 3-6, predicting 7-9: 13.20 % within the bands,
    // 23.20 % without (control 0.397 W where its records say 0.112 W).
    let (h, c) = hold_out("SG561", "4", &[]);
    assert!(
        (h - 13.20).abs() < 0.006 && (c - 0.134).abs() < 0.0006,
        "{h} {c}"
    );
    let (h, c) = hold_out("SG561", "4", &["--without", "bands"]);
    assert!(
        (h - 23.20).abs() < 0.006 && (c - 0.397).abs() < 0.0006,
        "{h} {c}"
    );
    // SG249 fit on 11-13, predicting 14-15: 0.99 % and 4.76 %.
    let (h, _) = hold_out("SG249", "3", &[]);
    assert!((h - 0.99).abs() < 0.006, "{h}");
    let (h, c) = hold_out("SG249", "3", &["--without", "bands"]);
    assert!(
        (h - 4.76).abs() < 0.006 && (c - 0.135).abs() < 0.0006,
        "{h} {c}"
    );
}

/// The vehicle `j` with its density table cut after `max_m` (m), written
/// to `to`.
fn cut_density(j: &mut serde_json::Value, max_m: f64, to: &std::path::Path) -> std::path::PathBuf {
    let t = &mut j["environment"]["density"]["table"];
    let keep: Vec<usize> = (0..t["depth_m"].as_array().unwrap().len())
        .filter(|&i| t["depth_m"][i].as_f64().unwrap() <= max_m)
        .collect();
    for k in ["depth_m", "density_kg_per_m3"] {
        t[k] = keep
            .iter()
            .map(|&i| t[k][i].clone())
            .collect::<Vec<_>>()
            .into();
    }
    std::fs::write(to, j.to_string()).unwrap();
    to.to_path_buf()
}

#[test]
fn accounting_turned_off_skips_the_dives_just_past_the_density_table() {
    let dir = tempfile::tempdir().unwrap();
    let v = make(dir.path(), &sg249(), "");
    let mut j = json(&std::fs::read_to_string(&v).unwrap());
    // SG249's table cut after 974.6 m; dives 12-15 fly to 987-989 m.
    let cut = cut_density(&mut j, 975.0, &dir.path().join("cut.json"));
    let with = validate(&logs("SG249"), &cut, &[]);
    assert_row("cut, with the accounting", &with, 7.00, 10.22);
    let without = validate(&logs("SG249"), &cut, &["--without", "accounting"]);
    // Before: 4 of the 5 measured dives skipped, the MAPE over dive 11
    // alone, and exit 0.
    assert_eq!(
        (without.used, without.read, without.code),
        (1, 6, 0),
        "{without:?}"
    );
    assert!((without.dac - 17.08).abs() < 0.006, "{without:?}");
    // With the accounting on, that would have exited 3.
    let cut960 = cut_density(&mut j, 960.0, &dir.path().join("cut960.json"));
    assert_eq!(validate(&logs("SG249"), &cut960, &[]).code, 3);
    assert_eq!(
        validate(&logs("SG249"), &cut960, &["--without", "accounting"]).code,
        0
    );
}

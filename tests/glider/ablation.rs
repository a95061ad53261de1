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

/// SG561 from its `.m` and every dive's `.nc`, the newest first (its
/// pump table then spans the 93-903 m it pumped at).
fn sg561() -> Vec<String> {
    let d = shared_data().join("seaglider-sg561");
    let mut a = vec![
        d.join("sg_calib_constants.m").display().to_string(),
        "--log".into(),
        d.join("nc/p5610009.nc").display().to_string(),
    ];
    a.extend((2..=8).map(|n| d.join(format!("nc/p561000{n}.nc")).display().to_string()));
    a
}

fn sg249() -> Vec<String> {
    let nc = shared_data().join("seaglider-sg249/nc/p2490015.nc");
    vec!["--log".into(), nc.display().to_string()]
}

fn logs(glider: &str) -> String {
    let d = match glider {
        "SG561" => "seaglider-sg561/nc",
        _ => "seaglider-sg249/nc",
    };
    shared_data().join(d).display().to_string()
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
    let m = if glider == "SG561" { sg561() } else { sg249() };
    // Every fix off is validate's `calls` off too; `call-gap` is
    // validate's alone.
    let (made, extra): (&str, &[&str]) = match without {
        "all" => (without, &["--without", "calls"]),
        "call-gap" => ("", &["--without", "call-gap"]),
        _ => (without, &[]),
    };
    let v = make(dir.path(), &m, made);
    validate(&logs(glider), &v, extra)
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

#[test]
fn sg249_each_fix_turned_off_alone() {
    for (without, dac, no_dac) in [
        ("", 2.69, 5.58),
        ("sensor-duty", 11.23, 15.30),
        ("own-density", 6.46, 3.31),
        ("pump-table", 2.49, 5.70),
        ("hd-s", 22.66, 23.66),
        ("nc-flight-model", 9.62, 10.51),
        // Round 6: the calls the records miss at the mean recorded call.
        ("call-gap", 4.88, 8.05),
    ] {
        assert_row(
            &format!("SG249 without {without}"),
            &row("SG249", without),
            dac,
            no_dac,
        );
    }
}

#[test]
fn sg249_switches_that_change_nothing_there() {
    // The switches that change nothing on SG249 change nothing, bit for bit.
    let all = row("SG249", "");
    for without in [
        "two-packs",
        "own-stall",
        "own-depth",
        "neutral-cap",
        "assignments",
        // Its pump table replaces the lines these chose between.
        "pump-gc",
        "pump-span",
        // A .nc alone: the basestation's abs_compress already.
        "nc-compress",
    ] {
        let r = row("SG249", without);
        assert_eq!((r.dac, r.no_dac), (all.dac, all.no_dac), "{without}");
    }
}

#[test]
fn sg561_each_fix_turned_off_alone() {
    for (without, dac, no_dac) in [
        ("", 8.35, 68.84),
        ("sensor-duty", 8.40, 69.21),
        ("own-density", 30.64, 91.07),
        ("assignments", 8.35, 68.83),
        ("sheet-order", 8.34, 68.83),
        ("pump-table", 10.90, 67.51),
        ("nc-compress", 14.69, 49.55),
        ("pump-table,nc-compress", 18.34, 48.09),
        ("call-gap", 7.07, 61.40),
    ] {
        assert_row(
            &format!("SG561 without {without}"),
            &row("SG561", without),
            dac,
            no_dac,
        );
    }
}

#[test]
fn sg561_switches_that_change_nothing_there() {
    let all = row("SG561", "");
    // The pump table replaces the lines pump-gc and pump-span chose between.
    for without in ["two-packs", "pump-gc", "pump-span", "hd-s", "neutral-cap"] {
        let r = row("SG561", without);
        assert_eq!((r.dac, r.no_dac), (all.dac, all.no_dac), "{without}");
    }
}

#[test]
fn the_unrecorded_calls_costed_and_with_the_pump_table_and_compressibility() {
    // `validate --without calls` (and with the vehicle's two fixes off):
    // the three are worth most together on SG561.
    let dir = tempfile::tempdir().unwrap();
    for (glider, without, dac, no_dac) in [
        ("SG561", "", 21.49, 55.94),
        ("SG561", "pump-table", 25.41, 54.21),
        ("SG561", "nc-compress", 36.96, 37.13),
        ("SG561", "pump-table,nc-compress", 38.49, 40.37),
        ("SG249", "", 6.93, 10.10),
        ("SG249", "pump-table", 7.00, 10.21),
    ] {
        let m = if glider == "SG561" { sg561() } else { sg249() };
        let v = make(dir.path(), &m, without);
        let r = validate(&logs(glider), &v, &["--without", "calls"]);
        assert_row(
            &format!("{glider} without {without},calls"),
            &r,
            dac,
            no_dac,
        );
    }
    // SG561 from its newest dive alone: its $GC moves all at 903 m, no
    // table; the compressibility and the calls alone then make it worse.
    let d = shared_data().join("seaglider-sg561");
    let m9 = [
        d.join("sg_calib_constants.m").display().to_string(),
        "--log".into(),
        d.join("nc/p5610009.nc").display().to_string(),
    ];
    let v = make(dir.path(), &m9, "");
    assert_row(
        "SG561 p5610009.nc alone",
        &validate(&logs("SG561"), &v, &[]),
        38.96,
        123.93,
    );
    let v = make(dir.path(), &m9, "pump-table,nc-compress");
    let r = validate(&logs("SG561"), &v, &["--without", "calls"]);
    assert_row("SG561 p5610009.nc alone, before", &r, 13.46, 71.16);
}

#[test]
fn sg249_without_its_own_files_and_all_fixes_off() {
    let dir = tempfile::tempdir().unwrap();
    // Cause 5: before, SG249 borrowed SG561's .m.
    let mut m = vec![
        shared_data()
            .join("seaglider-sg561/sg_calib_constants.m")
            .display()
            .to_string(),
    ];
    m.extend(sg249());
    let v = make(dir.path(), &m, "");
    assert_row(
        "SG249 with SG561's .m",
        &validate(&logs("SG249"), &v, &[]),
        16.28,
        17.17,
    );
    let v = make(dir.path(), &m, "all");
    let r = validate(&logs("SG249"), &v, &["--without", "accounting,calls"]);
    assert_row("SG249 all off", &r, 28.49, 32.08);
    // Every switch off is the code before issue 20 (1bc3e03) for real: on
    // the dive files its table was measured on, its very numbers.
    let d = shared_data().join("seaglider-sg249/nc/p2490012.nc");
    let m12 = [m[0].clone(), "--log".into(), d.display().to_string()];
    let v = make(dir.path(), &m12, "all");
    let r = validate(&logs("SG249"), &v, &["--without", "accounting,calls"]);
    assert_row("SG249 all off, p2490012.nc", &r, 34.00, 36.60);
    let d = shared_data().join("seaglider-sg561");
    let m5 = [
        d.join("sg_calib_constants.m").display().to_string(),
        "--log".into(),
        d.join("nc/p5610005.nc").display().to_string(),
    ];
    let v = make(dir.path(), &m5, "all");
    let r = validate(&logs("SG561"), &v, &["--without", "accounting,calls"]);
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
        8.35,
        68.83,
    );
}

/// `calibrate --train-dives N --json` held-out MAPE and fitted control power.
fn hold_out(glider: &str, n: &str, without: &[&str]) -> (f64, f64) {
    let dir = tempfile::tempdir().unwrap();
    let m = if glider == "SG561" { sg561() } else { sg249() };
    let v = make(dir.path(), &m, "");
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

/// The calibrated chronological hold-outs of docs/validation.md: glider,
/// `--train-dives`, `--without`, held-out MAPE %, fitted control W.
type HoldOut = (&'static str, &'static str, &'static str, f64, f64);

/// SG561 fit on dives 3-6, predicting 7-9: 3.26 % within the bands
/// (control 0.089 W and the calls' comms power at their bands' foot),
/// 3.87 % without (control 0.076 W where its records say 0.112 W), 12.78 %
/// without the calls costed (control 0.134 W, its band's top). SG249 fit
/// on 11-13, predicting 14-15: 0.50 % and 0.43 %.
const BANDS: [HoldOut; 5] = [
    ("SG561", "4", "", 3.26, 0.089),
    ("SG561", "4", "bands", 3.87, 0.076),
    ("SG561", "4", "calls", 12.78, 0.134),
    ("SG249", "3", "", 0.50, 0.074),
    ("SG249", "3", "bands", 0.43, 0.078),
];

/// Round 6's rules turned off: the calls from each dive's own surface gap
/// (`call-gap`) and the fitted pump table continued with the pump's
/// hydraulic work (`pump-deep`); SG561's 12.32 % of round 5 is both off.
const ROUND_SIX: [HoldOut; 5] = [
    ("SG561", "4", "call-gap", 8.82, 0.103),
    ("SG561", "4", "pump-deep", 6.76, 0.089),
    ("SG561", "4", "call-gap,pump-deep", 12.32, 0.103),
    ("SG249", "3", "call-gap", 1.06, 0.074),
    ("SG249", "3", "pump-deep", 0.50, 0.074),
];

#[test]
fn the_bands_turned_off_give_the_unbounded_hold_out() {
    BANDS.iter().for_each(assert_hold_out);
}

#[test]
fn round_six_rules_turned_off_alone_and_together() {
    ROUND_SIX.iter().for_each(assert_hold_out);
}

/// [`hold_out`] with `--without` the row's (none when empty) gives its
/// held-out % and control W, to 0.01 % and 0.001 W.
fn assert_hold_out(&(glider, n, without, held, control): &HoldOut) {
    let w: &[&str] = if without.is_empty() {
        &[]
    } else {
        &["--without", without]
    };
    let (h, c) = hold_out(glider, n, w);
    assert!(
        (h - held).abs() < 0.006 && (c - control).abs() < 0.0006,
        "{glider} without {without}: {h} % {c} W, documented {held} % {control} W"
    );
}

#[test]
fn accounting_turned_off_skips_the_dives_just_past_the_density_table() {
    let dir = tempfile::tempdir().unwrap();
    let v = make(dir.path(), &sg249(), "");
    let mut j = json(&std::fs::read_to_string(&v).unwrap());
    // SG249's table cut after 974.6 m; dives 12-15 fly to 987-989 m.
    let t = &mut j["environment"]["density"]["table"];
    let keep: Vec<usize> = (0..t["depth_m"].as_array().unwrap().len())
        .filter(|&i| t["depth_m"][i].as_f64().unwrap() <= 975.0)
        .collect();
    for k in ["depth_m", "density_kg_per_m3"] {
        t[k] = keep
            .iter()
            .map(|&i| t[k][i].clone())
            .collect::<Vec<_>>()
            .into();
    }
    let cut = dir.path().join("cut.json");
    std::fs::write(&cut, j.to_string()).unwrap();
    let with = validate(&logs("SG249"), &cut, &[]);
    assert_row("cut, with the accounting", &with, 2.69, 5.59);
    let without = validate(&logs("SG249"), &cut, &["--without", "accounting"]);
    // Before: 4 of the 5 measured dives skipped, the MAPE over dive 11
    // alone, and exit 0.
    assert_eq!(
        (without.used, without.read, without.code),
        (1, 6, 0),
        "{without:?}"
    );
    assert!((without.dac - 0.68).abs() < 0.006, "{without:?}");
    // With the accounting on, that would have exited 3.
    let cut960 = {
        let t = &mut j["environment"]["density"]["table"];
        let keep: Vec<usize> = (0..t["depth_m"].as_array().unwrap().len())
            .filter(|&i| t["depth_m"][i].as_f64().unwrap() <= 960.0)
            .collect();
        for k in ["depth_m", "density_kg_per_m3"] {
            t[k] = keep
                .iter()
                .map(|&i| t[k][i].clone())
                .collect::<Vec<_>>()
                .into();
        }
        let p = dir.path().join("cut960.json");
        std::fs::write(&p, j.to_string()).unwrap();
        p
    };
    assert_eq!(validate(&logs("SG249"), &cut960, &[]).code, 3);
    assert_eq!(
        validate(&logs("SG249"), &cut960, &["--without", "accounting"]).code,
        0
    );
}

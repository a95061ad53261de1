//! Issue 20: a vehicle made by `vehicle from-seaglider` from a glider's own
//! files predicts that glider's dives (uncalibrated MAPE with the DAC under
//! the paper's 14.45 % and under the MAPE without it), on SG561 and SG249;
//! every dive is used or skipped with its reason.

use crate::common::*;

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("{e}: {s}"))
}

/// Makes a vehicle from `args` (after `vehicle from-seaglider`), validates
/// `logs` with it and returns (the from-seaglider output, validate's JSON).
fn vehicle_and_validate(args: &[&str], logs: &str) -> (String, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.json");
    let mut a = vec!["vehicle", "from-seaglider"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--output", out.to_str().unwrap()]);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let made = stdout(&o);
    let o = run(&[
        "validate",
        logs,
        "--vehicle",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    (made, json(&stdout(&o)))
}

/// A `--json` report's accounting: dives read and used, the first skipped
/// dive and a word of its reason.
fn assert_accounting(j: &serde_json::Value, read: u64, used: u64, first: u64, why: &str) {
    assert_eq!(
        (j["dives_read"].as_u64(), j["dives_used"].as_u64()),
        (Some(read), Some(used)),
        "{j}"
    );
    assert_eq!(j["skipped"][0]["dive"], first, "{j}");
    assert!(
        j["skipped"][0]["reason"].as_str().unwrap().contains(why),
        "{j}"
    );
}

fn f(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"))
}

#[test]
fn sg249_from_its_own_nc_alone_predicts_its_dives() {
    let d = shared_data().join("seaglider-sg249/nc");
    let nc = d.join("p2490015.nc");
    let (made, v) = vehicle_and_validate(&["--log", nc.to_str().unwrap()], d.to_str().unwrap());
    // Named after the glider, not SG561; its own pump line, density and depth.
    assert!(made.contains("Seaglider SG249 (NANOOS Apr-2024)"), "{made}");
    assert!(made.contains("$GC table"), "{made}");
    assert!(made.contains("density from the glider's own CTD"), "{made}");
    let (with, without) = (f(&v, "mape_dac_pct"), f(&v, "mape_no_dac_pct"));
    assert!(with < 14.45, "{with} {v}");
    assert!(with < without, "{with} {without}");
    // Six dives read, five with measured energy; the first has no counter difference.
    assert_accounting(&v, 6, 5, 10, "previous dive");
}

#[test]
fn sg561_from_its_own_files_predicts_its_dives() {
    let d = shared_data().join("seaglider-sg561");
    let nc = d.join("nc/p5610009.nc");
    let m = d.join("sg_calib_constants.m");
    // Every dive's file, the newest first: the pump table spans 93-903 m.
    let more: Vec<String> = (2..=8)
        .map(|n| d.join(format!("nc/p561000{n}.nc")).display().to_string())
        .collect();
    let mut a = vec![m.to_str().unwrap(), "--log", nc.to_str().unwrap()];
    a.extend(more.iter().map(String::as_str));
    let (made, v) = vehicle_and_validate(&a, d.join("nc").to_str().unwrap());
    assert!(
        made.contains("power.pump_table from the dives' own $GC moves"),
        "{made}"
    );
    assert!(
        made.contains("904 m 34.0 W 1.13 cc/s (30.1 J/cc)"),
        "{made}"
    );
    assert!(
        made.contains("Seaglider SG561 (provolo_lofoten_may2016)"),
        "{made}"
    );
    let (with, without) = (f(&v, "mape_dac_pct"), f(&v, "mape_no_dac_pct"));
    assert!(with < 14.45, "{with} {v}");
    assert!(with < without, "{with} {without}");
    assert_eq!(
        (v["dives_read"].clone(), v["dives_used"].clone()),
        (8.into(), 7.into())
    );
}

#[test]
fn the_warnings_are_grouped_and_a_nc_in_place_of_the_m_is_named() {
    let d = shared_data().join("seaglider-sg561");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.json");
    let log = d.join("p5610006.log");
    let o = run(&[
        "vehicle",
        "from-seaglider",
        d.join("sg_calib_constants.m").to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    // The last assignment in the file (line 30), not the earlier one (line 23);
    // the hull's compressibility from the glider's sheet, not the .nc's.
    assert!(text.contains("glider_length = 1.8 (line 30)"), "{text}");
    assert!(
        text.contains("abs_compress = 0.00000418 (line 19)"),
        "{text}"
    );
    // One line per source, not one per value: the constants' sources, then
    // the envelope's (issue 21: what it took, what it defaulted, what it
    // read and did not use, the ballast cap).
    let warnings: Vec<&str> = text.lines().filter(|l| l.starts_with("warning:")).collect();
    let constants = warnings
        .iter()
        .filter(|l| !l.contains("envelope") && !l.contains('$'))
        .count();
    assert!(constants <= 6, "{constants}: {text}");
    // (12 with the one naming the pump lines used where one dive's moves
    // give no pump table.)
    assert!(warnings.len() <= 12, "{}: {text}", warnings.len());
    assert_eq!(
        text.lines()
            .filter(|l| l.starts_with("warning: defaulted"))
            .count(),
        1,
        "{text}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    // The stall limit from SG561's own lift and drag, the depth from $D_ABORT.
    assert_eq!(v["limits"]["rated_depth_m"], 700.0);
    let stall = v["limits"]["max_attack_deg"].as_f64().unwrap();
    assert!(stall > 1.0 && stall < 45.0, "{stall}");
    // A .nc where the .m goes: exit 2 saying what to do, no file written.
    let out2 = dir.path().join("w.json");
    let nc = d.join("nc/p5610009.nc");
    let o = run(&[
        "vehicle",
        "from-seaglider",
        nc.to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--log"), "{}", stderr(&o));
    assert!(!out2.exists());
}

#[test]
fn device_records_at_their_packs_volts_add_up_to_the_counters() {
    // SG249 has one pack in use ($AH0_10V 0): every device at $24V_AH's
    // volts; the device records then account for the counters' energy.
    let d = shared_data().join("seaglider-sg249/nc");
    let set =
        glider_plan::io::logs::read_logs(std::slice::from_ref(&d), &Default::default()).unwrap();
    for dive in set.dives.iter().filter(|d| d.id >= 13) {
        let e = dive.energy.unwrap().energy_j;
        let dev: f64 = dive
            .devices
            .as_ref()
            .unwrap()
            .devices
            .iter()
            .map(|u| u.energy_j)
            .sum();
        assert!(
            rel(dev, e) < 0.01,
            "dive {}: {dev} J against {e} J",
            dive.id
        );
    }
    let p = glider_plan::io::logs::seaglider::read_pack_counters(&d.join("p2490013.nc")).unwrap();
    assert!(!p.two_packs);
    assert_eq!(p.high, Some((14.58, 5.522)));
}

/// The `.m` reader: active, commented-out and labelled assignments; the
/// last commented-out one is in force.
#[test]
fn active_commented_and_labelled_assignments() {
    let c = glider_plan::io::logs::calib_constants::CalibConstants::parse(
        "  mass=53.959;% kg\n%  volmax=53109;% FM_ignore % cc\n%    glider_length=2;\n%     glider_length=1.8;% FM_ignore\nid_str='5;61'; rho0 = 1028 ; % x=1\nbad = 1 + ;\n",
        "c.m",
    );
    assert_eq!(c.active_number("mass").unwrap(), Some((53.959, 1)));
    assert_eq!(c.active_number("volmax").unwrap(), None);
    assert_eq!(c.commented_number("volmax"), Some((53109.0, 2)));
    // The last assignment in the file is the one in force.
    assert_eq!(c.commented_number("glider_length"), Some((1.8, 4)));
    let two = glider_plan::io::logs::calib_constants::CalibConstants::parse(
        "% hd_a=1e-3;% FM_ignore\n%  hd_a = 3e-3;\n",
        "c.m",
    );
    assert_eq!(two.commented_number("hd_a"), Some((3e-3, 2)));
    assert_eq!(c.text("id_str").as_deref(), Some("5;61"));
    assert_eq!(c.active_number("rho0").unwrap(), Some((1028.0, 5)));
    assert_eq!(c.commented_number("x"), Some((1.0, 5)));
    let e = c.active_number("bad").unwrap_err().to_string();
    assert!(e.contains("c.m:6") && e.contains("bad"), "{e}");
}

/// `vehicle from-seaglider` into `dir/name`; returns the vehicle's JSON.
fn make_vehicle(args: &[&str], dir: &std::path::Path, name: &str) -> serde_json::Value {
    let out = dir.join(name);
    let mut a = vec!["vehicle", "from-seaglider"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--output", out.to_str().unwrap()]);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    json(&std::fs::read_to_string(out).unwrap())
}

/// SG249's own vehicle with its density table cut after `last_m`.
fn sg249_cut_at(dir: &std::path::Path, last_m: f64) -> std::path::PathBuf {
    let nc = shared_data().join("seaglider-sg249/nc/p2490015.nc");
    let mut v = make_vehicle(&["--log", nc.to_str().unwrap()], dir, "full.json");
    let t = &mut v["environment"]["density"]["table"];
    let keep: Vec<usize> = t["depth_m"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .filter(|(_, z)| z.as_f64().unwrap() <= last_m)
        .map(|(i, _)| i)
        .collect();
    for k in ["depth_m", "density_kg_per_m3"] {
        let col: Vec<serde_json::Value> = keep.iter().map(|&i| t[k][i].clone()).collect();
        t[k] = col.into();
    }
    let p = dir.join(format!("cut{last_m}.json"));
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    p
}

#[test]
fn dives_a_few_metres_past_the_density_profile_are_extrapolated_not_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let logs = shared_data().join("seaglider-sg249/nc");
    let logs = logs.to_str().unwrap();
    // The table ends at 974.6 m; dives 12-15 fly to 987-989 m: within the
    // 20 m tolerance, modelled on the deepest gradient, with a warning.
    let v = sg249_cut_at(dir.path(), 975.0);
    let o = run(&["validate", logs, "--vehicle", v.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let j = json(&stdout(&o));
    assert_eq!(
        (j["dives_read"].clone(), j["dives_used"].clone()),
        (6.into(), 5.into())
    );
    let w = j["extrapolated"].as_str().unwrap();
    assert!(w.contains("12, 13, 14, 15") && w.contains("20 m"), "{w}");
    // The gradient continued is SG249's own: the MAPE is that of the whole
    // table (2.69 %) to 0.05 %.
    assert!((f(&j, "mape_dac_pct") - 2.69).abs() < 0.05, "{j}");
    // The text says it too.
    let o = run(&["validate", logs, "--vehicle", v.to_str().unwrap()]);
    assert!(
        stdout(&o).contains("warning: dive(s) 12, 13, 14, 15 reach"),
        "{}",
        stdout(&o)
    );
    // Cut at 955 m the dives are 33 m past: skipped, each with its reason,
    // and 1 of 6 used exits 3.
    let v = sg249_cut_at(dir.path(), 960.0);
    let o = run(&["validate", logs, "--vehicle", v.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(3), "{}{}", stdout(&o), stderr(&o));
    let j = json(&stdout(&o));
    assert_eq!(j["dives_used"], 1);
    let skipped = j["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 5);
    assert!(
        skipped[1]["reason"]
            .as_str()
            .unwrap()
            .contains("beyond the 955.3 m"),
        "{j}"
    );
}

/// `calibrate --json` on `logs` with `vehicle` and `extra` flags.
fn calibrate_json(
    logs: &str,
    vehicle: &std::path::Path,
    extra: &[&str],
) -> (i32, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.json");
    let mut a = vec![
        "calibrate",
        logs,
        "--vehicle",
        vehicle.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ];
    a.extend_from_slice(extra);
    let o = run(&a);
    (o.status.code().unwrap(), json(&stdout(&o)))
}

#[test]
fn calibrate_accounts_for_every_dive_and_extrapolates_like_validate() {
    let dir = tempfile::tempdir().unwrap();
    let logs = shared_data().join("seaglider-sg249/nc");
    let v = sg249_cut_at(dir.path(), 975.0);
    let (code, j) = calibrate_json(logs.to_str().unwrap(), &v, &["--train-dives", "3"]);
    assert_eq!(code, 0, "{j}");
    assert_accounting(&j, 6, 5, 10, "measured");
    assert!(
        j["extrapolated"]
            .as_str()
            .unwrap()
            .contains("12, 13, 14, 15"),
        "{j}"
    );
    // 33 m past: 4 dives skipped, 1 used of 6: fewer than 2 to fit, exit 3.
    let v = sg249_cut_at(dir.path(), 960.0);
    let o = run(&[
        "calibrate",
        logs.to_str().unwrap(),
        "--vehicle",
        v.to_str().unwrap(),
        "-o",
        dir.path().join("n.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}{}", stdout(&o), stderr(&o));
    // Each skipped dive with its reason, in the error.
    let e = stderr(&o);
    assert!(
        e.contains("dive 13: cycle 1") && e.contains("beyond the 955.3 m"),
        "{e}"
    );
    assert!(
        e.contains("dive 10: no measured energy") && e.contains("of 6 dives read"),
        "{e}"
    );
    assert!(!dir.path().join("n.json").exists());
}

/// The coefficient at `path` in a `calibrate --json` report.
fn param<'a>(j: &'a serde_json::Value, path: &str) -> &'a serde_json::Value {
    j["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|q| q["path"] == path)
        .unwrap_or_else(|| panic!("{path}: {j}"))
}

/// Every power the device records give stays within 20 % of them; the
/// report names the bounds and which bind.
fn assert_within_records(j: &serde_json::Value) {
    let rp = j["record_powers"].as_array().unwrap();
    assert!(!rp.is_empty(), "{j}");
    for p in rp {
        let (fw, rw) = (f(p, "fitted_w"), f(p, "records_w"));
        assert!(
            fw >= 0.8 * rw * (1.0 - 1e-9) && fw <= 1.2 * rw * (1.0 + 1e-9),
            "{p}"
        );
        let param = param(j, p["path"].as_str().unwrap());
        assert!(
            param["bounds_from"]
                .as_str()
                .unwrap()
                .contains("device records"),
            "{param}"
        );
    }
}

#[test]
fn calibration_stays_within_the_device_records_and_the_chronological_hold_out_is_measured() {
    let dir = tempfile::tempdir().unwrap();
    // SG249: fitted on dives 11-13, predicting 14-15.
    let nc = shared_data().join("seaglider-sg249/nc/p2490015.nc");
    make_vehicle(&["--log", nc.to_str().unwrap()], dir.path(), "249.json");
    let logs = shared_data().join("seaglider-sg249/nc");
    let (code, j) = calibrate_json(
        logs.to_str().unwrap(),
        &dir.path().join("249.json"),
        &["--train-dives", "3"],
    );
    assert_eq!(code, 0, "{j}");
    assert_within_records(&j);
    // The control power binds at the records' +20 % (the dives want more).
    let control = param(&j, "power.control_power_w");
    assert_eq!(control["binds"], "upper", "{control}");
    // Measured: 6.60 % on the two later dives (5 % is not reached; the
    // unbounded fit reached 3.8 % with the comms power far past its records).
    // Measured 0.99 % with SG249's own flight model (hd_s = 0; 6.60 % with
    // the pilot's $HD_* read with hd_s = -1/4), 1.06 % with the calls
    // before dives 11-12 (in the counters, not the records) costed at the
    // mean of dives 13-15's, 0.50 % with each costed from its own surface
    // gap (the previous $GPS to its $GPS1: 977 and 688 s) times the
    // recorded calls' share of theirs (0.785).
    let h = f(&j, "mape_held_out_pct");
    assert!((h - 0.50).abs() < 0.01, "{h}");
    assert_call_from_gap(&j, 11, 977.0, 0.785);
    assert_eq!(
        j["calls_costed"]["dives"],
        serde_json::json!([10, 11, 12]),
        "{j}"
    );
    assert_eq!(
        j["calls_costed"]["from_dives"],
        serde_json::json!([13, 14, 15]),
        "{j}"
    );
    // --bound says otherwise: its bound, not the records', and named so.
    let (code, j) = calibrate_json(
        logs.to_str().unwrap(),
        &dir.path().join("249.json"),
        &["--train-dives", "3", "--bound", "power.control_power_w=0:5"],
    );
    assert_eq!(code, 0, "{j}");
    let control = param(&j, "power.control_power_w");
    assert_eq!(control["bounds_from"], "--bound", "{control}");
    assert_eq!(control["bounds"][1], 5.0, "{control}");
    // SG561: fitted on dives 3-6 (97-608 m), predicting 7-9 (603-901 m).
    let d = shared_data().join("seaglider-sg561");
    make_vehicle(
        &[
            d.join("sg_calib_constants.m").to_str().unwrap(),
            "--log",
            d.join("nc/p5610009.nc").to_str().unwrap(),
            d.join("nc/p5610003.nc").to_str().unwrap(),
            d.join("nc/p5610004.nc").to_str().unwrap(),
            d.join("nc/p5610005.nc").to_str().unwrap(),
            d.join("nc/p5610006.nc").to_str().unwrap(),
            d.join("nc/p5610007.nc").to_str().unwrap(),
            d.join("nc/p5610008.nc").to_str().unwrap(),
            d.join("nc/p5610002.nc").to_str().unwrap(),
        ],
        dir.path(),
        "561.json",
    );
    let (code, j) = calibrate_json(
        d.join("nc").to_str().unwrap(),
        &dir.path().join("561.json"),
        &["--train-dives", "4"],
    );
    assert_eq!(code, 0, "{j}");
    assert_within_records(&j);
    // Measured: 13.20 % (23.20 % before the bands, with the control power
    // at 3.5 times its records); 5 % is not reached: the calls outside the
    // records, the oil volume at depth and the pump's cost per cc, measured
    // in `sg561_counter_records_and_apogee_pumping_measured`.
    // 12.32 % with the calls the records miss costed at the mean recorded
    // call and the fitted table's last segment continued past 608 m; 3.26 %
    // with each call from its own surface gap and the pump's hydraulic
    // work to the rated depth: every held-out dive within 5 %.
    let h = f(&j, "mape_held_out_pct");
    assert!((h - 3.26).abs() < 0.01, "{h}");
    for d in j["held_out"].as_array().unwrap() {
        let m = d["measured_j"].as_f64().unwrap();
        let e = 100.0 * (d["fitted_j"].as_f64().unwrap() - m) / m;
        assert!(e.abs() < 5.0, "dive {}: {e} %", d["dive"]);
    }
    // Named: the calls the records of dives 3-6 and 9 miss (1.40-2.33 kJ),
    // each from its surface gap (dive 3: 1367 s; share 447+460 s of
    // 541+555 s), dive 2 (no dive before it read) the mean recorded call.
    assert_call_from_gap(&j, 3, 1367.0, 0.828);
    assert_eq!(j["calls_costed"]["per_dive"][0]["source"], "mean_call");
    assert_eq!(
        j["calls_costed"]["dives"],
        serde_json::json!([2, 3, 4, 5, 6, 9]),
        "{j}"
    );
    assert_eq!(
        j["calls_costed"]["from_dives"],
        serde_json::json!([7, 8]),
        "{j}"
    );
}

#[test]
fn two_packs_energy_per_pack_matches_the_ah_counters() {
    // tests/data/seaglider-twopack (make.py): both packs in use; over dive 2
    // the 24 V pack's counter advanced 0.088333 Ah (the motors' secs x mA)
    // and the 10 V pack's 0.034933 Ah (electronics, sensors, radio).
    let d = shared_data().join("seaglider-twopack");
    let p = glider_plan::io::logs::seaglider::read_pack_counters(&d.join("p9990002.nc")).unwrap();
    assert!(p.two_packs);
    assert_eq!(p.high, Some((23.8, 1.088333)));
    assert_eq!(p.low, Some((10.4, 0.534933)));
    let set =
        glider_plan::io::logs::read_logs(std::slice::from_ref(&d), &Default::default()).unwrap();
    let dive = set.dives.iter().find(|d| d.id == 2).unwrap();
    let (ah24, ah10) = (0.088333 * 3600.0, 0.034933 * 3600.0);
    // The dive's energy is both packs' counters at their own volts.
    let e = dive.energy.unwrap().energy_j;
    assert!((e - (ah24 * 23.8 + ah10 * 10.4)).abs() < 1.0, "{e}");
    // Per pack, the device records at that pack's volts give its counter's energy.
    use glider_plan::logs::DeviceRole::*;
    let (mut motors, mut rest) = (0.0, 0.0);
    for u in &dive.devices.as_ref().unwrap().devices {
        match u.role {
            Pump | Pitch | Roll | Valve => motors += u.energy_j,
            _ => rest += u.energy_j,
        }
    }
    assert!(rel(motors, ah24 * 23.8) < 1e-4, "{motors} {}", ah24 * 23.8);
    assert!(rel(rest, ah10 * 10.4) < 1e-4, "{rest} {}", ah10 * 10.4);
    // All at the 24 V pack's volts, the electronics would be 2.3 times theirs.
    assert!(rel(motors + rest, ah24 * 23.8 + ah10 * 23.8) > 0.1);
}

/// Issue 20, SG561's hold-out (docs/validation.md item 7): where the
/// energy the model misses is, measured on the glider's own records.
/// 1. The call before a dive is outside its device records on dives 3-6
///    and 9 (no Iridium on-time; the call sat between the previous
///    surfacing fix and `$GPS1`), yet in the counter: counter minus records
///    is 1.4-2.4 kJ there, and within 0.5 kJ on dives 7-8 whose records
///    hold the call (447 and 460 s of Iridium).
/// 2. The glider pumps the same ~293 cc at every apogee (+-146 cc about
///    `$C_VBD`), while the pump's energy per cc is not a line in depth:
///    3.7 J/cc at 93 m, 12.9 at 305 m, 17.5 at 605 m, 30 at 903 m.
#[test]
fn sg561_counter_records_and_apogee_pumping_measured() {
    use glider_plan::logs::DeviceRole;
    let d = shared_data().join("seaglider-sg561/nc");
    let set =
        glider_plan::io::logs::read_logs(std::slice::from_ref(&d), &Default::default()).unwrap();
    let mut per_cc = Vec::new();
    for dive in set.dives.iter().filter(|d| d.id >= 3) {
        let log = dive.devices.as_ref().unwrap();
        let records: f64 = log.devices.iter().map(|u| u.energy_j).sum();
        let gap = dive.energy.unwrap().energy_j - records;
        let comms_s = log.on_time_s(DeviceRole::Comms);
        if dive.id == 7 || dive.id == 8 {
            assert!(comms_s > 440.0 && comms_s < 470.0, "{} {comms_s}", dive.id);
            assert!(gap.abs() < 500.0, "dive {}: {gap}", dive.id);
        } else {
            assert_eq!(comms_s, 0.0, "dive {}", dive.id);
            assert!(gap > 1350.0 && gap < 2400.0, "dive {}: {gap}", dive.id);
        }
        // The apogee pumping: moves deeper than 10 m.
        let deep: Vec<_> = log
            .pump_moves
            .iter()
            .filter(|m| m.depth_m > 10.0 && m.volume_m3 > 0.0)
            .collect();
        let cc: f64 = deep.iter().map(|m| m.volume_m3 * 1e6).sum();
        assert!(cc > 288.0 && cc < 297.0, "dive {}: {cc} cc", dive.id);
        let j: f64 = deep.iter().map(|m| m.power_w * m.duration_s).sum();
        per_cc.push((dive.max_depth_m(), j / cc));
    }
    // J/cc by depth class: (deepest m, J/cc low, high).
    for (z, lo, hi) in [
        (97.0, 3.5, 3.9),
        (308.0, 12.6, 13.2),
        (608.0, 17.0, 18.0),
        (901.0, 29.5, 30.6),
    ] {
        for &(dz, e) in per_cc.iter().filter(|(dz, _)| (dz - z).abs() < 10.0) {
            assert!(e > lo && e < hi, "{dz} m: {e} J/cc");
        }
    }
    assert_eq!(per_cc.len(), 7);
    // SG249 the same: dives 11-12 without their calls, 13-15 with them.
    let d = shared_data().join("seaglider-sg249/nc");
    let set =
        glider_plan::io::logs::read_logs(std::slice::from_ref(&d), &Default::default()).unwrap();
    for dive in set.dives.iter().filter(|d| d.id >= 11) {
        let log = dive.devices.as_ref().unwrap();
        let records: f64 = log.devices.iter().map(|u| u.energy_j).sum();
        let gap = dive.energy.unwrap().energy_j - records;
        let comms_s = log.on_time_s(DeviceRole::Comms);
        if dive.id <= 12 {
            assert!(
                comms_s == 0.0 && gap > 1450.0 && gap < 1600.0,
                "{} {gap}",
                dive.id
            );
        } else {
            assert!(comms_s > 200.0 && gap.abs() < 50.0, "{} {gap}", dive.id);
        }
    }
}

/// `j`'s `calls_costed` costs dive `dive` from its surface gap `gap_s`
/// times the recorded calls' share `share` (both to 0.001).
fn assert_call_from_gap(j: &serde_json::Value, dive: u64, gap_s: f64, share: f64) {
    let c = &j["calls_costed"];
    let k = c["per_dive"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["dive"] == dive)
        .unwrap_or_else(|| panic!("dive {dive} not costed: {c}"));
    assert_eq!(k["source"], "surface_gap", "{k}");
    let got_share = c["call_share"].as_f64().unwrap();
    assert!((got_share - share).abs() < 0.001, "{c}");
    assert!((k["gap_s"].as_f64().unwrap() - gap_s).abs() < 0.5, "{k}");
    let want = gap_s * got_share;
    assert!((k["call_s"].as_f64().unwrap() - want).abs() < 0.5, "{k}");
}

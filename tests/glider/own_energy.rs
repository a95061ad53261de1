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
    assert_eq!(v["dives_read"], 6);
    assert_eq!(v["dives_used"], 5);
    assert_eq!(v["skipped"][0]["dive"], 10);
    assert!(
        v["skipped"][0]["reason"]
            .as_str()
            .unwrap()
            .contains("previous dive"),
        "{v}"
    );
}

#[test]
fn sg561_from_its_own_files_predicts_its_dives() {
    let d = shared_data().join("seaglider-sg561");
    let nc = d.join("nc/p5610009.nc");
    let m = d.join("sg_calib_constants.m");
    let (made, v) = vehicle_and_validate(
        &[m.to_str().unwrap(), "--log", nc.to_str().unwrap()],
        d.join("nc").to_str().unwrap(),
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
    assert!(warnings.len() <= 11, "{}: {text}", warnings.len());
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

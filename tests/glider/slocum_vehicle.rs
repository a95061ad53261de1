//! `vehicle from-slocum` on the comet's own binary logs (its values
//! against the independent refit of `slocum_g2.rs` and numbers read from
//! the files here), `validate` with it, and `replan`/`endurance` from the
//! comet's segments: the start at the newest segment's last valid fix, the
//! coulomb counter against `f_coulomb_battery_capacity`.

use std::path::{Path, PathBuf};

use glider_plan::io::logs::dbd::{DbdFile, nmea_to_deg};
use serde_json::Value;

use crate::common::*;

pub(super) fn comet() -> PathBuf {
    shared_data().join("slocum-comet/raw")
}

/// Makes the comet's vehicle in `dir`; (path, stdout).
pub(super) fn make_vehicle(dir: &Path) -> (PathBuf, String) {
    let out = dir.join("comet.json");
    let o = run(&[
        "vehicle",
        "from-slocum",
        comet().to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    (out, stdout(&o))
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64().unwrap_or_else(|| panic!("{path:?} in {v}"))
}

/// The last value written of `name` in a decoded file.
fn last_written(d: &DbdFile, name: &str) -> Option<f64> {
    d.columns(&[name]).iter().rev().find_map(|r| r[0])
}

#[test]
fn from_slocum_takes_the_comets_own_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let (path, out) = make_vehicle(dir.path());
    let v = read_json(&path);
    // The dbd headers: full_filename comet-2016-174-5-N, mission_name SUBEX.MI.
    assert_eq!(v["name"], "Slocum comet, mission SUBEX.MI");
    // The powers: the refit of slocum_g2.rs (its own move detection over
    // the decoded columns), which the built-in slocum-g2 rounds.
    let f = super::slocum_g2::fit();
    let p = &v["power"];
    for (got, want, what) in [
        (
            num(p, &["pump_power", "intercept_w"]),
            f[0],
            "pump intercept",
        ),
        (num(p, &["pump_power", "slope_w_per_m"]), f[1], "pump slope"),
        (
            num(p, &["pump_flow", "intercept_m3_per_s"]),
            f[2],
            "pump flow",
        ),
        (num(p, &["valve_power_w"]), f[3], "draw-in power"),
        (num(p, &["valve_flow_m3_per_s"]), f[4], "draw-in flow"),
        (num(p, &["pitch_motor_power", "intercept_w"]), f[5], "pitch"),
        (num(p, &["pitch_mass_speed_mps"]), f[6], "pitch speed"),
        (num(p, &["comms_power_w"]), f[10], "surface"),
    ] {
        assert!(rel(got, want) < 1e-9, "{what}: {got} against {want}");
    }
    // The hotel load is the counter less the moves (f[9]), shared between
    // the sensors (their energy below 2 m) and the rest.
    let sensors = v["sensors"].as_array().unwrap();
    let names: Vec<&str> = sensors
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    // The comet's ebd: CTD and FLNTU sample; its DVL and altimeter are
    // installed but never write a value after the first record.
    assert_eq!(names, ["ctd41cp", "flntu"], "{out}");
    let control = num(p, &["control_power_w"]);
    let line = out
        .lines()
        .find(|l| l.contains("power.control_power_w ="))
        .unwrap();
    let hotel = number_after(line, "diving segments, 13713 s: ");
    let sensor_w = number_after(line, "over that time, ");
    assert!((hotel - f[9]).abs() < 1e-4, "{hotel} against {}", f[9]);
    assert!((control - (f[9] - sensor_w)).abs() < 1e-4, "{line}");
    // Below 2 m the sensors are on a little less than the whole segment.
    let sum_w: f64 = sensors.iter().map(|s| num(s, &["power_w"])).sum();
    assert!(
        sensor_w > 0.8 * sum_w && sensor_w < sum_w,
        "{sensor_w} {sum_w}"
    );
    // The CTD samples nearly all the dive (about one update a second):
    // duty above 0.95 at 0.3 W.
    let ctd = num(&sensors[0], &["power_w"]);
    assert!(ctd > 0.95 * 0.3 && ctd <= 0.3, "{ctd}");
    // Battery travel, pump stroke: the dbd's x_battpos_max 1.425 in and
    // x_ballast_pumped_max 233 cc (read from the decoded file here).
    let d = DbdFile::read(&comet().join("comet-2016-174-05-000.dbd"), &[]).unwrap();
    let x = last_written(&d, "x_battpos_max").unwrap();
    assert!((x - 1.425).abs() < 1e-6);
    assert!((num(&v, &["limits", "r_p1_max_m"]) - x * 0.0254).abs() < 1e-12);
    assert!((num(&v, &["limits", "r_p1_min_m"]) + x * 0.0254).abs() < 1e-12);
    let cc = last_written(&d, "x_ballast_pumped_max").unwrap();
    assert_eq!(cc, 233.0);
    assert!((num(&v, &["limits", "ballast_max_kg"]) - cc * 1e-6 * 1025.0).abs() < 1e-12);
    // The envelope's abort depth is f_max_working_depth.
    let a = last_written(&d, "f_max_working_depth").unwrap();
    assert_eq!(num(&v, &["envelope", "abort_depth_m"]), a);
    // What was defaulted is named, in one grouped warning and the notes.
    let w = out
        .lines()
        .find(|l| l.starts_with("warning: defaulted"))
        .unwrap();
    for field in [
        "mass",
        "hydrodynamics",
        "added_mass",
        "rated_depth_m",
        "sensor powers",
    ] {
        assert!(w.contains(field), "{field} in {w}");
    }
    let desc = v["description"].as_str().unwrap();
    assert!(
        desc.contains("Defaulted") && desc.contains("hydrodynamics"),
        "{desc}"
    );
}

#[test]
fn from_slocum_vehicle_validates_the_comets_dives() {
    let dir = tempfile::tempdir().unwrap();
    let (path, _) = make_vehicle(dir.path());
    let mape = |vehicle: &str| {
        let o = run(&["validate", comet().to_str().unwrap(), "--vehicle", vehicle]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("6 dives"), "{out}");
        (
            number_after(&out, "MAPE with DAC"),
            number_after(&out, "without DAC"),
        )
    };
    let own = mape(path.to_str().unwrap());
    let builtin = mape("slocum-g2");
    eprintln!("MAPE with DAC / without: from-slocum {own:?}, slocum-g2 {builtin:?}");
    // docs/validation.md: slocum-g2 3.87 % / 27.59 %.
    assert!((builtin.0 - 3.87).abs() < 0.006, "{builtin:?}");
    // The vehicle made from the logs alone: 3.29 % / 29.03 % (measured).
    assert!((own.0 - MEASURED_OWN_MAPE).abs() < 0.006, "{own:?}");
    assert!((own.1 - 29.03).abs() < 0.006, "{own:?}");
}

/// `validate --vehicle <from-slocum>` on the comet, MAPE with DAC, %.
const MEASURED_OWN_MAPE: f64 = 3.29;

/// A tiny inline-list dbd with `sensors` (8-byte values) and one record of
/// `values` after the (skipped) first one.
fn tiny_dbd(sensors: &[&str], values: &[f64]) -> Vec<u8> {
    let n = sensors.len();
    let mut b = format!(
        "dbd_label: DBD(dinkum_binary_data)file\nencoding_ver: 5\nnum_ascii_tags: 9\n\
         full_filename: comet-2016-174-5-99\ntotal_num_sensors: {n}\nsensors_per_cycle: {n}\n\
         state_bytes_per_cycle: {}\nsensor_list_crc: 0badcafe\nsensor_list_factored: 0\n",
        n.div_ceil(4)
    )
    .into_bytes();
    for (i, name) in sensors.iter().enumerate() {
        b.extend(format!("s: T {i} {i} 8 {name} nodim\n").bytes());
    }
    b.extend(b"sa");
    b.extend(0x1234u16.to_le_bytes());
    b.extend(123.456f32.to_le_bytes());
    b.extend(123_456_789.123_45f64.to_le_bytes());
    for _ in 0..2 {
        b.push(b'd');
        let mut sb = vec![0u8; n.div_ceil(4)];
        for i in 0..n {
            sb[i / 4] |= 2 << (6 - 2 * (i % 4));
        }
        b.extend(&sb);
        for x in values {
            b.extend(x.to_le_bytes());
        }
    }
    b.push(b'X');
    b
}

#[test]
fn from_slocum_bad_input_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.json");
    let check = |arg: &Path, needle: &str| {
        let o = run(&[
            "vehicle",
            "from-slocum",
            arg.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(&arg.display().to_string()) && e.contains(needle),
            "{e}"
        );
        assert!(!out.exists());
    };
    // A Seaglider basestation .nc.
    let nc = shared_data().join("seaglider-sg561/nc/p5610009.nc");
    if nc.exists() {
        check(&nc, "NetCDF");
    }
    // An empty folder.
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    check(&empty, "no Slocum binary log");
    // A dbd without the coulomb counter.
    let f = dir.path().join("nocounter.dbd");
    std::fs::write(
        &f,
        tiny_dbd(
            &["m_present_time", "m_depth", "m_battery"],
            &[1.466e9, 10.0, 14.0],
        ),
    )
    .unwrap();
    check(&f, "m_coulomb_amphr");
}

/// The newest comet segment with a valid fix of its own (after its first
/// record), read here: (file stem, lat, lon, time, last counter Ah,
/// capacity Ah).
fn newest_fix() -> (String, f64, f64, f64, f64, f64) {
    let mut files: Vec<PathBuf> = std::fs::read_dir(comet())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "dbd"))
        .collect();
    files.sort();
    for f in files.iter().rev() {
        let d = DbdFile::read(f, &[]).unwrap();
        let c = d.columns(&[
            "m_present_time",
            "m_gps_lat",
            "m_gps_lon",
            "m_gps_status",
            "m_coulomb_amphr_total",
        ]);
        let fix = c
            .iter()
            .skip(1)
            .rev()
            .find_map(|r| match (r[0], r[1], r[2], r[3]) {
                (Some(t), Some(la), Some(lo), Some(0.0)) => {
                    Some((t, nmea_to_deg(la, true)?, nmea_to_deg(lo, false)?))
                }
                _ => None,
            });
        if let Some((t, la, lo)) = fix {
            let ah = c.iter().rev().find_map(|r| r[4]).unwrap();
            let cap = last_written(&d, "f_coulomb_battery_capacity").unwrap();
            let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
            return (stem, la, lo, t, ah, cap);
        }
    }
    panic!("no fix");
}

fn metres(lat_a: f64, lon_a: f64, lat_b: f64, lon_b: f64) -> f64 {
    let r = 6_371_000.0;
    let n = (lat_b - lat_a).to_radians() * r;
    let e = (lon_b - lon_a).to_radians() * r * (0.5 * (lat_a + lat_b)).to_radians().cos();
    n.hypot(e)
}

/// A mission off Bornholm for `vehicle`, east from the comet's fixes.
pub(super) fn mission(dir: &Path, vehicle: &str) -> PathBuf {
    let m = serde_json::json!({
        "name": "Bornholm basin",
        "vehicle": vehicle,
        "surface": {"t_add_s": 300, "t_com_s": 120},
        "bounds": {"speed_mps": [0.15, 0.5], "gamma_deg": [15, 35], "depth_m": [10, 35]},
        "current": {"uniform": {"north_mps": 0.0, "east_mps": 0.0}},
        "waypoints": [
            {"name": "launch", "lat": 54.74, "lon": 15.10},
            {"name": "east", "lat": 54.76, "lon": 15.25},
            {"name": "recovery", "lat": 54.80, "lon": 15.40}
        ],
        "objective": {"minimize": "energy"}
    });
    let p = dir.join("mission.json");
    std::fs::write(&p, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    p
}

#[test]
fn slocum_replan_starts_at_the_newest_fix_with_the_counter() {
    let dir = tempfile::tempdir().unwrap();
    let (vehicle, _) = make_vehicle(dir.path());
    let m = mission(dir.path(), vehicle.to_str().unwrap());
    let o = run(&[
        "replan",
        m.to_str().unwrap(),
        "--logs",
        comet().to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let r = &doc["replanned_from"];
    let (stem, lat, lon, t, ah, cap) = newest_fix();
    eprintln!("newest fix: {stem} {lat} {lon} {t} {ah} Ah of {cap}");
    assert_eq!(r["segment"], stem.as_str());
    assert!(
        r["file"]
            .as_str()
            .unwrap()
            .ends_with(&format!("{stem}.dbd"))
    );
    let d = metres(
        lat,
        lon,
        num(r, &["fix", "lat_deg"]),
        num(r, &["fix", "lon_deg"]),
    );
    assert!(d < 1.0, "{d} m");
    let want = glider_plan::plan::clock::format_rfc3339(t);
    assert_eq!(r["time"], want.as_str());
    let pack = &r["packs"][0];
    assert_eq!(pack["pack"], "coulomb");
    assert!((num(pack, &["used_ah"]) - ah).abs() < 1e-9);
    assert_eq!(num(pack, &["capacity_ah"]), cap);
    // 720 Ah x (1 - 0.1) less the counter.
    assert!((num(pack, &["left_ah"]) - (cap * 0.9 - ah)).abs() < 1e-9);
    // Endurance for the same logs without a mission.
    let o = run(&[
        "endurance",
        comet().to_str().unwrap(),
        "--vehicle",
        vehicle.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!((num(&e["packs"][0], &["used_ah"]) - ah).abs() < 1e-9);
    let rate = num(&e["measured"][0], &["ah_per_day"]);
    assert!(rate > 0.0, "{e}");
}

#[test]
fn slocum_logs_of_another_glider_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (vehicle, _) = make_vehicle(dir.path());
    let mut v = read_json(&vehicle);
    v["name"] = "Slocum otter, mission SUBEX.MI".into();
    let otter = dir.path().join("otter.json");
    std::fs::write(&otter, v.to_string()).unwrap();
    let sg = repo().join("vehicles/seaglider.json");
    for (veh, needle) in [(otter.as_path(), "otter"), (sg.as_path(), "SG")] {
        let m = mission(dir.path(), veh.to_str().unwrap());
        let o = run(&[
            "replan",
            m.to_str().unwrap(),
            "--logs",
            comet().to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("comet-2016-174-05-") && e.contains(needle),
            "{e}"
        );
        let o = run(&[
            "endurance",
            comet().to_str().unwrap(),
            "--vehicle",
            veh.to_str().unwrap(),
        ]);
        exit_2_saying(&o, "comet-2016-174-05-");
    }
}

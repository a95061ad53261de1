//! Dive-log readers, DAC, validation and calibration on the real logs in
//! `tests/data` (values checked by hand in the files), and malformed
//! fixtures made in temporary folders.

use std::path::{Path, PathBuf};

use glider_plan::io::logs::{ReadOptions, read_logs};
use glider_plan::logs::{DeviceRole, DiveSet, GlideAngleSource, estimate_dac};
use glider_plan::model::{GlideModel, Vehicle};

use crate::common::*;

fn data(sub: &str) -> PathBuf {
    shared_data().join(sub)
}

fn seaglider() -> Vehicle {
    glider_plan::io::load_vehicle(
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        None,
    )
    .unwrap()
}

fn read(sub: &str) -> DiveSet {
    read_logs(&[data(sub)], &ReadOptions::default()).unwrap()
}

fn vehicle_arg() -> String {
    repo().join("vehicles/seaglider.json").display().to_string()
}

/// Runs `cmd` (dac, validate, calibrate) on `logs` with the Seaglider
/// file, writing `output`, then the `extra` flags.
fn logs_run(cmd: &str, logs: &Path, output: &Path, extra: &[&str]) -> std::process::Output {
    let v = vehicle_arg();
    let mut a = vec![
        cmd,
        logs.to_str().unwrap(),
        "--vehicle",
        &v,
        "--output",
        output.to_str().unwrap(),
    ];
    a.extend_from_slice(extra);
    run(&a)
}

/// Runs `calibrate` on `logs` from the Seaglider file, writing `fitted`.
fn calibrate_run(logs: &Path, fitted: &Path, extra: &[&str]) -> std::process::Output {
    logs_run("calibrate", logs, fitted, extra)
}

#[test]
fn seaglider_pair_reads_fixes_counters_and_devices() {
    let set = read("seaglider-sg561");
    assert_eq!(
        set.dives.iter().map(|d| d.id).collect::<Vec<_>>(),
        (2..=9).collect::<Vec<_>>()
    );
    let d4 = set.dives.iter().find(|d| d.id == 4).unwrap();
    // p5610004.log: $GPS2,040516,190025,7018.023,836.540 and $GPS,040516,201813,7017.186,837.762.
    assert_eq!(d4.start_fix.time_s, 1_462_388_425.0);
    assert!((d4.start_fix.lat_deg - (70.0 + 18.023 / 60.0)).abs() < 1e-12);
    assert!((d4.start_fix.lon_deg - (8.0 + 36.540 / 60.0)).abs() < 1e-12);
    assert_eq!(d4.end_fix.time_s, 1_462_393_093.0);
    assert!((d4.end_fix.lat_deg - (70.0 + 17.186 / 60.0)).abs() < 1e-12);
    // 151 data rows; the first: elaps_t 42.657 after %start 19:00:48, depth 216 cm, pitch -79.2.
    assert_eq!(d4.samples.len(), 151);
    let s = d4.samples[0];
    assert!((s.time_s - (1_462_388_448.0 + 42.657)).abs() < 1e-6);
    assert!((s.depth_m - 2.16).abs() < 1e-12 && s.pitch_deg == -79.2 && s.heading_deg == 292.9);
    // $24V_AH 1.390 Ah at 13.7 V, dive 3 had 1.261 Ah: 0.129 Ah * 13.7 V * 3600.
    let e = d4.energy.unwrap();
    assert!((e.energy_j - 6362.28).abs() < 1e-6, "{}", e.energy_j);
    // Surfacing to surfacing: dive 3's $GPS at 18:43:09 to dive 4's at 20:18:13.
    assert_eq!(e.span_s, 5704.0);
    // Roll_motor: 88.900 s at 174.420 mA and 13.7 V.
    let dev = d4.devices.as_ref().unwrap();
    assert!((dev.energy_j(DeviceRole::Roll) - 88.9 * 0.17442 * 13.7).abs() < 1e-9);
    // Two pumping moves at depth: at apogee (2090 s) and at the start of the climb (2203 s).
    assert_eq!(
        dev.pump_moves
            .iter()
            .filter(|m| m.volume_m3 > 0.0 && m.depth_m > 10.0)
            .count(),
        2
    );
    // The apogee move: 107.68 s, 1.278 A at 13.88 V, A/D 3246 -> 2649 at -0.245296 cc/count.
    let apogee = dev
        .pump_moves
        .iter()
        .find(|m| m.depth_m > 10.0 && m.volume_m3 > 0.0)
        .unwrap();
    assert!((apogee.power_w - 1.278 * 13.88).abs() < 1e-9);
    assert!((apogee.volume_m3 - (2649.0 - 0.5 * (3262.0 + 3230.0)) * -0.245296e-6).abs() < 1e-12);
    // Dive 2 has no predecessor: no measured energy.
    assert!(set.dives[0].energy.is_none());
    // Magnetic variation is added to the heading.
    let v = read_logs(
        &[data("seaglider-sg561/p5610004.eng")],
        &ReadOptions {
            magnetic_variation_deg: Some(-3.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(v.dives.len(), 1);
    assert!((v.dives[0].samples[0].heading_deg - 289.9).abs() < 1e-9);
}

#[test]
fn sg249_and_slocum_map_onto_dives() {
    let set = read("seaglider-sg249");
    assert_eq!(set.dives.len(), 6);
    let d12 = set.dives.iter().find(|d| d.id == 12).unwrap();
    // sg249_dives.csv: GPS2 1712976879 (46.90495, -125.25483), GPSE 1712996330.
    assert_eq!(d12.start_fix.time_s, 1_712_976_879.0);
    assert!((d12.start_fix.lat_deg - 46.90494999999999).abs() < 1e-12);
    assert_eq!(d12.end_fix.time_s, 1_712_996_330.0);
    let own = d12.own_dac.unwrap();
    assert_eq!(
        (own.north_mps, own.east_mps),
        (-0.0678687503654254, 0.004362035283822545)
    );
    // log_24V_AH_cum_Ah 5.194 - 4.854 at 14.57 V.
    assert!((d12.energy.unwrap().energy_j - 0.34 * 14.57 * 3600.0).abs() < 1e-6);
    // heading_mag 346.1 + magnetic_variation 15.5 on dive 10's first row.
    let d10 = &set.dives[0];
    assert!((d10.samples[0].heading_deg - (346.1 + 15.5 - 360.0)).abs() < 1e-9);

    let set = read("slocum-comet");
    assert_eq!(
        set.dives.iter().map(|d| d.id).collect::<Vec<_>>(),
        vec![0, 1, 2, 4, 6, 8]
    );
    assert_eq!(set.skipped.len(), 4);
    assert!(
        set.skipped.iter().all(|s| s.reason.contains("no dive")),
        "{:?}",
        set.skipped
    );
    let d1 = &set.dives[1];
    // Last onboard DAC written in segment 001: m_water_vx -0.2024 (east), m_water_vy 0.0742 (north).
    let own = d1.own_dac.unwrap();
    assert!((own.east_mps + 0.20241020619869232).abs() < 1e-12);
    assert!((own.north_mps - 0.07419930398464203).abs() < 1e-12);
    // Coulomb counter 241.5791 -> 241.9127 Ah (segments_summary.csv) at ~14.11 V.
    let e = d1.energy.unwrap().energy_j;
    assert!((e - 0.3337 * 14.113 * 3600.0).abs() < 0.002 * e, "{e}");
    // Pitch and heading in degrees (the file has radians).
    assert!(
        d1.samples
            .iter()
            .all(|s| s.pitch_deg.abs() < 60.0 && (0.0..360.0).contains(&s.heading_deg))
    );
}

#[test]
fn dac_matches_the_gliders_own_estimates() {
    // SG249: the basestation's hydrodynamic-model DAC, within 0.03 m/s RMS.
    let o = run(&[
        "dac",
        data("seaglider-sg249").to_str().unwrap(),
        "--vehicle",
        &vehicle_arg(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rms = number_after(&stdout(&o), "RMS difference to the glider's own DAC");
    assert!(rms > 0.005 && rms < 0.03, "SG249 RMS {rms}");
    // Slocum: the onboard DAC, with pitch + 3 deg; its first segments carry surface drift.
    let o = run(&[
        "dac",
        data("slocum-comet").to_str().unwrap(),
        "--attack-angle",
        "3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let rms = number_after(&out, "RMS difference to the glider's own DAC");
    assert!(rms > 0.05 && rms < 0.15, "Slocum RMS {rms}");
    assert!(
        out.contains("attack3") && out.contains("skipped: no dive"),
        "{out}"
    );
    // No angle in the log and no way to get one: a clear error.
    let o = run(&["dac", data("slocum-comet").to_str().unwrap()]);
    exit_2_saying(&o, "--attack-angle");
}

#[test]
fn dac_writes_csv_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("dac.csv");
    let svg = dir.path().join("dac.svg");
    let logs = data("seaglider-sg561");
    let o = logs_run("dac", &logs, &csv, &["--plot", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("carry no DAC of the glider's own"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 9, "{text}");
    assert!(lines[0].starts_with("dive,start_time_s,end_time_s,duration_s,dr_north_m"));
    // Dive 4's row: fix times 1462388425 -> 1462393093.
    let row: Vec<&str> = lines[3].split(',').collect();
    assert_eq!(
        (row[0], row[1], row[2], row[3]),
        ("4", "1462388425.0", "1462393093.0", "4668.0")
    );
    // GPS displacement (north, east) of dive 4 from the fixes, by hand: 0.837' S, 1.222' E.
    let n: f64 = row[6].parse().unwrap();
    let e: f64 = row[7].parse().unwrap();
    assert!(
        (n + 0.837 / 60.0 * 6_371_000f64 * 1f64.to_radians()).abs() < 2.0,
        "{n}"
    );
    assert!(
        (e - 1.222 / 60.0 * 1f64.to_radians() * 6_371_000.0 * 70.2941f64.to_radians().cos()).abs()
            < 2.0,
        "{e}"
    );
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.contains("<svg") && svg.contains("DAC along the track"));
}

#[test]
fn validate_reports_mape_with_and_without_dac() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("v.csv");
    let png = dir.path().join("v.png");
    let logs = data("seaglider-sg561");
    let o = logs_run("validate", &logs, &csv, &["--plot", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    // Figures of docs/validation.md, to a tenth of their size.
    let with = number_after(&out, "MAPE with DAC");
    let without = number_after(&out, "without DAC");
    // With the calls the records miss costed, each from its own surface
    // gap (issue 20, round 6; 37.36 % / 120.87 % at the mean call, 23.53 %
    // and 105.57 % `--without calls`): the built-in's sheet pump lines
    // over-cost the shallow dives by about those calls.
    assert!((with - 49.81).abs() < 2.4, "{out}");
    assert!((without - 133.32).abs() < 10.0, "{out}");
    assert!(without > 2.0 * with);
    assert!(
        out.contains("dive 2: not validated: no measured energy"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 8);
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");

    let o = run(&[
        "validate",
        data("seaglider-sg249").to_str().unwrap(),
        "--vehicle",
        &vehicle_arg(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        (number_after(&out, "MAPE with DAC") - 30.85).abs() < 3.1,
        "{out}"
    );
    assert!(
        (number_after(&out, "without DAC") - 34.16).abs() < 3.4,
        "{out}"
    );
}

#[test]
fn measured_energy_less_roll_is_what_validate_compares() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("v.csv");
    let o = logs_run("validate", &data("seaglider-sg249"), &csv, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Dive 12: 17833.68 J from the counters less 219.25 J of roll motor.
    let out = std::fs::read_to_string(&csv).unwrap();
    let row = out.lines().find(|l| l.starts_with("12,")).unwrap();
    let measured: f64 = row.split(',').nth(3).unwrap().parse().unwrap();
    assert!(
        (measured - (17833.68 - 201.835 * 0.074556 * 14.57)).abs() < 0.1,
        "{row}"
    );
}

#[test]
fn calibrate_fits_holds_out_and_writes_a_vehicle_evaluate_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted.json");
    // Within 20 % of SG249's device records, SG561's hydrodynamics (the
    // built-in vehicle) cannot be hidden in the control and comms powers:
    // both bind, and the hold-out shows it (46.7 %).
    let o = calibrate_run(&data("seaglider-sg249"), &fitted, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        (number_after(&out, "fitted on held-out dives") - 41.12).abs() < 1.0,
        "{out}"
    );
    assert!(
        out.lines()
            .any(|l| l.contains("power.comms_power_w") && l.trim_end().ends_with("upper")),
        "{out}"
    );
    // `--bound` lifting the records' bands: the fit of before (5.77 %; 4.76 % with the calls costed
    // at the mean call, 4.18 % from each one's surface gap).
    let o = calibrate_run(
        &data("seaglider-sg249"),
        &fitted,
        &[
            "--bound",
            "power.control_power_w=0:",
            "--bound",
            "power.comms_power_w=0:",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let held = number_after(&out, "fitted on held-out dives");
    let start = number_after(&out, "start vehicle");
    assert!((held - 4.18).abs() < 1.0, "{out}");
    assert!(held < start / 3.0, "{out}");
    assert!(out.contains("device records") && out.contains("dive totals"));
    let v: Vehicle = serde_json::from_str(&std::fs::read_to_string(&fitted).unwrap()).unwrap();
    v.validate().unwrap();
    // The pump line from SG249's $GC records: 13.3 W + 0.0166 W/m.
    assert!(
        (v.power.pump_power.intercept_w - 13.31).abs() < 0.5,
        "{:?}",
        v.power.pump_power
    );
    assert!((v.power.pump_power.slope_w_per_m - 0.0166).abs() < 0.002);
    let o = run(&[
        "evaluate",
        "--vehicle",
        fitted.to_str().unwrap(),
        "--speed",
        "0.25",
        "--gamma",
        "20",
        "--depth",
        "900",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));

    // Totals only on SG561: the held-out figure of docs/validation.md.
    let o = calibrate_run(
        &data("seaglider-sg561"),
        &fitted,
        &["--no-devices", "--bound", "power.control_power_w=0.05:0.5"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    // No coefficient is fitted on or bounded by the device records (the
    // calls warning may still name them).
    assert!(
        !out.lines()
            .filter(
                |l| l.trim_start().starts_with("power.") || l.trim_start().starts_with("sensors[")
            )
            .any(|l| l.contains("device records")),
        "{out}"
    );
    let v: Vehicle = serde_json::from_str(&std::fs::read_to_string(&fitted).unwrap()).unwrap();
    assert!(
        (0.05..=0.5 + 1e-9).contains(&v.power.control_power_w),
        "{}",
        v.power.control_power_w
    );
    let held = number_after(&out, "fitted on held-out dives");
    assert!(held < number_after(&out, "start vehicle"), "{out}");
}

#[test]
fn calibrate_errors_and_infeasible_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted.json");
    let base = |extra: &[&str]| calibrate_run(&data("seaglider-sg249"), &fitted, extra);
    let o = base(&["--bound", "power.nonsense=0:1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--bound power.nonsense"),
        "{}",
        stderr(&o)
    );
    let o = base(&["--bound", "power.control_power_w=2:1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A pump flow that must fall below zero at depth: the fit cannot solve
    // (clarabel's certificate), exit 3, nothing written.
    let o = base(&[
        "--bound",
        "power.pump_flow.intercept_m3_per_s=1e-9:2e-9",
        "--bound",
        "power.pump_flow.slope_m3_per_s_per_m=-1:-1e-9",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains("fitted on dives [11, 12, 13, 14, 15]: not converged")
            || stdout(&o).contains(": infeasible"),
        "{}",
        stdout(&o)
    );
    assert!(!fitted.exists());
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const DIVES: &str = "dive,start_time_s,start_lat,start_lon,end_time_s,end_lat,end_lon,energy_j\n\
1,0,50.0,0.0,1000,50.001,0.0,5000\n";

fn samples(rows: &[&str]) -> String {
    let mut s = String::from("dive,time_s,depth_m,pitch_deg,heading_deg,glide_angle_deg\n");
    for r in rows {
        s.push_str(r);
        s.push('\n');
    }
    s
}

#[test]
fn malformed_files_name_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let check = |samples_text: &str, dives_text: &str, want: &[&str]| {
        let sub = tempfile::tempdir_in(d).unwrap();
        let s = write(sub.path(), "samples.csv", samples_text);
        write(sub.path(), "dives.csv", dives_text);
        let o = run(&["dac", sub.path().to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        for w in want {
            assert!(e.contains(w), "`{w}` not in: {e}");
        }
        let _ = s;
    };
    // Missing column.
    check(
        "dive,time_s,depth_m,pitch_deg\n1,0,0,-20\n",
        DIVES,
        &["samples.csv:1:", "heading_deg", "missing column"],
    );
    // Non-monotonic time.
    check(
        &samples(&["1,0,0,-20,0,-22", "1,10,1,-20,0,-22", "1,5,2,-20,0,-22"]),
        DIVES,
        &["samples.csv:4:", "time_s", "does not increase"],
    );
    // Unparseable number.
    check(
        &samples(&["1,0,0,-20,0,-22", "1,10,1x,-20,0,-22"]),
        DIVES,
        &["samples.csv:3:", "depth_m", "`1x` is not a number"],
    );
    // A dive without a surfacing fix.
    check(
        &samples(&["1,0,0,-20,0,-22", "1,10,1,-20,0,-22"]),
        "dive,start_time_s,start_lat,start_lon,end_time_s,end_lat,end_lon\n1,0,50,0,1000,,\n",
        &["dives.csv:2:", "end_lat", "no surfacing fix"],
    );

    // Seaglider: a .log without $GPS, an .eng with a bad number.
    let sg = tempfile::tempdir_in(d).unwrap();
    let eng = std::fs::read_to_string(data("seaglider-sg561/p5610004.eng")).unwrap();
    let log = std::fs::read_to_string(data("seaglider-sg561/p5610004.log")).unwrap();
    let no_gps: String = log
        .lines()
        .filter(|l| !l.starts_with("$GPS,"))
        .map(|l| format!("{l}\n"))
        .collect();
    write(sg.path(), "p5610004.eng", &eng);
    let lp = write(sg.path(), "p5610004.log", &no_gps);
    let o = run(&["dac", sg.path().to_str().unwrap(), "--attack-angle", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains(&format!("{}:{}:", lp.display(), no_gps.lines().count())) && e.contains("$GPS"),
        "{e}"
    );
    let bad_eng = eng.replacen("579.000", "57x.000", 1);
    write(sg.path(), "p5610004.eng", &bad_eng);
    write(sg.path(), "p5610004.log", &log);
    let o = run(&["dac", sg.path().to_str().unwrap(), "--attack-angle", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("p5610004.eng:11:") && e.contains("`depth`") && e.contains("57x.000"),
        "{e}"
    );
}

#[test]
fn canonical_csv_reproduces_a_converted_dataset() {
    // SG249 written out in the canonical format (true headings, fixes,
    // energy, own DAC) reads back to the same DAC, bit for bit.
    let set = read("seaglider-sg249");
    let dir = tempfile::tempdir().unwrap();
    let mut s = String::from("dive,time_s,depth_m,pitch_deg,heading_deg\n");
    let mut d = String::from(
        "dive,start_time_s,start_lat,start_lon,end_time_s,end_lat,end_lon,energy_j,energy_span_s,dac_north_mps,dac_east_mps\n",
    );
    for dv in &set.dives {
        for x in &dv.samples {
            s.push_str(&format!(
                "{},{:?},{:?},{:?},{:?}\n",
                dv.id, x.time_s, x.depth_m, x.pitch_deg, x.heading_deg
            ));
        }
        let (e, sp) = dv
            .energy
            .map(|e| (format!("{:?}", e.energy_j), format!("{:?}", e.span_s)))
            .unwrap_or_default();
        let o = dv.own_dac.unwrap();
        d.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{e},{sp},{:?},{:?}\n",
            dv.id,
            dv.start_fix.time_s,
            dv.start_fix.lat_deg,
            dv.start_fix.lon_deg,
            dv.end_fix.time_s,
            dv.end_fix.lat_deg,
            dv.end_fix.lon_deg,
            o.north_mps,
            o.east_mps
        ));
    }
    write(dir.path(), "samples.csv", &s);
    write(dir.path(), "dives.csv", &d);
    let back = read_logs(&[dir.path().to_path_buf()], &ReadOptions::default()).unwrap();
    assert_eq!(back.dives.len(), 6);
    let src = GlideAngleSource {
        vehicle: Some(GlideModel::new(&seaglider(), None).unwrap()),
        ..Default::default()
    };
    for (a, b) in set.dives.iter().zip(&back.dives) {
        let ea = estimate_dac(a, &src).unwrap().unwrap();
        let eb = estimate_dac(b, &src).unwrap().unwrap();
        assert_eq!(ea.dac, eb.dac);
        assert_eq!(a.energy, b.energy);
        assert_eq!(a.own_dac, b.own_dac);
    }
}

#[test]
fn validate_with_the_fitted_vehicle_gives_the_fit_s_in_sample_mape() {
    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted.json");
    let logs = data("seaglider-sg561");
    let o = calibrate_run(&logs, &fitted, &["--no-devices"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let in_sample = number_after(&out, "fitted (in sample)");
    // docs/validation.md: 8.75 % on held-out dives, 5.90 % in sample.
    assert!(
        // 16.02 % with the calls costed from their surface gaps (7.87 % at
        // the mean call, 8.75 % `--without calls`): the built-in's sheet
        // pump lines take the calls' energy on the shallow dives.
        (number_after(&out, "fitted on held-out dives") - 16.02).abs() < 0.9,
        "{out}"
    );
    let o = run(&[
        "validate",
        logs.to_str().unwrap(),
        "--vehicle",
        fitted.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let with = number_after(&stdout(&o), "MAPE with DAC");
    // Both print two decimals of the same model on the same dives.
    assert!((with - in_sample).abs() < 0.006, "{with} vs {in_sample}");
}

#[test]
fn malformed_sg249_and_slocum_files_name_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    // SG249: the dives file without its GPSE_t column.
    let sg = tempfile::tempdir_in(dir.path()).unwrap();
    let eng = std::fs::read_to_string(data("seaglider-sg249/sg249_eng.csv")).unwrap();
    let head: String = eng.lines().take(200).map(|l| format!("{l}\n")).collect();
    write(sg.path(), "sg249_eng.csv", &head);
    let dives = std::fs::read_to_string(data("seaglider-sg249/sg249_dives.csv")).unwrap();
    let col = dives
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "GPSE_t")
        .unwrap();
    let cut: String = dives
        .lines()
        .map(|l| {
            let mut c: Vec<&str> = l.split(',').collect();
            c.remove(col);
            c.join(",") + "\n"
        })
        .collect();
    let dp = write(sg.path(), "sg249_dives.csv", &cut);
    let o = run(&["dac", sg.path().to_str().unwrap(), "--attack-angle", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains(&format!("{}:1:", dp.display()))
            && e.contains("GPSE_t")
            && e.contains("missing column"),
        "{e}"
    );

    // Slocum: a segment that dives but never gets a fix after surfacing.
    let sl = tempfile::tempdir_in(dir.path()).unwrap();
    let mut t = String::from(
        "segment,time_unix_s,m_depth,m_pitch,m_heading,m_gps_lat,m_gps_lon,m_gps_status,m_water_vx,m_water_vy,m_coulomb_amphr_total,m_battery\n",
    );
    t.push_str("s0,0,0.1,-0.4,1.0,54.7,15.1,0,,,1.0,14\n");
    for i in 1..=20 {
        let z = if i <= 10 {
            4.0 * i as f64
        } else {
            4.0 * (20 - i) as f64
        };
        let p = if i <= 10 { -0.45 } else { 0.45 };
        t.push_str(&format!("s0,{},{z},{p},1.0,,,,,,1.01,14\n", 10 * i));
    }
    let sp = write(sl.path(), "flight_merged.csv", &t);
    let o = run(&["dac", sl.path().to_str().unwrap(), "--attack-angle", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains(&format!("{}:22:", sp.display())) && e.contains("no surfacing fix"),
        "{e}"
    );
    // With the fix, the same segment is a dive with a DAC.
    t.push_str("s0,210,0.0,-0.1,1.0,54.7005,15.1,0,-0.1,0.05,1.02,14\n");
    write(sl.path(), "flight_merged.csv", &t);
    let o = run(&["dac", sl.path().to_str().unwrap(), "--attack-angle", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("1 dives; RMS difference"),
        "{}",
        stdout(&o)
    );
}

//! Seaglider basestation per-dive NetCDF against the files they were made
//! from: SG561's `.eng`/`.log` pairs and SG249's CSV export.

use std::path::PathBuf;

use glider_plan::io::logs::csv::CsvTable;
use glider_plan::io::logs::{ReadOptions, read_logs};
use glider_plan::logs::{DiveSet, GlideAngleSource, estimate_dac};
use glider_plan::model::GlideModel;

use crate::common::*;

fn data(sub: &str) -> PathBuf {
    shared_data().join(sub)
}

fn read_with(sub: &str, mv: Option<f64>) -> DiveSet {
    read_logs(
        &[data(sub)],
        &ReadOptions {
            magnetic_variation_deg: mv,
            ..Default::default()
        },
    )
    .unwrap()
}

fn glide_source() -> GlideAngleSource {
    let v = glider_plan::io::load_vehicle(
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        None,
    )
    .unwrap();
    GlideAngleSource {
        vehicle: Some(GlideModel::new(&v, None).unwrap()),
        ..Default::default()
    }
}

#[test]
fn sg561_netcdf_gives_the_eng_log_dives_dac_and_energy() {
    // The .nc's magnetic_variation is 1.1 degrees; the .log has none.
    let nc = read_with("seaglider-sg561/nc", None);
    let eng = read_with("seaglider-sg561", Some(1.1));
    assert_eq!(nc.dives.len(), 8);
    assert_eq!(
        nc.dives.iter().map(|d| d.id).collect::<Vec<_>>(),
        eng.dives.iter().map(|d| d.id).collect::<Vec<_>>()
    );
    let src = glide_source();
    for (a, b) in nc.dives.iter().zip(&eng.dives) {
        assert_eq!(a.start_fix, b.start_fix, "dive {}", a.id);
        assert_eq!(a.end_fix, b.end_fix, "dive {}", a.id);
        assert_eq!(a.energy, b.energy, "dive {}", a.id);
        assert_eq!(a.comms_time_s, b.comms_time_s);
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!(x.time_s, y.time_s);
            assert_eq!(x.pitch_deg, y.pitch_deg);
            assert!((x.heading_deg - y.heading_deg).abs() < 1e-9);
            // The basestation's depth is the .eng's pressure depth corrected
            // for latitude and density: within 0.6 % (3.2 m at 600 m).
            assert!((x.depth_m - y.depth_m).abs() <= 0.006 * y.depth_m + 0.02);
        }
        let (da, db) = (a.devices.as_ref().unwrap(), b.devices.as_ref().unwrap());
        assert_eq!(da.devices, db.devices, "dive {}", a.id);
        assert_eq!(da.pump_moves, db.pump_moves, "dive {}", a.id);
        assert_eq!(da.pitch_moves.len(), db.pitch_moves.len());
        for (p, q) in da.pitch_moves.iter().zip(&db.pitch_moves) {
            assert_eq!((p.duration_s, p.power_w), (q.duration_s, q.power_w));
            assert!((p.time_s - q.time_s).abs() < 1.0);
        }
        let (ea, eb) = (
            estimate_dac(a, &src).unwrap().unwrap(),
            estimate_dac(b, &src).unwrap().unwrap(),
        );
        let d = (ea.dac.north_mps - eb.dac.north_mps).hypot(ea.dac.east_mps - eb.dac.east_mps);
        assert!(d < 2.5e-3, "dive {}: DAC differs by {d} m/s", a.id);
        // The .nc also has the basestation's own DAC; dive 2's is flagged (qc 4).
        assert!(a.own_dac.is_some());
        assert_eq!(a.own_dac_qc, Some(if a.id == 2 { 4 } else { 1 }));
    }
    // Same energies: the measured energies exactly, so validate agrees.
    let energies: Vec<f64> = nc
        .dives
        .iter()
        .filter_map(|d| d.energy)
        .map(|e| e.energy_j)
        .collect();
    assert_eq!(energies.len(), 7);
}

#[test]
fn sg249_netcdf_values_equal_the_csv_export() {
    let nc = read_with("seaglider-sg249/nc", None);
    let csv = read_with("seaglider-sg249", None);
    assert_eq!(nc.dives.len(), 6);
    let eng = CsvTable::read(&data("seaglider-sg249/sg249_eng.csv")).unwrap();
    let (cd, cz, ch) = (
        eng.col("dive").unwrap(),
        eng.col("depth").unwrap(),
        eng.col("heading_mag").unwrap(),
    );
    for (a, b) in nc.dives.iter().zip(&csv.dives) {
        assert_eq!(a.id, b.id);
        assert_eq!(a.start_fix, b.start_fix);
        assert_eq!(a.end_fix, b.end_fix);
        assert_eq!(a.energy, b.energy, "dive {}", a.id);
        assert_eq!(a.own_dac, b.own_dac);
        assert_eq!(a.own_dac_qc, b.own_dac_qc);
        assert_eq!(a.samples, b.samples, "dive {}", a.id);
        assert_eq!(a.comms_time_s, b.comms_time_s);
        // The per-record depth and magnetic heading, against the CSV cells.
        let rows: Vec<_> = eng
            .rows
            .iter()
            .filter(|r| eng.num(r, cd).unwrap() == a.id as f64)
            .collect();
        assert_eq!(rows.len(), a.samples.len());
        for (r, s) in rows.iter().zip(&a.samples) {
            assert_eq!(eng.num(r, cz).unwrap(), s.depth_m);
            let h = (eng.num(r, ch).unwrap() + 15.5).rem_euclid(360.0);
            assert!((h - s.heading_deg).abs() < 1e-9);
        }
        let (da, db) = (a.devices.as_ref().unwrap(), b.devices.as_ref().unwrap());
        // The CSV leaves out the `nil` sensor slots and zero rows alike.
        for u in &db.devices {
            let v = da.devices.iter().find(|v| v.name == u.name).unwrap();
            assert_eq!((v.on_time_s, v.role), (u.on_time_s, u.role), "{}", u.name);
            assert!((v.energy_j - u.energy_j).abs() <= 1e-9 * u.energy_j.abs().max(1.0));
        }
        // GC moves: same depths, durations and powers (the CSV reader takes
        // the volume from `gc_vbd_ad_start` at the default counts per cc,
        // the NetCDF one from the pot readings at the file's VBD_CNV).
        assert_eq!(da.pump_moves.len(), db.pump_moves.len());
        for (p, q) in da.pump_moves.iter().zip(&db.pump_moves) {
            assert_eq!(
                (p.depth_m, p.duration_s, p.power_w),
                (q.depth_m, q.duration_s, q.power_w)
            );
            assert_eq!(p.volume_m3.signum(), q.volume_m3.signum());
        }
        assert_eq!(da.pitch_moves, db.pitch_moves);
    }
}

#[test]
fn dac_validate_calibrate_take_a_folder_of_netcdf() {
    let logs = data("seaglider-sg249/nc");
    let v = repo().join("vehicles/seaglider.json");
    let o = run(&[
        "validate",
        logs.to_str().unwrap(),
        "--vehicle",
        v.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same dives and numbers as the CSV export (docs/validation.md).
    assert!(
        stdout(&o).contains("5 dives; MAPE with DAC 30.85 %, without DAC 34.16 %"),
        "{}",
        stdout(&o)
    );
    let o = run(&[
        "dac",
        logs.to_str().unwrap(),
        "--vehicle",
        v.to_str().unwrap(),
    ]);
    assert!(
        stdout(&o).contains("RMS difference to the glider's own DAC 0.0193 m/s over 6 dives"),
        "{}",
        stdout(&o)
    );
    let o = run(&[
        "dac",
        data("seaglider-sg561/nc").to_str().unwrap(),
        "--vehicle",
        v.to_str().unwrap(),
    ]);
    let out = stdout(&o);
    assert!(
        out.contains("dive 2: the glider's own DAC is flagged (qc 4): not in the RMS"),
        "{out}"
    );
    assert!(out.contains("over 7 dives"), "{out}");
    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted.json");
    let o = run(&[
        "calibrate",
        logs.to_str().unwrap(),
        "--vehicle",
        v.to_str().unwrap(),
        "--output",
        fitted.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fitted.exists());
}

#[test]
fn basestation_glide_angle_is_an_option_with_per_record_fallback() {
    let opts = ReadOptions {
        basestation_glide_angle: true,
        ..Default::default()
    };
    let set = read_logs(&[data("seaglider-sg561/nc/p5610006.nc")], &opts).unwrap();
    let d = &set.dives[0];
    let with = d
        .samples
        .iter()
        .filter(|s| s.glide_angle_deg.is_some())
        .count();
    // 8 of the 310 records have no hydrodynamic-model angle (NaN in the file).
    assert_eq!((with, d.samples.len()), (302, 310));
    let e = estimate_dac(d, &glide_source()).unwrap().unwrap();
    assert_eq!(e.angle, glider_plan::logs::GlideAngleUsed::Log);
    // SG249: the angle is on the CTD's dimension and is interpolated.
    let set = read_logs(&[data("seaglider-sg249/nc/p2490011.nc")], &opts).unwrap();
    let s = &set.dives[0].samples;
    let n = s.iter().filter(|x| x.glide_angle_deg.is_some()).count();
    assert!(n > s.len() / 2, "{n} of {}", s.len());
    assert!(
        s.iter()
            .filter_map(|x| x.glide_angle_deg)
            .all(|g| g.abs() <= 90.0)
    );
}

#[test]
fn truncated_or_foreign_netcdf_is_exit_2_with_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(data("seaglider-sg561/nc/p5610004.nc")).unwrap();
    for (name, cut) in [
        ("p5610004.nc", bytes.len() / 2),
        ("p5610005.nc", 100),
        ("p5610006.nc", 0),
    ] {
        let sub = dir.path().join(name.replace(".nc", ""));
        std::fs::create_dir(&sub).unwrap();
        let f = sub.join(name);
        std::fs::write(&f, &bytes[..cut]).unwrap();
        let o = run(&["dac", f.to_str().unwrap(), "--attack-angle", "3"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(name), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // A NetCDF file that is not a basestation dive names what is missing.
    let mut nc3 = netcdf3::DataSet::new();
    nc3.add_var_f64::<&str>("x", &[]).unwrap();
    let f = dir.path().join("p0000001.nc");
    let mut w = netcdf3::FileWriter::create_new(&f).unwrap();
    w.set_def(&nc3, netcdf3::Version::Classic, 0).unwrap();
    w.write_var_f64("x", &[1.0]).unwrap();
    w.close().unwrap();
    let o = run(&["dac", f.to_str().unwrap(), "--attack-angle", "3"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("p0000001.nc") && e.contains("log_DIVE"), "{e}");
}

/// Writes a NetCDF-3 classic copy of a basestation NetCDF-4 file: every
/// numeric scalar and 1-D variable (as doubles) and every 1-D text
/// variable, the layout older basestations write.
pub fn to_classic(src: &std::path::Path, dst: &std::path::Path) {
    use netcdf_reader::{NcFile, NcType};
    let f = NcFile::open(src).unwrap();
    let mut ds = netcdf3::DataSet::new();
    let mut numeric = Vec::new();
    let mut text = Vec::new();
    for d in f.dimensions().unwrap() {
        ds.add_fixed_dim(d.name.as_str(), d.size as usize).unwrap();
    }
    for v in f.variables().unwrap() {
        let dims: Vec<String> = v.dimensions().iter().map(|d| d.name.clone()).collect();
        if dims.len() > 1 {
            continue;
        }
        if *v.dtype() == NcType::Char {
            let s = f.read_variable_as_string(v.name()).unwrap();
            if dims.len() == 1 && !s.is_empty() {
                let dim = format!("text_{}", v.name());
                ds.add_fixed_dim(dim.as_str(), s.len()).unwrap();
                ds.add_var_u8(v.name(), &[dim.as_str()]).unwrap();
                text.push((v.name().to_string(), s));
            }
        } else if let Ok(x) = f.read_variable_as_f64(v.name()) {
            ds.add_var_f64(v.name(), &dims).unwrap();
            if let Some(u) = v.attribute("units").and_then(|a| a.value.as_string()) {
                ds.add_var_attr_string(v.name(), "units", &u).unwrap();
            }
            numeric.push((
                v.name().to_string(),
                x.iter().copied().collect::<Vec<f64>>(),
            ));
        }
    }
    let mut w = netcdf3::FileWriter::create_new(dst).unwrap();
    w.set_def(&ds, netcdf3::Version::Offset64Bit, 0).unwrap();
    for (n, x) in &numeric {
        w.write_var_f64(n, x).unwrap();
    }
    for (n, s) in &text {
        w.write_var_u8(n, s.as_bytes()).unwrap();
    }
    w.close().unwrap();
}

#[test]
fn netcdf3_classic_files_read_as_netcdf4_ones() {
    let dir = tempfile::tempdir().unwrap();
    for d in ["p5610005.nc", "p5610006.nc"] {
        to_classic(
            &data(&format!("seaglider-sg561/nc/{d}")),
            &dir.path().join(d),
        );
    }
    let head = std::fs::read(dir.path().join("p5610006.nc")).unwrap();
    assert_eq!(&head[..4], b"CDF\x02");
    let classic = read_logs(&[dir.path().to_path_buf()], &ReadOptions::default()).unwrap();
    let nc4 = read_logs(
        &[
            data("seaglider-sg561/nc/p5610005.nc"),
            data("seaglider-sg561/nc/p5610006.nc"),
        ],
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(classic.dives.len(), 2);
    for (a, b) in classic.dives.iter().zip(&nc4.dives) {
        assert_eq!(
            (
                a.id,
                &a.samples,
                a.start_fix,
                a.end_fix,
                a.energy,
                a.own_dac,
                a.own_dac_qc
            ),
            (
                b.id,
                &b.samples,
                b.start_fix,
                b.end_fix,
                b.energy,
                b.own_dac,
                b.own_dac_qc
            )
        );
        assert_eq!(a.devices, b.devices);
    }
    assert!(classic.dives[1].energy.is_some());
}

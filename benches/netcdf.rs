//! NetCDF forecasts: reading a route's box from a CMEMS-like 1/12 degree
//! file (50 levels, 10 daily steps, packed shorts; generated here into a
//! temporary directory, never committed), and planning a 20-leg mission in
//! the field it gives (legs in order, each at its moment).

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use glider_plan::app::load_mission;
use glider_plan::model::Ecm;
use glider_plan::plan::WaterUse;
use glider_plan::plan::{SearchSettings, plan_mission};
use netcdf3::{DataSet, FileWriter, Version};

/// CMEMS GLO12's 50 depth levels, m.
const DEPTHS: [f64; 50] = [
    0.494, 1.541, 2.646, 3.819, 5.078, 6.441, 7.930, 9.573, 11.405, 13.467, 15.810, 18.496, 21.599,
    25.211, 29.445, 34.434, 40.344, 47.374, 55.764, 65.807, 77.854, 92.326, 109.729, 130.666,
    155.851, 186.126, 222.475, 266.040, 318.127, 380.213, 453.938, 541.089, 643.567, 763.333,
    902.339, 1062.440, 1245.291, 1452.251, 1684.284, 1941.893, 2225.078, 2533.336, 2865.703,
    3220.820, 3597.032, 3992.484, 4405.224, 4833.291, 5274.784, 5727.917,
];

/// Writes a 10 x 10 degree CMEMS-like file at 1/12 degree: 120 x 120 cells,
/// 50 levels, 10 steps, uo/vo as shorts (scale 0.001, fill -32767), a sea
/// floor shoaling to the east. About 29 MB.
fn write_cmems(path: &Path) {
    let (nt, nz, ny, nx) = (10usize, DEPTHS.len(), 120usize, 120usize);
    let lat: Vec<f64> = (0..ny).map(|i| 35.0 + i as f64 / 12.0).collect();
    let lon: Vec<f64> = (0..nx).map(|j| -20.0 + j as f64 / 12.0).collect();
    let time: Vec<f64> = (0..nt).map(|k| 666_000.0 + 24.0 * k as f64).collect();
    let mut ds = DataSet::new();
    for (name, n) in [
        ("time", nt),
        ("depth", nz),
        ("latitude", ny),
        ("longitude", nx),
    ] {
        ds.add_fixed_dim(name, n).unwrap();
    }
    ds.add_var_f64("time", &["time"]).unwrap();
    ds.add_var_attr_string("time", "units", "hours since 1950-01-01")
        .unwrap();
    ds.add_var_attr_string("time", "calendar", "gregorian")
        .unwrap();
    ds.add_var_f64("depth", &["depth"]).unwrap();
    ds.add_var_attr_string("depth", "units", "m").unwrap();
    ds.add_var_attr_string("depth", "positive", "down").unwrap();
    ds.add_var_f64("latitude", &["latitude"]).unwrap();
    ds.add_var_attr_string("latitude", "units", "degrees_north")
        .unwrap();
    ds.add_var_f64("longitude", &["longitude"]).unwrap();
    ds.add_var_attr_string("longitude", "units", "degrees_east")
        .unwrap();
    let dims = ["time", "depth", "latitude", "longitude"];
    for (name, std) in [
        ("uo", "eastward_sea_water_velocity"),
        ("vo", "northward_sea_water_velocity"),
    ] {
        ds.add_var_i16(name, &dims).unwrap();
        ds.add_var_attr_string(name, "standard_name", std).unwrap();
        ds.add_var_attr_string(name, "units", "m s-1").unwrap();
        ds.add_var_attr_f64(name, "scale_factor", vec![0.001])
            .unwrap();
        ds.add_var_attr_f64(name, "add_offset", vec![0.0]).unwrap();
        ds.add_var_attr_i16(name, "_FillValue", vec![-32767])
            .unwrap();
    }
    let mut w = FileWriter::create_new(path).unwrap();
    w.set_def(&ds, Version::Classic, 0).unwrap();
    w.write_var_f64("time", &time).unwrap();
    w.write_var_f64("depth", &DEPTHS).unwrap();
    w.write_var_f64("latitude", &lat).unwrap();
    w.write_var_f64("longitude", &lon).unwrap();
    for comp in 0..2 {
        let mut v = Vec::with_capacity(nt * nz * ny * nx);
        for t in 0..nt {
            for &z in &DEPTHS {
                for &la in &lat {
                    for &lo in &lon {
                        let floor = 4000.0 - 300.0 * (lo + 20.0);
                        if z > floor {
                            v.push(-32767i16);
                            continue;
                        }
                        let w = 2.0 * std::f64::consts::PI * t as f64 / 5.0;
                        let d = (-z / 300.0).exp();
                        let x = if comp == 0 {
                            0.3 * w.cos() * d * (la.to_radians() * 7.0).sin() + 0.02
                        } else {
                            0.2 * w.sin() * d * (lo.to_radians() * 5.0).cos()
                        };
                        v.push((x / 0.001).round() as i16);
                    }
                }
            }
        }
        w.write_var_i16(["uo", "vo"][comp], &v).unwrap();
    }
    w.close().unwrap();
}

/// A 20-leg mission of about 300 km in the file's west, starting with it.
fn write_mission(dir: &Path) -> std::path::PathBuf {
    let mut wps = Vec::new();
    for k in 0..21 {
        let f = k as f64;
        // A zig-zag north-east: 15 km legs.
        let lat = 38.0 + 0.1 * f;
        let lon = -18.0 + 0.08 * f + if k % 2 == 0 { 0.0 } else { 0.1 };
        wps.push(serde_json::json!({"name": format!("wp{k}"), "lat": lat, "lon": lon}));
    }
    let m = serde_json::json!({
        "name": "bench 20 legs",
        "start_time": "2025-12-23T00:00:00Z",
        "current": {"netcdf": {"path": "cmems.nc"}},
        "bounds": {"depth_m": [50, 1000]},
        "waypoints": wps,
    });
    let p = dir.join("m.json");
    std::fs::write(&p, m.to_string()).unwrap();
    p
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    write_cmems(&dir.path().join("cmems.nc"));
    let mission = write_mission(dir.path());
    let mut g = c.benchmark_group("netcdf");
    g.sample_size(10);
    g.bench_function(
        "read route box (CMEMS-like 1/12 deg, 50 levels, 10 steps)",
        |b| b.iter(|| load_mission(&mission, WaterUse::Track).unwrap()),
    );
    let loaded = load_mission(&mission, WaterUse::Track).unwrap();
    let src = &loaded.current_source;
    eprintln!(
        "box read: {} cells x {} levels x {} steps, {} values",
        src["box"]["cells"], src["box"]["levels"], src["time_steps"], src["values_read"]
    );
    let ecm = Ecm::new(&loaded.vehicle).unwrap();
    g.bench_function("plan 20 legs in the time-varying field", |b| {
        b.iter(|| plan_mission(&ecm, &loaded.mission, &SearchSettings::default(), &|| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! NetCDF current fields: classic files written here with `netcdf3`, the
//! committed NetCDF-4 fixtures (tests/data/netcdf, made by its script), and
//! plans that follow them in space, depth and time.

use std::path::{Path, PathBuf};

use glider_plan::app::load_mission;
use glider_plan::current::{CurrentField, Probe, Water};
use glider_plan::io::netcdf::parse_rfc3339;
use glider_plan::model::Ecm;
use glider_plan::plan::WaterUse;
use glider_plan::plan::{Plan, PlanStatus, SearchSettings, plan_mission};
use netcdf3::{DataSet, FileWriter, Version};
use serde_json::{Value, json};

use crate::common::*;

/// A classic NetCDF current file to write: values [t][z][lat][lon], NaN
/// written as the fill value.
pub struct Nc3 {
    pub lat: Vec<f64>,
    pub lon: Vec<f64>,
    /// Depth values, `positive` attribute, units.
    pub depth: Option<(Vec<f64>, &'static str, &'static str)>,
    /// Time values and units.
    pub time: Option<(Vec<f64>, &'static str)>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub names: (&'static str, &'static str),
    pub standard_names: bool,
}

const FILL: f64 = -9999.0;

impl Nc3 {
    /// A field from a function of (time index, depth, lat, lon) -> (east, north).
    pub fn from_fn(
        lat: Vec<f64>,
        lon: Vec<f64>,
        depth: Option<Vec<f64>>,
        time: Option<(Vec<f64>, &'static str)>,
        f: impl Fn(usize, f64, f64, f64) -> (f64, f64),
    ) -> Self {
        let nt = time.as_ref().map_or(1, |t| t.0.len());
        let zs = depth.clone().unwrap_or_else(|| vec![0.0]);
        let (mut u, mut v) = (Vec::new(), Vec::new());
        for t in 0..nt {
            for &z in &zs {
                for &la in &lat {
                    for &lo in &lon {
                        let (e, n) = f(t, z, la, lo);
                        u.push(e);
                        v.push(n);
                    }
                }
            }
        }
        Self {
            lat,
            lon,
            depth: depth.map(|d| (d, "down", "m")),
            time,
            u,
            v,
            names: ("uo", "vo"),
            standard_names: true,
        }
    }

    pub fn write(&self, path: &Path) {
        let mut ds = DataSet::new();
        let mut dims: Vec<&str> = Vec::new();
        if let Some((t, units)) = &self.time {
            ds.add_fixed_dim("time", t.len()).unwrap();
            ds.add_var_f64("time", &["time"]).unwrap();
            ds.add_var_attr_string("time", "units", units).unwrap();
            ds.add_var_attr_string("time", "calendar", "gregorian")
                .unwrap();
            dims.push("time");
        }
        if let Some((d, positive, units)) = &self.depth {
            ds.add_fixed_dim("depth", d.len()).unwrap();
            ds.add_var_f64("depth", &["depth"]).unwrap();
            ds.add_var_attr_string("depth", "units", units).unwrap();
            ds.add_var_attr_string("depth", "positive", positive)
                .unwrap();
            ds.add_var_attr_string("depth", "standard_name", "depth")
                .unwrap();
            dims.push("depth");
        }
        ds.add_fixed_dim("lat", self.lat.len()).unwrap();
        ds.add_var_f64("lat", &["lat"]).unwrap();
        ds.add_var_attr_string("lat", "units", "degrees_north")
            .unwrap();
        ds.add_fixed_dim("lon", self.lon.len()).unwrap();
        ds.add_var_f64("lon", &["lon"]).unwrap();
        ds.add_var_attr_string("lon", "units", "degrees_east")
            .unwrap();
        dims.extend(["lat", "lon"]);
        for (name, std) in [
            (self.names.0, "eastward_sea_water_velocity"),
            (self.names.1, "northward_sea_water_velocity"),
        ] {
            ds.add_var_f64(name, &dims).unwrap();
            ds.add_var_attr_string(name, "units", "m s-1").unwrap();
            ds.add_var_attr_f64(name, "_FillValue", vec![FILL]).unwrap();
            if self.standard_names {
                ds.add_var_attr_string(name, "standard_name", std).unwrap();
            }
        }
        let mut w = FileWriter::create_new(path).unwrap();
        w.set_def(&ds, Version::Classic, 0).unwrap();
        if let Some((t, _)) = &self.time {
            w.write_var_f64("time", t).unwrap();
        }
        if let Some((d, _, _)) = &self.depth {
            w.write_var_f64("depth", d).unwrap();
        }
        w.write_var_f64("lat", &self.lat).unwrap();
        w.write_var_f64("lon", &self.lon).unwrap();
        let fill = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .map(|x| if x.is_finite() { *x } else { FILL })
                .collect()
        };
        w.write_var_f64(self.names.0, &fill(&self.u)).unwrap();
        w.write_var_f64(self.names.1, &fill(&self.v)).unwrap();
        w.close().unwrap();
    }
}

/// Evenly spaced values a, a + step, ..., n of them.
pub fn axis(a: f64, step: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| a + step * k as f64).collect()
}

/// Writes a mission beside the current file and returns its path.
pub fn write_mission(dir: &Path, name: &str, mission: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(mission).unwrap()).unwrap();
    p
}

/// A mission over `waypoints` [(lat, lon)] in the NetCDF current `file`.
pub fn mission_json(file: &str, waypoints: &[(f64, f64)], start: Option<&str>) -> Value {
    let mut m = json!({
        "name": "netcdf test",
        "current": {"netcdf": {"path": file}},
        "bounds": {"depth_m": [50.0, 500.0]},
        "waypoints": waypoints.iter().map(|(a, b)| json!({"lat": a, "lon": b})).collect::<Vec<_>>(),
    });
    if let Some(s) = start {
        m["start_time"] = json!(s);
    }
    m
}

/// A quicker search for tests that compare plans with plans.
fn quick() -> SearchSettings {
    SearchSettings {
        grid_speed: 10,
        grid_gamma: 10,
        grid_depth: 8,
        starts: 1,
        max_iters: 120,
        rounds: 1,
    }
}

fn plan_file(path: &Path) -> Plan {
    let m = load_mission(path, WaterUse::Track).unwrap_or_else(|e| panic!("{e}"));
    let ecm = Ecm::with_density(&m.vehicle, m.density.clone()).unwrap();
    plan_mission(&ecm, &m.mission, &quick(), &|| {}).unwrap()
}

fn leg_energies(p: &Plan) -> Vec<f64> {
    p.legs.iter().map(|l| l.energy_j().total).collect()
}

fn fixture(name: &str) -> PathBuf {
    shared_data().join("netcdf").join(name)
}

fn expected(file: &str) -> Vec<Value> {
    let text = std::fs::read_to_string(fixture("expected.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v[file]["nodes"].as_array().unwrap().clone()
}

/// Loads a mission on a committed fixture, route between two points.
fn fixture_mission(dir: &Path, file: &str, route: &[(f64, f64)], start: &str) -> PathBuf {
    let m = mission_json(fixture(file).to_str().unwrap(), route, Some(start));
    write_mission(dir, "m.json", &m)
}

#[test]
fn netcdf4_fixtures_read_as_netcdf4_python_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    for (file, route, start) in [
        (
            "cmems-like.nc",
            [(60.05, 4.1), (60.9, 5.4)],
            "2025-12-23T00:00:00Z",
        ),
        (
            "hycom-like.nc",
            [(18.1, -159.9), (21.9, -154.1)],
            "2025-12-31T00:00:00Z",
        ),
    ] {
        let m = load_mission(
            &fixture_mission(dir.path(), file, &route, start),
            WaterUse::Track,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let t0 = parse_rfc3339(start).unwrap();
        let step_s = if file.starts_with("cmems") {
            86400.0
        } else {
            10800.0
        };
        let CurrentField::Series(s) = &m.mission.ocean.field else {
            panic!("{file}: a series")
        };
        assert_eq!(s.times_s()[0], t0, "{file}: CF time units");
        for n in expected(file) {
            let (lat, lon) = (n["lat"].as_f64().unwrap(), n["lon"].as_f64().unwrap());
            let z = n["depth_m"].as_f64().unwrap();
            let t = t0 + step_s * n["time_index"].as_f64().unwrap();
            match (
                n["east_mps"].as_f64(),
                m.mission.ocean.field.probe(lat, lon),
            ) {
                (Some(e), Probe::Water(l)) => {
                    let c = l.at(z, t);
                    assert!((c.east_mps - e).abs() < 1e-12, "{file} {n}: {}", c.east_mps);
                    let nn = n["north_mps"].as_f64().unwrap();
                    assert!(
                        (c.north_mps - nn).abs() < 1e-12,
                        "{file} {n}: {}",
                        c.north_mps
                    );
                }
                // A fill value below the surface: the sea floor is above it.
                (None, Probe::Water(_)) => {
                    let floor = m
                        .mission
                        .ocean
                        .floor
                        .as_ref()
                        .unwrap()
                        .water_at(lat, lon)
                        .unwrap();
                    let Water::Depth(d) = floor else {
                        panic!("{file} {n}: water")
                    };
                    assert!(d < z, "{file} {n}: floor {d}");
                }
                (None, Probe::Land) => {}
                (e, p) => panic!("{file} {n}: {e:?} vs {p:?}"),
            }
        }
        assert_eq!(m.current_source["kind"], "netcdf");
    }
}

#[test]
fn cmems_fixture_floor_is_the_deepest_valid_level() {
    // Floor 600 - 540 (lon - 4) / 1.5: at lon 5.0 it is 240 m, so the last
    // valid CMEMS level there is 200.32 m; at lon 4.0 all levels are valid.
    let dir = tempfile::tempdir().unwrap();
    let p = fixture_mission(
        dir.path(),
        "cmems-like.nc",
        &[(60.25, 4.0), (60.25, 5.0)],
        "2025-12-23T06:00:00Z",
    );
    let m = load_mission(&p, WaterUse::Track).unwrap();
    let f = m.mission.ocean.floor.as_ref().unwrap();
    assert_eq!(f.water_at(60.25, 5.0), Some(Water::Depth(200.32f32 as f64)));
    assert_eq!(f.water_at(60.25, 4.0), Some(Water::Depth(f64::INFINITY)));
    // The leg reaches 200.32 m water: its cap is 20 m above.
    let leg = &m.mission.legs[0];
    assert!((leg.depth_cap_m - (200.32f32 as f64 - 20.0)).abs() < 1e-9);
}

#[test]
fn depth_averages_of_a_known_profile_are_exact() {
    // u = 0.3 - 0.001 z on levels 0, 100, 200, 400 (fill below 200 m at lon
    // 10.5); v = 0.05 everywhere.
    let dir = tempfile::tempdir().unwrap();
    let nc = Nc3::from_fn(
        axis(40.0, 0.5, 5),
        axis(10.0, 0.5, 5),
        Some(vec![0.0, 100.0, 200.0, 400.0]),
        None,
        |_, z, _, lo| {
            if lo == 10.5 && z > 200.0 {
                (f64::NAN, f64::NAN)
            } else {
                (0.3 - 0.001 * z, 0.05)
            }
        },
    );
    nc.write(&dir.path().join("p.nc"));
    let m = mission_json("p.nc", &[(40.5, 10.5), (41.5, 11.5)], None);
    let loaded = load_mission(&write_mission(dir.path(), "m.json", &m), WaterUse::Track).unwrap();
    let f = &loaded.mission.ocean.field;
    let dac = |z| f.dac_at(41.0, 11.0, z, 0.0).unwrap();
    // (0.3 z - 0.0005 z^2) / z.
    assert!((dac(150.0).east_mps - 0.225).abs() < 1e-15);
    assert!((dac(300.0).east_mps - 0.15).abs() < 1e-15);
    assert!((dac(300.0).north_mps - 0.05).abs() < 1e-15);
    // Below the last level the value holds: 0..400 is 40, plus -0.1 x 100 -> 0.06.
    assert!((dac(500.0).east_mps - 0.06).abs() < 1e-15);
    // The fill column: floor at 200 m there; the leg's cap 20 m above it.
    let floor = loaded.mission.ocean.floor.as_ref().unwrap();
    assert_eq!(floor.water_at(40.5, 10.5), Some(Water::Depth(200.0)));
    assert_eq!(
        floor.water_at(41.0, 11.0),
        Some(Water::Depth(f64::INFINITY))
    );
    assert_eq!(loaded.mission.legs[0].depth_cap_m, 180.0);
}

/// A field over lat 0..4 with a land column and shallow water, for land and floor tests.
fn coastal(dir: &Path) {
    let nc = Nc3::from_fn(
        axis(0.0, 0.25, 17),
        axis(0.0, 0.25, 17),
        Some(vec![0.0, 50.0, 100.0, 300.0, 600.0]),
        None,
        |_, z, la, lo| {
            // Land: an island at lat 2, lon 3..3.5; 100 m water east of lon 3.75.
            let island = (la - 2.0).abs() < 0.3 && (3.0..=3.5).contains(&lo);
            if island || (lo >= 3.75 && z > 100.0) {
                (f64::NAN, f64::NAN)
            } else {
                (0.05, 0.02)
            }
        },
    );
    nc.write(&dir.join("coast.nc"));
}

#[test]
fn land_makes_a_leg_infeasible_and_shallow_water_caps_the_depth() {
    let dir = tempfile::tempdir().unwrap();
    coastal(dir.path());
    // Leg 1 open water, leg 2 across the island, leg 3 in 100 m water.
    let m = mission_json(
        "coast.nc",
        &[(1.0, 1.0), (2.0, 2.0), (2.0, 3.9), (3.0, 3.9)],
        None,
    );
    let path = write_mission(dir.path(), "m.json", &m);
    let loaded = load_mission(&path, WaterUse::Track).unwrap();
    let legs = &loaded.mission.legs;
    assert!(legs[0].blocked.is_none());
    let why = legs[1].blocked.as_deref().unwrap();
    // Where the island's nodes outweigh the water ones: lon 2.875..3.
    let lon: f64 = why.rsplit(", ").next().unwrap().parse().unwrap();
    assert!(
        why.starts_with("crosses land near 2.000") && (2.875..3.0).contains(&lon),
        "{why}"
    );
    assert_eq!(legs[2].depth_cap_m, 80.0);
    let out = dir.path().join("plan.json");
    let o = run(&[
        "optimize",
        path.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("leg 2: crosses land near"),
        "{}",
        stderr(&o)
    );
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(plan["legs"][0]["feasible"], true);
    assert_eq!(plan["legs"][1]["feasible"], false);
    assert_eq!(plan["legs"][2]["feasible"], true);
    assert!(plan["legs"][2]["depth_m"].as_f64().unwrap() <= 80.0);
}

#[test]
fn a_0_360_file_and_its_twin_give_the_same_plan() {
    let dir = tempfile::tempdir().unwrap();
    let f = |_: usize, z: f64, la: f64, lo: f64| {
        let lo = lo.rem_euclid(360.0);
        (
            0.1 * (lo - 355.0).sin() * (-z / 300.0).exp(),
            0.05 + 0.01 * (la - 30.0),
        )
    };
    for (name, lon0) in [("east.nc", 350.0), ("west.nc", -10.0)] {
        Nc3::from_fn(
            axis(28.0, 0.5, 9),
            axis(lon0, 0.5, 21),
            Some(vec![0.0, 200.0, 800.0]),
            None,
            f,
        )
        .write(&dir.path().join(name));
    }
    let route = [(29.0, -7.0), (30.5, -4.5), (31.0, -2.0)];
    let a = plan_file(&write_mission(
        dir.path(),
        "a.json",
        &mission_json("east.nc", &route, None),
    ));
    let b = plan_file(&write_mission(
        dir.path(),
        "b.json",
        &mission_json("west.nc", &route, None),
    ));
    assert_eq!(a.status, PlanStatus::Optimal);
    for (x, y) in leg_energies(&a).iter().zip(leg_energies(&b)) {
        assert!(rel(*x, y) < 1e-9, "{x} vs {y}");
    }
    // The route given in 0..360 longitudes plans the same too.
    let route360: Vec<(f64, f64)> = route.iter().map(|&(a, b)| (a, b + 360.0)).collect();
    let c = plan_file(&write_mission(
        dir.path(),
        "c.json",
        &mission_json("west.nc", &route360, None),
    ));
    for (x, y) in leg_energies(&a).iter().zip(leg_energies(&c)) {
        assert!(rel(*x, y) < 1e-9, "{x} vs {y}");
    }
}

#[test]
fn a_route_across_the_antimeridian_plans() {
    let dir = tempfile::tempdir().unwrap();
    // Global 0..358 at 2 degrees: east current 0.1 + 0.05 cos(lon).
    let f = |_: usize, _: f64, _: f64, lo: f64| (0.1 + 0.05 * lo.to_radians().cos(), 0.0);
    Nc3::from_fn(
        axis(-10.0, 2.0, 11),
        axis(0.0, 2.0, 180),
        Some(vec![0.0, 1000.0]),
        None,
        f,
    )
    .write(&dir.path().join("g360.nc"));
    Nc3::from_fn(
        axis(-10.0, 2.0, 11),
        axis(-180.0, 2.0, 180),
        Some(vec![0.0, 1000.0]),
        None,
        f,
    )
    .write(&dir.path().join("g180.nc"));
    let route = [(0.0, 179.5), (0.0, -179.5)];
    let p = write_mission(dir.path(), "a.json", &mission_json("g360.nc", &route, None));
    let loaded = load_mission(&p, WaterUse::Track).unwrap();
    let leg = &loaded.mission.legs[0];
    assert!((leg.length_m - 111_194.9).abs() < 1.0, "{}", leg.length_m);
    // At the seam the current is 0.1 - 0.05 = 0.05 m/s east.
    let c = loaded
        .mission
        .ocean
        .field
        .dac_at(0.0, 180.0, 300.0, 0.0)
        .unwrap();
    assert!((c.east_mps - 0.05).abs() < 1e-12, "{}", c.east_mps);
    let c = loaded
        .mission
        .ocean
        .field
        .dac_at(0.0, -180.0, 300.0, 0.0)
        .unwrap();
    assert!((c.east_mps - 0.05).abs() < 1e-12, "{}", c.east_mps);
    let a = plan_file(&p);
    assert_eq!(a.status, PlanStatus::Optimal);
    let b = plan_file(&write_mission(
        dir.path(),
        "b.json",
        &mission_json("g180.nc", &route, None),
    ));
    assert!(rel(a.energy_j.unwrap(), b.energy_j.unwrap()) < 1e-9);
    // Box read: a few cells each side of the seam, not the globe.
    let cells = loaded.current_source["box"]["cells"][1].as_u64().unwrap();
    assert!(cells <= 8, "{cells}");
}

/// A uniform current at three moments 6 h apart, t0 = 2026-01-01T00Z.
fn three_steps(dir: &Path, north: [f64; 3]) {
    Nc3::from_fn(
        axis(0.0, 1.0, 3),
        axis(0.0, 1.0, 3),
        Some(vec![0.0, 1000.0]),
        Some((vec![0.0, 6.0, 12.0], "hours since 2026-01-01 00:00:00")),
        move |t, _, _, _| (0.0, north[t]),
    )
    .write(&dir.join("t.nc"));
}

#[test]
fn time_interpolation_is_linear_and_held_past_the_end() {
    let dir = tempfile::tempdir().unwrap();
    three_steps(dir.path(), [0.1, 0.3, -0.1]);
    let m = mission_json(
        "t.nc",
        &[(0.5, 0.5), (1.5, 0.5)],
        Some("2026-01-01T00:00:00Z"),
    );
    let loaded = load_mission(&write_mission(dir.path(), "m.json", &m), WaterUse::Track).unwrap();
    let t0 = parse_rfc3339("2026-01-01T00:00:00Z").unwrap();
    let n = |h: f64| {
        loaded
            .mission
            .ocean
            .field
            .dac_at(1.0, 1.0, 200.0, t0 + 3600.0 * h)
            .unwrap()
            .north_mps
    };
    assert!((n(3.0) - 0.2).abs() < 1e-15);
    assert!((n(9.0) - 0.1).abs() < 1e-15);
    assert!((n(7.5) - 0.2).abs() < 1e-15);
    assert_eq!(n(12.0), -0.1);
    assert_eq!(n(100.0), -0.1);
    // The plan runs past the last step and says so.
    let p = plan_file(&write_mission(dir.path(), "m.json", &m));
    assert!(
        p.warnings
            .iter()
            .any(|w| w.contains("past the current's last time step")),
        "{:?}",
        p.warnings
    );
    assert_eq!(p.legs[0].depart_s, t0);
    assert!((p.legs[0].arrive_s - t0 - p.time_s.unwrap()).abs() < 1e-6);
}

#[test]
fn a_current_reversing_halfway_follows_the_glider_both_ways() {
    // Out 30 km north and back. Northward 0.15 m/s until the moment the
    // outbound leg arrives, southward after: both legs have the current
    // behind them, as symmetric as a static field can never make them.
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = ((0.5, 0.5), (0.5 + 30_000.0 / 111_194.93, 0.5));
    let start = "2026-01-01T00:00:00Z";
    // First: how long the outbound leg takes in a steady following current.
    let steady = |north: f64, name: &str| {
        Nc3::from_fn(
            axis(0.0, 1.0, 3),
            axis(0.0, 1.0, 3),
            Some(vec![0.0, 1000.0]),
            None,
            move |_, _, _, _| (0.0, north),
        )
        .write(&dir.path().join(name));
    };
    steady(0.15, "north.nc");
    let out = plan_file(&write_mission(
        dir.path(),
        "o.json",
        &mission_json("north.nc", &[a, b, a], None),
    ));
    let t_out_h = out.legs[0].time_s() / 3600.0;
    assert!(out.legs[1].energy_j().total > 1.3 * out.legs[0].energy_j().total);
    // The reversing field: north until t_out, south from t_out + 10 min.
    Nc3::from_fn(
        axis(0.0, 1.0, 3),
        axis(0.0, 1.0, 3),
        Some(vec![0.0, 1000.0]),
        Some((
            vec![0.0, t_out_h, t_out_h + 1.0 / 6.0, 48.0],
            "hours since 2026-01-01 00:00:00",
        )),
        |t, _, _, _| (0.0, if t < 2 { 0.15 } else { -0.15 }),
    )
    .write(&dir.path().join("rev.nc"));
    let rev = plan_file(&write_mission(
        dir.path(),
        "r.json",
        &mission_json("rev.nc", &[a, b, a], Some(start)),
    ));
    assert_eq!(rev.status, PlanStatus::Optimal);
    let t0 = parse_rfc3339(start).unwrap();
    assert_eq!(rev.legs[0].depart_s, t0);
    assert_eq!(rev.legs[1].depart_s, rev.legs[0].arrive_s);
    // Outbound as in the steady field; homebound about as cheap (its first
    // 1 km segment is costed at the current of the moment it starts, still
    // turning: a few percent), and far cheaper than against the current.
    let (e0, e1) = (rev.legs[0].energy_j().total, rev.legs[1].energy_j().total);
    assert!(
        rel(e0, out.legs[0].energy_j().total) < 1e-3,
        "{e0} {}",
        out.legs[0].energy_j().total
    );
    assert!(rel(e1, e0) < 0.05, "{e0} {e1}");
    assert!(e1 < 0.8 * out.legs[1].energy_j().total);
    // Both legs make good more than their speed through the water.
    for l in &rev.legs {
        let f = &l.parts.as_ref().unwrap()[0].flight;
        let u = f
            .cycle
            .descent
            .horizontal_speed_mps
            .max(f.cycle.ascent.horizontal_speed_mps);
        assert!(f.phase_ground_speed_mps[0] > u * 0.99 || f.phase_ground_speed_mps[1] > u * 0.99);
    }
}

#[test]
fn a_netcdf_field_plans_as_the_same_field_in_a_json_grid() {
    let dir = tempfile::tempdir().unwrap();
    let lat = axis(18.0, 0.1, 8);
    let lon = axis(112.0, 0.1, 9);
    let depth = vec![0.0, 100.0, 300.0, 1000.0];
    let f = |_: usize, z: f64, la: f64, lo: f64| {
        (
            -0.2 * (-z / 250.0).exp() * (lo - 112.0),
            0.1 * (-z / 400.0).exp() + 0.3 * (la - 18.0),
        )
    };
    let nc = Nc3::from_fn(lat.clone(), lon.clone(), Some(depth.clone()), None, f);
    nc.write(&dir.path().join("f.nc"));
    // The same values as a JSON grid [k][i][j].
    let layer = |comp: usize| -> Value {
        json!(
            depth
                .iter()
                .map(|&z| lat
                    .iter()
                    .map(|&la| lon
                        .iter()
                        .map(|&lo| {
                            let (e, n) = f(0, z, la, lo);
                            if comp == 0 { e } else { n }
                        })
                        .collect::<Vec<_>>())
                    .collect::<Vec<_>>())
                .collect::<Vec<_>>()
        )
    };
    let grid = json!({"lat": lat, "lon": lon, "depth_m": depth, "east_mps": layer(0), "north_mps": layer(1)});
    std::fs::write(dir.path().join("g.json"), grid.to_string()).unwrap();
    let route = [(18.1, 112.1), (18.4, 112.5), (18.6, 112.7)];
    let a = plan_file(&write_mission(
        dir.path(),
        "a.json",
        &mission_json("f.nc", &route, None),
    ));
    let mut m = mission_json("f.nc", &route, None);
    m["current"] = json!({"grid": {"file": "g.json"}});
    let b = plan_file(&write_mission(dir.path(), "b.json", &m));
    assert_eq!(a.status, PlanStatus::Optimal);
    assert_eq!(leg_energies(&a), leg_energies(&b));
    assert_eq!(a.time_s.unwrap(), b.time_s.unwrap());
}

/// Runs `optimize` on a mission and checks exit 2, the message, and that
/// no output was written.
fn refused(dir: &Path, mission: &Value, needles: &[&str]) {
    refused_by(
        "optimize",
        &write_mission(dir, "bad.json", mission),
        needles,
    );
}

/// Runs `cmd` (optimize, route, currents) on `mission` and checks exit 2,
/// no panic and each needle in the message.
pub fn refused_by(cmd: &str, mission: &Path, needles: &[&str]) {
    let out = mission.with_file_name(format!("{cmd}-never.out"));
    let mut args = vec![cmd, mission.to_str().unwrap(), "-o", out.to_str().unwrap()];
    if cmd != "currents" {
        args.push("--quiet");
    }
    let o = run(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{cmd} {needles:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{cmd}: {n:?} not in {err}");
    }
    assert!(!out.exists());
}

#[test]
fn bad_netcdf_input_exits_2_naming_the_file_and_the_fault() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let route = [(40.5, 10.5), (41.0, 11.0)];
    let mk = |_: &str| {
        Nc3::from_fn(
            axis(40.0, 0.5, 5),
            axis(10.0, 0.5, 5),
            Some(vec![0.0, 500.0]),
            None,
            |_, _, _, _| (0.1, 0.0),
        )
    };
    // No velocity variable: the listing of what the file has.
    let mut nc = mk("a");
    nc.names = ("temp", "salt");
    nc.standard_names = false;
    nc.write(&d.join("novel.nc"));
    refused(
        d,
        &mission_json("novel.nc", &route, None),
        &["novel.nc", "no eastward velocity", "temp, salt"],
    );
    // Depth in fathoms.
    let mut nc = mk("b");
    nc.depth = Some((vec![0.0, 500.0], "down", "fathoms"));
    nc.write(&d.join("fathoms.nc"));
    refused(
        d,
        &mission_json("fathoms.nc", &route, None),
        &["fathoms.nc", "not in metres"],
    );
    // The route outside the box: the point and the box.
    mk("c").write(&d.join("ok.nc"));
    refused(
        d,
        &mission_json("ok.nc", &[(40.5, 10.5), (43.0, 11.0)], None),
        &[
            "ok.nc",
            "outside the file's box",
            "lat [40, 42]",
            "lon [10, 12]",
            "(42.0",
        ],
    );
    // The mission before the file's first time.
    three_steps(d, [0.1, 0.1, 0.1]);
    refused(
        d,
        &mission_json(
            "t.nc",
            &[(0.5, 0.5), (1.5, 0.5)],
            Some("2025-12-31T18:00:00Z"),
        ),
        &[
            "t.nc",
            "2025-12-31T18:00:00Z",
            "before the file's first time 2026-01-01T00:00:00Z",
        ],
    );
    // A time-varying field with no start_time.
    refused(
        d,
        &mission_json("t.nc", &[(0.5, 0.5), (1.5, 0.5)], None),
        &["t.nc", "give the mission a start_time"],
    );
    // Truncated and not NetCDF at all.
    let bytes = std::fs::read(d.join("ok.nc")).unwrap();
    std::fs::write(d.join("cut.nc"), &bytes[..bytes.len() / 3]).unwrap();
    refused(d, &mission_json("cut.nc", &route, None), &["cut.nc"]);
    let nc4 = std::fs::read(fixture("cmems-like.nc")).unwrap();
    std::fs::write(d.join("cut4.nc"), &nc4[..nc4.len() / 2]).unwrap();
    refused(
        d,
        &mission_json(
            "cut4.nc",
            &[(60.1, 4.1), (60.3, 4.3)],
            Some("2025-12-23T00:00:00Z"),
        ),
        &["cut4.nc"],
    );
    std::fs::write(d.join("text.nc"), "lat,lon\n1,2\n").unwrap();
    refused(
        d,
        &mission_json("text.nc", &route, None),
        &["text.nc", "not a readable NetCDF file"],
    );
    refused(
        d,
        &mission_json("missing.nc", &route, None),
        &["missing.nc", "no such file"],
    );
}

#[test]
fn deadline_allocation_in_a_changing_current_is_near_the_brute_force_optimum() {
    use glider_plan::plan::{LegProblem, Objective, TIME_PRICES_W, fly_leg, optimize_leg};
    // Two 25 km legs north; the current turns from 0.2 m/s north to 0.2 m/s
    // south between hours 20 and 30, so speed on leg 1 buys following current.
    let dir = tempfile::tempdir().unwrap();
    Nc3::from_fn(
        axis(0.0, 1.0, 3),
        axis(0.0, 1.0, 3),
        Some(vec![0.0, 1000.0]),
        Some((
            vec![0.0, 20.0, 30.0, 200.0],
            "hours since 2026-01-01 00:00:00",
        )),
        |t, _, _, _| (0.0, [0.2, 0.2, -0.2, -0.2][t]),
    )
    .write(&dir.path().join("turn.nc"));
    let km = 1000.0 / 111_194.93;
    let route = [(0.3, 0.5), (0.3 + 25.0 * km, 0.5), (0.3 + 50.0 * km, 0.5)];
    let m = mission_json("turn.nc", &route, Some("2026-01-01T00:00:00Z"));
    let mut loaded =
        load_mission(&write_mission(dir.path(), "m.json", &m), WaterUse::Track).unwrap();
    let ecm = Ecm::with_density(&loaded.vehicle, loaded.density.clone()).unwrap();
    let st = quick();
    let least = plan_mission(&ecm, &loaded.mission, &st, &|| {}).unwrap();
    let deadline = 0.8 * least.time_s.unwrap();
    loaded.mission.objective = Objective::EnergyWithDeadline(deadline);
    let plan = plan_mission(&ecm, &loaded.mission, &st, &|| {}).unwrap();
    assert_eq!(plan.status, PlanStatus::Optimal, "{:?}", plan.reason);
    // Brute force: leg 1 at every point of its curve, leg 2 re-optimised at
    // every price of time at the moment leg 1 really arrives; the least
    // energy within the deadline.
    let mission = &loaded.mission;
    let t0 = mission.start_s.unwrap();
    fn problem<'a>(
        ecm: &'a Ecm,
        mission: &glider_plan::plan::Mission,
        leg: &'a glider_plan::plan::Leg,
        mu: f64,
    ) -> LegProblem<'a, Ecm> {
        let mut bounds = mission.bounds;
        bounds.depth_m.1 = bounds.depth_m.1.min(leg.depth_cap_m);
        LegProblem {
            model: ecm,
            leg,
            cond: mission.cond,
            bounds,
            symmetric: mission.symmetric,
            time_weight_w: mu,
        }
    }
    let leg1 = mission.legs[0].departing_at(t0);
    let mut best = f64::INFINITY;
    for &mu1 in TIME_PRICES_W {
        let Ok(f1) = optimize_leg(&problem(&ecm, mission, &leg1, mu1), &st).best else {
            continue;
        };
        let leg2 = mission.legs[1].departing_at(t0 + f1.time_s);
        for &mu2 in TIME_PRICES_W {
            let Ok(f2) = optimize_leg(&problem(&ecm, mission, &leg2, mu2), &st).best else {
                continue;
            };
            // Re-fly to be sure of the moment (it is the same leg cost).
            let f2 = fly_leg(&ecm, &leg2, &f2.setting, &mission.cond).unwrap();
            if f1.time_s + f2.time_s <= deadline {
                best = best.min(f1.energy_j.total + f2.energy_j.total);
            }
        }
    }
    assert!(best.is_finite());
    let err = (plan.energy_j.unwrap() - best) / best;
    eprintln!(
        "deadline {:.2} h: plan {:.1} kJ in {:.2} h, brute force {:.1} kJ: error {:+.2}%",
        deadline / 3600.0,
        plan.energy_j.unwrap() / 1e3,
        plan.time_s.unwrap() / 3600.0,
        best / 1e3,
        100.0 * err
    );
    // The approximation (one price for all legs, bisected, or the best of
    // Pareto paths thinned to 8 per waypoint) costs under 3% here (2.3%
    // measured), and the plan keeps the deadline.
    assert!(err < 0.03, "{err}");
    assert!(
        plan.time_s.unwrap() <= deadline,
        "{} > {deadline}",
        plan.time_s.unwrap()
    );
    // The battery objective in the same current: 10% more than the least
    // energy buys time, and the plan keeps within the battery.
    let battery = 1.1 * least.energy_j.unwrap();
    loaded.mission.objective = Objective::TimeWithBattery(battery);
    let fast = plan_mission(&ecm, &loaded.mission, &st, &|| {}).unwrap();
    assert_eq!(fast.status, PlanStatus::Optimal, "{:?}", fast.reason);
    assert!(fast.energy_j.unwrap() <= battery);
    assert!(
        fast.time_s.unwrap() < 0.95 * least.time_s.unwrap(),
        "{} vs {}",
        fast.time_s.unwrap(),
        least.time_s.unwrap()
    );
    // Times chain leg to leg.
    assert_eq!(fast.legs[1].depart_s, fast.legs[0].arrive_s);
}

#[test]
fn currents_writes_the_csv_and_a_map_of_the_forecast() {
    let dir = tempfile::tempdir().unwrap();
    let mission = repo().join("missions").join("netcdf-forecast.json");
    let (csv, png) = (dir.path().join("dac.csv"), dir.path().join("map.png"));
    let o = run(&[
        "currents",
        mission.to_str().unwrap(),
        "--depth",
        "300",
        "--time",
        "2025-12-24T12:00:00Z",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "lat,lon,time,dac_east_mps,dac_north_mps,dac_speed_mps,water_depth_m"
    );
    // `currents` reads the water over the box a route search would.
    let m = load_mission(&mission, WaterUse::Route).unwrap();
    let t = parse_rfc3339("2025-12-24T12:00:00Z").unwrap();
    let (mut land, mut water, mut coast) = (0, 0, 0);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[2], "2025-12-24T12:00:00Z");
        let (lat, lon): (f64, f64) = (f[0].parse().unwrap(), f[1].parse().unwrap());
        if f[6] == "0.0" {
            land += 1;
            assert!(f[3].is_empty());
            continue;
        }
        water += 1;
        // The dive is capped 20 m above a known floor.
        let cap = match m.mission.ocean.floor.as_ref().unwrap().water_at(lat, lon) {
            Some(Water::Depth(w)) if w.is_finite() => {
                assert!((f[6].parse::<f64>().unwrap() - w).abs() < 0.05, "{l}");
                (w - 20.0).min(300.0)
            }
            _ => 300.0,
        };
        // Coast nodes over a known floor (more of them in the route's box)
        // have no field DAC to compare with: counted, not compared.
        let Some(c) = m.mission.ocean.field.dac_at(lat, lon, cap, t) else {
            coast += 1;
            continue;
        };
        let e: f64 = f[3].parse().unwrap();
        let n: f64 = f[4].parse().unwrap();
        assert!(
            (e - c.east_mps).abs() < 1e-5 && (n - c.north_mps).abs() < 1e-5,
            "{l}"
        );
    }
    assert!(
        land > 0 && water > 100 && coast * 10 < water,
        "{land} {water} {coast}"
    );
    // A bad map name or a moment before the forecast: exit 2, nothing written.
    let svg = dir.path().join("map.gif");
    let o = run(&[
        "currents",
        mission.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!svg.exists());
    let out = dir.path().join("early.csv");
    let o = run(&[
        "currents",
        mission.to_str().unwrap(),
        "--time",
        "2025-12-01T00:00:00Z",
        "--output",
        out.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "before the current's first time 2025-12-23T00:00:00Z");
    assert!(!out.exists());
}

#[test]
fn the_example_forecast_mission_plans_with_times() {
    let mission = repo().join("missions").join("netcdf-forecast.json");
    let dir = tempfile::tempdir().unwrap();
    let (out, geo) = (
        dir.path().join("plan.json"),
        dir.path().join("route.geojson"),
    );
    let o = run(&[
        "optimize",
        mission.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--geojson",
        geo.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("times (UTC):"));
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(p["start_time"], "2025-12-23T06:00:00Z");
    assert_eq!(p["legs"][0]["depart_time"], "2025-12-23T06:00:00Z");
    assert_eq!(p["legs"][1]["depart_time"], p["legs"][0]["arrive_time"]);
    assert_eq!(p["current_source"]["u"], "uo");
    assert_eq!(p["current_source"]["time_steps"], 4);
    // The forecast ends before the mission does: said, not hidden.
    assert!(
        p["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("last time step"))
    );
    // Leg 1 reaches 200.32 m water: dives capped 20 m above it.
    assert!(p["legs"][0]["depth_m"].as_f64().unwrap() <= 200.32f32 as f64 - 20.0 + 1e-9);
    assert!(geo.exists());
}

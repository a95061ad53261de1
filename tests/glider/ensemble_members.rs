//! Ensembles from one NetCDF file with a member dimension (issue 24):
//! every member read over the same box and window as the reader reads one
//! field, checked against netCDF4's own read-back of the fixture and
//! against each member's file read alone; bad member files and weights.

use std::path::{Path, PathBuf};

use glider_plan::app::load_mission;
use glider_plan::current::{CurrentField, Probe};
use glider_plan::io::netcdf::{FieldRequest, parse_rfc3339, read_field};
use glider_plan::plan::WaterUse;
use netcdf3::{DataSet, FileWriter, Version};
use serde_json::{Value, json};

use crate::common::*;

fn ens(name: &str) -> PathBuf {
    shared_data().join("ensemble").join(name)
}

/// 2025-12-23T00Z, the fixture's first step.
fn t0() -> f64 {
    parse_rfc3339("2025-12-23T00:00:00Z").unwrap()
}

/// Reads `file` over the fixture's whole box and all six days.
fn read_whole(file: &Path) -> glider_plan::io::netcdf::FieldRead {
    let paths = [file.to_path_buf()];
    let req = FieldRequest {
        paths: &paths,
        u: None,
        v: None,
        route: &[(35.71, 14.11), (36.27, 15.38)],
        around: &[],
        window_s: Some((t0(), t0() + 5.0 * 86_400.0)),
        max_depth_m: 1000.0,
    };
    read_field(&req).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn members_read_as_netcdf4_reads_them_and_as_their_own_files() {
    let r = read_whole(&ens("jets-members.nc"));
    let names: Vec<&str> = r.members.iter().map(|m| m.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "member 0", "member 1", "member 2", "member 3", "member 4", "member 5", "member 6",
            "member 7"
        ]
    );
    assert_eq!(r.source["names"].as_array().unwrap().len(), 8);
    // The first member is also `field`.
    assert_eq!(r.field, r.members[0].1);
    // netCDF4's read-back (members.json) at 20 nodes: the same numbers.
    let meta: Value =
        serde_json::from_str(&std::fs::read_to_string(ens("members.json")).unwrap()).unwrap();
    let nodes = meta["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 20);
    let mut jets = 0;
    for n in nodes {
        let f = |k: &str| n[k].as_f64().unwrap();
        let m = n["member"].as_u64().unwrap() as usize;
        let t = t0() + 86_400.0 * f("time_index");
        let Probe::Water(l) = r.members[m].1.probe(f("lat"), f("lon")) else {
            panic!("no water at {n}")
        };
        let c = l.at(f("depth_m"), t);
        assert!((c.east_mps - f("east_mps")).abs() < 1e-12, "{n}: {c:?}");
        assert!((c.north_mps - f("north_mps")).abs() < 1e-12, "{n}: {c:?}");
        if f("east_mps") > 0.05 {
            jets += 1;
        }
    }
    // The nodes include jet cores (not only the 0.01 m/s background).
    assert!(jets >= 6, "{jets}");
    // Each member equals its own file read alone, bit for bit.
    for (k, (_, field)) in r.members.iter().enumerate() {
        let alone = read_whole(&ens(&format!("jets-m{k}.nc")));
        assert!(alone.members.is_empty(), "jets-m{k}.nc has no member dim");
        assert!(
            &alone.field == field,
            "member {k} differs from jets-m{k}.nc"
        );
        assert_eq!(alone.floor, r.floor);
    }
    // Members differ from each other (the test can tell them apart).
    assert!(r.members[0].1 != r.members[4].1);
}

#[test]
fn a_mission_on_a_member_file_is_an_ensemble_whose_mean_is_the_field() {
    let m = load_mission(
        &repo().join("missions/ensemble-members.json"),
        WaterUse::Route,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let e = &m.ensemble.as_ref().expect("an ensemble").members;
    assert_eq!(e.len(), 8);
    for (k, mem) in e.members().iter().enumerate() {
        assert_eq!(mem.name, format!("member {k}"));
        assert_eq!(mem.weight, 0.125);
        assert!(mem.ocean.floor.is_some());
        assert_eq!(mem.ocean.altitude_m, 20.0);
    }
    assert!(m.mission.ocean.field == e.mean_ocean().field);
    // The mean at a node north of the route, day 1 at the surface, is
    // the members' mean there: (0.369 + 0.354 + x1 + x2 + 4 x 0.01) / 8
    // with members 1 and 2 read from the member file itself.
    let (lat, lon) = (36.15833282470703, 14.516667366027832);
    let t = t0() + 86_400.0;
    let at = |f: &CurrentField| f.probe(lat, lon).water().unwrap().at(0.0, t).east_mps;
    let sum: f64 = e.members().iter().map(|mm| at(&mm.ocean.field)).sum();
    assert!((at(&m.mission.ocean.field) - sum / 8.0).abs() < 1e-12);
    assert!((at(&e.members()[0].ocean.field) - 0.369).abs() < 1e-12);
    assert!((at(&e.members()[4].ocean.field) - 0.010).abs() < 1e-12);
    // Weights: 3 for the first member, 1 for the others.
    let dir = tempfile::tempdir().unwrap();
    let mut w = vec![1.0; 8];
    w[0] = 3.0;
    let p = member_mission(dir.path(), Some(json!(w)));
    let m = load_mission(&p, WaterUse::Route).unwrap();
    assert_eq!(
        m.ensemble.as_ref().unwrap().members.members()[0].weight,
        0.3
    );
    assert_eq!(
        m.ensemble.as_ref().unwrap().members.members()[1].weight,
        0.1
    );
    // A file without a member dimension is one field, as before.
    let one = load_mission(&repo().join("missions/netcdf-route.json"), WaterUse::Route).unwrap();
    assert!(one.ensemble.is_none());
}

/// The fixture's mission on jets-members.nc with `weights`, in `dir`.
fn member_mission(dir: &Path, weights: Option<Value>) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("missions/ensemble-members.json")).unwrap();
    let mut m: Value = serde_json::from_str(&text).unwrap();
    m["current"]["netcdf"]["path"] = json!(ens("jets-members.nc").to_str().unwrap());
    if let Some(w) = weights {
        m["current"]["netcdf"]["weights"] = w;
    }
    let p = dir.join("m.json");
    std::fs::write(&p, m.to_string()).unwrap();
    p
}

/// Runs `currents` on mission `p`; (exit code, stderr).
fn currents_exit(p: &Path) -> (i32, String) {
    let o = run(&["currents", p.to_str().unwrap(), "-q"]);
    (o.status.code().unwrap(), stderr(&o))
}

#[test]
fn bad_weights_exit_2_naming_the_field_the_file_and_the_member() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err) = currents_exit(&member_mission(dir.path(), Some(json!([1.0, 2.0]))));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("current.netcdf.weights"), "{err}");
    assert!(err.contains("jets-members.nc"), "{err}");
    assert!(err.contains("2 weights for the 8 members"), "{err}");
    let mut w = vec![1.0; 8];
    w[3] = 0.0;
    let (code, err) = currents_exit(&member_mission(dir.path(), Some(json!(w))));
    // The schema's range refuses it first, naming the member's weight.
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("current.netcdf.weights[3]") && err.contains("outside the physical range"),
        "{err}"
    );
    w[3] = -1.0;
    let (code, err) = currents_exit(&member_mission(dir.path(), Some(json!(w))));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("current.netcdf.weights[3]"), "{err}");
    // Weights on a file of one field.
    let text = std::fs::read_to_string(repo().join("missions/netcdf-route.json")).unwrap();
    let mut m: Value = serde_json::from_str(&text).unwrap();
    let nc = shared_data().join("netcdf/routing-eddy.nc");
    m["current"]["netcdf"] = json!({"path": nc.to_str().unwrap(), "weights": [1.0]});
    let p = dir.path().join("one.json");
    std::fs::write(&p, m.to_string()).unwrap();
    let (code, err) = currents_exit(&p);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("current.netcdf.weights") && err.contains("no member dimension"),
        "{err}"
    );
}

/// A classic file with a member dimension `dim` of `n` members (the
/// unlimited dimension when `n` is 0), no coordinate variable for it, on a
/// 3 x 3 grid: member k has k * 0.1 m/s east.
pub fn write_member_file(path: &Path, dim: &str, n: usize) {
    let mut ds = DataSet::new();
    if n == 0 {
        ds.set_unlimited_dim(dim, 0).unwrap();
    } else {
        ds.add_fixed_dim(dim, n).unwrap();
    }
    for (name, units) in [("lat", "degrees_north"), ("lon", "degrees_east")] {
        ds.add_fixed_dim(name, 3).unwrap();
        ds.add_var_f64(name, &[name]).unwrap();
        ds.add_var_attr_string(name, "units", units).unwrap();
    }
    for (name, std) in [
        ("uo", "eastward_sea_water_velocity"),
        ("vo", "northward_sea_water_velocity"),
    ] {
        ds.add_var_f64(name, &[dim, "lat", "lon"]).unwrap();
        ds.add_var_attr_string(name, "units", "m s-1").unwrap();
        ds.add_var_attr_string(name, "standard_name", std).unwrap();
    }
    let mut w = FileWriter::create_new(path).unwrap();
    w.set_def(&ds, Version::Classic, 0).unwrap();
    let ax = [0.0, 1.0, 2.0];
    w.write_var_f64("lat", &ax).unwrap();
    w.write_var_f64("lon", &ax).unwrap();
    let u: Vec<f64> = (0..n * 9).map(|k| 0.1 * (k / 9) as f64).collect();
    if n > 0 {
        w.write_var_f64("uo", &u).unwrap();
        w.write_var_f64("vo", &vec![0.0; n * 9]).unwrap();
    }
    w.close().unwrap();
}

/// A steady mission across the 3 x 3 grid of `file`.
fn grid_mission(dir: &Path, file: &str) -> PathBuf {
    let m = json!({
        "name": "members",
        "current": {"netcdf": {"path": file}},
        "bounds": {"depth_m": [50.0, 500.0]},
        "waypoints": [{"lat": 0.5, "lon": 0.5}, {"lat": 1.5, "lon": 1.5}],
    });
    let p = dir.join("m.json");
    std::fs::write(&p, m.to_string()).unwrap();
    p
}

#[test]
fn member_dimensions_by_name_without_a_coordinate_and_of_size_zero() {
    let dir = tempfile::tempdir().unwrap();
    // ECMWF's `number`, no coordinate: members named by index.
    write_member_file(&dir.path().join("n.nc"), "number", 3);
    let m = load_mission(&grid_mission(dir.path(), "n.nc"), WaterUse::Route)
        .unwrap_or_else(|e| panic!("{e}"));
    let e = &m.ensemble.as_ref().expect("members").members;
    let names: Vec<&str> = e.members().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["member 0", "member 1", "member 2"]);
    let east = |f: &CurrentField| f.dac_at(1.0, 1.0, 100.0, 0.0).unwrap().east_mps;
    assert_eq!(east(&e.members()[2].ocean.field), 0.2);
    // The mean of 0, 0.1 and 0.2.
    assert!((east(&m.mission.ocean.field) - 0.1).abs() < 1e-15);
    // One member: a field, as before.
    write_member_file(&dir.path().join("one.nc"), "member", 1);
    let m = load_mission(&grid_mission(dir.path(), "one.nc"), WaterUse::Route).unwrap();
    assert!(m.ensemble.is_none());
    // None at all: exit 2 naming the dimension and the file.
    write_member_file(&dir.path().join("zero.nc"), "realization", 0);
    let (code, err) = currents_exit(&grid_mission(dir.path(), "zero.nc"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("zero.nc") && err.contains("`realization` has size 0"),
        "{err}"
    );
    assert!(err.contains("current.netcdf.path"), "{err}");
}

/// Reads an agreement CSV into rows of (lat, lon, values by column name).
fn agreement_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            head.iter()
                .zip(l.split(','))
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn agreement_on_the_jets_agrees_on_the_route_and_not_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, png, gj) = (
        dir.path().join("agree.csv"),
        dir.path().join("agree.png"),
        dir.path().join("agree.geojson"),
    );
    let mission = repo().join("missions/ensemble-members.json");
    let m = mission.to_str().unwrap();
    let o = run(&[
        "currents",
        m,
        "--agreement",
        "-q",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = agreement_rows(&text);
    // The file's 29 x 32 nodes, all water.
    assert_eq!(rows.len(), 29 * 32);
    let num =
        |r: &std::collections::HashMap<String, String>, k: &str| -> f64 { r[k].parse().unwrap() };
    let at_lat = |lat: f64| -> Vec<&std::collections::HashMap<String, String>> {
        rows.iter()
            .filter(|r| (num(r, "lat") - lat).abs() < 1e-4)
            .collect()
    };
    // On the route (36.0 N, nodes at 35.99167 and 36.0125): every member
    // agrees, no spread to speak of.
    for lat in [35.991667, 36.0125] {
        let line = at_lat(lat);
        assert_eq!(line.len(), 32);
        for r in line {
            assert_eq!(num(r, "agree_fraction"), 1.0, "{r:?}");
            assert!(num(r, "speed_spread_mps") < 0.01, "{r:?}");
            assert_eq!(num(r, "members"), 8.0);
        }
    }
    // On the jets' cores (nodes 36.116667 N north, 35.8875 N south): half
    // the members carry a jet and half do not, so none is near the mean.
    for lat in [36.116667, 35.8875] {
        let line = at_lat(lat);
        assert_eq!(line.len(), 32);
        for r in line {
            assert_eq!(num(r, "agree_fraction"), 0.0, "{r:?}");
            assert!(num(r, "speed_spread_mps") > 0.1, "{r:?}");
            // Every member flows east: the directions agree.
            assert!(num(r, "direction_spread") < 1e-3, "{r:?}");
        }
    }
    // The mean is the mean field's DAC, as `currents` prints it.
    let o = run(&["currents", m]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let plain = agreement_rows(&stdout(&o));
    assert_eq!(plain.len(), rows.len());
    for (a, b) in rows.iter().zip(&plain) {
        assert_eq!(a["lat"], b["lat"]);
        assert!((num(a, "mean_east_mps") - num(b, "dac_east_mps")).abs() <= 1.5e-5);
        assert!((num(a, "mean_north_mps") - num(b, "dac_north_mps")).abs() <= 1.5e-5);
    }
    // GeoJSON holds the same points; the same run gives the same bytes.
    let o = run(&[
        "currents",
        m,
        "--agreement",
        "-q",
        "-o",
        gj.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&gj).unwrap()).unwrap();
    let feats = doc["features"].as_array().unwrap();
    assert_eq!(feats.len(), rows.len());
    assert_eq!(doc["properties"]["members"], 8);
    let o = run(&["currents", m, "--agreement"]);
    assert_eq!(stdout(&o), text);
    // A PNG was drawn.
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn agreement_needs_an_ensemble() {
    let m = repo().join("missions/netcdf-route.json");
    let o = run(&["currents", m.to_str().unwrap(), "--agreement"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("--agreement") && err.contains("needs an ensemble"),
        "{err}"
    );
    let e = repo().join("missions/ensemble-members.json");
    let o = run(&[
        "currents",
        e.to_str().unwrap(),
        "--agreement",
        "--agree-mps",
        "9",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--agree-mps"), "{}", stderr(&o));
}

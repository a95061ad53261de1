//! Hostile input on the newer surfaces (issue 22): NetCDF axes and units,
//! a NetCDF current past the cap, the route lattice's size, inputs never
//! overwritten, routes across the antimeridian, and logs. Every fixture is
//! written here; each test failed before its fix.

use std::path::Path;
use std::time::{Duration, Instant};

use netcdf3::{DataSet, FileWriter, Version};
use serde_json::json;

use crate::common::{exit_2_saying, repo, run, stderr};
use crate::netcdf::{Nc3, axis, mission_json, refused_by, write_mission};

/// A still, two-level field on `lat` x `lon`.
fn field(lat: Vec<f64>, lon: Vec<f64>) -> Nc3 {
    Nc3::from_fn(lat, lon, Some(vec![0.0, 500.0]), None, |_, _, _, _| {
        (0.1, 0.0)
    })
}

#[test]
fn netcdf_axes_that_repeat_or_are_unsorted_or_unphysical_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let route = [(40.5, 10.5), (41.0, 11.0)];
    let cases: Vec<(&str, Nc3, Vec<&str>)> = vec![
        (
            "replat.nc",
            field(vec![40.0, 40.5, 40.5, 41.0, 41.5], axis(10.0, 0.5, 5)),
            vec!["`lat` repeats index 2"],
        ),
        (
            "unsorted.nc",
            field(vec![40.0, 41.0, 40.5, 41.5, 42.0], axis(10.0, 0.5, 5)),
            vec!["`lat` is not monotonic at index 2"],
        ),
        (
            "replon.nc",
            field(axis(40.0, 0.5, 5), vec![10.0, 10.5, 11.0, 11.0, 12.0]),
            vec!["`lon` repeats"],
        ),
        (
            "lat95.nc",
            field(vec![40.0, 40.5, 41.0, 41.5, 95.5], axis(10.0, 0.5, 5)),
            vec!["`lat` holds 95.5", "outside [-90, 90]"],
        ),
        (
            "deep.nc",
            {
                let mut f = field(axis(40.0, 0.5, 5), axis(10.0, 0.5, 5));
                f.depth = Some((vec![0.0, 1e300], "down", "m"));
                f
            },
            vec!["`depth` holds 1e300"],
        ),
        (
            "negdown.nc",
            {
                let mut f = field(axis(40.0, 0.5, 5), axis(10.0, 0.5, 5));
                f.depth = Some((vec![0.0, -500.0], "down", "m"));
                f
            },
            vec!["`depth` holds -500", "positive"],
        ),
        (
            "repdepth.nc",
            {
                let mut f = field(axis(40.0, 0.5, 5), axis(10.0, 0.5, 5));
                f.depth = Some((vec![500.0, 500.0], "down", "m"));
                f
            },
            vec!["`depth` repeats"],
        ),
    ];
    for (name, nc, needles) in cases {
        nc.write(&d.join(name));
        let m = write_mission(
            d,
            &format!("{name}.json"),
            &mission_json(name, &route, None),
        );
        let mut want = vec![name];
        want.extend(needles.iter().copied());
        for cmd in ["optimize", "route", "currents"] {
            refused_by(cmd, &m, &want);
        }
    }
}

#[test]
fn a_decreasing_latitude_axis_plans_as_its_increasing_twin() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let route = [(40.5, 10.5), (41.5, 11.5)];
    let f = |_: usize, _: f64, la: f64, lo: f64| (0.1 * (la - 40.0), 0.05 * (lo - 10.0));
    let up = Nc3::from_fn(axis(40.0, 0.5, 5), axis(10.0, 0.5, 5), None, None, f);
    up.write(&d.join("up.nc"));
    let down = Nc3::from_fn(axis(42.0, -0.5, 5), axis(10.0, 0.5, 5), None, None, f);
    down.write(&d.join("down.nc"));
    let mut plans = Vec::new();
    for name in ["up.nc", "down.nc"] {
        let m = write_mission(
            d,
            &format!("{name}.json"),
            &mission_json(name, &route, None),
        );
        let out = d.join(format!("{name}.plan.json"));
        for cmd in ["optimize", "route"] {
            let o = run(&[
                cmd,
                m.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--quiet",
            ]);
            assert_eq!(o.status.code(), Some(0), "{cmd} {name}: {}", stderr(&o));
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            plans.push(v["total"].clone());
        }
    }
    assert_eq!(plans[0], plans[2]);
    assert_eq!(plans[1], plans[3]);
}

/// A GEBCO-style bathymetry file: `var` on lat x lon with `units`.
fn write_bathymetry(path: &Path, lat: &[f64], lon: &[f64], units: Option<&str>, value: f64) {
    let mut ds = DataSet::new();
    ds.add_fixed_dim("lat", lat.len()).unwrap();
    ds.add_var_f64("lat", &["lat"]).unwrap();
    ds.add_var_attr_string("lat", "units", "degrees_north")
        .unwrap();
    ds.add_fixed_dim("lon", lon.len()).unwrap();
    ds.add_var_f64("lon", &["lon"]).unwrap();
    ds.add_var_attr_string("lon", "units", "degrees_east")
        .unwrap();
    ds.add_var_f64("elevation", &["lat", "lon"]).unwrap();
    if let Some(u) = units {
        ds.add_var_attr_string("elevation", "units", u).unwrap();
    }
    let mut w = FileWriter::create_new(path).unwrap();
    w.set_def(&ds, Version::Classic, 0).unwrap();
    w.write_var_f64("lat", lat).unwrap();
    w.write_var_f64("lon", lon).unwrap();
    w.write_var_f64("elevation", &vec![value; lat.len() * lon.len()])
        .unwrap();
    w.close().unwrap();
}

/// The deepest target depth of the plan `optimize` makes with the
/// bathymetry `bathy` (exit code and plan, or the message).
fn plan_with_bathymetry(d: &Path, bathy: &str) -> Result<f64, String> {
    let route = [(40.5, 10.5), (41.0, 11.0)];
    let mut m = mission_json("cur.nc", &route, None);
    m["bathymetry"] = json!({"netcdf": {"path": bathy}});
    m["bounds"]["depth_m"] = json!([20.0, 1000.0]);
    let p = write_mission(d, &format!("{bathy}.json"), &m);
    let out = d.join(format!("{bathy}.plan.json"));
    let o = run(&[
        "optimize",
        p.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    if o.status.code() == Some(2) {
        assert!(!out.exists());
        return Err(err);
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let depth = v["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["depth_cap_m"].as_f64().unwrap())
        .fold(0.0, f64::max);
    Ok(depth)
}

#[test]
fn bathymetry_units_are_converted_and_absurd_floors_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    Nc3::from_fn(
        axis(40.0, 0.5, 5),
        axis(10.0, 0.5, 5),
        Some(vec![0.0, 200.0, 1000.0]),
        None,
        |_, _, _, _| (0.0, 0.0),
    )
    .write(&d.join("cur.nc"));
    let (lat, lon) = (axis(40.0, 0.5, 5), axis(10.0, 0.5, 5));
    // 300 m of water in each unit: the dive keeps 20 m above it.
    for (name, units, value) in [
        ("m.nc", Some("m"), -300.0),
        ("none.nc", None, -300.0),
        ("cm.nc", Some("cm"), -30000.0),
        ("km.nc", Some("km"), -0.3),
        ("ft.nc", Some("ft"), -300.0 / 0.3048),
        ("fathoms.nc", Some("fathoms"), -300.0 / 1.8288),
    ] {
        write_bathymetry(&d.join(name), &lat, &lon, units, value);
        let depth = plan_with_bathymetry(d, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            (depth - 280.0).abs() < 1e-6,
            "{name}: deepest dive {depth} m, not 280"
        );
    }
    for (name, units, value, needle) in [
        (
            "deg.nc",
            Some("degrees"),
            -300.0,
            "`elevation` is in \"degrees\", not a length",
        ),
        ("huge.nc", Some("m"), -1e20, "`elevation` holds -1e20"),
        ("cm20km.nc", Some("km"), -20.0, "(-20000 m)"),
    ] {
        write_bathymetry(&d.join(name), &lat, &lon, units, value);
        let e = plan_with_bathymetry(d, name).expect_err(name);
        assert!(e.contains(name) && e.contains(needle), "{name}: {e}");
    }
    write_bathymetry(
        &d.join("replat.nc"),
        &[40.0, 40.5, 40.5, 41.0, 41.5],
        &lon,
        Some("m"),
        -300.0,
    );
    let e = plan_with_bathymetry(d, "replat.nc").expect_err("repeated latitude");
    assert!(
        e.contains("replat.nc") && e.contains("`lat` repeats"),
        "{e}"
    );
}

#[test]
fn a_netcdf_current_past_the_cap_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    Nc3::from_fn(
        axis(40.0, 0.5, 5),
        axis(10.0, 0.5, 5),
        Some(vec![0.0, 500.0]),
        None,
        |_, _, _, _| (19.9, 0.0),
    )
    .write(&d.join("fast.nc"));
    let m = write_mission(
        d,
        "fast.json",
        &mission_json("fast.nc", &[(40.5, 10.5), (40.8, 10.8)], None),
    );
    let t = Instant::now();
    refused_by("route", &m, &["fast.nc", "`uo` holds 19.9 m/s", "5 m/s"]);
    assert!(t.elapsed() < Duration::from_secs(20));
}

#[test]
fn a_lattice_past_its_size_cap_is_refused_quickly_naming_the_flag() {
    let m = repo().join("missions").join("netcdf-route.json");
    let t = Instant::now();
    let o = run(&[
        "route",
        m.to_str().unwrap(),
        "--resolution-km",
        "0.1",
        "--quiet",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--resolution-km 0.1"), "{err}");
    assert!(err.contains("cap"), "{err}");
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
}

/// The bytes of a file, to show a run left it alone.
fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap()
}

#[test]
fn netcdf_currents_bathymetry_and_logs_are_never_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let route = [(40.5, 10.5), (41.0, 11.0)];
    field(axis(40.0, 0.5, 5), axis(10.0, 0.5, 5)).write(&d.join("cur.nc"));
    write_bathymetry(
        &d.join("gebco.nc"),
        &axis(40.0, 0.5, 5),
        &axis(10.0, 0.5, 5),
        Some("m"),
        -300.0,
    );
    let mut m = mission_json("cur.nc", &route, None);
    m["bathymetry"] = json!({"netcdf": {"path": "gebco.nc"}});
    let mission = write_mission(d, "m.json", &m);
    let (cur, gebco) = (bytes(&d.join("cur.nc")), bytes(&d.join("gebco.nc")));
    let ms = mission.to_str().unwrap();
    // Another spelling of the same file: compared by identity, not name.
    let cur_twin = d.join(".").join("cur.nc");
    let cur_s = cur_twin.to_str().unwrap();
    let geb = d.join("gebco.nc");
    let geb_s = geb.to_str().unwrap();
    for args in [
        vec!["optimize", ms, "-o", cur_s, "--quiet"],
        vec!["optimize", ms, "--kml", geb_s, "--quiet"],
        vec!["optimize", ms, "--geojson", cur_s, "--quiet"],
        vec!["optimize", ms, "--report", geb_s, "--quiet"],
        vec!["route", ms, "-o", geb_s, "--quiet"],
        vec!["route", ms, "--geojson", cur_s, "--quiet"],
        vec!["currents", ms, "-o", cur_s],
        vec![
            "simulate",
            "--mission",
            ms,
            "--speed",
            "0.4",
            "--gamma",
            "25",
            "--depth",
            "200",
            "-o",
            geb_s,
        ],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("refusing to overwrite"), "{args:?}: {err}");
        assert_eq!(bytes(&d.join("cur.nc")), cur, "{args:?}");
        assert_eq!(bytes(&d.join("gebco.nc")), gebco, "{args:?}");
    }
    // A basestation log given as the vehicle file's output.
    let nc = d.join("p5610006.nc");
    std::fs::copy(
        crate::common::shared_data().join("seaglider-sg561/nc/p5610006.nc"),
        &nc,
    )
    .unwrap();
    let log = bytes(&nc);
    let consts = crate::common::shared_data().join("seaglider-sg561/sg_calib_constants.m");
    let o = run(&[
        "vehicle",
        "from-seaglider",
        consts.to_str().unwrap(),
        "--log",
        nc.to_str().unwrap(),
        "-o",
        nc.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "refusing to overwrite");
    assert_eq!(bytes(&nc), log);
}

#[test]
fn export_leaves_its_plan_and_vehicle_in_the_output_folder_alone() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let m = repo().join("missions/norwegian-sea-seaglider.json");
    // The plan is named as the file the export writes first.
    let plan = d.join("targets");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "-o",
        plan.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = bytes(&plan);
    let o = run(&[
        "export",
        plan.to_str().unwrap(),
        "--format",
        "seaglider",
        "--output",
        d.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "refusing to overwrite");
    assert_eq!(bytes(&plan), before);
    // Nothing written: the set is committed together or not at all.
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 1);
    // The --vehicle file named as a command file the export writes.
    let elsewhere = dir.path().join("plans");
    std::fs::create_dir(&elsewhere).unwrap();
    let plan2 = elsewhere.join("plan.json");
    std::fs::rename(&plan, &plan2).unwrap();
    let vehicle = d.join("cmdfile.leg01");
    std::fs::copy(repo().join("vehicles/seaglider.json"), &vehicle).unwrap();
    let vbefore = bytes(&vehicle);
    let o = run(&[
        "export",
        plan2.to_str().unwrap(),
        "--format",
        "seaglider",
        "--output",
        d.to_str().unwrap(),
        "--vehicle",
        vehicle.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "refusing to overwrite");
    assert_eq!(bytes(&vehicle), vbefore);
    assert!(!d.join("targets").exists());
}

#[test]
fn a_fifo_or_device_output_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()));
    let m = repo().join("missions/scs-transect.json");
    for out in [
        fifo.to_str().unwrap(),
        "/dev/zero",
        dir.path().to_str().unwrap(),
    ] {
        let t = Instant::now();
        let mut child = std::process::Command::new(crate::common::bin())
            .args(["optimize", m.to_str().unwrap(), "-o", out, "--quiet"])
            .stdin(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // A blocking open on the pipe would hang: give it 30 s at most.
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t.elapsed() > Duration::from_secs(30) {
                child.kill().unwrap();
                panic!("{out}: still running after 30 s");
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(2), "{out}: {err}");
        assert!(err.contains(out), "{out}: {err}");
        assert!(
            err.contains("not a regular file") || err.contains("is a folder"),
            "{out}: {err}"
        );
    }
    // `-o /dev/stdout` (here a pipe): outputs are files, replaced whole at
    // the end; a stream is refused (docs/commands.md).
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "-o",
        "/dev/stdout",
        "--quiet",
    ]);
    exit_2_saying(&o, "/dev/stdout");
    assert!(crate::common::stdout(&o).is_empty());
}

#[test]
fn outputs_get_the_users_umask() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let m = repo().join("missions/scs-transect.json");
    for (umask, want) in [("022", 0o644), ("077", 0o600), ("002", 0o664)] {
        let out = dir.path().join(format!("plan-{umask}.json"));
        let script = format!("umask {umask}; exec \"$0\" optimize \"$1\" -o \"$2\" --quiet");
        let o = std::process::Command::new("sh")
            .args(["-c", &script])
            .arg(crate::common::bin())
            .arg(&m)
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, want, "umask {umask}: {mode:o}");
    }
}

/// Routes `mission` with `route` and returns (exit code, total distance m,
/// stderr).
fn route_distance(mission: &Path) -> (Option<i32>, f64, String) {
    let out = mission.with_extension("route.json");
    let t = Instant::now();
    let o = run(&[
        "route",
        mission.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(t.elapsed() < Duration::from_secs(60), "{:?}", t.elapsed());
    let err = stderr(&o);
    if o.status.code() != Some(0) {
        return (o.status.code(), f64::NAN, err);
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    (Some(0), v["total"]["distance_m"].as_f64().unwrap(), err)
}

#[test]
fn routes_cross_the_antimeridian_the_short_way() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let f = |_: usize, _: f64, _: f64, lo: f64| (0.1 + 0.05 * lo.to_radians().cos(), 0.0);
    for (name, lon0) in [("g360.nc", 0.0), ("g180.nc", -180.0)] {
        Nc3::from_fn(
            axis(-10.0, 2.0, 11),
            axis(lon0, 2.0, 180),
            Some(vec![0.0, 1000.0]),
            None,
            f,
        )
        .write(&d.join(name));
    }
    // 0.4 degrees of longitude at 5 N: 44.3 km (the field reaches 10 N,
    // so the great circle's bulge poleward stays inside).
    let great_circle = 0.4_f64.to_radians() * 6_371_000.0 * 5.0_f64.to_radians().cos();
    for (name, route) in [
        ("g360.nc", [(5.0, 179.8), (5.0, -179.8)]),
        ("g360.nc", [(5.0, 179.8), (5.0, 180.2)]),
        ("g180.nc", [(5.0, 179.8), (5.0, -179.8)]),
        ("g180.nc", [(5.0, -179.8), (5.0, 179.8)]),
        ("g360.nc", [(5.0, 359.8), (5.0, 0.2)]),
        ("g180.nc", [(5.0, -0.2), (5.0, 0.2)]),
    ] {
        let m = write_mission(
            d,
            &format!("{name}.{}.json", route[0].1),
            &mission_json(name, &route, None),
        );
        let (code, dist, err) = route_distance(&m);
        assert_eq!(code, Some(0), "{name} {route:?}: {err}");
        assert!(
            (dist / great_circle - 1.0).abs() < 0.05,
            "{name} {route:?}: {dist} m against {great_circle} m"
        );
    }
    // A JSON lat/lon grid across the seam.
    let lon: Vec<f64> = axis(179.0, 0.25, 9);
    let lat: Vec<f64> = axis(4.0, 0.25, 9);
    let row = vec![0.05; lon.len()];
    let grid = json!({
        "lat": lat,
        "lon": lon,
        "north_mps": vec![row.clone(); lat.len()],
        "east_mps": vec![row; lat.len()],
    });
    std::fs::write(d.join("grid.json"), grid.to_string()).unwrap();
    let m = write_mission(
        d,
        "grid-mission.json",
        &json!({
            "name": "seam grid",
            "current": {"grid": {"file": "grid.json"}},
            "bounds": {"depth_m": [50.0, 500.0]},
            "waypoints": [{"lat": 5.0, "lon": 179.8}, {"lat": 5.0, "lon": -179.8}],
        }),
    );
    let (code, dist, err) = route_distance(&m);
    assert_eq!(code, Some(0), "grid: {err}");
    assert!((dist / great_circle - 1.0).abs() < 0.05, "grid: {dist}");
}

#[test]
fn small_ones_left_from_the_last_campaign() {
    // evaluate refuses a modem time longer than the surface time.
    let o = run(&[
        "evaluate", "--speed", "0.4", "--gamma", "25", "--depth", "200", "--t-add", "100",
        "--t-com", "300",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--t-com 300") && stderr(&o).contains("--t-add"));
    // A bound wholly outside a coefficient's range is bad input.
    let dir = tempfile::tempdir().unwrap();
    let fitted = dir.path().join("fitted.json");
    let v = repo().join("vehicles/seaglider.json");
    let logs = crate::common::shared_data().join("seaglider-sg249");
    let o = run(&[
        "calibrate",
        logs.to_str().unwrap(),
        "--vehicle",
        v.to_str().unwrap(),
        "--output",
        fitted.to_str().unwrap(),
        "--bound",
        "power.control_power_w=-5:-1",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("power.control_power_w") && err.contains("[-5, -1]"),
        "{err}"
    );
    assert!(!fitted.exists());
    // A mission whose vehicle is a folder: the mission file and the field.
    std::fs::create_dir(dir.path().join("v")).unwrap();
    let m = write_mission(
        dir.path(),
        "folder.json",
        &json!({
            "name": "folder vehicle",
            "vehicle": "v",
            "waypoints": [{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}],
        }),
    );
    let o = run(&["optimize", m.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("folder.json") && err.contains("vehicle") && err.contains("is a folder"),
        "{err}"
    );
    // A sweep range that overflows says so.
    let o = run(&[
        "sweep",
        "--speed",
        "-1e308:1e308:1e307",
        "--gamma",
        "25",
        "--depth",
        "200",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--speed") && err.contains("overflows"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn a_slocum_segment_under_two_names_counts_once() {
    let dir = tempfile::tempdir().unwrap();
    let raw = crate::common::shared_data().join("slocum-comet/raw");
    for f in [
        "comet-2016-174-05-000.dbd",
        "comet-2016-174-05-000.ebd",
        "comet-2016-174-05-001.dbd",
        "comet-2016-174-05-001.ebd",
        "11d38bfd.cac",
        "9e3250d8.cac",
    ] {
        std::fs::copy(raw.join(f), dir.path().join(f)).unwrap();
    }
    let dac = |d: &Path| run(&["dac", d.to_str().unwrap(), "--attack-angle", "3"]);
    let o = dac(dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::copy(
        raw.join("comet-2016-174-05-000.dbd"),
        dir.path().join("renamed-copy.dbd"),
    )
    .unwrap();
    let o = dac(dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("renamed-copy.dbd")
            && err.contains("comet-2016-174-05-000.dbd")
            && err.contains("read twice"),
        "{err}"
    );
}

#[test]
fn a_basestation_file_cut_short_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    // A NetCDF-3 copy (older basestations; NetCDF-4 files check their
    // own structure), whole first: it reads.
    let whole = dir.path().join("whole").join("p5610006.nc");
    std::fs::create_dir(whole.parent().unwrap()).unwrap();
    crate::basestation::to_classic(
        &crate::common::shared_data().join("seaglider-sg561/nc/p5610006.nc"),
        &whole,
    );
    let o = run(&["dac", whole.to_str().unwrap(), "--attack-angle", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bytes = bytes(&whole);
    let cut = dir.path().join("p5610006.nc");
    std::fs::write(&cut, &bytes[..bytes.len() * 43 / 100]).unwrap();
    let consts = crate::common::shared_data().join("seaglider-sg561/sg_calib_constants.m");
    let out = dir.path().join("v.json");
    for args in [
        vec!["dac", cut.to_str().unwrap(), "--attack-angle", "3"],
        vec![
            "vehicle",
            "from-seaglider",
            consts.to_str().unwrap(),
            "--log",
            cut.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
    ] {
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("p5610006.nc") && err.contains("cut short"),
            "{err}"
        );
        assert!(err.contains("43 %"), "{err}");
    }
    assert!(!out.exists());
}

#[test]
fn empty_binary_or_commented_calibration_constants_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.json");
    let binary: Vec<u8> = (0..=255u8).cycle().take(4096).collect();
    for (name, text) in [
        ("empty.m", b"".to_vec()),
        ("binary.m", binary),
        (
            "commented.m",
            b"% id_str = '561';\n% mass = 52.2;\n%  volmax=53109;% FM_ignore\n".to_vec(),
        ),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        let o = run(&[
            "vehicle",
            "from-seaglider",
            p.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name), "{name}: {err}");
        assert!(!out.exists(), "{name}");
    }
}

/// Every longitude a plan.json gives (keys `lon`, `lon_deg`), degrees.
fn json_lons(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                match (k.as_str(), x.as_f64()) {
                    ("lon" | "lon_deg", Some(l)) => out.push(l),
                    _ => json_lons(x, out),
                }
            }
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| json_lons(x, out)),
        _ => {}
    }
}

/// The longitudes of GeoJSON positions ([lon, lat] arrays of numbers).
fn geojson_lons(v: &serde_json::Value, out: &mut Vec<f64>) {
    if let Some(a) = v.as_array() {
        if a.len() >= 2 && a.iter().all(|x| x.is_f64() || x.is_i64()) {
            out.push(a[0].as_f64().unwrap());
        } else {
            a.iter().for_each(|x| geojson_lons(x, out));
        }
    } else if let Some(m) = v.as_object() {
        m.values().for_each(|x| geojson_lons(x, out));
    }
}

#[test]
fn routed_longitudes_across_the_seam_are_wrapped_in_every_output() {
    // Before: longitudes past 180 (a waypoint's 180.2 or 359.8, the
    // lattice's unwrapped ones) reached plan.json's legs and routed
    // waypoints as given.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let f = |_: usize, _: f64, _: f64, lo: f64| (0.1 + 0.05 * lo.to_radians().cos(), 0.0);
    Nc3::from_fn(
        axis(-10.0, 2.0, 11),
        axis(0.0, 2.0, 180),
        Some(vec![0.0, 1000.0]),
        None,
        f,
    )
    .write(&d.join("g360.nc"));
    for route in [
        [(5.0, 179.8), (5.0, -179.8)],
        [(5.0, 179.8), (5.0, 180.2)],
        [(5.0, 359.8), (5.0, 0.2)],
    ] {
        let m = write_mission(
            d,
            &format!("seam{}.json", route[0].1),
            &mission_json("g360.nc", &route, None),
        );
        let (plan, geo) = (d.join("p.json"), d.join("p.geojson"));
        let o = run(&[
            "route",
            m.to_str().unwrap(),
            "-o",
            plan.to_str().unwrap(),
            "--geojson",
            geo.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(0), "{route:?}: {}", stderr(&o));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
        let mut lons = Vec::new();
        json_lons(&doc, &mut lons);
        // The route's own waypoints and every leg's ends are among them.
        let routed = doc["route"]["waypoints"].as_array().unwrap().len();
        assert!(lons.len() >= routed + 2 * doc["legs"].as_array().unwrap().len());
        let mut geo_lons = Vec::new();
        geojson_lons(
            &serde_json::from_str(&std::fs::read_to_string(&geo).unwrap()).unwrap(),
            &mut geo_lons,
        );
        // RFC 7946: positions in [-180, 180]; a line across the seam is
        // cut there (a part may end at 180 exactly).
        assert!(
            geo_lons.iter().all(|l| (-180.0..=180.0).contains(l)),
            "{geo_lons:?}"
        );
        for l in &lons {
            assert!(
                (-180.0..180.0).contains(l),
                "{route:?}: lon {l} in {lons:?}"
            );
        }
        // The route ends at the mission's last waypoint, wrapped.
        let end = route[1].1 - 360.0 * ((route[1].1 + 180.0) / 360.0).floor();
        let last = doc["route"]["waypoints"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()["lon"]
            .as_f64()
            .unwrap();
        assert!((last - end).abs() < 1e-9, "{route:?}: {last}");
    }
}

/// A NetCDF-3 classic current file whose header says a zero-length record
/// dimension while the slab asks for three steps (fuzz/netcdf_currents,
/// kept in fuzz/regressions): the reader gave no values and the slab was
/// indexed past them (exit 101). Now refused, naming the variable.
#[test]
fn a_classic_file_whose_dimensions_disagree_with_its_data_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let f = repo().join("fuzz/regressions/netcdf_currents/classic-dims-disagree-with-data.nc");
    let mission = d.path().join("m.json");
    let text = serde_json::to_string(&json!({
        "name": "classic, corrupt",
        "vehicle": "petrel-ii",
        "start_time": "2025-12-23T06:00:00Z",
        "current": {"netcdf": {"path": f}},
        "waypoints": [{"lat": 60.1, "lon": 4.1}, {"lat": 60.45, "lon": 4.35}]
    }))
    .unwrap();
    std::fs::write(&mission, text).unwrap();
    refused_by(
        "optimize",
        &mission,
        &["reading `uo`", "do not match its data"],
    );
    // The seed it was mutated from reads and plans.
    let seed = repo().join("fuzz/seeds/currents-classic.nc");
    let good = d.path().join("good.json");
    let text = std::fs::read_to_string(&mission)
        .unwrap()
        .replace(f.to_str().unwrap(), seed.to_str().unwrap());
    std::fs::write(&good, text).unwrap();
    let o = run(&["optimize", good.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

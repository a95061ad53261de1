//! `glider-plan vehicle from-seaglider` on SG561's own constants, and the
//! built-in `seaglider`.

use crate::common::*;

fn constants() -> String {
    shared_data()
        .join("seaglider-sg561/sg_calib_constants.m")
        .display()
        .to_string()
}

fn json(p: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn sg561_constants_reproduce_the_seaglider_file_and_plan() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sg561.json");
    let log = shared_data().join("seaglider-sg561/p5610006.log");
    let o = run(&[
        "vehicle",
        "from-seaglider",
        &constants(),
        "--log",
        log.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    // The pilot's $HD_* from the log; values the .m holds only commented
    // out are named with their line (the last assignment, in force).
    assert!(text.contains("hd_a = 0.0038360001"), "{text}");
    assert!(text.contains("glider_length = 1.8 (line 30)"), "{text}");
    assert!(
        text.contains("mass.moving_mass_kg (the battery pack; stationary mass = mass - that) = 10"),
        "{text}"
    );
    let (a, b) = (json(&out), json(&repo().join("vehicles/seaglider.json")));
    let f = |v: &serde_json::Value, p: &str| v.pointer(p).unwrap().as_f64().unwrap();
    // The values vehicles/seaglider.json took from the constants (it
    // rounds K_L, K_D to 0.01, K_D0 and the ballast to 0.01).
    for (p, tol) in [
        ("/hydrodynamics/k_l_kg_per_m_rad", 0.006),
        ("/hydrodynamics/k_d_kg_per_m_rad2", 0.006),
        ("/hydrodynamics/k_d0_kg_per_m", 0.006),
        // volmax 53023.7 of the latest regression (line 31), where the
        // file took the ballasting's 53109 (line 10): 0.16 % apart.
        ("/mass/hull_compressibility_m3_per_m", 5e-10),
        ("/power/pitch_mass_speed_mps", 2e-5),
    ] {
        assert!(
            (f(&a, p) - f(&b, p)).abs() <= tol,
            "{p}: {} against {}",
            f(&a, p),
            f(&b, p)
        );
    }
    // The ballast is the log's $MAX_BUOY 150 cc at rho0 (the VBD range
    // alone gives 0.42 kg; the built-in carries the same cap; docs/envelope.md).
    assert!((f(&a, "/limits/ballast_max_kg") - 150e-6 * 1028.025).abs() < 1e-12);
    let mass = f(&a, "/mass/stationary_mass_kg") + f(&a, "/mass/moving_mass_kg");
    assert!((mass - 53.959).abs() < 1e-12);
    // The sensors are the log's, with its own currents at its volts,
    // continuous at the duty of their on-time over the flight.
    let names: Vec<&str> = a["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["SBE_CT", "AA4330_CNF"]);
    let p0 = f(&a, "/sensors/0/power_w");
    assert!(
        p0 > 0.0 && p0 < 23.4 * 1e-3 * 13.726 * 0.2,
        "{}",
        a["sensors"]
    );
    assert_eq!(f(&a, "/sensors/0/sample_depth_interval_m"), 0.0);
    // The file plans the South China Sea transect.
    let mission = std::fs::read_to_string(repo().join("missions/scs-transect.json"))
        .unwrap()
        .replace("\"petrel-ii\"", &format!("{:?}", out.display().to_string()));
    let m = dir.path().join("m.json");
    std::fs::write(&m, mission).unwrap();
    let plan = dir.path().join("plan.json");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--output",
        plan.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let p = json(&plan);
    assert!(p.to_string().contains("Seaglider SG561"));
}

#[test]
fn netcdf_sg_cal_fills_what_the_m_lacks_and_bad_constants_are_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.json");
    let nc = shared_data().join("seaglider-sg561/nc/p5610006.nc");
    let o = run(&[
        "vehicle",
        "from-seaglider",
        &constants(),
        "--log",
        nc.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("$HD_*"), "{text}");
    // K_L from the pilot's $HD_A 3.836e-3 /deg (not the basestation's
    // per-dive regression 2.818e-3): 1028.025 x 1.8^2 x hd_a x (180/pi) / 2.
    let k_l = json(&out)["hydrodynamics"]["k_l_kg_per_m_rad"]
        .as_f64()
        .unwrap();
    let want = 1028.025 * 1.8 * 1.8 * 0.0038360001 * (180.0 / std::f64::consts::PI) / 2.0;
    assert!((k_l - want).abs() < 1e-9, "{k_l} {want}");
    // A constant that is not a number: exit 2, the file and the line.
    let m = dir.path().join("sg_calib_constants.m");
    std::fs::write(&m, "mass=53.9;\nhd_a = 3.8e-3 * k;\n").unwrap();
    let o = run(&[
        "vehicle",
        "from-seaglider",
        m.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("sg_calib_constants.m:2") && stderr(&o).contains("hd_a"),
        "{}",
        stderr(&o)
    );
    // Absurd values are refused, not planned.
    std::fs::write(&m, "mass=1e308;\n").unwrap();
    let o = run(&[
        "vehicle",
        "from-seaglider",
        m.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("mass"), "{}", stderr(&o));
}

#[test]
fn seaglider_is_built_in() {
    let o = run(&[
        "evaluate",
        "--speed",
        "0.25",
        "--gamma",
        "25",
        "--depth",
        "500",
        "--vehicle",
        "seaglider",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let a = run(&[
        "evaluate",
        "--speed",
        "0.25",
        "--gamma",
        "25",
        "--depth",
        "500",
        "--vehicle",
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(stdout(&o), stdout(&a));
}

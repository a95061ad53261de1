//! `glider-plan evaluate` from the outside.

use crate::common::*;

#[test]
fn json_has_the_documented_keys() {
    let o = run(&[
        "evaluate", "--speed", "0.4", "--gamma", "25", "--depth", "500", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["feasible"], true);
    for p in ["descent", "ascent"] {
        for k in [
            "speed_mps",
            "gamma_deg",
            "alpha_deg",
            "pitch_deg",
            "ballast_kg",
            "r_p1_m",
            "feasible",
            "violations",
        ] {
            assert!(v[p].get(k).is_some(), "{p}.{k}");
        }
    }
    assert!(v["descent"]["gamma_deg"].as_f64().unwrap() < 0.0);
    assert!(v["ascent"]["gamma_deg"].as_f64().unwrap() > 0.0);
    for k in ["descent", "ascent", "navigation", "cycle"] {
        assert!(v["time_s"][k].as_f64().unwrap() > 0.0);
    }
    let e = &v["energy_j"];
    let sum: f64 = ["buoyancy", "pitch", "control", "sensors", "comms"]
        .iter()
        .map(|k| e[k].as_f64().unwrap())
        .sum();
    assert!(rel(sum, e["total"].as_f64().unwrap()) < 1e-12);
    assert!(v["oil_volume_m3"].as_f64().unwrap() > 0.0);
}

#[test]
fn no_glide_gives_null_energy_and_exit_0() {
    let o = run(&[
        "evaluate", "--speed", "0.3", "--gamma", "15", "--depth", "200", "--json",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["feasible"], false);
    assert!(v["energy_j"]["total"].is_null());
    assert_eq!(v["descent"]["violations"][0]["limit"], "steady_glide");
}

#[test]
fn bad_input_exits_2_with_a_message() {
    for args in [
        vec![
            "evaluate", "--speed", "abc", "--gamma", "30", "--depth", "100",
        ],
        vec!["evaluate", "--gamma", "30", "--depth", "100"],
        vec![
            "evaluate", "--speed", "0.3", "--gamma", "95", "--depth", "100",
        ],
        vec![
            "evaluate", "--speed", "0.3", "--gamma", "30", "--depth", "-5",
        ],
        vec![
            "evaluate", "--speed", "NaN", "--gamma", "30", "--depth", "100",
        ],
        vec![
            "evaluate",
            "--speed",
            "0.3",
            "--gamma",
            "30",
            "--depth",
            "100",
            "--vehicle",
            "no-such-glider",
        ],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).is_empty());
        assert!(!stderr(&o).contains("panicked"));
    }
}

#[test]
fn broken_vehicle_file_names_field_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = glider_plan::model::vehicle::PETREL_II_JSON
        .replace("\"moving_mass_kg\": 18.9", "\"moving_mass_kg\": -18.9");
    let p = dir.path().join("bad.json");
    std::fs::write(&p, &text).unwrap();
    let evaluate = || {
        let v = p.to_str().unwrap();
        run(&[
            "evaluate",
            "--speed",
            "0.4",
            "--gamma",
            "30",
            "--depth",
            "100",
            "--vehicle",
            v,
        ])
    };
    let line = text.lines().position(|l| l.contains("-18.9")).unwrap() + 1;
    let o = evaluate();
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("mass.moving_mass_kg"), "{err}");
    assert!(err.contains(&format!("bad.json:{line}")), "{err}");
    // An unknown field is refused, with its line.
    let text = glider_plan::model::vehicle::PETREL_II_JSON
        .replace("\"ballast_max_kg\"", "\"ballast_maximum_kg\"");
    std::fs::write(&p, &text).unwrap();
    let o = evaluate();
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("ballast_maximum_kg") && err.contains("limits"),
        "{err}"
    );
}

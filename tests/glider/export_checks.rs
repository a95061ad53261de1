//! `export` range-checks the plan it reads (issue 22): each value a glider
//! cannot fly is refused by its field, before any file is written; leg
//! numbers must run 1, 2, 3, ...; and the plan's vehicle must be of the
//! format's glider unless `--vehicle` names one that is.

use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::common::*;

fn fixture() -> Value {
    let p = repo().join("tests/data/export/norwegian-sea-plan.json");
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Exports `plan` (written to `dir/plan.json`) as `format` into `dir/out`.
fn export(dir: &Path, plan: &Value, format: &str, extra: &[&str]) -> std::process::Output {
    let p = dir.join("plan.json");
    std::fs::write(&p, serde_json::to_string_pretty(plan).unwrap()).unwrap();
    let out = dir.join("out");
    let mut args = vec![
        "export",
        p.to_str().unwrap(),
        "--format",
        format,
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    run(&args)
}

/// Refused with exit 2, the message naming `field` and the plan file, and
/// nothing written.
fn refused(dir: &Path, plan: &Value, format: &str, extra: &[&str], field: &str) {
    let o = export(dir, plan, format, extra);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{field}: {e}");
    assert!(e.contains(field), "{field}: {e}");
    assert!(e.contains("plan.json"), "{field}: {e}");
    assert!(!dir.join("out").exists(), "{field}: files written");
}

#[test]
fn values_no_glider_flies_are_refused_by_their_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Value, &str)> = vec![
        ("/legs/1/to/lat", json!(91.0), "legs[1].to.lat"),
        ("/legs/0/from/lat", json!(-90.5), "legs[0].from.lat"),
        ("/legs/1/to/lon", json!(400.0), "legs[1].to.lon"),
        ("/legs/0/from/lon", json!(-181.0), "legs[0].from.lon"),
        ("/legs/1/to/radius_m", json!(-1.0), "legs[1].to.radius_m"),
        ("/legs/1/to/radius_m", json!(1e308), "legs[1].to.radius_m"),
        ("/legs/1/to/radius_m", json!(0.0), "legs[1].to.radius_m"),
        ("/legs/2/depth_m", json!(1e9), "legs[2].depth_m"),
        // Past SG561's 1000 m rating, short of any glider's 12,000 m.
        ("/legs/2/depth_m", json!(1500.0), "legs[2].depth_m"),
        (
            "/legs/0/descent/oil_ml",
            json!(1e308),
            "legs[0].descent.oil_ml",
        ),
        // Past SG561's ballast range, inside the +-5000 mL of any glider.
        (
            "/legs/0/ascent/oil_ml",
            json!(-900.0),
            "legs[0].ascent.oil_ml",
        ),
        ("/legs/1/length_m", json!(-5.0), "legs[1].length_m"),
        ("/legs/1/length_m", json!(0.0), "legs[1].length_m"),
        ("/legs/1/length_m", json!(1e308), "legs[1].length_m"),
        (
            "/legs/0/descent/pitch_deg",
            json!(-120.0),
            "legs[0].descent.pitch_deg",
        ),
        (
            "/legs/0/ascent/gamma_deg",
            json!(95.0),
            "legs[0].ascent.gamma_deg",
        ),
        ("/legs/1/leg", json!(5), "legs[1].leg"),
        ("/legs/1/leg", json!(1), "legs[1].leg"),
    ];
    for (ptr, value, field) in cases {
        let mut v = fixture();
        *v.pointer_mut(ptr).unwrap_or_else(|| panic!("{ptr}")) = value;
        for format in ["seaglider", "slocum"] {
            refused(tmp.path(), &v, format, &[], field);
        }
    }
}

#[test]
fn the_fixture_exports_as_seaglider_and_is_refused_as_slocum() {
    let tmp = tempfile::tempdir().unwrap();
    let o = export(tmp.path(), &fixture(), "seaglider", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    // A Seaglider plan as Slocum files (the warning of before, issue 22):
    // refused, naming the plan's vehicle and the format.
    let tmp = tempfile::tempdir().unwrap();
    refused(tmp.path(), &fixture(), "slocum", &[], "field `vehicle`");
    let o = export(tmp.path(), &fixture(), "slocum", &[]);
    let e = stderr(&o);
    assert!(
        e.contains("Seaglider SG561") && e.contains("no slocum files"),
        "{e}"
    );
    assert!(e.contains("--vehicle"), "{e}");
    // Checked against the Slocum named: SG561's 950 m dives are past its 200 m.
    let tmp = tempfile::tempdir().unwrap();
    refused(
        tmp.path(),
        &fixture(),
        "slocum",
        &["--vehicle", "slocum-g2"],
        "legs[0].depth_m",
    );
}

#[test]
fn a_thousand_legs_of_repeated_numbers_are_refused_fast() {
    let tmp = tempfile::tempdir().unwrap();
    let base = fixture();
    let leg = base["legs"][0].clone();
    for n in [1000usize, 999, 120] {
        let mut v = base.clone();
        v["legs"] = Value::Array(vec![leg.clone(); n]);
        let field = if n > 999 { "legs" } else { "legs[1].leg" };
        for format in ["seaglider", "slocum"] {
            let t = Instant::now();
            refused(tmp.path(), &v, format, &[], field);
            assert!(t.elapsed() < Duration::from_secs(20), "{n} legs {format}");
        }
    }
}

#[test]
fn a_plan_of_another_glider_needs_a_vehicle_of_the_formats() {
    let tmp = tempfile::tempdir().unwrap();
    let mut petrel = fixture();
    petrel["vehicle"] = json!("Petrel-II");
    for format in ["seaglider", "slocum"] {
        refused(tmp.path(), &petrel, format, &[], "field `vehicle`");
        let o = export(tmp.path(), &petrel, format, &[]);
        assert!(stderr(&o).contains("--vehicle"), "{}", stderr(&o));
        // A vehicle of the wrong glider does not make it one.
        let o = export(tmp.path(), &petrel, format, &["--vehicle", "petrel-ii"]);
        exit_2_saying(&o, "--vehicle petrel-ii");
        assert!(stderr(&o).contains("Petrel vehicle"), "{}", stderr(&o));
        assert!(!tmp.path().join("out").exists());
    }
    // Named a Seaglider, the values are checked against it: these fit.
    let o = export(
        tmp.path(),
        &petrel,
        "seaglider",
        &["--vehicle", "seaglider"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::remove_dir_all(tmp.path().join("out")).unwrap();
    // Petrel-II's oil (the $MAX_BUOY,612 of issue 22) is past SG561's pump.
    petrel["legs"][0]["descent"]["oil_ml"] = json!(-611.7);
    refused(
        tmp.path(),
        &petrel,
        "seaglider",
        &["--vehicle", "seaglider"],
        "legs[0].descent.oil_ml",
    );
    // A Slocum plan as Seaglider files: refused the same way; as Slocum
    // files, written.
    let slocum_plan: Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("tests/data/export/bornholm-slocum.plan.json"))
            .unwrap(),
    )
    .unwrap();
    refused(
        tmp.path(),
        &slocum_plan,
        "seaglider",
        &[],
        "field `vehicle`",
    );
    let e = stderr(&export(tmp.path(), &slocum_plan, "seaglider", &[]));
    assert!(
        e.contains("Slocum G2") && e.contains("no seaglider files"),
        "{e}"
    );
    let o = export(tmp.path(), &slocum_plan, "slocum", &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
    std::fs::remove_dir_all(tmp.path().join("out")).unwrap();
    // A vehicle of no known glider family: refused without --vehicle.
    let mut other = fixture();
    other["vehicle"] = json!("Mystery glider");
    refused(tmp.path(), &other, "seaglider", &[], "field `vehicle`");
}

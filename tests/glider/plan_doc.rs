//! plan.json as one type: every example plan (`optimize` of every mission,
//! `route` of the route missions, the export fixture) reads into `PlanDoc`
//! with no key left over, writes back byte for byte, and fits the schema
//! `glider-plan schema plan` prints; a wrong-typed field is refused by name.

use std::path::Path;

use glider_plan::plan::doc::{PlanDoc, StatusDoc};
use serde_json::Value;

use crate::common::*;

/// The schema `glider-plan schema plan` prints.
fn plan_schema() -> Value {
    let o = run(&["schema", "plan"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

/// Follows `$ref`s into `$defs`.
fn resolve<'a>(root: &'a Value, mut s: &'a Value) -> &'a Value {
    while let Some(r) = s.get("$ref").and_then(Value::as_str) {
        s = root
            .pointer(r.trim_start_matches('#'))
            .unwrap_or_else(|| panic!("dangling {r}"));
    }
    s
}

/// What of `v` does not fit schema `s`, by JSON path: types, `const`,
/// `enum`, required keys, array lengths, integer minimums, and (stricter
/// than the schema, which leaves objects open) any key the schema does
/// not list.
fn misfits(root: &Value, s: &Value, v: &Value, path: &str, out: &mut Vec<String>) {
    let s = resolve(root, s);
    for k in ["anyOf", "oneOf"] {
        if let Some(alts) = s.get(k).and_then(Value::as_array) {
            let fits = alts.iter().any(|a| {
                let mut e = Vec::new();
                misfits(root, a, v, path, &mut e);
                e.is_empty()
            });
            if !fits {
                out.push(format!("{path}: fits none of the {k} alternatives"));
            }
            return;
        }
    }
    let name = match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(n) if n.is_f64() => "number",
        Value::Number(_) => "integer",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    };
    let ok = |t: &str| t == name || (t == "number" && name == "integer");
    let type_ok = match s.get("type") {
        Some(Value::String(t)) => ok(t),
        Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).any(ok),
        _ => true,
    };
    if !type_ok {
        out.push(format!("{path}: {name} where the schema has {}", s["type"]));
        return;
    }
    if s.get("const").is_some_and(|c| c != v) {
        out.push(format!("{path}: {v} is not {}", s["const"]));
    }
    if let Some(e) = s.get("enum").and_then(Value::as_array)
        && !e.contains(v)
    {
        out.push(format!("{path}: {v} is none of {}", s["enum"]));
    }
    if let (Some(min), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64())
        && x < min
    {
        out.push(format!("{path}: {x} below {min}"));
    }
    match v {
        Value::Object(o) => {
            for r in s
                .get("required")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
            {
                let r = r.as_str().unwrap();
                if !o.contains_key(r) {
                    out.push(format!("{path}.{r}: required and missing"));
                }
            }
            let props = s.get("properties").and_then(Value::as_object);
            for (k, child) in o {
                match props.and_then(|p| p.get(k)) {
                    Some(cs) => misfits(root, cs, child, &format!("{path}.{k}"), out),
                    None => out.push(format!("{path}.{k}: not in the schema")),
                }
            }
        }
        Value::Array(items) => {
            let n = items.len() as u64;
            if s.get("minItems")
                .and_then(Value::as_u64)
                .is_some_and(|m| n < m)
                || s.get("maxItems")
                    .and_then(Value::as_u64)
                    .is_some_and(|m| n > m)
            {
                out.push(format!("{path}: {n} items"));
            }
            for (i, child) in items.iter().enumerate() {
                let cs = s
                    .get("prefixItems")
                    .and_then(|p| p.get(i))
                    .or_else(|| s.get("items"));
                if let Some(cs) = cs {
                    misfits(root, cs, child, &format!("{path}[{i}]"), out);
                }
            }
        }
        _ => {}
    }
}

/// Paths where `b` lacks or changes what `a` has (what reading into the
/// type and writing it again lost).
fn lost(a: &Value, b: &Value, path: &str, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    Some(vb) => lost(va, vb, &format!("{path}.{k}"), out),
                    None => out.push(format!("{path}.{k}")),
                }
            }
            for k in y.keys().filter(|k| !x.contains_key(*k)) {
                out.push(format!("{path}.{k} (added)"));
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                lost(va, vb, &format!("{path}[{i}]"), out);
            }
        }
        _ if a != b => out.push(format!("{path}: {a} became {b}")),
        _ => {}
    }
}

/// Reads `file` as a PlanDoc with deny-unknown-fields semantics (every key
/// comes back), checks it writes back byte for byte and fits the schema.
fn check_plan(file: &Path, schema: &Value) -> PlanDoc {
    let what = file.display().to_string();
    let text = std::fs::read_to_string(file).unwrap();
    let doc: PlanDoc = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{what}: {e}"));
    let orig: Value = serde_json::from_str(&text).unwrap();
    let mut gone = Vec::new();
    lost(&orig, &serde_json::to_value(&doc).unwrap(), "", &mut gone);
    assert!(gone.is_empty(), "{what}: the type does not keep {gone:?}");
    assert!(
        doc.to_text().unwrap() == text,
        "{what}: not written back byte for byte"
    );
    let mut bad = Vec::new();
    misfits(schema, schema, &orig, "", &mut bad);
    assert!(
        bad.is_empty(),
        "{what}: does not fit `schema plan`: {bad:?}"
    );
    doc
}

#[test]
fn every_optimized_example_plan_reads_writes_back_and_fits_the_schema() {
    let schema = plan_schema();
    let tmp = tempfile::tempdir().unwrap();
    let mut missions: Vec<_> = std::fs::read_dir(repo().join("missions"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    missions.sort();
    assert!(missions.len() >= 7, "{missions:?}");
    let mut netcdf = 0;
    for m in &missions {
        let out = tmp.path().join("plan.json");
        let o = run(&[
            "optimize",
            m.to_str().unwrap(),
            "-q",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(out.exists(), "{}: {}", m.display(), stderr(&o));
        let doc = check_plan(&out, &schema);
        let src = doc.current_source.as_ref().expect("optimize states it");
        netcdf += usize::from(src.files.is_some());
        assert!(doc.warnings.is_some() && doc.start_time.is_some());
        assert!(doc.route.is_none());
        assert_eq!(doc.legs.len() + 1, {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(m).unwrap()).unwrap();
            v["waypoints"].as_array().unwrap().len()
        });
    }
    // The NetCDF current sources (files, box, time steps) are typed too.
    assert!(netcdf >= 2, "{netcdf}");
}

#[test]
fn route_plans_and_the_export_fixture_read_write_back_and_fit_the_schema() {
    let schema = plan_schema();
    let tmp = tempfile::tempdir().unwrap();
    for n in ["counter-current-grid", "netcdf-route"] {
        let out = tmp.path().join(format!("{n}.json"));
        let m = repo().join("missions").join(format!("{n}.json"));
        let o = run(&[
            "route",
            m.to_str().unwrap(),
            "-q",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{n}: {}", stderr(&o));
        let doc = check_plan(&out, &schema);
        let r = doc.route.as_ref().expect("route adds its section");
        assert_eq!(r.searches.len() + 1, {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
            if v["route"] == "free" {
                2
            } else {
                v["waypoints"].as_array().unwrap().len()
            }
        });
        assert!(r.waypoints.len() == doc.legs.len() + 1, "{n}");
    }
    // Made before current_source, start times and warnings were written.
    let fixture = repo().join("tests/data/export/norwegian-sea-plan.json");
    let doc = check_plan(&fixture, &schema);
    assert!(doc.current_source.is_none() && doc.start_time.is_none());
    assert_eq!(doc.legs.len(), 4);
    assert_eq!(doc.status, StatusDoc::Optimal);
    assert_eq!(doc.margins.altitude_m, 20.0);
    assert_eq!(doc.legs[0].to.radius_m, Some(1500.0));
}

#[test]
fn an_infeasible_plan_and_the_json_flag_keep_the_format() {
    let schema = plan_schema();
    let tmp = tempfile::tempdir().unwrap();
    let m = tmp.path().join("m.json");
    // The second leg runs into a 1 m/s cross-current band: unflyable.
    std::fs::write(
        &m,
        r#"{"name": "blocked", "current": {"profile": {"depth_m": [0, 1000], "north_mps": [1.0, 1.0], "east_mps": [0, 0]}},
  "waypoints": [{"name": "a", "lat": 18.0, "lon": 112.0}, {"name": "b", "lat": 18.2, "lon": 112.0}, {"name": "c", "lat": 18.2, "lon": 112.2}]}"#,
    )
    .unwrap();
    let out = tmp.path().join("plan.json");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--json",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    // `--json` prints exactly the file.
    assert_eq!(stdout(&o), std::fs::read_to_string(&out).unwrap());
    let doc = check_plan(&out, &schema);
    assert_eq!(doc.status, StatusDoc::Infeasible);
    let bad = doc.legs.iter().find(|l| !l.feasible).unwrap();
    assert!(bad.depth_m.is_none() && bad.parts.is_none() && bad.cycle_time_s.is_none());
    assert!(bad.reason.as_deref().is_some_and(|r| !r.is_empty()));
    assert!(doc.total.energy_j.is_none() && doc.total.distance_m > 0.0);
}

#[test]
fn a_wrong_typed_field_is_refused_by_its_path() {
    let schema = plan_schema();
    let fixture = repo().join("tests/data/export/norwegian-sea-plan.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    v["legs"][2]["depth_m"] = Value::from("deep");
    let text = serde_json::to_string_pretty(&v).unwrap();
    // The library's reader names the field ...
    let e = glider_plan::io::json::parse_explained::<PlanDoc>(&text, "bad.json").unwrap_err();
    assert!(e.to_string().contains("legs[2].depth_m"), "{e}");
    // ... so does `export`, which reads plans through it ...
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.json");
    std::fs::write(&p, &text).unwrap();
    let dir = tmp.path().join("out");
    let o = run(&[
        "export",
        p.to_str().unwrap(),
        "--format",
        "slocum",
        "-o",
        dir.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "legs[2].depth_m");
    assert!(!dir.exists());
    // ... and the schema check.
    let mut bad = Vec::new();
    misfits(&schema, &schema, &v, "", &mut bad);
    assert_eq!(
        bad,
        vec![".legs[2].depth_m: string where the schema has [\"number\",\"null\"]"]
    );
    // An unknown key is what deny-unknown-fields would refuse: it does not
    // come back, and the schema does not list it.
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    v["legs"][0]["depth_ft"] = Value::from(3000.0);
    let doc: PlanDoc = serde_json::from_value(v.clone()).unwrap();
    let mut bad = Vec::new();
    misfits(&schema, &schema, &v, "", &mut bad);
    assert_eq!(bad, vec![".legs[0].depth_ft: not in the schema"]);
    let mut gone = Vec::new();
    lost(&v, &serde_json::to_value(&doc).unwrap(), "", &mut gone);
    assert_eq!(gone, vec![".legs[0].depth_ft"]);
}

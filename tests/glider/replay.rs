//! Issue 21 part 4: `replay` on the three real deployments. The measured
//! energy of every leg is the counters' difference, the model's energy is
//! `evaluate` of the settings the pilot flew, the plan never costs more
//! than the pilot's settings on the same leg unless the pilot's flight
//! breaks a limit the plan must keep, and a saving within the model's error
//! is marked not shown.

use crate::common::*;
use glider_plan::logs::{GlideAngleSource, estimate_dac, flown_dive};
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, GlideModel, PhaseSetting};

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("{e}: {s}"))
}

fn f(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64().unwrap_or_else(|| panic!("{path:?}: {v}"))
}

/// A vehicle made by `vehicle from-seaglider ARGS` in `dir`.
fn own_vehicle(dir: &std::path::Path, args: &[&str]) -> String {
    let out = dir.join("v.json");
    let mut a = vec!["vehicle", "from-seaglider"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--output", out.to_str().unwrap()]);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    out.to_str().unwrap().to_string()
}

fn replay_json(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["replay"];
    a.extend_from_slice(args);
    a.push("--json");
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    json(&stdout(&o))
}

/// What must hold of every replay: totals are the legs' sums, the verdict
/// follows the error, the plan is no dearer than the pilot's settings held
/// on the same track where the pilot's flight keeps every limit, and a
/// plan dearer than the pilot's flight comes with the limit the pilot broke.
fn check_invariants(r: &serde_json::Value) {
    let legs = r["legs"].as_array().unwrap();
    let t = &r["totals"];
    let sum = |p: &[&str]| legs.iter().map(|l| f(l, p)).sum::<f64>();
    assert!(rel(f(t, &["measured_j"]), sum(&["measured", "energy_j"])) < 1e-12);
    assert!(rel(f(t, &["model_j"]), sum(&["model", "energy_j"])) < 1e-12);
    assert!(rel(f(t, &["plan_j"]), sum(&["plan", "energy_j"])) < 1e-12);
    for l in legs {
        let (model, plan) = (f(l, &["model", "energy_j"]), f(l, &["plan", "energy_j"]));
        let err = f(l, &["model", "error_pct"]);
        let saving = f(l, &["saving_pct"]);
        assert!(
            (saving - 100.0 * (model - plan) / model).abs() < 1e-9,
            "{l}"
        );
        assert_eq!(l["saving_shown"].as_bool(), Some(saving > err.abs()), "{l}");
        let clean = l["pilot"]["outside_limits"].as_array().unwrap().is_empty();
        if clean && let Some(track) = l["model"]["on_track"]["energy_j"].as_f64() {
            assert!(
                plan <= track * (1.0 + 1e-9),
                "plan {plan} > pilot on track {track}: {l}"
            );
        }
        if plan > model {
            assert!(
                !clean,
                "plan dearer than the pilot's flight with no limit broken: {l}"
            );
        }
        // km/day is the distance made good over each one's time.
        let km = f(l, &["length_m"]) / 1e3;
        let days = f(l, &["measured", "time_s"]) / 86_400.0;
        assert!(rel(f(l, &["measured", "km_per_day"]), km / days) < 1e-12);
    }
    let shown = f(t, &["saving_pct"]) > f(t, &["model_mape_pct"]);
    assert_eq!(t["saving_shown"].as_bool(), Some(shown));
}

#[test]
fn sg561_replay_measures_the_counters_and_models_the_flown_settings() {
    let dir = tempfile::tempdir().unwrap();
    let d = shared_data().join("seaglider-sg561");
    let nc = d.join("nc");
    let m = d.join("sg_calib_constants.m");
    let v = own_vehicle(
        dir.path(),
        &[
            m.to_str().unwrap(),
            "--log",
            nc.join("p5610009.nc").to_str().unwrap(),
        ],
    );
    let csv = dir.path().join("replay.csv");
    let png = dir.path().join("replay.png");
    let r = replay_json(&[
        nc.to_str().unwrap(),
        "--vehicle",
        &v,
        "--envelope",
        "from-logs",
        "--output",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    check_invariants(&r);
    let legs = r["legs"].as_array().unwrap();
    // Dives 3-9; dive 2 has no counter before it.
    let ids: Vec<u64> = legs.iter().map(|l| l["dive"].as_u64().unwrap()).collect();
    assert_eq!(ids, (3..=9).collect::<Vec<u64>>());
    assert_eq!(r["skipped"][0]["dive"], 2);
    // Measured = ($24V_AH now - before) x volts x 3600 (one pack in use).
    use glider_plan::io::logs::seaglider::read_pack_counters;
    for l in legs {
        let n = l["dive"].as_u64().unwrap();
        let c = |k: u64| {
            read_pack_counters(&nc.join(format!("p56100{k:02}.nc")))
                .unwrap()
                .high
                .unwrap()
        };
        let ((v1, ah1), (_, ah0)) = (c(n), c(n - 1));
        let want = (ah1 - ah0) * v1 * 3600.0;
        assert!(rel(f(l, &["measured", "energy_j"]), want) < 1e-12, "{n}");
    }
    // Dive 9: 2.319 - 1.939 Ah... the counters give 13.10 kJ over 6.29 km.
    let l9 = &legs[6];
    assert!(
        (f(l9, &["measured", "energy_j"]) - 13_100.0).abs() < 10.0,
        "{l9}"
    );
    assert!((f(l9, &["length_m"]) - 6290.0).abs() < 10.0, "{l9}");
    // Model = evaluate of each flown cycle, from the library directly.
    let vehicle = glider_plan::io::load_vehicle(&v, None).unwrap();
    let ecm = Ecm::new(&vehicle).unwrap();
    let src = GlideAngleSource {
        vehicle: Some(GlideModel::new(&vehicle, None).unwrap()),
        attack_angle_deg: None,
        ignore_log: false,
    };
    let set =
        glider_plan::io::logs::read_logs(std::slice::from_ref(&nc), &Default::default()).unwrap();
    for l in legs {
        let dive = set
            .dives
            .iter()
            .find(|d| u64::from(d.id) == l["dive"])
            .unwrap();
        let est = estimate_dac(dive, &src).unwrap().unwrap();
        let fl = flown_dive(dive, &est).unwrap();
        let mut sum = 0.0;
        for (i, c) in fl.cycles.iter().enumerate() {
            let s = CycleSetting {
                descent: PhaseSetting::from_deg(
                    c.descent.water_speed_mps(),
                    c.descent.gamma_abs_deg,
                ),
                ascent: PhaseSetting::from_deg(c.ascent.water_speed_mps(), c.ascent.gamma_abs_deg),
                depth_m: c.depth_m,
            };
            let cond = CycleConditions {
                current_down_mps: 0.0,
                t_add_s: if i == 0 { fl.surface_time_s } else { 0.0 },
                t_com_s: if i == 0 { fl.comms_time_s } else { 0.0 },
            };
            sum += ecm.evaluate(&s, &cond).energy.unwrap().total;
        }
        assert!(rel(f(l, &["model", "energy_j"]), sum) < 1e-12, "{l}");
    }
    // The totals as docs/validation.md states them.
    let t = &r["totals"];
    assert_eq!(t["legs"], 7);
    assert!((f(t, &["measured_j"]) - 54_870.0).abs() < 20.0, "{t}");
    // 13.5 % before the calls the records miss were costed (issue 20).
    assert!((f(t, &["model_mape_pct"]) - 16.47).abs() < 0.1, "{t}");
    assert!(f(t, &["plan_j"]) < f(t, &["model_j"]), "{t}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 8);
    assert!(text.starts_with("dive,length_m,"));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

#[test]
fn comet_replay_plans_below_the_pilots_settings_on_every_leg() {
    let d = shared_data().join("slocum-comet/raw");
    let r = replay_json(&[d.to_str().unwrap(), "--vehicle", "slocum-g2"]);
    check_invariants(&r);
    let legs = r["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 6);
    for l in legs {
        // The pilot's yos keep every limit, so the plan can only do better.
        assert!(
            l["pilot"]["outside_limits"].as_array().unwrap().is_empty(),
            "{l}"
        );
        let track = f(l, &["model", "on_track", "energy_j"]);
        assert!(f(l, &["plan", "energy_j"]) < track, "{l}");
    }
    // A segment is several yos (the first and the last, short, one each).
    assert!(legs.iter().all(|l| f(l, &["pilot", "cycles"]) >= 1.0));
    assert!(
        legs.iter()
            .filter(|l| f(l, &["pilot", "cycles"]) > 1.0)
            .count()
            == 4
    );
    let t = &r["totals"];
    assert!(f(t, &["model_mape_pct"]) < 5.0, "{t}");
    assert!(f(t, &["saving_pct"]) > 30.0, "{t}");
    assert_eq!(t["saving_shown"], true);
}

#[test]
fn sg249_replay_plans_full_depth_dives_and_shows_a_saving() {
    let dir = tempfile::tempdir().unwrap();
    let nc = shared_data().join("seaglider-sg249/nc");
    let v = own_vehicle(
        dir.path(),
        &["--log", nc.join("p2490015.nc").to_str().unwrap()],
    );
    let r = replay_json(&[
        nc.to_str().unwrap(),
        "--vehicle",
        &v,
        "--envelope",
        "from-logs",
    ]);
    check_invariants(&r);
    let legs = r["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 5);
    for l in legs {
        // With SG249's own flight model and the cap read from $C_VBD plus
        // the surface neutral point, the plan flies 621-706 m dives and
        // saves 9.9-21.0 % of the model's energy, more than its error.
        assert_eq!(l["saving_shown"], true, "{l}");
    }
}

#[test]
fn bad_replay_inputs_exit_2_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("out.csv");
    let nc = shared_data().join("seaglider-sg561/nc");
    let o = run(&[
        "replay",
        "/no/such/logs",
        "--vehicle",
        "seaglider",
        "-o",
        csv.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "/no/such/logs");
    let o = run(&[
        "replay",
        nc.to_str().unwrap(),
        "--vehicle",
        "/no/such/vehicle.json",
    ]);
    exit_2_saying(&o, "/no/such/vehicle.json");
    // An envelope with a speed out of its range: named, nothing written.
    let env = dir.path().join("env.json");
    std::fs::write(&env, "{\"speed_mps\": [0.2, 90.0]}").unwrap();
    let o = run(&[
        "replay",
        nc.to_str().unwrap(),
        "--vehicle",
        "seaglider",
        "--envelope",
        env.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
    ]);
    exit_2_saying(&o, "speed_mps");
    assert!(!csv.exists());
}

/// `replay --report`: the notes (skipped dives) first, the totals as
/// `--json` gives them, one row per leg with energy first, and the leg
/// table inside a box that scrolls by itself (so the page fits 1280 px).
#[test]
fn replay_report_shows_the_notes_totals_and_legs_of_the_json() {
    let d = shared_data().join("slocum-comet/raw");
    let r = replay_json(&[d.to_str().unwrap(), "--vehicle", "slocum-g2"]);
    let dir = tempfile::tempdir().unwrap();
    let html = dir.path().join("replay.html");
    let o = run(&[
        "replay",
        d.to_str().unwrap(),
        "--vehicle",
        "slocum-g2",
        "--report",
        html.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&html).unwrap();
    let doc = super::pictures::parse(&text);
    let notes: Vec<&str> = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("warnings"))
        .expect("the notes box")
        .descendants()
        .filter(|n| n.has_tag_name("li"))
        .filter_map(|n| n.text())
        .collect();
    for s in r["skipped"].as_array().unwrap() {
        let want = format!(
            "dive {} skipped: {}",
            s["dive"],
            s["reason"].as_str().unwrap()
        );
        assert!(notes.contains(&want.as_str()), "{want:?} not in {notes:?}");
    }
    let measured_kj = f(&r, &["totals", "measured_j"]) / 1e3;
    assert!(
        text.contains(&format!("<td>{measured_kj:.1} kJ</td>")),
        "total measured"
    );
    let legs = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("legs"))
        .expect("leg table");
    assert_eq!(
        legs.parent_element().and_then(|p| p.attribute("class")),
        Some("wide"),
        "the leg table scrolls in its own box"
    );
    let rows: Vec<_> = legs
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .collect();
    assert_eq!(rows.len(), r["legs"].as_array().unwrap().len() + 1);
    let heads: Vec<&str> = rows[0].children().filter_map(|c| c.text()).collect();
    assert_eq!(
        &heads[..4],
        ["dive", "measured (kJ)", "model (kJ)", "plan (kJ)"]
    );
    // The first leg's measured energy, as the JSON has it.
    let first: Vec<&str> = rows[1].children().filter_map(|c| c.text()).collect();
    let want = f(&r["legs"][0], &["measured", "energy_j"]) / 1e3;
    assert_eq!(first[1], format!("{want:.2}"));
    assert!(text.contains("<svg"), "the figure is drawn in");
}

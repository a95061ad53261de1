//! Glider command files: the Seaglider mapping checked on SG561's own
//! dives, files that read back to the plan's values, their exact text for
//! one plan, and the CLI's refusals.

use glider_plan::io::export::{self, seaglider, slocum};
use glider_plan::io::load_vehicle;
use glider_plan::io::logs::{ReadOptions, read_logs};
use glider_plan::logs::{GlideAngleSource, estimate_dac, flown_dive};
use glider_plan::model::{Ecm, GlideModel, Phase};

use crate::common::*;

/// The committed plan fixture (tests/data/export/README.md says how it was made).
fn fixture_plan() -> (String, export::ExportPlan) {
    let p = repo().join("tests/data/export/norwegian-sea-plan.json");
    let text = std::fs::read_to_string(&p).unwrap();
    let plan = export::read_plan(&text, "norwegian-sea-plan.json").unwrap();
    (text, plan)
}

/// Stated tolerances of the SG561 check (docs/export.md).
/// - The glider's own choice: from the same parameters the glider
///   computed a desired glide (`$MHEAD_RNG_PITCHd_Wd`: w_d and the glide
///   angle); the mapping gives the same w_d (to 0.1 mm/s) and |gamma|
///   within 0.75 degrees.
/// - The flown glide (.eng): every dive reaches D_TGT and overshoots it
///   by at most 15 m (the apogee's pump time). In the dives to 300 m and
///   deeper, |gamma| is within 3.5 degrees, V_r within 20% and w within 30%
///   of the mapped glide: SG561 flew 1.5-3 degrees steeper and 13-28% faster
///   than it asked, its pitch control settling below the desired pitch.
///   The 90 m trim dives, a third of which is the start's transient, are
///   held to 9 degrees and 40%.
const GLIDER_GAMMA_TOL_DEG: f64 = 0.75;
const OVERSHOOT_M: f64 = 15.0;
const GAMMA_TOL_DEG: [f64; 2] = [3.5, 9.0];
const SPEED_TOL: [f64; 2] = [0.20, 0.40];
const W_TOL: [f64; 2] = [0.30, 0.40];

/// The glider's own desired glide: (w_d m/s, |gamma| degrees).
fn glider_choice(log: &str) -> (f64, f64) {
    let p = seaglider::parse_parameters(log);
    let v = &p.iter().find(|x| x.1 == "MHEAD_RNG_PITCHd_Wd").unwrap().2;
    let f: Vec<f64> = v.split(',').map(|x| x.parse().unwrap()).collect();
    (f[3].abs() / 100.0, f[4].abs())
}

#[test]
fn sg561_parameters_mapped_back_give_the_flown_glide() {
    let dir = shared_data().join("seaglider-sg561");
    let vehicle = load_vehicle(
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        None,
    )
    .unwrap();
    let ecm = Ecm::new(&vehicle).unwrap();
    let set = read_logs(std::slice::from_ref(&dir), &ReadOptions::default()).unwrap();
    let src = GlideAngleSource {
        vehicle: Some(GlideModel::new(&vehicle, None).unwrap()),
        attack_angle_deg: None,
        ignore_log: false,
    };
    let mut checked = 0;
    for d in &set.dives {
        let log = std::fs::read_to_string(dir.join(format!("p561{:04}.log", d.id))).unwrap();
        let params = seaglider::DiveParameters::from_lines(&log).unwrap();
        let (w_glider, g_glider) = glider_choice(&log);
        let est = estimate_dac(d, &src).unwrap().unwrap();
        let c = flown_dive(d, &est).unwrap().cycles[0];
        let z = params.d_tgt_m as f64;
        let over = c.max_depth_m - z;
        assert!(
            (0.0..=OVERSHOOT_M).contains(&over),
            "dive {}: reached {} m for D_TGT {z}",
            d.id,
            c.max_depth_m
        );
        let k = usize::from(z < 300.0);
        let descent = seaglider::mapped_glide(&ecm, &params, Phase::Descent).unwrap();
        assert!(
            (descent.vertical_speed_mps - w_glider).abs() < 1e-4,
            "dive {}",
            d.id
        );
        assert!(
            (descent.gamma_abs_deg - g_glider).abs() <= GLIDER_GAMMA_TOL_DEG,
            "dive {}: mapped {:.2} deg, the glider chose {g_glider}",
            d.id,
            descent.gamma_abs_deg
        );
        for (phase, p) in [(Phase::Descent, &c.descent), (Phase::Ascent, &c.ascent)] {
            let m = seaglider::mapped_glide(&ecm, &params, phase).unwrap();
            // The mapping uses the buoyancy the glider may use, no more.
            assert!(m.buoyancy_cc <= params.max_buoy_cc as f64 + 1e-6);
            let dg = p.gamma_abs_deg - m.gamma_abs_deg;
            let dv = p.water_speed_mps() / m.speed_mps - 1.0;
            let dw = p.vertical_speed_mps() / m.vertical_speed_mps - 1.0;
            let what = format!(
                "dive {} {phase:?}: mapped |gamma| {:.2} V {:.3} w {:.4}, flown {:.2} {:.3} {:.4}",
                d.id,
                m.gamma_abs_deg,
                m.speed_mps,
                m.vertical_speed_mps,
                p.gamma_abs_deg,
                p.water_speed_mps(),
                p.vertical_speed_mps()
            );
            assert!(dg.abs() <= GAMMA_TOL_DEG[k], "{what}");
            assert!(dv.abs() <= SPEED_TOL[k], "{what}");
            assert!(dw.abs() <= W_TOL[k], "{what}");
        }
        checked += 1;
    }
    assert_eq!(checked, 8, "every SG561 dive is checked");
}

/// The files of one format for the fixture plan.
fn files(format: &str) -> Vec<export::ExportFile> {
    let (_, plan) = fixture_plan();
    match format {
        "seaglider" => seaglider::files(&plan).unwrap(),
        _ => slocum::files(&plan).unwrap(),
    }
}

#[test]
fn exported_text_is_fixed_for_the_fixture_plan() {
    for format in ["seaglider", "slocum"] {
        let dir = repo().join("tests/data/export").join(format);
        let out = files(format);
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let mut made: Vec<String> = out.iter().map(|f| f.name.clone()).collect();
        made.sort();
        assert_eq!(names, made, "{format}: the set of files");
        for f in &out {
            let want = std::fs::read_to_string(dir.join(&f.name)).unwrap();
            assert_eq!(f.text, want, "{format}/{}", f.name);
        }
    }
}

#[test]
fn exported_files_read_back_to_the_plans_values() {
    let (_, plan) = fixture_plan();
    let legs = &plan.legs;
    // Seaglider targets: the route in order, each going to the next.
    let sg = files("seaglider");
    let t = seaglider::parse_targets(&sg[0].text).unwrap();
    assert_eq!(t.len(), legs.len() + 1);
    assert_eq!(t[0].name, legs[0].from.0);
    for (k, l) in legs.iter().enumerate() {
        let tg = &t[k + 1];
        assert_eq!(tg.name, l.to.0);
        assert_eq!(t[k].goto, tg.name);
        assert!((tg.lat_deg - l.to.1).abs() < 1e-6 && (tg.lon_deg - l.to.2).abs() < 1e-6);
        if let Some(r) = l.to_radius_m {
            assert_eq!(tg.radius_m, r);
        }
        // The cmdfile realises the planned dive.
        let p = seaglider::DiveParameters::from_lines(&sg[k + 1].text).unwrap();
        let [d, a] = l.phases;
        assert_eq!(p.d_tgt_m as f64, l.depth_m.round());
        let t_plan = l.depth_m / d.vertical_speed_mps + l.depth_m / a.vertical_speed_mps;
        assert!(
            (p.t_dive_min as f64 * 60.0 - t_plan).abs() <= 30.0,
            "leg {}",
            l.number
        );
        assert!(p.t_mission_min >= p.t_dive_min + 10);
        let g = d.gamma_abs_deg.max(a.gamma_abs_deg);
        assert!(p.glide_slope_deg as f64 >= g && (p.glide_slope_deg as f64) < g + 1.0);
        let b = d.oil_ml.abs().max(a.oil_ml.abs());
        assert!(p.max_buoy_cc as f64 >= b && (p.max_buoy_cc as f64) < b + 1.0);
    }
    assert_eq!(t.last().unwrap().goto, t.last().unwrap().name);
    // Slocum: pitch in radians and pump volume in cc, per leg.
    let sl = files("slocum");
    for (k, l) in legs.iter().enumerate() {
        let g = slocum::parse_ma(&sl[2 * k].text).unwrap();
        assert_eq!(g.behavior, "goto_list");
        assert_eq!(g.waypoints.len(), legs.len() - k);
        assert!(
            (g.waypoints[0].0 - l.to.1).abs() < 1e-6 && (g.waypoints[0].1 - l.to.2).abs() < 1e-6
        );
        let y = slocum::parse_ma(&sl[2 * k + 1].text).unwrap();
        assert_eq!(y.behavior, "yo");
        let arg = |k: &str| y.args[k];
        let [d, a] = l.phases;
        assert_eq!(arg("d_target_depth(m)"), l.depth_m.round());
        assert!((arg("d_pitch_value(X)") - d.pitch_deg.to_radians()).abs() < 5e-5);
        assert!((arg("c_pitch_value(X)") - a.pitch_deg.to_radians()).abs() < 5e-5);
        assert!(arg("d_pitch_value(X)") < 0.0 && arg("c_pitch_value(X)") > 0.0);
        assert!((arg("d_bpump_value(X)") - d.oil_ml).abs() <= 0.05);
        assert!((arg("c_bpump_value(X)") - a.oil_ml).abs() <= 0.05);
        assert!(arg("d_bpump_value(X)") < 0.0 && arg("c_bpump_value(X)") > 0.0);
        assert_eq!(arg("d_target_altitude(m)"), plan.altitude_m);
    }
}

#[test]
fn export_cli_writes_the_files_and_refuses_what_it_cannot_carry() {
    let tmp = tempfile::tempdir().unwrap();
    let plan = repo().join("tests/data/export/norwegian-sea-plan.json");
    let out = tmp.path().join("sg");
    let o = run(&[
        "export",
        plan.to_str().unwrap(),
        "--format",
        "seaglider",
        "--output",
        out.to_str().unwrap(),
        "--vehicle",
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("MAX_BUOY"));
    for f in files("seaglider") {
        assert_eq!(std::fs::read_to_string(out.join(&f.name)).unwrap(), f.text);
    }
    // An infeasible leg, and x/y waypoints: exit 2, nothing written.
    let text = std::fs::read_to_string(&plan).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["legs"][1]["feasible"] = serde_json::json!(false);
    v["legs"][1]["reason"] = serde_json::json!("cross-current");
    let mut xy: serde_json::Value = serde_json::from_str(&text).unwrap();
    xy["legs"][0]["from"] = serde_json::json!({"name": "a", "x_m": 0.0, "y_m": 0.0});
    for (bad, want) in [(v, "leg 2 cannot be flown"), (xy, "lat/lon")] {
        let p = tmp.path().join("bad.json");
        std::fs::write(&p, serde_json::to_string_pretty(&bad).unwrap()).unwrap();
        let dir = tmp.path().join("none");
        for format in ["seaglider", "slocum"] {
            let o = run(&[
                "export",
                p.to_str().unwrap(),
                "--format",
                format,
                "-o",
                dir.to_str().unwrap(),
            ]);
            exit_2_saying(&o, want);
            assert!(stderr(&o).contains("bad.json:"), "{}", stderr(&o));
            assert!(!dir.exists());
        }
    }
}

#[test]
fn planned_dives_map_to_parameters_and_back() {
    // Plan -> cmdfile -> the glide the Seaglider flies, through the plan's
    // own vehicle: the phase that needs the most buoyancy (the one MAX_BUOY
    // is written for) comes back at its planned |gamma|, the other no
    // steeper, both at the plan's mean vertical speed.
    let (_, plan) = fixture_plan();
    let v = load_vehicle(
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        None,
    )
    .unwrap();
    let ecm = Ecm::new(&v).unwrap();
    for l in &plan.legs {
        let p = seaglider::DiveParameters::from_leg(l);
        let [d, a] = l.phases;
        let t = l.depth_m / d.vertical_speed_mps + l.depth_m / a.vertical_speed_mps;
        let w_mean = 2.0 * l.depth_m / t;
        let k = usize::from(a.oil_ml.abs() > d.oil_ml.abs());
        for (i, phase) in [Phase::Descent, Phase::Ascent].into_iter().enumerate() {
            let m = seaglider::mapped_glide(&ecm, &p, phase).unwrap();
            let planned = l.phases[i].gamma_abs_deg;
            // T_DIVE is whole minutes: w_d within their rounding.
            assert!((m.vertical_speed_mps / w_mean - 1.0).abs() < 0.5 / p.t_dive_min as f64 + 1e-9);
            if i == k {
                assert!(
                    (m.gamma_abs_deg - planned).abs() < 0.3,
                    "leg {}: {m:?} vs {planned}",
                    l.number
                );
            } else {
                assert!(
                    m.gamma_abs_deg <= planned + 0.3,
                    "leg {}: {m:?} vs {planned}",
                    l.number
                );
            }
        }
    }
}

//! The operating envelope (issue 21): read from the gliders' own `.nc`
//! files, enforced by the optimizer, broken settings named, bad fields
//! refused with exit 2.

use std::path::Path;

use glider_plan::current::{Current, LocalCurrent};
use glider_plan::io::logs::pilot::read_pilot_params;
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Envelope, EnvelopeLimit, Vehicle};
use glider_plan::plan::{Leg, LegInfeasibility, fly_leg};

use super::common::{repo, run, shared_data, stderr, stdout};

#[test]
fn sg561_envelope_is_read_from_its_own_nc() {
    // p5610009.log: $SPEED_LIMITS,0.173,0.260 $GLIDE_SLOPE,30 $MAX_BUOY,150
    // $T_DIVE,300 $T_MISSION,350 $D_TGT,900 $D_ABORT,1020.
    let p = read_pilot_params(&shared_data().join("seaglider-sg561/nc/p5610009.nc")).unwrap();
    assert_eq!(p.speed_limits_mps, Some([0.173, 0.26]));
    assert_eq!(p.glide_slope_deg, Some(30.0));
    assert_eq!(p.max_buoy_cc, Some(150.0));
    assert_eq!(p.t_dive_min, Some(300.0));
    assert_eq!(p.t_mission_min, Some(350.0));
    assert_eq!(p.d_tgt_m, Some(900.0));
    assert_eq!(p.d_abort_m, Some(1020.0));
    assert_eq!(p.capacity_ah[0], Some(350.0));
    // $PITCH_GAIN 36 deg/cm: the travel allows 273.3 deg nose down
    // (2429 counts x 0.003125763 cm) and 139.8 deg nose up (1242 counts).
    assert_eq!(p.pitch_gain_deg_per_cm, Some(36.0));
    let (down, up) = glider_plan::logs::envelope::pitch_limits_deg(&p).unwrap();
    assert!(
        (down - 273.33).abs() < 0.01 && (up - 139.76).abs() < 0.01,
        "{down} {up}"
    );
    // The .log and the .nc carry the same parameters.
    let log = read_pilot_params(&shared_data().join("seaglider-sg561/p5610009.log")).unwrap();
    assert_eq!(log, p);
    // Dive 4 flew a shallower ramp: its own envelope, not dive 9's.
    let p4 = read_pilot_params(&shared_data().join("seaglider-sg561/nc/p5610004.nc")).unwrap();
    assert_eq!(p4.d_tgt_m, Some(300.0));
    assert_eq!(p4.speed_limits_mps, Some([0.192, 0.269]));
}

#[test]
fn sg249_envelope_is_read_from_its_own_nc() {
    let p = read_pilot_params(&shared_data().join("seaglider-sg249/nc/p2490010.nc")).unwrap();
    let s = p.speed_limits_mps.expect("SG249 logs $SPEED_LIMITS");
    assert!(s[0] > 0.05 && s[0] < s[1] && s[1] < 1.0, "{s:?}");
    let (d, a) = (p.d_tgt_m.unwrap(), p.d_abort_m.unwrap());
    // SG249 dived 700-990 m (tests/data/README.md).
    assert!(
        (700.0..=1000.0).contains(&d) && a > d,
        "D_TGT {d}, D_ABORT {a}"
    );
    let (t, m) = (p.t_dive_min.unwrap(), p.t_mission_min.unwrap());
    assert!(t > 60.0 && t <= m, "T_DIVE {t}, T_MISSION {m}");
    assert!(p.glide_slope_deg.is_some() && p.max_buoy_cc.is_some());
    // $PITCH_GAIN 16 deg/cm (sg249_dives.csv's log_PITCH_GAIN) about
    // $C_PITCH 2350.
    assert_eq!(p.pitch_gain_deg_per_cm, Some(16.0));
    let (down, up) = glider_plan::logs::envelope::pitch_limits_deg(&p).unwrap();
    assert!(down > 0.0 && up > 0.0);
}

#[test]
fn from_seaglider_fills_the_envelope_and_caps_ballast_at_max_buoy() {
    let d = shared_data().join("seaglider-sg561");
    let out = std::env::temp_dir().join(format!("env-sg561-{}.json", std::process::id()));
    let o = run(&[
        "vehicle",
        "from-seaglider",
        d.join("sg_calib_constants.m").to_str().unwrap(),
        "--log",
        d.join("nc/p5610009.nc").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Vehicle = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let _ = std::fs::remove_file(&out);
    let e = &v.envelope;
    assert_eq!(e.horizontal_speed_mps, Some([0.173, 0.26]));
    assert_eq!(e.gamma_deg.unwrap()[1], 30.0);
    assert_eq!(e.max_dive_time_s, Some(18_000.0));
    assert_eq!(e.max_surfacing_interval_s, Some(21_000.0));
    assert_eq!(e.max_dive_depth_m, Some(900.0));
    assert_eq!(e.abort_depth_m, Some(1020.0));
    // 150 cc below $C_VBD plus the neutral point at the surface (measured
    // -13.7 cc on SG561's dive 9) at the constants' rho0 1028.025 kg/m^3.
    let cap = v.limits.ballast_max_kg;
    assert!(cap > 120e-6 * 1028.025 && cap < 150e-6 * 1028.025, "{cap}");
    let err = format!("{}{}", stdout(&o), stderr(&o));
    assert!(
        err.contains("$SPEED_LIMITS") && err.contains("$MAX_BUOY"),
        "{err}"
    );
    assert!(
        err.contains("envelope bounds defaulted") && err.contains("envelope.pitch_deg"),
        "{err}"
    );
}

/// The Norwegian Sea mission's plan, as plan.json.
fn norwegian_plan() -> serde_json::Value {
    let m = repo().join("missions/norwegian-sea-seaglider.json");
    let o = run(&["optimize", m.to_str().unwrap(), "--json", "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&stdout(&o)).unwrap()
}

#[test]
fn norwegian_sea_plan_keeps_sg561s_envelope_and_flies_like_it() {
    let plan = norwegian_plan();
    assert_eq!(plan["status"], "optimal");
    let v = Vehicle::builtin("seaglider").unwrap();
    let e = &v.envelope;
    for leg in plan["legs"].as_array().unwrap() {
        let cycle_s = leg["cycle_time_s"].as_f64().unwrap();
        // T_MISSION 350 min with the 900 s surface time; T_DIVE 300 min.
        assert!(cycle_s <= 21_000.0 + 1e-6, "{cycle_s}");
        assert!(cycle_s - 900.0 <= 18_000.0 * (1.0 + 1e-9), "{cycle_s}");
        assert!(leg["depth_m"].as_f64().unwrap() <= 900.0);
        for ph in ["descent", "ascent"] {
            let p = &leg[ph];
            let v_r = p["speed_mps"].as_f64().unwrap();
            let g = p["gamma_deg"].as_f64().unwrap().abs();
            let u = v_r * g.to_radians().cos();
            let [ulo, uhi] = e.horizontal_speed_mps.unwrap();
            assert!(
                u >= ulo * (1.0 - 1e-9) && u <= uhi * (1.0 + 1e-9),
                "{ph} u {u}"
            );
            // Where SG561 flies: 15-30 deg glides, 0.17-0.3 m/s, 3-6 h dives
            // (the 21-29 deg, 0.25-0.36 m/s, 3-5 h dives are the
            // pilot's settings over every dive; the plan may go flatter
            // and slower where the energy says so, but not to 0.4 deg).
            assert!((15.0..=30.0).contains(&g), "{ph} gamma {g}");
            assert!((0.17..=0.3).contains(&v_r), "{ph} speed {v_r}");
            let pitch = p["pitch_deg"].as_f64().unwrap().abs();
            assert!((10.0..=45.0).contains(&pitch), "{ph} pitch {pitch}");
            assert!(p["vertical_speed_mps"].as_f64().unwrap() >= 0.05);
            let kept = &p["margins_kept"]["envelope"];
            for k in [
                "horizontal_speed_mps",
                "gamma_deg",
                "pitch_deg",
                "dive_time_s",
            ] {
                assert!(kept[k].as_f64().unwrap() >= -1e-6, "{ph} {k} {kept}");
            }
        }
        let hours = cycle_s / 3600.0;
        assert!((3.0..=6.0).contains(&hours), "{hours} h per dive");
    }
}

#[test]
fn table_names_each_legs_binding_constraint_and_km_per_day() {
    let m = repo().join("missions/norwegian-sea-seaglider.json");
    let o = run(&["optimize", m.to_str().unwrap()]);
    let t = stdout(&o);
    assert!(
        t.contains("km/d") && t.contains("h/dive") && t.contains("binding"),
        "{t}"
    );
    // Every leg of this plan is held by SG561's T_DIVE (5 h).
    let legs: Vec<&str> = t.lines().filter(|l| l.contains('→')).collect();
    assert_eq!(legs.len(), 4);
    for l in legs {
        assert!(l.contains(" 5.25"), "5 h dive + 900 s surface: {l}");
    }
    let held: Vec<&str> = t
        .lines()
        .skip_while(|l| *l != "binding:")
        .skip(1)
        .take_while(|l| l.starts_with("  leg "))
        .collect();
    assert_eq!(held.len(), 4, "{t}");
    for l in held {
        assert!(l.contains("dive time"), "{l}");
    }
}

fn one_leg() -> Leg {
    Leg::straight(10_000.0, LocalCurrent::Uniform(Current::default()), 1000.0).unwrap()
}

#[test]
fn a_setting_outside_the_envelope_is_a_named_violation() {
    let v = Vehicle::builtin("seaglider").unwrap();
    let ecm = Ecm::new(&v).unwrap();
    let cond = CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 900.0,
        t_com_s: 420.0,
    };
    // The plan: 0.113 m/s at 15 deg to 900 m: below $SPEED_LIMITS'
    // 0.173 m/s, and 2 x 900 / (0.113 sin 15 deg) = 61,500 s > T_DIVE.
    let s = CycleSetting::symmetric(0.113, 15.0, 900.0);
    let Err(LegInfeasibility::Envelope(vs)) = fly_leg(&ecm, &one_leg(), &s, &cond) else {
        panic!("outside the envelope must be refused");
    };
    let limits: Vec<EnvelopeLimit> = vs.iter().map(|v| v.limit).collect();
    assert!(
        limits.contains(&EnvelopeLimit::HorizontalSpeedMin),
        "{vs:?}"
    );
    assert!(limits.contains(&EnvelopeLimit::DiveTime), "{vs:?}");
    let dive = vs
        .iter()
        .find(|v| v.limit == EnvelopeLimit::DiveTime)
        .unwrap();
    let w = 0.113 * 15f64.to_radians().sin();
    assert!((dive.value - 2.0 * 900.0 / w).abs() < 1e-6 * dive.value);
    assert_eq!(dive.bound, 18_000.0);
    let msg = LegInfeasibility::Envelope(vs).to_string();
    assert!(msg.contains("envelope.horizontal_speed_mps min"), "{msg}");
    // Inside: 0.28 m/s at 25 deg to 900 m flies.
    let ok = CycleSetting::symmetric(0.28, 25.0, 900.0);
    let f = fly_leg(&ecm, &one_leg(), &ok, &cond).unwrap();
    let kept = f.margins_kept[0].unwrap().envelope.unwrap();
    let u = 0.28 * 25f64.to_radians().cos();
    assert!((kept.horizontal_speed_mps.unwrap() - (0.26 - u).min(u - 0.173)).abs() < 1e-12);
}

#[test]
fn a_mission_envelope_tightens_the_vehicles() {
    let v = Envelope {
        horizontal_speed_mps: Some([0.173, 0.26]),
        max_dive_depth_m: Some(900.0),
        ..Envelope::default()
    };
    let m = Envelope {
        horizontal_speed_mps: Some([0.2, 0.3]),
        max_dive_depth_m: Some(500.0),
        max_dive_time_s: Some(3600.0),
        ..Envelope::default()
    };
    let t = v.tightened_by(&m);
    assert_eq!(t.horizontal_speed_mps, Some([0.2, 0.26]));
    assert_eq!(t.max_dive_depth_m, Some(500.0));
    assert_eq!(t.max_dive_time_s, Some(3600.0));
}

/// The Norwegian Sea mission with `envelope` put in, written to a file.
fn mission_with(envelope: &str, tag: &str) -> std::path::PathBuf {
    let src = repo().join("missions/norwegian-sea-seaglider.json");
    let text = std::fs::read_to_string(&src).unwrap();
    let text = text.replacen(
        "\"objective\"",
        &format!("\"envelope\": {envelope},\n  \"objective\""),
        1,
    );
    let text = text.replace("../vehicles/seaglider.json", "seaglider");
    let p = std::env::temp_dir().join(format!("env-{tag}-{}.json", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_mission_envelope_is_obeyed() {
    let p = mission_with(
        "{\"max_dive_depth_m\": 400, \"max_dive_time_s\": 7200}",
        "tight",
    );
    let o = run(&["optimize", p.to_str().unwrap(), "--json", "-q"]);
    let _ = std::fs::remove_file(&p);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for leg in plan["legs"].as_array().unwrap() {
        assert!(leg["depth_m"].as_f64().unwrap() <= 400.0);
        assert!(leg["cycle_time_s"].as_f64().unwrap() - 900.0 <= 7200.0 * (1.0 + 1e-9));
    }
}

#[test]
fn bad_envelope_fields_exit_2_naming_the_field() {
    for (env, field) in [
        ("{\"max_dive_time_s\": 1}", "envelope.max_dive_time_s"),
        ("{\"gamma_deg\": [30, 10]}", "envelope.gamma_deg"),
        (
            "{\"horizontal_speed_mps\": [0.1, 9]}",
            "envelope.horizontal_speed_mps",
        ),
        (
            "{\"max_dive_depth_m\": 800, \"abort_depth_m\": 700}",
            "envelope.max_dive_depth_m",
        ),
        (
            "{\"min_vertical_speed_mps\": -0.1}",
            "envelope.min_vertical_speed_mps",
        ),
        ("{\"pitch\": 20}", "pitch"),
    ] {
        let p = mission_with(env, "bad");
        let o = run(&["optimize", p.to_str().unwrap()]);
        let _ = std::fs::remove_file(&p);
        assert_eq!(o.status.code(), Some(2), "{env}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{env}: {}", stderr(&o));
    }
}

#[test]
fn every_envelope_number_has_a_physical_range() {
    let open = glider_plan::model::ranges::unbounded_numbers::<Envelope>();
    assert!(open.is_empty(), "{open:?}");
    assert!(Path::new(&repo().join("docs/envelope.md")).exists());
}

/// Every decoded comet dbd file (`slocum-comet/raw`).
fn comet_dbd() -> Vec<glider_plan::io::logs::dbd::DbdFile> {
    let raw = shared_data().join("slocum-comet/raw");
    let mut paths: Vec<_> = std::fs::read_dir(&raw)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "dbd"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| glider_plan::io::logs::dbd::DbdFile::read(p, std::slice::from_ref(&raw)).unwrap())
        .collect()
}

#[test]
fn comet_envelope_is_read_from_its_own_dbd_files() {
    use glider_plan::io::logs::slocum::{envelope_sensors, slocum_envelope_from_dbd};
    let files = comet_dbd();
    let refs: Vec<_> = files.iter().collect();
    let d = Vehicle::builtin("slocum-g2").unwrap().envelope;
    let r = slocum_envelope_from_dbd(&refs, &d, "comet dbd");
    assert!(r.envelope.validate().is_ok());
    // comet dived to a commanded 40 m (c_dive_target_depth, every one of
    // its 19 values) in ~42 m of water; it aborts past 102 m
    // (f_max_working_depth); its pump moves 233 cc (x_ballast_pumped_max).
    assert_eq!(r.envelope.max_dive_depth_m, Some(40.0));
    assert_eq!(r.envelope.abort_depth_m, Some(102.0));
    assert_eq!(r.ballast_max_cc, Some(233.0));
    let fields: Vec<&str> = r.sources.iter().map(|s| s.field).collect();
    assert_eq!(fields, ["max_dive_depth_m", "abort_depth_m"]);
    // Its battery's 1.425 in of travel at -1.2565 rad/in about 0.055 in
    // pitches 98.6 and 106.6 deg at the ends: past the 35 deg default (the
    // linear calibration holds near level; the end stops never bind).
    let (a, b) =
        glider_plan::logs::slocum_envelope::slocum_pitch_limits_deg(&envelope_sensors(&refs))
            .unwrap();
    assert!(
        (a - 98.63).abs() < 0.01 && (b - 106.55).abs() < 0.01,
        "{a} {b}"
    );
    assert_eq!(r.envelope.pitch_deg, d.pitch_deg);
    let notes = r.notes.join("\n");
    assert!(
        notes.contains("not binding") && notes.contains("24.6 to 24.6 deg"),
        "{notes}"
    );
    assert!(
        notes.contains("defaulted") && notes.contains("envelope.gamma_deg"),
        "{notes}"
    );
}

//! Validation and calibration on dives the model itself flew: the answers
//! are known exactly.

use glider_plan::logs::calibrate::{FitDive, FitSource};
use glider_plan::logs::validate::{SpeedMode, model_energy_j};
use glider_plan::logs::{
    CalibrationOptions, DeviceLog, Dive, Fix, GlideAngleSource, MeasuredEnergy, PumpMove, Sample,
    calibrate, estimate_dac, flown_dive,
};
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, PhaseSetting, Vehicle};

use crate::common::repo;

fn seaglider() -> Vehicle {
    glider_plan::io::load_vehicle(
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        None,
    )
    .unwrap()
}

/// A V-shaped dive to `z` m: down at `w1` m/s with gliding angle -`g1`,
/// up at `w2` with +`g2` (in the log), one record per 10 s, `surface_s`
/// of surface time in the energy interval.
fn dive(id: u32, z: f64, w1: f64, g1: f64, w2: f64, g2: f64, surface_s: f64) -> Dive {
    let (t1, t2) = (z / w1, z / w2);
    let n1 = (t1 / 10.0).round() as usize;
    let n2 = (t2 / 10.0).round() as usize;
    let (t1, t2) = (n1 as f64 * 10.0, n2 as f64 * 10.0);
    let mut samples = Vec::new();
    for i in 0..=(n1 + n2) {
        let t = i as f64 * 10.0;
        let (depth, g) = if i <= n1 {
            (z * t / t1, -g1)
        } else {
            (z * (1.0 - (t - t1) / t2), g2)
        };
        samples.push(Sample {
            time_s: t,
            depth_m: depth,
            pitch_deg: g,
            heading_deg: 0.0,
            glide_angle_deg: Some(g),
        });
    }
    let start = Fix {
        time_s: -60.0,
        lat_deg: 47.0,
        lon_deg: -125.0,
    };
    Dive {
        id,
        source: "synthetic".into(),
        samples,
        start_fix: start,
        end_fix: Fix {
            time_s: t1 + t2 + 60.0,
            ..start
        },
        energy: Some(MeasuredEnergy {
            energy_j: f64::NAN,
            span_s: t1 + t2 + surface_s,
        }),
        own_dac: None,
        own_dac_qc: None,
        first_fix_time_s: None,
        comms_time_s: 0.0,
        devices: None,
    }
}

fn dives() -> Vec<Dive> {
    (0..9)
        .map(|k| {
            let f = k as f64;
            dive(
                k + 1,
                100.0 + 110.0 * f,
                0.08 + 0.004 * f,
                18.0 + f,
                0.09 + 0.003 * (8.0 - f),
                20.0 + 0.5 * f,
                300.0 + 150.0 * ((k * 5) % 9) as f64,
            )
        })
        .collect()
}

#[test]
fn the_model_flown_as_logged_gives_the_cycle_energy() {
    let v = seaglider();
    let ecm = Ecm::new(&v).unwrap();
    let mut d = dive(1, 500.0, 0.1, 20.0, 0.1, 22.0, 900.0);
    let est = estimate_dac(&d, &GlideAngleSource::default())
        .unwrap()
        .unwrap();
    // Surface where dead reckoning says: no current.
    let (lat, lon) = glider_plan::logs::geo::offset(&d.start_fix, est.dr_north_m, est.dr_east_m);
    d.end_fix = Fix {
        lat_deg: lat,
        lon_deg: lon,
        ..d.end_fix
    };
    let est = estimate_dac(&d, &GlideAngleSource::default())
        .unwrap()
        .unwrap();
    assert!(
        est.dac.north_mps.abs() < 1e-6 && est.dac.east_mps.abs() < 1e-9,
        "{:?}",
        est.dac
    );
    let f = flown_dive(&d, &est).unwrap();
    assert_eq!(f.cycles.len(), 1);
    let c = f.cycles[0];
    assert!((c.depth_m - 500.0).abs() < 1e-9 && (c.descent.gamma_abs_deg - 20.0).abs() < 1e-9);
    // The same cycle straight through the model: V_r = w / sin(gamma).
    let s = CycleSetting {
        descent: PhaseSetting::from_deg(0.1 / 20f64.to_radians().sin(), 20.0),
        ascent: PhaseSetting::from_deg(0.1 / 22f64.to_radians().sin(), 22.0),
        depth_m: 500.0,
    };
    let r = ecm.evaluate(
        &s,
        &CycleConditions {
            current_down_mps: 0.0,
            t_add_s: 900.0,
            t_com_s: 0.0,
        },
    );
    let e = model_energy_j(&ecm, &f, SpeedMode::Water).unwrap();
    assert!((e - r.energy.unwrap().total).abs() < 1e-9 * e, "{e}");
    // No current: the ground speed is the water speed.
    let g = model_energy_j(&ecm, &f, SpeedMode::Ground).unwrap();
    assert!((g - e).abs() < 1e-6 * e, "{g} {e}");
    // The model's times are the flown ones.
    assert!((r.times.navigation.unwrap() - 10000.0).abs() < 1e-6);
}

#[test]
fn calibration_recovers_the_coefficients_the_dives_were_made_with() {
    let start = seaglider();
    let mut truth = start.clone();
    truth.power.control_power_w = 0.55;
    truth.power.pump_power.intercept_w = 21.0;
    truth.power.pump_power.slope_w_per_m = 0.031;
    let ecm = Ecm::new(&truth).unwrap();
    let mut ds = dives();
    let src = GlideAngleSource::default();
    let mut flown = Vec::new();
    for d in &mut ds {
        let est = estimate_dac(d, &src).unwrap().unwrap();
        let f = flown_dive(d, &est).unwrap();
        d.energy.as_mut().unwrap().energy_j = model_energy_j(&ecm, &f, SpeedMode::Water).unwrap();
        flown.push(f);
    }
    let fit: Vec<FitDive> = ds
        .iter()
        .zip(flown)
        .map(|(d, f)| FitDive {
            dive: d,
            flown: f,
            pitch_move_gamma_deg: Vec::new(),
        })
        .collect();
    // Everything but P_c and the pump power line held at the true values.
    let hold = |p: &str, v: f64| (p.to_string(), v, v);
    let p = &start.power;
    let opts = CalibrationOptions {
        bounds: vec![
            hold("power.comms_power_w", p.comms_power_w),
            hold("sensors[0].power_w", start.sensors[0].power_w),
            hold("sensors[1].power_w", start.sensors[1].power_w),
            hold("power.valve_power_w", p.valve_power_w),
            hold(
                "power.pitch_motor_power.intercept_w",
                p.pitch_motor_power.intercept_w,
            ),
            hold(
                "power.pitch_motor_power.slope_w_per_deg",
                p.pitch_motor_power.slope_w_per_deg,
            ),
        ],
        prior_weight: 0.0,
        folds: 3,
        use_devices: true,
        train_dives: None,
        pump_deep: true,
    };
    let r = calibrate(&start, &fit, &opts).unwrap();
    assert!(r.status.is_solved(), "{}", r.status);
    let f = &r.vehicle.power;
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(rel(f.control_power_w, 0.55) < 1e-4, "{}", f.control_power_w);
    assert!(
        rel(f.pump_power.intercept_w, 21.0) < 1e-4,
        "{}",
        f.pump_power.intercept_w
    );
    assert!(
        rel(f.pump_power.slope_w_per_m, 0.031) < 1e-3,
        "{}",
        f.pump_power.slope_w_per_m
    );
    assert!(r.params.iter().all(|p| p.source == FitSource::Totals));
    assert!(
        r.prior_mape_pct > 5.0 && r.held_out_mape_pct < 1e-3,
        "{} {}",
        r.prior_mape_pct,
        r.held_out_mape_pct
    );
    assert_eq!(r.held_out.len(), 9);
}

#[test]
fn pump_lines_come_from_the_move_records() {
    let start = seaglider();
    let mut ds = dives();
    // Moves on a known line: P = 12 + 0.02 z W, q = 1.4e-6 - 2e-10 z m^3/s,
    // and a bleed at 8 cc/s and 0.5 W.
    for d in &mut ds {
        let z = d.samples.iter().map(|s| s.depth_m).fold(0.0, f64::max);
        let q = 1.4e-6 - 2e-10 * z;
        d.energy.as_mut().unwrap().energy_j = 10_000.0;
        d.devices = Some(DeviceLog {
            devices: Vec::new(),
            pump_moves: vec![
                PumpMove {
                    depth_m: z,
                    duration_s: 100.0,
                    volume_m3: 100.0 * q,
                    power_w: 12.0 + 0.02 * z,
                },
                PumpMove {
                    depth_m: 0.0,
                    duration_s: 30.0,
                    volume_m3: -240e-6,
                    power_w: 0.5,
                },
            ],
            pitch_moves: Vec::new(),
        });
    }
    let src = GlideAngleSource::default();
    let fit: Vec<FitDive> = ds
        .iter()
        .map(|d| FitDive {
            dive: d,
            flown: flown_dive(d, &estimate_dac(d, &src).unwrap().unwrap()).unwrap(),
            pitch_move_gamma_deg: Vec::new(),
        })
        .collect();
    let r = calibrate(&start, &fit, &CalibrationOptions::default()).unwrap();
    assert!(r.status.is_solved(), "{}", r.status);
    let p = &r.vehicle.power;
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    // The tiny ridge that keeps the slopes defined costs well under 1e-3.
    assert!(
        rel(p.pump_power.intercept_w, 12.0) < 1e-3,
        "{:?}",
        p.pump_power
    );
    assert!(
        rel(p.pump_power.slope_w_per_m, 0.02) < 1e-3,
        "{:?}",
        p.pump_power
    );
    assert!(
        rel(p.pump_flow.intercept_m3_per_s, 1.4e-6) < 1e-3,
        "{:?}",
        p.pump_flow
    );
    assert!(
        rel(p.pump_flow.slope_m3_per_s_per_m, -2e-10) < 1e-2,
        "{:?}",
        p.pump_flow
    );
    assert!(rel(p.valve_flow_m3_per_s, 8e-6) < 1e-6 && rel(p.valve_power_w, 0.5) < 1e-6);
    let src_of = |path: &str| r.params.iter().find(|p| p.path == path).unwrap().source;
    assert_eq!(src_of("power.pump_power.intercept_w"), FitSource::Devices);
    assert_eq!(src_of("power.control_power_w"), FitSource::Totals);
}

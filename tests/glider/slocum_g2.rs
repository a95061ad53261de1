//! The built-in `slocum-g2` vehicle: its pump, valve and pitch-motor lines
//! are refitted here from the comet's own binary logs (the fit
//! docs/vehicles.md shows), and it validates the comet logs.

use glider_plan::io::logs::dbd::{DbdFile, merge_by_time, merged_values};
use glider_plan::model::Vehicle;

use crate::common::*;

const SENSORS: [&str; 9] = [
    "m_depth",
    "m_ballast_pumped",
    "m_is_ballast_pump_moving",
    "m_battpos",
    "m_is_battpos_moving",
    "m_pitch_energy",
    "m_coulomb_amphr",
    "m_battery",
    "m_ballast_pumped_energy",
];

/// One record with every sensor carried forward from its last update.
struct Row {
    t: f64,
    v: [f64; SENSORS.len()],
}

fn rows(file: &std::path::Path) -> Vec<Row> {
    let d = DbdFile::read(file, &[]).unwrap();
    let m = merge_by_time(&[&d]).unwrap();
    let vals = merged_values(&[&d], &m, &SENSORS);
    let mut last = [f64::NAN; SENSORS.len()];
    m.iter()
        .zip(vals)
        .map(|(r, v)| {
            for (l, x) in last.iter_mut().zip(v) {
                if let Some(x) = x {
                    *l = x;
                }
            }
            Row {
                t: r.time_s,
                v: last,
            }
        })
        .collect()
}

/// A run of records with a "moving" flag set: from the first flagged record
/// to the first unflagged one (an unbiased duration at any sampling phase).
#[derive(Debug, Clone, Copy)]
struct Move {
    /// Record times before and after the move, s.
    window: (f64, f64),
    depth_m: f64,
    duration_s: f64,
    /// Change of the moved quantity (cc of ballast, inches of battery).
    change: f64,
    /// Battery energy over the move above the draw before it, J.
    excess_j: f64,
    /// Increase of `m_pitch_energy` over the move, J.
    pitch_j: f64,
    /// `m_ballast_pumped_energy` written after the move, J.
    pumped_j: f64,
}

fn moves(rows: &[Row], flag: usize, what: usize) -> Vec<Move> {
    let mut out = Vec::new();
    let mut k = 1;
    while k < rows.len() {
        if rows[k].v[flag] == 1.0 && rows[k - 1].v[flag] == 0.0 {
            let j = (k..rows.len()).find(|&j| rows[j].v[flag] == 0.0);
            let Some(j) = j else { break };
            let (a, b) = (&rows[k - 1], &rows[j]);
            // The draw over the minute before the move.
            let m = (0..k).rev().find(|&m| a.t - rows[m].t >= 60.0).unwrap_or(0);
            let base_ah_per_s = (a.v[6] - rows[m].v[6]) / (a.t - rows[m].t);
            let ah = b.v[6] - a.v[6] - base_ah_per_s * (b.t - a.t);
            out.push(Move {
                window: (a.t, b.t),
                depth_m: a.v[0],
                duration_s: b.t - rows[k].t,
                change: b.v[what] - a.v[what],
                excess_j: ah * 3600.0 * a.v[7],
                pitch_j: b.v[5] - a.v[5],
                pumped_j: b.v[8],
            });
            k = j;
        }
        k += 1;
    }
    out
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

/// The comet's moves over all ten segments.
struct Comet {
    /// Pump-out moves (at depth).
    out: Vec<Move>,
    /// Draw-in moves (at the surface).
    inn: Vec<Move>,
    /// Battery (pitch) moves.
    pitch: Vec<Move>,
    /// Per segment: (battery energy J, of it in ballast and pitch moves J,
    /// span s, deepest m).
    segments: Vec<(f64, f64, f64, f64)>,
}

fn comet_moves() -> Comet {
    let dir = shared_data().join("slocum-comet/raw");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "dbd"))
        .collect();
    files.sort();
    let (mut out, mut inn, mut pitch) = (Vec::new(), Vec::new(), Vec::new());
    let mut segments = Vec::new();
    for f in files {
        let r = rows(&f);
        let ballast = moves(&r, 2, 1);
        let batt = moves(&r, 4, 3);
        let (a, b) = (&r[0], &r[r.len() - 1]);
        // m_battery is written now and then: the segment's last reading.
        let volts = b.v[7];
        // The excess over the ballast moves (with the battery moves during
        // them) and the pitch energy of battery moves on their own.
        let alone = |m: &&Move| {
            !ballast
                .iter()
                .any(|b| m.window.0 < b.window.1 && b.window.0 < m.window.1)
        };
        let moved = ballast.iter().map(|m| m.excess_j).sum::<f64>()
            + batt.iter().filter(alone).map(|m| m.pitch_j).sum::<f64>();
        let deepest = r.iter().map(|x| x.v[0]).fold(0.0, f64::max);
        segments.push((
            (b.v[6] - a.v[6]) * 3600.0 * volts,
            moved,
            b.t - a.t,
            deepest,
        ));
        for m in ballast {
            // A move whose pitch overlap is unknown (m_pitch_energy not yet
            // written in this file) cannot be split.
            if m.pitch_j.is_finite() {
                if m.change > 0.0 { &mut out } else { &mut inn }.push(m);
            }
        }
        pitch.extend(batt.into_iter().filter(|m| m.pitch_j.is_finite()));
    }
    Comet {
        out,
        inn,
        pitch,
        segments,
    }
}

/// The fitted lines: (pump W at the surface, W/m, pump m^3/s, valve W,
/// valve m^3/s, pitch W, pitch m/s, hydraulic efficiency at depth, mean
/// pump depth m, hotel W while diving, W at the surface).
pub(super) fn fit() -> [f64; 11] {
    let Comet {
        out,
        inn,
        pitch,
        segments,
    } = comet_moves();
    eprintln!(
        "moves: {} out, {} in, {} pitch",
        out.len(),
        inn.len(),
        pitch.len()
    );
    assert!(out.len() >= 15 && inn.len() >= 10);
    assert!(pitch.len() >= 36, "{}", pitch.len());
    // Electrical energy of a ballast move: the battery's excess less the
    // pitch motor's own energy over the same window.
    let elec = |m: &Move| m.excess_j - m.pitch_j;
    let p_out = median(out.iter().map(|m| elec(m) / m.duration_s).collect());
    let q_out = median(out.iter().map(|m| m.change * 1e-6 / m.duration_s).collect());
    let z_out = median(out.iter().map(|m| m.depth_m).collect());
    let p_in = median(inn.iter().map(|m| elec(m) / m.duration_s).collect());
    let q_in = median(
        inn.iter()
            .map(|m| -m.change * 1e-6 / m.duration_s)
            .collect(),
    );
    // m_ballast_pumped_energy is the hydraulic work p dV, not the battery's.
    let eta = median(out.iter().map(|m| m.pumped_j / elec(m)).collect());
    let p_pitch = pitch.iter().map(|m| m.pitch_j).sum::<f64>()
        / pitch.iter().map(|m| m.duration_s).sum::<f64>();
    let v_pitch = pitch.iter().map(|m| m.change.abs() * 0.0254).sum::<f64>()
        / pitch.iter().map(|m| m.duration_s).sum::<f64>();
    // The pump line through the surface draw-in and the pump-out at depth.
    let slope = (p_out - p_in) / z_out;
    // What the moves leave of the counters: the hotel load of the diving
    // segments, the draw of the surface-only ones.
    type Seg = (f64, f64, f64, f64);
    let (dive, surf): (Vec<&Seg>, Vec<&Seg>) = segments.iter().partition(|s| s.3 > 2.0);
    let hotel = dive.iter().map(|s| s.0 - s.1).sum::<f64>() / dive.iter().map(|s| s.2).sum::<f64>();
    let surface =
        surf.iter().map(|s| s.0 - s.1).sum::<f64>() / surf.iter().map(|s| s.2).sum::<f64>();
    [
        p_in, slope, q_out, p_in, q_in, p_pitch, v_pitch, eta, z_out, hotel, surface,
    ]
}

#[test]
fn slocum_g2_powers_are_the_comet_logs_fit() {
    let f = fit();
    eprintln!("comet fit: {f:?}");
    let v = Vehicle::builtin("slocum-g2").unwrap();
    v.validate().unwrap();
    // The stall limit is the one its lift and drag imply (docs/margins.md):
    // sqrt(7.69 / 537.75) rad / 1.69 = 4.05 deg, rounded down.
    let d = v.derived_max_attack_deg();
    assert_eq!(v.limits.max_attack_deg, Some(4.0));
    assert!(
        (d - (7.69f64 / 537.75).sqrt().to_degrees() / 1.69).abs() < 1e-9 && d < 4.1,
        "{d}"
    );
    let p = &v.power;
    let close = |a: f64, b: f64, what: &str| {
        assert!(rel(a, b) < 0.01, "{what}: file {a}, fit {b}");
    };
    close(p.pump_power.intercept_w, f[0], "pump intercept");
    close(p.pump_power.slope_w_per_m, f[1], "pump slope");
    close(p.pump_flow.intercept_m3_per_s, f[2], "pump flow");
    assert_eq!(p.pump_flow.slope_m3_per_s_per_m, 0.0);
    close(p.valve_power_w, f[3], "valve power");
    close(p.valve_flow_m3_per_s, f[4], "valve flow");
    close(p.pitch_motor_power.intercept_w, f[5], "pitch power");
    close(p.pitch_mass_speed_mps, f[6], "pitch speed");
    close(p.control_power_w, f[9], "hotel");
    close(p.comms_power_w, f[10], "surface");
    // Physical sense: the pump turns about half its power into p dV at
    // 40 m, which is what m_ballast_pumped_energy records.
    assert!(f[7] > 0.4 && f[7] < 0.7, "efficiency {}", f[7]);
    assert!((f[8] - 40.3).abs() < 0.5, "{}", f[8]);
}

#[test]
fn slocum_g2_validates_the_comet_from_raw_files_and_csv() {
    for logs in ["slocum-comet/raw", "slocum-comet"] {
        let p = shared_data().join(logs);
        let o = run(&["validate", p.to_str().unwrap(), "--vehicle", "slocum-g2"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let out = stdout(&o);
        // docs/validation.md: 3.87 % with the DAC, 27.59 % without.
        let with = number_after(&out, "MAPE with DAC");
        let without = number_after(&out, "without DAC");
        assert!((with - 3.87).abs() < 0.006, "{logs}: {with}");
        assert!((without - 27.59).abs() < 0.006, "{logs}: {without}");
        assert!(
            out.contains("6 dives") && out.contains("Slocum G2"),
            "{out}"
        );
    }
    // The steady glide at the comet's pitch: alpha about 2.7 deg at 26 deg,
    // as Merckelbach et al.'s model gives (2.8 deg at 23 deg pitch).
    let o = run(&[
        "evaluate",
        "--speed",
        "0.3",
        "--gamma",
        "26",
        "--depth",
        "40",
        "--vehicle",
        "slocum-g2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let alpha = number_after(&stdout(&o), "alpha");
    assert!((alpha - 2.70).abs() < 0.02, "{alpha}");
}

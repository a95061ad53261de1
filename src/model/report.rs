//! A cycle result as a document, in the units people read (degrees, mL):
//! the one type of `evaluate --json`, `batch` rows and the sweep and
//! simulation outputs, beside the result it reports (as `plan::doc` is
//! the plan's). No files here: the writers in `io` serialize it.

use serde::Serialize;

use super::{CycleLanes, CycleResult, LANES, Limit, PhaseGlide, PhaseLanes, Violation};

/// One violation as written out.
#[derive(Debug, Clone, Serialize)]
pub struct ViolationReport {
    /// Limit name (`ballast`, `r_p1_max`, ...).
    pub limit: &'static str,
    /// Value reached, in `unit`.
    pub value: f64,
    /// Bound, in `unit`.
    pub bound: f64,
    /// Unit of value and bound.
    pub unit: &'static str,
    /// A sentence for people.
    pub message: String,
}

impl From<&Violation> for ViolationReport {
    fn from(v: &Violation) -> Self {
        Self {
            limit: v.limit.name(),
            value: v.value,
            bound: v.bound,
            unit: v.limit.unit(),
            message: v.to_string(),
        }
    }
}

/// One phase as written out.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseReport {
    /// Final speed through the water, m/s.
    pub speed_mps: f64,
    /// Signed glide angle, degrees (descent negative).
    pub gamma_deg: f64,
    /// Attack angle, degrees.
    pub alpha_deg: Option<f64>,
    /// Pitch angle, degrees, nose up positive.
    pub pitch_deg: Option<f64>,
    /// Ballast m_b, kg (positive heavy).
    pub ballast_kg: Option<f64>,
    /// Oil in the external bladder relative to neutral, mL (positive buoyant).
    pub oil_ml: Option<f64>,
    /// Battery position r_p1, m.
    pub r_p1_m: Option<f64>,
    /// Vertical speed toward the phase's end, m/s.
    pub vertical_speed_mps: f64,
    /// Within every limit.
    pub feasible: bool,
    /// Limits broken.
    pub violations: Vec<ViolationReport>,
}

/// The numbers of a [`PhaseReport`], in its field order.
#[inline]
fn phase_numbers(p: &PhaseGlide) -> [Option<f64>; 8] {
    let s = p.steady.as_ref();
    [
        Some(p.speed_mps),
        Some(p.gamma_rad.to_degrees()),
        s.map(|s| s.alpha_rad.to_degrees()),
        s.map(|s| s.pitch_rad.to_degrees()),
        s.map(|s| s.ballast_kg),
        s.map(|s| -s.ballast_kg / s.density_kg_per_m3 * 1e6),
        s.map(|s| s.r_p1_m),
        Some(p.vertical_speed_mps),
    ]
}

impl From<&PhaseGlide> for PhaseReport {
    fn from(p: &PhaseGlide) -> Self {
        let [_, _, alpha, pitch, ballast, oil, r_p1, _] = phase_numbers(p);
        Self {
            speed_mps: p.speed_mps,
            gamma_deg: p.gamma_rad.to_degrees(),
            alpha_deg: alpha,
            pitch_deg: pitch,
            ballast_kg: ballast,
            oil_ml: oil,
            r_p1_m: r_p1,
            vertical_speed_mps: p.vertical_speed_mps,
            feasible: p.feasible(),
            violations: p.violations.as_slice().iter().map(Into::into).collect(),
        }
    }
}

/// The numbers of a [`CycleReport`] by JSON path, in its key order (the
/// violation lists and the feasibility flags aside): what column-wise
/// outputs such as the Python bindings' arrays are named by.
pub const CYCLE_NUMBERS: [&str; 28] = [
    "depth_m",
    "descent.speed_mps",
    "descent.gamma_deg",
    "descent.alpha_deg",
    "descent.pitch_deg",
    "descent.ballast_kg",
    "descent.oil_ml",
    "descent.r_p1_m",
    "descent.vertical_speed_mps",
    "ascent.speed_mps",
    "ascent.gamma_deg",
    "ascent.alpha_deg",
    "ascent.pitch_deg",
    "ascent.ballast_kg",
    "ascent.oil_ml",
    "ascent.r_p1_m",
    "ascent.vertical_speed_mps",
    "oil_volume_m3",
    "time_s.descent",
    "time_s.ascent",
    "time_s.navigation",
    "time_s.cycle",
    "energy_j.buoyancy",
    "energy_j.pitch",
    "energy_j.control",
    "energy_j.sensors",
    "energy_j.comms",
    "energy_j.total",
];

/// The feasibility flags of a [`CycleReport`] by JSON path.
pub const CYCLE_FLAGS: [&str; 3] = ["feasible", "descent.feasible", "ascent.feasible"];

/// The values at [`CYCLE_NUMBERS`] of the report of `r` for a dive to
/// `depth_m`, without building the report (no allocation); `None` where
/// the report has `null`.
#[inline]
pub fn cycle_numbers(r: &CycleResult, depth_m: f64) -> [Option<f64>; 28] {
    let d = phase_numbers(&r.descent);
    let a = phase_numbers(&r.ascent);
    let t = &r.times;
    let e = r.energy;
    [
        Some(depth_m),
        d[0],
        d[1],
        d[2],
        d[3],
        d[4],
        d[5],
        d[6],
        d[7],
        a[0],
        a[1],
        a[2],
        a[3],
        a[4],
        a[5],
        a[6],
        a[7],
        r.oil_volume_m3,
        t.descent,
        t.ascent,
        t.navigation,
        t.cycle,
        e.map(|e| e.buoyancy),
        e.map(|e| e.pitch),
        e.map(|e| e.control),
        e.map(|e| e.sensors),
        e.map(|e| e.comms),
        e.map(|e| e.total),
    ]
}

/// Column `k` of [`CYCLE_NUMBERS`] for the first `out.len()` lanes of a
/// block (NaN where the report has `null`): the same numbers as
/// [`cycle_numbers`] gives for each point, bit for bit, written a column
/// at a time.
#[inline]
pub fn lanes_number_column(l: &CycleLanes, k: usize, out: &mut [f64]) {
    let n = out.len();
    let phase = |p: &PhaseLanes, j: usize, out: &mut [f64]| match j {
        0 => out.copy_from_slice(&p.speed_mps[..n]),
        1 => out
            .iter_mut()
            .zip(&p.gamma_rad)
            .for_each(|(o, g)| *o = g.to_degrees()),
        2 => out
            .iter_mut()
            .zip(&p.alpha_rad)
            .for_each(|(o, a)| *o = a.to_degrees()),
        3 => out
            .iter_mut()
            .zip(&p.pitch_rad)
            .for_each(|(o, t)| *o = t.to_degrees()),
        4 => out.copy_from_slice(&p.ballast_kg[..n]),
        5 => out
            .iter_mut()
            .zip(p.ballast_kg.iter().zip(&p.density_kg_per_m3))
            .for_each(|(o, (m, rho))| *o = -m / rho * 1e6),
        6 => out.copy_from_slice(&p.r_p1_m[..n]),
        _ => out.copy_from_slice(&p.vertical_speed_mps[..n]),
    };
    let cycle: [&[f64; LANES]; 11] = [
        &l.oil_volume_m3,
        &l.descent.time_s,
        &l.ascent.time_s,
        &l.navigation_s,
        &l.cycle_s,
        &l.buoyancy_j,
        &l.pitch_j,
        &l.control_j,
        &l.sensors_j,
        &l.comms_j,
        &l.total_j,
    ];
    match k {
        0 => out.copy_from_slice(&l.depth_m[..n]),
        1..=8 => phase(&l.descent, k - 1, out),
        9..=16 => phase(&l.ascent, k - 9, out),
        _ => out.copy_from_slice(&cycle[k - 17][..n]),
    }
}

/// Flag `k` of a block's lanes: [`CYCLE_FLAGS`] (`k` < 3), then each
/// phase's violation of each [`Limit`] in [`Limit::ALL`] order (descent
/// first), as the Python bindings' `violations` dicts hold them.
#[inline]
pub fn lanes_flag_column(l: &CycleLanes, k: usize, out: &mut [bool]) {
    let nl = Limit::ALL.len();
    let (d, a) = (&l.descent.violations, &l.ascent.violations);
    let lanes = out.iter_mut().zip(d.iter().zip(a));
    match k {
        0 => lanes.for_each(|(o, (d, a))| *o = (d | a) == 0),
        1 => lanes.for_each(|(o, (d, _))| *o = *d == 0),
        2 => lanes.for_each(|(o, (_, a))| *o = *a == 0),
        _ => {
            let (phase, mask) = ((k - 3) / nl, 1u32 << ((k - 3) % nl));
            let bits = if phase == 0 { d } else { a };
            for (o, b) in out.iter_mut().zip(bits) {
                *o = b & mask != 0;
            }
        }
    }
}

/// The values at [`CYCLE_FLAGS`] of the report of `r`.
#[inline]
pub fn cycle_flags(r: &CycleResult) -> [bool; 3] {
    [r.feasible(), r.descent.feasible(), r.ascent.feasible()]
}

/// Cycle times as written out, s.
#[derive(Debug, Clone, Serialize)]
pub struct TimesReport {
    /// Descent, s.
    pub descent: Option<f64>,
    /// Ascent, s.
    pub ascent: Option<f64>,
    /// Descent plus ascent, s.
    pub navigation: Option<f64>,
    /// Navigation plus surface time, s.
    pub cycle: Option<f64>,
}

/// Cycle energy as written out, J; every term null when the model gives none.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyReport {
    /// Buoyancy engine, J.
    pub buoyancy: Option<f64>,
    /// Pitch motor, J.
    pub pitch: Option<f64>,
    /// Control unit, J.
    pub control: Option<f64>,
    /// Sensors, J.
    pub sensors: Option<f64>,
    /// Communication, J.
    pub comms: Option<f64>,
    /// Total, J.
    pub total: Option<f64>,
}

/// The object `evaluate --json` prints for one cycle.
#[derive(Debug, Clone, Serialize)]
pub struct CycleReport {
    /// Both phases within every limit.
    pub feasible: bool,
    /// Dive depth, m.
    pub depth_m: f64,
    /// Descent.
    pub descent: PhaseReport,
    /// Ascent.
    pub ascent: PhaseReport,
    /// Oil moved per cycle, m^3.
    pub oil_volume_m3: Option<f64>,
    /// Times, s.
    pub time_s: TimesReport,
    /// Energy by unit, J.
    pub energy_j: EnergyReport,
}

impl CycleReport {
    /// Builds the report of a result for a dive to `depth_m`.
    pub fn new(r: &CycleResult, depth_m: f64) -> Self {
        let e = r.energy;
        Self {
            feasible: r.feasible(),
            depth_m,
            descent: (&r.descent).into(),
            ascent: (&r.ascent).into(),
            oil_volume_m3: r.oil_volume_m3,
            time_s: TimesReport {
                descent: r.times.descent,
                ascent: r.times.ascent,
                navigation: r.times.navigation,
                cycle: r.times.cycle,
            },
            energy_j: EnergyReport {
                buoyancy: e.map(|e| e.buoyancy),
                pitch: e.map(|e| e.pitch),
                control: e.map(|e| e.control),
                sensors: e.map(|e| e.sensors),
                comms: e.map(|e| e.comms),
                total: e.map(|e| e.total),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{CycleConditions, CycleSetting, Ecm, Vehicle};

    #[test]
    fn lane_columns_are_cycle_numbers_and_flags_bit_for_bit() {
        use crate::model::{Column, CycleColumns};
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        // Feasible, out of the ballast's reach, stalled and never ending
        // points side by side in the blocks.
        let n = 29;
        let v: Vec<f64> = (0..n).map(|i| 0.05 + 0.03 * i as f64).collect();
        let g: Vec<f64> = (0..n)
            .map(|i| (5.0 + 2.9 * i as f64).to_radians())
            .collect();
        let z: Vec<f64> = (0..n).map(|i| 40.0 * i as f64).collect();
        let cols = CycleColumns {
            descent_speed_mps: Column::Values(&v),
            descent_gamma_rad: Column::Values(&g),
            ascent_speed_mps: Column::Values(&v),
            ascent_gamma_rad: Column::Const(0.5),
            depth_m: Column::Values(&z),
            current_down_mps: Column::Const(0.02),
            t_add_s: Column::Const(60.0),
            t_com_s: Column::Const(30.0),
        };
        let mut kinds = [0usize; 2];
        ecm.evaluate_lanes(&cols, 0..n, |start, l| {
            for (k, name) in CYCLE_NUMBERS.iter().enumerate() {
                let mut col = vec![0.0; l.len];
                lanes_number_column(l, k, &mut col);
                for (j, got) in col.iter().enumerate() {
                    let (s, c) = cols.point(start + j);
                    let want = cycle_numbers(&ecm.evaluate(&s, &c), s.depth_m)[k];
                    assert_eq!(
                        got.to_bits(),
                        want.unwrap_or(f64::NAN).to_bits(),
                        "{name} at {}",
                        start + j
                    );
                }
            }
            for k in 0..3 + 2 * Limit::ALL.len() {
                let mut col = vec![false; l.len];
                lanes_flag_column(l, k, &mut col);
                for (j, got) in col.iter().enumerate() {
                    let (s, c) = cols.point(start + j);
                    let r = ecm.evaluate(&s, &c);
                    let want = match k {
                        0..3 => cycle_flags(&r)[k],
                        _ => {
                            let nl = Limit::ALL.len();
                            let p = if (k - 3) / nl == 0 {
                                &r.descent
                            } else {
                                &r.ascent
                            };
                            p.violations.contains(Limit::ALL[(k - 3) % nl])
                        }
                    };
                    assert_eq!(*got, want, "flag {k} at {}", start + j);
                    if k == 0 {
                        kinds[usize::from(want)] += 1;
                    }
                }
            }
        });
        assert!(kinds[0] > 3 && kinds[1] > 3, "{kinds:?}");
    }

    #[test]
    fn cycle_numbers_are_the_reports_values_at_their_paths() {
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        // Feasible, infeasible with numbers, and without a steady glide.
        for (v, g, z) in [(0.4, 25.0, 500.0), (0.8, 45.0, 1000.0), (0.4, 10.0, 200.0)] {
            let cond = CycleConditions {
                current_down_mps: 0.01,
                t_add_s: 600.0,
                t_com_s: 300.0,
            };
            let r = ecm.evaluate(&CycleSetting::symmetric(v, g, z), &cond);
            let json = serde_json::to_value(CycleReport::new(&r, z)).unwrap();
            let mut nulls = 0;
            for (path, value) in CYCLE_NUMBERS.iter().zip(cycle_numbers(&r, z)) {
                let at = path.split('.').fold(&json, |j, k| &j[k]);
                assert!(at.is_number() || at.is_null(), "{path}");
                assert_eq!(at.as_f64(), value, "{path}");
                nulls += usize::from(value.is_none());
            }
            for (path, flag) in CYCLE_FLAGS.iter().zip(cycle_flags(&r)) {
                let at = path.split('.').fold(&json, |j, k| &j[k]);
                assert_eq!(at.as_bool(), Some(flag), "{path}");
            }
            assert_eq!(nulls > 0, g == 10.0);
        }
    }
}

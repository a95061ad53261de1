//! Serializable reports of model results, in the units people read
//! (degrees, mL); shared by `evaluate --json`, `batch` and plan outputs.

use serde::Serialize;

use crate::model::{CycleResult, PhaseGlide, Violation};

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

impl From<&PhaseGlide> for PhaseReport {
    fn from(p: &PhaseGlide) -> Self {
        let s = p.steady.as_ref();
        Self {
            speed_mps: p.speed_mps,
            gamma_deg: p.gamma_rad.to_degrees(),
            alpha_deg: s.map(|s| s.alpha_rad.to_degrees()),
            pitch_deg: s.map(|s| s.pitch_rad.to_degrees()),
            ballast_kg: s.map(|s| s.ballast_kg),
            oil_ml: s.map(|s| -s.ballast_kg / s.density_kg_per_m3 * 1e6),
            r_p1_m: s.map(|s| s.r_p1_m),
            vertical_speed_mps: p.vertical_speed_mps,
            feasible: p.feasible(),
            violations: p.violations.as_slice().iter().map(Into::into).collect(),
        }
    }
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

//! Fitting a vehicle's energy coefficients to its logs by constrained least
//! squares (clarabel QPs).
//!
//! The model's energy is linear in every power coefficient once the flows
//! are fixed (Eqs. 69, 74, 77-79), so each fit is a small QP:
//! 1. Where a log has per-device records (Seaglider `$GC` moves,
//!    `$DEVICES`/`$SENSORS`), the pump power and flow lines, the valve, the
//!    pitch-motor power line and the sensor powers are fitted to those
//!    records directly.
//! 2. What is left (the control unit and communication, and with no device
//!    records every power coefficient) is fitted to the per-dive totals,
//!    with a small ridge pull toward the starting vehicle so that
//!    coefficients the dives cannot tell apart stay where they were.
//!
//! The columns of the totals fit are the model's own sensitivities
//! (E(theta + s e_j) - E(theta)) / s, exact because E is linear in theta_j:
//! the fit sees exactly the model that `validate` and `optimize` use.

use super::validate::{SpeedMode, mape_pct, measured_energy_j, model_energy_j};
use super::{DeviceRole, Dive, DiveSkip, FlownDive, LogsError};
use crate::model::{Ecm, Vehicle};

mod fit;
use fit::{Fit, energies, fit, set_status};

mod lsq;
use lsq::{Bounds, Lsq, parse_bounds};

/// Pump moves shallower than this are surface pumping, left out of the pump lines, m.
pub const MIN_PUMP_DEPTH_M: f64 = 10.0;

/// A coefficient the calibration can fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// Control unit power P_c, W.
    ControlPower,
    /// Communication power P_com, W.
    CommsPower,
    /// Power of sensor i, W.
    SensorPower(usize),
    /// Pump power at the surface, W.
    PumpPowerIntercept,
    /// Pump power slope, W/m.
    PumpPowerSlope,
    /// Pump flow at the surface, m^3/s.
    PumpFlowIntercept,
    /// Pump flow slope, m^3/s/m.
    PumpFlowSlope,
    /// Valve power, W.
    ValvePower,
    /// Valve flow, m^3/s.
    ValveFlow,
    /// Pitch motor power at |gamma| = 0, W.
    PitchPowerIntercept,
    /// Pitch motor power slope, W/deg.
    PitchPowerSlope,
}

impl Param {
    /// Every parameter of a vehicle.
    pub fn all(v: &Vehicle) -> Vec<Param> {
        let mut p = vec![Param::ControlPower, Param::CommsPower];
        p.extend((0..v.sensors.len()).map(Param::SensorPower));
        p.extend([
            Param::PumpPowerIntercept,
            Param::PumpPowerSlope,
            Param::PumpFlowIntercept,
            Param::PumpFlowSlope,
            Param::ValvePower,
            Param::ValveFlow,
            Param::PitchPowerIntercept,
            Param::PitchPowerSlope,
        ]);
        p
    }

    /// JSON path of the parameter in the vehicle file.
    pub fn path(self) -> String {
        match self {
            Param::ControlPower => "power.control_power_w".into(),
            Param::CommsPower => "power.comms_power_w".into(),
            Param::SensorPower(i) => format!("sensors[{i}].power_w"),
            Param::PumpPowerIntercept => "power.pump_power.intercept_w".into(),
            Param::PumpPowerSlope => "power.pump_power.slope_w_per_m".into(),
            Param::PumpFlowIntercept => "power.pump_flow.intercept_m3_per_s".into(),
            Param::PumpFlowSlope => "power.pump_flow.slope_m3_per_s_per_m".into(),
            Param::ValvePower => "power.valve_power_w".into(),
            Param::ValveFlow => "power.valve_flow_m3_per_s".into(),
            Param::PitchPowerIntercept => "power.pitch_motor_power.intercept_w".into(),
            Param::PitchPowerSlope => "power.pitch_motor_power.slope_w_per_deg".into(),
        }
    }

    fn slot(self, v: &mut Vehicle) -> &mut f64 {
        let p = &mut v.power;
        match self {
            Param::ControlPower => &mut p.control_power_w,
            Param::CommsPower => &mut p.comms_power_w,
            Param::SensorPower(i) => &mut v.sensors[i].power_w,
            Param::PumpPowerIntercept => &mut p.pump_power.intercept_w,
            Param::PumpPowerSlope => &mut p.pump_power.slope_w_per_m,
            Param::PumpFlowIntercept => &mut p.pump_flow.intercept_m3_per_s,
            Param::PumpFlowSlope => &mut p.pump_flow.slope_m3_per_s_per_m,
            Param::ValvePower => &mut p.valve_power_w,
            Param::ValveFlow => &mut p.valve_flow_m3_per_s,
            Param::PitchPowerIntercept => &mut p.pitch_motor_power.intercept_w,
            Param::PitchPowerSlope => &mut p.pitch_motor_power.slope_w_per_deg,
        }
    }

    /// The value in a vehicle.
    pub fn get(self, v: &Vehicle) -> f64 {
        *self.slot(&mut v.clone())
    }

    /// Sets the value in a vehicle.
    pub fn set(self, v: &mut Vehicle, x: f64) {
        *self.slot(v) = x;
    }

    /// Typical size, for scaling the QP and the ridge pull.
    fn floor(self) -> f64 {
        match self {
            Param::PumpPowerSlope => 1e-3,
            Param::PumpFlowIntercept | Param::ValveFlow => 1e-7,
            Param::PumpFlowSlope => 1e-10,
            Param::PitchPowerSlope => 1e-2,
            _ => 0.1,
        }
    }

    /// Default bounds: powers and flows cannot be negative; slopes are free.
    fn default_bounds(self) -> (f64, f64) {
        match self {
            Param::PumpPowerSlope | Param::PumpFlowSlope | Param::PitchPowerSlope => {
                (f64::NEG_INFINITY, f64::INFINITY)
            }
            // The vehicle file needs these strictly positive.
            Param::PumpPowerIntercept => (1e-3, f64::INFINITY),
            Param::PumpFlowIntercept | Param::ValveFlow => (1e-9, f64::INFINITY),
            _ => (0.0, f64::INFINITY),
        }
    }

    /// The coefficients the energy is linear in (the flows are not).
    fn linear(self) -> bool {
        !matches!(
            self,
            Param::PumpFlowIntercept | Param::PumpFlowSlope | Param::ValveFlow
        )
    }
}

/// How a fit ended.
#[derive(Debug, Clone, PartialEq)]
pub enum FitStatus {
    /// Every QP solved.
    Solved,
    /// A QP stopped before converging (status from clarabel).
    NotConverged(String),
    /// The constraints (bounds) cannot all hold.
    Infeasible(String),
}

impl FitStatus {
    /// True when solved.
    pub fn is_solved(&self) -> bool {
        matches!(self, FitStatus::Solved)
    }
}

impl std::fmt::Display for FitStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitStatus::Solved => write!(f, "solved"),
            FitStatus::NotConverged(s) => write!(f, "not converged: {s}"),
            FitStatus::Infeasible(s) => write!(f, "infeasible: {s}"),
        }
    }
}

/// Options of a calibration.
#[derive(Debug, Clone)]
pub struct CalibrationOptions {
    /// Bounds by JSON path (`power.control_power_w`), tightening the defaults.
    pub bounds: Vec<(String, f64, f64)>,
    /// Weight of the pull toward the starting vehicle in the totals fit
    /// (relative to one dive's squared relative error).
    pub prior_weight: f64,
    /// Hold-out folds: dive k is held out in fold k mod `folds`; 0 means one
    /// fold per dive (leave one out).
    pub folds: usize,
    /// Use per-device records where the logs have them.
    pub use_devices: bool,
    /// Chronological hold-out instead of folds: fit on the first N dives
    /// (in time), predict the rest; the vehicle written is that fit.
    pub train_dives: Option<usize>,
    /// A pump table rebuilt from the fitted dives' moves is continued past
    /// its deepest row to the rated depth with the pump's hydraulic work
    /// ([`crate::logs::own_vehicle::pump_row_past_table`]); false: the last
    /// segment continued (`--without pump-deep`).
    pub pump_deep: bool,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            bounds: Vec::new(),
            prior_weight: 0.01,
            folds: 0,
            use_devices: true,
            train_dives: None,
            pump_deep: true,
        }
    }
}

/// How far a fitted power may stray from what the device records say of
/// it (their energy over their on-time), as a fraction: the fit keeps it
/// within records x (1 -/+ this) unless `--bound` says otherwise.
pub const RECORD_POWER_BAND: f64 = 0.2;

/// Where a coefficient's bounds came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundSource {
    /// The defaults (powers and flows not negative).
    Default,
    /// The user's `--bound`.
    User,
    /// The band [`RECORD_POWER_BAND`] around the device records' power.
    Records,
}

impl std::fmt::Display for BoundSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BoundSource::Default => write!(f, "default"),
            BoundSource::User => write!(f, "--bound"),
            BoundSource::Records => {
                write!(f, "device records +/- {:.0} %", 100.0 * RECORD_POWER_BAND)
            }
        }
    }
}

/// Where a fitted value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitSource {
    /// Per-device records.
    Devices,
    /// Per-dive totals.
    Totals,
}

/// One coefficient before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParam {
    /// JSON path.
    pub path: String,
    /// Value in the starting vehicle.
    pub prior: f64,
    /// Fitted value.
    pub fitted: f64,
    /// Bounds used.
    pub bounds: (f64, f64),
    /// What it was fitted to.
    pub source: FitSource,
    /// Where the bounds came from.
    pub bound_source: BoundSource,
}

impl FittedParam {
    /// `Some("lower")` or `Some("upper")` when the fitted value sits on that
    /// (finite) bound: the bound, not the dives, decided it.
    pub fn binds(&self) -> Option<&'static str> {
        let tol = 1e-6 * self.fitted.abs().max(self.bounds.0.abs()).max(1e-12);
        if self.bounds.0.is_finite() && self.fitted <= self.bounds.0 + tol {
            Some("lower")
        } else if self.bounds.1.is_finite() && self.fitted >= self.bounds.1 - tol {
            Some("upper")
        } else {
            None
        }
    }
}

/// A held-out prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldOut {
    /// Dive number.
    pub dive: u32,
    /// Measured energy, J.
    pub measured_j: f64,
    /// The starting vehicle's model energy, J.
    pub prior_j: f64,
    /// The model energy of the vehicle fitted without this dive, J.
    pub predicted_j: f64,
}

/// The outcome of a calibration.
#[derive(Debug, Clone)]
pub struct CalibrationReport {
    /// How the final fit ended.
    pub status: FitStatus,
    /// The fitted vehicle (the starting one where the fit did not solve).
    pub vehicle: Vehicle,
    /// Coefficients before and after.
    pub params: Vec<FittedParam>,
    /// Dives used.
    pub dives: Vec<u32>,
    /// Dives left out, with reasons.
    pub skipped: Vec<(u32, DiveSkip)>,
    /// MAPE of the starting vehicle on the dives used, percent.
    pub prior_mape_pct: f64,
    /// MAPE of the final fit on the dives it was fitted to, percent.
    pub fitted_mape_pct: f64,
    /// Hold-out predictions, one per dive.
    pub held_out: Vec<HeldOut>,
    /// MAPE on held-out dives, percent.
    pub held_out_mape_pct: f64,
    /// Status of the worst hold-out fold.
    pub held_out_status: FitStatus,
    /// How the dives were held out, for the report.
    pub hold_out: String,
    /// The fitted power coefficients beside what the dives' device records
    /// say of them (mean power while on).
    pub record_powers: Vec<RecordPower>,
    /// What the pilot should know about the fit (e.g. terms the dives
    /// cannot tell apart).
    pub warnings: Vec<String>,
}

/// A fitted power beside the device records' own value.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordPower {
    /// JSON path of the coefficient.
    pub path: String,
    /// Fitted value, W.
    pub fitted_w: f64,
    /// The records' energy over their on-time (control: over the dives'
    /// duration), W.
    pub records_w: f64,
}

/// Energy over on-time of the records matching `pick` in `dives`, W (the
/// control unit is on all dive: its energy is over the dives' duration).
fn record_power(
    dives: &[&FitDive],
    pick: impl Fn(&super::DeviceUse) -> bool,
    whole_dive: bool,
) -> Option<f64> {
    let (mut e, mut t) = (0.0, 0.0);
    for d in dives {
        let Some(log) = &d.dive.devices else { continue };
        let us: Vec<_> = log.devices.iter().filter(|u| pick(u)).collect();
        if us.is_empty() {
            continue;
        }
        e += us.iter().map(|u| u.energy_j).sum::<f64>();
        t += if whole_dive {
            d.dive.end_fix.time_s - d.dive.start_fix.time_s
        } else {
            us.iter().map(|u| u.on_time_s).sum::<f64>()
        };
    }
    (t > 0.0).then(|| e / t)
}

/// The control, comms and sensor powers of `v` beside the records'.
fn record_powers(v: &Vehicle, dives: &[&FitDive]) -> Vec<RecordPower> {
    record_params(v, dives)
        .into_iter()
        .map(|(p, records_w)| RecordPower {
            path: p.path(),
            fitted_w: p.get(v),
            records_w,
        })
        .collect()
}

/// The bounds the device records put on the powers: records x (1 -/+
/// [`RECORD_POWER_BAND`]).
pub(super) fn record_bands(v: &Vehicle, dives: &[&FitDive]) -> Vec<(Param, f64, f64)> {
    record_params(v, dives)
        .into_iter()
        .map(|(p, w)| {
            (
                p,
                w * (1.0 - RECORD_POWER_BAND),
                w * (1.0 + RECORD_POWER_BAND),
            )
        })
        .collect()
}

/// The control, comms and sensor powers the device records give, W.
fn record_params(v: &Vehicle, dives: &[&FitDive]) -> Vec<(Param, f64)> {
    let mut out = Vec::new();
    let mut push = |p: Param, w: Option<f64>| {
        if let Some(records_w) = w
            && records_w.is_finite()
            && records_w > 0.0
        {
            out.push((p, records_w));
        }
    };
    push(
        Param::ControlPower,
        record_power(dives, |u| u.role == DeviceRole::Control, true),
    );
    push(
        Param::CommsPower,
        record_power(dives, |u| u.role == DeviceRole::Comms, false),
    );
    for i in 0..v.sensors.len() {
        let name = v.sensors[i].name.to_ascii_lowercase();
        // A continuous sensor's power is the vehicle's mean over the whole
        // dive (that is how the model costs it), so its records are too.
        let continuous = v.sensors[i].sample_depth_interval_m == 0.0;
        push(
            Param::SensorPower(i),
            record_power(
                dives,
                |u| u.role == DeviceRole::Sensor && sensor_matches(&name, &u.name),
                continuous,
            ),
        );
    }
    out
}

/// The dives' deepest depths within 10 % of each other: the depth terms
/// (pump slope, per-metre sampling) and the constant ones cannot be told
/// apart.
fn same_depth_warning(dives: &[&FitDive]) -> Option<String> {
    let depths: Vec<f64> = dives.iter().map(|d| d.dive.max_depth_m()).collect();
    let lo = depths.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = depths.iter().copied().fold(0.0, f64::max);
    (hi > 0.0 && hi - lo <= 0.1 * hi).then(|| {
        format!(
            "all {} dives reach the same depth within 10 % ({lo:.0}-{hi:.0} m): the fit cannot tell depth terms (pump power and flow slopes, sampling per metre) from constant ones; fly dives of other depths, or fix them with --bound",
            dives.len()
        )
    })
}

/// Share of a dive's counter energy the device records may leave out
/// before a dive without a recorded call is named as missing one.
pub const UNRECORDED_SHARE: f64 = 0.05;

/// The dives whose counters hold more than [`UNRECORDED_SHARE`] of their
/// energy beyond every device record while the records hold no call (no
/// comms on-time): a Seaglider that takes a new `$GPS1` after the call
/// starts its device records there, so the call before the dive is in
/// the counter, not the records, and the model (whose comms time is the
/// records') costs none. SG561 dives 3-6 and 9: 1.40-2.33 kJ; SG249 dives
/// 11-12: 1.52-1.53 kJ (docs/validation.md, item 7).
fn unrecorded_call_warning(dives: &[&FitDive]) -> Option<String> {
    let mut hit: Vec<(u32, f64, f64)> = Vec::new();
    for d in dives {
        let (Some(log), Some(e)) = (&d.dive.devices, d.dive.energy) else {
            continue;
        };
        let records: f64 = log.devices.iter().map(|u| u.energy_j).sum();
        let gap = e.energy_j - records;
        if log.on_time_s(DeviceRole::Comms) == 0.0
            && d.dive.comms_time_s == 0.0
            && e.energy_j > 0.0
            && gap > UNRECORDED_SHARE * e.energy_j
        {
            hit.push((d.dive.id, gap, gap / e.energy_j));
        }
    }
    let lo = hit.iter().map(|h| h.1).fold(f64::INFINITY, f64::min);
    let hi = hit.iter().map(|h| h.1).fold(0.0, f64::max);
    let (plo, phi) = hit.iter().fold((f64::INFINITY, 0.0_f64), |(l, h), x| {
        (l.min(x.2), h.max(x.2))
    });
    (!hit.is_empty()).then(|| {
        format!(
            "dive(s) {}: the counters hold {:.2}-{:.2} kJ ({:.0}-{:.0} %) more than every device record, and the records hold no call (no Iridium on-time): the call before each dive is outside its records (a Seaglider that takes its $GPS1 after the call starts its records there); the model costs no call on them, and the fit puts that energy in other terms",
            hit.iter()
                .map(|h| h.0.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            lo * 1e-3,
            hi * 1e-3,
            100.0 * plo,
            100.0 * phi
        )
    })
}

/// A dive ready for fitting: the log, its flown form, and the |gamma| of
/// each pitch move (from the nearest gliding record).
#[derive(Debug, Clone)]
pub struct FitDive<'a> {
    /// The dive.
    pub dive: &'a Dive,
    /// As flown.
    pub flown: FlownDive,
    /// |gamma| at each of `dive.devices.pitch_moves`, degrees.
    pub pitch_move_gamma_deg: Vec<f64>,
}

/// A log's sensor name matches a vehicle's (lower-case) sensor name when
/// either contains the other, ignoring case.
pub fn sensor_matches(vehicle_name_lower: &str, log_name: &str) -> bool {
    let n = log_name.to_ascii_lowercase();
    n.contains(vehicle_name_lower) || vehicle_name_lower.contains(&n)
}

/// Sensor `i`'s records in a dive: the device whose name matches the
/// vehicle's sensor name (case-insensitive, either containing the other).
fn sensor_device<'a>(v: &Vehicle, i: usize, d: &'a Dive) -> Option<&'a super::DeviceUse> {
    let name = v.sensors[i].name.to_ascii_lowercase();
    d.devices
        .as_ref()?
        .devices
        .iter()
        .find(|u| u.role == DeviceRole::Sensor && sensor_matches(&name, &u.name))
}

/// Sensors the logs record (on for some time) that the vehicle does not
/// know, by name: their energy is in the measured totals but not in the model.
pub fn unknown_sensors<'a>(v: &Vehicle, dives: impl IntoIterator<Item = &'a Dive>) -> Vec<String> {
    let known: Vec<String> = v
        .sensors
        .iter()
        .map(|s| s.name.to_ascii_lowercase())
        .collect();
    let mut out: Vec<String> = Vec::new();
    for d in dives {
        for u in d.devices.iter().flat_map(|l| l.devices.iter()) {
            if u.role == DeviceRole::Sensor
                && u.on_time_s > 0.0
                && !known.iter().any(|k| sensor_matches(k, &u.name))
                && !out.contains(&u.name)
            {
                out.push(u.name.clone());
            }
        }
    }
    out
}

/// What [`hold_out`] gives: the predictions, the worst hold-out status,
/// the final fit, the dives it was fitted on, and how dives were held out.
type HoldOut<'a> = (Vec<HeldOut>, FitStatus, Fit, Vec<&'a FitDive<'a>>, String);

/// The hold-out predictions and the final fit: with `train_dives` N, one
/// fit on the first N dives predicting the rest (and that fit is final);
/// else k folds (dive k in fold k mod folds) and a final fit on every dive.
fn hold_out<'a>(
    start: &Vehicle,
    used: &[&'a FitDive<'a>],
    bounds: &Bounds,
    opts: &CalibrationOptions,
) -> Result<HoldOut<'a>, LogsError> {
    let mut held_out = Vec::new();
    let mut held_status = FitStatus::Solved;
    let mut predict = |fit: &Fit, test: &[&FitDive]| -> Result<(), LogsError> {
        if !fit.status.is_solved() {
            set_status(&mut held_status, fit.status.clone());
        }
        let pred = energies(&fit.vehicle, test)?;
        let prior = energies(start, test)?;
        for ((d, p), q) in test.iter().zip(pred).zip(prior) {
            if let (Some(p), Some(q), Some(m)) = (p, q, measured_energy_j(d.dive)) {
                held_out.push(HeldOut {
                    dive: d.dive.id,
                    measured_j: m,
                    prior_j: q,
                    predicted_j: p,
                });
            }
        }
        Ok(())
    };
    if let Some(n) = opts.train_dives {
        if n == 0 || n >= used.len() {
            return Err(LogsError::InvalidOption {
                name: "--train-dives".into(),
                message: format!(
                    "{n}: must leave dives to hold out, 1..{} of the {} usable dives",
                    used.len() - 1,
                    used.len()
                ),
            });
        }
        let (train, test) = used.split_at(n);
        let fit = fit(start, train, bounds, opts)?;
        predict(&fit, test)?;
        held_out.sort_by_key(|h| h.dive);
        let how = format!(
            "chronological: fitted on the first {n} dives ({}), predicting the {} after",
            ids(train),
            test.len()
        );
        return Ok((held_out, held_status, fit, train.to_vec(), how));
    }
    let folds = if opts.folds == 0 {
        used.len()
    } else {
        opts.folds.min(used.len())
    };
    if folds < 2 {
        return Err(LogsError::InvalidOption {
            name: "--folds".into(),
            message: "hold-out needs at least 2 folds".into(),
        });
    }
    for f in 0..folds {
        let pick = |keep: bool| -> Vec<&FitDive> {
            used.iter()
                .enumerate()
                .filter(|(k, _)| (k % folds == f) != keep)
                .map(|(_, d)| *d)
                .collect()
        };
        let fit = fit(start, &pick(true), bounds, opts)?;
        predict(&fit, &pick(false))?;
    }
    held_out.sort_by_key(|h| h.dive);
    let how = if folds == used.len() {
        "leave one out".to_string()
    } else {
        format!("{folds} folds")
    };
    Ok((
        held_out,
        held_status,
        fit(start, used, bounds, opts)?,
        used.to_vec(),
        how,
    ))
}

fn ids(d: &[&FitDive]) -> String {
    d.iter()
        .map(|d| d.dive.id.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Calibrates `start` on `dives`: hold-out folds first, then the final fit
/// on every dive. Set-up problems are `Err`; a fit that does not solve is a
/// status in the report.
pub fn calibrate(
    start: &Vehicle,
    dives: &[FitDive],
    opts: &CalibrationOptions,
) -> Result<CalibrationReport, LogsError> {
    start.validate()?;
    if !(opts.prior_weight >= 0.0 && opts.prior_weight.is_finite()) {
        return Err(LogsError::InvalidOption {
            name: "--prior-weight".into(),
            message: format!("must be zero or positive, got {}", opts.prior_weight),
        });
    }
    let bounds = parse_bounds(start, opts)?;
    let prior_ecm = Ecm::new(start)?;
    let mut skipped = Vec::new();
    let mut used: Vec<&FitDive> = Vec::new();
    for d in dives {
        match (
            measured_energy_j(d.dive),
            model_energy_j(&prior_ecm, &d.flown, SpeedMode::Water),
        ) {
            (None, _) => skipped.push((d.dive.id, DiveSkip::NoMeasuredEnergy)),
            (Some(m), _) if !(m > 0.0) => {
                skipped.push((d.dive.id, DiveSkip::MeasuredNotPositive { measured_j: m }))
            }
            (_, Err(e)) => skipped.push((d.dive.id, e)),
            _ => used.push(d),
        }
    }
    if used.len() < 2 {
        let why: Vec<String> = skipped
            .iter()
            .map(|(id, e)| format!("dive {id}: {e}"))
            .collect();
        return Err(LogsError::NoData(format!(
            "calibration needs at least 2 dives with measured energy the model can fly, got {}{}",
            used.len(),
            if why.is_empty() {
                String::new()
            } else {
                format!(" ({})", why.join("; "))
            }
        )));
    }
    // Chronological order: by the start fix.
    used.sort_by(|a, b| a.dive.start_fix.time_s.total_cmp(&b.dive.start_fix.time_s));
    let (held_out, held_status, final_fit, fitted_on, hold_out) =
        hold_out(start, &used, &bounds, opts)?;
    let vehicle = if final_fit.status.is_solved() {
        final_fit.vehicle.clone()
    } else {
        start.clone()
    };
    let record_powers = if opts.use_devices {
        record_powers(&vehicle, &fitted_on)
    } else {
        Vec::new()
    };
    let mut warnings: Vec<String> = same_depth_warning(&fitted_on).into_iter().collect();
    warnings.extend(unrecorded_call_warning(&used));
    let unknown = unknown_sensors(start, used.iter().map(|d| d.dive));
    if !unknown.is_empty() {
        warnings.push(format!(
            "the logs record sensors the vehicle does not know: {} (their energy is in the measured totals, not in the model; add them to the vehicle's `sensors`)",
            unknown.join(", ")
        ));
    }
    let mape_of = |v: &Vehicle| -> Result<f64, LogsError> {
        let e = energies(v, &fitted_on)?;
        Ok(mape_pct(fitted_on.iter().zip(e).filter_map(|(d, e)| {
            let m = measured_energy_j(d.dive)?;
            Some(100.0 * (e? - m) / m)
        })))
    };
    // The bounds the final fit had.
    let final_bounds = if opts.use_devices {
        bounds.with_records(record_bands(start, &fitted_on))
    } else {
        bounds.clone()
    };
    let params = final_fit
        .sources
        .iter()
        .map(|(p, s)| {
            let (b, src) = final_bounds.with_source(*p);
            FittedParam {
                path: p.path(),
                prior: p.get(start),
                fitted: p.get(&vehicle),
                bounds: b,
                source: *s,
                bound_source: src,
            }
        })
        .collect();
    Ok(CalibrationReport {
        prior_mape_pct: mape_of(start)?,
        fitted_mape_pct: mape_of(&vehicle)?,
        status: final_fit.status,
        vehicle,
        params,
        record_powers,
        dives: fitted_on.iter().map(|d| d.dive.id).collect(),
        skipped,
        hold_out,
        warnings,
        held_out_mape_pct: mape_pct(
            held_out
                .iter()
                .map(|h| 100.0 * (h.predicted_j - h.measured_j) / h.measured_j),
        ),
        held_out,
        held_out_status: held_status,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_least_squares_hits_the_bound() {
        // Fit y = 2 + 3x, but bound the slope to <= 1.
        let mut l = Lsq::new(2);
        for x in [0.0, 1.0, 2.0, 3.0] {
            l.row(vec![1.0, x], 2.0 + 3.0 * x, 1.0);
        }
        let x = l.solve().unwrap();
        assert!(
            (x[0] - 2.0).abs() < 1e-6 && (x[1] - 3.0).abs() < 1e-6,
            "{x:?}"
        );
        l.hi[1] = 1.0;
        let x = l.solve().unwrap();
        assert!((x[1] - 1.0).abs() < 1e-6, "{x:?}");
        // Unconstrained LS with slope fixed at 1: intercept = mean(y - x) = 5.
        assert!((x[0] - 5.0).abs() < 1e-5, "{x:?}");
        l.lo[1] = 2.0;
        assert!(matches!(l.solve(), Err(FitStatus::Infeasible(_))));
        // Contradictory general constraints: x0 <= -1 and x0 >= 1.
        let mut l = Lsq::new(1);
        l.row(vec![1.0], 0.0, 1.0);
        l.g.push((vec![1.0], -1.0));
        l.g.push((vec![-1.0], -1.0));
        assert!(matches!(l.solve(), Err(FitStatus::Infeasible(_))));
    }
}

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

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};

use super::validate::{SpeedMode, mape_pct, measured_energy_j, model_energy_j};
use super::{DeviceRole, Dive, FlownDive, LogsError};
use crate::model::{Ecm, Vehicle};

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
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            bounds: Vec::new(),
            prior_weight: 0.01,
            folds: 0,
            use_devices: true,
            train_dives: None,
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
    pub skipped: Vec<(u32, String)>,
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
    let mut out = Vec::new();
    let mut push = |p: Param, w: Option<f64>| {
        if let Some(records_w) = w {
            out.push(RecordPower {
                path: p.path(),
                fitted_w: p.get(v),
                records_w,
            });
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
        push(
            Param::SensorPower(i),
            record_power(
                dives,
                |u| u.role == DeviceRole::Sensor && sensor_matches(&name, &u.name),
                false,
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

/// One least-squares problem: rows a.theta ~ b with weights, bounds per
/// column, and rows g.theta <= h.
struct Lsq {
    rows: Vec<Vec<f64>>,
    b: Vec<f64>,
    w: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    scale: Vec<f64>,
    prior: Vec<f64>,
    ridge: f64,
    g: Vec<(Vec<f64>, f64)>,
}

fn csc(rows: &[Vec<f64>], n: usize) -> CscMatrix<f64> {
    let m = rows.len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..n {
        for (i, r) in rows.iter().enumerate() {
            if r[j] != 0.0 {
                rowval.push(i);
                nzval.push(r[j]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

impl Lsq {
    fn new(n: usize) -> Self {
        Self {
            rows: Vec::new(),
            b: Vec::new(),
            w: Vec::new(),
            lo: vec![f64::NEG_INFINITY; n],
            hi: vec![f64::INFINITY; n],
            scale: vec![1.0; n],
            prior: vec![0.0; n],
            ridge: 0.0,
            g: Vec::new(),
        }
    }

    fn row(&mut self, a: Vec<f64>, b: f64, w: f64) {
        self.rows.push(a);
        self.b.push(b);
        self.w.push(w);
    }

    /// Solves in scaled variables x = theta / scale.
    fn solve(&self) -> Result<Vec<f64>, FitStatus> {
        let n = self.lo.len();
        for j in 0..n {
            if self.lo[j] > self.hi[j] {
                return Err(FitStatus::Infeasible(format!(
                    "lower bound {} above upper bound {}",
                    self.lo[j], self.hi[j]
                )));
            }
        }
        let s = &self.scale;
        let mut p = vec![vec![0.0; n]; n];
        let mut q = vec![0.0; n];
        for (k, a) in self.rows.iter().enumerate() {
            for i in 0..n {
                let ai = a[i] * s[i];
                q[i] -= 2.0 * self.w[k] * ai * self.b[k];
                for j in 0..n {
                    p[i][j] += 2.0 * self.w[k] * ai * a[j] * s[j];
                }
            }
        }
        for j in 0..n {
            p[j][j] += 2.0 * self.ridge;
            q[j] -= 2.0 * self.ridge * self.prior[j] / s[j];
        }
        // Upper triangle only, as clarabel takes it.
        let upper: Vec<Vec<f64>> = (0..n)
            .map(|i| (0..n).map(|j| if j >= i { p[i][j] } else { 0.0 }).collect())
            .collect();
        let (mut a, mut h) = (Vec::new(), Vec::new());
        for j in 0..n {
            let mut e = vec![0.0; n];
            if self.hi[j].is_finite() {
                e[j] = 1.0;
                a.push(e.clone());
                h.push(self.hi[j] / s[j]);
            }
            if self.lo[j].is_finite() {
                e[j] = -1.0;
                a.push(e);
                h.push(-self.lo[j] / s[j]);
            }
        }
        for (g, hv) in &self.g {
            // Scaled, and normalised so that tiny units (m^3/s) do not
            // look like zero rows to the solver.
            let row: Vec<f64> = (0..n).map(|j| g[j] * s[j]).collect();
            let m = row.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let k = if m > 0.0 { 1.0 / m } else { 1.0 };
            a.push(row.iter().map(|x| x * k).collect());
            h.push(hv * k);
        }
        let cones: Vec<SupportedConeT<f64>> = if a.is_empty() {
            Vec::new()
        } else {
            vec![NonnegativeConeT(a.len())]
        };
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .build()
            .map_err(|e| FitStatus::NotConverged(format!("settings: {e:?}")))?;
        let mut solver = DefaultSolver::new(&csc(&upper, n), &q, &csc(&a, n), &h, &cones, settings)
            .map_err(|e| FitStatus::NotConverged(format!("set-up: {e}")))?;
        solver.solve();
        let st = solver.solution.status;
        match st {
            // Interior-point solutions sit within tolerance of a bound, on
            // either side: clamp, so a bound of 0 never writes -1e-18.
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok((0..n)
                .map(|j| (solver.solution.x[j] * s[j]).clamp(self.lo[j], self.hi[j]))
                .collect()),
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Err(
                FitStatus::Infeasible(format!("the bounds cannot all hold ({st:?})")),
            ),
            // A least-squares objective is bounded below, so a dual-infeasibility
            // certificate can only come from constraints that cannot hold.
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => Err(
                FitStatus::Infeasible(format!("the bounds cannot all hold ({st:?})")),
            ),
            other => Err(FitStatus::NotConverged(format!("{other:?}"))),
        }
    }
}

struct Bounds(Vec<(Param, f64, f64)>);

impl Bounds {
    fn of(&self, p: Param) -> (f64, f64) {
        self.0
            .iter()
            .find(|b| b.0 == p)
            .map(|b| (b.1, b.2))
            .unwrap_or_else(|| p.default_bounds())
    }
}

fn parse_bounds(v: &Vehicle, opts: &CalibrationOptions) -> Result<Bounds, LogsError> {
    let params = Param::all(v);
    let mut out = Vec::new();
    for (path, lo, hi) in &opts.bounds {
        let bad = |m: String| LogsError::InvalidOption {
            name: format!("--bound {path}"),
            message: m,
        };
        let p = params.iter().find(|p| p.path() == *path).ok_or_else(|| {
            bad(format!(
                "not a coefficient calibrate fits; one of: {}",
                params
                    .iter()
                    .map(|p| p.path())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(bad(format!(
                "lower bound {lo} must not exceed upper bound {hi}"
            )));
        }
        let (dlo, dhi) = p.default_bounds();
        if lo.max(dlo) > hi.min(dhi) {
            return Err(bad(format!(
                "[{lo}, {hi}] lies outside [{dlo}, {dhi}], where it must be"
            )));
        }
        out.push((*p, lo.max(dlo), hi.min(dhi)));
    }
    Ok(Bounds(out))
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

/// Result of one fit on a set of dives.
struct Fit {
    vehicle: Vehicle,
    sources: Vec<(Param, FitSource)>,
    status: FitStatus,
}

/// Model energy of each dive with vehicle `v`; `None` where the model gives none.
fn energies(v: &Vehicle, dives: &[&FitDive]) -> Result<Vec<Option<f64>>, LogsError> {
    let ecm = Ecm::new(v)?;
    Ok(dives
        .iter()
        .map(|d| model_energy_j(&ecm, &d.flown, SpeedMode::Water).ok())
        .collect())
}

fn set_status(status: &mut FitStatus, e: FitStatus) {
    if status.is_solved() {
        *status = e;
    }
}

/// A fit in progress: the vehicle, where each fitted value came from, and
/// the first QP that did not solve.
struct Fitting<'a> {
    v: Vehicle,
    bounds: &'a Bounds,
    sources: Vec<(Param, FitSource)>,
    status: FitStatus,
}

impl Fitting<'_> {
    /// An LS over `ps` at the current vehicle.
    fn lsq(&self, ps: &[Param]) -> Lsq {
        lsq_for(&self.v, ps, self.bounds)
    }

    /// Takes a QP's solution for `ps` (or its failure into the status).
    fn apply(&mut self, ps: &[Param], r: Result<Vec<f64>, FitStatus>, src: FitSource) {
        match r {
            Ok(x) => {
                for (p, x) in ps.iter().zip(x) {
                    p.set(&mut self.v, x);
                    self.sources.push((*p, src));
                }
            }
            Err(e) => set_status(&mut self.status, e),
        }
    }

    fn fixed(&self, p: Param) -> bool {
        self.sources.iter().any(|s| s.0 == p)
    }
}

/// Pump moves that describe the ECM's pump: pumping out, powered, deeper
/// than the surface pumping (the Seaglider's antenna lift is not in the ECM
/// and would drag the line).
fn inflection_pumps(dev: &[&FitDive]) -> Vec<super::PumpMove> {
    dev.iter()
        .flat_map(|d| d.dive.devices.iter().flat_map(|l| l.pump_moves.iter()))
        .filter(|m| {
            m.volume_m3 > 0.0
                && m.power_w > 0.0
                && m.duration_s > 1.0
                && m.depth_m >= MIN_PUMP_DEPTH_M
        })
        .copied()
        .collect()
}

/// Stage 1a: the pump's power and flow lines against depth from its moves.
fn fit_pump_lines(f: &mut Fitting, pumps: &[super::PumpMove], max_depth_m: f64) {
    if pumps.len() < 2 {
        return;
    }
    let n = pumps.len() as f64;
    // A little ridge keeps the slopes defined when all moves share a depth.
    let ridge = 1e-6 * pumps.iter().map(|m| m.duration_s).sum::<f64>();
    let mean_p = pumps.iter().map(|m| m.power_w).sum::<f64>() / n;
    let ps = [Param::PumpPowerIntercept, Param::PumpPowerSlope];
    let mut l = f.lsq(&ps);
    for m in pumps {
        l.row(
            vec![1.0, m.depth_m],
            m.power_w,
            m.duration_s / (mean_p * mean_p),
        );
    }
    l.ridge = ridge;
    let r = l.solve();
    f.apply(&ps, r, FitSource::Devices);

    let qs = [Param::PumpFlowIntercept, Param::PumpFlowSlope];
    let mean_q = pumps
        .iter()
        .map(|m| m.volume_m3 / m.duration_s)
        .sum::<f64>()
        / n;
    let mut l = f.lsq(&qs);
    for m in pumps {
        l.row(
            vec![1.0, m.depth_m],
            m.volume_m3 / m.duration_s,
            m.duration_s / (mean_q * mean_q),
        );
    }
    l.ridge = ridge;
    // The flow must stay positive over the depths flown (q(z) > 0 is linear).
    for z in [0.0, max_depth_m] {
        l.g.push((vec![-1.0, -z], -1e-3 * mean_q));
    }
    let r = l.solve();
    f.apply(&qs, r, FitSource::Devices);
}

/// Stage 1b: the valve's flow and power, time-weighted means of the bleeds.
fn fit_valve(f: &mut Fitting, dev: &[&FitDive]) {
    let bleeds: Vec<_> = dev
        .iter()
        .flat_map(|d| d.dive.devices.iter().flat_map(|l| l.pump_moves.iter()))
        .filter(|m| m.volume_m3 < 0.0 && m.duration_s > 1.0)
        .copied()
        .collect();
    if bleeds.is_empty() {
        return;
    }
    let t: f64 = bleeds.iter().map(|m| m.duration_s).sum();
    for (p, val) in [
        (
            Param::ValveFlow,
            bleeds.iter().map(|m| -m.volume_m3).sum::<f64>() / t,
        ),
        (
            Param::ValvePower,
            bleeds.iter().map(|m| m.power_w * m.duration_s).sum::<f64>() / t,
        ),
    ] {
        // A one-column LS, so bounds apply.
        let mut l = f.lsq(&[p]);
        l.row(vec![1.0], val, 1.0 / (l.scale[0] * l.scale[0]));
        let r = l.solve();
        f.apply(&[p], r, FitSource::Devices);
    }
}

/// Stage 1c: the pitch-motor power line against |gamma| at each move.
fn fit_pitch_line(f: &mut Fitting, dev: &[&FitDive]) {
    let mut rows = Vec::new();
    for d in dev {
        if let Some(log) = &d.dive.devices {
            for (m, g) in log.pitch_moves.iter().zip(&d.pitch_move_gamma_deg) {
                if m.power_w > 0.0 && m.duration_s > 0.0 && g.is_finite() {
                    rows.push((*g, m.power_w, m.duration_s));
                }
            }
        }
    }
    if rows.len() < 2 {
        return;
    }
    let ps = [Param::PitchPowerIntercept, Param::PitchPowerSlope];
    let mean = rows.iter().map(|r| r.1).sum::<f64>() / rows.len() as f64;
    let mut l = f.lsq(&ps);
    for (g, p, t) in &rows {
        l.row(vec![1.0, *g], *p, t / (mean * mean));
    }
    l.ridge = 1e-3 * rows.iter().map(|r| r.2).sum::<f64>();
    let r = l.solve();
    f.apply(&ps, r, FitSource::Devices);
}

/// The model's sensitivities dE_k/dtheta_j of every linear coefficient at
/// vehicle `v`: the columns of the totals fit, with the base energies and
/// the dives every column has a value for.
struct Sensitivities {
    linear: Vec<Param>,
    cols: Vec<Vec<f64>>,
    usable: Vec<usize>,
}

fn sensitivities(v: &Vehicle, dives: &[&FitDive]) -> Result<Sensitivities, LogsError> {
    let linear: Vec<Param> = Param::all(v).into_iter().filter(|p| p.linear()).collect();
    let base = energies(v, dives)?;
    let mut cols = Vec::new();
    for &p in &linear {
        let mut w = v.clone();
        let step = p.get(v).abs().max(p.floor());
        p.set(&mut w, p.get(v) + step);
        let e = energies(&w, dives)?;
        cols.push(
            base.iter()
                .zip(&e)
                .map(|(a, b)| match (a, b) {
                    (Some(a), Some(b)) => (b - a) / step,
                    _ => f64::NAN,
                })
                .collect::<Vec<f64>>(),
        );
    }
    let usable = (0..dives.len())
        .filter(|&k| base[k].is_some() && cols.iter().all(|c| c[k].is_finite()))
        .collect();
    Ok(Sensitivities {
        linear,
        cols,
        usable,
    })
}

/// Stage 1d: each sensor with its own records, P_i from E_i ~ P_i x (the
/// model's on-time, its sensitivity).
fn fit_sensors(f: &mut Fitting, s: &Sensitivities, dives: &[&FitDive]) {
    for (j, &p) in s.linear.iter().enumerate() {
        let Param::SensorPower(i) = p else { continue };
        let mut l = f.lsq(&[p]);
        for &k in &s.usable {
            if let Some(u) = sensor_device(&f.v, i, dives[k].dive) {
                let a = s.cols[j][k];
                if a > 0.0 {
                    l.row(vec![a], u.energy_j, 1.0 / (u.energy_j.max(1.0)).powi(2));
                }
            }
        }
        if !l.rows.is_empty() {
            let r = l.solve();
            f.apply(&[p], r, FitSource::Devices);
        }
    }
}

/// Stage 2: every linear coefficient not fitted yet, against the dives'
/// measured totals (relative errors), pulled toward `start` by the ridge.
fn fit_totals(
    f: &mut Fitting,
    s: &Sensitivities,
    start: &Vehicle,
    dives: &[&FitDive],
    prior_weight: f64,
) -> Result<(), LogsError> {
    if s.usable.is_empty() {
        set_status(
            &mut f.status,
            FitStatus::Infeasible("no dive the model can fly".into()),
        );
        return Ok(());
    }
    let free: Vec<(usize, Param)> = s
        .linear
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, p)| !f.fixed(*p))
        .collect();
    if free.is_empty() {
        return Ok(());
    }
    let ps: Vec<Param> = free.iter().map(|f| f.1).collect();
    let mut l = f.lsq(&ps);
    // E_k(theta) = base_k + sum_j (theta_j - theta0_j) a_kj, with theta0
    // the stage-1 vehicle, so the target subtracts base - theta0.a.
    let current = energies(&f.v, dives)?;
    for &k in &s.usable {
        let (Some(e0), Some(m)) = (current[k], measured_energy_j(dives[k].dive)) else {
            continue;
        };
        let a: Vec<f64> = free.iter().map(|(j, _)| s.cols[*j][k]).collect();
        let th0: f64 = free.iter().map(|(j, p)| s.cols[*j][k] * p.get(&f.v)).sum();
        l.row(a, m - (e0 - th0), 1.0 / (m * m));
    }
    l.ridge = prior_weight;
    l.prior = ps.iter().map(|p| p.get(start)).collect();
    let r = l.solve();
    f.apply(&ps, r, FitSource::Totals);
    Ok(())
}

/// Fits on `dives` starting from `start`: the device records first (stage
/// 1), then what is left to the per-dive totals (stage 2).
fn fit(
    start: &Vehicle,
    dives: &[&FitDive],
    bounds: &Bounds,
    opts: &CalibrationOptions,
) -> Result<Fit, LogsError> {
    let mut f = Fitting {
        v: start.clone(),
        bounds,
        sources: Vec::new(),
        status: FitStatus::Solved,
    };
    let max_depth = dives
        .iter()
        .flat_map(|d| d.flown.cycles.iter().map(|c| c.max_depth_m))
        .fold(0.0, f64::max);
    let dev: Vec<&FitDive> = if opts.use_devices {
        dives
            .iter()
            .copied()
            .filter(|d| d.dive.devices.is_some())
            .collect()
    } else {
        Vec::new()
    };
    fit_pump_lines(&mut f, &inflection_pumps(&dev), max_depth);
    fit_valve(&mut f, &dev);
    fit_pitch_line(&mut f, &dev);
    // Sensitivities with the stage-1 vehicle.
    let s = sensitivities(&f.v, dives)?;
    if opts.use_devices {
        fit_sensors(&mut f, &s, dives);
    }
    fit_totals(&mut f, &s, start, dives, opts.prior_weight)?;
    if let Err(e) = f.v.validate() {
        set_status(
            &mut f.status,
            FitStatus::Infeasible(format!("the fitted vehicle is not valid: {e}")),
        );
    }
    Ok(Fit {
        vehicle: f.v,
        sources: f.sources,
        status: f.status,
    })
}

/// An LS over `ps` with their bounds, scales and priors from `v`.
fn lsq_for(v: &Vehicle, ps: &[Param], bounds: &Bounds) -> Lsq {
    let mut l = Lsq::new(ps.len());
    for (j, p) in ps.iter().enumerate() {
        let (lo, hi) = bounds.of(*p);
        l.lo[j] = lo;
        l.hi[j] = hi;
        l.scale[j] = p.get(v).abs().max(p.floor());
        l.prior[j] = p.get(v);
    }
    l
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
            (None, _) => skipped.push((d.dive.id, "no measured energy".to_string())),
            (Some(m), _) if !(m > 0.0) => skipped.push((
                d.dive.id,
                format!("measured energy {m:.1} J is not positive"),
            )),
            (_, Err(e)) => skipped.push((d.dive.id, e)),
            _ => used.push(d),
        }
    }
    if used.len() < 2 {
        return Err(LogsError::NoData(format!(
            "calibration needs at least 2 dives with measured energy the model can fly, got {}",
            used.len()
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
    let params = final_fit
        .sources
        .iter()
        .map(|(p, s)| FittedParam {
            path: p.path(),
            prior: p.get(start),
            fitted: p.get(&vehicle),
            bounds: bounds.of(*p),
            source: *s,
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

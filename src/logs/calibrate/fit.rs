//! The fits themselves: the device-record lines (pump, valve, pitch motor,
//! sensors) and the per-dive totals.

use super::{
    Bounds, CalibrationOptions, FitDive, FitSource, FitStatus, Lsq, MIN_PUMP_DEPTH_M, Param,
    record_bands, sensor_device,
};
use crate::logs::LogsError;
use crate::logs::validate::{SpeedMode, measured_energy_j, model_energy_j};
use crate::model::{Ecm, Vehicle};

/// Result of one fit on a set of dives.
pub(super) struct Fit {
    pub(super) vehicle: Vehicle,
    pub(super) sources: Vec<(Param, FitSource)>,
    pub(super) status: FitStatus,
}

/// Model energy of each dive with vehicle `v`; `None` where the model gives none.
pub(super) fn energies(v: &Vehicle, dives: &[&FitDive]) -> Result<Vec<Option<f64>>, LogsError> {
    let ecm = Ecm::new(v)?;
    Ok(dives
        .iter()
        .map(|d| model_energy_j(&ecm, &d.flown, SpeedMode::Water).ok())
        .collect())
}

pub(super) fn set_status(status: &mut FitStatus, e: FitStatus) {
    if status.is_solved() {
        *status = e;
    }
}

/// A fit in progress: the vehicle, where each fitted value came from, and
/// the first QP that did not solve.
pub(super) struct Fitting<'a> {
    pub(super) v: Vehicle,
    pub(super) bounds: &'a Bounds,
    pub(super) sources: Vec<(Param, FitSource)>,
    pub(super) status: FitStatus,
}

impl Fitting<'_> {
    /// An LS over `ps` at the current vehicle.
    pub(super) fn lsq(&self, ps: &[Param]) -> Lsq {
        lsq_for(&self.v, ps, self.bounds)
    }

    /// Takes a QP's solution for `ps` (or its failure into the status).
    pub(super) fn apply(&mut self, ps: &[Param], r: Result<Vec<f64>, FitStatus>, src: FitSource) {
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

    pub(super) fn fixed(&self, p: Param) -> bool {
        self.sources.iter().any(|s| s.0 == p)
    }
}

/// Pump moves that describe the ECM's pump: pumping out, powered, deeper
/// than the surface pumping (the Seaglider's antenna lift is not in the ECM
/// and would drag the line).
pub(super) fn inflection_pumps(dev: &[&FitDive]) -> Vec<crate::logs::PumpMove> {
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
pub(super) fn fit_pump_lines(f: &mut Fitting, pumps: &[crate::logs::PumpMove], max_depth_m: f64) {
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
pub(super) fn fit_valve(f: &mut Fitting, dev: &[&FitDive]) {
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
pub(super) fn fit_pitch_line(f: &mut Fitting, dev: &[&FitDive]) {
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
pub(super) struct Sensitivities {
    pub(super) linear: Vec<Param>,
    pub(super) cols: Vec<Vec<f64>>,
    pub(super) usable: Vec<usize>,
}

pub(super) fn sensitivities(v: &Vehicle, dives: &[&FitDive]) -> Result<Sensitivities, LogsError> {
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
pub(super) fn fit_sensors(f: &mut Fitting, s: &Sensitivities, dives: &[&FitDive]) {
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
pub(super) fn fit_totals(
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
pub(super) fn fit(
    start: &Vehicle,
    dives: &[&FitDive],
    bounds: &Bounds,
    opts: &CalibrationOptions,
) -> Result<Fit, LogsError> {
    // Within the band of the device records of the dives fitted on (not
    // of the held-out ones).
    let bounds = &if opts.use_devices {
        bounds.with_records(record_bands(start, dives))
    } else {
        bounds.clone()
    };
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
    let pumps = inflection_pumps(&dev);
    fit_pump_lines(&mut f, &pumps, max_depth);
    // A vehicle that flies a pump table gets the one the dives fitted on
    // give (their moves binned by depth), where they span enough depth;
    // else it keeps its own. One without a table keeps the lines.
    if f.v.power.pump_table.is_some() {
        use crate::logs::own_vehicle::{PUMP_TABLE_BIN_M, pump_table};
        if let Some(mut t) = pump_table(&pumps, PUMP_TABLE_BIN_M, 200.0) {
            // Past the fitted dives' deepest move, to the rated depth, the
            // pump's hydraulic work (not the last segment, which under-costs
            // it: 23.4 J/cc at 903 m on SG561 where it spent 30.1).
            let rated = f.v.limits.rated_depth_m.unwrap_or(0.0);
            if let Some(r) = opts
                .pump_deep
                .then(|| crate::logs::own_vehicle::pump_row_past_table(&t, rated))
                .flatten()
            {
                t.push(r);
            }
            f.v.power.pump_table = Some(t);
        }
    }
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
pub(super) fn lsq_for(v: &Vehicle, ps: &[Param], bounds: &Bounds) -> Lsq {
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

//! One bounded, weighted least-squares problem as a clarabel QP, and the
//! bounds the user sets on it.

use super::{BoundSource, CalibrationOptions, FitStatus, Param};
use crate::logs::LogsError;
use crate::model::Vehicle;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};

/// One least-squares problem: rows a.theta ~ b with weights, bounds per
/// column, and rows g.theta <= h.
pub(super) struct Lsq {
    pub(super) rows: Vec<Vec<f64>>,
    pub(super) b: Vec<f64>,
    pub(super) w: Vec<f64>,
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
    pub(super) scale: Vec<f64>,
    pub(super) prior: Vec<f64>,
    pub(super) ridge: f64,
    pub(super) g: Vec<(Vec<f64>, f64)>,
}

pub(super) fn csc(rows: &[Vec<f64>], n: usize) -> CscMatrix<f64> {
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
    pub(super) fn new(n: usize) -> Self {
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

    pub(super) fn row(&mut self, a: Vec<f64>, b: f64, w: f64) {
        self.rows.push(a);
        self.b.push(b);
        self.w.push(w);
    }

    /// Solves in scaled variables x = theta / scale.
    pub(super) fn solve(&self) -> Result<Vec<f64>, FitStatus> {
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

/// The bounds of a fit: the user's (`--bound`), else the band around the
/// device records' power, else the defaults.
#[derive(Debug, Clone, Default)]
pub(super) struct Bounds {
    user: Vec<(Param, f64, f64)>,
    records: Vec<(Param, f64, f64)>,
}

impl Bounds {
    pub(super) fn of(&self, p: Param) -> (f64, f64) {
        self.with_source(p).0
    }

    /// The bounds of `p` and where they come from.
    pub(super) fn with_source(&self, p: Param) -> ((f64, f64), BoundSource) {
        let find = |v: &[(Param, f64, f64)]| v.iter().find(|b| b.0 == p).map(|b| (b.1, b.2));
        if let Some(b) = find(&self.user) {
            (b, BoundSource::User)
        } else if let Some(b) = find(&self.records) {
            (b, BoundSource::Records)
        } else {
            (p.default_bounds(), BoundSource::Default)
        }
    }

    /// These bounds with `band` (the device records' power times 1 -/+ the
    /// band fraction) on the powers the user did not bound.
    pub(super) fn with_records(&self, band: Vec<(Param, f64, f64)>) -> Bounds {
        Bounds {
            user: self.user.clone(),
            records: band,
        }
    }
}

pub(super) fn parse_bounds(v: &Vehicle, opts: &CalibrationOptions) -> Result<Bounds, LogsError> {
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
    Ok(Bounds {
        user: out,
        records: Vec::new(),
    })
}

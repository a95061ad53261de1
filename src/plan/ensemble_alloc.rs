//! Per-leg settings chosen against every member of an ensemble (issue 24):
//! the scenario allocation. Where [`super::allocate`] mixes each leg's
//! trade-off points so one ocean meets a deadline or battery, this mixes
//! them so the *members'* costs are least by the robust statistic and
//! the members meet the chance constraints, in one linear program.
//!
//! * **Candidate settings** of a leg: the points of that leg's trade-off
//!   curve (optimal flights at [`TIME_PRICES_W`], their lower convex hull)
//!   in the mean field and in every member, each departing at that ocean's
//!   clock under the reference plan, and the settings the reference plan
//!   and the seed plans (the mean field's plan tightened, its group's
//!   other candidates) fly on it; equal settings are kept once.
//! * **Flown in every member**: setting k of leg l flown on member m's leg
//!   departing at member m's clock under the reference plan (as
//!   [`super::ensemble::fly_plan_in`] flies it) gives energy `E[l,k,m]`
//!   and time `T[l,k,m]`. A setting that cannot be flown in some member
//!   (or in the mean field, whose figures plan.json shows) is excluded
//!   from its leg: a plan using it would be infinitely costly there.
//! * **The LP** over fractions `x[l,k] >= 0`, `sum_k x[l,k] = 1` (a leg
//!   flown at fractions of its length at several settings, each part's
//!   energy and time that fraction of the whole leg's, exactly as a plan's
//!   parts are summed): member m's cost `C_m = sum x[l,k] c[l,k,m]` (energy;
//!   time with a battery; energy + value x time). Objective `mean`:
//!   `min sum_m w_m C_m`; `worst`: `min z`, `z >= C_m`; `cvar(alpha)`:
//!   Rockafellar-Uryasev, `min eta + sum_m w_m s_m / (1 - alpha)`,
//!   `s_m >= C_m - eta`, `s_m >= 0`; `p90` is not convex in `x`, so the
//!   LP minimises CVaR at 0.9 (an upper bound on p90) and the choice among
//!   candidates judges the true p90.
//! * **Chance constraints** (deadline with `p_arrive_min` p, battery with
//!   `p_reserve_min`): the conservative convex approximation
//!   `CVaR_p(T_m - D) <= 0` (a Rockafellar-Uryasev block; it implies that
//!   at least p of the weight has `T_m <= D`); p = 1 is `T_m <= D` in every
//!   member; no `p_arrive_min` is CVaR at 0, the weighted mean time
//!   within the deadline.
//! * **Reading the answer**: per leg, the settings with a fraction of at
//!   least 1e-6 are kept; when more than two remain, the two largest
//!   (ties by candidate order) and the fractions renormalised. That plan,
//!   and (when a leg has two parts) the plan flying each leg's largest
//!   part alone (an interior-point answer may leave a sliver on a second
//!   setting), are flown in every member ([`super::ensemble::spreads`])
//!   and judged by the true statistic and constraints.
//! * **Currents that change in time**: the members' clocks depend on the
//!   plan, so the program is re-built with the new plan's clocks and
//!   solved again, at most [`ROUNDS`] times (stopping when the settings
//!   repeat); the round whose plan is best by
//!   [`super::ensemble::choose`] is returned. Deterministic: parallel work
//!   is collected in order.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use rayon::prelude::*;

use super::ensemble::{Robust, RobustGoal, choose, fly_legs_in, spreads};
use super::route::RouteField;
use super::{
    LegFlight, LegPart, LegPlan, Mission, Objective, Plan, PlanStatus, SearchSettings,
    TIME_PRICES_W, TradeoffCurve, fly_leg, leg_problem, optimize_leg, set_times,
};
use crate::current::Ensemble;
use crate::model::{CycleConditions, CycleModel, CycleSetting};

/// Most LP rounds for a current that changes in time.
pub const ROUNDS: usize = 3;

/// Fractions below this are read as zero.
const MIN_FRACTION: f64 = 1e-6;

/// Why there is no scenario allocation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// No allocation meets the constraints, or a leg has no setting that
    /// can be flown in every member: the reason.
    #[error("{0}")]
    Infeasible(String),
    /// The objective has no scenario allocation (least energy at a least
    /// made-good speed is met leg by leg, not by an allocation).
    #[error("objective {0} has no per-leg allocation against the members")]
    Unsupported(&'static str),
    /// The solver failed to build or solve the program.
    #[error("linear program: {0}")]
    Solver(String),
}

/// The scenario allocation's plan and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioPlan {
    /// The plan (its parts' figures are the mean field's; its members'
    /// figures are what [`super::ensemble::spreads`] reports).
    pub plan: Plan,
    /// The chosen round's candidates per leg, flown in every member.
    pub tables: Vec<LegTable>,
    /// The chosen round's mix: per leg, (candidate in `tables`, fraction).
    pub mix: Vec<Vec<(usize, f64)>>,
    /// LP rounds solved.
    pub rounds: usize,
    /// The chosen round (0-based).
    pub round: usize,
    /// The LP's optimal value in the chosen round, in the cost's units
    /// (J, or s with a battery): the statistic the program minimised (the
    /// plan's own is at least this, less the solver's tolerance, when its
    /// mix is the LP's; a leg's largest part alone may differ either way).
    pub lp_value: f64,
}

/// The members' flights of one leg's candidate settings.
#[derive(Debug, Clone, PartialEq)]
pub struct LegTable {
    /// The candidate settings flown in every member and the mean field.
    pub settings: Vec<CycleSetting>,
    /// Per setting, per member (member order): (energy J, time s) of the
    /// whole leg at that setting, departing at the member's clock.
    pub flown: Vec<Vec<(f64, f64)>>,
}

/// Per leg, (candidate, fraction).
type Mix = Vec<Vec<(usize, f64)>>;

/// One LP round's plan (or its one-part-per-leg variant): the plan,
/// tables, mix, LP value and round.
type Round = (Plan, Vec<LegTable>, Mix, f64, usize);

/// The scenario allocation of `mean` (the mission in the mean field) over
/// the members of `ens` (`members`: the mission in each member's ocean,
/// in member order) for `goal`, starting from the clocks of the first of
/// `plans` (the reference: the mean field's plan); the settings every
/// plan of `plans` (plans of the same legs) flies are candidates too.
/// See the module's notes.
pub fn scenario_plan<M: CycleModel + Sync + ?Sized>(
    model: &M,
    mean: &Mission,
    members: &[Mission],
    ens: &Ensemble,
    goal: &RobustGoal,
    plans: &[&Plan],
    settings: &SearchSettings,
) -> Result<ScenarioPlan, ScenarioError> {
    let Some(&reference) = plans.first() else {
        return Err(ScenarioError::Infeasible("no plan to start from".into()));
    };
    let prices: Vec<f64> = match mean.objective {
        Objective::EnergyAtMinMadeGood(_) => {
            return Err(ScenarioError::Unsupported("min_km_per_day"));
        }
        Objective::EnergyPlusTime(v) => {
            let mut p = TIME_PRICES_W.to_vec();
            p.push(v);
            p
        }
        _ => TIME_PRICES_W.to_vec(),
    };
    if reference.legs.iter().any(|l| l.parts.is_err()) {
        return Err(ScenarioError::Infeasible(
            "the mean field's plan has a leg that cannot be flown".into(),
        ));
    }
    let timed = std::iter::once(mean)
        .chain(members)
        .any(|m| m.legs.iter().any(super::Leg::depends_on_time));
    let clocks = clocks_of(model, reference, &mean.cond, ens);
    let mut cands = leg_candidates(model, mean, members, reference, &clocks, &prices, settings);
    // The seeds' own settings (a price of time bisected in one ocean is
    // between the curve's prices, and the chord between two of its points
    // is dearer than the curve).
    for (l, c) in cands.iter_mut().enumerate() {
        for p in plans {
            let parts = p.legs.get(l).and_then(|lp| lp.parts.as_ref().ok());
            for part in parts.into_iter().flatten() {
                if !c.contains(&part.flight.setting) {
                    c.push(part.flight.setting);
                }
            }
        }
    }
    let (mut rounds, mut n_rounds): (Vec<Round>, usize) = (Vec::new(), 0);
    let mut current = reference.clone();
    let mut last: Option<Vec<Vec<(CycleSetting, f64)>>> = None;
    for _ in 0..if timed { ROUNDS } else { 1 } {
        let clocks = clocks_of(model, &current, &mean.cond, ens);
        let tables = fly_candidates(model, &current, &cands, &clocks[1..], &mean.cond, ens)?;
        let (mix, value) = solve(&tables, ens, goal, mean.objective)?;
        let sel = settings_of(&mix, &tables);
        let plan = plan_of(model, reference, &sel, &mean.cond);
        let repeat = last.as_ref() == Some(&sel);
        n_rounds += 1;
        if mix.iter().any(|m| m.len() > 1) {
            // The interior-point answer may leave a sliver on a second
            // setting: each leg's largest part alone is judged too.
            let one: Mix = mix
                .iter()
                .map(|m| {
                    let k = m.iter().fold(m[0], |a, &b| if b.1 > a.1 { b } else { a });
                    vec![(k.0, 1.0)]
                })
                .collect();
            let p1 = plan_of(model, reference, &settings_of(&one, &tables), &mean.cond);
            rounds.push((p1, tables.clone(), one, value, n_rounds - 1));
        }
        rounds.push((plan.clone(), tables, mix, value, n_rounds - 1));
        if repeat {
            break;
        }
        last = Some(sel);
        current = plan;
    }
    let refs: Vec<&Plan> = rounds.iter().map(|p| &p.0).collect();
    let s = spreads(model, &refs, &mean.cond, ens, goal);
    let (i, _) = choose(&s, goal);
    let (plan, tables, mix, lp_value, round) = rounds.swap_remove(i);
    Ok(ScenarioPlan {
        plan,
        tables,
        mix,
        rounds: n_rounds,
        round,
        lp_value,
    })
}

/// Per leg, the settings and fractions of a mix over `tables`.
fn settings_of(mix: &[Vec<(usize, f64)>], tables: &[LegTable]) -> Vec<Vec<(CycleSetting, f64)>> {
    mix.iter()
        .zip(tables)
        .map(|(m, t)| m.iter().map(|&(k, f)| (t.settings[k], f)).collect())
        .collect()
}

/// Per ocean (the mean field first, then the members in order), each
/// leg's departure under `plan`: the plan's own times in the mean field,
/// its flight in each member there (the mean field's where the plan
/// cannot be flown in the member).
fn clocks_of<M: CycleModel + Sync + ?Sized>(
    model: &M,
    plan: &Plan,
    cond: &CycleConditions,
    ens: &Ensemble,
) -> Vec<Vec<f64>> {
    let own: Vec<f64> = plan.legs.iter().map(|l| l.depart_s).collect();
    let start = plan.start_s.unwrap_or(0.0);
    let mut out = vec![own.clone()];
    let per: Vec<Vec<f64>> = ens
        .members()
        .par_iter()
        .map(|m| match fly_legs_in(model, plan, cond, &*m.ocean) {
            Some(legs) => {
                let mut t = start;
                legs.iter()
                    .map(|&(_, dt)| {
                        let d = t;
                        t += dt;
                        d
                    })
                    .collect()
            }
            None => own.clone(),
        })
        .collect();
    out.extend(per);
    out
}

/// Per leg, the candidate settings: the trade-off curve's points of the
/// leg in the mean field and in each member (departing at that ocean's
/// `clocks` under `reference`, the mean field first), in that order,
/// equal settings once.
fn leg_candidates<M: CycleModel + Sync + ?Sized>(
    model: &M,
    mean: &Mission,
    members: &[Mission],
    reference: &Plan,
    clocks: &[Vec<f64>],
    prices: &[f64],
    settings: &SearchSettings,
) -> Vec<Vec<CycleSetting>> {
    let sources: Vec<&Mission> = std::iter::once(mean).chain(members).collect();
    let n_legs = reference.legs.len();
    let jobs: Vec<(usize, usize, f64)> = (0..n_legs)
        .flat_map(|l| {
            (0..sources.len()).flat_map(move |s| prices.iter().map(move |&mu| (l, s, mu)))
        })
        .collect();
    let found: Vec<Option<LegFlight>> = jobs
        .par_iter()
        .map(|&(l, s, mu)| {
            let m = sources[s];
            let leg = m.legs.get(l)?.departing_at(clocks[s][l]);
            optimize_leg(&leg_problem(model, m, &leg, mu), settings)
                .best
                .ok()
        })
        .collect();
    let per_src = prices.len();
    (0..n_legs)
        .map(|l| {
            let mut out: Vec<CycleSetting> = Vec::new();
            for s in 0..sources.len() {
                let at = (l * sources.len() + s) * per_src;
                let flights: Vec<LegFlight> =
                    found[at..at + per_src].iter().flatten().cloned().collect();
                for p in TradeoffCurve::from_flights(flights).points {
                    if !out.contains(&p.setting) {
                        out.push(p.setting);
                    }
                }
            }
            out
        })
        .collect()
}

/// Every candidate setting of every leg flown in every member at the
/// members' `clocks`, and in the mean field at `plan`'s own times; the
/// settings some ocean cannot fly dropped. An error names the leg none
/// of whose settings every member can fly.
fn fly_candidates<M: CycleModel + Sync + ?Sized>(
    model: &M,
    plan: &Plan,
    cands: &[Vec<CycleSetting>],
    clocks: &[Vec<f64>],
    cond: &CycleConditions,
    ens: &Ensemble,
) -> Result<Vec<LegTable>, ScenarioError> {
    let n = ens.len();
    let mut out = Vec::with_capacity(cands.len());
    for (l, (lp, settings)) in plan.legs.iter().zip(cands).enumerate() {
        let leg_in = |ocean: &dyn RouteField, t: f64| {
            let g = &lp.leg;
            let leg = ocean.leg(g.index, g.start, g.end, g.depth_cap_m, t)?;
            leg.blocked.is_none().then(|| leg.departing_at(t))
        };
        let legs: Vec<Option<super::Leg>> = (0..n)
            .into_par_iter()
            .map(|m| leg_in(&*ens.members()[m].ocean, clocks[m][l]))
            .collect();
        if let Some(m) = legs.iter().position(Option::is_none) {
            return Err(ScenarioError::Infeasible(format!(
                "leg {} leaves the field of member {} or crosses its land",
                l + 1,
                ens.members()[m].name
            )));
        }
        let mean_leg = lp.leg.departing_at(lp.depart_s);
        let jobs: Vec<(usize, usize)> = (0..settings.len())
            .flat_map(|k| (0..=n).map(move |m| (k, m)))
            .collect();
        let flown: Vec<Option<(f64, f64)>> = jobs
            .par_iter()
            .map(|&(k, m)| {
                let leg = if m == n { &mean_leg } else { legs[m].as_ref()? };
                let f = fly_leg(model, leg, &settings[k], cond).ok()?;
                Some((f.energy_j.total, f.time_s))
            })
            .collect();
        let mut table = LegTable {
            settings: Vec::new(),
            flown: Vec::new(),
        };
        for (k, s) in settings.iter().enumerate() {
            let row = &flown[k * (n + 1)..(k + 1) * (n + 1)];
            if let Some(r) = row.iter().copied().collect::<Option<Vec<(f64, f64)>>>() {
                table.settings.push(*s);
                table.flown.push(r[..n].to_vec());
            }
        }
        if table.settings.is_empty() {
            return Err(ScenarioError::Infeasible(format!(
                "leg {}: none of its {} candidate settings can be flown in every member",
                l + 1,
                settings.len()
            )));
        }
        out.push(table);
    }
    Ok(out)
}

/// A linear program in clarabel's form: equality rows first, then `<=`
/// rows; columns as (row, value) lists.
struct Lp {
    cols: Vec<Vec<(usize, f64)>>,
    q: Vec<f64>,
    b: Vec<f64>,
    n_eq: usize,
}

impl Lp {
    fn var(&mut self, cost: f64) -> usize {
        self.cols.push(Vec::new());
        self.q.push(cost);
        self.cols.len() - 1
    }
    /// A row `sum terms <= rhs` (or `= rhs` while only equalities exist).
    fn row(&mut self, terms: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        for &(j, v) in terms {
            self.cols[j].push((r, v));
        }
        self.b.push(rhs);
    }
    /// The minimiser, or `None` when infeasible.
    fn solve(self) -> Result<Option<(Vec<f64>, f64)>, ScenarioError> {
        let (m, n) = (self.b.len(), self.cols.len());
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for mut c in self.cols {
            c.sort_by_key(|e| e.0);
            for (r, v) in c {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let p = CscMatrix::<f64>::zeros((n, n));
        let cones = [ZeroConeT(self.n_eq), NonnegativeConeT(m - self.n_eq)];
        let err = |e: String| ScenarioError::Solver(e);
        let st = DefaultSettingsBuilder::default()
            .verbose(false)
            .build()
            .map_err(|e| err(format!("{e:?}")))?;
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &self.b, &cones, st)
            .map_err(|e| err(format!("{e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                Ok(Some((solver.solution.x.clone(), solver.solution.obj_val)))
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(None),
            s => Err(err(format!("status {s:?}"))),
        }
    }
}

/// A member's cost of a flight (energy, time) under `objective`.
fn cost_of(objective: Objective, (e, t): (f64, f64)) -> f64 {
    match objective {
        Objective::TimeWithBattery(_) => t,
        Objective::EnergyPlusTime(w) => e + w * t,
        _ => e,
    }
}

/// Rows that bound the tail of `g_m(x)` by 1: the Rockafellar-Uryasev
/// block `CVaR_p(g_m - 1) <= 0` (`p` 1: every member; `None`: the mean).
fn chance_rows(lp: &mut Lp, g: &[Vec<(usize, f64)>], w: &[f64], p: Option<f64>) {
    match p {
        Some(p) if p >= 1.0 - 1e-12 => {
            for gm in g {
                lp.row(gm, 1.0);
            }
        }
        None => {
            let mut t: Vec<(usize, f64)> = Vec::new();
            for (gm, wm) in g.iter().zip(w) {
                t.extend(gm.iter().map(|&(j, v)| (j, wm * v)));
            }
            lp.row(&t, 1.0);
        }
        Some(p) => {
            let eta = lp.var(0.0);
            let u: Vec<usize> = g.iter().map(|_| lp.var(0.0)).collect();
            for (gm, &um) in g.iter().zip(&u) {
                let mut t = gm.clone();
                t.extend([(eta, -1.0), (um, -1.0)]);
                lp.row(&t, 1.0);
                lp.row(&[(um, -1.0)], 0.0);
            }
            let mut t = vec![(eta, 1.0)];
            t.extend(u.iter().zip(w).map(|(&um, wm)| (um, wm / (1.0 - p))));
            lp.row(&t, 0.0);
        }
    }
}

/// Per leg, (candidate, fraction): the one LP over every leg's fractions
/// (see the module's notes), and its optimal value in the cost's units.
fn solve(
    tables: &[LegTable],
    ens: &Ensemble,
    goal: &RobustGoal,
    objective: Objective,
) -> Result<(Mix, f64), ScenarioError> {
    let n = ens.len();
    let w: Vec<f64> = ens.members().iter().map(|m| m.weight).collect();
    // Scales: the dearest member's cost of each leg's first setting, and
    // the budget, so the program's numbers are near 1.
    let c_scale = tables
        .iter()
        .map(|t| {
            t.flown[0]
                .iter()
                .map(|&f| cost_of(objective, f))
                .fold(0.0, f64::max)
        })
        .sum::<f64>()
        .max(1e-9);
    let mut lp = Lp {
        cols: Vec::new(),
        q: Vec::new(),
        b: Vec::new(),
        n_eq: tables.len(),
    };
    let mut x: Vec<Vec<usize>> = Vec::new();
    for t in tables {
        x.push(t.settings.iter().map(|_| lp.var(0.0)).collect());
    }
    for xl in &x {
        let t: Vec<(usize, f64)> = xl.iter().map(|&j| (j, 1.0)).collect();
        lp.row(&t, 1.0);
    }
    for &j in x.iter().flatten() {
        lp.row(&[(j, -1.0)], 0.0);
    }
    // Member m's scaled measure of the plan, as (variable, coefficient).
    let member_terms = |m: usize, f: &dyn Fn((f64, f64)) -> f64| -> Vec<(usize, f64)> {
        tables
            .iter()
            .zip(&x)
            .flat_map(|(t, xl)| xl.iter().zip(&t.flown).map(move |(&j, r)| (j, f(r[m]))))
            .collect()
    };
    let costs: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|m| member_terms(m, &|r| cost_of(objective, r) / c_scale))
        .collect();
    let alpha = match goal.robust {
        Robust::Cvar => goal.alpha,
        _ => 0.9,
    };
    match goal.robust {
        Robust::Mean => {
            for (cm, wm) in costs.iter().zip(&w) {
                for &(j, v) in cm {
                    lp.q[j] += wm * v;
                }
            }
        }
        Robust::Worst => {
            let z = lp.var(1.0);
            for cm in &costs {
                let mut t = cm.clone();
                t.push((z, -1.0));
                lp.row(&t, 0.0);
            }
        }
        Robust::Cvar | Robust::P90 => {
            let eta = lp.var(1.0);
            for (cm, wm) in costs.iter().zip(&w) {
                let s = lp.var(wm / (1.0 - alpha));
                let mut t = cm.clone();
                t.extend([(eta, -1.0), (s, -1.0)]);
                lp.row(&t, 0.0);
                lp.row(&[(s, -1.0)], 0.0);
            }
        }
    }
    match objective {
        Objective::EnergyWithDeadline(d) => {
            let g: Vec<_> = (0..n).map(|m| member_terms(m, &|r| r.1 / d)).collect();
            chance_rows(&mut lp, &g, &w, goal.p_arrive_min);
        }
        Objective::TimeWithBattery(b) => {
            let g: Vec<_> = (0..n).map(|m| member_terms(m, &|r| r.0 / b)).collect();
            chance_rows(&mut lp, &g, &w, goal.p_reserve_min);
        }
        _ => {}
    }
    let Some((sol, value)) = lp.solve()? else {
        return Err(ScenarioError::Infeasible(infeasible_reason(
            objective, goal,
        )));
    };
    Ok((
        x.iter().map(|xl| read_leg(xl, &sol)).collect(),
        value * c_scale,
    ))
}

/// Why no allocation meets the constraints.
fn infeasible_reason(objective: Objective, goal: &RobustGoal) -> String {
    let (what, p) = match objective {
        Objective::TimeWithBattery(_) => ("keeps within the battery", goal.p_reserve_min),
        _ => ("arrives within the deadline", goal.p_arrive_min),
    };
    let share = match p {
        Some(p) if p >= 1.0 - 1e-12 => "in every member".to_string(),
        Some(p) => format!(
            "in at least {:.0} % of the members (CVaR at {p})",
            100.0 * p
        ),
        None => "in the members' weighted mean".to_string(),
    };
    format!("no mix of the legs' candidate settings {what} {share}")
}

/// One leg's (candidate, fraction) from the LP's fractions: those of at
/// least [`MIN_FRACTION`], the two largest when more (ties by candidate
/// order), renormalised to sum to 1, in candidate order.
fn read_leg(xl: &[usize], sol: &[f64]) -> Vec<(usize, f64)> {
    let mut v: Vec<(usize, f64)> = xl
        .iter()
        .enumerate()
        .map(|(k, &j)| (k, sol[j].max(0.0)))
        .filter(|&(_, f)| f >= MIN_FRACTION)
        .collect();
    if v.is_empty() {
        // Cannot happen when the rows hold; the largest fraction then.
        let k = (0..xl.len())
            .max_by(|&a, &b| sol[xl[a]].total_cmp(&sol[xl[b]]).then(b.cmp(&a)))
            .unwrap_or(0);
        return vec![(k, 1.0)];
    }
    v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    v.truncate(2);
    v.sort_by_key(|e| e.0);
    if v.len() == 1 {
        return vec![(v[0].0, 1.0)];
    }
    let sum = v[0].1 + v[1].1;
    vec![(v[0].0, v[0].1 / sum), (v[1].0, 1.0 - v[0].1 / sum)]
}

/// The plan flying `sel` (per leg, settings and fractions) on the
/// reference's legs, its figures flown in the mean field in order (each
/// leg departing when the one before arrives there). A setting the mean
/// field cannot fly at the new moment keeps the reference clock's flight.
fn plan_of<M: CycleModel + ?Sized>(
    model: &M,
    reference: &Plan,
    sel: &[Vec<(CycleSetting, f64)>],
    cond: &CycleConditions,
) -> Plan {
    let start = reference.start_s.unwrap_or(0.0);
    let mut t = start;
    let mut legs = Vec::with_capacity(sel.len());
    for (lp, parts) in reference.legs.iter().zip(sel) {
        let fly = |at: f64| -> Option<Vec<LegPart>> {
            let leg = lp.leg.departing_at(at);
            parts
                .iter()
                .map(|&(s, fraction)| {
                    Some(LegPart {
                        fraction,
                        flight: fly_leg(model, &leg, &s, cond).ok()?,
                    })
                })
                .collect()
        };
        let parts = fly(t).or_else(|| fly(lp.depart_s)).ok_or_else(|| {
            format!(
                "leg {}: a member's setting cannot be flown in the mean field",
                lp.leg.index + 1
            )
        });
        let l = LegPlan {
            leg: lp.leg.clone(),
            parts,
            baseline: lp.baseline.clone(),
            depart_s: t,
            arrive_s: t,
        };
        t += l.time_s();
        legs.push(l);
    }
    let mut warnings = Vec::new();
    set_times(&mut legs, start, &mut warnings);
    let feasible = legs.iter().all(|l| l.parts.is_ok());
    Plan {
        name: reference.name.clone(),
        status: if feasible {
            PlanStatus::Optimal
        } else {
            PlanStatus::Infeasible
        },
        reason: None,
        shortfall: None,
        energy_j: feasible.then(|| legs.iter().map(|l| l.energy_j().total).sum()),
        time_s: feasible.then(|| legs.iter().map(|l| l.time_s()).sum()),
        distance_m: legs.iter().map(|l| l.leg.length_m).sum(),
        legs,
        baseline_energy_j: reference.baseline_energy_j,
        baseline_time_s: reference.baseline_time_s,
        objective: reference.objective,
        start_s: reference.start_s,
        warnings,
        margins: reference.margins,
    }
}

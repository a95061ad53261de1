//! Plans across an ensemble (issue 24): a plan — the legs, and on each leg
//! the settings and dive depths a glider would be sent — flown in every
//! member's own ocean, each member on its own clock; the members' figures
//! combined by weight (mean, p90, CVaR, worst; the share that arrives and
//! keeps its reserve); and the choice among candidate plans against those
//! figures. The members' currents are never averaged here.
//!
//! Weighted quantile: the members' values sorted (ties by member index),
//! the p-quantile is the first value at which the running weight reaches
//! p (the inverse of the weighted distribution function, no
//! interpolation): with eight equal members p90 is the largest but none
//! (weight 7/8 = 0.875 < 0.9) — the largest. CVaR at alpha is the mean
//! of the worst 1 - alpha of the weight (the member at the boundary
//! counted with the part of its weight inside the tail). A member in
//! which the plan cannot be flown (a leg infeasible, or out of the field)
//! counts as infinitely costly.

use rayon::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::route::RouteField;
use super::{LegPart, LegPlan, Objective, Plan, fly_leg};
use crate::current::Ensemble;
use crate::model::{CycleConditions, CycleModel};

/// Relative slack on a deadline or battery when judging a member (the
/// planner's own budgets are met to this; see `budget_overrun`).
pub const BUDGET_SLACK: f64 = 1e-6;

/// Default CVaR level.
pub const DEFAULT_ALPHA: f64 = 0.9;

/// What a plan minimises over the members' costs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Robust {
    /// The expected (weighted mean) cost.
    #[default]
    Mean,
    /// The weighted 90th percentile.
    P90,
    /// The mean of the worst 1 - alpha of the members by weight.
    Cvar,
    /// The worst member.
    Worst,
}

impl Robust {
    /// Name as written in missions and plan.json.
    pub fn name(self) -> &'static str {
        match self {
            Robust::Mean => "mean",
            Robust::P90 => "p90",
            Robust::Cvar => "cvar",
            Robust::Worst => "worst",
        }
    }
}

/// What an ensemble plan asks of the members.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustGoal {
    /// The statistic minimised.
    pub robust: Robust,
    /// CVaR level, in (0, 1).
    pub alpha: f64,
    /// Least weighted share of members arriving within the deadline.
    pub p_arrive_min: Option<f64>,
    /// Least weighted share of members keeping within the battery.
    pub p_reserve_min: Option<f64>,
}

impl Default for RobustGoal {
    fn default() -> Self {
        RobustGoal {
            robust: Robust::Mean,
            alpha: DEFAULT_ALPHA,
            p_arrive_min: None,
            p_reserve_min: None,
        }
    }
}

/// A plan flown in one member.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberRun {
    /// The member's index in the ensemble.
    pub member: usize,
    /// Energy, J; `None` when the plan cannot be flown there.
    pub energy_j: Option<f64>,
    /// Time, s; `None` when the plan cannot be flown there.
    pub time_s: Option<f64>,
    /// Flown, and within the deadline if the objective has one.
    pub arrives: bool,
    /// Flown, and within the battery if the objective has one.
    pub reserve_kept: bool,
}

/// A plan flown in every member, and the members' figures combined.
#[derive(Debug, Clone, PartialEq)]
pub struct Spread {
    /// Per member, in member order.
    pub members: Vec<MemberRun>,
    /// Weighted mean energy, J (`None` if some member cannot fly it).
    pub energy_mean_j: Option<f64>,
    /// Weighted 90th percentile of energy, J.
    pub energy_p90_j: Option<f64>,
    /// Weighted mean time, s.
    pub time_mean_s: Option<f64>,
    /// Weighted 90th percentile of time, s.
    pub time_p90_s: Option<f64>,
    /// Weighted share of members that arrive.
    pub p_arrive: f64,
    /// Weighted share of members that keep the reserve.
    pub p_reserve: f64,
    /// The statistic the goal minimises, of the objective's cost (energy;
    /// time with a battery; energy + value x time): +inf if unflyable.
    pub score: f64,
}

/// `plan` flown in `ocean` from the plan's start, its legs and each leg's
/// parts at their settings and fractions, each leg departing when the one
/// before arrives in this ocean: (energy J, time s), or `None` where a leg
/// leaves the field, crosses land or cannot be flown at its setting.
pub fn fly_plan_in<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    model: &M,
    plan: &Plan,
    cond: &CycleConditions,
    ocean: &F,
) -> Option<(f64, f64)> {
    let (mut energy, mut time) = (0.0, 0.0);
    for (e, t) in fly_legs_in(model, plan, cond, ocean)? {
        energy += e;
        time += t;
    }
    Some((energy, time))
}

/// [`fly_plan_in`] leg by leg: each leg's (energy J, time s) in `ocean`,
/// the legs departing in turn (a leg's departure is the plan's start plus
/// the times of the legs before it), or `None` as there.
pub fn fly_legs_in<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    model: &M,
    plan: &Plan,
    cond: &CycleConditions,
    ocean: &F,
) -> Option<Vec<(f64, f64)>> {
    let mut t = plan.start_s.unwrap_or(0.0);
    let mut out = Vec::with_capacity(plan.legs.len());
    for lp in &plan.legs {
        let parts = lp.parts.as_ref().ok()?;
        let l = &lp.leg;
        let leg = ocean.leg(l.index, l.start, l.end, l.depth_cap_m, t)?;
        if leg.blocked.is_some() {
            return None;
        }
        let leg = leg.departing_at(t);
        let flown: Option<Vec<LegPart>> = parts
            .iter()
            .map(|p| {
                let flight = fly_leg(model, &leg, &p.flight.setting, cond).ok()?;
                Some(LegPart {
                    fraction: p.fraction,
                    flight,
                })
            })
            .collect();
        // The plan's own sums (LegPlan's), so one ocean gives its figures.
        let lp = LegPlan {
            leg,
            parts: Ok(flown?),
            baseline: Err(String::new()),
            depart_s: t,
            arrive_s: t,
        };
        out.push((lp.energy_j().total, lp.time_s()));
        t += lp.time_s();
    }
    Some(out)
}

/// The weighted p-quantile of `values` (`None` counting as +inf): the
/// first value, sorted ascending (ties by index), at which the running
/// weight reaches `p`.
pub fn weighted_quantile(weights: &[f64], values: &[Option<f64>], p: f64) -> Option<f64> {
    let v: Vec<f64> = values.iter().map(|x| x.unwrap_or(f64::INFINITY)).collect();
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]).then(a.cmp(&b)));
    let mut run = 0.0;
    for &k in &order {
        run += weights[k];
        // Weights sum to 1 within rounding: a running sum 1e-12 short counts.
        if run >= p - 1e-12 {
            return v[k].is_finite().then_some(v[k]);
        }
    }
    order.last().and_then(|&k| v[k].is_finite().then_some(v[k]))
}

/// The weighted mean of the worst `1 - alpha` of `values` by weight.
pub fn weighted_cvar(weights: &[f64], values: &[Option<f64>], alpha: f64) -> f64 {
    let v: Vec<f64> = values.iter().map(|x| x.unwrap_or(f64::INFINITY)).collect();
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[b].total_cmp(&v[a]).then(a.cmp(&b)));
    let tail = 1.0 - alpha;
    let (mut left, mut sum) = (tail, 0.0);
    for &k in &order {
        if left <= 0.0 {
            break;
        }
        let w = weights[k].min(left);
        if v[k].is_infinite() {
            return f64::INFINITY;
        }
        sum += w * v[k];
        left -= w;
    }
    sum / (tail - left.max(0.0))
}

/// The weighted mean (`None` if any value is).
fn weighted_mean(weights: &[f64], values: &[Option<f64>]) -> Option<f64> {
    values
        .iter()
        .zip(weights)
        .map(|(v, w)| v.map(|v| v * w))
        .sum::<Option<f64>>()
}

/// The cost the objective minimises of one member's run.
fn cost(objective: Objective, r: &MemberRun) -> Option<f64> {
    let (e, t) = (r.energy_j?, r.time_s?);
    Some(match objective {
        Objective::TimeWithBattery(_) => t,
        Objective::EnergyPlusTime(w) => e + w * t,
        _ => e,
    })
}

/// `goal`'s statistic of per-member values.
fn statistic(goal: &RobustGoal, weights: &[f64], values: &[Option<f64>]) -> f64 {
    let inf = |x: Option<f64>| x.unwrap_or(f64::INFINITY);
    match goal.robust {
        Robust::Mean => inf(weighted_mean(weights, values)),
        Robust::P90 => inf(weighted_quantile(weights, values, 0.9)),
        Robust::Cvar => weighted_cvar(weights, values, goal.alpha),
        Robust::Worst => values.iter().map(|v| inf(*v)).fold(f64::MIN, f64::max),
    }
}

/// The figures of one plan from its members' runs.
fn spread_of(
    runs: Vec<MemberRun>,
    ens: &Ensemble,
    objective: Objective,
    goal: &RobustGoal,
) -> Spread {
    let w: Vec<f64> = ens.members().iter().map(|m| m.weight).collect();
    let e: Vec<Option<f64>> = runs.iter().map(|r| r.energy_j).collect();
    let t: Vec<Option<f64>> = runs.iter().map(|r| r.time_s).collect();
    let c: Vec<Option<f64>> = runs.iter().map(|r| cost(objective, r)).collect();
    let share = |f: &dyn Fn(&MemberRun) -> bool| {
        runs.iter()
            .zip(&w)
            .filter(|(r, _)| f(r))
            .map(|(_, w)| w)
            .sum::<f64>()
    };
    Spread {
        energy_mean_j: weighted_mean(&w, &e),
        energy_p90_j: weighted_quantile(&w, &e, 0.9),
        time_mean_s: weighted_mean(&w, &t),
        time_p90_s: weighted_quantile(&w, &t, 0.9),
        p_arrive: share(&|r| r.arrives),
        p_reserve: share(&|r| r.reserve_kept),
        score: statistic(goal, &w, &c),
        members: runs,
    }
}

/// One member's run of a plan flown there.
fn member_run(member: usize, flown: Option<(f64, f64)>, objective: Objective) -> MemberRun {
    let within = |v: f64, limit: f64| v <= limit * (1.0 + BUDGET_SLACK);
    match flown {
        None => MemberRun {
            member,
            energy_j: None,
            time_s: None,
            arrives: false,
            reserve_kept: false,
        },
        Some((e, t)) => MemberRun {
            member,
            energy_j: Some(e),
            time_s: Some(t),
            arrives: match objective {
                Objective::EnergyWithDeadline(d) => within(t, d),
                _ => true,
            },
            reserve_kept: match objective {
                Objective::TimeWithBattery(b) => within(e, b),
                _ => true,
            },
        },
    }
}

/// Each plan of `plans` flown in every member, (plan, member) pairs in
/// parallel and collected in order (the same for any thread count),
/// judged against each plan's own objective.
pub fn spreads<M: CycleModel + Sync + ?Sized>(
    model: &M,
    plans: &[&Plan],
    cond: &CycleConditions,
    ens: &Ensemble,
    goal: &RobustGoal,
) -> Vec<Spread> {
    let n = ens.len();
    let jobs: Vec<(usize, usize)> = (0..plans.len())
        .flat_map(|p| (0..n).map(move |k| (p, k)))
        .collect();
    let flown: Vec<Option<(f64, f64)>> = jobs
        .par_iter()
        .map(|&(p, k)| fly_plan_in(model, plans[p], cond, &*ens.members()[k].ocean))
        .collect();
    plans
        .iter()
        .enumerate()
        .map(|(p, plan)| {
            let runs = (0..n)
                .map(|k| member_run(k, flown[p * n + k], plan.objective))
                .collect();
            spread_of(runs, ens, plan.objective, goal)
        })
        .collect()
}

/// The figures of a plan whose members flew it to `flown` (energy J, time
/// s per member in order; `None` where it cannot be flown there), judged
/// against `objective` and `goal`: exactly what [`spreads`] gives for such
/// runs. `merge` re-derives a share report's figures with it, so a share
/// whose summary was edited apart from its members' figures is refused.
pub fn spread_from(
    flown: &[Option<(f64, f64)>],
    ens: &Ensemble,
    objective: Objective,
    goal: &RobustGoal,
) -> Spread {
    let runs = flown
        .iter()
        .enumerate()
        .map(|(k, f)| member_run(k, *f, objective))
        .collect();
    spread_of(runs, ens, objective, goal)
}

/// Whether a spread meets the goal's chance constraints.
pub fn meets(s: &Spread, goal: &RobustGoal) -> bool {
    goal.p_arrive_min.is_none_or(|p| s.p_arrive >= p - 1e-12)
        && goal.p_reserve_min.is_none_or(|p| s.p_reserve >= p - 1e-12)
}

/// The candidate to fly: the least score among those that meet the chance
/// constraints (the first of equals); when none does, the one arriving
/// and keeping its reserve in the most members (then the least score),
/// with why it falls short.
pub fn choose(spreads: &[Spread], goal: &RobustGoal) -> (usize, Option<String>) {
    let better = |a: &Spread, b: &Spread| a.score < b.score;
    let mut best: Option<usize> = None;
    for (i, s) in spreads.iter().enumerate() {
        if meets(s, goal) && best.is_none_or(|b| better(s, &spreads[b])) {
            best = Some(i);
        }
    }
    if let Some(b) = best {
        return (b, None);
    }
    let key = |s: &Spread| (s.p_arrive.min(1.0) + s.p_reserve.min(1.0), -s.score);
    let mut b = 0;
    for (i, s) in spreads.iter().enumerate() {
        let (ki, kb) = (key(s), key(&spreads[b]));
        if ki.0 > kb.0 || (ki.0 == kb.0 && ki.1 > kb.1) {
            b = i;
        }
    }
    let s = &spreads[b];
    let mut why = Vec::new();
    if let Some(p) = goal.p_arrive_min.filter(|p| s.p_arrive < p - 1e-12) {
        why.push(format!(
            "the best candidate plan arrives within the deadline in {:.0} % of the members (by weight), below objective.p_arrive_min {:.0} %",
            100.0 * s.p_arrive,
            100.0 * p
        ));
    }
    if let Some(p) = goal.p_reserve_min.filter(|p| s.p_reserve < p - 1e-12) {
        why.push(format!(
            "the best candidate plan keeps within the battery in {:.0} % of the members (by weight), below objective.p_reserve_min {:.0} %",
            100.0 * s.p_reserve,
            100.0 * p
        ));
    }
    (b, Some(why.join("; ")))
}

/// Budgets tightened by these factors give the extra candidates of a
/// plan with a deadline or battery (a plan that just meets the deadline in
/// one ocean misses it in a slower member).
pub const TIGHTEN: &[f64] = &[0.98, 0.95, 0.9];

/// The objective with its budget scaled by `f` (`None`: no budget).
pub fn tightened(objective: Objective, f: f64) -> Option<Objective> {
    match objective {
        Objective::EnergyWithDeadline(d) => Some(Objective::EnergyWithDeadline(d * f)),
        Objective::TimeWithBattery(b) => Some(Objective::TimeWithBattery(b * f)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_quantiles_by_hand() {
        let w = [0.125; 8];
        let v: Vec<Option<f64>> = (1..=8).map(|k| Some(k as f64)).collect();
        // 7/8 = 0.875 < 0.9: the eighth value.
        assert_eq!(weighted_quantile(&w, &v, 0.9), Some(8.0));
        assert_eq!(weighted_quantile(&w, &v, 0.5), Some(4.0));
        // CVaR 0.75: the mean of the worst quarter, 7 and 8.
        assert!((weighted_cvar(&w, &v, 0.75) - 7.5).abs() < 1e-12);
        // CVaR 0.9: 0.1 of weight, all inside member 8.
        assert!((weighted_cvar(&w, &v, 0.9) - 8.0).abs() < 1e-12);
        let w2 = [0.5, 0.3, 0.2];
        let v2 = [Some(3.0), None, Some(1.0)];
        assert_eq!(weighted_quantile(&w2, &v2, 0.5), Some(3.0));
        assert_eq!(weighted_quantile(&w2, &v2, 0.9), None);
        assert_eq!(weighted_mean(&w2, &v2), None);
    }
}

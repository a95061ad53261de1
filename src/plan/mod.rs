//! Mission planning on top of the model: legs and their geometry, crabbing
//! and ground speed, the leg cost, the per-leg search (argmin) and the
//! deadline or battery allocation (clarabel).
//!
//! Time: the mission starts at `Mission::start_s`; legs are flown in order
//! and each departs when the one before arrives. With a current that does
//! not change in time the legs are independent and planned in parallel;
//! with one that does, each leg is planned at its own departure moment, in
//! order (see docs/mission-format.md for how budgets handle it).

pub mod allocate;
pub mod clock;
pub mod doc;
pub mod ensemble;
pub mod ensemble_alloc;
pub mod envelope;
pub mod geometry;
pub mod leg;
pub mod mission;
pub mod objective;
pub mod route;
pub mod search;
pub mod simplex;
pub mod waypoints;
pub mod zones;

use rayon::prelude::*;

use crate::model::{CycleModel, EnergyBreakdown, Margins};

pub use allocate::{Budget, TIME_PRICES_W, TradeoffCurve};
pub use envelope::binding_constraints;
pub use geometry::Position;
pub use leg::{Leg, LegFlight, LegInfeasibility, WaypointTag, fly_leg};
pub use mission::{
    MIN_LEG_LENGTH_M, Mission, MissionError, MissionInput, RouteMode, WaterArea, WaterUse, Waypoint,
};
pub use objective::{made_good_mps, objective_binding};
pub use search::{LegProblem, SearchBounds, SearchSettings, optimize_leg};
pub use zones::{Zone, ZoneError, Zones};

/// What a mission asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// Least energy.
    Energy,
    /// Least energy with the whole mission done within this time, s.
    EnergyWithDeadline(f64),
    /// Least time with at most this much energy, J.
    TimeWithBattery(f64),
    /// Least energy with every leg made good at no less than this speed
    /// over ground, m/s (surface time included; a mission's
    /// `min_km_per_day` / 86.4).
    EnergyAtMinMadeGood(f64),
    /// Least energy + this value of time x time on every leg, W (J per s;
    /// a mission's `value_of_time_j_per_h` / 3600).
    EnergyPlusTime(f64),
}

/// How the plan came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStatus {
    /// Every leg planned within every limit (and budget).
    Optimal,
    /// At least one leg has no feasible setting.
    Infeasible,
    /// The fastest feasible plan is still later than the deadline.
    DeadlineMissed,
    /// The most frugal feasible plan still needs more than the battery.
    BatteryShort,
}

impl PlanStatus {
    /// Name as written in plan files.
    pub fn name(self) -> &'static str {
        match self {
            PlanStatus::Optimal => "optimal",
            PlanStatus::Infeasible => "infeasible",
            PlanStatus::DeadlineMissed => "deadline_missed",
            PlanStatus::BatteryShort => "battery_short",
        }
    }
}

/// One part of a leg flown at one setting (a leg has one, or two when the
/// allocation splits it).
#[derive(Debug, Clone, PartialEq)]
pub struct LegPart {
    /// Fraction of the leg's length, 0..1.
    pub fraction: f64,
    /// The flight over the whole leg at this setting (scale by `fraction`).
    pub flight: LegFlight,
}

/// A planned leg.
#[derive(Debug, Clone, PartialEq)]
pub struct LegPlan {
    /// The leg.
    pub leg: Leg,
    /// Its parts, or why it cannot be flown.
    pub parts: Result<Vec<LegPart>, String>,
    /// The baseline setting flown on this leg, or why it cannot be.
    pub baseline: Result<LegFlight, String>,
    /// When the glider starts the leg, s since 1970 UTC (or since the start).
    pub depart_s: f64,
    /// When it reaches the leg's end, s (the departure for an infeasible leg).
    pub arrive_s: f64,
}

impl LegPlan {
    /// Energy by unit over the leg, J (zero if infeasible).
    pub fn energy_j(&self) -> EnergyBreakdown {
        match &self.parts {
            Ok(p) => p.iter().fold(EnergyBreakdown::default(), |a, x| {
                a.add(&x.flight.energy_j.scaled(x.fraction))
            }),
            Err(_) => EnergyBreakdown::default(),
        }
    }
    /// Time over the leg, s (zero if infeasible).
    pub fn time_s(&self) -> f64 {
        self.parts.as_ref().map_or(0.0, |p| {
            p.iter().map(|x| x.fraction * x.flight.time_s).sum()
        })
    }
    /// Cycles over the leg (fractional).
    pub fn cycles(&self) -> f64 {
        self.parts.as_ref().map_or(0.0, |p| {
            p.iter().map(|x| x.fraction * x.flight.cycles).sum()
        })
    }

    /// Whole dives the glider flies on the leg: the fractional cycles
    /// rounded up (a glider surfaces only at the end of a dive); `None`
    /// when the leg cannot be flown.
    pub fn dives(&self) -> Option<u64> {
        let c = self.parts.as_ref().ok().map(|_| self.cycles())?;
        // A count within 1e-9 of a whole number is that number, not one more.
        Some((c - 1e-9).ceil().max(1.0) as u64)
    }

    /// Energy and time of those whole dives, (J, s): the leg's figures plus
    /// the rest of the last dive, flown at the last part's setting.
    pub fn dives_energy_time(&self) -> Option<(f64, f64)> {
        let parts = self.parts.as_ref().ok()?;
        let last = &parts.last()?.flight;
        let extra = self.dives()? as f64 - self.cycles();
        let per_cycle_s = last.time_s / last.cycles;
        Some((
            self.energy_j().total + extra * last.cycle_energy_j.total,
            self.time_s() + extra * per_cycle_s,
        ))
    }
}

/// The plan of a mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Name of the mission.
    pub name: String,
    /// Outcome.
    pub status: PlanStatus,
    /// Why, when not optimal.
    pub reason: Option<String>,
    /// Deadline shortfall, s, or battery shortfall, J, when a budget cannot be met.
    pub shortfall: Option<f64>,
    /// The legs.
    pub legs: Vec<LegPlan>,
    /// Total energy, J; `None` when a leg cannot be flown (no total means
    /// anything then).
    pub energy_j: Option<f64>,
    /// Total time, s; `None` when a leg cannot be flown.
    pub time_s: Option<f64>,
    /// Total distance, m.
    pub distance_m: f64,
    /// Baseline energy over all legs, J, when the baseline flies every leg.
    pub baseline_energy_j: Option<f64>,
    /// Baseline time over all legs, s, when the baseline flies every leg.
    pub baseline_time_s: Option<f64>,
    /// What was minimised.
    pub objective: Objective,
    /// When the mission starts, s since 1970 UTC (`None`: times count from 0).
    pub start_s: Option<f64>,
    /// Things the pilot should know that do not stop the plan (a current
    /// held past its last time step, times past an infeasible leg).
    pub warnings: Vec<String>,
    /// The margins the plan keeps on the vehicle's limits (each flight's
    /// `margins_kept` says by how much it keeps them).
    pub margins: Margins,
}

impl Plan {
    /// Saving against the baseline in the minimised quantity (energy, or
    /// time when minimising time), percent.
    pub fn saving_percent(&self) -> Option<f64> {
        let (b, v) = match self.objective {
            Objective::TimeWithBattery(_) => (self.baseline_time_s?, self.time_s?),
            Objective::EnergyPlusTime(w) => (
                self.baseline_energy_j? + w * self.baseline_time_s?,
                self.energy_j? + w * self.time_s?,
            ),
            _ => (self.baseline_energy_j?, self.energy_j?),
        };
        (self.status != PlanStatus::Infeasible && b > 0.0).then(|| 100.0 * (b - v) / b)
    }
}

/// One leg's search problem at a price of time, W, in the mission's box
/// capped for the leg.
pub(crate) fn leg_problem<'a, M: CycleModel + ?Sized>(
    model: &'a M,
    mission: &Mission,
    leg: &'a Leg,
    time_weight_w: f64,
) -> LegProblem<'a, M> {
    let mut bounds = mission.bounds;
    // The rated depth (less its margin) and the density model's range cap
    // every leg, so the search spends no effort past them.
    bounds.depth_m.1 = bounds
        .depth_m
        .1
        .min(leg.depth_cap_m)
        .min(model.ecm().max_dive_depth_m());
    LegProblem {
        model,
        leg,
        cond: mission.cond,
        bounds,
        symmetric: mission.symmetric,
        time_weight_w,
    }
}

/// Per leg: flights by price of time (price order), why none (if so).
type LegRun = (Vec<LegFlight>, Option<String>);

/// One leg's searches at each price of time, in price order, and why none
/// was feasible, if so. Prices run in parallel when `parallel`.
fn leg_flights<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    leg: &Leg,
    prices: &[f64],
    settings: &SearchSettings,
    parallel: bool,
) -> LegRun {
    let run = |mu: &f64| optimize_leg(&leg_problem(model, mission, leg, *mu), settings).best;
    let results: Vec<Result<LegFlight, String>> = if parallel {
        prices.par_iter().map(run).collect()
    } else {
        prices.iter().map(run).collect()
    };
    let mut flights = Vec::new();
    let mut reason = None;
    for r in results {
        match r {
            Ok(f) => flights.push(f),
            Err(e) => {
                reason.get_or_insert(e);
            }
        }
    }
    (flights, reason)
}

/// The baseline setting flown on a leg (its depth capped for the leg).
fn baseline_flight<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    leg: &Leg,
) -> Result<LegFlight, String> {
    if let Some(why) = &leg.blocked {
        return Err(why.clone());
    }
    let mut base = mission.baseline;
    base.depth_m = base
        .depth_m
        .min(leg.depth_cap_m)
        .min(model.ecm().max_dive_depth_m())
        .min(model.ecm().vehicle().envelope.depth_cap_m());
    fly_leg(model, leg, &base, &mission.cond).map_err(|e| e.to_string())
}

/// Searches every leg: in parallel when the current does not change in
/// time, else in order, each leg departing when the least-energy flight of
/// the one before arrives. Returns the legs as searched (with their
/// departure), their runs and their baseline flights.
fn search_legs<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    prices: &[f64],
    settings: &SearchSettings,
    progress: &(dyn Fn() + Sync),
) -> (Vec<Leg>, Vec<LegRun>, Vec<Result<LegFlight, String>>) {
    let start = mission.start_s.unwrap_or(0.0);
    let timed = mission.legs.iter().any(Leg::depends_on_time);
    if !timed {
        let per_leg: Vec<(LegRun, Result<LegFlight, String>)> = mission
            .legs
            .par_iter()
            .map(|leg| {
                let leg = leg.departing_at(start);
                let run = leg_flights(model, mission, &leg, prices, settings, false);
                let base = baseline_flight(model, mission, &leg);
                progress();
                (run, base)
            })
            .collect();
        let (runs, bases) = per_leg.into_iter().unzip();
        let legs = mission.legs.iter().map(|l| l.departing_at(start)).collect();
        return (legs, runs, bases);
    }
    let (mut t, mut t_base) = (start, start);
    let (mut legs, mut runs, mut bases) = (Vec::new(), Vec::new(), Vec::new());
    for leg in &mission.legs {
        let leg = leg.departing_at(t);
        let run = leg_flights(model, mission, &leg, prices, settings, true);
        t += run.0.first().map_or(0.0, |f| f.time_s);
        let base = baseline_flight(model, mission, &leg.departing_at(t_base));
        t_base += base.as_ref().map_or(0.0, |f| f.time_s);
        progress();
        legs.push(leg);
        runs.push(run);
        bases.push(base);
    }
    (legs, runs, bases)
}

/// Plans a mission. Legs run in parallel (rayon) when the current does not
/// change in time and in order when it does; results are collected in leg
/// order, so the plan is the same for any thread count. `progress` is
/// called once per finished leg (from worker threads).
pub fn plan_mission<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    settings: &SearchSettings,
    progress: &(dyn Fn() + Sync),
) -> Result<Plan, allocate::AllocateError> {
    let timed = mission.legs.iter().any(Leg::depends_on_time);
    // A budget in a current that changes in time is met by a price of time
    // on legs planned in order (below), not by traced curves.
    let value_w;
    let prices: &[f64] = match mission.objective {
        Objective::Energy | Objective::EnergyAtMinMadeGood(_) => &[0.0],
        Objective::EnergyPlusTime(v) => {
            value_w = [v];
            &value_w
        }
        _ if timed => &[0.0],
        _ => allocate::TIME_PRICES_W,
    };
    let (searched, runs, bases) = search_legs(model, mission, prices, settings, progress);
    let mut status = PlanStatus::Optimal;
    let mut reason = None;
    let mut shortfall = None;
    let mut legs = Vec::with_capacity(runs.len());
    let mut curves = Vec::new();
    for ((leg, (flights, why)), baseline) in searched.into_iter().zip(runs).zip(bases) {
        let parts = if flights.is_empty() {
            status = PlanStatus::Infeasible;
            let why = why.unwrap_or_else(|| "no feasible setting".into());
            reason.get_or_insert(format!("leg {}: {why}", leg.index + 1));
            Err(why)
        } else {
            // The least-energy flight is the price-0 one, first in the list.
            let best = flights[0].clone();
            curves.push(TradeoffCurve::from_flights(flights));
            Ok(vec![LegPart {
                fraction: 1.0,
                flight: best,
            }])
        };
        let depart_s = leg.depart_s;
        legs.push(LegPlan {
            leg,
            parts,
            baseline,
            depart_s,
            arrive_s: depart_s,
        });
    }
    let mut warnings = Vec::new();
    if status == PlanStatus::Optimal {
        let budget = match mission.objective {
            Objective::Energy | Objective::EnergyPlusTime(_) => None,
            Objective::EnergyAtMinMadeGood(min_mps) => {
                reason = objective::meet_min_speed(model, mission, &mut legs, min_mps, settings);
                if reason.is_some() {
                    status = PlanStatus::Infeasible;
                }
                None
            }
            Objective::EnergyWithDeadline(d) => Some(Budget::Deadline(d)),
            Objective::TimeWithBattery(b) => Some(Budget::Battery(b)),
        };
        if let Some(budget) = budget {
            if timed {
                (status, reason, shortfall) =
                    budget_in_time(model, mission, &mut legs, budget, settings);
            } else {
                (status, reason, shortfall) = allocate_budget(&mut legs, &curves, budget)?;
            }
        }
    }
    let start = mission.start_s.unwrap_or(0.0);
    set_times(&mut legs, start, &mut warnings);
    let feasible = status != PlanStatus::Infeasible;
    let energy_j = feasible.then(|| legs.iter().map(|l| l.energy_j().total).sum());
    let time_s = feasible.then(|| legs.iter().map(|l| l.time_s()).sum());
    let distance_m = legs.iter().map(|l| l.leg.length_m).sum();
    if let Some(w) = budget_overrun(
        mission.objective,
        status,
        time_s.unwrap_or(0.0),
        energy_j.unwrap_or(0.0),
    ) {
        warnings.push(w);
    }
    let baseline_energy_j = legs
        .iter()
        .map(|l| l.baseline.as_ref().ok().map(|f| f.energy_j.total))
        .sum::<Option<f64>>();
    let baseline_time_s = legs
        .iter()
        .map(|l| l.baseline.as_ref().ok().map(|f| f.time_s))
        .sum::<Option<f64>>();
    Ok(Plan {
        name: mission.name.clone(),
        status,
        reason,
        shortfall,
        legs,
        energy_j,
        time_s,
        distance_m,
        baseline_energy_j,
        baseline_time_s,
        objective: mission.objective,
        start_s: mission.start_s,
        warnings,
        margins: *model.ecm().margins(),
    })
}

/// A warning when a plan whose budget the allocation met goes past it once
/// its parts are flown at the moments the glider is there (a current that
/// changes in time; see docs/mission-format.md).
fn budget_overrun(
    objective: Objective,
    status: PlanStatus,
    time_s: f64,
    energy_j: f64,
) -> Option<String> {
    if status != PlanStatus::Optimal {
        return None;
    }
    match objective {
        Objective::EnergyWithDeadline(d) if time_s > d * (1.0 + 1e-6) => Some(format!(
            "flown at the moments the glider is there the plan takes {:.2} h, {:.1} min past the deadline",
            time_s / 3600.0,
            (time_s - d) / 60.0
        )),
        Objective::TimeWithBattery(b) if energy_j > b * (1.0 + 1e-6) => Some(format!(
            "flown at the moments the glider is there the plan needs {:.1} kJ, {:.2} kJ more than the battery",
            energy_j / 1e3,
            (energy_j - b) / 1e3
        )),
        _ => None,
    }
}

/// Status, reason and shortfall of a budgeted plan.
type Outcome = (PlanStatus, Option<String>, Option<f64>);

/// Allocates the budget over the legs' curves and sets their parts: the
/// LP's mix, or the budget's best effort with the shortfall.
fn allocate_budget(
    legs: &mut [LegPlan],
    curves: &[TradeoffCurve],
    budget: Budget,
) -> Result<Outcome, allocate::AllocateError> {
    if let Some(alloc) = allocate::allocate(curves, budget)? {
        for (lp, (curve, mix)) in legs.iter_mut().zip(curves.iter().zip(alloc)) {
            lp.parts = Ok(mix
                .into_iter()
                .map(|(k, f)| LegPart {
                    fraction: f,
                    flight: curve.points[k].clone(),
                })
                .collect());
        }
        return Ok((PlanStatus::Optimal, None, None));
    }
    // Fly the budget's best effort and say by how much it falls short.
    let (pick_fast, total, limit): (bool, f64, f64) = match budget {
        Budget::Deadline(d) => (true, curves.iter().map(|c| c.min_time_s()).sum(), d),
        Budget::Battery(b) => (false, curves.iter().map(|c| c.min_energy_j()).sum(), b),
    };
    for (lp, curve) in legs.iter_mut().zip(curves) {
        let k = if pick_fast { 0 } else { curve.points.len() - 1 };
        lp.parts = Ok(vec![LegPart {
            fraction: 1.0,
            flight: curve.points[k].clone(),
        }]);
    }
    let reason = if pick_fast {
        format!(
            "the fastest feasible plan takes {:.1} h, {:.1} h past the deadline",
            total / 3600.0,
            (total - limit) / 3600.0
        )
    } else {
        format!(
            "the least-energy plan needs {:.1} kJ, {:.1} kJ more than the battery",
            total / 1e3,
            (total - limit) / 1e3
        )
    };
    let status = if pick_fast {
        PlanStatus::DeadlineMissed
    } else {
        PlanStatus::BatteryShort
    };
    Ok((status, Some(reason), Some(total - limit)))
}

/// Bisection steps on the price of time for a current that changes in time.
const PRICE_STEPS: usize = 40;

/// Legs flown in order: flights (or why not), total time s, energy J.
type Run = (Vec<Result<LegFlight, String>>, f64, f64);

/// Most partial plans kept at each waypoint by the label search.
const LABELS: usize = 8;

/// One partial plan of the label search: arrival, s since 1970 UTC, energy
/// so far, J, and the flights.
#[derive(Clone)]
struct Label {
    arrive_s: f64,
    energy_j: f64,
    flights: Vec<LegFlight>,
}

/// The least-energy (deadline) or fastest (battery) plan that keeps the
/// budget among paths that fly each leg at any price of time: partial
/// plans are carried from waypoint to waypoint, kept on their time-energy
/// Pareto front and thinned to [`LABELS`] spread along it.
fn best_label_path<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    budget: Budget,
    settings: &SearchSettings,
) -> Option<Run> {
    let start = mission.start_s.unwrap_or(0.0);
    let mut labels = vec![Label {
        arrive_s: start,
        energy_j: 0.0,
        flights: Vec::new(),
    }];
    for leg in &mission.legs {
        let jobs: Vec<(usize, f64)> = (0..labels.len())
            .flat_map(|i| allocate::TIME_PRICES_W.iter().map(move |&mu| (i, mu)))
            .collect();
        let found: Vec<Option<Label>> = jobs
            .par_iter()
            .map(|&(i, mu)| {
                let l = &labels[i];
                let leg = leg.departing_at(l.arrive_s);
                let f = optimize_leg(&leg_problem(model, mission, &leg, mu), settings)
                    .best
                    .ok()?;
                let mut flights = l.flights.clone();
                let (t, e) = (l.arrive_s + f.time_s, l.energy_j + f.energy_j.total);
                flights.push(f);
                Some(Label {
                    arrive_s: t,
                    energy_j: e,
                    flights,
                })
            })
            .collect();
        let mut next: Vec<Label> = found.into_iter().flatten().collect();
        next.sort_by(|a, b| {
            a.arrive_s
                .total_cmp(&b.arrive_s)
                .then(a.energy_j.total_cmp(&b.energy_j))
        });
        let mut front: Vec<Label> = Vec::new();
        for l in next {
            if front.last().is_none_or(|f| l.energy_j < f.energy_j) {
                front.push(l);
            }
        }
        if front.is_empty() {
            return None;
        }
        if front.len() > LABELS {
            let n = front.len();
            front = (0..LABELS)
                .map(|k| front[(k * (n - 1) + (LABELS - 1) / 2) / (LABELS - 1)].clone())
                .collect();
        }
        labels = front;
    }
    let keeps = |l: &Label| match budget {
        Budget::Deadline(d) => l.arrive_s - start <= d,
        Budget::Battery(b) => l.energy_j <= b,
    };
    let best = labels
        .into_iter()
        .filter(keeps)
        .min_by(|a, b| match budget {
            Budget::Deadline(_) => a.energy_j.total_cmp(&b.energy_j),
            Budget::Battery(_) => a.arrive_s.total_cmp(&b.arrive_s),
        })?;
    Some((
        best.flights.into_iter().map(Ok).collect(),
        best.arrive_s - start,
        best.energy_j,
    ))
}

/// Every leg flown in order at one price of time, each optimised at the
/// moment the one before arrives: the flights (or why not) and the totals.
fn in_order_at_price<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    mu: f64,
    settings: &SearchSettings,
) -> Run {
    let mut t = mission.start_s.unwrap_or(0.0);
    let (mut time, mut energy) = (0.0, 0.0);
    let mut out = Vec::with_capacity(mission.legs.len());
    for leg in &mission.legs {
        let leg = leg.departing_at(t);
        let f = optimize_leg(&leg_problem(model, mission, &leg, mu), settings).best;
        if let Ok(f) = &f {
            t += f.time_s;
            time += f.time_s;
            energy += f.energy_j.total;
        }
        out.push(f);
    }
    (out, time, energy)
}

/// The budget with a current that changes in time: one price of time for
/// every leg (the allocation LP's own optimality condition), the legs
/// planned in order at that price so each is costed when the glider is
/// there, and the price bisected until the plan just meets the budget.
/// See docs/mission-format.md for how near this is to the best plan.
fn budget_in_time<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    legs: &mut [LegPlan],
    budget: Budget,
    settings: &SearchSettings,
) -> Outcome {
    let run = |mu: f64| in_order_at_price(model, mission, mu, settings);
    // Whether a run keeps the budget.
    let keeps = |r: &Run| match budget {
        Budget::Deadline(d) => r.0.iter().all(Result::is_ok) && r.1 <= d,
        Budget::Battery(b) => r.0.iter().all(Result::is_ok) && r.2 <= b,
    };
    let (cheap, dear) = (run(0.0), run(1e6));
    let chosen = match budget {
        Budget::Deadline(_) if keeps(&cheap) => Ok(cheap),
        Budget::Deadline(_) if !keeps(&dear) => Err(dear),
        Budget::Battery(_) if keeps(&dear) => Ok(dear),
        Budget::Battery(_) if !keeps(&cheap) => Err(cheap),
        _ => {
            // Bisect the price in log space between a run that keeps the
            // budget and one that does not; the keeping end is flown.
            let (mut lo, mut hi) = (1e-3f64.ln(), 1e6f64.ln());
            let mut kept = match budget {
                Budget::Deadline(_) => dear,
                Budget::Battery(_) => cheap,
            };
            for _ in 0..PRICE_STEPS {
                let mid = 0.5 * (lo + hi);
                let r = run(mid.exp());
                let ok = keeps(&r);
                // Deadline: dearer time keeps it; battery: cheaper time does.
                match (budget, ok) {
                    (Budget::Deadline(_), true) | (Budget::Battery(_), false) => hi = mid,
                    _ => lo = mid,
                }
                if ok {
                    kept = r;
                }
                if hi - lo < 1e-4 {
                    break;
                }
            }
            Ok(kept)
        }
    };
    // Legs may be worth different prices (hurrying early can buy a better
    // current later): the best path of the label search, if better.
    let chosen = match chosen {
        Ok(r) => {
            let objective = |r: &Run| match budget {
                Budget::Deadline(_) => r.2,
                Budget::Battery(_) => r.1,
            };
            match best_label_path(model, mission, budget, settings) {
                Some(l) if objective(&l) < objective(&r) => Ok(l),
                _ => Ok(r),
            }
        }
        e => e,
    };
    let (flights, outcome) = match chosen {
        Ok(r) => (r.0, (PlanStatus::Optimal, None, None)),
        Err(r) => {
            let (status, total, limit, what) = match budget {
                Budget::Deadline(d) => (PlanStatus::DeadlineMissed, r.1, d, "deadline"),
                Budget::Battery(b) => (PlanStatus::BatteryShort, r.2, b, "battery"),
            };
            let reason = match budget {
                Budget::Deadline(_) => format!(
                    "the fastest feasible plan takes {:.1} h, {:.1} h past the {what}",
                    total / 3600.0,
                    (total - limit) / 3600.0
                ),
                Budget::Battery(_) => format!(
                    "the least-energy plan needs {:.1} kJ, {:.1} kJ more than the {what}",
                    total / 1e3,
                    (total - limit) / 1e3
                ),
            };
            (r.0, (status, Some(reason), Some(total - limit)))
        }
    };
    for (lp, f) in legs.iter_mut().zip(flights) {
        lp.parts = f.map(|flight| {
            vec![LegPart {
                fraction: 1.0,
                flight,
            }]
        });
    }
    outcome
}

/// Sets each leg's departure and arrival, legs in order from `start`, and
/// warns where a leg runs past its current's last time step, or where the
/// times of legs whose current changes in time follow an infeasible leg.
fn set_times(legs: &mut [LegPlan], start: f64, warnings: &mut Vec<String>) {
    let mut t = start;
    let mut infeasible: Option<usize> = None;
    let mut warned = false;
    for lp in legs.iter_mut() {
        lp.depart_s = t;
        t += lp.time_s();
        lp.arrive_s = t;
        lp.leg.depart_s = lp.depart_s;
        if let Some(last) = lp.leg.last_time_s()
            && lp.arrive_s > last
            && lp.parts.is_ok()
        {
            warnings.push(format!(
                "leg {} ends {:.1} h past the current's last time step; the last step is held",
                lp.leg.index + 1,
                (lp.arrive_s - last) / 3600.0
            ));
        }
        if let Some(k) = infeasible
            && !warned
            && lp.leg.depends_on_time()
        {
            warnings.push(format!(
                "times from leg {} on count leg {k} (infeasible) as taking no time",
                lp.leg.index + 1
            ));
            warned = true;
        }
        if lp.parts.is_err() {
            infeasible.get_or_insert(lp.leg.index + 1);
        }
    }
}

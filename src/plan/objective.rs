//! Objectives a pilot states on top of least energy (issue 21): every leg
//! made good at no less than K km/day, met per leg by the least price of
//! time whose flight is fast enough (the Lagrangian of "least energy with
//! the leg's time at most its length / K", bisected), and what binds a leg
//! there.

use rayon::prelude::*;

use super::{Leg, LegFlight, LegPart, LegPlan, Mission, Objective, SearchSettings, optimize_leg};
use crate::model::CycleModel;

/// Prices of time the bisection searches between, W: from next to nothing
/// to effectively least time.
const PRICE_RANGE_W: (f64, f64) = (1e-3, 1e6);

/// The bisection stops when the price is known to this fraction (of its
/// log), or after [`PRICE_STEPS`] steps.
const PRICE_TOL: f64 = 1e-3;

/// Most bisection steps per leg.
const PRICE_STEPS: usize = 40;

/// A leg is "on" its km/day when it makes good within this fraction above it.
pub const MADE_GOOD_BINDING_FRACTION: f64 = 0.005;

/// Speed made good along a leg by a flight, m/s: length over the flight's
/// time, surface time included.
pub fn made_good_mps(leg: &Leg, f: &LegFlight) -> f64 {
    leg.length_m / f.time_s
}

/// Km per day of a speed in m/s.
fn km_per_day(mps: f64) -> f64 {
    mps * 86.4
}

/// The least-energy flight of one leg that makes good at least `min_mps`,
/// starting from its least-energy flight `cheapest`: that one when fast
/// enough, else the least-energy flight among the price-of-time searches
/// that are, the price bisected in log space down to the least that
/// keeps the speed. `Err` says why none does.
fn leg_at_min_speed<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    leg: &Leg,
    cheapest: LegFlight,
    min_mps: f64,
    settings: &SearchSettings,
) -> Result<LegFlight, String> {
    let t_max = leg.length_m / min_mps;
    if cheapest.time_s <= t_max {
        return Ok(cheapest);
    }
    let run = |mu: f64| optimize_leg(&super::leg_problem(model, mission, leg, mu), settings).best;
    let fast = run(PRICE_RANGE_W.1)?;
    if fast.time_s > t_max {
        return Err(format!(
            "its fastest setting within the envelope makes good {:.2} km/day ({:.1} h for {:.2} km), below objective.min_km_per_day {:.2} km/day",
            km_per_day(made_good_mps(leg, &fast)),
            fast.time_s / 3600.0,
            leg.length_m / 1e3,
            km_per_day(min_mps)
        ));
    }
    let (mut lo, mut hi) = (PRICE_RANGE_W.0.ln(), PRICE_RANGE_W.1.ln());
    let mut best = fast;
    for _ in 0..PRICE_STEPS {
        if hi - lo < PRICE_TOL * (PRICE_RANGE_W.1 / PRICE_RANGE_W.0).ln() {
            break;
        }
        let mid = 0.5 * (lo + hi);
        match run(mid.exp()) {
            Ok(f) if f.time_s <= t_max => {
                hi = mid;
                if f.energy_j.total < best.energy_j.total {
                    best = f;
                }
            }
            _ => lo = mid,
        }
    }
    Ok(best)
}

/// Sets every leg's flight to the least-energy one that makes good at
/// least `min_mps`: legs in parallel when the current does not change in
/// time, else in order, each departing when the one before arrives (its
/// least-energy flight searched again at that moment). A leg that cannot
/// gets its reason; the first such is the plan's, as `leg N: ...`.
pub(super) fn meet_min_speed<M: CycleModel + ?Sized>(
    model: &M,
    mission: &Mission,
    legs: &mut [LegPlan],
    min_mps: f64,
    settings: &SearchSettings,
) -> Option<String> {
    let cheapest = |lp: &LegPlan| match &lp.parts {
        Ok(p) => Ok(p[0].flight.clone()),
        Err(e) => Err(e.clone()),
    };
    let timed = legs.iter().any(|lp| lp.leg.depends_on_time());
    let flights: Vec<Result<LegFlight, String>> = if timed {
        let mut t = mission.start_s.unwrap_or(0.0);
        let mut out = Vec::with_capacity(legs.len());
        for lp in legs.iter() {
            let leg = lp.leg.departing_at(t);
            let f = optimize_leg(&super::leg_problem(model, mission, &leg, 0.0), settings)
                .best
                .and_then(|c| leg_at_min_speed(model, mission, &leg, c, min_mps, settings));
            t += f.as_ref().map_or(0.0, |f| f.time_s);
            out.push(f);
        }
        out
    } else {
        legs.par_iter()
            .map(|lp| {
                cheapest(lp)
                    .and_then(|c| leg_at_min_speed(model, mission, &lp.leg, c, min_mps, settings))
            })
            .collect()
    };
    let mut reason = None;
    for (lp, f) in legs.iter_mut().zip(flights) {
        lp.parts = f.map(|flight| {
            vec![LegPart {
                fraction: 1.0,
                flight,
            }]
        });
        if let Err(why) = &lp.parts {
            reason.get_or_insert(format!("leg {}: {why}", lp.leg.index + 1));
        }
    }
    reason
}

/// What the objective adds to a part's binding constraints: `"km/day"`
/// when the plan asks for a least km/day made good and the part makes
/// good within [`MADE_GOOD_BINDING_FRACTION`] above it.
pub fn objective_binding(objective: Objective, leg: &Leg, f: &LegFlight) -> Option<&'static str> {
    match objective {
        Objective::EnergyAtMinMadeGood(min_mps)
            if made_good_mps(leg, f) <= min_mps * (1.0 + MADE_GOOD_BINDING_FRACTION) =>
        {
            Some("km/day")
        }
        _ => None,
    }
}

//! Where an ensemble's members agree: at one place, depth and moment, the
//! members' weighted mean depth-averaged current, the spread of their
//! speeds and directions, and the weight of the members whose current is
//! close to the mean (GGS2's model comparison, for any number of members).
//!
//! Definitions (weights `w_k` of the members with water at the place,
//! rescaled to sum to 1; currents `c_k`, speeds `s_k = |c_k|`):
//! - mean `m = sum w_k c_k`;
//! - speed spread: the weighted standard deviation of the speeds,
//!   `sqrt(sum w_k (s_k - sum w_j s_j)^2)`, m/s;
//! - direction spread: `1 - R`, where `R = |sum w_k c_k / s_k|` is the
//!   mean resultant length of the members' directions (over the members
//!   that move, weights rescaled over them): 0 when every member points
//!   the same way, 1 when their directions cancel (two members opposite);
//!   beside it the angular deviation `sqrt(2 (1 - R))` in degrees
//!   (0 to 81 degrees; about the standard deviation of the angle when the
//!   directions are close);
//! - agreement: the weight of the members with
//!   `|c_k - m| <= max(abs_mps, rel |m|)` ([`AgreeWithin`]): 1 when all
//!   members are within the tolerance of the mean, 0 when none is.

use super::{Current, Ensemble, Probe, Water};

/// How close a member's current must come to the members' mean to agree
/// with it: within `max(abs_mps, rel * |mean|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgreeWithin {
    /// Absolute tolerance, m/s (default 0.05 m/s: a fifth of a glider's
    /// usual 0.25 m/s through the water, where a current starts to change
    /// the route).
    pub abs_mps: f64,
    /// Tolerance as a fraction of the mean's speed (default 0.25), for
    /// strong currents where 0.05 m/s is too strict.
    pub rel: f64,
}

impl Default for AgreeWithin {
    fn default() -> Self {
        AgreeWithin {
            abs_mps: 0.05,
            rel: 0.25,
        }
    }
}

impl AgreeWithin {
    /// The tolerance around a mean of `mean_speed_mps`, m/s.
    pub fn tolerance_mps(&self, mean_speed_mps: f64) -> f64 {
        self.abs_mps.max(self.rel * mean_speed_mps)
    }
}

/// What the members say at one place (see the module's definitions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agreement {
    /// The members' weighted mean current, m/s.
    pub mean: Current,
    /// The members' weighted mean speed, m/s (not the mean's speed).
    pub speed_mean_mps: f64,
    /// Weighted standard deviation of the members' speeds, m/s.
    pub speed_spread_mps: f64,
    /// `1 - R` of the members' directions, 0 (all alike) to 1.
    pub direction_spread: f64,
    /// The angular deviation `sqrt(2 (1 - R))`, degrees (0 to about 81).
    pub direction_spread_deg: f64,
    /// Weight of the members within the tolerance of the mean, 0 to 1.
    pub agree_fraction: f64,
    /// How many members have water here.
    pub members: usize,
}

/// The agreement of `currents` (weight, current) given in member order;
/// `None` when there is none (or no weight). Weights need not sum to 1.
pub fn agreement(currents: &[(f64, Current)], within: &AgreeWithin) -> Option<Agreement> {
    let total: f64 = currents.iter().map(|c| c.0).sum();
    if currents.is_empty() || !(total > 0.0) {
        return None;
    }
    let w = |x: f64| x / total;
    let mut mean = Current::default();
    let mut speed_mean = 0.0;
    for &(wk, c) in currents {
        mean.east_mps += w(wk) * c.east_mps;
        mean.north_mps += w(wk) * c.north_mps;
        speed_mean += w(wk) * c.east_mps.hypot(c.north_mps);
    }
    let mut var = 0.0;
    let (mut re, mut rn, mut moving) = (0.0, 0.0, 0.0);
    let mut agree = 0.0;
    let mean_speed = mean.east_mps.hypot(mean.north_mps);
    let tol = within.tolerance_mps(mean_speed);
    for &(wk, c) in currents {
        let s = c.east_mps.hypot(c.north_mps);
        var += w(wk) * (s - speed_mean).powi(2);
        if s > 0.0 {
            re += wk * c.east_mps / s;
            rn += wk * c.north_mps / s;
            moving += wk;
        }
        let off = (c.east_mps - mean.east_mps).hypot(c.north_mps - mean.north_mps);
        if off <= tol {
            agree += w(wk);
        }
    }
    // Members standing still have no direction: R over those that move.
    let r = if moving > 0.0 {
        (re.hypot(rn) / moving).min(1.0)
    } else {
        1.0
    };
    Some(Agreement {
        mean,
        speed_mean_mps: speed_mean,
        speed_spread_mps: var.sqrt(),
        direction_spread: 1.0 - r,
        direction_spread_deg: (2.0 * (1.0 - r)).sqrt().to_degrees(),
        agree_fraction: agree.min(1.0),
        members: currents.len(),
    })
}

/// The members' depth-averaged currents for a dive to `depth_m` at
/// (`a0`, `a1`) and `time_s`, each capped above its own floor (less its
/// clearance) as a plan's dive is; members without water there (land,
/// outside their field) are left out. (weight, current) in member order.
pub fn member_dacs(
    e: &Ensemble,
    a0: f64,
    a1: f64,
    depth_m: f64,
    time_s: f64,
) -> Vec<(f64, Current)> {
    let mut out = Vec::with_capacity(e.len());
    for m in e.members() {
        let floor = m.ocean.floor.as_ref().and_then(|f| f.water_at(a0, a1));
        let local = match (m.ocean.field.probe(a0, a1), floor) {
            (_, Some(Water::Land)) => continue,
            (Probe::Water(l), _) => l,
            (Probe::Coast(l), Some(Water::Depth(_))) => l,
            _ => continue,
        };
        let cap = match floor {
            Some(Water::Depth(d)) => depth_m.min(d - m.ocean.altitude_m).max(0.0),
            _ => depth_m,
        };
        out.push((m.weight, local.dac_at(cap, time_s)));
    }
    out
}

/// [`agreement`] of the members' depth-averaged currents at one place
/// (see [`member_dacs`]).
pub fn agreement_at(
    e: &Ensemble,
    (a0, a1): (f64, f64),
    depth_m: f64,
    time_s: f64,
    within: &AgreeWithin,
) -> Option<Agreement> {
    agreement(&member_dacs(e, a0, a1, depth_m, time_s), within)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::{CurrentField, Ocean};

    fn c(east_mps: f64, north_mps: f64) -> Current {
        Current {
            north_mps,
            east_mps,
        }
    }

    #[test]
    fn opposite_members_disagree_and_identical_ones_agree() {
        let t = AgreeWithin::default();
        // 0.3 m/s east and 0.3 m/s west: mean 0, both 0.3 off it (> 0.05).
        let a = agreement(&[(1.0, c(0.3, 0.0)), (1.0, c(-0.3, 0.0))], &t).unwrap();
        assert_eq!(a.mean, c(0.0, 0.0));
        assert_eq!(a.agree_fraction, 0.0);
        assert_eq!(a.speed_mean_mps, 0.3);
        assert_eq!(a.speed_spread_mps, 0.0);
        // Directions cancel: R = 0, spread 1, deviation sqrt(2) rad.
        assert_eq!(a.direction_spread, 1.0);
        assert!((a.direction_spread_deg - 81.028_468_454_139_56).abs() < 1e-9);
        // Identical members.
        let a = agreement(&[(0.2, c(0.1, 0.2)); 3], &t).unwrap();
        assert_eq!(a.agree_fraction, 1.0);
        assert_eq!(a.speed_spread_mps, 0.0);
        assert!(a.direction_spread.abs() < 1e-15);
        assert!((a.mean.east_mps - 0.1).abs() < 1e-15);
        assert!((a.mean.north_mps - 0.2).abs() < 1e-15);
        assert_eq!(a.members, 3);
        assert!(agreement(&[], &t).is_none());
    }

    #[test]
    fn weighted_spreads_and_fraction_by_hand() {
        let t = AgreeWithin {
            abs_mps: 0.05,
            rel: 0.25,
        };
        // Weights 3 : 1. Member a 0.4 m/s east, b 0.2 m/s north.
        let a = agreement(&[(3.0, c(0.4, 0.0)), (1.0, c(0.0, 0.2))], &t).unwrap();
        // Mean (0.3, 0.05); |mean| = 0.30414; tolerance 0.25 x that = 0.07603.
        assert!((a.mean.east_mps - 0.3).abs() < 1e-15);
        assert!((a.mean.north_mps - 0.05).abs() < 1e-15);
        // Speeds 0.4 and 0.2: mean 0.35, std sqrt(0.75 0.05^2 + 0.25 0.15^2) = 0.0866.
        assert!((a.speed_mean_mps - 0.35).abs() < 1e-15);
        assert!((a.speed_spread_mps - 0.0075f64.sqrt()).abs() < 1e-12);
        // a is |(0.1, -0.05)| = 0.1118 off, b |(-0.3, 0.15)| = 0.335: neither agrees.
        assert_eq!(a.agree_fraction, 0.0);
        // R = |(0.75, 0.25)| = 0.790569; 1 - R = 0.209431.
        assert!((a.direction_spread - (1.0 - 0.625f64.sqrt())).abs() < 1e-15);
        // A looser tolerance (0.2 m/s) takes member a in, weight 0.75.
        let loose = AgreeWithin {
            abs_mps: 0.2,
            rel: 0.0,
        };
        let a = agreement(&[(3.0, c(0.4, 0.0)), (1.0, c(0.0, 0.2))], &loose).unwrap();
        assert_eq!(a.agree_fraction, 0.75);
        // A still member has no direction: R over the moving one is 1.
        let a = agreement(&[(1.0, c(0.0, 0.0)), (1.0, c(0.1, 0.0))], &t).unwrap();
        assert_eq!(a.direction_spread, 0.0);
        // |mean| 0.05, tolerance 0.05: both 0.05 off, both agree.
        assert_eq!(a.agree_fraction, 1.0);
    }

    #[test]
    fn members_of_an_ensemble_at_a_place() {
        let u = |e: f64| Ocean::of_field(CurrentField::Uniform(c(e, 0.0)));
        let e = Ensemble::new(vec![
            ("a".into(), 1.0, u(0.2)),
            ("b".into(), 1.0, u(0.2)),
            ("c".into(), 2.0, u(-0.2)),
        ])
        .unwrap();
        let a = agreement_at(&e, (0.0, 0.0), 100.0, 0.0, &AgreeWithin::default()).unwrap();
        assert!((a.mean.east_mps - 0.0).abs() < 1e-15);
        assert_eq!(a.agree_fraction, 0.0);
        assert_eq!(a.members, 3);
        // R = |0.5 - 0.5| = 0.
        assert!((a.direction_spread - 1.0).abs() < 1e-15);
    }
}

//! Smoothing: a line-of-sight pass over the lattice path with the real leg
//! cost, so the route is a few waypoints a pilot can upload.
//!
//! From each kept waypoint the pass reaches as far along the lattice path
//! as it can: a shortcut to a later node is taken while the track to it
//! crosses only water and costs no more, under the real leg cost, than the
//! lattice edges it replaces (flown from the same waypoint at the same
//! time). In a steady field the smoothed route therefore never costs more
//! than the lattice path; in a changing field the arrival times move, so
//! the whole smoothed route is re-costed in time order and the lattice
//! path is kept if it is cheaper. "No more" allows [`ROUNDING`] (a part in
//! 1e12) for the rounding of sums.

use rayon::prelude::*;

use super::cost::{EdgeCost, EdgeQuery, EdgeValue};
use super::lattice::RouteGraph;
use crate::model::CycleSetting;
use crate::plan::geometry::{Position, length_and_bearing};

/// A route as legs flown one after another.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// Waypoints from start to goal.
    pub waypoints: Vec<Position>,
    /// Deepest dive allowed on each leg, m.
    pub caps_m: Vec<f64>,
    /// Departure time of each leg, s since the mission's start.
    pub depart_s: Vec<f64>,
    /// Each leg's cost under the real leg cost.
    pub values: Vec<EdgeValue>,
    /// Total cost of the route (sum of `values`).
    pub cost: f64,
    /// The unsmoothed lattice path's cost under the same leg cost
    /// (infinite if one of its edges cannot be flown).
    pub lattice_cost: f64,
    /// Whether the smoothed route was kept (false: the lattice path was).
    pub smoothed: bool,
}

/// Relative rounding allowed when a shortcut is compared with the chain
/// it replaces: a leg of length L at one setting and its pieces at the
/// same setting cost the same but for the last bits of their sums.
pub const ROUNDING: f64 = 1e-12;

/// How many shortcuts past the last one taken are tried before the pass
/// moves on (a bend can make one shortcut dearer and the next cheaper).
pub const PATIENCE: usize = 3;

fn query(a: &Position, b: &Position, cap: f64, t: f64) -> EdgeQuery {
    let (length_m, bearing_rad) = length_and_bearing(a, b);
    EdgeQuery {
        from: usize::MAX,
        to: usize::MAX,
        from_pos: *a,
        to_pos: *b,
        length_m,
        bearing_rad,
        depth_cap_m: cap,
        depart_s: t,
    }
}

/// Smooths the lattice path `nodes` (its ends replaced by the exact
/// `start` and `goal`) with the leg cost `real`, leaving at `t0_s`, into
/// legs of at most `max_leg_m` (lattice edges excepted).
/// `Err` names a leg no route can fly.
pub fn smooth<C: EdgeCost + ?Sized>(
    g: &RouteGraph,
    nodes: &[usize],
    start: Position,
    goal: Position,
    real: &C,
    t0_s: f64,
    max_leg_m: f64,
) -> Result<Smoothed, String> {
    let lat = &g.lattice;
    let mut pts: Vec<Position> = nodes.iter().map(|&n| lat.position(n)).collect();
    if pts.len() < 2 {
        return Err("the route has no leg".into());
    }
    let last = pts.len() - 1;
    pts[0] = start;
    pts[last] = goal;
    let caps = lattice_caps(g, nodes);
    let edge = |k: usize, t: f64| real.cost(&query(&pts[k], &pts[k + 1], caps[k], t));
    let steady = real.is_steady();
    // Steady: every lattice edge once, in parallel (time does not matter).
    let cached: Vec<Option<EdgeValue>> = if steady {
        (0..last).into_par_iter().map(|k| edge(k, t0_s)).collect()
    } else {
        Vec::new()
    };
    let edge_at = |k: usize, t: f64| {
        if steady { cached[k] } else { edge(k, t) }
    };
    let (lattice, lattice_ok) = fly_lattice(&pts, &caps, &edge_at, t0_s);
    let search = Shortcuts {
        g,
        pts: &pts,
        caps: &caps,
        real,
        max_leg_m,
        batch: rayon::current_num_threads().max(1),
    };
    let mut out = Smoothed {
        waypoints: vec![pts[0]],
        caps_m: Vec::new(),
        depart_s: Vec::new(),
        values: Vec::new(),
        cost: 0.0,
        lattice_cost: lattice.lattice_cost,
        smoothed: true,
    };
    let (mut i, mut t) = (0usize, t0_s);
    while i < last {
        let (to, v, cap) = search.farthest(i, t, &edge_at);
        let Some(v) = v else {
            return if lattice_ok {
                Ok(lattice)
            } else {
                let (a, b) = pts[i].coords();
                Err(format!(
                    "no leg from ({a:.5}, {b:.5}) onward can be flown by the leg cost"
                ))
            };
        };
        out.waypoints.push(pts[to]);
        out.caps_m.push(cap);
        out.depart_s.push(t);
        out.values.push(v);
        out.cost += v.cost;
        t += v.time_s;
        i = to;
    }
    if lattice_ok && lattice.cost + ROUNDING * lattice.cost.abs() < out.cost {
        return Ok(lattice);
    }
    Ok(out)
}

/// The depth cap of each lattice edge of `nodes`, m (NaN where unknown).
fn lattice_caps(g: &RouteGraph, nodes: &[usize]) -> Vec<f64> {
    let lat = &g.lattice;
    nodes
        .windows(2)
        .map(|w| {
            (0..lat.moves.len())
                .find(|&m| lat.neighbour(w[0], m) == Some(w[1]))
                .and_then(|m| g.edge_cap_m(w[0], m))
                .unwrap_or(f64::NAN)
        })
        .collect()
}

/// The lattice path flown edge by edge in time order from `t0_s`, and
/// whether every edge could be flown (its `lattice_cost` is infinite when
/// not).
fn fly_lattice(
    pts: &[Position],
    caps: &[f64],
    edge_at: &impl Fn(usize, f64) -> Option<EdgeValue>,
    t0_s: f64,
) -> (Smoothed, bool) {
    let last = pts.len() - 1;
    let mut lattice = Smoothed {
        waypoints: pts.to_vec(),
        caps_m: caps.to_vec(),
        depart_s: Vec::with_capacity(last),
        values: Vec::with_capacity(last),
        cost: 0.0,
        lattice_cost: 0.0,
        smoothed: false,
    };
    let mut t = t0_s;
    let mut lattice_ok = true;
    for k in 0..last {
        lattice.depart_s.push(t);
        match edge_at(k, t) {
            Some(v) => {
                t += v.time_s;
                lattice.cost += v.cost;
                lattice.values.push(v);
            }
            None => {
                lattice_ok = false;
                break;
            }
        }
    }
    lattice.lattice_cost = if lattice_ok {
        lattice.cost
    } else {
        f64::INFINITY
    };
    (lattice, lattice_ok)
}

/// The shortcut search over one lattice path.
struct Shortcuts<'a, C: EdgeCost + ?Sized> {
    g: &'a RouteGraph,
    pts: &'a [Position],
    caps: &'a [f64],
    real: &'a C,
    max_leg_m: f64,
    /// Candidates costed in parallel at a time.
    batch: usize,
}

impl<C: EdgeCost + ?Sized> Shortcuts<'_, C> {
    /// The farthest node a straight leg from node `i`, leaving at `t`,
    /// reaches for no more than the chain of lattice edges it replaces:
    /// (its index, its value, its depth cap, m). The value is `None` when
    /// not even the next lattice edge can be flown.
    fn farthest(
        &self,
        i: usize,
        t: f64,
        edge_at: &impl Fn(usize, f64) -> Option<EdgeValue>,
    ) -> (usize, Option<EdgeValue>, f64) {
        let (pts, last) = (self.pts, self.pts.len() - 1);
        // The chain of lattice edges from i, flown from time t.
        let first = edge_at(i, t);
        let mut chain_cost = first.map_or(f64::INFINITY, |v| v.cost);
        let mut chain_t = t + first.map_or(0.0, |v| v.time_s);
        let mut seeds: Vec<CycleSetting> = first.and_then(|v| v.setting).into_iter().collect();
        let mut best: (usize, Option<EdgeValue>, f64) = (i + 1, first, self.caps[i]);
        let mut j = i + 2;
        let mut misses = 0;
        'reach: while j <= last {
            let hi = (j + self.batch - 1).min(last);
            // The chain's cost up to each candidate, in time order.
            let mut chain = Vec::with_capacity(hi + 1 - j);
            for jj in j..=hi {
                let e = if chain_cost.is_finite() {
                    edge_at(jj - 1, chain_t)
                } else {
                    None
                };
                chain_cost += e.map_or(f64::INFINITY, |v| v.cost);
                chain_t += e.map_or(0.0, |v| v.time_s);
                seeds.extend(e.and_then(|v| v.setting));
                chain.push((chain_cost, seeds.len()));
            }
            // Candidate shortcuts run in parallel; they are taken in order.
            let cands: Vec<Option<(f64, EdgeValue)>> = chain
                .par_iter()
                .enumerate()
                .map(|(k, &(_, n_seeds))| {
                    let jj = j + k;
                    let cap = self.g.clear_between(&pts[i], &pts[jj])?;
                    let q = query(&pts[i], &pts[jj], cap, t);
                    if q.length_m > self.max_leg_m {
                        return None;
                    }
                    self.real
                        .cost_seeded(&q, &seeds[..n_seeds])
                        .map(|v| (cap, v))
                })
                .collect();
            for ((jj, cand), &(cost, _)) in (j..=hi).zip(cands).zip(&chain) {
                match cand {
                    Some((cap, v)) if v.cost <= cost + ROUNDING * cost.abs() => {
                        best = (jj, Some(v), cap);
                        misses = 0;
                    }
                    // Past an edge that cannot be flown only a shortcut
                    // helps: keep looking.
                    _ if !cost.is_finite() => {}
                    _ => {
                        misses += 1;
                        if misses > PATIENCE {
                            break 'reach;
                        }
                    }
                }
            }
            j = hi + 1;
        }
        best
    }
}

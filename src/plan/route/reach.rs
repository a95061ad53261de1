//! Reachability: where the glider can be by when. The lattice search run
//! from a start to no goal, every node labelled with its least cost and
//! the arrival time and energy of that label, until the front passes a
//! time horizon: the same time-dependent Dijkstra as [`search`](super::search())
//! (exact for the time objective on FIFO edges), so the front is the
//! search's own, not a new solver.

use super::cost::EdgeCost;
use super::lattice::RouteGraph;
use super::search::labels;

/// Every node's least-cost label from one start.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Arrival time per node, s since the mission's start; infinite where
    /// not reached within the horizon (walls, zones, currents, time).
    pub arrive_s: Vec<f64>,
    /// Energy of that arrival, J (0 for a time-only cost); infinite where
    /// not reached.
    pub energy_j: Vec<f64>,
    /// Nodes expanded.
    pub expanded: usize,
}

/// Labels every node reachable from `start` (left at `t0_s`) by
/// `t0_s + horizon_s`: Dijkstra on `cost` (time or energy), nodes whose
/// arrival passes the horizon kept but not expanded.
pub fn reach<C: EdgeCost + ?Sized>(
    g: &RouteGraph,
    cost: &C,
    start: usize,
    t0_s: f64,
    horizon_s: f64,
) -> Reach {
    let end_s = t0_s + horizon_s;
    let l = labels(g, cost, start, t0_s, &|_| 0.0, &|_, t| {
        (t > end_s).then_some(false)
    });
    let reached = |v: &f64, c: &f64| if c.is_finite() { *v } else { f64::INFINITY };
    Reach {
        arrive_s: l
            .arrive_s
            .iter()
            .zip(&l.cost)
            .map(|(v, c)| reached(v, c))
            .collect(),
        energy_j: l
            .energy_j
            .iter()
            .zip(&l.cost)
            .map(|(v, c)| reached(v, c))
            .collect(),
        expanded: l.expanded,
    }
}

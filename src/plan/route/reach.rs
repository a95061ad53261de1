//! Reachability: where the glider can be by when. The lattice search run
//! from a start to no goal, every node labelled with its least cost and
//! the arrival time and energy of that label, until the front passes a
//! time horizon: the same time-dependent Dijkstra as [`search`](super::search())
//! (exact for the time objective on FIFO edges), so the front is the
//! search's own, not a new solver.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::cost::{EdgeCost, EdgeQuery};
use super::lattice::RouteGraph;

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

#[derive(PartialEq)]
struct Open {
    cost: f64,
    node: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on cost, then on the node id: a fixed order on ties.
        o.cost
            .total_cmp(&self.cost)
            .then_with(|| o.node.cmp(&self.node))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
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
    let lat = &g.lattice;
    let n = lat.len();
    let mut best = vec![f64::INFINITY; n];
    let mut arrive = vec![f64::INFINITY; n];
    let mut energy = vec![f64::INFINITY; n];
    let mut closed = vec![false; n];
    let mut heap = BinaryHeap::new();
    best[start] = 0.0;
    arrive[start] = t0_s;
    energy[start] = 0.0;
    heap.push(Open {
        cost: 0.0,
        node: start,
    });
    let end_s = t0_s + horizon_s;
    let mut expanded = 0;
    while let Some(Open { node, .. }) = heap.pop() {
        if closed[node] {
            continue;
        }
        closed[node] = true;
        if arrive[node] > end_s {
            continue;
        }
        expanded += 1;
        let from_pos = lat.position(node);
        for m in 0..lat.moves.len() {
            let (Some(cap), Some(nb)) = (g.edge_cap_m(node, m), lat.neighbour(node, m)) else {
                continue;
            };
            if closed[nb] {
                continue;
            }
            let (length_m, bearing_rad) = g.edge_geometry(node, m);
            let q = EdgeQuery {
                from: node,
                to: nb,
                from_pos,
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: arrive[node],
            };
            let Some(v) = cost.cost(&q) else {
                continue;
            };
            let c = best[node] + v.cost;
            if c < best[nb] {
                best[nb] = c;
                arrive[nb] = arrive[node] + v.time_s;
                energy[nb] = energy[node] + v.energy_j;
                heap.push(Open { cost: c, node: nb });
            }
        }
    }
    Reach {
        arrive_s: arrive,
        energy_j: energy,
        expanded,
    }
}

//! Reachability: where the glider can be by when. The lattice search run
//! from a start to no goal, every node labelled with its least cost and
//! the arrival time and energy of that label, until the front passes a
//! time horizon: the same time-dependent Dijkstra as [`search`](super::search())
//! (exact for the time objective on FIFO edges), so the front is the
//! search's own, not a new solver. [`reach_back`] runs the same search
//! backward from a target (pickup planning).

use std::collections::BinaryHeap;

use super::cost::{EdgeCost, EdgeQuery};
use super::lattice::RouteGraph;
use super::search::{Open, labels};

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

/// Every node's least-cost label to one target, searched backward.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachBack {
    /// The latest departure from each node that still arrives at the
    /// target by the deadline along the node's least-cost path, s since
    /// the mission's start; NaN where not reached within the horizon.
    pub depart_s: Vec<f64>,
    /// Energy of that path, J (0 for a time-only cost); infinite where
    /// not reached.
    pub energy_j: Vec<f64>,
    /// Nodes expanded.
    pub expanded: usize,
}

/// Most fixed-point steps solving an edge's departure time.
const DEPART_STEPS: usize = 20;

/// The departure `d` from an edge's start with `d + travel(d) = arrive_s`
/// (to a millisecond) and the edge's value at `d`: fixed-point steps
/// `d <- arrive_s - travel(d)`, which converge when the edge is FIFO and
/// its duration changes by less than one second per second of departure;
/// one step where the cost is steady. `None` where the edge cannot be
/// flown at some step.
fn depart_for<C: EdgeCost + ?Sized>(
    cost: &C,
    q: &mut EdgeQuery,
    arrive_s: f64,
) -> Option<(f64, super::cost::EdgeValue)> {
    q.depart_s = arrive_s;
    let mut v = cost.cost(q)?;
    let mut d = arrive_s - v.time_s;
    if cost.is_steady() {
        return Some((d, v));
    }
    for _ in 0..DEPART_STEPS {
        q.depart_s = d;
        v = cost.cost(q)?;
        let next = arrive_s - v.time_s;
        if (next - d).abs() <= 1e-3 {
            return Some((d, v));
        }
        d = next;
    }
    Some((d, v))
}

/// Labels every node from which `target` is reached by `arrive_by_s`
/// within `horizon_s` of travel: Dijkstra backward from the target on
/// `cost` (time or energy), each edge costed at the departure that
/// arrives when the label at its end departs (solved per edge, exact for
/// FIFO edges, so the time objective gives each node's latest departure);
/// nodes whose travel passes the horizon kept but not expanded.
pub fn reach_back<C: EdgeCost + ?Sized>(
    g: &RouteGraph,
    cost: &C,
    target: usize,
    arrive_by_s: f64,
    horizon_s: f64,
) -> ReachBack {
    let lat = &g.lattice;
    let n = lat.len();
    // The move that undoes each move (the move set is symmetric).
    let back: Vec<Option<usize>> = lat
        .moves
        .iter()
        .map(|&(a, b)| lat.moves.iter().position(|&m| m == (-a, -b)))
        .collect();
    let mut acc = vec![f64::INFINITY; n];
    let mut depart = vec![f64::NAN; n];
    let mut energy = vec![0.0f64; n];
    let mut closed = vec![false; n];
    let mut heap = BinaryHeap::new();
    let mut expanded = 0;
    acc[target] = 0.0;
    depart[target] = arrive_by_s;
    heap.push(Open {
        f: 0.0,
        node: target,
    });
    while let Some(Open { node: v, .. }) = heap.pop() {
        if closed[v] {
            continue;
        }
        closed[v] = true;
        if arrive_by_s - depart[v] > horizon_s {
            continue;
        }
        expanded += 1;
        let to_pos = lat.position(v);
        for (m, b) in back.iter().enumerate() {
            // The edge u -> v by move m.
            let Some(u) = b.and_then(|b| lat.neighbour(v, b)) else {
                continue;
            };
            if closed[u] {
                continue;
            }
            let Some(cap) = g.edge_cap_m(u, m) else {
                continue;
            };
            let (length_m, bearing_rad) = g.edge_geometry(u, m);
            let mut q = EdgeQuery {
                from: u,
                to: v,
                from_pos: lat.position(u),
                to_pos,
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: depart[v],
            };
            let Some((d, val)) = depart_for(cost, &mut q, depart[v]) else {
                continue;
            };
            let ng = acc[v] + val.cost;
            if ng < acc[u] {
                acc[u] = ng;
                depart[u] = d;
                energy[u] = energy[v] + val.energy_j;
                heap.push(Open { f: ng, node: u });
            }
        }
    }
    for k in 0..n {
        if !acc[k].is_finite() {
            depart[k] = f64::NAN;
            energy[k] = f64::INFINITY;
        }
    }
    ReachBack {
        depart_s: depart,
        energy_j: energy,
        expanded,
    }
}

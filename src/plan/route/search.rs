//! Time-dependent A* (or Dijkstra) over the lattice: every edge is costed
//! when the search leaves its start node, at the time the glider gets
//! there, and that arrival time is carried along the label.
//!
//! Exactness. With a steady field the search is exact Dijkstra/A*: the
//! heuristic `lambda * distance-to-goal` (lambda the edge cost's lower
//! bound per metre) is consistent, since every edge costs at least lambda
//! times its length and great-circle distance obeys the triangle
//! inequality. For the time objective in a field that changes in time it
//! stays exact when the edges are FIFO (leaving later never arrives
//! earlier: an edge's duration changes by less than one second per second
//! of departure time), the classic condition for time-dependent Dijkstra.
//! For the energy objective in a changing field each node keeps one label
//! (the least-energy arrival), which is exact when energy does not depend
//! on when a node is reached and otherwise bounded by how much the rest of
//! the route's energy changes between the arrival times of competing
//! labels; docs/routing.md measures it.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::cost::{EdgeCost, EdgeQuery};
use super::lattice::RouteGraph;
use crate::plan::geometry::length_and_bearing;

/// A path found on the lattice.
#[derive(Debug, Clone, PartialEq)]
pub struct LatticePath {
    /// Node ids from start to goal.
    pub nodes: Vec<usize>,
    /// Arrival time at each node, s since the mission's start.
    pub arrive_s: Vec<f64>,
    /// Total cost under the search's edge cost.
    pub cost: f64,
    /// Total energy under the search's edge cost, J.
    pub energy_j: f64,
    /// Total time, s.
    pub time_s: f64,
    /// Nodes expanded.
    pub expanded: usize,
    /// Edge costs evaluated.
    pub edges_costed: usize,
}

/// A heap entry: f = cost + heuristic of a node (or search state).
#[derive(PartialEq)]
pub(super) struct Open {
    pub(super) f: f64,
    pub(super) node: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on f, then on the node id: a fixed order on ties.
        o.f.total_cmp(&self.f).then_with(|| o.node.cmp(&self.node))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Every node's label after a search: least cost, its arrival time and
/// energy, the node it came from.
pub(super) struct Labels {
    pub(super) cost: Vec<f64>,
    pub(super) arrive_s: Vec<f64>,
    pub(super) energy_j: Vec<f64>,
    pub(super) parent: Vec<usize>,
    pub(super) expanded: usize,
    pub(super) edges_costed: usize,
}

/// Time-dependent label-setting search from `start` (left at `t0_s`) on
/// cost plus heuristic `h`: `stop(node, arrive_s)` is asked of each node
/// as it is closed: `Some(true)` ends the search (the goal), `Some(false)`
/// keeps the node's label but does not expand it (past a horizon), `None`
/// expands it. Unreached nodes keep an infinite cost and a NaN arrival.
pub(super) fn labels<C: EdgeCost + ?Sized>(
    g: &RouteGraph,
    cost: &C,
    start: usize,
    t0_s: f64,
    h: &dyn Fn(usize) -> f64,
    stop: &dyn Fn(usize, f64) -> Option<bool>,
) -> Labels {
    let lat = &g.lattice;
    let n = lat.len();
    let mut l = Labels {
        cost: vec![f64::INFINITY; n],
        arrive_s: vec![f64::NAN; n],
        energy_j: vec![0.0f64; n],
        parent: vec![usize::MAX; n],
        expanded: 0,
        edges_costed: 0,
    };
    let mut closed = vec![false; n];
    let mut heap = BinaryHeap::new();
    l.cost[start] = 0.0;
    l.arrive_s[start] = t0_s;
    heap.push(Open {
        f: h(start),
        node: start,
    });
    while let Some(Open { node, .. }) = heap.pop() {
        if closed[node] {
            continue;
        }
        closed[node] = true;
        match stop(node, l.arrive_s[node]) {
            Some(true) => {
                l.expanded += 1;
                break;
            }
            Some(false) => continue,
            None => l.expanded += 1,
        }
        let from_pos = lat.position(node);
        for m in 0..lat.moves.len() {
            let Some(cap) = g.edge_cap_m(node, m) else {
                continue;
            };
            let Some(nb) = lat.neighbour(node, m) else {
                continue;
            };
            if closed[nb] {
                continue;
            }
            let (length_m, bearing_rad) = g.edge_geometry(node, m);
            l.edges_costed += 1;
            let q = EdgeQuery {
                from: node,
                to: nb,
                from_pos,
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: l.arrive_s[node],
            };
            let Some(v) = cost.cost(&q) else {
                continue;
            };
            let ng = l.cost[node] + v.cost;
            if ng < l.cost[nb] {
                l.cost[nb] = ng;
                l.arrive_s[nb] = l.arrive_s[node] + v.time_s;
                l.energy_j[nb] = l.energy_j[node] + v.energy_j;
                l.parent[nb] = node;
                heap.push(Open {
                    f: ng + h(nb),
                    node: nb,
                });
            }
        }
    }
    l
}

/// The A* heuristic towards node `goal`: `lambda_per_m` (the edge cost's
/// lower bound per metre of track, as [`EdgeCost::lower_bound_per_m`]
/// gives it) times the great-circle distance from a node to the goal, m.
/// It is consistent (an edge costs at least lambda times its length and
/// the distance obeys the triangle inequality), so the search stays exact.
/// Zero everywhere (plain Dijkstra) without `astar`, or when lambda is not
/// positive (a NaN or negative bound is taken as none).
pub fn heuristic(
    g: &RouteGraph,
    lambda_per_m: f64,
    goal: usize,
    astar: bool,
) -> impl Fn(usize) -> f64 + '_ {
    let lat = &g.lattice;
    let lambda = if astar { lambda_per_m.max(0.0) } else { 0.0 };
    let goal_pos = lat.position(goal);
    move |v: usize| {
        if lambda > 0.0 {
            lambda * length_and_bearing(&lat.position(v), &goal_pos).0
        } else {
            0.0
        }
    }
}

/// Searches from node `start` (left at `t0_s`) to node `goal`; `astar`
/// uses the cost's lower bound as heuristic, otherwise plain Dijkstra.
/// `None` when walls or infeasible edges cut the goal off.
pub fn search<C: EdgeCost + ?Sized>(
    g: &RouteGraph,
    cost: &C,
    start: usize,
    goal: usize,
    t0_s: f64,
    astar: bool,
) -> Option<LatticePath> {
    let h = heuristic(g, cost.lower_bound_per_m(), goal, astar);
    let l = labels(g, cost, start, t0_s, &h, &|node, _| {
        (node == goal).then_some(true)
    });
    if !l.cost[goal].is_finite() {
        return None;
    }
    let mut nodes = vec![goal];
    while let Some(&last) = nodes.last() {
        let p = l.parent[last];
        if p == usize::MAX {
            break;
        }
        nodes.push(p);
    }
    nodes.reverse();
    let arrive_s: Vec<f64> = nodes.iter().map(|&v| l.arrive_s[v]).collect();
    Some(LatticePath {
        cost: l.cost[goal],
        energy_j: l.energy_j[goal],
        time_s: l.arrive_s[goal] - t0_s,
        arrive_s,
        nodes,
        expanded: l.expanded,
        edges_costed: l.edges_costed,
    })
}

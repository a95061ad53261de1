//! The route search with a turn penalty: every change of heading at a
//! node costs `penalty` per radian on top of the edges, so the lattice path
//! does not zig-zag between two neighbouring headings where the cost of
//! the edges barely tells them apart.
//!
//! Exactness. A turn's cost depends on the heading the glider arrives
//! with, so a label per node is not enough: the search labels every
//! (node, incoming move) pair, the start with no incoming move. That is
//! Dijkstra (A*) on a graph whose arcs cost an edge plus a turn, both
//! non-negative, so it is exact for the penalised cost on the same terms as
//! [`search`](super::search()): steady fields and FIFO edges for the time
//! objective. The heuristic ([`heuristic`](super::search::heuristic), lambda
//! times the distance to the goal, shared with the plain search) stays
//! consistent: an arc costs at least its edge. The labels take
//! headings + 1 times the memory of the plain search's.

use std::collections::BinaryHeap;

use super::cost::{EdgeCost, EdgeQuery};
use super::lattice::RouteGraph;
use super::search::{LatticePath, Open, heuristic};

/// The turn between two track bearings, rad in [0, pi].
#[inline]
pub fn turn_rad(from_rad: f64, to_rad: f64) -> f64 {
    let d = (to_rad - from_rad).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// Total turning along a lattice path (node ids), rad: the sum over its
/// inner nodes of the turn between the edge in and the edge out, each
/// bearing taken at that node as the penalised search takes it.
pub fn path_turning_rad(g: &RouteGraph, nodes: &[usize]) -> f64 {
    let lat = &g.lattice;
    let mv = |a: usize, b: usize| {
        let ((i, j), (k, l)) = (lat.ij(a), lat.ij(b));
        lat.moves.iter().position(|&(di, dj)| {
            (k as i64 - i as i64, l as i64 - j as i64) == (di as i64, dj as i64)
        })
    };
    nodes
        .windows(3)
        .filter_map(|w| {
            let (a, b) = (mv(w[0], w[1])?, mv(w[1], w[2])?);
            Some(turn_rad(
                g.edge_geometry(w[1], a).1,
                g.edge_geometry(w[1], b).1,
            ))
        })
        .sum()
}

/// The states a lattice search labels: without a turn penalty a state is
/// a node; with one, a (node, incoming move) pair (the start with no
/// incoming move), and each arc costs its edge plus the penalty of the
/// turn into it. What [`search_turning`] and the members' search
/// ([`search_members_turning`](super::ensemble::search_members_turning))
/// expand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnStates {
    /// States per node: 1, or moves + 1 with a turn penalty.
    stride: usize,
    /// Penalty per radian of turn (the edge cost's units).
    per_rad: f64,
}

impl TurnStates {
    /// A state per node, no penalty.
    pub fn plain() -> Self {
        TurnStates {
            stride: 1,
            per_rad: 0.0,
        }
    }

    /// A state per node and incoming move of a lattice with `moves`
    /// moves, each turn costing `per_rad` per radian.
    pub fn turning(moves: usize, per_rad: f64) -> Self {
        TurnStates {
            stride: moves + 1,
            per_rad,
        }
    }

    /// Whether turns are penalised (states per incoming move).
    pub fn is_turning(&self) -> bool {
        self.stride > 1
    }

    /// How many states a lattice of `nodes` nodes has.
    pub fn len(&self, nodes: usize) -> usize {
        nodes * self.stride
    }

    /// The start state at `node` (no incoming move).
    pub fn start(&self, node: usize) -> usize {
        node * self.stride + (self.stride - 1)
    }

    /// The node of state `s`.
    #[inline]
    pub fn node(&self, s: usize) -> usize {
        s / self.stride
    }

    /// The state reached at node `nb` by move `m`.
    #[inline]
    pub fn next(&self, nb: usize, m: usize) -> usize {
        if self.stride > 1 {
            nb * self.stride + m
        } else {
            nb
        }
    }

    /// The bearing state `s` arrived with at its node, rad (`None` at the
    /// start, or without a penalty).
    pub fn in_bearing(&self, g: &RouteGraph, s: usize) -> Option<f64> {
        let k_in = s % self.stride;
        (self.stride > 1 && k_in < self.stride - 1)
            .then(|| g.edge_geometry(s / self.stride, k_in).1)
    }

    /// The penalty of leaving along `bearing_rad` having arrived along
    /// `in_bearing` (from [`Self::in_bearing`]).
    #[inline]
    pub fn penalty(&self, in_bearing: Option<f64>, bearing_rad: f64) -> f64 {
        self.per_rad * in_bearing.map_or(0.0, |b| turn_rad(b, bearing_rad))
    }
}

/// The least-cost path from `start` (left at `t0_s`) to `goal` where each
/// change of heading costs `penalty_per_rad` (in the edge cost's units) per
/// radian; `astar` as for [`search`](super::search()). The path's `cost`
/// is its edges' cost alone (the penalty left out, so it compares with
/// the plain search's); `None` when the goal is cut off. With a zero
/// penalty it finds a path of the plain search's cost.
pub fn search_turning<C: EdgeCost + ?Sized>(
    g: &RouteGraph,
    cost: &C,
    start: usize,
    goal: usize,
    t0_s: f64,
    astar: bool,
    penalty_per_rad: f64,
) -> Option<LatticePath> {
    let lat = &g.lattice;
    let nm = lat.moves.len();
    // State s = node * (nm + 1) + incoming move (nm: none, the start).
    let states = TurnStates::turning(nm, penalty_per_rad);
    let ns = states.len(lat.len());
    let h = heuristic(g, cost.lower_bound_per_m(), goal, astar);
    let mut best = vec![f64::INFINITY; ns];
    let mut edges = vec![0.0f64; ns];
    let mut arrive = vec![f64::NAN; ns];
    let mut energy = vec![0.0f64; ns];
    let mut parent = vec![usize::MAX; ns];
    let mut closed = vec![false; ns];
    let (mut expanded, mut edges_costed) = (0, 0);
    let s0 = states.start(start);
    best[s0] = 0.0;
    arrive[s0] = t0_s;
    let mut heap = BinaryHeap::new();
    heap.push(Open {
        f: h(start),
        node: s0,
    });
    let mut found = None;
    while let Some(Open { node: s, .. }) = heap.pop() {
        if closed[s] {
            continue;
        }
        closed[s] = true;
        expanded += 1;
        let node = states.node(s);
        if node == goal {
            found = Some(s);
            break;
        }
        let from_pos = lat.position(node);
        let in_bearing = states.in_bearing(g, s);
        for m in 0..nm {
            let (Some(cap), Some(nb)) = (g.edge_cap_m(node, m), lat.neighbour(node, m)) else {
                continue;
            };
            let t = states.next(nb, m);
            if closed[t] {
                continue;
            }
            let (length_m, bearing_rad) = g.edge_geometry(node, m);
            edges_costed += 1;
            let q = EdgeQuery {
                from: node,
                to: nb,
                from_pos,
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: arrive[s],
            };
            let Some(v) = cost.cost(&q) else {
                continue;
            };
            let ng = best[s] + v.cost + states.penalty(in_bearing, bearing_rad);
            if ng < best[t] {
                best[t] = ng;
                edges[t] = edges[s] + v.cost;
                arrive[t] = arrive[s] + v.time_s;
                energy[t] = energy[s] + v.energy_j;
                parent[t] = s;
                heap.push(Open {
                    f: ng + h(nb),
                    node: t,
                });
            }
        }
    }
    let end = found?;
    let mut path = vec![end];
    while let Some(&last) = path.last() {
        match parent[last] {
            usize::MAX => break,
            p => path.push(p),
        }
    }
    path.reverse();
    Some(LatticePath {
        nodes: path.iter().map(|&s| states.node(s)).collect(),
        arrive_s: path.iter().map(|&s| arrive[s]).collect(),
        cost: edges[end],
        energy_j: energy[end],
        time_s: arrive[end] - t0_s,
        expanded,
        edges_costed,
    })
}

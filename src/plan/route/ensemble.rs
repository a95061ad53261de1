//! The route searched against every member of an ensemble (issue 24): one
//! lattice, one [`NodeCurrents`] per member on it, and a label per node
//! that carries, per member, the accumulated cost, energy and arrival
//! time — each member on its own clock (an edge is costed in member m at
//! member m's arrival at the edge's start). Labels are ordered by the
//! mission's robust statistic of the members' partial costs.
//!
//! Exactness. With `mean` the statistic is the weighted sum of the
//! members' costs, which is additive along the path: the search is the
//! single-source A* on that sum (exact in a steady field, with the same
//! caveats as [`search`](super::search()) for a changing one), and the
//! heuristic `lambda * distance` stays admissible and consistent because
//! every member's edge costs at least lambda per metre and the weights sum
//! to 1. With `p90`, `cvar` and `worst` the statistic of sums is not a sum
//! of statistics: keeping one label per node (the least statistic of the
//! partial costs) is a label-setting heuristic, not an optimum (a label
//! with a worse statistic now could end better). The heuristic is still a
//! lower bound: those statistics shift by h when every member's cost
//! does. The edge costs come through [`MemberCosts`]: the route uses
//! [`SharedTableCost`], one setting per edge shared by every member (as a
//! plan sends one setting to every member), chosen among the members' own
//! best settings by the partial statistic (a heuristic); a slice of
//! per-member [`EdgeCost`]s lets each member fly each edge at its own best
//! setting (a relaxation). The plan made of the route is flown in every
//! member afterwards (`plan::ensemble::spreads`).
//!
//! Deadline and `p_arrive_min` (the energy objective): a member's partial
//! cost is energy + `price` x time + [`LATE_PRICE_W`] x (time past the
//! deadline), and the search is repeated at a ladder of prices of time
//! ([`PRICES_W`], from 0) until the weighted share of members whose label
//! arrives within the deadline reaches `p_arrive_min` (the least price
//! meeting it, as the single-source allocation finds the least price of
//! time meeting a deadline). Without `p_arrive_min` the route is searched
//! on energy alone and the deadline allocated afterwards, as the
//! single-source route does.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rayon::prelude::*;

use super::cost::{CostTable, EdgeCost, EdgeQuery, EdgeValue, LegCost, RouteObjective, TableCost};
use super::field::{NodeCurrents, RouteField};
use super::lattice::RouteGraph;
use super::search::heuristic;
pub use super::shared::SharedTableCost;
use super::smooth::smooth;
use super::turns::TurnStates;
use super::{
    Laid, RouteError, RouteProblem, RouteSettings, RouteStats, RoutedMission, RoutedPair, lay,
    route_mission_by, turn_per_rad,
};
use crate::model::CycleModel;
use crate::plan::Objective;
use crate::plan::ensemble::{BUDGET_SLACK, Robust, weighted_cvar, weighted_quantile};
use crate::plan::geometry::Position;
use crate::plan::search::depth_levels;

/// The price of a second past the deadline in one member, W: an hour late
/// costs 3.6 MJ, more than a glider's whole transect, so the search avoids
/// late members before it saves energy.
pub const LATE_PRICE_W: f64 = 1e3;

/// The prices of time (W) the search tries, in order, with a deadline and
/// `p_arrive_min`.
pub const PRICES_W: &[f64] = &[0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0];

/// Most memory the members' node currents may take together, bytes.
pub const MAX_MEMBER_CURRENT_BYTES: usize = 4 << 30;

/// Members at and above which a node's edges are costed in parallel.
const PARALLEL_MEMBERS: usize = 4;

/// What the search minimises over the members.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberObjective {
    /// The members' weights (sum 1), in member order.
    pub weights: Vec<f64>,
    /// The statistic of the members' partial costs.
    pub robust: Robust,
    /// CVaR level.
    pub alpha: f64,
    /// Deadline, s since 1970 (as the labels' times); `None`: no penalty.
    pub deadline_s: Option<f64>,
    /// Price of a second past the deadline per member, W.
    pub late_price_w: f64,
}

impl MemberObjective {
    /// The plain statistic (no deadline) of `weights`.
    pub fn new(weights: Vec<f64>, robust: Robust, alpha: f64) -> Self {
        MemberObjective {
            weights,
            robust,
            alpha,
            deadline_s: None,
            late_price_w: 0.0,
        }
    }

    /// Member m's partial cost: its cost plus the price of its lateness.
    #[inline]
    pub(super) fn partial(&self, cost: f64, arrive_s: f64) -> f64 {
        match self.deadline_s {
            Some(d) if arrive_s > d => cost + self.late_price_w * (arrive_s - d),
            _ => cost,
        }
    }

    /// The statistic of the members' partial costs.
    pub fn score(&self, partial: &[f64]) -> f64 {
        let w = &self.weights;
        match self.robust {
            Robust::Mean => partial.iter().zip(w).map(|(c, w)| w * c).sum(),
            Robust::Worst => partial.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Robust::P90 | Robust::Cvar => {
                let v: Vec<Option<f64>> = partial.iter().map(|&c| Some(c)).collect();
                if self.robust == Robust::P90 {
                    weighted_quantile(w, &v, 0.9).unwrap_or(f64::INFINITY)
                } else {
                    weighted_cvar(w, &v, self.alpha)
                }
            }
        }
    }
}

/// The members' edge costs as the members' search asks them: every
/// member's value of one edge, each departing at its own clock. The
/// boundary between the search's loop (which edges, in which order, in
/// parallel or not) and what an edge costs the members.
pub trait MemberCosts: Sync {
    /// How many members.
    fn members(&self) -> usize;

    /// A lower bound on any member's cost per metre of any edge (the A*
    /// heuristic's; 0: Dijkstra).
    fn lower_bound_per_m(&self) -> f64;

    /// Each member's value of edge `q` leaving at `at[m]` (member order),
    /// given the members' costs so far `so_far` and the objective `obj`
    /// (a cost that chooses one setting for all members chooses by them);
    /// `None` when some member cannot fly it.
    fn edge(
        &self,
        q: &EdgeQuery,
        at: &[f64],
        so_far: &[f64],
        obj: &MemberObjective,
    ) -> Option<Vec<EdgeValue>>;

    /// Each of `edges` (all leaving one node, member m there at `at[m]`)
    /// as [`Self::edge`] values it, in order; over the edges in parallel
    /// when `parallel` (collected in order: the same for any thread
    /// count). A cost may share the work the edges have in common (the
    /// start node's currents) but must give [`Self::edge`]'s values bit
    /// for bit.
    fn node_edges(
        &self,
        edges: &[EdgeQuery],
        at: &[f64],
        so_far: &[f64],
        obj: &MemberObjective,
        parallel: bool,
    ) -> Vec<Option<Vec<EdgeValue>>> {
        each_edge(self, edges, at, so_far, obj, parallel)
    }
}

/// [`MemberCosts::node_edges`] edge by edge.
pub(super) fn each_edge<S: MemberCosts + ?Sized>(
    costs: &S,
    edges: &[EdgeQuery],
    at: &[f64],
    so_far: &[f64],
    obj: &MemberObjective,
    parallel: bool,
) -> Vec<Option<Vec<EdgeValue>>> {
    let eval = |q: &EdgeQuery| costs.edge(q, at, so_far, obj);
    if parallel {
        edges.par_iter().map(eval).collect()
    } else {
        edges.iter().map(eval).collect()
    }
}

/// Each member flies each edge at its own best setting (a relaxation of a
/// plan, which sends one setting to every member).
impl<C: EdgeCost> MemberCosts for [C] {
    fn members(&self) -> usize {
        self.len()
    }

    fn lower_bound_per_m(&self) -> f64 {
        self.iter()
            .map(|c| c.lower_bound_per_m())
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    }

    fn edge(
        &self,
        q: &EdgeQuery,
        at: &[f64],
        _: &[f64],
        _: &MemberObjective,
    ) -> Option<Vec<EdgeValue>> {
        self.iter()
            .zip(at)
            .map(|(c, &t)| c.cost(&EdgeQuery { depart_s: t, ..*q }))
            .collect()
    }
}

impl<C: EdgeCost> MemberCosts for Vec<C> {
    fn members(&self) -> usize {
        self.len()
    }
    fn lower_bound_per_m(&self) -> f64 {
        self[..].lower_bound_per_m()
    }
    fn edge(
        &self,
        q: &EdgeQuery,
        at: &[f64],
        so_far: &[f64],
        obj: &MemberObjective,
    ) -> Option<Vec<EdgeValue>> {
        self[..].edge(q, at, so_far, obj)
    }
}

/// A path found against the members.
#[derive(Debug, Clone, PartialEq)]
pub struct MembersPath {
    /// Node ids from start to goal.
    pub nodes: Vec<usize>,
    /// The statistic of the members' partial costs at the goal.
    pub score: f64,
    /// Per member: cost under its edge cost (J or s; with a price of time
    /// energy + price x time).
    pub cost: Vec<f64>,
    /// Per member: energy, J.
    pub energy_j: Vec<f64>,
    /// Per member: time, s.
    pub time_s: Vec<f64>,
    /// Per member: arrival at each node of the path, s.
    pub arrive_s: Vec<Vec<f64>>,
    /// Nodes expanded.
    pub expanded: usize,
    /// Member edge costs evaluated (edges x members).
    pub edges_costed: usize,
    /// The A* heuristic's cost per metre (0: Dijkstra).
    pub lower_bound_per_m: f64,
}

/// A heap entry (min on f, then node id: a fixed order on ties).
#[derive(PartialEq)]
struct Open {
    f: f64,
    node: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f).then_with(|| o.node.cmp(&self.node))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Time-dependent label-setting A* (or Dijkstra) from `start` (every
/// member leaving at `t0_s`) to `goal` against the members' edge costs
/// `costs` (member order): see the module's notes. An edge is taken only
/// if every member can fly it. Members' edge costs run in parallel for
/// four members or more, collected in member order (the same answer for
/// any thread count). With one member of weight 1 and `mean` it is
/// [`search`](super::search()) exactly. `None` when the goal is cut off.
pub fn search_members<S: MemberCosts + ?Sized>(
    g: &RouteGraph,
    costs: &S,
    obj: &MemberObjective,
    start: usize,
    goal: usize,
    t0_s: f64,
    astar: bool,
) -> Option<MembersPath> {
    search_states(
        g,
        costs,
        obj,
        (start, goal),
        t0_s,
        astar,
        TurnStates::plain(),
    )
}

/// [`search_members`] with every change of heading at a node costing
/// `penalty_per_rad` per radian in every member (the single-source
/// [`search_turning`](super::turns::search_turning)'s states: a label per
/// node and incoming move, each member's cost carrying the penalty, so
/// the statistic orders labels by it). The path's per-member `cost` is
/// its edges' alone (the penalty left out, as the single-source search
/// reports it); `score` includes it. With one member of weight 1 and
/// `mean` it is `search_turning` exactly.
#[allow(clippy::too_many_arguments)]
pub fn search_members_turning<S: MemberCosts + ?Sized>(
    g: &RouteGraph,
    costs: &S,
    obj: &MemberObjective,
    start: usize,
    goal: usize,
    t0_s: f64,
    astar: bool,
    penalty_per_rad: f64,
) -> Option<MembersPath> {
    let states = TurnStates::turning(g.lattice.moves.len(), penalty_per_rad);
    search_states(g, costs, obj, (start, goal), t0_s, astar, states)
}

/// The members' search over `states` (nodes, or nodes and incoming moves).
// Long because: the A* loop with its per-member relaxation reads best whole.
fn search_states<S: MemberCosts + ?Sized>(
    g: &RouteGraph,
    costs: &S,
    obj: &MemberObjective,
    (start, goal): (usize, usize),
    t0_s: f64,
    astar: bool,
    states: TurnStates,
) -> Option<MembersPath> {
    let lat = &g.lattice;
    let (n, k) = (states.len(lat.len()), costs.members());
    if k == 0 || obj.weights.len() != k {
        return None;
    }
    let lambda = if astar {
        costs.lower_bound_per_m()
    } else {
        0.0
    };
    let h = heuristic(g, lambda, goal, astar);
    let turning = states.is_turning();
    let mut score = vec![f64::INFINITY; n];
    // Per state and member: cost (with the turns' penalty when turning),
    // the edges' cost alone (only when turning), energy, arrival.
    let mut cost = vec![0.0f64; n * k];
    let mut edge_cost = vec![0.0f64; if turning { n * k } else { 0 }];
    let mut energy = vec![0.0f64; n * k];
    let mut arrive = vec![f64::NAN; n * k];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let (mut expanded, mut edges_costed) = (0usize, 0usize);
    let mut heap = BinaryHeap::new();
    let s0 = states.start(start);
    score[s0] = 0.0;
    arrive[s0 * k..(s0 + 1) * k].fill(t0_s);
    heap.push(Open {
        f: h(start),
        node: s0,
    });
    let (mut partial, mut thru) = (vec![0.0f64; k], vec![0.0f64; k]);
    let (mut edges, mut next, mut at) = (Vec::<EdgeQuery>::new(), Vec::new(), Vec::<f64>::new());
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
        edges.clear();
        next.clear();
        for m in 0..lat.moves.len() {
            let (Some(cap), Some(nb)) = (g.edge_cap_m(node, m), lat.neighbour(node, m)) else {
                continue;
            };
            let t = states.next(nb, m);
            if closed[t] {
                continue;
            }
            let (length_m, bearing_rad) = g.edge_geometry(node, m);
            edges.push(EdgeQuery {
                from: node,
                to: nb,
                from_pos,
                to_pos: lat.position(nb),
                length_m,
                bearing_rad,
                depth_cap_m: cap,
                depart_s: t0_s,
            });
            next.push((t, states.penalty(in_bearing, bearing_rad)));
        }
        edges_costed += edges.len() * k;
        at.clear();
        at.extend_from_slice(&arrive[s * k..(s + 1) * k]);
        let so_far = &cost[s * k..(s + 1) * k];
        let vals = costs.node_edges(&edges, &at, so_far, obj, k >= PARALLEL_MEMBERS);
        let base = s * k;
        for ((q, &(t, pen)), v) in edges.iter().zip(&next).zip(vals) {
            let Some(v) = v else { continue };
            // A member's cost through the edge (and the turn into it).
            let through = |m: usize, vm: &EdgeValue| {
                let c = cost[base + m] + vm.cost;
                if turning { c + pen } else { c }
            };
            for (m, ((p, c), vm)) in partial.iter_mut().zip(&mut thru).zip(&v).enumerate() {
                *c = through(m, vm);
                *p = obj.partial(*c, at[m] + vm.time_s);
            }
            let ng = obj.score(&partial);
            if ng < score[t] {
                score[t] = ng;
                for (m, vm) in v.iter().enumerate() {
                    cost[t * k + m] = thru[m];
                    if turning {
                        edge_cost[t * k + m] = edge_cost[base + m] + vm.cost;
                    }
                    energy[t * k + m] = energy[base + m] + vm.energy_j;
                    arrive[t * k + m] = at[m] + vm.time_s;
                }
                parent[t] = s;
                heap.push(Open {
                    f: ng + h(q.to),
                    node: t,
                });
            }
        }
    }
    let end = found?;
    let mut path = vec![end];
    while let Some(&last) = path.last() {
        let p = parent[last];
        if p == usize::MAX {
            break;
        }
        path.push(p);
    }
    path.reverse();
    let member = |v: &[f64], m: usize| v[end * k + m];
    let edges_of = if turning { &edge_cost } else { &cost };
    Some(MembersPath {
        score: score[end],
        cost: (0..k).map(|m| member(edges_of, m)).collect(),
        energy_j: (0..k).map(|m| member(&energy, m)).collect(),
        time_s: (0..k).map(|m| member(&arrive, m) - t0_s).collect(),
        arrive_s: (0..k)
            .map(|m| path.iter().map(|&v| arrive[v * k + m]).collect())
            .collect(),
        nodes: path.iter().map(|&v| states.node(v)).collect(),
        expanded,
        edges_costed,
        lower_bound_per_m: lambda,
    })
}

/// An ensemble's members as the route search asks them.
#[derive(Debug, Clone)]
pub struct Members<'a, F: RouteField + ?Sized> {
    /// Each member's water, in member order.
    pub fields: Vec<&'a F>,
    /// The members' weights (sum 1).
    pub weights: Vec<f64>,
    /// The statistic minimised.
    pub robust: Robust,
    /// CVaR level.
    pub alpha: f64,
    /// Least weighted share of members arriving within the deadline.
    pub p_arrive_min: Option<f64>,
}

/// What the search against the members found for one pair of waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct MembersSearch {
    /// The lattice path and the members' figures along it.
    pub path: MembersPath,
    /// The price of time the path was searched at, W.
    pub price_w: f64,
    /// Weighted share of members whose label arrives within the deadline
    /// (1 without one).
    pub p_arrive: f64,
    /// Searches run (prices tried).
    pub searches: usize,
}

/// The members' node currents on one lattice, refused past
/// [`MAX_MEMBER_CURRENT_BYTES`] before any is sampled.
pub fn member_currents<F: RouteField + ?Sized>(
    fields: &[&F],
    graph: &RouteGraph,
    depths_m: &[f64],
) -> Result<Vec<NodeCurrents>, RouteError> {
    let steps: usize = fields.iter().map(|f| f.time_steps_s().len().max(1)).sum();
    let bytes = steps
        .checked_mul(graph.lattice.len())
        .and_then(|b| b.checked_mul(depths_m.len()))
        .and_then(|b| b.checked_mul(8));
    if bytes.is_none_or(|b| b > MAX_MEMBER_CURRENT_BYTES) {
        return Err(RouteError::Lattice(format!(
            "the currents of {} members at {} nodes x {} depths need {} MB (limit {} MB); use a coarser resolution or fewer members",
            fields.len(),
            graph.lattice.len(),
            depths_m.len(),
            bytes.map_or_else(
                || "more than usize::MAX bytes, beyond any".into(),
                |b| (b >> 20).to_string()
            ),
            MAX_MEMBER_CURRENT_BYTES >> 20
        )));
    }
    fields
        .iter()
        .map(|f| NodeCurrents::new(*f, &graph.lattice, &graph.water, depths_m))
        .collect()
}

/// Refuses the turn-penalised members' search where its labels (four
/// figures per member for every node and incoming move) would take more
/// than [`MAX_MEMBER_CURRENT_BYTES`].
fn check_turn_labels(graph: &RouteGraph, members: usize) -> Result<(), RouteError> {
    let states = graph
        .lattice
        .len()
        .checked_mul(graph.lattice.moves.len() + 1);
    let bytes = states
        .and_then(|s| s.checked_mul(members))
        .and_then(|b| b.checked_mul(4 * 8));
    if bytes.is_none_or(|b| b > MAX_MEMBER_CURRENT_BYTES) {
        return Err(RouteError::Lattice(format!(
            "a turn penalty against {members} members labels every node and heading: {} nodes x {} headings need more than the {} MB limit; use a coarser resolution, fewer members or no turn penalty",
            graph.lattice.len(),
            graph.lattice.moves.len(),
            MAX_MEMBER_CURRENT_BYTES >> 20
        )));
    }
    Ok(())
}

/// Routes from `from` to `to` against the members (`p`'s field, the mean
/// field, lays the lattice's extent and spacing and smooths the path; a
/// node is water where every member has water, its depth the shallowest
/// member's), every member leaving at `t0_s`, dives capped at `cap_m`,
/// with the mission's deadline `deadline_s` (s since 1970) if it has one.
#[allow(clippy::too_many_arguments)]
pub fn route_between_members<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    ms: &Members<'_, F>,
    from: Position,
    to: Position,
    ids: (usize, usize),
    cap_m: f64,
    t0_s: f64,
    st: &RouteSettings,
) -> Result<(RoutedPair, MembersSearch), RouteError> {
    let m = p.mission;
    let depth_at = |pos: &Position| {
        ms.fields.iter().try_fold(f64::INFINITY, |d, f| {
            f.local(pos)?;
            Some(d.min(f.water_depth_m(pos).unwrap_or(f64::INFINITY)))
        })
    };
    let Laid {
        graph,
        start,
        goal,
        bounds,
        spacing_m,
    } = lay(p.field, &depth_at, m, from, to, ids, cap_m, st)?;
    let no_route = |reason: String| RouteError::NoRoute {
        from: ids.0,
        to: ids.1,
        reason,
    };
    let depths = depth_levels(&bounds, &st.table_grid);
    let currents = member_currents(&ms.fields, &graph, &depths)?;
    if st.turn_penalty_m_per_deg > 0.0 {
        check_turn_labels(&graph, ms.fields.len())?;
    }
    let mut max_speed = vec![0.0f64; depths.len()];
    for c in &currents {
        for (a, b) in max_speed.iter_mut().zip(&c.max_speed_mps) {
            *a = a.max(*b);
        }
    }
    let deadline = match m.objective {
        Objective::EnergyWithDeadline(d) => Some(m.start_s.unwrap_or(0.0) + d),
        _ => None,
    };
    let priced = st.objective == RouteObjective::Energy && ms.p_arrive_min.is_some();
    let (deadline, prices) = match deadline {
        Some(d) if priced => (Some(d), PRICES_W),
        _ => (None, &PRICES_W[..1]),
    };
    let obj = MemberObjective {
        deadline_s: deadline,
        late_price_w: LATE_PRICE_W,
        ..MemberObjective::new(ms.weights.clone(), ms.robust, ms.alpha)
    };
    let need = ms.p_arrive_min.unwrap_or(0.0);
    let mut found: Option<MembersSearch> = None;
    for (i, &price) in prices.iter().enumerate() {
        let table = CostTable::priced(
            p.model,
            &m.cond,
            &bounds,
            m.symmetric,
            st.objective,
            &st.table_grid,
            &max_speed,
            st.table_step_mps,
            price,
        );
        let costs = SharedTableCost {
            members: currents
                .iter()
                .map(|c| TableCost {
                    table: &table,
                    currents: c,
                })
                .collect(),
        };
        let path = if st.turn_penalty_m_per_deg > 0.0 {
            let per_rad = turn_per_rad(st, &table, costs.lower_bound_per_m());
            search_members_turning(&graph, &costs, &obj, start, goal, t0_s, st.astar, per_rad)
        } else {
            search_members(&graph, &costs, &obj, start, goal, t0_s, st.astar)
        };
        let Some(path) = path else {
            continue;
        };
        let p_arrive = deadline.map_or(1.0, |d| {
            let slack = BUDGET_SLACK * (d - m.start_s.unwrap_or(0.0));
            path.arrive_s
                .iter()
                .zip(&ms.weights)
                .filter(|(a, _)| a.last().is_some_and(|&t| t <= d + slack))
                .map(|(_, w)| w)
                .sum()
        });
        let s = MembersSearch {
            path,
            price_w: price,
            p_arrive,
            searches: i + 1,
        };
        let met = p_arrive >= need - 1e-12;
        if found.as_ref().is_none_or(|f| s.p_arrive > f.p_arrive) {
            found = Some(s);
        } else if let Some(f) = &mut found {
            f.searches = i + 1;
        }
        if met {
            break;
        }
    }
    let found = found.ok_or_else(|| {
        no_route("land, shallow water, no-go zones or currents stronger than the glider in some member cut the goal off".into())
    })?;
    let real = LegCost {
        model: p.model,
        field: p.field,
        cond: m.cond,
        bounds,
        symmetric: m.symmetric,
        objective: st.objective,
        settings: st.leg_search,
    };
    let route = smooth(
        &graph,
        &found.path.nodes,
        from,
        to,
        &real,
        t0_s,
        st.max_leg_m,
    )
    .map_err(no_route)?;
    let lat = &graph.lattice;
    let stats = RouteStats {
        rows: lat.rows,
        cols: lat.cols,
        walls: graph.water.iter().filter(|w| !**w).count(),
        spacing_m,
        expanded: found.path.expanded,
        edges_costed: found.path.edges_costed,
        lattice_edges: found.path.nodes.len() - 1,
        table_cost: found.path.score,
        lattice_cost: route.lattice_cost,
        route_cost: route.cost,
        lower_bound_per_m: found.path.lower_bound_per_m,
        smoothed: route.smoothed,
    };
    Ok((RoutedPair { route, stats }, found))
}

/// Routes a whole mission against the members (each pair as
/// [`route_between_members`], every member leaving a pair when the
/// smoothed route flown in `p`'s field arrives); the legs are made and
/// flown in `p`'s field (the mean field) as [`route_mission`](super::route_mission)
/// makes them. Also what each pair's search found.
pub fn route_mission_members<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    ms: &Members<'_, F>,
    free: bool,
    st: &RouteSettings,
) -> Result<(RoutedMission, Vec<MembersSearch>), RouteError> {
    let found = RefCell::new(Vec::new());
    let r = route_mission_by(p, free, st, &|from, to, ids, cap, t| {
        let (pair, s) = route_between_members(p, ms, from, to, ids, cap, t, st)?;
        found.borrow_mut().push(s);
        Ok(pair)
    })?;
    Ok((r, found.into_inner()))
}

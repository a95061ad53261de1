//! One setting per edge shared by every member of an ensemble
//! ([`SharedTableCost`]), the edge cost the members' route search
//! ([`search_members`](super::ensemble::search_members)) uses.

use rayon::prelude::*;

use super::cost::{EdgeQuery, EdgeValue, TableCost, TablePair, edge_along_cross};
use super::ensemble::{MemberCosts, MemberObjective, each_edge};
use crate::current::Current;

/// One setting per edge shared by every member (as a plan sends one
/// setting to every member): the candidates are each member's own best
/// setting of the edge (the table's, at its nearest entry), each flown
/// exactly in every member under that member's current at its clock, and
/// the edge takes the candidate whose members' partial costs (so far plus
/// this edge, late-member price included) have the least robust
/// statistic; ties go to the earlier member's. A heuristic: the best
/// shared setting need not be some member's own. One member is its own
/// table cost (`search` exactly).
pub struct SharedTableCost<'a> {
    /// Each member's table cost (one table, the member's currents).
    pub members: Vec<TableCost<'a>>,
}

impl MemberCosts for SharedTableCost<'_> {
    fn members(&self) -> usize {
        self.members.len()
    }

    fn lower_bound_per_m(&self) -> f64 {
        // No pair flown exactly beats the table's least entry: that entry
        // has the strongest along-track current and no cross-track.
        self.members.lower_bound_per_m()
    }

    fn edge(
        &self,
        q: &EdgeQuery,
        at: &[f64],
        so_far: &[f64],
        obj: &MemberObjective,
    ) -> Option<Vec<EdgeValue>> {
        if self.members.len() == 1 {
            return self.members.edge(q, at, so_far, obj);
        }
        // Node costs know lattice edges only.
        if q.from == usize::MAX || q.to == usize::MAX {
            return None;
        }
        let start = self.start_node(q.from, at);
        self.edge_from(q, &start, at, so_far, obj, &mut EdgeScratch::default())
    }

    fn node_edges(
        &self,
        edges: &[EdgeQuery],
        at: &[f64],
        so_far: &[f64],
        obj: &MemberObjective,
        parallel: bool,
    ) -> Vec<Option<Vec<EdgeValue>>> {
        let Some(from) = edges.first().map(|q| q.from) else {
            return Vec::new();
        };
        let one_node = edges.iter().all(|q| q.from == from);
        if self.members.len() == 1 || from == usize::MAX || !one_node {
            return each_edge(self, edges, at, so_far, obj, parallel);
        }
        // The start node's currents once per member and level, not once
        // per edge.
        let start = self.start_node(from, at);
        let eval =
            |sc: &mut EdgeScratch, q: &EdgeQuery| self.edge_from(q, &start, at, so_far, obj, sc);
        if parallel {
            edges
                .par_iter()
                .map_init(EdgeScratch::default, eval)
                .collect()
        } else {
            let mut sc = EdgeScratch::default();
            edges.iter().map(|q| eval(&mut sc, q)).collect()
        }
    }
}

/// The node a node's edges leave from, as each member sees it there: its
/// moment (time step and weight, [`NodeCurrents::time_weight`](super::field::NodeCurrents::time_weight) of its
/// arrival) and its currents at every depth level.
struct StartNode {
    node: usize,
    when: Vec<(usize, f64)>,
    /// `[member][level]`.
    current: Vec<Current>,
    levels: usize,
}

/// One edge's working space, reused over a node's edges (no allocation
/// per edge but the answer).
#[derive(Default)]
struct EdgeScratch {
    /// `[member][level]` (along, cross) current, m/s, levels up to `filled[member]`.
    ac: Vec<(f64, f64)>,
    filled: Vec<usize>,
    cands: Vec<TablePair>,
    vals: Vec<EdgeValue>,
    best: Vec<EdgeValue>,
    partial: Vec<f64>,
}

impl SharedTableCost<'_> {
    /// Every member's moment and currents at node `from`, members there
    /// at `at`.
    fn start_node(&self, from: usize, at: &[f64]) -> StartNode {
        let levels = self
            .members
            .iter()
            .map(|c| c.table.depths_m.len().min(c.currents.depths_m.len()))
            .min()
            .unwrap_or(0);
        let mut when = Vec::with_capacity(at.len());
        let mut current = Vec::with_capacity(at.len() * levels);
        for (c, &t) in self.members.iter().zip(at) {
            let w = c.currents.time_weight(t);
            when.push(w);
            current.extend((0..levels).map(|k| c.currents.at_step(from, k, w)));
        }
        StartNode {
            node: from,
            when,
            current,
            levels,
        }
    }

    /// [`MemberCosts::edge`] of `q` (leaving `start`'s node), the same
    /// values bit for bit: each member's own best pair (its best level by
    /// the table, [`TableCost::best_pair`]), each candidate flown exactly
    /// in every member at the (along, cross) current found for that level
    /// on the way.
    fn edge_from(
        &self,
        q: &EdgeQuery,
        start: &StartNode,
        at: &[f64],
        so_far: &[f64],
        obj: &MemberObjective,
        sc: &mut EdgeScratch,
    ) -> Option<Vec<EdgeValue>> {
        let (k, levels) = (self.members.len(), start.levels);
        let EdgeScratch {
            ac,
            filled,
            cands,
            vals,
            best,
            partial,
        } = sc;
        ac.clear();
        ac.resize(k * levels, (f64::NAN, f64::NAN));
        filled.clear();
        cands.clear();
        let sin_cos = q.bearing_rad.sin_cos();
        // Member m's (along, cross) current at level l, as
        // `TableCost::along_cross` finds it.
        let along_cross = |m: usize, l: usize| {
            let c = &self.members[m];
            let when = start.when[m];
            let a = if l < levels {
                start.current[m * levels + l]
            } else {
                c.currents.at_step(start.node, l, when)
            };
            edge_along_cross(a, c.currents.at_step(q.to, l, when), sin_cos)
        };
        // Every member's end-node block asked for before any is read.
        for (c, &when) in self.members.iter().zip(&start.when) {
            c.currents.prefetch(q.to, when);
        }
        for (m, c) in self.members.iter().enumerate() {
            let row = &mut ac[m * levels..(m + 1) * levels];
            let mut n = 0;
            let (lv, ca, cc, _) = c.table.best_level_by(q.depth_cap_m, |l| {
                let v = along_cross(m, l);
                if l < levels {
                    row[l] = v;
                    n = l + 1;
                }
                v
            })?;
            filled.push(n);
            let p = c.table.pair_near(lv, ca, cc)?;
            if !cands.contains(&p) {
                cands.push(p);
            }
        }
        partial.clear();
        partial.resize(k, 0.0);
        let mut best_score: Option<f64> = None;
        'cand: for &p in cands.iter() {
            vals.clear();
            for (m, c) in self.members.iter().enumerate() {
                let (ca, cc) = if p.level < filled[m] {
                    ac[m * levels + p.level]
                } else {
                    along_cross(m, p.level)
                };
                let Some(v) = c.table.fly_pair(p, ca, cc) else {
                    continue 'cand;
                };
                vals.push(EdgeValue {
                    cost: q.length_m * v[0],
                    energy_j: q.length_m * v[1],
                    time_s: q.length_m * v[2],
                    setting: None,
                });
            }
            for (m, (p, v)) in partial.iter_mut().zip(vals.iter()).enumerate() {
                *p = obj.partial(so_far[m] + v.cost, at[m] + v.time_s);
            }
            let score = obj.score(partial);
            if best_score.is_none_or(|b| score < b) {
                best_score = Some(score);
                std::mem::swap(best, vals);
            }
        }
        best_score.map(|_| best.clone())
    }
}

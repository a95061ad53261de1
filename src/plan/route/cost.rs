//! Edge costs: the trait the search calls, and three costs that implement
//! it: the cost table (the leg cost precomputed per depth as a function of
//! the along- and cross-track current), the leg cost itself (each edge a
//! leg optimised by [`optimize_leg`]), and a GGS2-style fixed-depth,
//! fixed-speed travel time for comparison.

use rayon::prelude::*;

use super::field::{NodeCurrents, RouteField};
use crate::current::Current;
use crate::model::{CycleConditions, CycleModel, CycleSetting};
use crate::plan::geometry::Position;
use crate::plan::search::{
    DepthOptions, OptionGrid, PairCost, PhaseOption, best_option_pair, depth_levels, depth_options,
};
use crate::plan::{
    Leg, LegFlight, LegProblem, SearchBounds, SearchSettings, fly_leg, optimize_leg,
};

/// What a route minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RouteObjective {
    /// Least energy (each edge flown at its least-energy setting).
    #[default]
    Energy,
    /// Least time (each edge flown at its fastest feasible setting).
    Time,
}

/// The price of time that makes a leg's optimisation minimise time (the
/// allocation's steepest price), W.
pub const TIME_PRICE_W: f64 = 1e6;

/// One edge to cost: two nodes (or waypoints) and when the glider leaves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeQuery {
    /// Lattice node the edge starts at (`usize::MAX` off the lattice).
    pub from: usize,
    /// Lattice node the edge ends at (`usize::MAX` off the lattice).
    pub to: usize,
    /// Start position.
    pub from_pos: Position,
    /// End position.
    pub to_pos: Position,
    /// Length, m.
    pub length_m: f64,
    /// Track bearing, rad clockwise from north.
    pub bearing_rad: f64,
    /// Deepest dive allowed along the edge, m.
    pub depth_cap_m: f64,
    /// When the glider starts the edge, s since the mission's start.
    pub depart_s: f64,
}

/// What an edge costs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeValue {
    /// The minimised quantity (J for energy, s for time).
    pub cost: f64,
    /// Energy, J.
    pub energy_j: f64,
    /// Duration, s.
    pub time_s: f64,
    /// The setting the edge is flown at, for costs that choose one.
    pub setting: Option<CycleSetting>,
}

/// An edge cost for the route search. Implementations must be
/// deterministic; `lower_bound_per_m` must never exceed any edge's cost
/// over its length (A* stays exact with it).
pub trait EdgeCost: Sync {
    /// The cost of an edge, or `None` if it cannot be flown.
    fn cost(&self, e: &EdgeQuery) -> Option<EdgeValue>;

    /// A lower bound on cost per metre of track over every edge, at any
    /// time (0 makes A* Dijkstra).
    fn lower_bound_per_m(&self) -> f64 {
        0.0
    }

    /// Whether edge costs do not depend on the departure time.
    fn is_steady(&self) -> bool {
        false
    }

    /// The cost of an edge that replaces a chain of edges flown at
    /// `seeds`: a cost that chooses settings may try them too, so a
    /// shortcut through a uniform field never costs more than the chain
    /// it replaces for want of optimiser precision. Default: [`Self::cost`].
    fn cost_seeded(&self, e: &EdgeQuery, seeds: &[CycleSetting]) -> Option<EdgeValue> {
        let _ = seeds;
        self.cost(e)
    }
}

/// The leg cost per metre of ground at one depth level, tabulated over the
/// along-track (`-c..c`) and cross-track (`0..c`) current.
#[derive(Debug, Clone)]
struct DepthTable {
    /// Half-range of the along-track axis and range of the cross axis, m/s.
    c_mps: f64,
    n_along: usize,
    n_cross: usize,
    /// (objective, energy J/m, time s/m); infinite where infeasible.
    vals: Vec<[f64; 3]>,
    /// Each entry's best (descent, ascent) option ids ([`NO_PAIR`] where
    /// infeasible): the settings an edge shared by several members tries.
    pairs: Vec<[u32; 2]>,
    /// The level's phase options (empty where the pump cannot work).
    phases: [Vec<Option<PhaseOption>>; 2],
}

/// A table entry with no feasible pair.
const NO_PAIR: [u32; 2] = [u32::MAX; 2];

/// What a table entry's objective adds up (the terms of [`per_metre`]).
#[derive(Debug, Clone, Copy)]
struct Pricing {
    pair: PairCost,
    c0: f64,
    c0_energy: f64,
    control_w: f64,
    t_add_s: f64,
}

/// One setting of a cost table: depth level and (descent, ascent) option
/// ids, flown at any current by [`CostTable::fly_pair`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TablePair {
    /// Depth level.
    pub level: usize,
    /// Descent option id.
    pub descent: u32,
    /// Ascent option id.
    pub ascent: u32,
}

/// The leg cost precomputed per depth level on a grid of along- and
/// cross-track currents: the least cost per metre of ground over the
/// search's grid of phase settings (exact on that grid, by the same
/// Dinkelbach step as [`optimize_leg`]'s grid stage), interpolated
/// bilinearly in the current.
#[derive(Debug, Clone)]
pub struct CostTable {
    /// Depth levels, m, increasing.
    pub depths_m: Vec<f64>,
    /// Current step of the table, m/s.
    pub step_mps: f64,
    /// What the table minimises.
    pub objective: RouteObjective,
    tables: Vec<DepthTable>,
    pricing: Pricing,
}

impl CostTable {
    /// Tabulates the leg cost of `model` within `bounds` at the depth
    /// levels of `grid` (its speed, angle and depth levels), for currents
    /// up to `max_speed_mps[k]` at level k, every `step_mps`.
    #[allow(clippy::too_many_arguments)]
    pub fn new<M: CycleModel + ?Sized>(
        model: &M,
        cond: &CycleConditions,
        bounds: &SearchBounds,
        symmetric: bool,
        objective: RouteObjective,
        grid: &SearchSettings,
        max_speed_mps: &[f64],
        step_mps: f64,
    ) -> Self {
        Self::priced(
            model,
            cond,
            bounds,
            symmetric,
            objective,
            grid,
            max_speed_mps,
            step_mps,
            0.0,
        )
    }

    /// [`Self::new`] with a price of time `price_w` (W) on the energy
    /// objective: each entry minimises energy + `price_w` x time (the
    /// entry's objective column is that sum); ignored for the time
    /// objective. The ensemble route prices time to meet a deadline.
    #[allow(clippy::too_many_arguments)]
    pub fn priced<M: CycleModel + ?Sized>(
        model: &M,
        cond: &CycleConditions,
        bounds: &SearchBounds,
        symmetric: bool,
        objective: RouteObjective,
        grid: &SearchSettings,
        max_speed_mps: &[f64],
        step_mps: f64,
        price_w: f64,
    ) -> Self {
        let ecm = model.ecm();
        let depths_m = depth_levels(bounds, grid);
        let options = OptionGrid::new(ecm, bounds, grid, cond.current_down_mps);
        let power = &ecm.vehicle().power;
        let c0_energy = power.control_power_w * cond.t_add_s + power.comms_power_w * cond.t_com_s;
        let (pair, c0) = match objective {
            RouteObjective::Energy => (
                PairCost::Energy {
                    control_w: power.control_power_w,
                    price_w,
                },
                c0_energy + price_w * cond.t_add_s,
            ),
            RouteObjective::Time => (PairCost::Time, cond.t_add_s),
        };
        let tables = depths_m
            .iter()
            .enumerate()
            .map(|(k, &z)| {
                let cmax = max_speed_mps.get(k).copied().unwrap_or(0.0);
                // One step past the strongest current, so every lookup
                // interpolates inside the table.
                let n_cross = (cmax / step_mps).ceil() as usize + 2;
                let c_mps = (n_cross - 1) as f64 * step_mps;
                let n_along = 2 * n_cross - 1;
                let opts = depth_options(ecm, &options, z, cond.current_down_mps);
                let found: Vec<([f64; 3], [u32; 2])> = (0..n_along * n_cross)
                    .into_par_iter()
                    .map(|id| {
                        let ca = -c_mps + (id / n_cross) as f64 * step_mps;
                        let cc = (id % n_cross) as f64 * step_mps;
                        opts.as_ref().map_or(([f64::INFINITY; 3], NO_PAIR), |o| {
                            per_metre(
                                o,
                                ca,
                                cc,
                                pair,
                                c0,
                                c0_energy,
                                power.control_power_w,
                                cond.t_add_s,
                                symmetric,
                            )
                        })
                    })
                    .collect();
                DepthTable {
                    c_mps,
                    n_along,
                    n_cross,
                    vals: found.iter().map(|f| f.0).collect(),
                    pairs: found.iter().map(|f| f.1).collect(),
                    phases: opts.map_or([Vec::new(), Vec::new()], |o| o.phases),
                }
            })
            .collect();
        Self {
            depths_m,
            step_mps,
            objective,
            tables,
            pricing: Pricing {
                pair,
                c0,
                c0_energy,
                control_w: power.control_power_w,
                t_add_s: cond.t_add_s,
            },
        }
    }

    /// The best pair of the table entry nearest to (`ca`, `cc`) at depth
    /// level `k` (the setting a member's own best edge flies, to the
    /// table's step); `None` where that entry is infeasible.
    pub fn pair_near(&self, k: usize, ca: f64, cc: f64) -> Option<TablePair> {
        let t = &self.tables[k];
        let x = ((ca + t.c_mps) / self.step_mps).clamp(0.0, (t.n_along - 1) as f64);
        let y = (cc.abs() / self.step_mps).min((t.n_cross - 1) as f64);
        let [d, a] = t.pairs[x.round() as usize * t.n_cross + y.round() as usize];
        (d != u32::MAX).then_some(TablePair {
            level: k,
            descent: d,
            ascent: a,
        })
    }

    /// (objective, energy J/m, time s/m) of the setting `p` flown exactly
    /// (no table interpolation) under along-track `ca` and cross-track
    /// `cc` currents, m/s; `None` where it cannot hold the track.
    pub fn fly_pair(&self, p: TablePair, ca: f64, cc: f64) -> Option<[f64; 3]> {
        let ph = &self.tables.get(p.level)?.phases;
        let d = ph[0].get(p.descent as usize).copied().flatten()?;
        let a = ph[1].get(p.ascent as usize).copied().flatten()?;
        let u_need = if ca >= 0.0 { cc.abs() } else { ca.hypot(cc) };
        let ground = |u: f64| (u * u - cc * cc).max(0.0).sqrt() + ca;
        if d.u_mps <= u_need
            || a.u_mps <= u_need
            || ground(d.u_mps) <= 0.0
            || ground(a.u_mps) <= 0.0
        {
            return None;
        }
        let q = &self.pricing;
        let (dist, energy, time) = flown(&d, &a, ca, cc, q.control_w, q.c0_energy, q.t_add_s);
        let r = (q.pair.of(&d) + q.pair.of(&a) + q.c0) / dist;
        Some([r, energy / dist, time / dist])
    }

    /// (objective, energy J/m, time s/m) at depth level `k` under along-track
    /// `ca` and cross-track `cc` currents, m/s; `None` where a corner of the
    /// table cell is infeasible.
    #[inline]
    pub fn lookup(&self, k: usize, ca: f64, cc: f64) -> Option<[f64; 3]> {
        let t = &self.tables[k];
        let x = ((ca + t.c_mps) / self.step_mps).clamp(0.0, (t.n_along - 1) as f64);
        let y = (cc.abs() / self.step_mps).min((t.n_cross - 1) as f64);
        let i = (x as usize).min(t.n_along - 2);
        let j = (y as usize).min(t.n_cross - 2);
        let (fx, fy) = (x - i as f64, y - j as f64);
        let at = |a: usize, b: usize| t.vals[a * t.n_cross + b];
        let (v00, v01, v10, v11) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
        if !v00[0].is_finite() || !v01[0].is_finite() || !v10[0].is_finite() || !v11[0].is_finite()
        {
            return None;
        }
        let mut out = [0.0; 3];
        for (q, o) in out.iter_mut().enumerate() {
            let lo = v00[q] + fy * (v01[q] - v00[q]);
            let hi = v10[q] + fy * (v11[q] - v10[q]);
            *o = lo + fx * (hi - lo);
        }
        Some(out)
    }

    /// The cheapest depth level at or above `depth_cap_m`: the level,
    /// the (along, cross) current `along_cross(k)` gives there, m/s, and
    /// the table's value; the first level on ties. Levels are asked in
    /// order, each once, up to the cap.
    #[inline]
    pub fn best_level_by(
        &self,
        depth_cap_m: f64,
        mut along_cross: impl FnMut(usize) -> (f64, f64),
    ) -> Option<(usize, f64, f64, [f64; 3])> {
        let mut best: Option<(usize, f64, f64, [f64; 3])> = None;
        for (k, &z) in self.depths_m.iter().enumerate() {
            if z > depth_cap_m + 1e-9 {
                break;
            }
            let (ca, cc) = along_cross(k);
            if let Some(v) = self.lookup(k, ca, cc)
                && best.is_none_or(|b| v[0] < b.3[0])
            {
                best = Some((k, ca, cc, v));
            }
        }
        best
    }

    /// The least objective per metre in still water over the depth
    /// levels (J/m or s/m): what a metre of track costs with no current,
    /// the unit of the turn penalty; infinite if no level is feasible.
    pub fn still_water_per_m(&self) -> f64 {
        (0..self.tables.len())
            .filter_map(|k| self.lookup(k, 0.0, 0.0))
            .map(|v| v[0])
            .fold(f64::INFINITY, f64::min)
    }

    /// The least objective per metre anywhere in the table: no edge costed
    /// from it (an interpolation of its entries) costs less per metre.
    pub fn min_per_m(&self) -> f64 {
        self.tables
            .iter()
            .flat_map(|t| t.vals.iter().map(|v| v[0]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// A pair of phase options flown under (`ca`, `cc`): ground distance m,
/// energy J and time s of one cycle.
fn flown(
    d: &PhaseOption,
    a: &PhaseOption,
    ca: f64,
    cc: f64,
    control_w: f64,
    c0_energy: f64,
    t_add_s: f64,
) -> (f64, f64, f64) {
    let ground = |u: f64| (u * u - cc * cc).max(0.0).sqrt() + ca;
    let dist = ground(d.u_mps) * d.time_s + ground(a.u_mps) * a.time_s;
    let energy = d.base_j + a.base_j + control_w * (d.time_s + a.time_s) + c0_energy;
    (dist, energy, d.time_s + a.time_s + t_add_s)
}

/// The best pair's (objective, energy, time) per metre at one table
/// entry, and its (descent, ascent) option ids.
#[allow(clippy::too_many_arguments)]
fn per_metre(
    o: &DepthOptions,
    ca: f64,
    cc: f64,
    pair: PairCost,
    c0: f64,
    c0_energy: f64,
    control_w: f64,
    t_add_s: f64,
    symmetric: bool,
) -> ([f64; 3], [u32; 2]) {
    let none = ([f64::INFINITY; 3], NO_PAIR);
    let u_need = if ca >= 0.0 { cc.abs() } else { ca.hypot(cc) };
    let Some((i, j, r)) = best_option_pair(o, ca, cc, u_need, pair, c0, symmetric) else {
        return none;
    };
    let (Some(d), Some(a)) = (o.phases[0][i], o.phases[1][j]) else {
        return none;
    };
    let (dist, energy, time) = flown(&d, &a, ca, cc, control_w, c0_energy, t_add_s);
    ([r, energy / dist, time / dist], [i as u32, j as u32])
}

/// The table cost: each edge flown at the table's best depth level under
/// the edge's mean depth-averaged current (trapezoid over its two nodes)
/// at the departure time. Lattice edges only (`None` off the lattice).
pub struct TableCost<'a> {
    /// The tabulated leg cost.
    pub table: &'a CostTable,
    /// The currents at the nodes.
    pub currents: &'a NodeCurrents,
}

impl TableCost<'_> {
    /// The edge's mean (along-track, cross-track) current at depth level
    /// `k`, m/s: the trapezoid over its two nodes at the departure time.
    #[inline]
    pub fn along_cross(&self, e: &EdgeQuery, k: usize) -> (f64, f64) {
        self.along_cross_at(e, k, self.currents.time_weight(e.depart_s))
    }

    /// [`Self::along_cross`] with the departure time given as
    /// [`NodeCurrents::time_weight`]'s step and weight `when` (found once
    /// for every level of an edge), m/s.
    #[inline]
    pub fn along_cross_at(&self, e: &EdgeQuery, k: usize, when: (usize, f64)) -> (f64, f64) {
        let a = self.currents.at_step(e.from, k, when);
        let b = self.currents.at_step(e.to, k, when);
        edge_along_cross(a, b, e.bearing_rad.sin_cos())
    }

    /// The table's best setting for the edge: its depth level and pair
    /// (nearest table entry) with the interpolated value; `None` as
    /// [`EdgeCost::cost`].
    pub fn best_pair(&self, e: &EdgeQuery) -> Option<(TablePair, [f64; 3])> {
        let (k, ca, cc, v) = self.best_level(e)?;
        Some((self.table.pair_near(k, ca, cc)?, v))
    }

    fn best(&self, e: &EdgeQuery) -> Option<[f64; 3]> {
        self.best_level(e).map(|b| b.3)
    }

    /// The edge's cheapest depth level within its cap: the level, the
    /// (along, cross) current there, m/s, and the table's value.
    fn best_level(&self, e: &EdgeQuery) -> Option<(usize, f64, f64, [f64; 3])> {
        // Node costs know lattice edges only.
        if e.from == usize::MAX || e.to == usize::MAX {
            return None;
        }
        // One moment for every level: the time step found once.
        let when = self.currents.time_weight(e.depart_s);
        self.table
            .best_level_by(e.depth_cap_m, |k| self.along_cross_at(e, k, when))
    }
}

/// The (along-track, cross-track) mean current of an edge, m/s: the
/// trapezoid of its end nodes' currents `a` and `b` at one level, turned
/// by the track bearing's (sine, cosine) `sc`. What
/// [`TableCost::along_cross_at`] computes, for callers that hold the
/// start node's currents already.
#[inline]
pub fn edge_along_cross(a: Current, b: Current, (s, c): (f64, f64)) -> (f64, f64) {
    let m = Current {
        north_mps: 0.5 * (a.north_mps + b.north_mps),
        east_mps: 0.5 * (a.east_mps + b.east_mps),
    };
    (
        m.north_mps * c + m.east_mps * s,
        -m.north_mps * s + m.east_mps * c,
    )
}

impl EdgeCost for TableCost<'_> {
    fn cost(&self, e: &EdgeQuery) -> Option<EdgeValue> {
        let v = self.best(e)?;
        Some(EdgeValue {
            cost: e.length_m * v[0],
            energy_j: e.length_m * v[1],
            time_s: e.length_m * v[2],
            setting: None,
        })
    }

    fn lower_bound_per_m(&self) -> f64 {
        self.table.min_per_m().max(0.0)
    }

    fn is_steady(&self) -> bool {
        self.currents.is_steady()
    }
}

/// The leg cost itself: each edge is a leg (1 km segments, each taken at
/// the moment the glider enters it) optimised by [`optimize_leg`].
pub struct LegCost<'a, M: CycleModel + ?Sized, F: RouteField + ?Sized> {
    /// The cycle model.
    pub model: &'a M,
    /// The field.
    pub field: &'a F,
    /// Surface times and vertical current.
    pub cond: CycleConditions,
    /// The search box (each leg's depth capped further by its water).
    pub bounds: SearchBounds,
    /// One speed and |gamma| for both phases.
    pub symmetric: bool,
    /// What to minimise.
    pub objective: RouteObjective,
    /// The leg optimiser's settings.
    pub settings: SearchSettings,
}

impl<M: CycleModel + ?Sized, F: RouteField + ?Sized> LegCost<'_, M, F> {
    /// The leg from `from` to `to` departing at `depart_s`, its dives
    /// capped at `depth_cap_m` (and the water); `None` off the field.
    pub fn leg(
        &self,
        index: usize,
        from: Position,
        to: Position,
        depth_cap_m: f64,
        depart_s: f64,
    ) -> Option<Leg> {
        self.field.leg(index, from, to, depth_cap_m, depart_s)
    }

    fn problem<'b>(&'b self, leg: &'b Leg) -> LegProblem<'b, M> {
        let mut bounds = self.bounds;
        bounds.depth_m.1 = bounds.depth_m.1.min(leg.depth_cap_m);
        LegProblem {
            model: self.model,
            leg,
            cond: self.cond,
            bounds,
            symmetric: self.symmetric,
            time_weight_w: match self.objective {
                RouteObjective::Energy => 0.0,
                RouteObjective::Time => TIME_PRICE_W,
            },
        }
    }

    /// The optimised flight of a leg, or the best of the `seeds` settings
    /// (dives capped at the leg's cap) where one of them does better.
    pub fn fly(&self, leg: &Leg, seeds: &[CycleSetting]) -> Result<LegFlight, String> {
        let p = self.problem(leg);
        let mut best = optimize_leg(&p, &self.settings).best;
        for s in seeds {
            let mut s = *s;
            s.depth_m = s.depth_m.min(p.bounds.depth_m.1);
            if let Ok(f) = fly_leg(self.model, leg, &s, &self.cond) {
                let better = match &best {
                    Ok(b) => p.objective(&f) < p.objective(b),
                    Err(_) => true,
                };
                if better {
                    best = Ok(f);
                }
            }
        }
        best
    }

    /// The value of a flight under the objective.
    fn value(&self, f: &LegFlight) -> EdgeValue {
        EdgeValue {
            cost: match self.objective {
                RouteObjective::Energy => f.energy_j.total,
                RouteObjective::Time => f.time_s,
            },
            energy_j: f.energy_j.total,
            time_s: f.time_s,
            setting: Some(f.setting),
        }
    }
}

impl<M: CycleModel + ?Sized, F: RouteField + ?Sized> EdgeCost for LegCost<'_, M, F> {
    fn cost(&self, e: &EdgeQuery) -> Option<EdgeValue> {
        self.cost_seeded(e, &[])
    }

    fn cost_seeded(&self, e: &EdgeQuery, seeds: &[CycleSetting]) -> Option<EdgeValue> {
        let leg = self.leg(0, e.from_pos, e.to_pos, e.depth_cap_m, e.depart_s)?;
        self.fly(&leg, seeds).ok().map(|f| self.value(&f))
    }

    fn is_steady(&self) -> bool {
        self.field.time_steps_s().len() < 2
    }
}

/// A GGS2-style cost: travel time at one fixed dive depth (the currents'
/// single depth level) and one fixed horizontal speed through the water,
/// crabbing to hold the track. Energy is not modelled (reported as 0):
/// routes found with it are re-flown by the leg cost.
pub struct FixedDepthTimeCost<'a> {
    /// Currents with the one fixed depth level.
    pub currents: &'a NodeCurrents,
    /// Horizontal speed through the water, m/s.
    pub speed_mps: f64,
}

impl EdgeCost for FixedDepthTimeCost<'_> {
    fn cost(&self, e: &EdgeQuery) -> Option<EdgeValue> {
        // Node costs know lattice edges only.
        if e.from == usize::MAX || e.to == usize::MAX {
            return None;
        }
        let a = self.currents.at(e.from, 0, e.depart_s);
        let b = self.currents.at(e.to, 0, e.depart_s);
        let (s, c) = e.bearing_rad.sin_cos();
        let (n, ea) = (
            0.5 * (a.north_mps + b.north_mps),
            0.5 * (a.east_mps + b.east_mps),
        );
        let (ca, cc) = (n * c + ea * s, -n * s + ea * c);
        let u = self.speed_mps;
        if cc.abs() >= u {
            return None;
        }
        let ground = (u * u - cc * cc).sqrt() + ca;
        (ground > 0.0).then(|| {
            let t = e.length_m / ground;
            EdgeValue {
                cost: t,
                energy_j: 0.0,
                time_s: t,
                setting: None,
            }
        })
    }

    fn lower_bound_per_m(&self) -> f64 {
        let c = self.currents.max_speed_mps.first().copied().unwrap_or(0.0);
        1.0 / (self.speed_mps + c)
    }

    fn is_steady(&self) -> bool {
        self.currents.is_steady()
    }
}

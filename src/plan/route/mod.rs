//! Route search: the least-energy (or least-time) path through the
//! currents, not only the straight legs.
//!
//! Between two waypoints the planner lays a [`Lattice`] over the field
//! (start and goal on nodes, 16 or 32 headings per node), makes land and
//! water shallower than the least dive depth walls ([`RouteGraph`]),
//! samples the depth-averaged current at every node, depth level and time
//! step ([`NodeCurrents`]), and runs a time-dependent A* ([`search()`])
//! whose edge cost is a trait ([`EdgeCost`]). The default edge cost is the
//! leg cost tabulated per depth level over the along- and cross-track
//! current ([`CostTable`]): each edge gets its own best speed, glide angles
//! and dive depth for the current at that place, depth and time. The
//! lattice path is then smoothed with the real leg cost ([`smooth()`],
//! [`LegCost`]: every leg optimised by `optimize_leg`), so the answer is a
//! few waypoints and every number reported is the leg cost's own.
//!
//! The heuristic is `lambda * great-circle distance to the goal`, lambda
//! the least cost per metre anywhere in the cost table: every edge costs
//! an interpolation of table entries times its length, so no edge costs
//! less than lambda per metre, and the path to the goal is at least the
//! great-circle distance long: the heuristic is admissible and consistent.

pub mod compare;
pub mod cost;
pub mod ensemble;
pub mod field;
pub mod isochrone;
pub mod lattice;
pub mod names;
pub mod reach;
pub mod search;
mod shared;
pub mod smooth;
pub mod synthetic;
pub mod turns;
pub mod zermelo;

pub use compare::{FixedDepthGlider, fixed_depth_time_route, fixed_depth_time_route_avoiding};
pub use cost::{
    CostTable, EdgeCost, EdgeQuery, EdgeValue, FixedDepthTimeCost, LegCost, RouteObjective,
    TableCost,
};
pub use field::{NodeCurrents, OceanView, RouteField};
pub use lattice::{Lattice, RouteGraph};
pub use search::{LatticePath, search};
pub use smooth::{Smoothed, smooth};

use rayon::prelude::*;

use crate::current::Ocean;
use crate::model::{CycleModel, CycleSetting};
use crate::plan::geometry::{Position, length_and_bearing};
use crate::plan::leg::Leg;
use crate::plan::search::depth_levels;
use crate::plan::{LegPart, LegPlan, Mission, Plan, PlanStatus, SearchSettings, fly_leg};

/// Why a route could not be searched.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RouteError {
    /// The lattice cannot be laid (bad resolution, too many nodes, the
    /// start or goal off the field).
    #[error("{0}")]
    Lattice(String),
    /// The lattice would pass [`lattice::MAX_EDGES`] (nodes x headings):
    /// refused before anything is allocated for it.
    #[error(
        "a {resolution_m} m lattice over this route has {rows} x {cols} nodes x {headings} headings = {edges} edges, over the cap of {cap} (about {cap_mb} MB of search tables); use a coarser resolution",
        edges = rows * cols * headings,
        cap = lattice::MAX_EDGES,
        cap_mb = lattice::MAX_EDGES * lattice::BYTES_PER_EDGE / 1_000_000
    )]
    TooLarge {
        /// The node spacing asked for, m.
        resolution_m: f64,
        /// Nodes along the first axis.
        rows: usize,
        /// Nodes along the second axis.
        cols: usize,
        /// Headings per node.
        headings: usize,
    },
    /// No path: walls or currents cut the goal off.
    #[error("no route from waypoint {from} to waypoint {to}: {reason}")]
    NoRoute {
        /// 0-based index of the first waypoint.
        from: usize,
        /// 0-based index of the second waypoint.
        to: usize,
        /// Why.
        reason: String,
    },
}

/// The lattice's default margin beyond the box of the two waypoints, as a
/// fraction of their distance.
pub const MARGIN_FRACTION: f64 = 0.4;

/// How routes are searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteSettings {
    /// Node spacing, m; `None`: the field's grid spacing (or a fortieth of
    /// the distance, at least 1 km, for fields without a grid).
    pub resolution_m: Option<f64>,
    /// How far the lattice reaches beyond the box of the two waypoints,
    /// m; `None`: [`MARGIN_FRACTION`] (40 %) of their distance.
    pub margin_m: Option<f64>,
    /// Headings per node: 16 or 32.
    pub headings: usize,
    /// What to minimise.
    pub objective: RouteObjective,
    /// Current step of the cost table, m/s.
    pub table_step_mps: f64,
    /// Clearance kept above the sea floor, m.
    pub altitude_m: f64,
    /// The grid of settings and depth levels the cost table uses.
    pub table_grid: SearchSettings,
    /// The leg optimiser's settings for smoothing and the route's own legs
    /// (default: one Nelder-Mead start, see `Default`).
    pub leg_search: SearchSettings,
    /// The leg optimiser's settings for waypoints flown as given
    /// ([`fly_waypoints`]: the straight legs and other planners' routes a
    /// route is compared with), `optimize`'s own (two starts): a handful of
    /// legs, flown as well as `optimize` flies them.
    pub flight_search: SearchSettings,
    /// A* (true) or plain Dijkstra (false); both exact.
    pub astar: bool,
    /// Longest leg smoothing makes, m (bounds the leg optimiser's work
    /// and keeps waypoints within a few days of flight of each other).
    pub max_leg_m: f64,
    /// Turn penalty, metres per degree: each degree of heading change
    /// between lattice edges costs what that many metres of track cost in
    /// still water (the cost table's least cost per metre at zero current,
    /// so the same number serves the energy and the time objective). 0
    /// (the default) is the plain search, bit for bit; above 0 the search
    /// labels every node and incoming heading ([`turns::search_turning`]).
    pub turn_penalty_m_per_deg: f64,
}

impl Default for RouteSettings {
    fn default() -> Self {
        Self {
            resolution_m: None,
            margin_m: None,
            headings: 16,
            objective: RouteObjective::Energy,
            table_step_mps: 0.02,
            altitude_m: 20.0,
            table_grid: SearchSettings {
                grid_depth: 16,
                ..SearchSettings::default()
            },
            // One Nelder-Mead start from the best grid point (plus the
            // seeds smoothing passes): smoothing flies hundreds of legs, and
            // `optimize`'s second start changes a routed leg's energy by
            // under 0.1 % on the fields of docs/routing.md.
            leg_search: SearchSettings {
                starts: 1,
                ..SearchSettings::default()
            },
            flight_search: SearchSettings::default(),
            astar: true,
            max_leg_m: 100_000.0,
            turn_penalty_m_per_deg: 0.0,
        }
    }
}

/// What one routed pair of waypoints took and gave.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteStats {
    /// Lattice rows and columns.
    pub rows: usize,
    /// Lattice columns.
    pub cols: usize,
    /// Nodes that are walls (land or too shallow).
    pub walls: usize,
    /// Node spacing along the two axes, m (at the route's mid latitude).
    pub spacing_m: (f64, f64),
    /// Nodes the search expanded.
    pub expanded: usize,
    /// Edge costs the search evaluated.
    pub edges_costed: usize,
    /// Edges of the lattice path.
    pub lattice_edges: usize,
    /// The lattice path's cost under the cost table.
    pub table_cost: f64,
    /// The lattice path's cost under the real leg cost.
    pub lattice_cost: f64,
    /// The smoothed route's cost under the real leg cost.
    pub route_cost: f64,
    /// The A* heuristic's cost per metre.
    pub lower_bound_per_m: f64,
    /// Whether the smoothed route was kept (else the lattice path).
    pub smoothed: bool,
}

/// A routed pair of waypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutedPair {
    /// The legs as flown.
    pub route: Smoothed,
    /// What the search did.
    pub stats: RouteStats,
}

/// The common parts of a mission a route needs, besides the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteProblem<'a, M: CycleModel + ?Sized, F: RouteField + ?Sized> {
    /// The cycle model.
    pub model: &'a M,
    /// The field.
    pub field: &'a F,
    /// The mission (conditions, bounds, symmetry).
    pub mission: &'a Mission,
    /// Each leg's depth cap before the water lowered it (the mission
    /// file's bounds and `max_depth_m`); `None`: the legs' own caps.
    pub leg_caps_m: Option<&'a [f64]>,
}

impl<'a, M: CycleModel + ?Sized> RouteProblem<'a, M, Ocean> {
    /// The route problem of `mission` in its own ocean, each leg capped as
    /// the mission file capped it (before the water lowered it).
    pub fn of_mission(model: &'a M, mission: &'a Mission) -> Self {
        RouteProblem {
            model,
            field: &mission.ocean,
            mission,
            leg_caps_m: Some(&mission.leg_caps_m),
        }
    }
}

/// The default node spacing for a field and a distance, m.
pub fn default_resolution_m<F: RouteField + ?Sized>(
    field: &F,
    from: &Position,
    dist_m: f64,
) -> f64 {
    let fallback = (dist_m / 40.0).max(1000.0);
    match (field.spacing(), from) {
        (Some((s0, s1)), Position::LatLon { lat_deg, .. }) => {
            let m = lattice::metres_per_degree();
            (s0 * m).min(s1 * m * lat_deg.to_radians().cos())
        }
        (Some((s0, s1)), Position::Local { .. }) => s0.min(s1),
        (None, _) => fallback,
    }
    .max(10.0)
}

/// The water depth at `pos`, m: `None` where the field does not reach
/// (land, or off its grid), infinite where it has no bathymetry there.
pub fn water_depth_at<F: RouteField + ?Sized>(field: &F, pos: &Position) -> Option<f64> {
    field
        .local(pos)
        .map(|_| field.water_depth_m(pos).unwrap_or(f64::INFINITY))
}

/// The water depth under every node of `lattice`, m, as [`water_depth_at`]
/// gives it. Route and reach lay their graphs on it.
pub fn node_water_depths<F: RouteField + ?Sized>(field: &F, lattice: &Lattice) -> Vec<Option<f64>> {
    depths_under(lattice, &|pos| water_depth_at(field, pos))
}

/// `depth_at` (m, `None`: no water) at every node of `lattice`: nodes run
/// in parallel, collected in order.
fn depths_under(
    lattice: &Lattice,
    depth_at: &(dyn Fn(&Position) -> Option<f64> + Sync),
) -> Vec<Option<f64>> {
    (0..lattice.len())
        .into_par_iter()
        .map(|n| depth_at(&lattice.position(n)))
        .collect()
}

/// The currents at every water node of `graph`, sampled at the depth
/// levels the cost table's grid (`st.table_grid`) lays within `bounds`'
/// dive depths (m), at every time step: what the cost table is costed
/// against. Route and reach both sample this way.
pub fn sample_node_currents<F: RouteField + ?Sized>(
    field: &F,
    graph: &RouteGraph,
    bounds: &crate::plan::SearchBounds,
    st: &RouteSettings,
) -> Result<NodeCurrents, RouteError> {
    let depths = depth_levels(bounds, &st.table_grid);
    NodeCurrents::new(field, &graph.lattice, &graph.water, &depths)
}

/// A lattice laid between two waypoints, its walls made: the graph, the
/// start and goal nodes, the search box with its dives capped, the node
/// spacing along the two axes (m, at the route's mid latitude).
pub(crate) struct Laid {
    pub(crate) graph: RouteGraph,
    pub(crate) start: usize,
    pub(crate) goal: usize,
    pub(crate) bounds: crate::plan::SearchBounds,
    pub(crate) spacing_m: (f64, f64),
}

/// Lays the lattice from `from` to `to` over `field` (its spacing and
/// extent) with the water depth `depth_at` gives per node (`None`: no
/// water), dives capped at `cap_m`; refuses a waypoint on land.
#[allow(clippy::too_many_arguments)]
pub(crate) fn lay<F: RouteField + ?Sized>(
    field: &F,
    depth_at: &(dyn Fn(&Position) -> Option<f64> + Sync),
    m: &Mission,
    from: Position,
    to: Position,
    ids: (usize, usize),
    cap_m: f64,
    st: &RouteSettings,
) -> Result<Laid, RouteError> {
    let (dist, _) = length_and_bearing(&from, &to);
    let res = st
        .resolution_m
        .unwrap_or_else(|| default_resolution_m(field, &from, dist));
    let margin = st.margin_m.unwrap_or(MARGIN_FRACTION * dist);
    let lattice = Lattice::between(&from, &to, res, margin, st.headings, field.extent())?;
    let mut bounds = m.bounds;
    bounds.depth_m.1 = bounds.depth_m.1.min(cap_m);
    let no_route = |reason: String| RouteError::NoRoute {
        from: ids.0,
        to: ids.1,
        reason,
    };
    if bounds.depth_m.1 < bounds.depth_m.0 {
        return Err(no_route(format!(
            "the depth cap {:.1} m is shallower than the least dive depth {:.1} m",
            bounds.depth_m.1, bounds.depth_m.0
        )));
    }
    let depth = depths_under(&lattice, depth_at);
    let spacing_m = lattice.spacing_m();
    let graph =
        RouteGraph::new(lattice, depth, bounds.depth_m, st.altitude_m).with_zones(m.zones.clone());
    let lat = &graph.lattice;
    let (s, g) = (
        lat.node_at(&from).unwrap_or(0),
        lat.node_at(&to).unwrap_or(0),
    );
    for (n, w) in [(s, ids.0), (g, ids.1)] {
        if !graph.water[n] {
            return Err(no_route(format!(
                "waypoint {w} is on land or in water shallower than {:.0} m plus the {:.0} m clearance",
                bounds.depth_m.0, st.altitude_m
            )));
        }
    }
    Ok(Laid {
        graph,
        start: s,
        goal: g,
        bounds,
        spacing_m,
    })
}

/// Routes from `from` to `to` (waypoint indices `ids` for messages),
/// leaving at `t0_s`, dives capped at `cap_m`.
pub fn route_between<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    from: Position,
    to: Position,
    ids: (usize, usize),
    cap_m: f64,
    t0_s: f64,
    st: &RouteSettings,
) -> Result<RoutedPair, RouteError> {
    let m = p.mission;
    let depth_at = |pos: &Position| water_depth_at(p.field, pos);
    let Laid {
        graph,
        start: s,
        goal: g,
        bounds,
        spacing_m,
    } = lay(p.field, &depth_at, m, from, to, ids, cap_m, st)?;
    let lat = &graph.lattice;
    let no_route = |reason: String| RouteError::NoRoute {
        from: ids.0,
        to: ids.1,
        reason,
    };
    let currents = sample_node_currents(p.field, &graph, &bounds, st)?;
    let table = CostTable::new(
        p.model,
        &m.cond,
        &bounds,
        m.symmetric,
        st.objective,
        &st.table_grid,
        &currents.max_speed_mps,
        st.table_step_mps,
    );
    let cost = TableCost {
        table: &table,
        currents: &currents,
    };
    let path = if st.turn_penalty_m_per_deg > 0.0 {
        let per_rad = turn_per_rad(st, &table, cost.lower_bound_per_m());
        turns::search_turning(&graph, &cost, s, g, t0_s, st.astar, per_rad)
    } else {
        search(&graph, &cost, s, g, t0_s, st.astar)
    };
    let path = path.ok_or_else(|| {
        no_route("land, shallow water, no-go zones or currents stronger than the glider cut the goal off".into())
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
    let route =
        smooth(&graph, &path.nodes, from, to, &real, t0_s, st.max_leg_m).map_err(no_route)?;
    let stats = RouteStats {
        rows: lat.rows,
        cols: lat.cols,
        walls: graph.water.iter().filter(|w| !**w).count(),
        spacing_m,
        expanded: path.expanded,
        edges_costed: path.edges_costed,
        lattice_edges: path.nodes.len() - 1,
        table_cost: path.cost,
        lattice_cost: route.lattice_cost,
        route_cost: route.cost,
        lower_bound_per_m: cost.lower_bound_per_m(),
        smoothed: route.smoothed,
    };
    Ok(RoutedPair { route, stats })
}

/// The turn penalty per radian of heading change, in the cost's units:
/// what `st.turn_penalty_m_per_deg` metres of track cost in still water
/// per degree (the table's least cost per metre at zero current; the edge
/// cost's lower bound `lower_bound_per_m` where no level is feasible
/// there). The single-source and the members' searches price turns by it.
pub(crate) fn turn_per_rad(st: &RouteSettings, table: &CostTable, lower_bound_per_m: f64) -> f64 {
    let unit = match table.still_water_per_m() {
        u if u.is_finite() => u,
        _ => lower_bound_per_m,
    };
    st.turn_penalty_m_per_deg.to_degrees() * unit
}

/// A mission with its legs replaced by routed legs.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutedMission {
    /// The mission flying the routed legs (plan it with `plan_mission`).
    pub mission: Mission,
    /// Per routed pair: its route and search figures.
    pub pairs: Vec<RoutedPair>,
    /// Index of the mission waypoint each routed waypoint comes from
    /// (`None` for waypoints the route added).
    pub waypoint_of: Vec<Option<usize>>,
    /// The setting each routed leg is flown at (the leg cost's choice), or
    /// why no setting can fly it.
    pub settings: Vec<Result<CycleSetting, String>>,
    /// Departure time of each routed leg, s since the mission's start.
    pub depart_s: Vec<f64>,
    /// What routing changed that the pilot should know (an arrival radius
    /// lowered to half of the leg after it).
    pub warnings: Vec<String>,
}

/// A longitude in [-180, 180), degrees; unchanged (to the bit) when it
/// already is.
fn wrap_lon(lon: f64) -> f64 {
    if (-180.0..180.0).contains(&lon) {
        lon
    } else {
        (lon + 180.0).rem_euclid(360.0) - 180.0
    }
}

/// A position with its longitude in [-180, 180).
fn wrap_position(p: Position) -> Position {
    match p {
        Position::LatLon { lat_deg, lon_deg } => Position::LatLon {
            lat_deg,
            lon_deg: wrap_lon(lon_deg),
        },
        local => local,
    }
}

/// A routed leg with every position's longitude in [-180, 180): the
/// lattice lays a route across the antimeridian in longitudes unwrapped
/// past it (180.2 for -179.8), which the plan, its table and its maps must
/// not show. The leg's currents were read at the unwrapped positions; the
/// fields take both forms alike.
fn wrapped(mut leg: Leg) -> Leg {
    leg.start = wrap_position(leg.start);
    leg.end = wrap_position(leg.end);
    for s in &mut leg.segments {
        s.midpoint = wrap_position(s.midpoint);
    }
    if let Some((_, p)) = &mut leg.shallowest {
        *p = wrap_position(*p);
    }
    leg
}

/// Routes a whole mission: each pair of consecutive waypoints, or (with
/// `free`) only the first to the last; the arrival time of one pair is the
/// departure of the next.
pub fn route_mission<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    free: bool,
    st: &RouteSettings,
) -> Result<RoutedMission, RouteError> {
    route_mission_by(p, free, st, &|from, to, ids, cap, t| {
        route_between(p, from, to, ids, cap, t, st)
    })
}

/// One pair's router: (from, to, waypoint ids, depth cap m, departure s).
pub type PairRouter<'r> =
    dyn Fn(Position, Position, (usize, usize), f64, f64) -> Result<RoutedPair, RouteError> + 'r;

/// [`route_mission`] with each pair routed by `pair` (the single-source
/// search, or the ensemble's); the legs are made and flown in `p`'s field.
pub fn route_mission_by<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    free: bool,
    st: &RouteSettings,
    pair: &PairRouter<'_>,
) -> Result<RoutedMission, RouteError> {
    let m = p.mission;
    let (Some(first), Some(last)) = (m.legs.first(), m.legs.last()) else {
        return Err(RouteError::Lattice("the mission has no legs".into()));
    };
    let cap = |k: usize| {
        p.leg_caps_m
            .and_then(|c| c.get(k).copied())
            .unwrap_or(m.legs[k].depth_cap_m)
    };
    // (from, to, waypoint ids, depth cap).
    let pairs: Vec<(Position, Position, (usize, usize), f64)> = if free {
        // The waypoints between are not visited, so neither are the caps
        // of the legs that end there: the deepest cap holds (the water
        // still caps every leg).
        let c = (0..m.legs.len()).map(cap).fold(0.0, f64::max);
        vec![(first.start, last.end, (0, m.legs.len()), c)]
    } else {
        m.legs
            .iter()
            .enumerate()
            .map(|(k, l)| (l.start, l.end, (l.index, l.index + 1), cap(k)))
            .collect()
    };
    let real = LegCost {
        model: p.model,
        field: p.field,
        cond: m.cond,
        bounds: m.bounds,
        symmetric: m.symmetric,
        objective: st.objective,
        settings: st.leg_search,
    };
    let mut t = m.start_s.unwrap_or(0.0);
    let mut legs = Vec::new();
    let mut routed = Vec::new();
    let mut waypoint_of = vec![Some(0)];
    let (mut settings, mut depart_s) = (Vec::new(), Vec::new());
    for (from, to, ids, cap) in pairs {
        let r = pair(from, to, ids, cap, t)?;
        let w = &r.route.waypoints;
        for k in 0..w.len() - 1 {
            let leg = real
                .leg(
                    legs.len(),
                    w[k],
                    w[k + 1],
                    r.route.caps_m[k],
                    r.route.depart_s[k],
                )
                .ok_or_else(|| RouteError::NoRoute {
                    from: ids.0,
                    to: ids.1,
                    reason: "a routed leg leaves the field".into(),
                })?;
            legs.push(wrapped(leg));
            waypoint_of.push((k + 2 == w.len()).then_some(ids.1));
            settings.push(
                r.route.values[k]
                    .setting
                    .ok_or_else(|| "the leg cost chose no setting".to_string()),
            );
            depart_s.push(r.route.depart_s[k]);
        }
        t = r.route.depart_s.last().copied().unwrap_or(t)
            + r.route.values.last().map_or(0.0, |v| v.time_s);
        routed.push(r);
    }
    let tags: Vec<_> = (0..=m.legs.len())
        .map(|i| names::mission_tag(&m.legs, i))
        .collect();
    let warnings = names::tag_routed(&mut legs, &waypoint_of, &tags);
    Ok(RoutedMission {
        mission: Mission { legs, ..m.clone() },
        pairs: routed,
        waypoint_of,
        settings,
        depart_s,
        warnings,
    })
}

/// The mission's own legs (the straight legs) flown in order by the same
/// leg cost a route uses, each departing when the one before arrives: the
/// straight-leg plan a route is compared with.
pub fn fly_straight<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    st: &RouteSettings,
) -> Result<RoutedMission, RouteError> {
    let m = p.mission;
    let mut waypoints: Vec<Position> = m.legs.iter().map(|l| l.start).collect();
    waypoints.extend(m.legs.last().map(|l| l.end));
    let caps: Vec<f64> = m.legs.iter().map(|l| l.depth_cap_m).collect();
    fly_waypoints(p, &waypoints, &caps, st)
}

/// Waypoints flown in order by the route's leg cost (dives capped at
/// `caps_m` per leg and by the water): any route, e.g. one another planner
/// found, costed the way glider-plan costs its own. A leg no setting can
/// fly keeps the departure time and has no setting: [`plan_routed`] then
/// reports it infeasible.
pub fn fly_waypoints<M: CycleModel + ?Sized, F: RouteField + ?Sized>(
    p: &RouteProblem<'_, M, F>,
    waypoints: &[Position],
    caps_m: &[f64],
    st: &RouteSettings,
) -> Result<RoutedMission, RouteError> {
    let m = p.mission;
    let real = LegCost {
        model: p.model,
        field: p.field,
        cond: m.cond,
        bounds: m.bounds,
        symmetric: m.symmetric,
        objective: st.objective,
        settings: st.flight_search,
    };
    let mut t = m.start_s.unwrap_or(0.0);
    let (mut legs, mut settings, mut depart_s) = (Vec::new(), Vec::new(), Vec::new());
    for (k, w) in waypoints.windows(2).enumerate() {
        let cap = caps_m.get(k).copied().unwrap_or(m.bounds.depth_m.1);
        let leg = real
            .leg(k, w[0], w[1], cap, t)
            .ok_or_else(|| RouteError::Lattice(format!("leg {} leaves the field", k + 1)))?;
        let f = real.fly(&leg, &[]);
        depart_s.push(t);
        settings.push(f.as_ref().map(|f| f.setting).map_err(|e| e.clone()));
        t += f.as_ref().map_or(0.0, |f| f.time_s);
        legs.push(wrapped(leg));
    }
    Ok(RoutedMission {
        mission: Mission { legs, ..m.clone() },
        pairs: Vec::new(),
        waypoint_of: (0..waypoints.len()).map(Some).collect(),
        settings,
        depart_s,
        warnings: Vec::new(),
    })
}

/// The plan of a routed mission: every leg flown at the setting the route
/// chose (so the plan's energy is the route's), with the mission's
/// baseline flown on the same legs for comparison.
pub fn plan_routed<M: CycleModel + ?Sized>(model: &M, r: &RoutedMission) -> Plan {
    let m = &r.mission;
    let mut legs: Vec<LegPlan> = m
        .legs
        .par_iter()
        .zip(&r.settings)
        .map(|(leg, s)| {
            let mut base = m.baseline;
            base.depth_m = base.depth_m.min(leg.depth_cap_m);
            let depart_s = leg.depart_s;
            LegPlan {
                leg: leg.clone(),
                parts: s
                    .clone()
                    .and_then(|s| fly_leg(model, leg, &s, &m.cond).map_err(|e| e.to_string()))
                    .map(|flight| {
                        vec![LegPart {
                            fraction: 1.0,
                            flight,
                        }]
                    }),
                baseline: fly_leg(model, leg, &base, &m.cond).map_err(|e| e.to_string()),
                depart_s,
                arrive_s: depart_s,
            }
        })
        .collect();
    let mut warnings = Vec::new();
    for lp in &mut legs {
        lp.arrive_s = lp.depart_s + lp.time_s();
        if let Some(last) = lp.leg.last_time_s()
            && lp.arrive_s > last
        {
            warnings.push(format!(
                "leg {} ends {:.1} h past the current's last time step; the last step is held",
                lp.leg.index + 1,
                (lp.arrive_s - last) / 3600.0
            ));
        }
    }
    let reason = legs.iter().find_map(|l| {
        l.parts
            .as_ref()
            .err()
            .map(|e| format!("leg {}: {e}", l.leg.index + 1))
    });
    let sum = |f: &dyn Fn(&LegPlan) -> Option<f64>| legs.iter().map(f).sum::<Option<f64>>();
    let feasible = reason.is_none();
    Plan {
        name: m.name.clone(),
        status: if reason.is_some() {
            PlanStatus::Infeasible
        } else {
            PlanStatus::Optimal
        },
        reason,
        shortfall: None,
        energy_j: feasible.then(|| legs.iter().map(|l| l.energy_j().total).sum()),
        time_s: feasible.then(|| legs.iter().map(|l| l.time_s()).sum()),
        margins: *model.ecm().margins(),
        distance_m: legs.iter().map(|l| l.leg.length_m).sum(),
        baseline_energy_j: sum(&|l| l.baseline.as_ref().ok().map(|f| f.energy_j.total)),
        baseline_time_s: sum(&|l| l.baseline.as_ref().ok().map(|f| f.time_s)),
        objective: m.objective,
        start_s: m.start_s,
        warnings,
        legs,
    }
}

//! The route other planners would give, for comparison: a GGS2-style
//! route (the Rutgers glider guidance system's A* on travel time over the
//! depth-averaged current of one fixed dive depth, at one fixed speed
//! through the water). Fly its waypoints with [`super::fly_waypoints`] to
//! cost it the way glider-plan costs its own route.

use super::cost::FixedDepthTimeCost;
use super::field::{NodeCurrents, RouteField};
use super::lattice::{Lattice, RouteGraph};
use super::search::search;
use super::{MARGIN_FRACTION, RouteError, RouteSettings, default_resolution_m};
use crate::plan::geometry::{Position, length_and_bearing};

/// How a GGS2-style planner assumes the glider flies: one dive depth and
/// one speed through the water.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedDepthGlider {
    /// The least dive depth, m (only sets the graph's dive range: every
    /// water node is open to the one depth).
    pub least_depth_m: f64,
    /// The one dive depth the current is averaged to, m.
    pub depth_m: f64,
    /// Horizontal speed through the water, m/s.
    pub speed_mps: f64,
}

/// A GGS2-style route from `from` to `to`, leaving at `t0_s` (s, on the
/// field's clock): the least-time lattice path over the depth-averaged
/// current to `glider.depth_m` at `glider.speed_mps` through the water. It
/// knows land but not the sea floor. The lattice is the one glider-plan's
/// route lays with the same settings (`st`: resolution, margin,
/// headings); its nodes are the waypoints.
pub fn fixed_depth_time_route<F: RouteField + ?Sized>(
    field: &F,
    from: Position,
    to: Position,
    glider: &FixedDepthGlider,
    t0_s: f64,
    st: &RouteSettings,
) -> Result<Vec<Position>, RouteError> {
    fixed_depth_time_route_avoiding(field, from, to, glider, t0_s, st, &Default::default())
}

/// [`fixed_depth_time_route`] kept out of no-go zones (their edges walls,
/// as for glider-plan's own route).
pub fn fixed_depth_time_route_avoiding<F: RouteField + ?Sized>(
    field: &F,
    from: Position,
    to: Position,
    glider: &FixedDepthGlider,
    t0_s: f64,
    st: &RouteSettings,
    zones: &std::sync::Arc<crate::plan::Zones>,
) -> Result<Vec<Position>, RouteError> {
    let (dist_m, _) = length_and_bearing(&from, &to);
    let res = st
        .resolution_m
        .unwrap_or_else(|| default_resolution_m(field, &from, dist_m));
    let margin = st.margin_m.unwrap_or(MARGIN_FRACTION * dist_m);
    let lattice = Lattice::between(&from, &to, res, margin, st.headings, field.extent())?;
    let depth = (0..lattice.len())
        .map(|n| field.local(&lattice.position(n)).map(|_| f64::INFINITY))
        .collect();
    let graph = RouteGraph::new(
        lattice,
        depth,
        (glider.least_depth_m, glider.depth_m),
        st.altitude_m,
    )
    .with_zones(zones.clone());
    let currents = NodeCurrents::new(field, &graph.lattice, &graph.water, &[glider.depth_m])?;
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: glider.speed_mps,
    };
    let no_route = |reason: &str| RouteError::NoRoute {
        from: 0,
        to: 1,
        reason: reason.into(),
    };
    let (s, g) = (
        graph
            .lattice
            .node_at(&from)
            .ok_or_else(|| no_route("the start is off the lattice"))?,
        graph
            .lattice
            .node_at(&to)
            .ok_or_else(|| no_route("the goal is off the lattice"))?,
    );
    if !(graph.water[s] && graph.water[g]) {
        return Err(no_route("the start or the goal is on land"));
    }
    let path = search(&graph, &cost, s, g, t0_s, true)
        .ok_or_else(|| no_route("land or currents faster than the fixed speed cut the goal off"))?;
    Ok(path
        .nodes
        .iter()
        .map(|&n| graph.lattice.position(n))
        .collect())
}

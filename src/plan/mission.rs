//! The mission as the planner holds it: its legs built from checked
//! waypoints in its ocean, the caps the legs started from, the route mode
//! and the origin; and the area its water must cover, which the planner
//! computes and hands to the readers as data.

use std::sync::Arc;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::geometry::{interpolate, length_and_bearing};
use super::leg::SEGMENT_LENGTH_M;
use super::{Leg, Objective, Position, SearchBounds, WaypointTag};
use crate::current::{CurrentField, Ocean};
use crate::model::{CycleConditions, CycleSetting};

/// Legs shorter than this are refused as zero-length, m (the same point
/// written two ways: lon 180 and -180, 0 and 360, two points at a pole).
pub const MIN_LEG_LENGTH_M: f64 = 1.0;

/// How a route planner treats the waypoints.
#[derive(Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum RouteMode {
    /// Visit every waypoint, routing between consecutive ones.
    #[default]
    Waypoints,
    /// Only the first and last waypoints: the route is free in between.
    Free,
}

/// A checked waypoint: where it is, its name and what arriving there means.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    /// Where it is.
    pub position: Position,
    /// Name (the mission's, or `WP<i>` with i its place in the list).
    pub name: String,
    /// Arrival radius, m, when the mission gives one.
    pub radius_m: Option<f64>,
    /// Deepest dive on the leg that ends here, m, when the mission gives one.
    pub max_depth_m: Option<f64>,
}

impl Waypoint {
    fn tag(&self) -> WaypointTag {
        WaypointTag {
            name: self.name.clone(),
            radius_m: self.radius_m,
        }
    }
}

/// A mission ready to plan: legs built in its ocean, limits set.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// Name.
    pub name: String,
    /// The legs, in order.
    pub legs: Vec<Leg>,
    /// Surface times and vertical current per cycle.
    pub cond: CycleConditions,
    /// The search box (each leg's depth capped further by its own cap).
    pub bounds: SearchBounds,
    /// One speed and |gamma| for both phases.
    pub symmetric: bool,
    /// What to minimise.
    pub objective: Objective,
    /// The naive plan to compare with: one fixed setting for every leg
    /// (its depth capped per leg).
    pub baseline: CycleSetting,
    /// When the mission starts, s since 1970-01-01T00:00:00 UTC; `None`
    /// when it gives no clock time (times then count from 0).
    pub start_s: Option<f64>,
    /// All of the mission's water (shared: a mission is cloned per route;
    /// the default is still water with no floor known).
    pub ocean: Arc<Ocean>,
    /// Each leg's depth cap from the bounds and its end waypoint's
    /// `max_depth_m`, m, before the water lowered it (a route may go round
    /// what made it shallow); empty: the legs' own caps.
    pub leg_caps_m: Vec<f64>,
    /// How a route planner treats the waypoints.
    pub route: RouteMode,
    /// For x_m/y_m missions: the (lat, lon) of the local origin, degrees,
    /// when the mission gives one.
    pub origin: Option<(f64, f64)>,
    /// The waypoints' names, in order (`WP<i>` where the mission gives
    /// none; may be empty for missions built by hand).
    pub waypoint_names: Vec<String>,
    /// No-go zones a route keeps out of (with their buffers); shared like
    /// the ocean.
    pub zones: Arc<super::Zones>,
}

/// What a mission is made of before its legs are built.
#[derive(Debug, Clone)]
pub struct MissionInput {
    /// Name.
    pub name: String,
    /// The waypoints, at least two, all in one frame.
    pub waypoints: Vec<Waypoint>,
    /// Surface times and vertical current per cycle.
    pub cond: CycleConditions,
    /// The search box; its deepest dive caps every leg.
    pub bounds: SearchBounds,
    /// The deepest dive the bounds allow, m (every leg's cap before its
    /// waypoint's and the water's).
    pub max_depth_m: f64,
    /// One speed and |gamma| for both phases.
    pub symmetric: bool,
    /// What to minimise.
    pub objective: Objective,
    /// The naive plan to compare with.
    pub baseline: CycleSetting,
    /// Start, s since 1970 UTC.
    pub start_s: Option<f64>,
    /// The water.
    pub ocean: Ocean,
    /// How a route planner treats the waypoints.
    pub route: RouteMode,
    /// The local frame's origin (lat, lon), degrees.
    pub origin: Option<(f64, f64)>,
    /// No-go zones, checked.
    pub zones: super::Zones,
}

/// Why a mission's legs cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MissionError {
    /// The current field does not cover a leg.
    #[error("the grid does not cover the route: leg {leg} passes ({a0:.5}, {a1:.5}){extent}")]
    NotCovered {
        /// The leg, 1-based.
        leg: usize,
        /// The point's first coordinate (lat, or x_m).
        a0: f64,
        /// The point's second coordinate (lon, or y_m).
        a1: f64,
        /// What the grid covers, as text (empty for other fields).
        extent: String,
    },
    /// Two consecutive waypoints are the same point.
    #[error(
        "leg {leg} has zero length: waypoints[{}] and waypoints[{leg}] are the same point ({length_m:.3} m apart)",
        leg - 1
    )]
    ZeroLength {
        /// The leg, 1-based (its end waypoint's index).
        leg: usize,
        /// Its length, m.
        length_m: f64,
    },
}

impl Mission {
    /// Builds the legs of `input` in its ocean: each leg capped by the
    /// bounds, its end waypoint's `max_depth_m` and the water under it.
    pub fn build(input: MissionInput) -> Result<Mission, MissionError> {
        let MissionInput {
            name,
            waypoints,
            cond,
            bounds,
            max_depth_m,
            symmetric,
            objective,
            baseline,
            start_s,
            ocean,
            route,
            origin,
            zones,
        } = input;
        let mut legs = Vec::with_capacity(waypoints.len().saturating_sub(1));
        let mut leg_caps_m = Vec::with_capacity(legs.capacity());
        for i in 1..waypoints.len() {
            let cap = waypoints[i]
                .max_depth_m
                .map_or(max_depth_m, |d| d.min(max_depth_m));
            leg_caps_m.push(cap);
            let (a, z) = (waypoints[i - 1].position, waypoints[i].position);
            let leg = build_leg(i - 1, a, z, cap, &ocean).map_err(|p| {
                let (a0, a1) = p.coords();
                let extent = match ocean.field.grid() {
                    Some(g) => {
                        let ((l0, h0), (l1, h1)) = g.extent();
                        format!(" (grid covers [{l0}, {h0}] x [{l1}, {h1}])")
                    }
                    None => String::new(),
                };
                MissionError::NotCovered {
                    leg: i,
                    a0,
                    a1,
                    extent,
                }
            })?;
            if !(leg.length_m >= MIN_LEG_LENGTH_M) {
                return Err(MissionError::ZeroLength {
                    leg: i,
                    length_m: leg.length_m,
                });
            }
            legs.push(leg.with_tags(waypoints[i - 1].tag(), waypoints[i].tag()));
        }
        Ok(Mission {
            name,
            legs,
            cond,
            bounds,
            symmetric,
            objective,
            baseline,
            start_s,
            ocean: Arc::new(ocean),
            leg_caps_m,
            route,
            origin,
            waypoint_names: waypoints.into_iter().map(|w| w.name).collect(),
            zones: Arc::new(zones),
        })
    }
}

/// One leg in `ocean`: a uniform or profile current with no floor is
/// looked up once, not per segment. `Err` names a point the field does not
/// cover.
fn build_leg(
    index: usize,
    a: Position,
    z: Position,
    cap_m: f64,
    ocean: &Ocean,
) -> Result<Leg, Position> {
    match (&ocean.field, &ocean.floor) {
        (CurrentField::Uniform(_) | CurrentField::Profile(_), None) => {
            let (a0, a1) = a.coords();
            match ocean.field.local(a0, a1) {
                Some(c) => Ok(Leg::with_current(index, a, z, cap_m, c)),
                None => Err(a),
            }
        }
        _ => Leg::through(
            index,
            a,
            z,
            cap_m,
            &ocean.field,
            ocean.floor.as_ref(),
            ocean.altitude_m,
        ),
    }
}

/// What a mission's water is read for: flying its legs, or routing
/// through the area round them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WaterUse {
    /// The legs as drawn: the track's box and a few cells around it.
    #[default]
    Track,
    /// A route search: also the area its lattice is laid over (the box of
    /// each routed pair of waypoints widened by
    /// [`route::MARGIN_FRACTION`](super::route::MARGIN_FRACTION) of the
    /// pair's distance).
    Route,
}

/// The area and time a mission's water must cover, computed by the
/// planner from the waypoints: what a forecast or bathymetry reader is
/// asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct WaterArea {
    /// Points along the track as (lat, lon), degrees, in order: each leg's
    /// ends and the ends and midpoints of its segments (what the legs
    /// look up).
    pub track: Vec<(f64, f64)>,
    /// Corners (lat, lon), degrees, of the boxes a route search adds
    /// (empty for [`WaterUse::Track`]).
    pub around: Vec<(f64, f64)>,
    /// The longest the mission can take, s: its length at 5 cm/s over
    /// ground (slower than any glider worth planning), plus a day.
    pub horizon_s: f64,
}

impl WaterArea {
    /// The area `positions` need for `use_`, with `route` saying which
    /// pairs a route search joins.
    pub fn of(positions: &[Position], use_: WaterUse, route: RouteMode) -> WaterArea {
        let len: f64 = positions
            .windows(2)
            .map(|w| length_and_bearing(&w[0], &w[1]).0)
            .sum();
        WaterArea {
            track: track_points(positions),
            around: match use_ {
                WaterUse::Track => Vec::new(),
                WaterUse::Route => route_box_corners(
                    positions,
                    super::route::MARGIN_FRACTION,
                    route == RouteMode::Free,
                ),
            },
            horizon_s: len / 0.05 + 86_400.0,
        }
    }
}

/// Each leg's ends and the ends and midpoints of its segments, (lat, lon).
fn track_points(positions: &[Position]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for w in positions.windows(2) {
        let (len, _) = length_and_bearing(&w[0], &w[1]);
        let n = ((len / SEGMENT_LENGTH_M).ceil() as usize).max(1);
        for k in 0..=2 * n {
            let p = interpolate(&w[0], &w[1], k as f64 / (2 * n) as f64);
            out.push(p.coords());
        }
    }
    out
}

/// The corners (lat, lon) of each routed pair's box widened by
/// `margin_fraction` of the pair's distance (the first and last waypoint
/// only when `free`).
fn route_box_corners(positions: &[Position], margin_fraction: f64, free: bool) -> Vec<(f64, f64)> {
    let pairs: Vec<(Position, Position)> = match (free, positions.first(), positions.last()) {
        (true, Some(a), Some(b)) => vec![(*a, *b)],
        _ => positions.windows(2).map(|w| (w[0], w[1])).collect(),
    };
    let m_per_deg = super::route::lattice::metres_per_degree();
    let mut out = Vec::new();
    for (a, b) in pairs {
        let (dist_m, _) = length_and_bearing(&a, &b);
        let ((la, lo), (lb, mut ob)) = (a.coords(), b.coords());
        // The pair's longitudes one interval, as the track unrolls them.
        ob = lo + (ob - lo + 180.0).rem_euclid(360.0) - 180.0;
        let (lat0, lat1) = (la.min(lb), la.max(lb));
        let dlat = margin_fraction * dist_m / m_per_deg;
        let (lat0, lat1) = ((lat0 - dlat).max(-90.0), (lat1 + dlat).min(90.0));
        let cos = lat0.abs().max(lat1.abs()).to_radians().cos().max(0.05);
        // Under half a turn in all, so the corners unroll as one interval.
        let most = (0.5 * (179.0 - (ob - lo).abs())).max(0.0);
        let dlon = (margin_fraction * dist_m / (m_per_deg * cos)).min(most);
        let (lon0, lon1) = (lo.min(ob) - dlon, lo.max(ob) + dlon);
        out.extend([(lat0, lon0), (lat1, lon0), (lat1, lon1), (lat0, lon1)]);
    }
    out
}

//! No-go zones: polygons (with holes) a route must keep out of, each with
//! a buffer, in the mission's frame (lat/lon degrees, or x_m/y_m). Each
//! zone is projected once onto a local plane (equirectangular about its
//! first vertex: metres north and east; exact for x_m/y_m), and a leg is
//! blocked when its distance to the zone there is under the buffer (or it
//! enters the zone). Over a zone a few hundred km across the projection's
//! error in distance is under 1 %, which a buffer of a few km absorbs.
//!
//! Hand-rolled rather than the `geo` crate: the four operations needed
//! (point in polygon with holes, segment crossing, segment-to-segment
//! distance, ring self-crossing) are 100 lines, and `geo` with its
//! dependencies more than doubles this crate's cold build on the project's
//! shared 2-core machine.

use super::Position;
use super::geometry::{interpolate, length_and_bearing};
use super::route::lattice::metres_per_degree;

/// Most vertices all zones may hold together (the ring checks are
/// quadratic in a ring's vertices; the edge checks linear in all).
pub const MAX_ZONE_VERTICES: usize = 10_000;
/// Largest buffer, m.
pub const MAX_BUFFER_M: f64 = 500_000.0;
/// A leg is checked against the zones in pieces at most this long, m (the
/// straight line in the zone's plane stands for the great circle).
const PIECE_M: f64 = 5_000.0;

/// A point (a, b) in a frame or a plane.
pub type Xy = (f64, f64);
/// A polygon's rings: the first the outside, the rest holes.
pub type Rings = Vec<Vec<Xy>>;

/// One no-go zone as the mission gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// What errors and maps call it (the feature's `name`, else
    /// `avoid[i]` or `avoid[i] feature k`).
    pub name: String,
    /// Its polygons: each a list of closed rings in the mission's frame
    /// ((lat, lon) degrees or (x_m, y_m)), the first the outside, the rest
    /// holes.
    pub polygons: Vec<Vec<Vec<(f64, f64)>>>,
    /// How far a route keeps off it, m.
    pub buffer_m: f64,
}

/// A no-go zone as the maps and the GeoJSON and KML outputs show it.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneOutline {
    /// Its name (errors and plan.json call it so).
    pub name: String,
    /// Each polygon's rings in the plan's frame: the first the outside,
    /// the rest holes.
    pub polygons: Vec<Vec<Vec<Position>>>,
    /// The buffer a route keeps, m.
    pub buffer_m: f64,
}

impl Zones {
    /// The zones' outlines, positions in the frame (lat/lon when `latlon`).
    pub fn outlines(&self, latlon: bool) -> Vec<ZoneOutline> {
        let at = |&(a, b): &(f64, f64)| {
            if latlon {
                Position::LatLon {
                    lat_deg: a,
                    lon_deg: b,
                }
            } else {
                Position::Local { x_m: a, y_m: b }
            }
        };
        self.zones
            .iter()
            .map(|z| ZoneOutline {
                name: z.name.clone(),
                polygons: z
                    .polygons
                    .iter()
                    .map(|p| p.iter().map(|r| r.iter().map(at).collect()).collect())
                    .collect(),
                buffer_m: z.buffer_m,
            })
            .collect()
    }
}

/// A zone projected onto its own plane.
#[derive(Debug, Clone, PartialEq)]
struct Projected {
    /// Reference point (frame coordinates) and metres per unit on each axis.
    origin: (f64, f64),
    unit: (f64, f64),
    latlon: bool,
    /// Every ring's edges in the plane, m (north, east); even-odd over all
    /// rings of a polygon is inside (holes respected).
    polygons: Vec<Vec<Vec<(f64, f64)>>>,
    /// Box of all rings, widened by the buffer, m.
    lo: (f64, f64),
    hi: (f64, f64),
}

/// The mission's no-go zones, ready to test legs against.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Zones {
    /// The zones as given.
    pub zones: Vec<Zone>,
    projected: Vec<Projected>,
}

/// Why a zone cannot be used; each names the zone.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ZoneError {
    /// A ring is not closed or has fewer than 4 positions.
    #[error("{zone}: ring {ring} of polygon {polygon} {why}")]
    Ring {
        /// The zone's name.
        zone: String,
        /// 0-based polygon.
        polygon: usize,
        /// 0-based ring (0 the outside).
        ring: usize,
        /// What is wrong.
        why: String,
    },
    /// A latitude past +-90 (or all of it far from the mission while
    /// swapped it would lie on it): GeoJSON gives [lon, lat].
    #[error("{zone}: {why}")]
    Position {
        /// The zone's name.
        zone: String,
        /// What is wrong.
        why: String,
    },
    /// Too many vertices or a buffer out of range.
    #[error("{0}")]
    Size(String),
    /// A waypoint lies inside a zone or its buffer.
    #[error("waypoint {waypoint} lies inside {zone} or its {buffer_m} m buffer")]
    WaypointInside {
        /// The waypoint's name.
        waypoint: String,
        /// The zone's name.
        zone: String,
        /// The buffer, m.
        buffer_m: f64,
    },
}

fn sub(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0 - b.0, a.1 - b.1)
}

fn cross(a: (f64, f64), b: (f64, f64)) -> f64 {
    a.0 * b.1 - a.1 * b.0
}

/// Whether segments pq and rs cross or touch.
fn segments_meet(p: (f64, f64), q: (f64, f64), r: (f64, f64), s: (f64, f64)) -> bool {
    let d1 = cross(sub(q, p), sub(r, p));
    let d2 = cross(sub(q, p), sub(s, p));
    let d3 = cross(sub(s, r), sub(p, r));
    let d4 = cross(sub(s, r), sub(q, r));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: (f64, f64), b: (f64, f64), c: (f64, f64), d: f64| {
        d == 0.0
            && c.0 >= a.0.min(b.0)
            && c.0 <= a.0.max(b.0)
            && c.1 >= a.1.min(b.1)
            && c.1 <= a.1.max(b.1)
    };
    on(p, q, r, d1) || on(p, q, s, d2) || on(r, s, p, d3) || on(r, s, q, d4)
}

/// Distance from point `c` to segment ab, m.
fn point_segment(c: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let ab = sub(b, a);
    let l2 = ab.0 * ab.0 + ab.1 * ab.1;
    let t = if l2 > 0.0 {
        (((c.0 - a.0) * ab.0 + (c.1 - a.1) * ab.1) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (c.0 - a.0 - t * ab.0).hypot(c.1 - a.1 - t * ab.1)
}

/// Distance between segments pq and rs, m (0 where they meet).
fn segment_segment(p: (f64, f64), q: (f64, f64), r: (f64, f64), s: (f64, f64)) -> f64 {
    if segments_meet(p, q, r, s) {
        return 0.0;
    }
    point_segment(p, r, s)
        .min(point_segment(q, r, s))
        .min(point_segment(r, p, q))
        .min(point_segment(s, p, q))
}

/// Even-odd: whether `c` is inside the polygon's rings (so outside its holes).
fn inside(c: (f64, f64), rings: &[Vec<(f64, f64)>]) -> bool {
    let mut odd = false;
    for ring in rings {
        for w in ring.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a.1 > c.1) != (b.1 > c.1) && c.0 < a.0 + (c.1 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
                odd = !odd;
            }
        }
    }
    odd
}

impl Projected {
    fn of(zone: &Zone, latlon: bool) -> Projected {
        let origin = zone
            .polygons
            .first()
            .and_then(|p| p.first())
            .and_then(|r| r.first())
            .copied()
            .unwrap_or((0.0, 0.0));
        let unit = if latlon {
            let m = metres_per_degree();
            (m, m * origin.0.to_radians().cos().max(0.01))
        } else {
            (1.0, 1.0)
        };
        let mut z = Projected {
            origin,
            unit,
            latlon,
            polygons: Vec::new(),
            lo: (f64::INFINITY, f64::INFINITY),
            hi: (f64::NEG_INFINITY, f64::NEG_INFINITY),
        };
        z.polygons = zone
            .polygons
            .iter()
            .map(|p| {
                p.iter()
                    .map(|r| r.iter().map(|&(a, b)| z.plane(a, b)).collect())
                    .collect()
            })
            .collect();
        for c in z.polygons.iter().flatten().flatten() {
            z.lo = (z.lo.0.min(c.0), z.lo.1.min(c.1));
            z.hi = (z.hi.0.max(c.0), z.hi.1.max(c.1));
        }
        let b = zone.buffer_m;
        (z.lo, z.hi) = ((z.lo.0 - b, z.lo.1 - b), (z.hi.0 + b, z.hi.1 + b));
        z
    }

    /// Frame coordinates to the plane, m; longitudes unwrapped to within
    /// 180 degrees of the origin's (a lattice across the antimeridian
    /// carries 180.2 for -179.8).
    fn plane(&self, a: f64, b: f64) -> (f64, f64) {
        let db = if self.latlon {
            (b - self.origin.1 + 180.0).rem_euclid(360.0) - 180.0
        } else {
            b - self.origin.1
        };
        ((a - self.origin.0) * self.unit.0, db * self.unit.1)
    }

    fn of_position(&self, p: &Position) -> (f64, f64) {
        let (a, b) = p.coords();
        self.plane(a, b)
    }

    /// Distance from segment pq (plane, m) to the zone, m: 0 inside.
    fn distance(&self, p: (f64, f64), q: (f64, f64)) -> f64 {
        let mut d = f64::INFINITY;
        for poly in &self.polygons {
            if inside(p, poly) || inside(q, poly) {
                return 0.0;
            }
            for ring in poly {
                for w in ring.windows(2) {
                    d = d.min(segment_segment(p, q, w[0], w[1]));
                    if d == 0.0 {
                        return 0.0;
                    }
                }
            }
        }
        d
    }
}

impl Zones {
    /// Checks and prepares `zones` in a frame of lat/lon (`latlon`) or
    /// x_m/y_m: every ring closed with at least 4 positions and not
    /// crossing itself or the polygon's other rings, latitudes within
    /// +-90, the buffers and the vertex count in range.
    pub fn new(zones: Vec<Zone>, latlon: bool) -> Result<Zones, ZoneError> {
        let total: usize = zones
            .iter()
            .flat_map(|z| z.polygons.iter().flatten())
            .map(Vec::len)
            .sum();
        if total > MAX_ZONE_VERTICES {
            return Err(ZoneError::Size(format!(
                "the zones hold {total} vertices, over the {MAX_ZONE_VERTICES} allowed"
            )));
        }
        for z in &zones {
            if !(z.buffer_m.is_finite() && (0.0..=MAX_BUFFER_M).contains(&z.buffer_m)) {
                return Err(ZoneError::Size(format!(
                    "{}: buffer_m {} is not in [0, {MAX_BUFFER_M}]",
                    z.name, z.buffer_m
                )));
            }
            if z.polygons.is_empty() {
                return Err(ZoneError::Position {
                    zone: z.name.clone(),
                    why: "has no polygon".into(),
                });
            }
            check_rings(z, latlon)?;
        }
        let projected = zones.iter().map(|z| Projected::of(z, latlon)).collect();
        Ok(Zones { zones, projected })
    }

    /// Whether there are no zones.
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    /// The first zone the straight leg from `a` to `b` (a great circle for
    /// lat/lon, checked in pieces of at most 5 km) comes within the buffer
    /// of, or enters.
    pub fn blocking(&self, a: &Position, b: &Position) -> Option<&Zone> {
        if self.zones.is_empty() {
            return None;
        }
        let (len, _) = length_and_bearing(a, b);
        let n = (len / PIECE_M).ceil().max(1.0) as usize;
        let pts: Vec<Position> = if n == 1 || matches!(a, Position::Local { .. }) {
            vec![*a, *b]
        } else {
            (0..=n)
                .map(|k| interpolate(a, b, k as f64 / n as f64))
                .collect()
        };
        self.projected
            .iter()
            .zip(&self.zones)
            .find(|(pz, z)| {
                pts.windows(2).any(|w| {
                    let (p, q) = (pz.of_position(&w[0]), pz.of_position(&w[1]));
                    let off = p.0.max(q.0) < pz.lo.0
                        || p.0.min(q.0) > pz.hi.0
                        || p.1.max(q.1) < pz.lo.1
                        || p.1.min(q.1) > pz.hi.1;
                    !off && {
                        let d = pz.distance(p, q);
                        d == 0.0 || d < z.buffer_m
                    }
                })
            })
            .map(|(_, z)| z)
    }

    /// The distance from the leg a-b to zone `k` (0 inside), m: for tests
    /// and reports.
    pub fn distance_m(&self, k: usize, a: &Position, b: &Position) -> f64 {
        let pz = &self.projected[k];
        pz.distance(pz.of_position(a), pz.of_position(b))
    }

    /// Refuses a waypoint inside a zone or its buffer, naming both.
    pub fn check_waypoints(&self, waypoints: &[(String, Position)]) -> Result<(), ZoneError> {
        for (name, p) in waypoints {
            if let Some(z) = self.blocking(p, p) {
                return Err(ZoneError::WaypointInside {
                    waypoint: name.clone(),
                    zone: z.name.clone(),
                    buffer_m: z.buffer_m,
                });
            }
        }
        Ok(())
    }
}

/// Why the straight legs cannot be flown: the first leg that enters a
/// zone or its buffer, naming both; `None` when none does.
pub fn straight_leg_crossing(legs: &[super::Leg], zones: &Zones) -> Option<String> {
    legs.iter().find_map(|l| {
        zones.blocking(&l.start, &l.end).map(|z| {
            format!(
                "leg {} ({} -> {}) crosses the no-go zone {} or its {} m buffer; `glider-plan route` goes round it",
                l.number(),
                l.from.name,
                l.to.name,
                z.name,
                z.buffer_m
            )
        })
    })
}

/// The ring checks of one zone.
fn check_rings(z: &Zone, latlon: bool) -> Result<(), ZoneError> {
    for (pi, poly) in z.polygons.iter().enumerate() {
        let bad = |ring: usize, why: String| ZoneError::Ring {
            zone: z.name.clone(),
            polygon: pi,
            ring,
            why,
        };
        for (ri, r) in poly.iter().enumerate() {
            if r.len() < 4 {
                return Err(bad(
                    ri,
                    format!("has {} positions; a closed ring needs at least 4", r.len()),
                ));
            }
            if r.first() != r.last() {
                return Err(bad(
                    ri,
                    "is not closed: its last position must repeat its first".into(),
                ));
            }
            if let Some(&(a, b)) = r.iter().find(|c| !(c.0.is_finite() && c.1.is_finite())) {
                return Err(bad(
                    ri,
                    format!("has a position that is not a number ({a}, {b})"),
                ));
            }
            if latlon && let Some(&(lat, lon)) = r.iter().find(|c| c.0.abs() > 90.0) {
                return Err(ZoneError::Position {
                    zone: z.name.clone(),
                    why: format!(
                        "latitude {lat} is past +-90 (longitude {lon}): GeoJSON gives [longitude, latitude]; are they swapped?"
                    ),
                });
            }
        }
        // No two edges of the polygon's rings may cross, except
        // neighbours on one ring at their shared vertex.
        // (ring, edge, start, end).
        let edges: Vec<(usize, usize, Xy, Xy)> = poly
            .iter()
            .enumerate()
            .flat_map(|(ri, r)| {
                r.windows(2)
                    .enumerate()
                    .map(move |(k, w)| (ri, k, w[0], w[1]))
            })
            .collect();
        for (x, e) in edges.iter().enumerate() {
            for f in &edges[x + 1..] {
                let n = poly[e.0].len() - 1;
                let adjacent = e.0 == f.0 && (f.1 == e.1 + 1 || (e.1 == 0 && f.1 == n - 1));
                if !adjacent && segments_meet(e.2, e.3, f.2, f.3) {
                    let why = if e.0 == f.0 {
                        format!("crosses itself (edges {} and {})", e.1, f.1)
                    } else {
                        format!(
                            "crosses ring {} (a hole must lie inside the outside ring)",
                            f.0
                        )
                    };
                    return Err(bad(e.0, why));
                }
            }
        }
    }
    Ok(())
}

/// Whether every position of `zones` lies farther than `far_m` from all of
/// `waypoints` while, with latitude and longitude swapped, one would lie
/// within `far_m` of one: the sign of a GeoJSON written [lat, lon].
pub fn looks_swapped(zone: &Zone, waypoints: &[Position], far_m: f64) -> bool {
    let pts: Vec<(f64, f64)> = zone.polygons.iter().flatten().flatten().copied().collect();
    let near = |f: &dyn Fn(&(f64, f64)) -> Position| {
        pts.iter().any(|c| {
            waypoints
                .iter()
                .any(|w| length_and_bearing(&f(c), w).0 < far_m)
        })
    };
    let as_is = |c: &(f64, f64)| Position::LatLon {
        lat_deg: c.0,
        lon_deg: c.1,
    };
    let swapped = |c: &(f64, f64)| Position::LatLon {
        lat_deg: c.1.clamp(-90.0, 90.0),
        lon_deg: c.0,
    };
    !near(&as_is) && near(&swapped)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(name: &str, c: (f64, f64), half: f64, buffer_m: f64) -> Zone {
        let (a, b) = c;
        Zone {
            name: name.into(),
            polygons: vec![vec![vec![
                (a - half, b - half),
                (a - half, b + half),
                (a + half, b + half),
                (a + half, b - half),
                (a - half, b - half),
            ]]],
            buffer_m,
        }
    }

    fn local(x: f64, y: f64) -> Position {
        Position::Local { x_m: x, y_m: y }
    }

    #[test]
    fn distances_buffers_and_holes() {
        let mut z = square("box", (0.0, 0.0), 1000.0, 500.0);
        // A hole 400 m square in the middle.
        z.polygons[0].push(vec![
            (-200.0, -200.0),
            (200.0, -200.0),
            (200.0, 200.0),
            (-200.0, 200.0),
            (-200.0, -200.0),
        ]);
        let zs = Zones::new(vec![z], false).unwrap();
        // 1400 m north of the box's side: 400 m off it, inside the buffer.
        assert_eq!(
            zs.distance_m(0, &local(1400.0, -5000.0), &local(1400.0, 5000.0)),
            400.0
        );
        assert!(
            zs.blocking(&local(1400.0, -5000.0), &local(1400.0, 5000.0))
                .is_some()
        );
        assert!(
            zs.blocking(&local(1600.0, -5000.0), &local(1600.0, 5000.0))
                .is_none()
        );
        // In the hole: 200 m from its sides, 0 from the zone only if inside.
        assert_eq!(zs.distance_m(0, &local(0.0, 0.0), &local(0.0, 0.0)), 200.0);
        assert_eq!(
            zs.distance_m(0, &local(500.0, 500.0), &local(500.0, 500.0)),
            0.0
        );
        // Crossing the whole box: 0.
        assert_eq!(
            zs.distance_m(0, &local(-5000.0, 600.0), &local(5000.0, 600.0)),
            0.0
        );
    }

    #[test]
    fn bad_rings_are_refused_by_name() {
        let mut open = square("open", (0.0, 0.0), 1.0, 0.0);
        open.polygons[0][0].pop();
        let e = Zones::new(vec![open], true).unwrap_err().to_string();
        assert!(e.contains("open") && e.contains("not closed"), "{e}");
        let bow = Zone {
            name: "bow tie".into(),
            polygons: vec![vec![vec![
                (0.0, 0.0),
                (1.0, 1.0),
                (1.0, 0.0),
                (0.0, 1.0),
                (0.0, 0.0),
            ]]],
            buffer_m: 0.0,
        };
        let e = Zones::new(vec![bow], true).unwrap_err().to_string();
        assert!(e.contains("bow tie") && e.contains("crosses itself"), "{e}");
        let far = square("lane", (14.7, 36.0), 0.1, 0.0);
        let e = Zones::new(vec![far.clone()], true);
        assert!(e.is_ok());
        let wp = [Position::LatLon {
            lat_deg: 36.0,
            lon_deg: 14.2,
        }];
        assert!(looks_swapped(&far, &wp, 200_000.0));
        let e = Zones::new(vec![square("polar", (95.0, 10.0), 1.0, 0.0)], true).unwrap_err();
        assert!(e.to_string().contains("swapped"), "{e}");
    }
}

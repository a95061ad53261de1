//! Isochrones: the boundary of the set of lattice nodes reached within a
//! time, as polygons in the lattice's frame. Marching squares (the
//! `contour` crate) on the nodes' times, the crossing placed by linear
//! interpolation between two nodes, so a front lies between the last node
//! reached in time and the first one not; several pieces and holes (an
//! island inside the set, a zone) are kept, each hole under the smallest
//! outside ring that holds it.

use contour::ContourBuilder;

use super::lattice::Lattice;
use crate::current::Frame;
use crate::plan::geometry::EARTH_RADIUS_M;

/// One ring: frame coordinates (first axis, second axis) — (lat, lon)
/// degrees or (x_m north, y_m east) — closed (the last point is the first).
pub type Ring = Vec<(f64, f64)>;

/// One polygon: its outside ring (counter-clockwise with the second axis
/// as x, as GeoJSON has it) then its holes (clockwise).
pub type RingPolygon = Vec<Ring>;

/// The polygons bounding the nodes whose `time_s` is at most `limit_s`
/// (infinite or NaN: never reached), on `lat`. Empty when no node is.
pub fn isochrone(lat: &Lattice, time_s: &[f64], limit_s: f64) -> Vec<RingPolygon> {
    let reached = time_s.iter().filter(|t| **t <= limit_s).count();
    if reached == 0 || lat.rows < 2 || lat.cols < 2 {
        return Vec::new();
    }
    // The crate keeps values >= threshold: negated times. Nodes never
    // reached get a finite value far past the limit, so the front sits at
    // the reached node next to a wall (no interpolation into land).
    let far = -(limit_s.abs() * 1e3 + 1e12);
    let values: Vec<f64> = time_s
        .iter()
        .map(|t| if t.is_finite() { -*t } else { far })
        .collect();
    // Node j sits at grid coordinate j + 0.5 for the crate.
    let builder = ContourBuilder::new(lat.cols, lat.rows, true)
        .x_origin(lat.origin.1 - 0.5 * lat.step.1)
        .y_origin(lat.origin.0 - 0.5 * lat.step.0)
        .x_step(lat.step.1)
        .y_step(lat.step.0);
    let Ok(contours) = builder.contours(&values, &[-limit_s]) else {
        return Vec::new();
    };
    let (lo, hi) = (
        lat.origin,
        lat.coords_at((lat.rows - 1) as f64, (lat.cols - 1) as f64),
    );
    // Rings on the lattice's border close half a cell outside it: clamp.
    let ring_of = |pts: &[contour::Pt]| -> Ring {
        pts.iter()
            .map(|c| (c.y.clamp(lo.0, hi.0), c.x.clamp(lo.1, hi.1)))
            .collect()
    };
    let mut outers: Vec<Ring> = Vec::new();
    let mut holes: Vec<Ring> = Vec::new();
    for c in contours {
        let (mp, _) = c.into_inner();
        for p in mp.0 {
            outers.push(ring_of(&p.exterior().0));
            holes.extend(p.interiors().iter().map(|h| ring_of(&h.0)));
        }
    }
    outers.retain(|r| r.len() >= 4 && signed_area(r) != 0.0);
    let mut polys: Vec<RingPolygon> = outers
        .into_iter()
        .map(|mut r| {
            if signed_area(&r) < 0.0 {
                r.reverse();
            }
            vec![r]
        })
        .collect();
    for mut h in holes.into_iter().filter(|r| r.len() >= 4) {
        if signed_area(&h) > 0.0 {
            h.reverse();
        }
        // The smallest outside ring holding the hole.
        let home = polys
            .iter()
            .enumerate()
            .filter(|(_, p)| inside(&p[0], h[0]))
            .min_by(|a, b| signed_area(&a.1[0]).total_cmp(&signed_area(&b.1[0])))
            .map(|(k, _)| k);
        if let Some(k) = home {
            polys[k].push(h);
        }
    }
    polys
}

/// Twice the signed area of a ring with the second axis as x and the first
/// as y (positive: counter-clockwise), frame units squared.
pub fn signed_area(r: &[(f64, f64)]) -> f64 {
    let n = r.len();
    (0..n)
        .map(|i| {
            let (a, b) = (r[i], r[(i + 1) % n]);
            a.1 * b.0 - b.1 * a.0
        })
        .sum()
}

/// Whether point `p` (frame coordinates) lies inside ring `r` (even-odd).
pub fn inside(r: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut c = false;
    let n = r.len();
    let mut j = n.saturating_sub(1);
    for i in 0..n {
        let (yi, xi) = r[i];
        let (yj, xj) = r[j];
        if (yi > p.0) != (yj > p.0) && p.1 < (xj - xi) * (p.0 - yi) / (yj - yi) + xi {
            c = !c;
        }
        j = i;
    }
    c
}

/// The area of polygons in `frame`, m²: outside rings less their holes; on
/// the sphere for lat/lon (each edge's trapezoid toward the pole, exact
/// for rhumb-line edges), flat for x/y.
pub fn area_m2(frame: Frame, polys: &[RingPolygon]) -> f64 {
    let ring = |r: &Ring| -> f64 {
        match frame {
            Frame::Local => 0.5 * signed_area(r),
            Frame::LatLon => {
                let n = r.len();
                let s: f64 = (0..n)
                    .map(|i| {
                        let (a, b) = (r[i], r[(i + 1) % n]);
                        (b.1 - a.1).to_radians()
                            * (2.0 + a.0.to_radians().sin() + b.0.to_radians().sin())
                    })
                    .sum();
                // Counter-clockwise rings give a negative sum here.
                -0.5 * s * EARTH_RADIUS_M * EARTH_RADIUS_M
            }
        }
    };
    polys
        .iter()
        .map(|p| p.iter().map(ring).sum::<f64>())
        .sum::<f64>()
        .abs()
}

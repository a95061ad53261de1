//! Leg geometry: haversine length and initial great-circle bearing for
//! lat/lon (R = 6,371,000 m), plane geometry for local x/y; points along a
//! leg for the current lookup.

/// Earth radius used for every distance, m (pinned so plans compare).
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// A position in the mission's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Position {
    /// Geographic, degrees.
    LatLon {
        /// Latitude, degrees north.
        lat_deg: f64,
        /// Longitude, degrees east.
        lon_deg: f64,
    },
    /// Local plane, metres.
    Local {
        /// North, m.
        x_m: f64,
        /// East, m.
        y_m: f64,
    },
}

impl Position {
    /// The two coordinates in the frame's order: (lat, lon) or (x_m, y_m).
    pub fn coords(&self) -> (f64, f64) {
        match *self {
            Position::LatLon { lat_deg, lon_deg } => (lat_deg, lon_deg),
            Position::Local { x_m, y_m } => (x_m, y_m),
        }
    }
}

/// Length of the leg from `a` to `b`, m, and its initial bearing, rad
/// clockwise from north in [0, 2 pi). Both positions must share a frame.
pub fn length_and_bearing(a: &Position, b: &Position) -> (f64, f64) {
    match shared_frame(a, b) {
        SharedFrame::LatLon((la1, lo1), (la2, lo2)) => {
            let (p1, p2) = (la1.to_radians(), la2.to_radians());
            let dp = p2 - p1;
            let dl = (lo2 - lo1).to_radians();
            let h = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
            let len = 2.0 * EARTH_RADIUS_M * h.sqrt().min(1.0).asin();
            let y = dl.sin() * p2.cos();
            let x = p1.cos() * p2.sin() - p1.sin() * p2.cos() * dl.cos();
            (len, y.atan2(x).rem_euclid(std::f64::consts::TAU))
        }
        SharedFrame::Local((x1, y1), (x2, y2)) => {
            let (dn, de) = (x2 - x1, y2 - y1);
            (dn.hypot(de), de.atan2(dn).rem_euclid(std::f64::consts::TAU))
        }
        SharedFrame::Mixed => (f64::NAN, f64::NAN),
    }
}

/// The geographic position, degrees (lat, lon in [-180, 180)), of a local
/// point `x_m` north and `y_m` east of `origin` (lat, lon): the point at
/// distance hypot(x, y) along the initial bearing atan2(y, x) on the sphere
/// (azimuthal equidistant about the origin), so distances and bearings from
/// the origin are kept exactly.
pub fn local_to_latlon(origin: (f64, f64), x_m: f64, y_m: f64) -> (f64, f64) {
    let (p1, l1) = (origin.0.to_radians(), origin.1.to_radians());
    let d = x_m.hypot(y_m) / EARTH_RADIUS_M;
    let brg = y_m.atan2(x_m);
    let p2 = (p1.sin() * d.cos() + p1.cos() * d.sin() * brg.cos())
        .clamp(-1.0, 1.0)
        .asin();
    let l2 = l1 + (brg.sin() * d.sin() * p1.cos()).atan2(d.cos() - p1.sin() * p2.sin());
    let lon = (l2.to_degrees() + 180.0).rem_euclid(360.0) - 180.0;
    (p2.to_degrees(), lon)
}

/// The point a fraction `f` of the way from `a` to `b`: along the great
/// circle for lat/lon, a straight line for x/y.
pub fn interpolate(a: &Position, b: &Position, f: f64) -> Position {
    match shared_frame(a, b) {
        SharedFrame::LatLon((la1, lo1), (la2, lo2)) => {
            let to_v = |la: f64, lo: f64| {
                let (la, lo) = (la.to_radians(), lo.to_radians());
                [la.cos() * lo.cos(), la.cos() * lo.sin(), la.sin()]
            };
            let (u, v) = (to_v(la1, lo1), to_v(la2, lo2));
            let dot = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]).clamp(-1.0, 1.0);
            let om = dot.acos();
            let (wa, wb) = if om < 1e-12 {
                (1.0 - f, f)
            } else {
                (((1.0 - f) * om).sin() / om.sin(), (f * om).sin() / om.sin())
            };
            let p = [
                wa * u[0] + wb * v[0],
                wa * u[1] + wb * v[1],
                wa * u[2] + wb * v[2],
            ];
            Position::LatLon {
                lat_deg: p[2].atan2(p[0].hypot(p[1])).to_degrees(),
                lon_deg: p[1].atan2(p[0]).to_degrees(),
            }
        }
        SharedFrame::Local((x1, y1), (x2, y2)) => Position::Local {
            x_m: x1 + f * (x2 - x1),
            y_m: y1 + f * (y2 - y1),
        },
        SharedFrame::Mixed => *a,
    }
}

/// Two positions' coordinates ([`Position::coords`]) by the frame they
/// share: degrees (lat, lon) or metres (x, y).
enum SharedFrame {
    LatLon((f64, f64), (f64, f64)),
    Local((f64, f64), (f64, f64)),
    Mixed,
}

fn shared_frame(a: &Position, b: &Position) -> SharedFrame {
    match (a, b) {
        (Position::LatLon { .. }, Position::LatLon { .. }) => {
            SharedFrame::LatLon(a.coords(), b.coords())
        }
        (Position::Local { .. }, Position::Local { .. }) => {
            SharedFrame::Local(a.coords(), b.coords())
        }
        _ => SharedFrame::Mixed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_degree_of_latitude() {
        let a = Position::LatLon {
            lat_deg: 0.0,
            lon_deg: 0.0,
        };
        let b = Position::LatLon {
            lat_deg: 1.0,
            lon_deg: 0.0,
        };
        let (l, brg) = length_and_bearing(&a, &b);
        assert!((l - EARTH_RADIUS_M * 1f64.to_radians()).abs() < 1e-6);
        assert!(brg.abs() < 1e-12);
        let c = Position::LatLon {
            lat_deg: 0.0,
            lon_deg: 1.0,
        };
        let (_, brg) = length_and_bearing(&a, &c);
        assert!((brg - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn local_points_keep_distance_and_bearing_from_the_origin() {
        let o = (18.0, 112.0);
        let (lat, lon) = local_to_latlon(o, 30_000.0, 40_000.0);
        let a = Position::LatLon {
            lat_deg: o.0,
            lon_deg: o.1,
        };
        let b = Position::LatLon {
            lat_deg: lat,
            lon_deg: lon,
        };
        let (l, brg) = length_and_bearing(&a, &b);
        assert!((l - 50_000.0).abs() < 1e-6, "{l}");
        assert!((brg - 40_000f64.atan2(30_000.0)).abs() < 1e-12);
        // Due north by one degree of arc; east across the antimeridian wraps.
        let one_deg = EARTH_RADIUS_M * 1f64.to_radians();
        let (lat, lon) = local_to_latlon((0.0, 0.0), one_deg, 0.0);
        assert!((lat - 1.0).abs() < 1e-12 && lon.abs() < 1e-12);
        let (lat, lon) = local_to_latlon((0.0, 179.5), 0.0, one_deg);
        assert!(lat.abs() < 1e-12 && (lon + 179.5).abs() < 1e-9, "{lon}");
    }

    #[test]
    fn midpoint_on_the_equator_and_plane() {
        let a = Position::LatLon {
            lat_deg: 0.0,
            lon_deg: 10.0,
        };
        let b = Position::LatLon {
            lat_deg: 0.0,
            lon_deg: 20.0,
        };
        let (la, lo) = interpolate(&a, &b, 0.5).coords();
        assert!(la.abs() < 1e-12 && (lo - 15.0).abs() < 1e-12);
        let p = Position::Local { x_m: 0.0, y_m: 0.0 };
        let q = Position::Local {
            x_m: 3000.0,
            y_m: 4000.0,
        };
        let (l, brg) = length_and_bearing(&p, &q);
        assert!((l - 5000.0).abs() < 1e-9);
        assert!((brg - (4.0f64).atan2(3.0)).abs() < 1e-12);
        assert_eq!(interpolate(&p, &q, 0.25).coords(), (750.0, 1000.0));
    }
}

//! The route map of `glider-plan route --plot`: land and water too
//! shallow to dive, the depth-averaged current as arrows, the straight legs,
//! the fixed-depth least-time route they are compared with and the route, in kilometres from the start with equal scales on both
//! axes (true aspect).

use super::plot::{Figure, Panel, Series, SeriesStyle};
use crate::current::Current;
use crate::plan::Position;
use crate::plan::route::lattice::metres_per_degree;

/// What a route map shows.
pub struct RouteMap<'a> {
    /// Title.
    pub title: String,
    /// The straight legs' waypoints.
    pub straight: &'a [Position],
    /// The route's waypoints.
    pub route: &'a [Position],
    /// A comparison route's waypoints (the fixed-depth least-time one);
    /// empty for none.
    pub fixed_depth: &'a [Position],
    /// Its legend entry.
    pub fixed_depth_label: String,
    /// Current arrows: where, and the depth-averaged current there.
    pub arrows: &'a [(Position, Current)],
    /// What the arrows are (for the legend), e.g. "DAC to 1000 m".
    pub arrow_label: String,
    /// Where the glider cannot go, drawn under everything else.
    pub walls: Walls<'a>,
}

/// The cells of a route map where the glider cannot go: land, and water
/// too shallow to dive (the route search's walls).
#[derive(Debug, Clone, Copy, Default)]
pub struct Walls<'a> {
    /// Centres of land cells.
    pub land: &'a [Position],
    /// Centres of cells whose water is shallower than the least dive depth
    /// plus the clearance above the floor.
    pub shallow: &'a [Position],
    /// Cell size along the frame's two axes: (latitude, longitude) degrees,
    /// or (x_m, y_m) metres.
    pub cell: (f64, f64),
}

/// The corners of the cell centred on `c`, in km from `origin`, as one
/// polygon run closed by a NaN point.
fn cell_polygon(origin: &Position, c: &Position, cell: (f64, f64), out: &mut Vec<(f64, f64)>) {
    let (a, b) = c.coords();
    let (h0, h1) = (0.5 * cell.0, 0.5 * cell.1);
    for (d0, d1) in [(-h0, -h1), (-h0, h1), (h0, h1), (h0, -h1)] {
        let p = match c {
            Position::LatLon { .. } => Position::LatLon {
                lat_deg: a + d0,
                lon_deg: b + d1,
            },
            Position::Local { .. } => Position::Local {
                x_m: a + d0,
                y_m: b + d1,
            },
        };
        out.push(km(origin, &p));
    }
    out.push((f64::NAN, f64::NAN));
}

/// (km east, km north) of `p` from `origin`: plane metres for local
/// frames, an equirectangular projection at the origin's latitude for
/// lat/lon (true aspect at the centre of a mission's box).
fn km(origin: &Position, p: &Position) -> (f64, f64) {
    match (*origin, *p) {
        (
            Position::LatLon {
                lat_deg: la0,
                lon_deg: lo0,
            },
            Position::LatLon { lat_deg, lon_deg },
        ) => {
            let m = metres_per_degree() / 1e3;
            (
                (lon_deg - lo0) * m * la0.to_radians().cos(),
                (lat_deg - la0) * m,
            )
        }
        (Position::Local { x_m: x0, y_m: y0 }, Position::Local { x_m, y_m }) => {
            ((y_m - y0) / 1e3, (x_m - x0) / 1e3)
        }
        _ => (f64::NAN, f64::NAN),
    }
}

/// The current arrows as strokes (a shaft and two head strokes each,
/// NaN-separated) and their scale, km per m/s; `bbox` (x0, x1, y0, y1, km)
/// grows to hold the arrows' bases. `span` is the box's larger side, km.
fn arrow_strokes(
    m: &RouteMap<'_>,
    origin: &Position,
    span: f64,
    bbox: &mut (f64, f64, f64, f64),
) -> (Vec<(f64, f64)>, f64) {
    // Arrows: the strongest draws 0.9 of the spacing between arrows (the
    // nearest two), so weak depth averages still show their direction.
    let at: Vec<(f64, f64)> = m.arrows.iter().map(|(p, _)| km(origin, p)).collect();
    let mut spacing = span / 20.0;
    for (i, a) in at.iter().enumerate() {
        for b in &at[i + 1..] {
            let d = (a.0 - b.0).hypot(a.1 - b.1);
            if d > 1e-9 * span {
                spacing = spacing.min(d);
            }
        }
    }
    let vmax = m
        .arrows
        .iter()
        .map(|(_, c)| c.east_mps.hypot(c.north_mps))
        .fold(0.0, f64::max);
    let scale = if vmax > 0.0 {
        0.9 * spacing / vmax
    } else {
        0.0
    };
    let mut shafts = Vec::with_capacity(3 * m.arrows.len());
    for (p, c) in m.arrows {
        let (x, y) = km(origin, p);
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let (u, v) = (scale * c.east_mps, scale * c.north_mps);
        let tip = (x + u, y + v);
        shafts.extend([(x, y), tip, (f64::NAN, f64::NAN)]);
        // Head: two strokes back from the tip, +-25 degrees off the shaft
        // (the axes have equal km, so angles are true).
        let (h, ang) = (0.35 * u.hypot(v), v.atan2(u));
        for d in [2.7f64, -2.7] {
            let a = ang + d;
            shafts.extend([
                tip,
                (tip.0 + h * a.cos(), tip.1 + h * a.sin()),
                (f64::NAN, f64::NAN),
            ]);
        }
        let (x0, x1, y0, y1) = *bbox;
        *bbox = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    (shafts, scale)
}

/// The map as a figure ([`super::plot::draw`] writes it to SVG or PNG).
pub fn route_figure(m: &RouteMap<'_>) -> Figure {
    let origin = m
        .straight
        .first()
        .or(m.route.first())
        .copied()
        .unwrap_or(Position::Local { x_m: 0.0, y_m: 0.0 });
    let line =
        |pts: &[Position]| -> Vec<(f64, f64)> { pts.iter().map(|p| km(&origin, p)).collect() };
    let (straight, route, fixed) = (line(m.straight), line(m.route), line(m.fixed_depth));
    let all: Vec<(f64, f64)> = straight
        .iter()
        .chain(&route)
        .chain(&fixed)
        .copied()
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in &all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let span = (x1 - x0).max(y1 - y0).max(1.0);
    let mut bbox = (x0, x1, y0, y1);
    let (shafts, scale) = arrow_strokes(m, &origin, span, &mut bbox);
    (x0, x1, y0, y1) = bbox;
    let waypoints: Vec<(f64, f64)> = route.clone();
    let mut series = Vec::new();
    for (cells, label, color) in [
        (m.walls.land, "land", 6),
        (m.walls.shallow, "too shallow to dive", 7),
    ] {
        let mut polys = Vec::with_capacity(5 * cells.len());
        for c in cells {
            cell_polygon(&origin, c, m.walls.cell, &mut polys);
        }
        for &(x, y) in polys.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if !polys.is_empty() {
            series.push(Series {
                label: label.into(),
                points: polys,
                style: SeriesStyle::Filled,
                color,
            });
        }
    }
    series.extend([
        Series {
            label: format!("{} (0.1 m/s = {:.2} km)", m.arrow_label, 0.1 * scale),
            points: shafts,
            style: SeriesStyle::Line,
            color: 5,
        },
        Series {
            label: "straight legs".into(),
            points: straight,
            style: SeriesStyle::Line,
            color: 6,
        },
    ]);
    if !fixed.is_empty() {
        series.push(Series {
            label: m.fixed_depth_label.clone(),
            points: fixed,
            style: SeriesStyle::Line,
            color: 2,
        });
    }
    series.extend([
        Series {
            label: "route".into(),
            points: route,
            style: SeriesStyle::Line,
            color: 1,
        },
        Series {
            label: "route waypoints".into(),
            points: waypoints,
            style: SeriesStyle::Points,
            color: 1,
        },
    ]);
    // Room above the map for the legend (about 20 px an entry on an
    // 800 px wide plot, in km at true aspect), so it hides nothing.
    let entries = series.iter().filter(|s| !s.label.is_empty()).count();
    y1 += (20.0 * entries as f64 + 20.0) * (x1 - x0).max(1e-3) / 800.0;
    series.push(Series {
        label: String::new(),
        points: vec![(x0, y1)],
        style: SeriesStyle::Room,
        color: 0,
    });
    let panel = Panel {
        title: String::new(),
        x_label: "east of the start, km".into(),
        y_label: "north of the start, km".into(),
        series,
    };
    // True aspect: the plot area's width over height follows the box's.
    let (w, h) = ((x1 - x0).max(1e-3), (y1 - y0).max(1e-3));
    let ratio = (w / h).clamp(0.4, 3.0);
    let width = 900u32;
    let height = ((width as f64 - 90.0) / ratio + 90.0).clamp(300.0, 1400.0) as u32;
    Figure {
        title: m.title.clone(),
        panels: vec![panel],
        columns: 1,
        panel_px: (width, height),
    }
}

//! What a map draws beside the plan's own legs: the tracks it is compared
//! with (`route`'s straight legs and fixed-depth least-time route), land
//! and water too shallow to dive sampled from the ocean, the waypoints'
//! arrival circles and the legs' numbers.

use plotters::element::{DashedPathElement, Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw::{Chart2d, DrawResult, LAND};
use super::{PlanMap, Projection};
use crate::plan::Position;

/// Water too shallow to dive: a pale sand.
pub(super) const SHOAL: RGBColor = RGBColor(238, 222, 160);
/// Water whose floor limits the dive: a pale blue.
pub(super) const FLOOR: RGBColor = RGBColor(204, 226, 242);
/// The straight legs: dark grey dashes, drawn over the route so they show
/// where the two coincide.
pub(super) const STRAIGHT: RGBColor = RGBColor(60, 60, 60);
/// The fixed-depth least-time comparison route.
pub(super) const COMPARED: RGBColor = RGBColor(0, 150, 110);
/// No-go zones: red outlines over a pale red fill.
pub(super) const ZONE: RGBColor = RGBColor(200, 30, 30);

/// The colour of isochrone `k` of `n` (earliest dark blue, latest orange),
/// apart from the energy colours, land and zones.
pub fn isochrone_colour(k: usize, n: usize) -> RGBColor {
    const STOPS: [RGBColor; 4] = [
        RGBColor(33, 64, 154),
        RGBColor(0, 140, 160),
        RGBColor(110, 160, 40),
        RGBColor(230, 120, 20),
    ];
    if n <= 1 {
        return STOPS[0];
    }
    let t = k as f64 / (n - 1) as f64 * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// How opaque the agreement shading is (the legs' colours stay readable).
pub(super) const AGREEMENT_ALPHA: f64 = 0.45;

/// Where an ensemble's members agree, to shade under a route map: cells
/// centred on points of the plan's frame with the weight of the members
/// that agree with their mean there (0 to 1).
#[derive(Debug, Clone, Default)]
pub struct AgreementShade {
    /// Cell centres and agreement fractions.
    pub cells: Vec<(Position, f64)>,
    /// Cell size along the frame's axes ((lat, lon) degrees, or (x_m, y_m) m).
    pub cell: (f64, f64),
    /// How many members the ensemble has (for the key).
    pub members: usize,
    /// The tolerance, as the key says it ("max(0.05 m/s, 0.25 |mean|)").
    pub tolerance: String,
}

/// A no-go zone as a map draws it (the plan's outline of it).
pub type MapZone = crate::plan::zones::ZoneOutline;

/// A track drawn for comparison over the plan.
#[derive(Debug, Clone)]
pub struct Track {
    /// Legend entry.
    pub label: String,
    /// Its waypoints, in the plan's frame.
    pub points: Vec<Position>,
    /// Dashed (the straight legs) or solid.
    pub dashed: bool,
}

/// The cells where the glider cannot go, sampled from the ocean: their
/// centres in the plan's frame and their size along the frame's two axes
/// ((latitude, longitude) degrees, or (x_m, y_m) metres).
#[derive(Debug, Clone, Default)]
pub struct Walls {
    /// Centres of land cells.
    pub land: Vec<Position>,
    /// Centres of cells shallower than the least dive plus the clearance.
    pub shallow: Vec<Position>,
    /// Centres of cells where the floor is above the deepest dive plus the
    /// clearance (the glider dives there, less deep).
    pub floor: Vec<Position>,
    /// The deepest dive plus the clearance, m (the floor cells' bound).
    pub deepest_m: f64,
    /// Cell size along the frame's axes.
    pub cell: (f64, f64),
}

/// What a map draws beside the plan; empty for `optimize`'s map.
#[derive(Debug, Clone, Default)]
pub struct Overlays {
    /// Tracks compared with the plan: the first dashed grey, the others
    /// solid green.
    pub tracks: Vec<Track>,
    /// Land and shoals.
    pub walls: Walls,
    /// No-go zones (not counted in the map's box: a zone may be a
    /// nation's waters; what falls outside the box is clipped).
    pub zones: Vec<MapZone>,
}

impl Overlays {
    /// Every position the map's box must hold: the tracks' waypoints and
    /// the walls' cell corners.
    pub(super) fn positions(&self) -> Vec<Position> {
        let mut v: Vec<Position> = self
            .tracks
            .iter()
            .flat_map(|t| t.points.iter().copied())
            .collect();
        v.extend(
            self.walls
                .land
                .iter()
                .chain(&self.walls.shallow)
                .chain(&self.walls.floor)
                .flat_map(|c| corners(c, self.walls.cell)),
        );
        v
    }
}

/// The four corners of the cell centred on `c`.
fn corners(c: &Position, cell: (f64, f64)) -> [Position; 4] {
    let (a, b) = c.coords();
    let (h0, h1) = (0.5 * cell.0, 0.5 * cell.1);
    [(-h0, -h1), (-h0, h1), (h0, h1), (h0, -h1)].map(|(d0, d1)| match c {
        Position::LatLon { .. } => Position::LatLon {
            lat_deg: a + d0,
            lon_deg: b + d1,
        },
        Position::Local { .. } => Position::Local {
            x_m: a + d0,
            y_m: b + d1,
        },
    })
}

/// A wall cell as a map rectangle, km.
fn cell_rect(proj: Projection, c: &Position, cell: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let k = corners(c, cell).map(|p| proj.km(&p));
    let (x0, x1) = (k[0].0.min(k[2].0), k[0].0.max(k[2].0));
    let (y0, y1) = (k[0].1.min(k[2].1), k[0].1.max(k[2].1));
    ((x0, y0), (x1, y1))
}

impl PlanMap<'_> {
    /// Land and shoal cells of the overlays, under everything else.
    pub(super) fn draw_walls<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        let w = &self.overlays.walls;
        for (cells, colour) in [(&w.floor, FLOOR), (&w.land, LAND), (&w.shallow, SHOAL)] {
            chart.draw_series(cells.iter().map(|c| {
                let (a, b) = cell_rect(proj, c, w.cell);
                Rectangle::new([proj.chart(a), proj.chart(b)], colour.filled())
            }))?;
        }
        Ok(())
    }

    /// The agreement shading, under everything else.
    pub(super) fn draw_agreement<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
    ) -> DrawResult<DB> {
        let Some(a) = &self.agreement else {
            return Ok(());
        };
        let proj = self.layout.proj;
        chart.draw_series(a.cells.iter().map(|(c, f)| {
            let (lo, hi) = cell_rect(proj, c, a.cell);
            let colour = crate::render::agreement_map::agreement_colour(*f);
            Rectangle::new(
                [proj.chart(lo), proj.chart(hi)],
                colour.mix(AGREEMENT_ALPHA).filled(),
            )
        }))?;
        Ok(())
    }

    /// The no-go zones: each outside ring filled pale red (holes
    /// outlined, not cut out), every ring outlined in red.
    pub(super) fn draw_zones<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        for z in &self.overlays.zones {
            for poly in &z.polygons {
                if let Some(outer) = poly.first() {
                    one(
                        chart,
                        Polygon::new(proj.path(outer), ZONE.mix(0.18).filled()),
                    )?;
                }
                for ring in poly {
                    one(
                        chart,
                        PathElement::new(proj.path(ring), ZONE.stroke_width(2)),
                    )?;
                }
            }
        }
        Ok(())
    }

    /// The isochrones (`reach`): each polygon's outside ring filled faintly
    /// and every ring outlined in the isochrone's colour.
    pub(super) fn draw_isochrones<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        let n = self.isochrones.len();
        // Outermost first, so the inner fills show over the outer ones.
        for (k, iso) in self.isochrones.iter().enumerate().rev() {
            let colour = isochrone_colour(k, n);
            for outer in iso.polygons.iter().filter_map(|poly| poly.first()) {
                one(
                    chart,
                    Polygon::new(proj.path(outer), colour.mix(0.10).filled()),
                )?;
            }
        }
        for (k, iso) in self.isochrones.iter().enumerate() {
            let colour = isochrone_colour(k, n);
            for ring in iso.polygons.iter().flatten() {
                one(
                    chart,
                    PathElement::new(proj.path(ring), colour.stroke_width(3)),
                )?;
            }
        }
        for (p, label) in &self.marks {
            let c = proj.at(p);
            disc(chart, c, 7, WHITE.filled(), BLACK.stroke_width(2))?;
            one(chart, Circle::new(c, 3, BLACK.filled()))?;
            one(
                chart,
                Text::new(
                    label.clone(),
                    c,
                    ("sans-serif", 15)
                        .into_font()
                        .color(&BLACK)
                        .pos(Pos::new(HPos::Left, VPos::Bottom)),
                ),
            )?;
        }
        Ok(())
    }

    /// The comparison tracks, over the plan's legs: the straight legs as
    /// dashes, so they show where the route follows them.
    pub(super) fn draw_tracks<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        // Solid ones first: the dashes stay on top.
        for t in self.overlays.tracks.iter().filter(|t| !t.dashed) {
            one(
                chart,
                PathElement::new(proj.path(&t.points), COMPARED.stroke_width(2)),
            )?;
        }
        for t in self.overlays.tracks.iter().filter(|t| t.dashed) {
            let pts = proj.path(&t.points);
            one(
                chart,
                DashedPathElement::new(pts, 7, 5, STRAIGHT.stroke_width(2)),
            )?;
        }
        Ok(())
    }

    /// Each waypoint's arrival circle (where the mission gives a radius),
    /// drawn to scale, at least 4 px.
    pub(super) fn draw_arrival_circles<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
        points: &[Position],
        km_per_px: f64,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        for (p, r) in points.iter().zip(&self.radii_m) {
            let Some(r) = r.filter(|r| *r > 0.0 && r.is_finite()) else {
                continue;
            };
            let px = (r / 1e3 / km_per_px).clamp(4.0, 4000.0).round() as u32;
            let edge = RGBColor(30, 30, 30);
            disc(
                chart,
                proj.at(p),
                px,
                edge.mix(0.08).filled(),
                edge.stroke_width(1),
            )?;
        }
        Ok(())
    }

    /// Each leg's number (as the table counts them, from 1) in a white
    /// disc at the middle of its longest piece (legs under 48 px skipped).
    pub(super) fn draw_leg_numbers<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
        legs: &[super::DrawnLeg],
        km_per_px: f64,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        let font = ("sans-serif", 11).into_font().color(&BLACK);
        for (k, leg) in legs.iter().enumerate() {
            let Some(pts) = leg.pieces.iter().map(|p| &p.0).max_by_key(|p| p.len()) else {
                continue;
            };
            let (Some(a), Some(b)) = (pts.first(), pts.last()) else {
                continue;
            };
            // A leg shorter than three discs on the map is left unnumbered
            // (its neighbours' numbers tell it).
            if (b.0 - a.0).hypot(b.1 - a.1) < 48.0 * km_per_px {
                continue;
            }
            let mid = pts.get(pts.len() / 2).copied().unwrap_or(*a);
            // Two-point pieces: halfway along.
            let m = if pts.len() == 2 {
                (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1))
            } else {
                mid
            };
            let c = proj.chart(m);
            let label = format!("{}", k + 1);
            let r = if label.len() > 1 { 9 } else { 7 };
            disc(chart, c, r, WHITE.filled(), BLACK.stroke_width(1))?;
            let style = font.clone().pos(Pos::new(HPos::Center, VPos::Center));
            one(chart, Text::new(label, c, style))?;
        }
        Ok(())
    }
}

/// Draws the one element `e` on `chart`.
pub(super) fn one<DB, E>(chart: &mut Chart2d<'_, DB>, e: E) -> DrawResult<DB>
where
    DB: DrawingBackend,
    for<'b> &'b E: PointCollection<'b, (f64, f64)>,
    E: Drawable<DB>,
{
    chart.draw_series(std::iter::once(e))?;
    Ok(())
}

/// A disc of `r` px at `c` (chart units): filled with `fill`, then
/// outlined with `ring` on top.
pub(super) fn disc<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    c: (f64, f64),
    r: u32,
    fill: ShapeStyle,
    ring: ShapeStyle,
) -> DrawResult<DB> {
    one(chart, Circle::new(c, r, fill))?;
    one(chart, Circle::new(c, r, ring))
}

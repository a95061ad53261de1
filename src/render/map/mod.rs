//! The plan's map (`optimize --plot map.svg|png`): the route in true
//! aspect, legs coloured by energy per km with a colour bar, named
//! waypoints, current arrows at the planned depth, land grey where the
//! current source knows it, a scale bar.
//!
//! Lat/lon plans are drawn in an equirectangular projection about the
//! route box's centre (x = R cos(lat_c) (lon - lon_c), y = R (lat - lat_c)),
//! so one km is as long on both axes at the centre; the axes are labelled
//! in degrees. Longitudes are unwrapped about the centre, so a route across
//! the antimeridian is drawn in one piece. x/y plans are drawn in km east
//! and north.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::RenderError;
use super::plot::Drawing;
use crate::current::{CurrentField, CurrentGrid};
use crate::plan::geometry::{EARTH_RADIUS_M, interpolate};
use crate::plan::waypoints::waypoints;
use crate::plan::{Plan, Position};

mod draw;
mod overlay;

pub use overlay::{AgreementShade, MapZone, Overlays, Track, Walls, isochrone_colour};

/// Canvas width, pixels.
const WIDTH_PX: u32 = 1100;
/// Width of the colour bar and legend column, pixels.
const SIDE_PX: u32 = 230;
/// Title strip, pixels.
const TITLE_PX: u32 = 44;
/// Margin, y-label and x-label areas of the map chart, pixels.
const MARGIN_PX: u32 = 14;
const Y_LABELS_PX: u32 = 84;
const X_LABELS_PX: u32 = 46;
/// Range of the map's plot-area height, pixels.
const MIN_PLOT_H_PX: u32 = 360;
const MAX_PLOT_H_PX: u32 = 820;
/// Most points per leg along its great circle (one per 20 km).
const LEG_SAMPLES: usize = 48;
/// Arrows across the map's width (uniform or profile currents).
const ARROW_COLUMNS: usize = 14;
/// Most grid nodes drawn per axis (denser grids are strided).
const MAX_NODES_PER_AXIS: usize = 40;

/// The map of a plan.
pub struct PlanMap<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// One name per waypoint ("" where none: the waypoint's number, from 1, is shown).
    pub names: &'a [String],
    /// The mission's current field (arrows, land).
    pub field: &'a CurrentField,
    /// Title over the map.
    pub title: String,
    /// Arrival radius per waypoint, m (`None`: none given); drawn to scale.
    pub radii_m: Vec<Option<f64>>,
    /// Whether waypoints without a name are labelled with their number
    /// (`route` adds turning points that are better left unlabelled).
    pub label_unnamed: bool,
    /// Per waypoint: drawn as a small dot without its label (the turning
    /// points a route added, named in the files but crowding the map);
    /// empty: none.
    pub unlabelled: Vec<bool>,
    /// Tracks and walls drawn beside the plan (none for `optimize`).
    pub overlays: Overlays,
    /// Isochrones drawn over the map (`reach`), innermost first; empty:
    /// none.
    pub isochrones: Vec<MapIsochrone>,
    /// Points marked and labelled (`reach`'s start or target).
    pub marks: Vec<(Position, String)>,
    /// The dive depth the current arrows show where the plan has no legs
    /// (`reach`'s map), m.
    pub arrow_depth_m: f64,
    /// Where an ensemble's members agree, shaded under everything else
    /// (`None`: not shaded).
    pub agreement: Option<AgreementShade>,
    layout: Layout,
}

/// One isochrone on the map: its legend label and its polygons (each the
/// outside ring, then the holes) in the plan's frame.
#[derive(Debug, Clone)]
pub struct MapIsochrone {
    /// Legend entry ("24 h").
    pub label: String,
    /// Polygons, each a list of rings.
    pub polygons: Vec<Vec<Vec<Position>>>,
}

/// How map coordinates (km east, km north of the centre) relate to the
/// mission's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Projection {
    /// Equirectangular about (lat_c, lon_c); km per degree of lon and lat.
    LatLon {
        lat_c: f64,
        lon_c: f64,
        km_per_deg_lon: f64,
        km_per_deg_lat: f64,
    },
    /// Local x_m (north) / y_m (east): km east, km north.
    Local,
}

impl Projection {
    fn new(points: &[Position]) -> Self {
        let Some(Position::LatLon { .. }) = points.first() else {
            return Projection::Local;
        };
        // Unwrap longitudes along the route so the box spans the short way.
        let mut lons: Vec<f64> = Vec::with_capacity(points.len());
        let mut lats = Vec::with_capacity(points.len());
        for p in points {
            let (la, lo) = p.coords();
            let lo = match lons.last() {
                Some(&prev) => prev + (lo - prev + 180.0).rem_euclid(360.0) - 180.0,
                None => lo,
            };
            lons.push(lo);
            lats.push(la);
        }
        let mid = |v: &[f64]| {
            let (lo, hi) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            0.5 * (lo + hi)
        };
        let (lat_c, lon_c) = (mid(&lats), mid(&lons));
        let km_per_deg_lat = EARTH_RADIUS_M * std::f64::consts::PI / 180.0 / 1e3;
        Projection::LatLon {
            lat_c,
            lon_c,
            km_per_deg_lon: km_per_deg_lat * lat_c.to_radians().cos().max(1e-3),
            km_per_deg_lat,
        }
    }

    /// (km east, km north) of a position.
    fn km(&self, p: &Position) -> (f64, f64) {
        match (*self, *p) {
            (
                Projection::LatLon {
                    lat_c,
                    lon_c,
                    km_per_deg_lon,
                    km_per_deg_lat,
                },
                Position::LatLon { lat_deg, lon_deg },
            ) => {
                let dlon = (lon_deg - lon_c + 180.0).rem_euclid(360.0) - 180.0;
                (dlon * km_per_deg_lon, (lat_deg - lat_c) * km_per_deg_lat)
            }
            (_, Position::Local { x_m, y_m }) => (y_m / 1e3, x_m / 1e3),
            // A lat/lon position cannot meet a local projection: plans share one frame.
            (Projection::Local, Position::LatLon { lat_deg, lon_deg }) => (lon_deg, lat_deg),
        }
    }

    /// Chart units ([`Projection::chart`]) of a position.
    fn at(&self, p: &Position) -> (f64, f64) {
        self.chart(self.km(p))
    }

    /// Chart units of each position of a ring or track, in order.
    fn path(&self, ps: &[Position]) -> Vec<(f64, f64)> {
        ps.iter().map(|p| self.at(p)).collect()
    }

    /// The frame coordinates (lat, lon) or (x_m, y_m) of a map point; the
    /// longitude unwrapped about the centre (may leave [-180, 360]).
    fn frame(&self, x_km: f64, y_km: f64) -> (f64, f64) {
        match *self {
            Projection::LatLon {
                lat_c,
                lon_c,
                km_per_deg_lon,
                km_per_deg_lat,
            } => (lat_c + y_km / km_per_deg_lat, lon_c + x_km / km_per_deg_lon),
            Projection::Local => (y_km * 1e3, x_km * 1e3),
        }
    }

    /// Chart units of a map point: degrees (unwrapped lon, lat) for lat/lon
    /// maps, so the axes tick at round degrees; km for x/y maps. The
    /// projection is linear, so equal km per pixel stays true.
    ///
    /// The units are 1e-5 degree or 1 m ([`Projection::unit`]): plotters
    /// steps its ticks by repeated addition, and a step of 0.1 added to 18.0
    /// overshoots 18.5 by an ulp and drops that last tick; whole-number
    /// steps add exactly.
    fn chart(&self, p: (f64, f64)) -> (f64, f64) {
        let k = self.unit();
        match *self {
            Projection::LatLon {
                lat_c,
                lon_c,
                km_per_deg_lon,
                km_per_deg_lat,
            } => (
                (lon_c + p.0 / km_per_deg_lon) * k,
                (lat_c + p.1 / km_per_deg_lat) * k,
            ),
            Projection::Local => (p.0 * k, p.1 * k),
        }
    }

    /// Chart units per label unit (degree or km).
    fn unit(&self) -> f64 {
        match self {
            Projection::LatLon { .. } => 1e5,
            Projection::Local => 1e3,
        }
    }

    /// The map point of frame coordinates (lat, lon) or (x_m, y_m).
    fn km_of_frame(&self, a0: f64, a1: f64) -> (f64, f64) {
        match self {
            Projection::LatLon { .. } => self.km(&Position::LatLon {
                lat_deg: a0,
                lon_deg: a1,
            }),
            Projection::Local => self.km(&Position::Local { x_m: a0, y_m: a1 }),
        }
    }
}

/// The map's data box and sizes, fixed before drawing so the canvas size
/// is known.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Layout {
    proj: Projection,
    x_km: (f64, f64),
    y_km: (f64, f64),
    height_px: u32,
}

/// One part of a leg on the map: its points (km) and energy per km, kJ/km
/// (`None`: infeasible).
type Piece = (Vec<(f64, f64)>, Option<f64>);

/// A tick label formatter.
type TickFormat = Box<dyn Fn(&f64) -> String>;

/// A leg drawn on the map: its pieces (one per part) with energy per km.
struct DrawnLeg {
    /// Per part.
    pieces: Vec<Piece>,
    /// The dive depth the arrows near this leg use, m.
    depth_m: f64,
}

impl<'a> PlanMap<'a> {
    /// The map of `plan`, with `names` per waypoint and the current field.
    pub fn new(plan: &'a Plan, names: &'a [String], field: &'a CurrentField) -> Self {
        let layout = Layout::of(&waypoints(plan));
        let radii_m = plan
            .legs
            .first()
            .map(|l| l.leg.from.radius_m)
            .into_iter()
            .chain(plan.legs.iter().map(|l| l.leg.to.radius_m))
            .collect();
        Self {
            plan,
            names,
            field,
            title: format!("{}: planned route", plan.name),
            radii_m,
            label_unnamed: true,
            unlabelled: Vec::new(),
            overlays: Overlays::default(),
            isochrones: Vec::new(),
            marks: Vec::new(),
            arrow_depth_m: 0.0,
            agreement: None,
            layout,
        }
    }

    /// The map with isochrones and marked points drawn over it; its box
    /// grows to hold them.
    pub fn with_isochrones(
        mut self,
        isochrones: Vec<MapIsochrone>,
        marks: Vec<(Position, String)>,
    ) -> Self {
        let mut pts = waypoints(self.plan);
        pts.extend(self.overlays.positions());
        pts.extend(
            isochrones
                .iter()
                .flat_map(|i| i.polygons.iter().flatten().flatten().copied()),
        );
        pts.extend(marks.iter().map(|m| m.0));
        self.layout = Layout::of(&pts);
        self.isochrones = isochrones;
        self.marks = marks;
        self
    }

    /// The map with `overlays` drawn beside the plan; its box grows to
    /// hold them.
    pub fn with_overlays(mut self, overlays: Overlays) -> Self {
        let mut pts = waypoints(self.plan);
        pts.extend(overlays.positions());
        self.layout = Layout::of(&pts);
        self.overlays = overlays;
        self
    }

    /// The map shaded by where an ensemble's members agree (under the
    /// land, the legs and the arrows), with its key in the legend.
    pub fn with_agreement(mut self, shade: AgreementShade) -> Self {
        self.agreement = Some(shade);
        self
    }

    fn legs(&self) -> Vec<DrawnLeg> {
        let proj = self.layout.proj;
        self.plan
            .legs
            .iter()
            .map(|lp| {
                let leg = &lp.leg;
                let km = leg.length_m / 1e3;
                let along = |f: f64| proj.km(&interpolate(&leg.start, &leg.end, f));
                // Short legs are straight on the map; long great circles bend.
                let n = ((km / 20.0).ceil() as usize).clamp(1, LEG_SAMPLES);
                let samples = |f0: f64, f1: f64| -> Vec<(f64, f64)> {
                    (0..=n)
                        .map(|k| along(f0 + (f1 - f0) * k as f64 / n as f64))
                        .collect()
                };
                match &lp.parts {
                    Ok(parts) => {
                        let mut f0 = 0.0;
                        let mut pieces = Vec::with_capacity(parts.len());
                        for p in parts {
                            let f1 = (f0 + p.fraction).min(1.0);
                            let e = p.flight.energy_j.total / 1e3 / km;
                            pieces.push((samples(f0, f1), Some(e)));
                            f0 = f1;
                        }
                        let depth_m = crate::plan::doc::main_part(parts).flight.setting.depth_m;
                        DrawnLeg { pieces, depth_m }
                    }
                    Err(_) => DrawnLeg {
                        pieces: vec![(samples(0.0, 1.0), None)],
                        depth_m: leg.depth_cap_m,
                    },
                }
            })
            .collect()
    }
}

impl Layout {
    fn of(points: &[Position]) -> Self {
        let proj = Projection::new(points);
        let pts: Vec<(f64, f64)> = points.iter().map(|p| proj.km(p)).collect();
        let range = |f: fn(&(f64, f64)) -> f64| {
            pts.iter()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |r, v| {
                    (r.0.min(v), r.1.max(v))
                })
        };
        let (mut x, mut y) = (range(|p| p.0), range(|p| p.1));
        if !(x.0.is_finite() && y.0.is_finite()) {
            (x, y) = ((-1.0, 1.0), (-1.0, 1.0));
        }
        // Room around the route (a tenth of the larger side, at least 1 km)
        // for labels and arrows beside it.
        let pad = (0.1 * (x.1 - x.0).max(y.1 - y.0)).max(1.0);
        let (x, y) = ((x.0 - pad, x.1 + pad), (y.0 - pad, y.1 + pad));
        let plot_w = f64::from(WIDTH_PX - SIDE_PX - 2 * MARGIN_PX - Y_LABELS_PX);
        let want_h = plot_w * (y.1 - y.0) / (x.1 - x.0);
        let plot_h = want_h.clamp(f64::from(MIN_PLOT_H_PX), f64::from(MAX_PLOT_H_PX));
        let height_px = plot_h.round() as u32 + TITLE_PX + 2 * MARGIN_PX + X_LABELS_PX;
        Self {
            proj,
            x_km: x,
            y_km: y,
            height_px,
        }
    }

    /// The data ranges that fill a plot area of `w` x `h` pixels with the
    /// same km per pixel on both axes, around the route box's centre.
    fn ranges_for(&self, w: u32, h: u32) -> ((f64, f64), (f64, f64), f64) {
        let (dx, dy) = (self.x_km.1 - self.x_km.0, self.y_km.1 - self.y_km.0);
        let km_per_px = (dx / f64::from(w.max(1))).max(dy / f64::from(h.max(1)));
        let (cx, cy) = (
            0.5 * (self.x_km.0 + self.x_km.1),
            0.5 * (self.y_km.0 + self.y_km.1),
        );
        let (hw, hh) = (
            0.5 * km_per_px * f64::from(w),
            0.5 * km_per_px * f64::from(h),
        );
        ((cx - hw, cx + hw), (cy - hh, cy + hh), km_per_px)
    }
}

/// Viridis, sampled at nine stops (perceptually uniform, colour-blind safe).
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let w = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + w * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Each leg's colour on the map, (red, green, blue): its energy per km on
/// the map's viridis scale (over the legs' range); `None` for an
/// infeasible leg. The KML writer colours its legs with these.
pub fn leg_colours(plan: &Plan) -> Vec<Option<(u8, u8, u8)>> {
    let per_km: Vec<Option<f64>> = plan
        .legs
        .iter()
        .map(|l| {
            l.parts
                .is_ok()
                .then(|| l.energy_j().total / 1e3 / (l.leg.length_m / 1e3).max(1e-9))
        })
        .collect();
    let legs: Vec<DrawnLeg> = per_km
        .iter()
        .map(|e| DrawnLeg {
            pieces: vec![(Vec::new(), *e)],
            depth_m: 0.0,
        })
        .collect();
    let Some((lo, hi)) = energy_range(&legs) else {
        return vec![None; plan.legs.len()];
    };
    per_km
        .iter()
        .map(|e| {
            e.map(|e| {
                let c = viridis((e - lo) / (hi - lo));
                (c.0, c.1, c.2)
            })
        })
        .collect()
}

/// A round number (1, 2 or 5 times a power of ten) at most `x`.
pub fn nice_below(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return 0.0;
    }
    let p = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&v| v <= x)
        .unwrap_or(p)
}

/// The colour scale's range, kJ/km, over the feasible pieces (widened when
/// all legs cost the same).
fn energy_range(legs: &[DrawnLeg]) -> Option<(f64, f64)> {
    let (lo, hi) = legs
        .iter()
        .flat_map(|l| l.pieces.iter().filter_map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
            (a.min(e), b.max(e))
        });
    if !lo.is_finite() {
        return None;
    }
    let w = hi - lo;
    Some(if w > 1e-9 * hi.abs().max(1e-9) {
        (lo, hi)
    } else {
        let d = 0.05 * hi.abs().max(1e-3);
        (lo - d, hi + d)
    })
}

/// One current arrow: tail (km), current (east, north), m/s.
type Arrow = ((f64, f64), (f64, f64));

impl PlanMap<'_> {
    /// The points where arrows go: the grid's nodes (strided when dense),
    /// else a regular lattice; with the arrow spacing, km.
    fn arrow_sites(&self, x: (f64, f64), y: (f64, f64)) -> (Vec<(f64, f64)>, f64) {
        let proj = self.layout.proj;
        let inside = |p: &(f64, f64)| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1;
        if let CurrentField::Grid(g) = self.field {
            let stride = |n: usize| n.div_ceil(MAX_NODES_PER_AXIS).max(1);
            let (s0, s1) = (stride(g.axis0.len()), stride(g.axis1.len()));
            let mut sites = Vec::new();
            for (i, &a0) in g.axis0.iter().enumerate().step_by(s0) {
                for (j, &a1) in g.axis1.iter().enumerate().step_by(s1) {
                    let p = proj.km_of_frame(a0, a1);
                    if inside(&p) && !g.is_land(i * g.axis1.len() + j) {
                        sites.push(p);
                    }
                }
            }
            let spacing = grid_spacing_km(g, proj, s0, s1);
            if !sites.is_empty() {
                return (sites, spacing);
            }
        }
        let s = (x.1 - x.0) / ARROW_COLUMNS as f64;
        let (nx, ny) = (ARROW_COLUMNS, ((y.1 - y.0) / s).floor().max(1.0) as usize);
        let sites = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| {
                (
                    x.0 + (i as f64 + 0.5) * s,
                    y.0 + (j as f64 + 0.5) * (y.1 - y.0) / ny as f64,
                )
            })
            .collect();
        (sites, s)
    }

    /// The current at each site, depth-averaged over the planned dive of
    /// the nearest leg (what the glider feels there).
    fn arrows(&self, legs: &[DrawnLeg], sites: &[(f64, f64)]) -> Vec<Arrow> {
        let proj = self.layout.proj;
        let route: Vec<((f64, f64), f64)> = legs
            .iter()
            .flat_map(|l| {
                l.pieces
                    .iter()
                    .flat_map(move |p| p.0.iter().map(move |&q| (q, l.depth_m)))
            })
            .collect();
        sites
            .iter()
            .filter_map(|&s| {
                let depth = route
                    .iter()
                    .min_by(|a, b| dist2(a.0, s).total_cmp(&dist2(b.0, s)))
                    .map_or(self.arrow_depth_m, |r| r.1);
                let (a0, a1) = proj.frame(s.0, s.1);
                let c = lookup(self.field, proj, a0, a1)?.dac(depth);
                Some((s, (c.east_mps, c.north_mps)))
            })
            .collect()
    }
}

fn dist2(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)
}

/// The field at frame coordinates, trying the longitude one turn either
/// way (a grid may use 0..360 or -180..180).
fn lookup(
    field: &CurrentField,
    proj: Projection,
    a0: f64,
    a1: f64,
) -> Option<crate::current::LocalCurrent> {
    match proj {
        Projection::LatLon { .. } => [a1, a1 - 360.0, a1 + 360.0]
            .into_iter()
            .find_map(|lon| field.local(a0, lon)),
        Projection::Local => field.local(a0, a1),
    }
}

/// The smallest node spacing of a (strided) grid on the map, km.
fn grid_spacing_km(g: &CurrentGrid, proj: Projection, s0: usize, s1: usize) -> f64 {
    let step = |ax: &[f64], s: usize| {
        ax.windows(s + 1)
            .map(|w| w[s] - w[0])
            .fold(f64::INFINITY, f64::min)
    };
    let (d0, d1) = (step(&g.axis0, s0), step(&g.axis1, s1));
    let (a0, a1) = (g.axis0[0], g.axis1[0]);
    let o = proj.km_of_frame(a0, a1);
    let p0 = proj.km_of_frame(a0 + d0, a1);
    let p1 = proj.km_of_frame(a0, a1 + d1);
    dist2(o, p0)
        .sqrt()
        .min(dist2(o, p1).sqrt())
        .max(f64::MIN_POSITIVE)
}

/// Land cells of the grid (a node's cell runs halfway to its neighbours),
/// as map rectangles, km.
fn land_cells(field: &CurrentField, proj: Projection) -> Vec<((f64, f64), (f64, f64))> {
    let CurrentField::Grid(g) = field else {
        return Vec::new();
    };
    if g.land.is_empty() {
        return Vec::new();
    }
    let edges = |ax: &[f64], i: usize| {
        let lo = if i == 0 {
            ax[0]
        } else {
            0.5 * (ax[i - 1] + ax[i])
        };
        let hi = if i + 1 == ax.len() {
            ax[i]
        } else {
            0.5 * (ax[i] + ax[i + 1])
        };
        (lo, hi)
    };
    let mut cells = Vec::new();
    for i in 0..g.axis0.len() {
        for j in 0..g.axis1.len() {
            if !g.is_land(i * g.axis1.len() + j) {
                continue;
            }
            let (l0, h0) = edges(&g.axis0, i);
            let (l1, h1) = edges(&g.axis1, j);
            let a = proj.km_of_frame(l0, l1);
            let b = proj.km_of_frame(h0, h1);
            cells.push(((a.0.min(b.0), a.1.min(b.1)), (a.0.max(b.0), a.1.max(b.1))));
        }
    }
    cells
}

impl Drawing for PlanMap<'_> {
    fn size_px(&self) -> (u32, u32) {
        (WIDTH_PX, self.layout.height_px)
    }

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        self.draw_all(root).map_err(RenderError::draw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_round_numbers() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 144, 141));
        assert_eq!(nice_below(0.37), 0.2);
        assert_eq!(nice_below(7.0), 5.0);
        assert_eq!(nice_below(100.0), 100.0);
        assert_eq!(nice_below(0.0), 0.0);
    }

    #[test]
    fn projection_is_true_aspect_and_unwraps_the_antimeridian() {
        let p = |lat, lon| Position::LatLon {
            lat_deg: lat,
            lon_deg: lon,
        };
        let proj = Projection::new(&[p(60.0, 179.5), p(60.0, -179.5)]);
        let Projection::LatLon {
            lat_c,
            lon_c,
            km_per_deg_lon,
            km_per_deg_lat,
        } = proj
        else {
            panic!("lat/lon")
        };
        assert_eq!(lat_c, 60.0);
        assert!((lon_c - 180.0).abs() < 1e-9, "{lon_c}");
        // One degree of longitude at 60 N is half a degree of latitude.
        assert!((km_per_deg_lon / km_per_deg_lat - 0.5).abs() < 1e-12);
        let (a, b) = (proj.km(&p(60.0, 179.5)), proj.km(&p(60.0, -179.5)));
        assert!((a.0 + 0.5 * km_per_deg_lon).abs() < 1e-9);
        assert!((b.0 - 0.5 * km_per_deg_lon).abs() < 1e-9);
        let (la, lo) = proj.frame(b.0, b.1);
        assert!((la - 60.0).abs() < 1e-12 && (lo - 180.5).abs() < 1e-9);
        // Equal km per pixel on both axes for any plot area.
        let l = Layout::of(&[p(60.0, 179.5), p(61.0, -179.5)]);
        let (x, y, kpp) = l.ranges_for(700, 500);
        assert!(((x.1 - x.0) / 700.0 - kpp).abs() < 1e-9 * kpp);
        assert!(((y.1 - y.0) / 500.0 - kpp).abs() < 1e-9 * kpp);
    }
}

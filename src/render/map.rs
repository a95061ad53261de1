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
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::plot::Drawing;
use crate::current::{CurrentField, CurrentGrid};
use crate::plan::geometry::{EARTH_RADIUS_M, interpolate};
use crate::io::waypoints::{waypoint_label, waypoints};
use crate::plan::{Plan, Position};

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
    layout: Layout,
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
        Self {
            plan,
            names,
            field,
            title: format!("{}: planned route", plan.name),
            layout,
        }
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
                        let depth_m = crate::io::plan_out::main_part(parts).flight.setting.depth_m;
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
                    .map_or(0.0, |r| r.1);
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

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        self.draw_all(root).map_err(|e| e.to_string())
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Land: a warm grey (no antialiased text or grid line shares it).
const LAND: RGBColor = RGBColor(196, 193, 184);
const ARROW: RGBColor = RGBColor(70, 110, 150);
const INFEASIBLE: RGBColor = RGBColor(200, 30, 30);

impl PlanMap<'_> {
    fn draw_all<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (top, body) = root.split_vertically(TITLE_PX);
        top.titled(&self.title, ("sans-serif", 22).into_font())?;
        let (map_area, side) = body.split_horizontally(WIDTH_PX - SIDE_PX);
        let legs = self.legs();
        let erange = energy_range(&legs);
        let scale = self.draw_map(&map_area, &legs, erange)?;
        self.draw_side(&side, erange, scale)
    }

    /// The map chart; returns the arrow scale (m/s per pixel of arrow
    /// length, and the speed of the largest arrow) for the legend.
    fn draw_map<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        legs: &[DrawnLeg],
        erange: Option<(f64, f64)>,
    ) -> Result<Option<(f64, f64)>, DrawingAreaErrorKind<DB::ErrorType>> {
        let proj = self.layout.proj;
        let build = |x: (f64, f64), y: (f64, f64)| {
            let (lo, hi) = (proj.chart((x.0, y.0)), proj.chart((x.1, y.1)));
            ChartBuilder::on(area)
                .margin(MARGIN_PX)
                .x_label_area_size(X_LABELS_PX)
                .y_label_area_size(Y_LABELS_PX)
                .build_cartesian_2d(lo.0..hi.0, lo.1..hi.1)
        };
        // Size the data box to the plot area actually given: equal km per pixel.
        let probe = build(self.layout.x_km, self.layout.y_km)?;
        let (w, h) = probe.plotting_area().dim_in_pixel();
        drop(probe);
        let (x, y, km_per_px) = self.layout.ranges_for(w, h);
        let mut chart = build(x, y)?;
        let (lo, hi) = (proj.chart((x.0, y.0)), proj.chart((x.1, y.1)));
        let k = proj.unit();
        // Enough decimals for ticks about an eighth of the span apart.
        let decimals = |span: f64| (-(span / k / 8.0).log10()).ceil().clamp(0.0, 4.0) as usize;
        let (dx, dy) = (decimals(hi.0 - lo.0), decimals(hi.1 - lo.1));
        let (xf, yf): (TickFormat, TickFormat) = match proj {
            Projection::LatLon { .. } => (
                Box::new(move |v: &f64| {
                    let lon = (v / k + 180.0).rem_euclid(360.0) - 180.0;
                    // The antimeridian is neither east nor west.
                    let h = match lon {
                        l if l.abs() > 179.999_999 => "",
                        l if l < 0.0 => "W",
                        _ => "E",
                    };
                    format!("{:.dx$}°{h}", lon.abs())
                }),
                Box::new(move |v: &f64| {
                    let lat = v / k;
                    let h = if lat < 0.0 { "S" } else { "N" };
                    format!("{:.dy$}°{h}", lat.abs())
                }),
            ),
            Projection::Local => (
                Box::new(move |v: &f64| format!("{:.dx$}", v / k)),
                Box::new(move |v: &f64| format!("{:.dy$}", v / k)),
            ),
        };
        let (xd, yd) = match proj {
            Projection::LatLon { .. } => ("longitude", "latitude"),
            Projection::Local => ("east (km)", "north (km)"),
        };
        chart
            .configure_mesh()
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .x_desc(xd)
            .y_desc(yd)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .max_light_lines(0)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()?;
        chart.draw_series(
            land_cells(self.field, proj)
                .into_iter()
                .map(|(a, b)| Rectangle::new([proj.chart(a), proj.chart(b)], LAND.filled())),
        )?;
        let scale = self.draw_arrows(&mut chart, legs, x, y, km_per_px)?;
        draw_legs(&mut chart, proj, legs, erange, km_per_px)?;
        self.draw_waypoints(&mut chart, km_per_px)?;
        draw_scale_bar(&mut chart, proj, x, y, km_per_px)?;
        Ok(scale)
    }

    fn draw_arrows<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
        legs: &[DrawnLeg],
        x: (f64, f64),
        y: (f64, f64),
        km_per_px: f64,
    ) -> Result<Option<(f64, f64)>, DrawingAreaErrorKind<DB::ErrorType>> {
        let (sites, spacing_km) = self.arrow_sites(x, y);
        let arrows = self.arrows(legs, &sites);
        let vmax = arrows
            .iter()
            .map(|a| a.1.0.hypot(a.1.1))
            .fold(0.0, f64::max);
        if !(vmax > 1e-6) {
            return Ok(None);
        }
        // The largest arrow spans most of the gap to the next site, but
        // stays visible (at least 18 px) and within 60 px.
        let len_max_km = (0.85 * spacing_km).clamp(18.0 * km_per_px, 60.0 * km_per_px);
        let km_per_mps = len_max_km / vmax;
        let head = 6.0 * km_per_px;
        let c = |p: (f64, f64)| self.layout.proj.chart(p);
        for ((x0, y0), (u, v)) in arrows {
            let (dx, dy) = (u * km_per_mps, v * km_per_mps);
            let tip = (x0 + dx, y0 + dy);
            let len = dx.hypot(dy);
            let style = ARROW.stroke_width(1);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![c((x0, y0)), c(tip)],
                style,
            )))?;
            if len > 1e-12 {
                let (ux, uy) = (dx / len, dy / len);
                let h = head.min(0.5 * len);
                let wing = |s: f64| {
                    (
                        tip.0 - h * ux + s * 0.5 * h * uy,
                        tip.1 - h * uy - s * 0.5 * h * ux,
                    )
                };
                chart.draw_series(std::iter::once(Polygon::new(
                    vec![c(tip), c(wing(1.0)), c(wing(-1.0))],
                    ARROW.filled(),
                )))?;
            }
        }
        Ok(Some((km_per_mps / km_per_px, vmax)))
    }

    fn draw_waypoints<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
        km_per_px: f64,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        let font = ("sans-serif", 14).into_font();
        let c = |p: (f64, f64)| proj.chart(p);
        for (i, p) in waypoints(self.plan).iter().enumerate() {
            let q = proj.km(p);
            chart.draw_series(std::iter::once(Circle::new(c(q), 6, WHITE.filled())))?;
            chart.draw_series(std::iter::once(Circle::new(c(q), 6, BLACK.stroke_width(2))))?;
            let label = waypoint_label(self.names, i);
            let (tw, th) = chart
                .plotting_area()
                .estimate_text_size(&label, &TextStyle::from(font.clone()))
                .unwrap_or((8 * label.len() as u32, 14));
            // Above and to the right of the point, on a white box.
            let at = (q.0 + 8.0 * km_per_px, q.1 + 8.0 * km_per_px);
            let box_end = (
                at.0 + (f64::from(tw) + 6.0) * km_per_px,
                at.1 + (f64::from(th) + 4.0) * km_per_px,
            );
            chart.draw_series(std::iter::once(Rectangle::new(
                [c(at), c(box_end)],
                WHITE.mix(0.8).filled(),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                label,
                c((at.0 + 3.0 * km_per_px, box_end.1 - 2.0 * km_per_px)),
                font.clone(),
            )))?;
        }
        Ok(())
    }

    fn draw_side<DB: DrawingBackend>(
        &self,
        side: &DrawingArea<DB, Shift>,
        erange: Option<(f64, f64)>,
        arrow_scale: Option<(f64, f64)>,
    ) -> DrawResult<DB> {
        let (_, h) = side.dim_in_pixel();
        let bar_h = (h * 11 / 20).max(160).min(h);
        let (bar_area, legend) = side.split_vertically(bar_h);
        if let Some((lo, hi)) = erange {
            let mut cb = ChartBuilder::on(&bar_area)
                .margin_top(MARGIN_PX + 16)
                .margin_bottom(10)
                .margin_left(12)
                .margin_right(8)
                .caption("energy per km (kJ/km)", ("sans-serif", 15))
                .right_y_label_area_size(70)
                .build_cartesian_2d(0.0..1.0, lo..hi)?;
            cb.configure_mesh()
                .disable_x_mesh()
                .disable_y_mesh()
                .disable_x_axis()
                .y_labels(6)
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 14))
                .draw()?;
            let n = 120;
            cb.draw_series((0..n).map(|k| {
                let (a, b) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
                Rectangle::new(
                    [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
                    viridis(0.5 * (a + b)).filled(),
                )
            }))?;
        }
        self.draw_legend(&legend, arrow_scale)
    }

    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        arrow_scale: Option<(f64, f64)>,
    ) -> DrawResult<DB> {
        let font = ("sans-serif", 13).into_font();
        let mut y = 14;
        let x0 = 14;
        let text = |s: &str, x: i32, y: i32| Text::new(s.to_string(), (x, y - 7), font.clone());
        match arrow_scale {
            Some((px_per_mps, vmax)) => {
                let v = nice_below(vmax);
                let len = (v * px_per_mps).round() as i32;
                area.draw(&PathElement::new(
                    vec![(x0, y), (x0 + len, y)],
                    ARROW.stroke_width(2),
                ))?;
                area.draw(&Polygon::new(
                    vec![(x0 + len, y), (x0 + len - 7, y - 4), (x0 + len - 7, y + 4)],
                    ARROW.filled(),
                ))?;
                area.draw(&text(&format!("{v} m/s"), x0 + len + 8, y))?;
                y += 20;
                area.draw(&text("current, depth-averaged", x0, y))?;
                y += 16;
                area.draw(&text("over the planned dive", x0, y))?;
            }
            None => area.draw(&text("no current (still water)", x0, y))?,
        }
        y += 26;
        if !land_cells(self.field, self.layout.proj).is_empty() {
            area.draw(&Rectangle::new(
                [(x0, y - 7), (x0 + 24, y + 7)],
                LAND.filled(),
            ))?;
            area.draw(&text("land (no water in the", x0 + 32, y))?;
            y += 16;
            area.draw(&text("current grid)", x0 + 32, y))?;
            y += 26;
        }
        if self.plan.legs.iter().any(|l| l.parts.is_err()) {
            area.draw(&DashedPathElement::new(
                vec![(x0, y), (x0 + 24, y)],
                6,
                4,
                INFEASIBLE.stroke_width(3),
            ))?;
            area.draw(&text("infeasible leg", x0 + 32, y))?;
        }
        Ok(())
    }
}

type Chart2d<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A thick polyline as filled quads, one per segment (km in, `half_km`
/// either side): filled polygons come out the same in SVG and PNG, where
/// the bitmap backend's wide strokes sit off their centre line.
fn band(pts: &[(f64, f64)], half_km: f64) -> Vec<[(f64, f64); 4]> {
    pts.windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = dx.hypot(dy);
            (len > 0.0).then(|| {
                let (nx, ny) = (-dy / len * half_km, dx / len * half_km);
                [
                    (a.0 + nx, a.1 + ny),
                    (b.0 + nx, b.1 + ny),
                    (b.0 - nx, b.1 - ny),
                    (a.0 - nx, a.1 - ny),
                ]
            })
        })
        .collect()
}

fn draw_legs<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    proj: Projection,
    legs: &[DrawnLeg],
    erange: Option<(f64, f64)>,
    km_per_px: f64,
) -> DrawResult<DB> {
    let c = |p: (f64, f64)| proj.chart(p);
    let mut thick = |pts: &[(f64, f64)], half_px: f64, colour: RGBColor| {
        let quads = band(pts, half_px * km_per_px);
        chart.draw_series(
            quads
                .into_iter()
                .map(|q| Polygon::new(q.map(c).to_vec(), colour.filled())),
        )?;
        // Round joints between segments.
        let r = half_px.floor() as i32;
        chart.draw_series(
            pts[1..pts.len().saturating_sub(1)]
                .iter()
                .map(|&p| Circle::new(c(p), r, colour.filled())),
        )?;
        Ok::<_, DrawingAreaErrorKind<DB::ErrorType>>(())
    };
    for leg in legs {
        for (pts, e) in &leg.pieces {
            if let (Some(e), Some((lo, hi))) = (e, erange) {
                // A dark casing keeps light colours visible on white.
                thick(pts, 3.5, RGBColor(40, 40, 40))?;
                thick(pts, 2.5, viridis((e - lo) / (hi - lo)))?;
            }
        }
    }
    for leg in legs {
        for (pts, e) in &leg.pieces {
            if e.is_none() || erange.is_none() {
                let pts: Vec<(f64, f64)> = pts.iter().map(|&p| c(p)).collect();
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    pts,
                    8,
                    6,
                    INFEASIBLE.stroke_width(3),
                )))?;
            }
        }
    }
    Ok(())
}

/// A scale bar in the lower left: a round length near a fifth of the
/// map's width, in four black and white blocks.
fn draw_scale_bar<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    proj: Projection,
    x: (f64, f64),
    y: (f64, f64),
    km_per_px: f64,
) -> DrawResult<DB> {
    let len = nice_below(0.22 * (x.1 - x.0));
    if !(len > 0.0) {
        return Ok(());
    }
    let (x0, y0) = (x.0 + 18.0 * km_per_px, y.0 + 22.0 * km_per_px);
    let bar_h = 6.0 * km_per_px;
    let c = |p: (f64, f64)| proj.chart(p);
    chart.draw_series(std::iter::once(Rectangle::new(
        [
            c((x0 - 8.0 * km_per_px, y0 - 10.0 * km_per_px)),
            c((x0 + len + 12.0 * km_per_px, y0 + 30.0 * km_per_px)),
        ],
        WHITE.mix(0.85).filled(),
    )))?;
    for k in 0..4 {
        let a = x0 + len * k as f64 / 4.0;
        let b = x0 + len * (k + 1) as f64 / 4.0;
        let fill = if k % 2 == 0 { BLACK } else { WHITE };
        chart.draw_series(std::iter::once(Rectangle::new(
            [c((a, y0)), c((b, y0 + bar_h))],
            fill.filled(),
        )))?;
    }
    chart.draw_series(std::iter::once(Rectangle::new(
        [c((x0, y0)), c((x0 + len, y0 + bar_h))],
        BLACK.stroke_width(1),
    )))?;
    let label = if len >= 1.0 {
        format!("{len} km")
    } else {
        format!("{} m", (len * 1e3).round())
    };
    chart.draw_series(std::iter::once(Text::new(
        label,
        c((x0, y0 + bar_h + 20.0 * km_per_px)),
        ("sans-serif", 13).into_font(),
    )))?;
    Ok(())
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

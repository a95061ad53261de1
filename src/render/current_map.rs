//! The currents map: depth-averaged current over a mission's box, in true
//! aspect (equal km per axis unit at the box's centre), speed as colour,
//! arrows with a length key, land grey, the route and its named waypoints, a colour bar with
//! units. SVG or PNG by the file's extension, written atomically.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::RenderError;
use super::plot::{Drawing, encode, save};
use crate::io::IoError;

/// One node of the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    /// Depth-averaged current east and north, m/s (`None` on land or outside).
    pub dac_mps: Option<(f64, f64)>,
    /// Land.
    pub land: bool,
}

/// What the map shows. Axes: x is longitude (degrees east, unrolled) or
/// east km; y is latitude (degrees north) or north km.
#[derive(Debug, Clone)]
pub struct DacMap {
    /// Title.
    pub title: String,
    /// Whether the axes are geographic (degrees) rather than local km.
    pub geographic: bool,
    /// Node x values, increasing.
    pub xs: Vec<f64>,
    /// Node y values, increasing.
    pub ys: Vec<f64>,
    /// Cells row-major: y index * len(xs) + x index.
    pub cells: Vec<MapCell>,
    /// The route, (x, y) points in order.
    pub route: Vec<(f64, f64)>,
    /// Waypoints: (x, y, name).
    pub waypoints: Vec<(f64, f64, String)>,
    /// The colour bar's label (with units).
    pub bar_label: String,
}

/// A colour for `f` in 0..1 (viridis, 6 stops, linear between).
fn viridis(f: f64) -> RGBColor {
    const S: [(u8, u8, u8); 6] = [
        (68, 1, 84),
        (65, 68, 135),
        (42, 120, 142),
        (34, 168, 132),
        (122, 209, 81),
        (253, 231, 37),
    ];
    ramp(&S, f)
}

/// The colour at `f` in 0..1 of colour `stops` evenly spaced, linear
/// between them (NaN: the first stop).
pub(super) fn ramp(stops: &[(u8, u8, u8)], f: f64) -> RGBColor {
    let f = if f.is_nan() { 0.0 } else { f.clamp(0.0, 1.0) };
    let x = f * (stops.len() - 1) as f64;
    let k = (x.floor() as usize).min(stops.len() - 2);
    let w = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + w * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (stops[k], stops[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A "nice" colour-bar top at or above `v` (1, 2, 2.5, 5 x 10^k).
fn nice_ceiling(v: f64) -> f64 {
    if !(v > 0.0) {
        return 0.1;
    }
    let p = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|c| *c >= v * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

/// The colour bar's top: a nice ceiling of the fastest cell, m/s.
fn speed_top(m: &DacMap) -> f64 {
    nice_ceiling(
        m.cells
            .iter()
            .filter_map(|c| c.dac_mps.map(|(a, b)| a.hypot(b)))
            .fold(0.0, f64::max),
    )
}

/// Cell edges of node `k` on an axis: midpoints to its neighbours.
fn edges(ax: &[f64], k: usize) -> (f64, f64) {
    let n = ax.len();
    let half = |a: usize, b: usize| 0.5 * (ax[b] - ax[a]);
    let lo = if k > 0 {
        ax[k] - half(k - 1, k)
    } else if n > 1 {
        ax[0] - half(0, 1)
    } else {
        ax[0] - 0.5
    };
    let hi = if k + 1 < n {
        ax[k] + half(k, k + 1)
    } else if n > 1 {
        ax[n - 1] + half(n - 2, n - 1)
    } else {
        ax[0] + 0.5
    };
    (lo, hi)
}

/// Plot size and ranges in true aspect: x units are scaled by `kx` (the
/// cosine of the centre latitude for degrees) to compare with y units.
fn layout(m: &DacMap) -> ((f64, f64), (f64, f64), u32, u32) {
    let (mut x0, mut x1) = (edges(&m.xs, 0).0, edges(&m.xs, m.xs.len() - 1).1);
    let (mut y0, mut y1) = (edges(&m.ys, 0).0, edges(&m.ys, m.ys.len() - 1).1);
    for &(x, y) in &m.route {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let kx = if m.geographic {
        (0.5 * (y0 + y1)).to_radians().cos().max(0.05)
    } else {
        1.0
    };
    let (wx, wy) = ((x1 - x0) * kx, y1 - y0);
    // Plot area: 820 px wide unless that makes it taller than 820 px.
    let (mut w, mut h) = (820.0, 820.0 * wy / wx);
    if h > 820.0 {
        (w, h) = (820.0 * wx / wy, 820.0);
    }
    // Too flat or too narrow: widen the short range about its centre.
    if h < 300.0 {
        let grow = (300.0 / h) * wy / 2.0;
        let c = 0.5 * (y0 + y1);
        (y0, y1, h) = (c - grow, c + grow, 300.0);
    }
    if w < 300.0 {
        let grow = (300.0 / w) * wx / kx / 2.0;
        let c = 0.5 * (x0 + x1);
        (x0, x1, w) = (c - grow, c + grow, 300.0);
    }
    ((x0, x1), (y0, y1), w.round() as u32, h.round() as u32)
}

/// Draws the map to `path` (.svg or .png), atomically.
pub fn draw_dac_map(m: &DacMap, path: &Path) -> Result<(), IoError> {
    save(m, path)
}

/// The map's bytes in the format `path`'s extension names (.svg or .png),
/// for a caller that commits them with its other outputs.
pub fn dac_map_bytes(m: &DacMap, path: &Path) -> Result<Vec<u8>, IoError> {
    encode(m, path)
}

impl Drawing for DacMap {
    fn size_px(&self) -> (u32, u32) {
        let (_, _, w, h) = layout(self);
        // Title 40, plot margins 10 / 20, axis labels 80 left and 50 below,
        // bar 170; wide enough for the title (about 9 px a character at 17 px).
        let title_px = 9 * self.title.chars().count() as u32 + 40;
        ((w + 110 + 170).max(title_px), h + 40 + 70)
    }
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        let vmax = speed_top(self);
        let speed = |k: usize| {
            let (a, b) = self.cells[k].dac_mps?;
            Some(viridis(a.hypot(b) / vmax))
        };
        let shading = Shading {
            cell: &speed,
            bar_top: vmax,
            bar: &viridis,
            route: ROUTE,
        };
        render_shaded(self, root, &shading)
    }
}

/// How a map's water cells are coloured, and its colour bar.
pub(super) struct Shading<'a> {
    /// The colour of water cell `k` (row-major), `None` to leave it blank.
    pub cell: &'a dyn Fn(usize) -> Option<RGBColor>,
    /// The bar's top value (its bottom is 0).
    pub bar_top: f64,
    /// The bar's colour at a fraction 0..1 of its height.
    pub bar: &'a dyn Fn(f64) -> RGBColor,
    /// The route's and waypoints' colour (one no cell has).
    pub route: RGBColor,
}

/// The route on the currents map: red, which viridis never reaches.
const ROUTE: RGBColor = RGBColor(213, 40, 40);

/// Draws `m` on `root`, its water cells coloured as `shading` says, the
/// arrows, route and waypoints on top, the colour bar and arrow key beside.
pub(super) fn render_shaded<DB: DrawingBackend>(
    m: &DacMap,
    root: &DrawingArea<DB, Shift>,
    shading: &Shading<'_>,
) -> Result<(), RenderError> {
    let (xr, yr, w, h) = layout(m);
    let e = RenderError::draw::<DB::ErrorType>;
    root.fill(&WHITE).map_err(e)?;
    let (top, body) = root.split_vertically(TITLE_PX);
    top.titled(&m.title, ("sans-serif", 17).into_font())
        .map_err(e)?;
    let (main, bar) = body.split_horizontally(w + 110);
    let vmax = speed_top(m);
    let arrow_len = draw_main(m, &main, xr, yr, vmax, shading).map_err(e)?;
    // The arrow key: how long `vmax` is drawn, in pixels of the plot area.
    let key_px = arrow_len * f64::from(h) / (yr.1 - yr.0);
    draw_bar(&bar, vmax, &m.bar_label, key_px, shading).map_err(e)?;
    Ok(())
}

/// The map's chart on its area (what an overlay draws on, in the same
/// coordinates).
pub(super) type MapChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The title band's height, px.
const TITLE_PX: u32 = 40;

/// Where [`render`] puts the map's plot on the canvas `root`: its area
/// (build the chart on it with [`map_chart`]), ranges and colour-bar top,
/// for an overlay drawn in the same coordinates.
pub(super) type MapFrame<DB> = (DrawingArea<DB, Shift>, (f64, f64), (f64, f64), f64);

/// The [`MapFrame`] of `m` on `root`.
pub(super) fn map_frame<DB: DrawingBackend>(
    m: &DacMap,
    root: &DrawingArea<DB, Shift>,
) -> MapFrame<DB> {
    let (xr, yr, w, _) = layout(m);
    let (_, body) = root.split_vertically(TITLE_PX);
    let (main, _) = body.split_horizontally(w + 110);
    let vmax = speed_top(m);
    (main, xr, yr, vmax)
}

/// The map's chart on its plot area.
pub(super) fn map_chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<MapChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(area)
        .margin_top(10)
        .margin_bottom(10)
        .margin_left(10)
        .margin_right(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
}

fn draw_main<DB: DrawingBackend>(
    m: &DacMap,
    area: &DrawingArea<DB, Shift>,
    xr: (f64, f64),
    yr: (f64, f64),
    vmax: f64,
    shading: &Shading<'_>,
) -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
    let shade = shading.cell;
    let (xd, yd) = if m.geographic {
        ("longitude, degrees east", "latitude, degrees north")
    } else {
        ("east, km", "north, km")
    };
    let mut chart = map_chart(area, xr, yr)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(xd)
        .y_desc(yd)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()?;
    let nx = m.xs.len();
    let grey = RGBColor(190, 190, 190);
    chart.draw_series(m.cells.iter().enumerate().filter_map(|(k, c)| {
        let (i, j) = (k / nx, k % nx);
        let (xa, xb) = edges(&m.xs, j);
        let (ya, yb) = edges(&m.ys, i);
        let colour = if c.land { grey } else { shade(k)? };
        Some(Rectangle::new([(xa, ya), (xb, yb)], colour.filled()))
    }))?;
    let arrow_len = draw_arrows(m, &mut chart, vmax)?;
    let route = shading.route;
    chart.draw_series(LineSeries::new(m.route.clone(), route.stroke_width(3)))?;
    for (x, y, name) in &m.waypoints {
        chart.draw_series(std::iter::once(Circle::new((*x, *y), 5, route.filled())))?;
        if !name.is_empty() {
            chart.draw_series(std::iter::once(
                EmptyElement::at((*x, *y))
                    + Text::new(
                        name.clone(),
                        (8, -18),
                        ("sans-serif", 15).into_font().color(&BLACK),
                    ),
            ))?;
        }
    }
    Ok(arrow_len)
}

/// Arrows on a subset of nodes (at most about 22 along the longer axis),
/// the longest `vmax` drawn 0.9 of the spacing between arrows, each
/// centred on its node so that none reaches past the grid's edge cells.
/// Returns the length `vmax` is drawn, in y units.
fn draw_arrows<DB: DrawingBackend>(
    m: &DacMap,
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    vmax: f64,
) -> Result<f64, DrawingAreaErrorKind<DB::ErrorType>> {
    let (nx, ny) = (m.xs.len(), m.ys.len());
    let stride = (nx.max(ny) / 22).max(1);
    let kx = if m.geographic {
        let c = 0.5 * (m.ys[0] + m.ys[ny - 1]);
        c.to_radians().cos().max(0.05)
    } else {
        1.0
    };
    // Spacing between arrows in y units.
    let dy = if ny > 1 {
        (m.ys[ny - 1] - m.ys[0]) / (ny - 1) as f64
    } else if nx > 1 {
        (m.xs[nx - 1] - m.xs[0]) / (nx - 1) as f64 * kx
    } else {
        1.0
    };
    let len = 0.9 * dy * stride as f64;
    let mut lines = Vec::new();
    for i in (0..ny).step_by(stride) {
        for j in (0..nx).step_by(stride) {
            let Some((e, n)) = m.cells[i * nx + j].dac_mps else {
                continue;
            };
            let s = e.hypot(n);
            if !(s > 0.0) {
                continue;
            }
            let (x, y) = (m.xs[j], m.ys[i]);
            // In km-like units, then back to x units.
            let (ux, uy) = (e / vmax * len, n / vmax * len);
            let tail = (x - 0.5 * ux / kx, y - 0.5 * uy);
            let tip = (x + 0.5 * ux / kx, y + 0.5 * uy);
            lines.push(vec![tail, tip]);
            // Head: two strokes at +-25 degrees back from the tip.
            let h = 0.35 * ux.hypot(uy);
            let ang = uy.atan2(ux);
            for d in [2.7f64, -2.7] {
                let a = ang + d;
                lines.push(vec![tip, (tip.0 + h * a.cos() / kx, tip.1 + h * a.sin())]);
            }
        }
    }
    chart.draw_series(
        lines
            .into_iter()
            .map(|l| PathElement::new(l, BLACK.stroke_width(1))),
    )?;
    Ok(len)
}

fn draw_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    vmax: f64,
    label: &str,
    key_px: f64,
    shading: &Shading<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // The arrow key under the bar: the largest of vmax, vmax/2, vmax/5
    // drawn at most 120 px long, at the map's scale.
    let key = [1.0, 0.5, 0.2, 0.1]
        .into_iter()
        .map(|f| f * vmax)
        .find(|v| v / vmax * key_px <= 120.0)
        .unwrap_or(0.1 * vmax);
    let px = (key / vmax * key_px).round() as i32;
    let (_, ah) = area.dim_in_pixel();
    let (x0, y) = (14, ah as i32 - 62);
    let tip = (x0 + px, y);
    // The map's head: two strokes 0.35 of the arrow long, 2.7 rad off it.
    let h = 0.35 * f64::from(px);
    let (back, side) = (
        (-h * 2.7f64.cos()).round() as i32,
        (h * 2.7f64.sin()).round() as i32,
    );
    for l in [
        vec![(x0, y), tip],
        vec![tip, (tip.0 - back, y - side)],
        vec![tip, (tip.0 - back, y + side)],
    ] {
        area.draw(&PathElement::new(l, BLACK.stroke_width(1)))?;
    }
    let font = ("sans-serif", 13).into_font().color(&BLACK);
    area.draw(&Text::new(
        format!("{} m/s", (key * 1e6).round() / 1e6),
        (x0, y + 10),
        font.clone(),
    ))?;
    area.draw(&Text::new("arrow: current", (x0, y + 28), font))?;
    let mut chart = ChartBuilder::on(area)
        .margin_top(10)
        .margin_bottom(100)
        .margin_left(10)
        .margin_right(10)
        .y_label_area_size(0)
        .right_y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, 0.0..shading.bar_top)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()?;
    let n = 100;
    let top = shading.bar_top;
    chart.draw_series((0..n).map(|k| {
        let (a, b) = (top * k as f64 / n as f64, top * (k + 1) as f64 / n as f64);
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            (shading.bar)((k as f64 + 0.5) / n as f64).filled(),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ceilings_and_true_aspect() {
        assert_eq!(nice_ceiling(0.37), 0.5);
        assert_eq!(nice_ceiling(0.2), 0.2);
        assert_eq!(nice_ceiling(1.3), 2.0);
        // A 2 x 2 degree box at 60 N is twice as tall as wide.
        let m = DacMap {
            title: String::new(),
            geographic: true,
            xs: vec![0.0, 2.0],
            ys: vec![59.0, 61.0],
            cells: vec![
                MapCell {
                    dac_mps: None,
                    land: true
                };
                4
            ],
            route: vec![],
            waypoints: vec![],
            bar_label: String::new(),
        };
        let ((x0, x1), (y0, y1), w, h) = layout(&m);
        let kx = (0.5 * (y0 + y1)).to_radians().cos();
        let ratio = (f64::from(h) / (y1 - y0)) / (f64::from(w) / ((x1 - x0) * kx));
        assert!((ratio - 1.0).abs() < 0.01, "{ratio}");
        assert!(h > w);
    }
}

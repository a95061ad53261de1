//! Figures: line and scatter charts in one or more panels, to SVG or PNG by
//! the file's extension, written atomically. Pure Rust (plotters with the
//! embedded DejaVu Sans font): no system fonts, nothing downloaded.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::RenderError;
use super::png_text::PngText;
use crate::io::{IoError, write_atomic};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A line through the points (NaN y values break the line).
    Line,
    /// Filled circles.
    Points,
    /// Hollow circles (e.g. infeasible points, drawn apart rather than dropped).
    HollowPoints,
    /// A line with filled circles on it.
    LinePoints,
    /// Filled polygons (e.g. land on a map), one per run of points between
    /// NaN points, in a light tint of the colour.
    Filled,
    /// Not drawn: points that only widen the axes' ranges (e.g. room for
    /// the legend).
    Room,
    /// Arrows: each run of two points between NaN points is a tail and a
    /// tip, drawn as a shaft with a filled head at the tip.
    Arrows,
}

/// One series of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label; empty for no legend entry.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: SeriesStyle,
    /// Index into the palette; series that belong together share it.
    pub color: usize,
}

/// One panel: axes with labels (units in the labels) and its series.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// X axis label, with unit.
    pub x_label: String,
    /// Y axis label, with unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// One unit as long on both axes (a map in km): the ranges grow to
    /// the plot area's shape, so directions read true.
    pub equal_aspect: bool,
    /// The y axis grows downward (depth positive down): larger y values
    /// are drawn lower.
    pub y_down: bool,
}

/// A figure: a title and panels laid out in `columns` columns.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// Title over all panels.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Columns of the grid (at least 1).
    pub columns: usize,
    /// Size of one panel in pixels (width, height); (0, 0) means (640, 420).
    pub panel_px: (u32, u32),
    /// One legend for all panels, outside every plot area: in the grid's
    /// first empty cell, else in a column of [`LEGEND_PX`] to the right
    /// (panels then draw none of their own).
    pub shared_legend: bool,
}

/// Width of the legend column a figure with a shared legend and no empty
/// grid cell gains on its right, pixels.
pub const LEGEND_PX: u32 = 300;

/// Colour of palette entry `i` (a colour-blind-safe set, cycled).
pub fn palette(i: usize) -> RGBColor {
    const P: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(213, 94, 0),
        RGBColor(0, 158, 115),
        RGBColor(204, 121, 167),
        RGBColor(230, 159, 0),
        RGBColor(86, 180, 233),
        RGBColor(120, 120, 120),
        RGBColor(240, 228, 66),
    ];
    P[i % P.len()]
}

/// Registers the embedded font under "sans-serif" once; plotters needs it
/// before any text is drawn.
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TTF shipped in the `dejavu` crate.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Something drawn with plotters onto a canvas of a known size: a figure,
/// a map. [`to_svg`], [`to_png`] and [`save`] turn it into bytes or a file.
pub trait Drawing {
    /// The canvas size, pixels (width, height).
    fn size_px(&self) -> (u32, u32);
    /// Draws onto `root`, which has [`Drawing::size_px`].
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError>;
}

/// The drawing as an SVG document (text drawn with the "sans-serif" family).
pub fn to_svg(d: &impl Drawing) -> Result<String, RenderError> {
    register_fonts();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, d.size_px()).into_drawing_area();
        d.render(&root)?;
        root.present().map_err(RenderError::draw)?;
    }
    Ok(s)
}

/// The drawing as a PNG image (text in the embedded DejaVu Sans, set by
/// [`PngText`] as the SVG sets it).
pub fn to_png(d: &impl Drawing) -> Result<Vec<u8>, RenderError> {
    register_fonts();
    let size = d.size_px();
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let backend = PngText::new(BitMapBackend::with_buffer(&mut buf, size))
            .ok_or_else(|| RenderError::Draw("the embedded DejaVu font does not parse".into()))?;
        let root = backend.into_drawing_area();
        d.render(&root)?;
        root.present().map_err(RenderError::draw)?;
    }
    if buf.len() != size.0 as usize * size.1 as usize * 3 {
        return Err(RenderError::ImageBuffer);
    }
    // Best compression, adaptive filters: the figures are flat colour and
    // thin lines, and shrink to about a third of the default's bytes.
    use image::ImageEncoder as _;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut png = Vec::new();
    PngEncoder::new_with_quality(&mut png, CompressionType::Best, FilterType::Adaptive)
        .write_image(&buf, size.0, size.1, image::ColorType::Rgb8)?;
    Ok(png)
}

/// Checks that `path` names a figure format (`.svg` or `.png`); `flag`
/// names it in the error. For checking outputs before any work is done.
pub fn check_figure_path(flag: &str, path: &Path) -> Result<(), IoError> {
    match figure_ext(path).as_str() {
        "svg" | "png" => Ok(()),
        _ => Err(IoError::NotFound(format!(
            "{flag} {}: a figure must end in .svg or .png",
            path.display()
        ))),
    }
}

fn figure_ext(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// The drawing encoded as `path`'s extension asks (`.svg` or `.png`).
pub fn encode(d: &impl Drawing, path: &Path) -> Result<Vec<u8>, IoError> {
    check_figure_path("figure", path)?;
    let fail = |m: RenderError| IoError::Write {
        file: path.display().to_string(),
        source: std::io::Error::other(m.to_string()),
    };
    if figure_ext(path) == "svg" {
        to_svg(d).map(String::into_bytes).map_err(fail)
    } else {
        to_png(d).map_err(fail)
    }
}

/// Draws `d` to `path` (`.svg` or `.png`), atomically.
pub fn save(d: &impl Drawing, path: &Path) -> Result<(), IoError> {
    write_atomic(path, &encode(d, path)?)
}

/// Draws `fig` to `path` (`.svg` or `.png`), atomically.
pub fn draw(fig: &Figure, path: &Path) -> Result<(), IoError> {
    save(fig, path)
}

/// The bytes of `fig` in the format `path`'s extension names (`.svg` or
/// `.png`), for a caller that commits them with its other outputs.
pub fn draw_bytes(fig: &Figure, path: &Path) -> Result<Vec<u8>, IoError> {
    encode(fig, path)
}

impl Figure {
    fn grid(&self) -> (u32, u32, u32, (u32, u32)) {
        let cols = self.columns.max(1) as u32;
        let rows = (self.panels.len() as u32).div_ceil(cols).max(1);
        let panel = if self.panel_px == (0, 0) {
            (640, 420)
        } else {
            self.panel_px
        };
        let title_px = if self.title.is_empty() { 0 } else { 40 };
        (cols, rows, title_px, panel)
    }

    /// Whether the shared legend needs a column of its own (no empty cell).
    fn legend_column(&self) -> bool {
        let (cols, rows, _, _) = self.grid();
        self.shared_legend && (cols * rows) as usize <= self.panels.len()
    }

    /// The legend entries of all panels, each label once, in order.
    pub fn legend_entries(&self) -> Vec<&Series> {
        let mut out: Vec<&Series> = Vec::new();
        for s in self.panels.iter().flat_map(|p| &p.series) {
            if !s.label.is_empty() && !out.iter().any(|o| o.label == s.label) {
                out.push(s);
            }
        }
        out
    }
}

impl Drawing for Figure {
    fn size_px(&self) -> (u32, u32) {
        let (cols, rows, title_px, (pw, ph)) = self.grid();
        let legend = if self.legend_column() { LEGEND_PX } else { 0 };
        (pw * cols + legend, ph * rows + title_px)
    }
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        let (cols, rows, title_px, _) = self.grid();
        render(self, root, cols as usize, rows as usize, title_px)
    }
}

fn render<DB: DrawingBackend>(
    fig: &Figure,
    root: &DrawingArea<DB, Shift>,
    cols: usize,
    rows: usize,
    title_px: u32,
) -> Result<(), RenderError> {
    let e = RenderError::draw::<DB::ErrorType>;
    root.fill(&WHITE).map_err(e)?;
    let body = if title_px > 0 {
        let (top, body) = root.split_vertically(title_px);
        top.titled(&fig.title, ("sans-serif", 24).into_font())
            .map_err(e)?;
        body
    } else {
        root.clone()
    };
    let (grid, side) = if fig.legend_column() {
        let (w, _) = body.dim_in_pixel();
        let (g, side) = body.split_horizontally(w.saturating_sub(LEGEND_PX));
        (g, Some(side))
    } else {
        (body, None)
    };
    let areas = grid.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(panel, area, !fig.shared_legend).map_err(e)?;
    }
    if fig.shared_legend {
        let area = side.as_ref().or(areas.get(fig.panels.len()));
        if let Some(area) = area {
            draw_legend(&fig.legend_entries(), area).map_err(e)?;
        }
    }
    Ok(())
}

/// A legend box of `entries` at the top left of `area` (outside any plot).
fn draw_legend<DB: DrawingBackend>(
    entries: &[&Series],
    area: &DrawingArea<DB, Shift>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if entries.is_empty() {
        return Ok(());
    }
    let (x0, y0, row) = (16, 56, 22);
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    let widest = entries
        .iter()
        .map(|s| area.estimate_text_size(&s.label, &font).map(|(w, _)| w))
        .try_fold(0u32, |m, w| w.map(|w| m.max(w)))?;
    let bottom = y0 + row * entries.len() as i32 + 6;
    area.draw(&Rectangle::new(
        [(x0 - 8, y0 - 10), (x0 + 40 + widest as i32, bottom)],
        BLACK.mix(0.4),
    ))?;
    for (k, s) in entries.iter().enumerate() {
        let (x, y) = (x0, y0 + row * k as i32 + 4);
        let c = palette(s.color);
        match s.style {
            SeriesStyle::Points => area.draw(&Circle::new((x + 10, y), 4, c.filled()))?,
            SeriesStyle::HollowPoints => {
                area.draw(&Circle::new((x + 10, y), 4, c.stroke_width(1)))?
            }
            SeriesStyle::Filled => area.draw(&Rectangle::new(
                [(x, y - 5), (x + 20, y + 5)],
                c.mix(0.45).filled(),
            ))?,
            SeriesStyle::LinePoints => {
                area.draw(&PathElement::new(
                    vec![(x, y), (x + 20, y)],
                    c.stroke_width(2),
                ))?;
                area.draw(&Circle::new((x + 10, y), 3, c.filled()))?;
            }
            _ => area.draw(&PathElement::new(
                vec![(x, y), (x + 20, y)],
                c.stroke_width(2),
            ))?,
        }
        area.draw(&Text::new(s.label.as_str(), (x + 30, y - 8), font.clone()))?;
    }
    Ok(())
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = xs;
    for s in &panel.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xs = (xs.0.min(x), xs.1.max(x));
                ys = (ys.0.min(y), ys.1.max(y));
            }
        }
    }
    let pad = |r: (f64, f64)| {
        if !r.0.is_finite() {
            return (0.0, 1.0);
        }
        let w = (r.1 - r.0).abs();
        let p = if w > 0.0 {
            0.05 * w
        } else {
            0.5 * r.0.abs().max(1.0)
        };
        (r.0 - p, r.1 + p)
    };
    (pad(xs), pad(ys))
}

/// A tick label formatter for an axis spanning `span`: decimals for ticks
/// about a tenth of the span apart, no "-0" (a negative zero reads "0"),
/// and with `integer` only the whole-number ticks labelled.
fn tick_format(span: f64, integer: bool) -> impl Fn(&f64) -> String {
    let d = if span > 0.0 && span.is_finite() {
        (-(span / 10.0).log10()).ceil().clamp(0.0, 6.0) as usize
    } else {
        1
    };
    move |v: &f64| {
        if integer {
            let r = v.round();
            return if (v - r).abs() < 1e-9 {
                format!("{}", r as i64)
            } else {
                String::new()
            };
        }
        let s = format!("{v:.d$}");
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            "0".to_string()
        } else {
            s
        }
    }
}

/// The filled head of an arrow from `tail` to `tip` (data units), 9 px
/// long and 6 px wide at most half the arrow; `per_px` the data units per
/// pixel on x and y. `None` for an arrow too short to show.
fn arrow_head(tail: (f64, f64), tip: (f64, f64), per_px: (f64, f64)) -> Option<Vec<(f64, f64)>> {
    // In pixels, so the head keeps its shape on unequal axes.
    let (dx, dy) = ((tip.0 - tail.0) / per_px.0, (tip.1 - tail.1) / per_px.1);
    let len = dx.hypot(dy);
    if !(len > 1.0) {
        return None;
    }
    let (ux, uy) = (dx / len, dy / len);
    let h = 9.0f64.min(0.5 * len);
    let w = 0.35 * h;
    let back = (-h * ux, -h * uy);
    let side = (-uy * w, ux * w);
    let at = |bx: f64, by: f64| (tip.0 + bx * per_px.0, tip.1 + by * per_px.1);
    Some(vec![
        tip,
        at(back.0 + side.0, back.1 + side.1),
        at(back.0 - side.0, back.1 - side.1),
    ])
}

// Long because: one arm per series style, each drawing and labelling it.
fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    own_legend: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    // Depth down: drawn as -y, labelled as y.
    let flipped;
    let panel = if panel.y_down {
        let mut p = panel.clone();
        for s in &mut p.series {
            for pt in &mut s.points {
                pt.1 = -pt.1;
            }
        }
        flipped = p;
        &flipped
    } else {
        panel
    };
    let ((mut x0, mut x1), (mut y0, mut y1)) = bounds(panel);
    let build = |x: (f64, f64), y: (f64, f64)| {
        ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
    };
    if panel.equal_aspect {
        // Widen the narrow axis about its centre to the plot area's shape.
        let (w, h) = build((x0, x1), (y0, y1))?.plotting_area().dim_in_pixel();
        let per_px = ((x1 - x0) / f64::from(w.max(1))).max((y1 - y0) / f64::from(h.max(1)));
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (hw, hh) = (0.5 * per_px * f64::from(w), 0.5 * per_px * f64::from(h));
        (x0, x1, y0, y1) = (cx - hw, cx + hw, cy - hh, cy + hh);
    }
    let mut chart = build((x0, x1), (y0, y1))?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let per_px = (
        (x1 - x0) / f64::from(pw.max(1)),
        (y1 - y0) / f64::from(ph.max(1)),
    );
    // Whole-number x values (dive numbers) get whole-number ticks only.
    let integer_x = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite())
        .all(|p| p.0.fract() == 0.0);
    let xf = tick_format(x1 - x0, integer_x);
    let y_tick = tick_format(y1 - y0, false);
    let sign = if panel.y_down { -1.0 } else { 1.0 };
    let yf = move |v: &f64| y_tick(&(sign * v));
    chart
        .configure_mesh()
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        // Five minor lines per major, not ten: as readable, and the PNG of
        // a five-panel sweep stays under 200 KB.
        .max_light_lines(4)
        .draw()?;
    let mut any_label = false;
    let labels = |s: &Series| {
        if own_legend {
            s.label.clone()
        } else {
            String::new()
        }
    };
    for s in &panel.series {
        let label = labels(s);
        let c = palette(s.color);
        let pts: Vec<(f64, f64)> = s.points.clone();
        match s.style {
            SeriesStyle::Line | SeriesStyle::LinePoints => {
                // Split at non-finite points so gaps stay gaps.
                let mut first = true;
                for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
                    if run.is_empty() {
                        continue;
                    }
                    let a = chart.draw_series(LineSeries::new(run.to_vec(), c.stroke_width(2)))?;
                    if first && !label.is_empty() {
                        a.label(label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                        any_label = true;
                        first = false;
                    }
                    if s.style == SeriesStyle::LinePoints {
                        chart.draw_series(run.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
                    }
                }
            }
            SeriesStyle::Room => {}
            SeriesStyle::Arrows => {
                let mut first = true;
                for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
                    let [tail, tip] = run else { continue };
                    let a = chart.draw_series(std::iter::once(PathElement::new(
                        vec![*tail, *tip],
                        c.stroke_width(2),
                    )))?;
                    if first && !label.is_empty() {
                        a.label(label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                        any_label = true;
                        first = false;
                    }
                    if let Some(head) = arrow_head(*tail, *tip, per_px) {
                        chart.draw_series(std::iter::once(Polygon::new(head, c.filled())))?;
                    }
                }
            }
            SeriesStyle::Filled => {
                // Opaque (the grid lines stay under it): the colour 45 %
                // over white.
                let tint = |v: u8| (255.0 - 0.45 * (255.0 - f64::from(v))).round() as u8;
                let fill = RGBColor(tint(c.0), tint(c.1), tint(c.2)).filled();
                let mut first = true;
                for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
                    if run.len() < 3 {
                        continue;
                    }
                    let a = chart.draw_series(std::iter::once(Polygon::new(run.to_vec(), fill)))?;
                    if first && !label.is_empty() {
                        a.label(label.as_str()).legend(move |(x, y)| {
                            Rectangle::new([(x, y - 5), (x + 20, y + 5)], fill)
                        });
                        any_label = true;
                        first = false;
                    }
                }
            }
            SeriesStyle::Points | SeriesStyle::HollowPoints => {
                let hollow = s.style == SeriesStyle::HollowPoints;
                let finite = pts
                    .into_iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite());
                let a = chart.draw_series(finite.map(move |p| {
                    if hollow {
                        Circle::new(p, 3, c.stroke_width(1))
                    } else {
                        Circle::new(p, 3, c.filled())
                    }
                }))?;
                if !label.is_empty() {
                    a.label(label.as_str()).legend(move |(x, y)| {
                        if hollow {
                            Circle::new((x + 10, y), 4, c.stroke_width(1))
                        } else {
                            Circle::new((x + 10, y), 4, c.filled())
                        }
                    });
                    any_label = true;
                }
            }
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig() -> Figure {
        Figure {
            title: "Test figure".into(),
            columns: 2,
            panel_px: (320, 240),
            shared_legend: false,
            panels: vec![
                Panel {
                    title: "a".into(),
                    x_label: "V_r (m/s)".into(),
                    y_label: "E (kJ)".into(),
                    series: vec![
                        Series {
                            label: "line".into(),
                            points: vec![(0.0, 1.0), (1.0, 2.0), (f64::NAN, 0.0), (2.0, 1.5)],
                            style: SeriesStyle::Line,
                            color: 0,
                        },
                        Series {
                            label: "infeasible".into(),
                            points: vec![(0.5, 1.2)],
                            style: SeriesStyle::HollowPoints,
                            color: 6,
                        },
                    ],
                    equal_aspect: false,
                    y_down: false,
                },
                Panel::default(),
            ],
        }
    }

    #[test]
    fn draws_svg_and_png_with_text() {
        let dir = tempfile::tempdir().unwrap();
        let svg = dir.path().join("f.svg");
        draw(&fig(), &svg).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("V_r (m/s)"));
        let png = dir.path().join("f.png");
        draw(&fig(), &png).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(draw(&fig(), &dir.path().join("f.jpg")).is_err());
        // Only the two figures: no temporary files left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}

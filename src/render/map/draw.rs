//! Drawing the map: the field, the legs, the waypoints, the side panel, the legend and the scale bar.

use super::overlay::{COMPARED, FLOOR, SHOAL, STRAIGHT};
use super::{
    DrawnLeg, MARGIN_PX, PlanMap, Projection, SIDE_PX, TITLE_PX, TickFormat, WIDTH_PX, X_LABELS_PX,
    Y_LABELS_PX, energy_range, land_cells, nice_below, viridis,
};
use crate::plan::waypoints::{waypoint_label, waypoints};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub(super) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Land: a warm grey (no antialiased text or grid line shares it).
pub(super) const LAND: RGBColor = RGBColor(196, 193, 184);
pub(super) const ARROW: RGBColor = RGBColor(70, 110, 150);
pub(super) const INFEASIBLE: RGBColor = RGBColor(200, 30, 30);

impl PlanMap<'_> {
    pub(super) fn draw_all<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> DrawResult<DB> {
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
    pub(super) fn draw_map<DB: DrawingBackend>(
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
        self.draw_agreement(&mut chart)?;
        self.draw_walls(&mut chart)?;
        self.draw_zones(&mut chart)?;
        self.draw_isochrones(&mut chart)?;
        self.draw_arrival_circles(&mut chart, &waypoints(self.plan), km_per_px)?;
        let scale = self.draw_arrows(&mut chart, legs, x, y, km_per_px)?;
        draw_legs(&mut chart, proj, legs, erange, km_per_px)?;
        self.draw_tracks(&mut chart)?;
        self.draw_leg_numbers(&mut chart, legs, km_per_px)?;
        self.draw_waypoints(&mut chart, km_per_px)?;
        draw_scale_bar(&mut chart, proj, x, y, km_per_px)?;
        Ok(scale)
    }

    pub(super) fn draw_arrows<DB: DrawingBackend>(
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

    pub(super) fn draw_waypoints<DB: DrawingBackend>(
        &self,
        chart: &mut Chart2d<'_, DB>,
        km_per_px: f64,
    ) -> DrawResult<DB> {
        let proj = self.layout.proj;
        let font = ("sans-serif", 14).into_font();
        let c = |p: (f64, f64)| proj.chart(p);
        for (i, p) in waypoints(self.plan).iter().enumerate() {
            let q = proj.km(p);
            let named = self.names.get(i).is_some_and(|n| !n.trim().is_empty());
            if (!named && !self.label_unnamed) || self.unlabelled.get(i) == Some(&true) {
                // A turning point the route added: a small dot, no label.
                chart.draw_series(std::iter::once(Circle::new(c(q), 3, BLACK.filled())))?;
                continue;
            }
            super::overlay::disc(chart, c(q), 6, WHITE.filled(), BLACK.stroke_width(2))?;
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

    pub(super) fn draw_side<DB: DrawingBackend>(
        &self,
        side: &DrawingArea<DB, Shift>,
        erange: Option<(f64, f64)>,
        arrow_scale: Option<(f64, f64)>,
    ) -> DrawResult<DB> {
        let (_, h) = side.dim_in_pixel();
        // The colour bar gives way to the legend's entries (about 26 px a
        // line), keeping at least 150 px.
        let lines: usize = self.legend_entries().iter().map(|e| e.1.len()).sum();
        let legend_px = 100 + 16 * lines as u32 + 10 * self.legend_entries().len() as u32;
        let bar_h = (h * 11 / 20)
            .min(h.saturating_sub(legend_px))
            .max(150)
            .min(h);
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

    pub(super) fn draw_legend<DB: DrawingBackend>(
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
        for (swatch, lines) in self.legend_entries() {
            match swatch {
                Swatch::Fill(colour) => area.draw(&Rectangle::new(
                    [(x0, y - 7), (x0 + 24, y + 7)],
                    colour.filled(),
                ))?,
                Swatch::Line(colour) => area.draw(&PathElement::new(
                    vec![(x0, y), (x0 + 24, y)],
                    colour.stroke_width(2),
                ))?,
                Swatch::Dashed(colour, w) => area.draw(&DashedPathElement::new(
                    vec![(x0, y), (x0 + 24, y)],
                    6,
                    4,
                    colour.stroke_width(w),
                ))?,
                Swatch::Ring => {
                    area.draw(&Circle::new((x0 + 12, y), 7, BLACK.mix(0.08).filled()))?;
                    area.draw(&Circle::new((x0 + 12, y), 7, BLACK.stroke_width(1)))?;
                }
                Swatch::Number => {
                    area.draw(&Circle::new((x0 + 12, y), 7, BLACK.stroke_width(1)))?;
                    area.draw(&Text::new(
                        "1",
                        (x0 + 12, y),
                        TextStyle::from(("sans-serif", 11).into_font())
                            .pos(Pos::new(HPos::Center, VPos::Center)),
                    ))?;
                }
            }
            for l in lines {
                area.draw(&text(&l, x0 + 32, y))?;
                y += 16;
            }
            y += 10;
        }
        Ok(())
    }

    /// The legend's entries under the arrow key: a swatch and its lines.
    pub(super) fn legend_entries(&self) -> Vec<(Swatch, Vec<String>)> {
        let mut v: Vec<(Swatch, Vec<String>)> = Vec::new();
        let wrap = |s: &str| wrap_words(s, 24);
        if !land_cells(self.field, self.layout.proj).is_empty()
            || !self.overlays.walls.land.is_empty()
        {
            v.push((
                Swatch::Fill(LAND),
                wrap("land (no water in the current grid)"),
            ));
        }
        if let Some(a) = &self.agreement {
            use crate::render::agreement_map::agreement_colour;
            // The shading's colours as they show on the white map.
            let shown = |f: f64| {
                let c = agreement_colour(f);
                let k = super::overlay::AGREEMENT_ALPHA;
                let m = |v: u8| (k * f64::from(v) + (1.0 - k) * 255.0).round() as u8;
                RGBColor(m(c.0), m(c.1), m(c.2))
            };
            v.push((
                Swatch::Fill(shown(0.0)),
                wrap(&format!("no member within {} of the mean", a.tolerance)),
            ));
            v.push((
                Swatch::Fill(shown(1.0)),
                wrap(&format!("all {} members agree", a.members)),
            ));
        }
        if !self.overlays.walls.floor.is_empty() {
            v.push((
                Swatch::Fill(FLOOR),
                wrap(&format!(
                    "floor above {:.0} m: the dive ends short of the deepest",
                    self.overlays.walls.deepest_m
                )),
            ));
        }
        if !self.overlays.walls.shallow.is_empty() {
            v.push((
                Swatch::Fill(SHOAL),
                wrap("too shallow to dive (the floor from the forecast)"),
            ));
        }
        for z in &self.overlays.zones {
            v.push((
                Swatch::Fill(super::overlay::ZONE),
                wrap(&format!(
                    "no-go zone {} ({:.0} m buffer)",
                    z.name, z.buffer_m
                )),
            ));
        }
        for t in &self.overlays.tracks {
            let sw = if t.dashed {
                Swatch::Dashed(STRAIGHT, 2)
            } else {
                Swatch::Line(COMPARED)
            };
            v.push((sw, wrap(&t.label)));
        }
        if self.plan.legs.iter().any(|l| l.parts.is_err()) {
            v.push((Swatch::Dashed(INFEASIBLE, 3), wrap("infeasible leg")));
        }
        if self.radii_m.iter().any(|r| r.is_some_and(|r| r > 0.0)) {
            v.push((Swatch::Ring, wrap("arrival circle (to scale)")));
        }
        for (k, iso) in self.isochrones.iter().enumerate() {
            let c = super::overlay::isochrone_colour(k, self.isochrones.len());
            v.push((Swatch::Line(c), wrap(&iso.label)));
        }
        if !self.plan.legs.is_empty() {
            v.push((Swatch::Number, wrap("leg number, as in the table")));
        }
        v
    }
}

/// A legend entry's sample.
#[derive(Debug, Clone, Copy)]
pub(super) enum Swatch {
    /// A filled box.
    Fill(RGBColor),
    /// A solid line.
    Line(RGBColor),
    /// A dashed line of a width, px.
    Dashed(RGBColor, u32),
    /// An arrival circle.
    Ring,
    /// A leg-number disc.
    Number,
}

/// `s` broken at spaces into lines of at most `width` characters (a word
/// longer than that on its own line).
pub(super) fn wrap_words(s: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for w in s.split_whitespace() {
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + w.chars().count() <= width => {
                l.push(' ');
                l.push_str(w);
            }
            _ => lines.push(w.to_string()),
        }
    }
    lines
}

pub(super) type Chart2d<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A thick polyline as filled quads, one per segment (km in, `half_km`
/// either side): filled polygons come out the same in SVG and PNG, where
/// the bitmap backend's wide strokes sit off their centre line.
pub(super) fn band(pts: &[(f64, f64)], half_km: f64) -> Vec<[(f64, f64); 4]> {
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

pub(super) fn draw_legs<DB: DrawingBackend>(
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
pub(super) fn draw_scale_bar<DB: DrawingBackend>(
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

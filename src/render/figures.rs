//! Sweep figures: energy per cycle against V_r (the paper's Figure 8) or
//! against the north current V_f1 at a fixed ground speed (Figure 9), one
//! panel per depth, one line per |gamma|, one legend for all panels (in the
//! grid's empty cell or beside it). Infeasible points are drawn
//! hollow, not dropped; points without any energy (no steady glide, or a
//! phase that never ends) are named in the legend.

use super::RenderError;
use super::plot::{Figure, Panel, Series, SeriesStyle};
use crate::model::Limit;
use crate::sweep::{AxisKind, Grid, SpeedMode, SweepRow};

/// Most points a figure takes (an SVG of millions of circles helps no one).
pub const MAX_PLOT_POINTS: usize = 200_000;

/// What a figure keeps of one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotPoint {
    /// Dive depth, m.
    pub depth_m: f64,
    /// Descent |gamma|, degrees.
    pub gamma_deg: f64,
    /// The x value: V_r (m/s) or V_f1 (m/s).
    pub x: f64,
    /// Total energy per cycle, J, when the model gives one.
    pub energy_j: Option<f64>,
    /// Within every limit.
    pub feasible: bool,
    /// The first broken limit, for points without energy.
    pub first_limit: Option<Limit>,
}

impl PlotPoint {
    /// The figure's view of a row in a grid of `mode`.
    pub fn of(row: &SweepRow, mode: SpeedMode) -> Self {
        let p = &row.point;
        let r = &row.result;
        let first_limit = r
            .descent
            .violations
            .as_slice()
            .iter()
            .chain(r.ascent.violations.as_slice())
            .map(|v| v.limit)
            .next();
        Self {
            depth_m: p.depth_m,
            gamma_deg: p.gamma_deg,
            x: match mode {
                SpeedMode::Water => p.speed_mps,
                SpeedMode::Ground { .. } => p.current_north_mps.unwrap_or(f64::NAN),
            },
            energy_j: r.energy.map(|e| e.total),
            feasible: r.feasible(),
            first_limit,
        }
    }
}

/// Checks that `grid` can be drawn: only speed (or the north current),
/// |gamma| and depth may take several values, and at most
/// [`MAX_PLOT_POINTS`] points. The error names the offending flag.
pub fn check_plottable(grid: &Grid, points: u64) -> Result<(), RenderError> {
    for a in grid.axes() {
        let drawn = matches!(
            a.kind,
            AxisKind::Speed | AxisKind::CurrentNorth | AxisKind::Gamma | AxisKind::Depth
        );
        if !drawn && a.values.len() > 1 {
            return Err(RenderError::NotPlottable {
                x_name: x_name(grid.mode()),
                flag: a.kind.flag(),
            });
        }
    }
    if points > MAX_PLOT_POINTS as u64 {
        return Err(RenderError::TooManyPoints {
            max: MAX_PLOT_POINTS,
            points,
        });
    }
    Ok(())
}

fn x_name(mode: SpeedMode) -> &'static str {
    match mode {
        SpeedMode::Water => "V_r",
        SpeedMode::Ground { .. } => "V_f1",
    }
}

fn fmt_num(v: f64) -> String {
    // Axis values are rounded to their decimals: the shortest form reads well.
    let s = zmij::Buffer::new().format(v).to_string();
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// Palette slot for the i-th |gamma|: grey (slot 6) is kept for "infeasible".
fn colour(i: usize) -> usize {
    let i = i % 7;
    if i >= 6 { i + 1 } else { i }
}

/// Builds the figure of a sweep from its points (in any order).
pub fn sweep_figure(grid: &Grid, points: &[PlotPoint]) -> Figure {
    let mode = grid.mode();
    let values = |k: AxisKind| grid.axis(k).map(|a| a.values.clone()).unwrap_or_default();
    let (depths, gammas) = (values(AxisKind::Depth), values(AxisKind::Gamma));
    let (title, x_label) = match mode {
        SpeedMode::Water => (
            format!(
                "{}: energy per cycle vs speed through the water (cf. paper Figure 8)",
                grid.vehicles().join(", ")
            ),
            "V_r, speed through the water (m/s)".to_string(),
        ),
        SpeedMode::Ground { ground_speed_mps } => (
            format!(
                "{}: energy per cycle vs north current at V_i1 = {} m/s (cf. paper Figure 9)",
                grid.vehicles().join(", "),
                fmt_num(ground_speed_mps)
            ),
            "V_f1, north current (m/s)".to_string(),
        ),
    };
    let mut panels = Vec::new();
    for &z in &depths {
        let mut series = Vec::new();
        let mut any_hollow = false;
        for (gi, &g) in gammas.iter().enumerate() {
            let mut pts: Vec<&PlotPoint> = points
                .iter()
                .filter(|p| p.depth_m == z && p.gamma_deg == g)
                .collect();
            pts.sort_by(|a, b| a.x.total_cmp(&b.x));
            let c = colour(gi);
            let drawable = pts.iter().any(|p| p.energy_j.is_some());
            let label = if drawable {
                format!("|γ| = {}°", fmt_num(g))
            } else {
                let why = pts
                    .iter()
                    .find_map(|p| p.first_limit)
                    .map_or("no points", |l| l.name());
                format!("|γ| = {}°: no energy ({why})", fmt_num(g))
            };
            // Feasible points on a line; infeasible ones break it.
            let line: Vec<(f64, f64)> = pts
                .iter()
                .map(|p| match (p.feasible, p.energy_j) {
                    (true, Some(e)) => (p.x, e / 1e3),
                    _ => (p.x, f64::NAN),
                })
                .collect();
            let hollow: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| !p.feasible)
                .filter_map(|p| p.energy_j.map(|e| (p.x, e / 1e3)))
                .collect();
            let feasible_any = line.iter().any(|p| p.1.is_finite());
            any_hollow |= !hollow.is_empty();
            series.push(Series {
                label: if feasible_any {
                    label.clone()
                } else {
                    String::new()
                },
                points: line,
                style: SeriesStyle::LinePoints,
                color: c,
            });
            series.push(Series {
                // Without a feasible point the hollow series carries the label.
                label: if feasible_any { String::new() } else { label },
                points: hollow,
                style: SeriesStyle::HollowPoints,
                color: c,
            });
        }
        if any_hollow {
            series.push(Series {
                label: "hollow: infeasible (limit broken)".into(),
                points: Vec::new(),
                style: SeriesStyle::HollowPoints,
                color: 6,
            });
        }
        panels.push(Panel {
            title: format!("z = {} m", fmt_num(z)),
            x_label: x_label.clone(),
            y_label: "energy per cycle (kJ)".into(),
            series,
            equal_aspect: false,
            y_down: false,
        });
    }
    Figure {
        title,
        columns: panels.len().clamp(1, 3),
        panel_px: (560, 400),
        shared_legend: true,
        panels,
    }
}

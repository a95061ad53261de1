//! The replay figure (`replay --plot`): measured, modelled and planned
//! energy per km of each leg along the deployment, the slide a pilot shows.

use super::plot::{Figure, Panel, Series, SeriesStyle};
use crate::logs::replay::Replay;

/// The figure of a replayed deployment of `vehicle`: one point per leg at
/// its middle (km made good from the first fix), kJ per km made good.
pub fn replay_figure(vehicle: &str, r: &Replay) -> Figure {
    let (mut measured, mut model, mut plan) = (Vec::new(), Vec::new(), Vec::new());
    let mut km = 0.0;
    let mut hi: f64 = 0.0;
    for l in &r.legs {
        let len_km = l.length_m / 1e3;
        let x = km + 0.5 * len_km;
        km += len_km;
        if !(len_km > 0.0) {
            continue;
        }
        let per_km = |j: f64| j / 1e3 / len_km;
        measured.push((x, per_km(l.measured_j)));
        model.push((x, per_km(l.model_j)));
        hi = hi.max(per_km(l.measured_j)).max(per_km(l.model_j));
        // A leg without a plan breaks the planned line.
        plan.push((x, l.plan_j().map_or(f64::NAN, per_km)));
        if let Some(p) = l.plan_j() {
            hi = hi.max(per_km(p));
        }
    }
    let subtitle = match r.totals() {
        Some(t) => {
            let s = t.saving_pct();
            let verdict = if s >= 0.0 {
                format!("the plan saves {s:.1} % of the model's energy")
            } else {
                format!("the plan costs {:.1} % more", -s)
            };
            format!(
                "{} legs, {:.1} km: {verdict} ({}; model MAPE {:.1} %)",
                t.legs,
                t.length_m / 1e3,
                if t.saving_shown() {
                    "shown"
                } else {
                    "not shown"
                },
                t.model_mape_pct,
            )
        }
        None => "no leg could be planned".into(),
    };
    Figure {
        title: format!("{vehicle}: energy per km made good"),
        columns: 1,
        panel_px: (960, 560),
        // Beside the plot, so the legend never hides a leg's points.
        shared_legend: true,
        panels: vec![Panel {
            title: subtitle,
            x_label: "distance made good from the first fix (km)".into(),
            y_label: "energy per km made good (kJ/km)".into(),
            series: vec![
                Series {
                    label: "measured (battery counters)".into(),
                    points: measured,
                    style: SeriesStyle::LinePoints,
                    color: 0,
                },
                Series {
                    label: "model, the pilot's settings".into(),
                    points: model,
                    style: SeriesStyle::LinePoints,
                    color: 1,
                },
                Series {
                    label: "plan, same leg and envelope".into(),
                    points: plan,
                    style: SeriesStyle::LinePoints,
                    color: 2,
                },
                // The axis from 0, with a little room above the highest point.
                Series {
                    label: String::new(),
                    points: vec![(0.0, 0.0), (km, 1.05 * hi)],
                    style: SeriesStyle::Room,
                    color: 0,
                },
            ],
            equal_aspect: false,
            y_down: false,
        }],
    }
}

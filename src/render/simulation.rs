//! The figure of `simulate`: depth, speed and pitch against time.

use std::path::Path;

use super::plot::{Figure, Panel, Series, SeriesStyle, draw};
use crate::io::IoError;
use crate::model::dynamics::Simulation;

/// Draws depth, speed and pitch against time (one panel each).
pub fn plot(sim: &Simulation, title: &str, path: &Path) -> Result<(), IoError> {
    draw(&figure(sim, title), path)
}

/// The figure [`plot`] draws.
pub fn figure(sim: &Simulation, title: &str) -> Figure {
    let series = |f: &dyn Fn(&crate::model::dynamics::SimSample) -> f64, label: &str| {
        let mut points = Vec::with_capacity(sim.samples.len() + sim.cycles.len());
        for (i, s) in sim.samples.iter().enumerate() {
            // The surface time between cycles is not flown: break the line.
            if i > 0 && sim.samples[i - 1].cycle != s.cycle {
                points.push((s.time_s / 60.0, f64::NAN));
            }
            points.push((s.time_s / 60.0, f(s)));
        }
        Series {
            label: label.to_string(),
            points,
            style: SeriesStyle::Line,
            color: 0,
        }
    };
    let panel = |title: &str, y: &str, s: Series| Panel {
        title: title.into(),
        x_label: "time (min)".into(),
        y_label: y.into(),
        series: vec![s],
        equal_aspect: false,
        y_down: false,
    };
    Figure {
        title: title.into(),
        columns: 1,
        panel_px: (900, 300),
        shared_legend: false,
        panels: vec![
            Panel {
                y_down: true,
                ..panel("Depth", "depth (m)", series(&|s| s.state[2], ""))
            },
            panel(
                "Speed through the water",
                "V_r (m/s)",
                series(&|s| s.flow.speed_mps, ""),
            ),
            panel(
                "Pitch",
                "pitch (deg)",
                series(&|s| s.state[4].to_degrees(), ""),
            ),
        ],
    }
}

//! `glider-plan dac`: each dive's depth-averaged current (Eqs. 81-87).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::dive_logs::{LogArgs, angle_line, skipped_lines};
use super::{CliError, print_stdout};
use crate::io::load_vehicle;
use crate::io::write::Outputs;
use crate::logs::dac::rms_difference_mps;
use crate::logs::geo::displacement_m;
use crate::render::plot::{Figure, Panel, Series, SeriesStyle, check_figure_path, draw_bytes};

/// Flags of `dac`.
#[derive(Debug, Clone, Args)]
pub struct DacArgs {
    /// The logs.
    #[command(flatten)]
    pub logs: LogArgs,
    /// Vehicle whose steady-glide relation turns pitch into gliding angle
    /// (built-in name or file), for logs without gliding angles.
    #[arg(long, value_name = "NAME|PATH")]
    pub vehicle: Option<String>,
    /// Write the table as CSV.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw the DAC vectors along the track (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Quiet: no summary on stdout, no "wrote" line (errors and warnings
    /// still go to stderr).
    #[arg(long, short)]
    pub quiet: bool,
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_default()
}

/// Runs `dac`.
pub fn run(a: &DacArgs) -> Result<(), CliError> {
    let mut outs = Outputs::new();
    super::declare_inputs(&mut outs, &a.logs.logs);
    if let Some(v) = &a.vehicle {
        outs.input(std::path::Path::new(v));
    }
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    let out_csv = outs.reserve_opt("--output", a.output.as_deref())?;
    let out_plot = outs.reserve_opt("--plot", a.plot.as_deref())?;
    let vehicle = match &a.vehicle {
        Some(v) => Some(load_vehicle(v, None)?),
        None => None,
    };
    let (est, skipped) = a.logs.estimate(vehicle.as_ref())?;
    let dacs: Vec<_> = est.iter().map(|e| e.dac.clone()).collect();
    let mut csv = String::from(
        "dive,start_time_s,end_time_s,duration_s,dr_north_m,dr_east_m,gps_north_m,gps_east_m,dac_north_mps,dac_east_mps,own_north_mps,own_east_mps,own_qc,diff_north_mps,diff_east_mps,glide_angle,gliding_fraction\n",
    );
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>5} {:>8} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>7} {:>8} {:>6}",
        "dive",
        "dur s",
        "DR N m",
        "DR E m",
        "GPS N m",
        "GPS E m",
        "DAC N",
        "DAC E",
        "own N",
        "own E",
        "|diff|",
        "angle",
        "glide%"
    );
    for e in &dacs {
        let d = e.difference();
        let _ = writeln!(
            csv,
            "{},{:.1},{:.1},{:.1},{:.2},{:.2},{:.2},{:.2},{:.5},{:.5},{},{},{},{},{},{},{:.3}",
            e.dive,
            e.start_time_s,
            e.end_time_s,
            e.duration_s(),
            e.dr_north_m,
            e.dr_east_m,
            e.gps_north_m,
            e.gps_east_m,
            e.dac.north_mps,
            e.dac.east_mps,
            opt(e.own.map(|o| o.north_mps)),
            opt(e.own.map(|o| o.east_mps)),
            e.own_qc.map(|q| q.to_string()).unwrap_or_default(),
            opt(d.map(|o| o.north_mps)),
            opt(d.map(|o| o.east_mps)),
            e.angle.label(),
            e.gliding_fraction
        );
        let dash = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            out,
            "{:>5} {:>8.0} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>8.3} {:>8.3} {:>8} {:>8} {:>7} {:>8} {:>6.1}",
            e.dive,
            e.duration_s(),
            e.dr_north_m,
            e.dr_east_m,
            e.gps_north_m,
            e.gps_east_m,
            e.dac.north_mps,
            e.dac.east_mps,
            dash(e.own.map(|o| o.north_mps)),
            dash(e.own.map(|o| o.east_mps)),
            dash(d.map(|o| o.north_mps.hypot(o.east_mps))),
            e.angle.label(),
            100.0 * e.gliding_fraction
        );
    }
    out.push_str(&skipped_lines(&skipped));
    out.push_str(&angle_line(&est));
    for e in dacs.iter().filter(|e| e.own.is_some() && !e.own_is_good()) {
        let _ = writeln!(
            out,
            "dive {}: the glider's own DAC is flagged (qc {}): not in the RMS",
            e.dive,
            e.own_qc.unwrap_or(0)
        );
    }
    let n_own = dacs.iter().filter(|e| e.own_is_good()).count();
    match rms_difference_mps(&dacs) {
        Some(r) => {
            let _ = writeln!(
                out,
                "{} dives; RMS difference to the glider's own DAC {r:.4} m/s over {n_own} dives",
                dacs.len()
            );
        }
        None => {
            let _ = writeln!(
                out,
                "{} dives; the logs carry no DAC of the glider's own",
                dacs.len()
            );
        }
    }
    if let Some(id) = out_csv {
        outs.put(id, csv.as_bytes())?;
    }
    if let (Some(id), Some(p)) = (out_plot, &a.plot) {
        outs.put(id, &draw_bytes(&figure(&est), p)?)?;
    }
    outs.commit()?;
    if !a.quiet {
        print_stdout(&out)?;
    }
    super::say_wrote(a.quiet, &[&a.output, &a.plot]);
    Ok(())
}

fn figure(est: &[super::dive_logs::Estimated]) -> Figure {
    let origin = est[0].dive.start_fix;
    let km = |f: &crate::logs::Fix| {
        let (n, e) = displacement_m(&origin, f);
        (e / 1000.0, n / 1000.0)
    };
    let mut track = Vec::new();
    let mut arrows = Vec::new();
    let mut own = Vec::new();
    // 0.1 m/s draws as 1 km.
    let scale = 10.0;
    for e in est {
        let (a, b) = (km(&e.dive.start_fix), km(&e.dive.end_fix));
        track.extend([a, b, (f64::NAN, f64::NAN)]);
        let m = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        let d = e.dac.dac;
        arrows.extend([
            m,
            (m.0 + scale * d.east_mps, m.1 + scale * d.north_mps),
            (f64::NAN, f64::NAN),
        ]);
        if let Some(o) = e.dac.own {
            own.extend([
                m,
                (m.0 + scale * o.east_mps, m.1 + scale * o.north_mps),
                (f64::NAN, f64::NAN),
            ]);
        }
    }
    let mut series = vec![
        Series {
            label: "track (fix to fix)".into(),
            points: track,
            style: SeriesStyle::LinePoints,
            color: 6,
        },
        Series {
            label: "DAC, Eqs. 81-87 (0.1 m/s = 1 km)".into(),
            points: arrows,
            style: SeriesStyle::Arrows,
            color: 0,
        },
    ];
    if !own.is_empty() {
        series.push(Series {
            label: "glider's own DAC".into(),
            points: own,
            style: SeriesStyle::Arrows,
            color: 1,
        });
    }
    let by_dive = |f: &dyn Fn(&crate::logs::DacEstimate) -> Option<f64>| -> Vec<(f64, f64)> {
        est.iter()
            .filter_map(|e| f(&e.dac).map(|v| (e.dive.id as f64, v)))
            .collect()
    };
    let comp = Panel {
        title: "DAC by dive".into(),
        x_label: "dive".into(),
        y_label: "current (m/s)".into(),
        series: vec![
            Series {
                label: "north".into(),
                points: by_dive(&|e| Some(e.dac.north_mps)),
                style: SeriesStyle::LinePoints,
                color: 0,
            },
            Series {
                label: "east".into(),
                points: by_dive(&|e| Some(e.dac.east_mps)),
                style: SeriesStyle::LinePoints,
                color: 2,
            },
            Series {
                label: "own north".into(),
                points: by_dive(&|e| e.own.map(|o| o.north_mps)),
                style: SeriesStyle::HollowPoints,
                color: 1,
            },
            Series {
                label: "own east".into(),
                points: by_dive(&|e| e.own.map(|o| o.east_mps)),
                style: SeriesStyle::HollowPoints,
                color: 4,
            },
        ],
        equal_aspect: false,
        y_down: false,
    };
    Figure {
        title: "Depth-averaged current".into(),
        columns: 2,
        panel_px: (640, 520),
        shared_legend: false,
        panels: vec![
            Panel {
                title: "DAC along the track".into(),
                x_label: "east (km)".into(),
                y_label: "north (km)".into(),
                series,
                // True aspect: the currents point the way they flow.
                equal_aspect: true,
                y_down: false,
            },
            comp,
        ],
    }
}

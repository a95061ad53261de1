//! `glider-plan validate`: modelled against measured energy, dive by dive,
//! with and without the DAC (Section 3.8).

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::dive_logs::{LogArgs, angle_line, extended, flown, skipped_lines};
use super::{CliError, print_stdout};
use crate::io::load_vehicle;
use crate::io::write::Outputs;
use crate::logs::calibrate::unknown_sensors;
use crate::logs::validate_dives;
use crate::model::Ecm;
use crate::render::plot::{Figure, Panel, Series, SeriesStyle, check_figure_path, draw_bytes};

/// Flags of `validate`.
#[derive(Debug, Clone, Args)]
pub struct ValidateArgs {
    /// The logs.
    #[command(flatten)]
    pub logs: LogArgs,
    /// The vehicle to model (built-in name or file).
    #[arg(long, value_name = "NAME|PATH")]
    pub vehicle: String,
    /// Write the per-dive table as CSV.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Plot measured against modelled energy (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Print the result as JSON (per dive, the MAPEs, how many dives were
    /// used of how many, and why each other one was skipped) instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Quiet: no summary on stdout, no "wrote" line (errors and warnings
    /// still go to stderr).
    #[arg(long, short)]
    pub quiet: bool,
    /// Research: `accounting` restores the behaviour before issue 20
    /// (dives past the density profile skipped however little past, and
    /// exit 0 however few dives are used); `calls` costs no call on a dive
    /// whose device records hold none (by default: its own surface period
    /// the records miss times the recorded calls' share of theirs, else the
    /// glider's mean recorded call); `call-gap` the mean recorded call on
    /// every such dive. Not for judging a vehicle.
    #[arg(long, value_name = "FIX")]
    pub without: Vec<String>,
}

/// Runs `validate`.
// Long because: the table, the CSV, the plot and the JSON report are all
// written from the one summary, in order, before the exit code is decided.
pub fn run(a: &ValidateArgs) -> Result<(), CliError> {
    let mut outs = Outputs::new();
    super::declare_inputs(&mut outs, &a.logs.logs);
    outs.input(std::path::Path::new(&a.vehicle));
    if let Some(p) = &a.plot {
        check_figure_path("--plot", p)?;
    }
    let out_csv = outs.reserve_opt("--output", a.output.as_deref())?;
    let out_plot = outs.reserve_opt("--plot", a.plot.as_deref())?;
    let lw = super::dive_logs::without_logs(&a.without, false)?;
    let old = lw.accounting;
    let vehicle = load_vehicle(&a.vehicle, None)?;
    let (mut est, skipped) = a.logs.estimate(Some(&vehicle))?;
    let mut calls_warning = String::new();
    let (calls, _) = super::dive_logs::unrecorded_calls(&mut est, lw, &mut calls_warning);
    let fl = flown(&est);
    let (modelled, reach) = if old {
        (vehicle.clone(), None)
    } else {
        extended(&vehicle, &fl)?
    };
    let ecm = Ecm::new(&modelled).map_err(|e| CliError::BadInput(format!("vehicle: {e}")))?;
    let pairs: Vec<_> = est.iter().map(|e| &e.dive).zip(fl).collect();
    let v = validate_dives(&ecm, &pairs);
    let mut csv = String::from(
        "dive,max_depth_m,cycles,measured_j,model_dac_j,error_dac_pct,model_no_dac_j,error_no_dac_pct\n",
    );
    let mut out = String::new();
    let _ = writeln!(out, "vehicle: {}", vehicle.name);
    let _ = writeln!(
        out,
        "{:>5} {:>8} {:>6} {:>12} {:>12} {:>8} {:>12} {:>8}",
        "dive", "depth m", "cycles", "measured kJ", "DAC kJ", "err %", "no-DAC kJ", "err %"
    );
    for d in &v.dives {
        let _ = writeln!(
            csv,
            "{},{:.1},{},{:.1},{:.1},{:.2},{:.1},{:.2}",
            d.dive,
            d.max_depth_m,
            d.cycles,
            d.measured_j,
            d.model_water_j,
            d.error_water_pct(),
            d.model_ground_j,
            d.error_ground_pct()
        );
        let _ = writeln!(
            out,
            "{:>5} {:>8.1} {:>6} {:>12.2} {:>12.2} {:>+8.1} {:>12.2} {:>+8.1}",
            d.dive,
            d.max_depth_m,
            d.cycles,
            d.measured_j / 1e3,
            d.model_water_j / 1e3,
            d.error_water_pct(),
            d.model_ground_j / 1e3,
            d.error_ground_pct(),
        );
    }
    out.push_str(&skipped_lines(&skipped));
    out.push_str(&angle_line(&est));
    if let Some(w) = &reach {
        let _ = writeln!(out, "warning: {w}");
    }
    out.push_str(&calls_warning);
    for (id, why) in &v.skipped {
        let _ = writeln!(out, "dive {id}: not validated: {why}");
    }
    let unknown = unknown_sensors(&vehicle, est.iter().map(|e| &e.dive));
    if !unknown.is_empty() {
        let _ = writeln!(
            out,
            "warning: the logs record sensors {} does not know: {} (their energy is measured, not modelled; add them to the vehicle's `sensors`)",
            vehicle.name,
            unknown.join(", ")
        );
    }
    // Every dive read is used or skipped with its reason.
    let mut skips: Vec<(u32, String)> = skipped
        .iter()
        .map(|s| (s.dive, s.reason.clone()))
        .chain(v.skipped.iter().map(|(id, why)| (*id, why.to_string())))
        .collect();
    skips.sort_by_key(|s| s.0);
    let total = v.dives.len() + skips.len();
    if a.json {
        out = json_report(&vehicle.name, &v, &skips, reach.as_deref(), calls)?;
    }
    if v.dives.is_empty() {
        print_stdout(&out)?;
        return Err(CliError::BadInput(
            "no dive has both a measured energy and a modelled one".into(),
        ));
    }
    if !a.json {
        let _ = writeln!(
            out,
            "{} dives; MAPE with DAC {:.2} %, without DAC {:.2} % (used {} of {} dives)",
            v.dives.len(),
            v.mape_water_pct(),
            v.mape_ground_pct(),
            v.dives.len(),
            total
        );
    }
    if let Some(id) = out_csv {
        outs.put(id, csv.as_bytes())?;
    }
    if let (Some(id), Some(p)) = (out_plot, &a.plot) {
        let pts = |f: &dyn Fn(&crate::logs::DiveValidation) -> f64| -> Vec<(f64, f64)> {
            v.dives
                .iter()
                .map(|d| (d.measured_j / 1e3, f(d) / 1e3))
                .collect()
        };
        let hi = v
            .dives
            .iter()
            .map(|d| d.measured_j.max(d.model_water_j).max(d.model_ground_j) / 1e3)
            .fold(0.0, f64::max);
        let fig = Figure {
            title: format!("{}: measured and modelled energy per dive", vehicle.name),
            columns: 1,
            panel_px: (720, 540),
            shared_legend: true,
            panels: vec![Panel {
                title: format!(
                    "MAPE with DAC {:.1} %, without {:.1} %",
                    v.mape_water_pct(),
                    v.mape_ground_pct()
                ),
                x_label: "measured (kJ)".into(),
                y_label: "modelled (kJ)".into(),
                series: vec![
                    Series {
                        label: "model = measured".into(),
                        points: vec![(0.0, 0.0), (hi, hi)],
                        style: SeriesStyle::Line,
                        color: 6,
                    },
                    Series {
                        label: "with DAC (V_r through the water)".into(),
                        points: pts(&|d| d.model_water_j),
                        style: SeriesStyle::Points,
                        color: 0,
                    },
                    Series {
                        label: "without DAC (ground speed)".into(),
                        points: pts(&|d| d.model_ground_j),
                        style: SeriesStyle::HollowPoints,
                        color: 1,
                    },
                ],
                equal_aspect: false,
                y_down: false,
            }],
        };
        outs.put(id, &draw_bytes(&fig, p)?)?;
    }
    outs.commit()?;
    if !a.quiet {
        print_stdout(&out)?;
    }
    super::say_wrote(a.quiet, &[&a.output, &a.plot]);
    if 2 * v.dives.len() < total && !old {
        return Err(CliError::Infeasible(format!(
            "validated {} of {total} dives (fewer than half): the MAPE does not describe these logs",
            v.dives.len()
        )));
    }
    Ok(())
}

/// The `--json` report.
fn json_report(
    vehicle: &str,
    v: &crate::logs::ValidationSummary,
    skips: &[(u32, String)],
    extrapolated: Option<&str>,
    calls: serde_json::Value,
) -> Result<String, CliError> {
    let dives: Vec<_> = v
        .dives
        .iter()
        .map(|d| {
            let t = &d.model_water_terms;
            serde_json::json!({
                "dive": d.dive,
                "max_depth_m": d.max_depth_m,
                "cycles": d.cycles,
                "measured_j": d.measured_j,
                "model_dac_j": d.model_water_j,
                "error_dac_pct": d.error_water_pct(),
                "model_no_dac_j": d.model_ground_j,
                "error_no_dac_pct": d.error_ground_pct(),
                "model_dac_terms_j": {
                    "buoyancy": t.buoyancy,
                    "pitch": t.pitch,
                    "control": t.control,
                    "sensors": t.sensors,
                    "comms": t.comms,
                },
                // On a two-pack Seaglider the motors draw from the 24 V
                // pack, the rest from the 10 V one.
                "model_dac_motors_j": t.buoyancy + t.pitch,
                "model_dac_electronics_j": t.control + t.sensors + t.comms,
            })
        })
        .collect();
    let num = super::dive_logs::json_num;
    let doc = serde_json::json!({
        "vehicle": vehicle,
        "dives_used": v.dives.len(),
        "dives_read": v.dives.len() + skips.len(),
        "skipped": skips
            .iter()
            .map(|(d, r)| serde_json::json!({"dive": d, "reason": r}))
            .collect::<Vec<_>>(),
        "extrapolated": extrapolated,
        "calls_costed": calls,
        "mape_dac_pct": num(v.mape_water_pct()),
        "mape_no_dac_pct": num(v.mape_ground_pct()),
        "dives": dives,
    });
    serde_json::to_string_pretty(&doc)
        .map(|s| s + "\n")
        .map_err(|e| CliError::Output(e.to_string()))
}

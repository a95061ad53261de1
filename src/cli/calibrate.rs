//! `glider-plan calibrate`: fit a vehicle's energy coefficients to its logs,
//! with hold-out validation, and write the fitted vehicle file.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::dive_logs::{LogArgs, angle_line, extended, flown, logs_error, skipped_lines};
use super::{CliError, print_stdout};
use crate::io::load_vehicle;
use crate::io::write::Outputs;
use crate::logs::calibrate::{FitDive, FitSource};
use crate::logs::{CalibrationOptions, CalibrationReport, calibrate};

/// Flags of `calibrate`.
#[derive(Debug, Clone, Args)]
pub struct CalibrateArgs {
    /// The logs.
    #[command(flatten)]
    pub logs: LogArgs,
    /// The starting vehicle (built-in name or file).
    #[arg(long, value_name = "NAME|PATH")]
    pub vehicle: String,
    /// Where to write the fitted vehicle file.
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
    /// Bounds for a coefficient by its JSON path, e.g.
    /// `power.control_power_w=0.05:2` (repeatable; tightens powers >= 0).
    #[arg(long, value_name = "PATH=LO:HI")]
    pub bound: Vec<String>,
    /// Weight of the pull toward the starting vehicle in the totals fit.
    #[arg(
        long,
        value_name = "W",
        default_value_t = 0.01,
        allow_negative_numbers = true
    )]
    pub prior_weight: f64,
    /// Hold-out folds (dive k is held out in fold k mod N); 0 = leave one out.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub folds: usize,
    /// Fit to per-dive totals only, ignoring per-device records.
    #[arg(long)]
    pub no_devices: bool,
    /// Chronological hold-out: fit on the first N dives (in time) and
    /// report the MAPE on the rest (instead of leave-one-out or --folds);
    /// the vehicle written is that fit.
    #[arg(long, value_name = "N", conflicts_with = "folds")]
    pub train_dives: Option<usize>,
    /// Print the report as JSON (how many dives were used of how many and
    /// why each other one was skipped, each coefficient with its bounds and
    /// whether they bind, the hold-out) instead of the text.
    #[arg(long)]
    pub json: bool,
    /// Research: `accounting` (dives past the density profile skipped
    /// however little past, and a fit on however few dives) and `bands`
    /// (the fitted powers not held within 20 % of the device records:
    /// every control, comms and sensor power --bound does not set gets an
    /// open bound), restoring the behaviour before issue 20; `calls` (no
    /// call costed on a dive whose device records hold none); `call-gap`
    /// (the mean recorded call on every such dive, not one from its own
    /// surface period); `pump-deep` (the fitted pump table's last segment
    /// continued past its deepest row, not the pump's hydraulic work).
    #[arg(long, value_name = "FIX[,FIX]")]
    pub without: Vec<String>,
}

fn parse_bound(s: &str) -> Result<(String, f64, f64), CliError> {
    let bad = || {
        CliError::BadInput(format!(
            "--bound {s}: expected PATH=LO:HI, e.g. power.control_power_w=0:2"
        ))
    };
    let (path, range) = s.split_once('=').ok_or_else(bad)?;
    let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
    // An empty side is unbounded; a side that is given must be a number
    // (`nan` parses as a float but bounds nothing).
    let num = |x: &str, open: f64| -> Result<f64, CliError> {
        let x = x.trim();
        if x.is_empty() {
            return Ok(open);
        }
        match x.parse::<f64>() {
            Ok(v) if !v.is_nan() => Ok(v),
            _ => Err(CliError::BadInput(format!(
                "--bound {s}: `{x}` is not a bound (a number, or empty for none)"
            ))),
        }
    };
    Ok((
        path.trim().to_string(),
        num(lo, f64::NEG_INFINITY)?,
        num(hi, f64::INFINITY)?,
    ))
}

/// Runs `calibrate`.
// Long because: the accounting of every dive read, the report (text or
// JSON) and the written vehicle come from the one calibration, in order,
// before the exit code is decided.
pub fn run(a: &CalibrateArgs) -> Result<(), CliError> {
    let lw = super::dive_logs::without_logs(&a.without, true)?;
    let old = lw.accounting;
    let no_bands = crate::logs::own_vehicle::Without::parse(&a.without, |_| true)
        .is_ok_and(|w| w.has(crate::logs::own_vehicle::Fix::Bands));
    let start = load_vehicle(&a.vehicle, None)?;
    let mut outs = Outputs::new();
    super::declare_inputs(&mut outs, &a.logs.logs);
    outs.input(std::path::Path::new(&a.vehicle));
    let out_vehicle = outs.reserve("--output", &a.output)?;
    let mut bounds: Vec<(String, f64, f64)> = a
        .bound
        .iter()
        .map(|b| parse_bound(b))
        .collect::<Result<_, _>>()?;
    if no_bands {
        // The powers the device records would bound, open (the defaults,
        // >= 0, still hold) unless the user bounded them.
        let paths = [
            "power.control_power_w".to_string(),
            "power.comms_power_w".into(),
        ]
        .into_iter()
        .chain((0..start.sensors.len()).map(|i| format!("sensors[{i}].power_w")));
        for p in paths {
            if !bounds.iter().any(|b| b.0 == p) {
                bounds.push((p, f64::NEG_INFINITY, f64::INFINITY));
            }
        }
    }
    let mut opts = CalibrationOptions {
        bounds,
        prior_weight: a.prior_weight,
        folds: a.folds,
        use_devices: !a.no_devices,
        train_dives: a.train_dives,
        pump_deep: !lw.pump_deep,
    };
    let (mut est, skipped) = a.logs.estimate(Some(&start))?;
    let mut calls_warning = String::new();
    let (calls, call_w) = super::dive_logs::unrecorded_calls(&mut est, lw, &mut calls_warning);
    // Where the dives fitted on (the first --train-dives in time) record
    // no call, the calls costed on them are other dives' records: their
    // power is bounded by those records' band, as a recorded call's would be.
    let comms = "power.comms_power_w";
    let fitted_record_a_call = a.train_dives.is_none_or(|n| {
        let mut t: Vec<&crate::logs::Dive> = est
            .iter()
            .map(|e| &e.dive)
            .filter(|d| d.energy.is_some_and(|e| e.energy_j > 0.0))
            .collect();
        t.sort_by(|x, y| x.start_fix.time_s.total_cmp(&y.start_fix.time_s));
        t.iter().take(n).any(|d| {
            d.devices
                .as_ref()
                .is_some_and(|l| l.on_time_s(crate::logs::DeviceRole::Comms) > 0.0)
        })
    });
    if let Some(w) = call_w.filter(|w| w.is_finite() && *w > 0.0)
        && !fitted_record_a_call
        && !opts.bounds.iter().any(|b| b.0 == comms)
    {
        let band = crate::logs::calibrate::RECORD_POWER_BAND;
        opts.bounds
            .push((comms.to_string(), w * (1.0 - band), w * (1.0 + band)));
    }
    let fl = flown(&est);
    let (modelled, reach) = if old {
        (start.clone(), None)
    } else {
        extended(&start, &fl)?
    };
    let mut out = String::new();
    out.push_str(&skipped_lines(&skipped));
    out.push_str(&angle_line(&est));
    if let Some(w) = &reach {
        let _ = writeln!(out, "warning: {w}");
    }
    out.push_str(&calls_warning);
    // Every dive read is used or skipped with its reason.
    let mut skips: Vec<(u32, String)> =
        skipped.iter().map(|s| (s.dive, s.reason.clone())).collect();
    let mut dives = Vec::new();
    for (e, f) in est.iter().zip(fl) {
        match f {
            Ok(flown) => {
                let g = pitch_move_gammas(e);
                dives.push(FitDive {
                    dive: &e.dive,
                    flown,
                    pitch_move_gamma_deg: g,
                });
            }
            Err(why) => skips.push((e.dive.id, why.to_string())),
        }
    }
    let read = dives.len() + skips.len();
    let r = match calibrate(&modelled, &dives, &opts) {
        Ok(r) => r,
        Err(crate::logs::LogsError::NoData(m)) => {
            out.push_str(&skip_lines(&skips));
            print_stdout(&out)?;
            return Err(CliError::Infeasible(format!(
                "{m} (of {read} dives read): nothing written"
            )));
        }
        Err(e) => return Err(logs_error(e)),
    };
    let used = dives.len() - r.skipped.len();
    skips.extend(r.skipped.iter().map(|(id, why)| (*id, why.to_string())));
    skips.sort_by_key(|s| s.0);
    out.push_str(&skip_lines(&skips));
    let _ = writeln!(
        out,
        "used {used} of {read} dives ({} skipped, each with its reason)",
        skips.len()
    );
    out.push_str(&report_text(&start.name, &r));
    let report = || {
        json_report(
            &start.name,
            &r,
            used,
            read,
            &skips,
            reach.as_deref(),
            &calls,
        )
    };
    let too_few = 2 * used < read && !old;
    if !r.status.is_solved() || too_few {
        if a.json {
            out = report()?;
        }
        print_stdout(&out)?;
        return Err(CliError::Infeasible(if too_few {
            format!("calibrated on {used} of {read} dives (fewer than half): nothing written")
        } else {
            format!("calibration {}: nothing written", r.status)
        }));
    }
    for w in &r.warnings {
        let _ = writeln!(out, "warning: {w}");
    }
    let mut v = r.vehicle.clone();
    // The written vehicle keeps its own density profile: the extension
    // past it was for modelling these dives only.
    v.environment = start.environment.clone();
    // The fitted vehicle is the logs' glider, not the starting one.
    v.name = format!("{} (calibrated)", logs_name(&a.logs.logs));
    v.description = format!(
        "Starting vehicle: {}. {} Energy coefficients calibrated by glider-plan calibrate on dives {:?} of {} (held-out MAPE {:.2} %, {}).",
        start.name,
        v.description,
        r.dives,
        logs_name(&a.logs.logs),
        r.held_out_mape_pct,
        r.hold_out
    )
    .trim()
    .to_string();
    let json = serde_json::to_string_pretty(&v).map_err(|e| CliError::Output(e.to_string()))?;
    outs.put(out_vehicle, (json + "\n").as_bytes())?;
    outs.commit()?;
    if a.json {
        out = report()?;
    } else {
        let _ = writeln!(out, "wrote {}", a.output.display());
    }
    print_stdout(&out)?;
    Ok(())
}

/// One line per skipped dive.
fn skip_lines(skips: &[(u32, String)]) -> String {
    skips
        .iter()
        .map(|(id, why)| format!("dive {id}: not used: {why}\n"))
        .collect()
}

/// The fitted coefficients, the powers beside the records, the held-out
/// predictions and the MAPEs, as text.
fn report_text(start: &str, r: &CalibrationReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{start}: fitted on dives {:?}: {}", r.dives, r.status);
    let _ = writeln!(
        out,
        "  {:<40} {:>12} {:>12}  {:<15} {:<26} binds",
        "coefficient", "start", "fitted", "from", "bounds from"
    );
    for p in &r.params {
        let _ = writeln!(
            out,
            "  {:<40} {:>12.5e} {:>12.5e}  {:<15} {:<26} {}",
            p.path,
            p.prior,
            p.fitted,
            source_name(p.source),
            p.bound_source.to_string(),
            p.binds().unwrap_or("-")
        );
    }
    if !r.record_powers.is_empty() {
        let _ = writeln!(
            out,
            "  {:<40} {:>12} {:>12}",
            "power beside the device records", "fitted W", "records W"
        );
        for p in &r.record_powers {
            let _ = writeln!(
                out,
                "  {:<40} {:>12.4} {:>12.4}",
                p.path, p.fitted_w, p.records_w
            );
        }
    }
    let _ = writeln!(out, "  held out ({}):", r.hold_out);
    let _ = writeln!(
        out,
        "            {:>5} {:>12} {:>12} {:>12}",
        "dive", "measured kJ", "start kJ", "fitted kJ"
    );
    for h in &r.held_out {
        let _ = writeln!(
            out,
            "            {:>5} {:>12.2} {:>12.2} {:>12.2}",
            h.dive,
            h.measured_j / 1e3,
            h.prior_j / 1e3,
            h.predicted_j / 1e3
        );
    }
    let _ = writeln!(
        out,
        "MAPE: start vehicle {:.2} %, fitted (in sample) {:.2} %, fitted on held-out dives {:.2} % ({})",
        r.prior_mape_pct, r.fitted_mape_pct, r.held_out_mape_pct, r.held_out_status
    );
    out
}

fn source_name(s: FitSource) -> &'static str {
    match s {
        FitSource::Devices => "device records",
        FitSource::Totals => "dive totals",
    }
}

/// The `--json` report: the accounting, the coefficients with their
/// bounds and which bind, the powers beside the records, the hold-out.
fn json_report(
    start: &str,
    r: &CalibrationReport,
    used: usize,
    read: usize,
    skips: &[(u32, String)],
    extrapolated: Option<&str>,
    calls: &serde_json::Value,
) -> Result<String, CliError> {
    let num = super::dive_logs::json_num;
    let doc = serde_json::json!({
        "vehicle": start,
        "status": r.status.to_string(),
        "dives_read": read,
        "dives_used": used,
        "skipped": skips
            .iter()
            .map(|(d, why)| serde_json::json!({"dive": d, "reason": why}))
            .collect::<Vec<_>>(),
        "extrapolated": extrapolated,
        "calls_costed": calls,
        "fitted_on": r.dives,
        "hold_out": r.hold_out,
        "params": r.params.iter().map(|p| serde_json::json!({
            "path": p.path,
            "start": p.prior,
            "fitted": p.fitted,
            "from": source_name(p.source),
            "bounds": [num(p.bounds.0), num(p.bounds.1)],
            "bounds_from": p.bound_source.to_string(),
            "binds": p.binds(),
        })).collect::<Vec<_>>(),
        "record_powers": r.record_powers.iter().map(|p| serde_json::json!({
            "path": p.path,
            "fitted_w": p.fitted_w,
            "records_w": p.records_w,
        })).collect::<Vec<_>>(),
        "held_out": r.held_out.iter().map(|h| serde_json::json!({
            "dive": h.dive,
            "measured_j": h.measured_j,
            "start_j": h.prior_j,
            "fitted_j": h.predicted_j,
        })).collect::<Vec<_>>(),
        "mape_start_pct": num(r.prior_mape_pct),
        "mape_fitted_pct": num(r.fitted_mape_pct),
        "mape_held_out_pct": num(r.held_out_mape_pct),
        "warnings": r.warnings,
    });
    serde_json::to_string_pretty(&doc)
        .map(|s| s + "\n")
        .map_err(|e| CliError::Output(e.to_string()))
}

/// A name for the logs: the first path's file or folder name.
fn logs_name(paths: &[PathBuf]) -> String {
    paths
        .first()
        .and_then(|p| {
            let p = std::fs::canonicalize(p).unwrap_or_else(|_| p.clone());
            p.file_name().map(|n| n.to_string_lossy().into_owned())
        })
        .unwrap_or_else(|| "dive logs".into())
}

/// |gamma| at each pitch move of a dive, from the nearest gliding interval, degrees.
fn pitch_move_gammas(e: &super::dive_logs::Estimated) -> Vec<f64> {
    let Some(log) = &e.dive.devices else {
        return Vec::new();
    };
    let gliding: Vec<(f64, f64)> = e
        .dac
        .steps
        .iter()
        .filter_map(|s| {
            s.gamma_rad
                .map(|g| (0.5 * (s.t0_s + s.t1_s), g.abs().to_degrees()))
        })
        .collect();
    log.pitch_moves
        .iter()
        .map(|m| {
            gliding
                .iter()
                .min_by(|a, b| (a.0 - m.time_s).abs().total_cmp(&(b.0 - m.time_s).abs()))
                .map(|g| g.1)
                .unwrap_or(f64::NAN)
        })
        .collect()
}

//! Flags and loading shared by `dac`, `validate` and `calibrate`: which logs,
//! the magnetic variation, where gliding angles come from.

use std::path::PathBuf;

use clap::Args;

use super::{CliError, check_range};
use crate::io::logs::basestation::BasestationDac;
use crate::io::logs::{ReadOptions, read_logs};
use crate::logs::{
    DacEstimate, Dive, DiveSet, DiveSkip, FlownDive, GlideAngleSource, LogsError, Skipped,
    estimate_dac, flown_dive,
};
use crate::model::{GlideModel, Vehicle};

/// The logs to read and how to estimate each dive's DAC.
#[derive(Debug, Clone, Args)]
pub struct LogArgs {
    /// Dive logs: Seaglider .eng/.log files or folders, SG249 or Slocum CSVs,
    /// Slocum .dbd/.ebd (.sbd/.tbd, .mbd/.nbd) binary files, canonical
    /// samples + dives CSVs (docs/log-format.md).
    #[arg(required = true, value_name = "LOGS")]
    pub logs: Vec<PathBuf>,
    /// Magnetic variation, degrees east, added to magnetic headings
    /// (Seaglider .eng; overrides SG249's own `magnetic_variation`).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub magnetic_variation: Option<f64>,
    /// Fixed attack angle, degrees: |gliding angle| = |pitch| + this, used
    /// when the log has no gliding angle (instead of the vehicle's
    /// steady-glide relation).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub attack_angle: Option<f64>,
    /// Ignore gliding angles in the logs.
    #[arg(long)]
    pub ignore_log_angle: bool,
    /// Folder of Slocum sensor-list caches (`.cac`) for .dbd/.ebd files
    /// whose list is factored out; the data files' own folder is searched
    /// first.
    #[arg(long, value_name = "DIR")]
    pub cache_dir: Option<PathBuf>,
    /// Basestation NetCDF: take the basestation's hydrodynamic-model
    /// `glide_angle` as each record's gliding angle (records without one
    /// fall back to --vehicle or --attack-angle).
    #[arg(long)]
    pub basestation_glide_angle: bool,
    /// Basestation NetCDF: which of its DACs is the glider's own.
    #[arg(long, value_enum, default_value = "hydrodynamic")]
    pub basestation_dac: BasestationDacArg,
}

/// `--basestation-dac`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BasestationDacArg {
    /// `depth_avg_curr_north/east` (the hydrodynamic model).
    Hydrodynamic,
    /// `depth_avg_curr_north_gsm/east_gsm` (the glide-slope model).
    Gsm,
}

/// A dive with its DAC estimate.
pub struct Estimated {
    /// The dive.
    pub dive: Dive,
    /// Its DAC.
    pub dac: DacEstimate,
}

impl LogArgs {
    /// Reads the logs.
    pub fn read(&self) -> Result<DiveSet, CliError> {
        let mv = match self.magnetic_variation {
            Some(v) => Some(check_range("--magnetic-variation", v, -180.0, 180.0)?),
            None => None,
        };
        if let Some(d) = &self.cache_dir
            && !d.is_dir()
        {
            return Err(CliError::BadInput(format!(
                "--cache-dir {}: no such folder",
                d.display()
            )));
        }
        Ok(read_logs(
            &self.logs,
            &ReadOptions {
                magnetic_variation_deg: mv,
                cache_dir: self.cache_dir.clone(),
                basestation_glide_angle: self.basestation_glide_angle,
                basestation_dac: match self.basestation_dac {
                    BasestationDacArg::Hydrodynamic => BasestationDac::Hydrodynamic,
                    BasestationDacArg::Gsm => BasestationDac::GlideSlope,
                },
            },
        )?)
    }

    /// The angle source: `--attack-angle` when given, else the vehicle's relation.
    pub fn angle_source(&self, vehicle: Option<&Vehicle>) -> Result<GlideAngleSource, CliError> {
        let attack = match self.attack_angle {
            Some(a) => Some(check_range("--attack-angle", a, 0.0, 30.0)?),
            None => None,
        };
        let glide = match (attack, vehicle) {
            (None, Some(v)) => Some(
                GlideModel::new(v, None)
                    .map_err(|e| CliError::BadInput(format!("vehicle: {e}")))?,
            ),
            _ => None,
        };
        Ok(GlideAngleSource {
            vehicle: glide,
            attack_angle_deg: attack,
            ignore_log: self.ignore_log_angle,
        })
    }

    /// Reads the logs and estimates every dive's DAC; dives that cannot be
    /// estimated join the skipped list.
    pub fn estimate(
        &self,
        vehicle: Option<&Vehicle>,
    ) -> Result<(Vec<Estimated>, Vec<Skipped>), CliError> {
        let set = self.read()?;
        let src = self.angle_source(vehicle)?;
        let mut skipped = set.skipped;
        let mut out = Vec::new();
        for d in set.dives {
            match estimate_dac(&d, &src).map_err(logs_error)? {
                Ok(e) => out.push(Estimated { dive: d, dac: e }),
                Err(reason) => skipped.push(Skipped {
                    dive: d.id,
                    source: d.source.clone(),
                    reason: reason.to_string(),
                }),
            }
        }
        if out.is_empty() {
            return Err(CliError::BadInput(format!(
                "no usable dive in the logs{}",
                skipped
                    .iter()
                    .map(|s| format!("\n  {s}"))
                    .collect::<String>()
            )));
        }
        Ok((out, skipped))
    }
}

/// Each estimated dive as flown.
pub fn flown(est: &[Estimated]) -> Vec<Result<FlownDive, DiveSkip>> {
    est.iter().map(|e| flown_dive(&e.dive, &e.dac)).collect()
}

/// A logs-layer error as a CLI error (all are bad input).
pub fn logs_error(e: LogsError) -> CliError {
    CliError::BadInput(e.to_string())
}

/// Which gliding-angle source the dives used, as one report line.
pub fn angle_line(est: &[Estimated]) -> String {
    let mut labels: Vec<String> = Vec::new();
    for e in est {
        let l = match e.dac.angle {
            crate::logs::GlideAngleUsed::Log => "the log".to_string(),
            crate::logs::GlideAngleUsed::Vehicle => {
                "pitch through the vehicle's steady-glide relation (Eq. 63)".to_string()
            }
            crate::logs::GlideAngleUsed::FixedAttack(a) => {
                format!("pitch and a fixed attack angle of {a} deg")
            }
        };
        if !labels.contains(&l) {
            labels.push(l);
        }
    }
    format!("gliding angle from {}\n", labels.join("; "))
}

/// The skipped dives as report lines.
pub fn skipped_lines(skipped: &[Skipped]) -> String {
    skipped.iter().map(|s| format!("{s}\n")).collect()
}

/// The vehicle to model the flown dives with: `v`, or `v` continued a few
/// metres past its density range or rating for the dives just past them,
/// with the warning saying so ([`crate::logs::validate::extend_to_dives`]).
pub fn extended(
    v: &Vehicle,
    fl: &[Result<FlownDive, DiveSkip>],
) -> Result<(Vehicle, Option<String>), CliError> {
    let ok: Vec<&FlownDive> = fl.iter().filter_map(|f| f.as_ref().ok()).collect();
    crate::logs::validate::extend_to_dives(v, &ok)
        .map_err(|e| CliError::BadInput(format!("vehicle: {e}")))
}

/// The `--without` of `validate` and `calibrate` that turns off how the
/// dives are read and costed.
#[derive(Debug, Clone, Copy, Default)]
pub struct LogsWithout {
    /// `accounting`: dives past the profile skipped, exit 0 however few used.
    pub accounting: bool,
    /// `calls`: no call costed where the records hold none.
    pub calls: bool,
    /// `call-gap`: the mean recorded call on every such dive.
    pub call_gap: bool,
    /// `pump-deep` (`calibrate`): the fitted table's last segment continued.
    pub pump_deep: bool,
}

/// The `--without` of `validate` (`calibrate` false) or `calibrate`
/// (which also takes `bands` and `pump-deep`); an unknown name is bad input.
pub fn without_logs(values: &[String], calibrate: bool) -> Result<LogsWithout, CliError> {
    use crate::logs::own_vehicle::{Fix, Without};
    let w = Without::parse(values, |f| {
        matches!(f, Fix::Accounting | Fix::Calls | Fix::CallGap)
            || (calibrate && matches!(f, Fix::Bands | Fix::PumpDeep))
    })
    .map_err(|e| CliError::BadInput(format!("--without: {e}")))?;
    Ok(LogsWithout {
        accounting: w.has(Fix::Accounting),
        calls: w.has(Fix::Calls),
        call_gap: w.has(Fix::CallGap),
        pump_deep: w.has(Fix::PumpDeep),
    })
}

/// Costs the calls the dives' records miss (unless `w.calls`; from each
/// dive's own surface period unless `w.call_gap`), the warning added to
/// `out`; what was costed, for `--json`, and the calls' power in their
/// records, W.
pub fn unrecorded_calls(
    est: &mut [Estimated],
    w: LogsWithout,
    out: &mut String,
) -> (serde_json::Value, Option<f64>) {
    use crate::logs::validate::{CallRule, cost_unrecorded_calls};
    let rule = if w.call_gap {
        CallRule::MeanCall
    } else {
        CallRule::SurfaceGap
    };
    let c = if w.calls {
        None
    } else {
        cost_unrecorded_calls(est.iter_mut().map(|e| &mut e.dive), rule)
    };
    match c {
        Some(c) => {
            out.push_str(&format!("warning: {}\n", c.warning()));
            let per: Vec<serde_json::Value> = c
                .costed
                .iter()
                .map(|k| {
                    serde_json::json!({
                        "dive": k.dive,
                        "call_s": k.call_s,
                        "source": if k.gap_s.is_some() { "surface_gap" } else { "mean_call" },
                        "gap_s": k.gap_s,
                    })
                })
                .collect();
            (
                serde_json::json!({"dives": c.dives(), "call_s": c.call_s, "call_share": c.call_share, "per_dive": per, "from_dives": c.from_dives, "power_w": c.power_w}),
                Some(c.power_w),
            )
        }
        None => (serde_json::Value::Null, None),
    }
}

/// A number for a JSON report: `null` where it is not finite (a MAPE over
/// no dive).
pub fn json_num(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

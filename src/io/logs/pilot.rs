//! The pilot's parameters of a Seaglider dive (`$SPEED_LIMITS`, `$T_DIVE`,
//! ...) read from its `.log` or basestation `.nc` (`log_*`), for
//! [`crate::logs::envelope`].

use std::path::Path;

use super::seaglider::LogFile;
use crate::io::IoError;
use crate::logs::envelope::{PilotParams, cap_ballast_at_max_buoy, seaglider_envelope};
use crate::model::Vehicle;

/// The parameters of the `.log` lines (or `.nc` `log_*` variables) `lf` holds.
pub(crate) fn pilot_params(lf: &LogFile) -> Result<PilotParams, IoError> {
    let pair = match lf.get("SPEED_LIMITS") {
        Some(e) => {
            let n: Vec<f64> = e.2.iter().filter_map(|s| s.parse().ok()).collect();
            match n[..] {
                [a, b] if a.is_finite() && b.is_finite() && a > 0.0 && a <= b => Some([a, b]),
                _ => {
                    return Err(super::csv::bad(
                        &lf.file,
                        e.0,
                        "$SPEED_LIMITS",
                        format!("needs min,max in m/s, got {}", e.2.join(",")),
                    ));
                }
            }
        }
        None => None,
    };
    let pitch = match (
        lf.scalar("PITCH_MIN")?,
        lf.scalar("PITCH_MAX")?,
        lf.scalar("C_PITCH")?,
        lf.scalar("PITCH_CNV")?,
    ) {
        (Some(a), Some(b), Some(c), Some(k)) => Some(([a, b, c], k)),
        _ => None,
    };
    Ok(PilotParams {
        speed_limits_mps: pair,
        glide_slope_deg: lf.scalar("GLIDE_SLOPE")?,
        max_buoy_cc: lf.scalar("MAX_BUOY")?,
        t_dive_min: lf.scalar("T_DIVE")?,
        t_mission_min: lf.scalar("T_MISSION")?,
        d_tgt_m: lf.scalar("D_TGT")?,
        d_abort_m: lf.scalar("D_ABORT")?,
        pitch_ad: pitch,
        pitch_gain_deg_per_cm: lf.scalar("PITCH_GAIN")?,
        roll_deg: lf.scalar("ROLL_DEG")?,
        capacity_ah: [lf.scalar("AH0_24V")?, lf.scalar("AH0_10V")?],
        min_volts: [lf.scalar("MINV_24V")?, lf.scalar("MINV_10V")?],
    })
}

/// Reads the pilot's parameters of the dive at `path` (a `.log`, or a
/// `.nc` whose `log_*` variables hold them).
pub fn read_pilot_params(path: &Path) -> Result<PilotParams, IoError> {
    let is_nc = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("nc"));
    let lf = if is_nc {
        super::basestation::log_lines(path)?
    } else {
        let log = path.with_extension("log");
        LogFile::parse(&super::csv::read_text(&log)?, &log.display().to_string())
    };
    pilot_params(&lf)
}

/// Fills `v.envelope` from the dive log at `path` and caps its ballast at
/// `$MAX_BUOY` (counted from `$C_VBD`; `neutral_cc`, the neutral point's
/// `vbdCC` measured on the dives, added); each value's source goes to `notes`. A parameter out of
/// its physical range is an error naming the log and the parameter.
pub fn envelope_from_log(
    v: &mut Vehicle,
    path: &Path,
    rho_kg_per_m3: f64,
    neutral_cc: Option<f64>,
    notes: &mut Vec<String>,
) -> Result<(), IoError> {
    let p = read_pilot_params(path)?;
    let file = path.display().to_string();
    let (e, n) = seaglider_envelope(&p, &v.envelope, &file);
    v.envelope = e;
    notes.extend(n);
    if let Some(cc) = p.max_buoy_cc
        && let Some(n) = cap_ballast_at_max_buoy(v, cc, rho_kg_per_m3, neutral_cc)
    {
        notes.push(n);
    }
    v.validate().map_err(|e| IoError::Invalid {
        file: file.clone(),
        line: 0,
        path: e.path().to_string(),
        message: format!("{} (from the pilot's parameters)", e.message()),
    })
}

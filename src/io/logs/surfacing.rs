//! The newest surfacings of a deployment, for re-planning at sea: each dive
//! of a Seaglider folder (basestation `.nc`, else the `.eng`/`.log` pair)
//! with its glider's id (`$ID`) and, per battery pack, the cumulative
//! amp-hours used (`$24V_AH`, `$10V_AH`) against the pack's capacity
//! (`$AH0_24V`, `$AH0_10V`), as the glider's own log states them.

use std::path::{Path, PathBuf};

use super::seaglider::LogFile;
use super::{ReadOptions, basestation, seaglider};
use crate::io::IoError;
use crate::logs::Dive;
pub use crate::logs::battery::PackCounter;

/// A dive as re-planning needs it: the dive, the file, the glider and the
/// packs' counters at its surfacing.
#[derive(Debug, Clone, PartialEq)]
pub struct Surfacing {
    /// The dive (its `end_fix` is the surfacing fix).
    pub dive: Dive,
    /// The file it was read from (the `.nc`, or the `.log`).
    pub file: PathBuf,
    /// The glider's serial number (`$ID`), when the log gives it.
    pub glider_id: Option<u32>,
    /// Per pack, its counter (empty when the log has none).
    pub packs: Vec<PackCounter>,
    /// A Slocum's name (its files' `full_filename` before the date) and
    /// segment; `None` for a Seaglider.
    pub slocum: Option<(Option<String>, String)>,
}

/// The packs of a Seaglider log: (counter line, capacity line, name).
const PACKS: [(&str, &str, &str); 2] = [("24V_AH", "AH0_24V", "24V"), ("10V_AH", "AH0_10V", "10V")];

/// Id and pack counters of a log's lines.
fn packs_of(lf: &LogFile) -> Result<(Option<u32>, Vec<PackCounter>), IoError> {
    let mut packs = Vec::new();
    for (counter, capacity, name) in PACKS {
        if let Some((volts, used_ah)) = lf.counter(counter)? {
            let cap = lf.scalar(capacity)?.filter(|c| *c > 0.0);
            if let Some(c) = cap
                && !(c <= super::csv::MAX_COUNTER_AH)
            {
                let line = lf.get(capacity).map_or(0, |e| e.0);
                return Err(super::csv::bad(
                    &lf.file,
                    line,
                    &format!("${capacity}"),
                    format!("{c} Ah is not a battery capacity"),
                ));
            }
            packs.push(PackCounter {
                pack: name.to_string(),
                volts,
                used_ah,
                capacity_ah: cap,
            });
        }
    }
    let id = lf
        .scalar("ID")?
        .filter(|v| *v >= 0.0 && v.fract() == 0.0 && *v <= u32::MAX as f64)
        .map(|v| v as u32);
    Ok((id, packs))
}

/// Every dive in `dir`, in dive order, and what the pilot should hear of
/// the files left out (a Slocum segment with no fix). A dive with a
/// basestation `.nc` is read from it, else from its `.eng`/`.log` pair; a
/// folder of Slocum binary logs gives one surfacing per segment
/// ([`slocum_surfacings`]). A folder with neither is an error naming it.
pub fn read_surfacings(
    dir: &Path,
    opts: &ReadOptions,
) -> Result<(Vec<Surfacing>, Vec<String>), IoError> {
    let has_slocum = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .any(|e| super::dbd::kind(&e.path()).is_some())
        })
        .unwrap_or(false);
    if has_slocum {
        let dirs: Vec<PathBuf> = opts.cache_dir.iter().cloned().collect();
        return slocum_surfacings(dir, &dirs);
    }
    let read_err = |source| IoError::Read {
        file: dir.display().to_string(),
        source,
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(read_err)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let ext = |p: &Path| {
        p.extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
    };
    let mut out: Vec<Surfacing> = Vec::new();
    for f in files.iter().filter(|f| ext(f).as_deref() == Some("nc")) {
        let raw = basestation::read_dive(f, opts)?;
        let (glider_id, packs) = packs_of(&basestation::log_lines(f)?)?;
        out.push(Surfacing {
            dive: raw.dive,
            file: f.clone(),
            glider_id,
            packs,
            slocum: None,
        });
    }
    let var = opts.magnetic_variation_deg.unwrap_or(0.0);
    for log in files.iter().filter(|f| ext(f).as_deref() == Some("log")) {
        let eng = log.with_extension("eng");
        if !eng.is_file() {
            continue;
        }
        let raw = seaglider::read_pair(&eng, log, var)?;
        if out.iter().any(|s| s.dive.id == raw.dive.id) {
            continue;
        }
        let lf = LogFile::parse(&super::csv::read_text(log)?, &log.display().to_string());
        let (glider_id, packs) = packs_of(&lf)?;
        out.push(Surfacing {
            dive: raw.dive,
            file: log.clone(),
            glider_id,
            packs,
            slocum: None,
        });
    }
    if out.is_empty() {
        return Err(IoError::NotFound(format!(
            "{}: no Seaglider dive (basestation .nc, or .eng with its .log) nor Slocum log (.dbd/.ebd, .sbd/.tbd) to re-plan from",
            dir.display()
        )));
    }
    out.sort_by_key(|s| s.dive.id);
    Ok((out, Vec::new()))
}

/// The name a Slocum's coulomb counter goes by as a pack.
pub const SLOCUM_PACK: &str = "coulomb";

/// One surfacing per segment of a Slocum's binary logs that has a valid
/// fix of its own: its last valid fix and time, the coulomb counter
/// (`m_coulomb_amphr_total`) against `f_coulomb_battery_capacity`, at the
/// last `m_battery`. A segment with a dive carries it (its `end_fix` the
/// segment's last valid fix); a surface-only one a dive of its fixes
/// alone. A segment with no valid fix gives no surfacing and a warning
/// naming its file (the re-plan starts from an older segment's fix); no
/// segment with a fix is an error naming the newest file.
pub fn slocum_surfacings(
    dir: &Path,
    cache_dirs: &[PathBuf],
) -> Result<(Vec<Surfacing>, Vec<String>), IoError> {
    use crate::logs::Dive;
    let segs = super::slocum_facts::read_slocum_surfacings(dir, cache_dirs)?;
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    for (k, s) in segs.iter().enumerate() {
        let Some((first, last)) = s.fixes else {
            warnings.push(format!(
                "{}: segment {} has no valid GPS fix (m_gps_status 0): skipped, no surfacing is taken from it",
                s.file.display(),
                s.segment
            ));
            continue;
        };
        let file = s.file.display().to_string();
        if let Some(c) = s.counter_ah
            && !(0.0..=super::csv::MAX_COUNTER_AH).contains(&c)
        {
            return Err(super::csv::bad(
                &file,
                0,
                "m_coulomb_amphr_total",
                format!("{c} Ah is not a counter reading"),
            ));
        }
        let mut dive = s.dive.clone().unwrap_or(Dive {
            id: k as u32,
            source: format!("{file} (surface only)"),
            samples: Vec::new(),
            start_fix: first,
            end_fix: last,
            energy: None,
            own_dac: None,
            own_dac_qc: None,
            first_fix_time_s: None,
            comms_time_s: 0.0,
            devices: None,
        });
        dive.end_fix = last;
        let packs = match (s.counter_ah, s.volts) {
            (Some(used_ah), Some(volts)) => vec![PackCounter {
                pack: SLOCUM_PACK.to_string(),
                volts,
                used_ah,
                capacity_ah: s
                    .capacity_ah
                    .filter(|c| *c > 0.0 && *c <= super::csv::MAX_COUNTER_AH),
            }],
            _ => Vec::new(),
        };
        out.push(Surfacing {
            dive,
            file: s.file.clone(),
            glider_id: None,
            packs,
            slocum: Some((s.glider.clone(), s.segment.clone())),
        });
    }
    if out.is_empty() {
        let newest = segs
            .last()
            .map(|s| s.file.display().to_string())
            .unwrap_or_else(|| dir.display().to_string());
        return Err(IoError::NotFound(format!(
            "{newest}: no valid GPS fix (m_gps_status 0) in any segment of {}: nothing to re-plan from",
            dir.display()
        )));
    }
    Ok((out, warnings))
}

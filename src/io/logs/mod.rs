//! Dive-log readers: Seaglider `.eng` + `.log` pairs, basestation per-dive
//! NetCDF files, the canonical CSV dive log (`docs/log-format.md`), the
//! column mappings of the SG249 basestation CSVs and the Slocum merged CSV
//! onto it, and the Slocum binary files (`dbd`). Every reader gives
//! [`crate::logs::Dive`]s; malformed files are errors with file and line, a
//! dive that cannot be used is skipped with its reason.

pub mod basestation;
pub mod calib_constants;
mod calib_sources;
pub mod canonical;
pub mod csv;
pub mod dbd;
pub mod pilot;
pub mod seaglider;
pub mod sg249;
pub mod slocum;
pub mod slocum_facts;
pub mod surfacing;

use std::path::{Path, PathBuf};

use crate::io::IoError;
use crate::logs::{DeviceRole, Dive, DiveSet, MeasuredEnergy, Skipped};

/// A cumulative battery counter reading at a surfacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Counter {
    /// Battery volts.
    pub volts: f64,
    /// Cumulative amp-hours.
    pub amp_hours: f64,
    /// A second battery's (volts, cumulative Ah), if any.
    pub second: Option<(f64, f64)>,
    /// Time of the reading, s since 1970.
    pub time_s: f64,
}

/// A dive as read (no measured energy yet) with its counter reading; the
/// counters are differenced between consecutive dives by [`assemble`].
#[derive(Debug, Clone, PartialEq)]
pub struct RawDive {
    /// The dive, `energy` still `None`.
    pub dive: Dive,
    /// Counter reading at this dive's surfacing.
    pub counter: Option<Counter>,
}

/// The role of a Seaglider device by its log name.
pub fn device_role(name: &str) -> DeviceRole {
    let n = name.to_ascii_lowercase();
    if n.starts_with("vbd_pump") {
        DeviceRole::Pump
    } else if n.starts_with("vbd_valve") {
        DeviceRole::Valve
    } else if n.starts_with("pitch") {
        DeviceRole::Pitch
    } else if n.starts_with("roll") {
        DeviceRole::Roll
    } else if n.starts_with("iridium") {
        DeviceRole::Comms
    } else {
        DeviceRole::Control
    }
}

/// Turns raw dives into dives: measured energy of dive n is the counters'
/// difference from dive n-1 (surfacing to surfacing) times the volts; a dive
/// without its predecessor has no measured energy (and says so when
/// validated).
pub fn assemble(mut raw: Vec<RawDive>) -> DiveSet {
    raw.sort_by_key(|d| d.dive.id);
    let mut out = DiveSet::default();
    let mut prev: Option<(u32, Option<Counter>)> = None;
    for RawDive { mut dive, counter } in raw {
        let before = prev
            .filter(|p| p.0.checked_add(1) == Some(dive.id))
            .and_then(|p| p.1);
        if let (Some(c), Some(p)) = (counter, before)
            && c.time_s > p.time_s
        {
            let mut j = (c.amp_hours - p.amp_hours) * c.volts * 3600.0;
            if let (Some((v, ah)), Some((_, pah))) = (c.second, p.second) {
                j += (ah - pah) * v * 3600.0;
            }
            dive.energy = Some(MeasuredEnergy {
                energy_j: j,
                span_s: c.time_s - p.time_s,
            });
        }
        prev = Some((dive.id, counter));
        out.dives.push(dive);
    }
    out
}

/// Options of the readers.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// Magnetic variation, degrees east, added to magnetic headings
    /// (Seaglider `.eng`; for SG249 and basestation NetCDF it overrides the
    /// file's own). Refused for logs whose headings are true already.
    pub magnetic_variation_deg: Option<f64>,
    /// A folder of Slocum sensor-list caches (`.cac`), searched after the
    /// data files' own folder.
    pub cache_dir: Option<PathBuf>,
    /// Take the basestation NetCDF's hydrodynamic-model `glide_angle` as
    /// each record's gliding angle.
    pub basestation_glide_angle: bool,
    /// Which basestation DAC is the glider's own.
    pub basestation_dac: basestation::BasestationDac,
}

/// What a log path holds.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Dataset {
    /// Seaglider `.eng` + `.log` pairs.
    Seaglider(Vec<(PathBuf, PathBuf)>),
    /// SG249-style basestation CSVs: eng, dives, optional gc.
    Sg249(PathBuf, PathBuf, Option<PathBuf>),
    /// Slocum merged CSV.
    Slocum(PathBuf),
    /// Slocum binary files (`.dbd`/`.ebd` and the like).
    SlocumRaw(Vec<PathBuf>),
    /// Canonical samples + dives CSVs, optional devices CSV.
    Canonical(PathBuf, PathBuf, Option<PathBuf>),
    /// Basestation per-dive NetCDF files.
    Basestation(Vec<PathBuf>),
}

impl Dataset {
    /// True when the format's headings are true headings already.
    fn headings_are_true(&self) -> bool {
        matches!(
            self,
            Dataset::Slocum(_) | Dataset::SlocumRaw(_) | Dataset::Canonical(..)
        )
    }
}

/// Sets a slot once; a second file for it is an error naming both.
fn once(slot: &mut Option<PathBuf>, f: &Path, what: &str) -> Result<(), IoError> {
    if let Some(prev) = slot {
        return Err(IoError::NotFound(format!(
            "two canonical {what} files: {} and {}; give one folder or file per data set",
            prev.display(),
            f.display()
        )));
    }
    *slot = Some(f.to_path_buf());
    Ok(())
}

/// What a file that no reader takes looks like, for the error.
fn looks_like(f: &Path, header: Option<&str>) -> String {
    let ext = f
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let kind = match ext.as_str() {
        "dbd" | "ebd" | "sbd" | "tbd" | "mbd" | "nbd" | "cac" => {
            "a Slocum binary log (decoded by the Slocum reader where this build has it)"
        }
        "nc" => "a NetCDF file",
        "m" => {
            "a MATLAB file (sg_calib_constants.m is read by `glider-plan vehicle from-seaglider`)"
        }
        "json" => "a JSON file (a mission or vehicle, not a dive log)",
        "csv" => "a CSV with none of the known column sets",
        _ => "no dive-log format glider-plan reads",
    };
    match header {
        Some(h) => format!(
            "{}: looks like {kind} (header `{}`); formats read: docs/log-format.md",
            f.display(),
            h.chars().take(80).collect::<String>()
        ),
        None => format!(
            "{}: looks like {kind}; formats read: docs/log-format.md",
            f.display()
        ),
    }
}

/// The first line of a file (only it is read: data files run to megabytes).
fn header_of(path: &Path) -> Result<String, IoError> {
    use std::io::BufRead;
    let err = |source| IoError::Read {
        file: path.display().to_string(),
        source,
    };
    let f = std::fs::File::open(path).map_err(err)?;
    let mut line = String::new();
    std::io::BufReader::new(f)
        .read_line(&mut line)
        .map_err(err)?;
    Ok(line.trim_end().to_string())
}

fn has(header: &str, col: &str) -> bool {
    header.split(',').any(|c| c.trim().trim_matches('"') == col)
}

fn sibling(path: &Path, from: &str, to: &str) -> Option<PathBuf> {
    let name = path.file_name()?.to_string_lossy().replace(from, to);
    let p = path.with_file_name(name);
    p.exists().then_some(p)
}

fn seaglider_pair(path: &Path) -> Result<(PathBuf, PathBuf), IoError> {
    let eng = path.with_extension("eng");
    let log = path.with_extension("log");
    for p in [&eng, &log] {
        if !p.exists() {
            return Err(IoError::NotFound(format!(
                "{}: a Seaglider dive needs both .eng and .log; {} is missing",
                path.display(),
                p.display()
            )));
        }
    }
    Ok((eng, log))
}

/// Works out what each path is (a folder is searched for known files; a
/// file given by name that no reader takes is an error saying what it looks
/// like).
fn classify(paths: &[PathBuf]) -> Result<Vec<Dataset>, IoError> {
    let mut sets: Vec<Dataset> = Vec::new();
    let mut pairs = Vec::new();
    let mut ncs = Vec::new();
    let (mut samples, mut dives, mut devices) = (None, None, None);
    // (file, given by name)
    let mut files = Vec::new();
    let mut slocum_raw = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut entries: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|source| IoError::Read {
                    file: p.display().to_string(),
                    source,
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|e| e.is_file())
                .collect();
            entries.sort();
            files.extend(entries.into_iter().map(|e| (e, false)));
        } else if p.exists() {
            files.push((p.clone(), true));
        } else {
            return Err(IoError::NotFound(format!(
                "{}: no such file or folder",
                p.display()
            )));
        }
    }
    let mut unknown = Vec::new();
    for (f, named) in &files {
        let ext = f
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            _ if dbd::kind(f).is_some() => slocum_raw.push(f.clone()),
            Some("eng") | Some("log") => {
                let pair = seaglider_pair(f)?;
                if !pairs.contains(&pair) {
                    pairs.push(pair);
                }
            }
            Some("nc") => ncs.push(f.clone()),
            Some("csv") => {
                let h = header_of(f)?;
                let h = h.trim_start_matches('\u{feff}');
                let d = if has(h, "m_depth") {
                    Some(Dataset::Slocum(f.clone()))
                } else if has(h, "heading_mag") && has(h, "elaps_t") {
                    let dv = sibling(f, "_eng.csv", "_dives.csv").ok_or_else(|| {
                        IoError::NotFound(format!(
                            "{}: no matching _dives.csv beside it",
                            f.display()
                        ))
                    })?;
                    Some(Dataset::Sg249(
                        f.clone(),
                        dv,
                        sibling(f, "_eng.csv", "_gc.csv"),
                    ))
                } else if has(h, "time_s") && has(h, "depth_m") {
                    once(&mut samples, f, "samples")?;
                    None
                } else if has(h, "start_time_s") {
                    once(&mut dives, f, "dives")?;
                    None
                } else if has(h, "device") && has(h, "role") {
                    once(&mut devices, f, "devices")?;
                    None
                } else {
                    // Companion files (SG249 dives, gc, units) of a known
                    // data set; by name, only those are accepted.
                    if *named && !has(h, "dive") {
                        unknown.push(looks_like(f, Some(h)));
                    }
                    None
                };
                if let Some(d) = d
                    && !sets.contains(&d)
                {
                    sets.push(d);
                }
            }
            _ if *named => unknown.push(looks_like(f, None)),
            _ => {}
        }
    }
    if let Some(u) = unknown.first() {
        return Err(IoError::NotFound(u.clone()));
    }
    if !pairs.is_empty() {
        sets.push(Dataset::Seaglider(pairs));
    }
    if !slocum_raw.is_empty() {
        sets.push(Dataset::SlocumRaw(slocum_raw));
    }
    if !ncs.is_empty() {
        sets.push(Dataset::Basestation(ncs));
    }
    match (samples, dives) {
        (Some(s), Some(d)) => sets.push(Dataset::Canonical(s, d, devices)),
        (Some(s), None) => {
            return Err(IoError::NotFound(format!(
                "{}: a canonical samples file needs its dives file (a CSV with `start_time_s`)",
                s.display()
            )));
        }
        (None, Some(d)) => {
            return Err(IoError::NotFound(format!(
                "{}: a canonical dives file needs its samples file (a CSV with `time_s`, `depth_m`)",
                d.display()
            )));
        }
        _ => {
            if let Some(d) = devices {
                return Err(IoError::NotFound(format!(
                    "{}: a canonical devices file needs its samples and dives files",
                    d.display()
                )));
            }
        }
    }
    if sets.is_empty() {
        let seen: Vec<String> = files
            .iter()
            .take(3)
            .map(|(f, _)| looks_like(f, None))
            .collect();
        return Err(IoError::NotFound(format!(
            "no dive logs found in {} (Seaglider .eng/.log or basestation .nc, SG249 or Slocum CSV, Slocum .dbd/.ebd, canonical samples + dives CSV: docs/log-format.md){}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            seen.iter().map(|s| format!("\n  {s}")).collect::<String>()
        )));
    }
    Ok(sets)
}

/// Header bytes read to identify a Slocum binary file (its ASCII header
/// is a few hundred bytes).
const SLOCUM_HEADER_BYTES: u64 = 16 * 1024;

/// Refuses two Slocum binary files that are one file under two names:
/// the header's `the8x3_filename` (the glider's own mission and segment
/// number), `filename_extension` and `fileopen_time` name a file uniquely,
/// so the same segment is counted once, as the Seaglider readers refuse a
/// dive read twice. A header that does not parse is left to the reader.
fn refuse_repeated_segments(files: &[PathBuf]) -> Result<(), IoError> {
    use std::io::Read;
    let mut seen: Vec<([String; 3], &PathBuf)> = Vec::new();
    for f in files {
        let mut bytes = Vec::new();
        let Ok(file) = std::fs::File::open(f) else {
            continue;
        };
        if file
            .take(SLOCUM_HEADER_BYTES)
            .read_to_end(&mut bytes)
            .is_err()
        {
            continue;
        }
        let Ok((h, _)) = dbd::parse_header(&bytes, &f.display().to_string()) else {
            continue;
        };
        let field = |k| h.get(k).unwrap_or_default().to_string();
        let key = [
            field("the8x3_filename"),
            field("filename_extension"),
            field("fileopen_time"),
        ];
        if key[0].is_empty() {
            continue;
        }
        if let Some((_, first)) = seen.iter().find(|(k, _)| *k == key) {
            return Err(IoError::NotFound(format!(
                "{} is {} again (the8x3_filename {}, {}, opened {}): the same segment is read twice; give each file once",
                f.display(),
                first.display(),
                key[0],
                key[1],
                key[2]
            )));
        }
        seen.push((key, f));
    }
    Ok(())
}

/// Reads every dive in `paths` (files or folders). The same dive read twice
/// (under two file names, or from two formats) is an error naming both.
pub fn read_logs(paths: &[PathBuf], opts: &ReadOptions) -> Result<DiveSet, IoError> {
    let mut out = DiveSet::default();
    for set in classify(paths)? {
        if opts.magnetic_variation_deg.is_some() && set.headings_are_true() {
            return Err(IoError::NotFound(format!(
                "--magnetic-variation: {} gives true headings already (the variation is not applied twice); leave the flag out for it",
                match &set {
                    Dataset::Slocum(f) | Dataset::Canonical(f, ..) => f.display().to_string(),
                    Dataset::SlocumRaw(files) => files
                        .first()
                        .map(|f| f.display().to_string())
                        .unwrap_or_default(),
                    _ => String::new(),
                }
            )));
        }
        let part = match set {
            Dataset::Seaglider(pairs) => {
                let var = opts.magnetic_variation_deg.unwrap_or(0.0);
                let mut raw = Vec::new();
                for (e, l) in &pairs {
                    raw.push(seaglider::read_pair(e, l, var)?);
                }
                assemble(raw)
            }
            Dataset::Basestation(files) => {
                let mut raw = Vec::new();
                for f in &files {
                    raw.push(basestation::read_dive(f, opts)?);
                }
                assemble(raw)
            }
            Dataset::Sg249(e, d, g) => sg249::read(&e, &d, g.as_deref(), opts)?,
            Dataset::Slocum(f) => slocum::read(&f)?,
            Dataset::SlocumRaw(files) => {
                refuse_repeated_segments(&files)?;
                let dirs: Vec<PathBuf> = opts.cache_dir.iter().cloned().collect();
                let (segs, skipped) = dbd::read_segments(&files, &dirs)?;
                let mut set = slocum::dives(&segs)?;
                set.skipped.extend(skipped);
                set
            }
            Dataset::Canonical(s, d, dev) => canonical::read(&s, &d, dev.as_deref())?,
        };
        out.extend(part);
    }
    if let Some(w) = out.dives.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(IoError::NotFound(format!(
            "dive {} is read twice: from {} and from {} (give each dive once)",
            w[0].id, w[0].source, w[1].source
        )));
    }
    // Skip reasons that apply to any reader: too few records.
    let (keep, short): (Vec<Dive>, Vec<Dive>) = std::mem::take(&mut out.dives)
        .into_iter()
        .partition(|d| d.samples.len() >= 2);
    out.dives = keep;
    out.skipped.extend(short.into_iter().map(|d| Skipped {
        dive: d.id,
        source: d.source,
        reason: format!("{} record(s): at least 2 are needed", d.samples.len()),
    }));
    Ok(out)
}

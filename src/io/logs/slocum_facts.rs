//! What `vehicle from-slocum` and a Slocum `replan` read from a Slocum's
//! binary logs (`.dbd`/`.ebd`, `.mbd`/`.nbd`, `.sbd`/`.tbd`): per flight
//! file the series [`crate::logs::slocum_vehicle::FIT_SENSORS`] carried
//! forward, the science sensors' update times, the envelope sensors, the
//! battery's capacity, the glider's and mission's names from the headers;
//! and per segment its last valid fix and counter for re-planning.

use std::path::{Path, PathBuf};

use super::dbd::{self, DbdError, DbdFile, SensorLists, merge_by_time, merged_values};
use crate::io::IoError;
use crate::logs::slocum_vehicle::glider_of_full_filename;
use crate::logs::slocum_vehicle::{FIT_SENSORS, INSTRUMENTS, Series, SlocumFacts};

fn not_found(message: String) -> IoError {
    IoError::NotFound(message)
}

/// The Slocum binary files in `paths` (folders searched; a file given by
/// name must be one), sorted. An error names a file that is not one (a
/// Seaglider `.nc` among them) or a folder without any.
pub fn slocum_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, IoError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|source| IoError::Read {
                    file: p.display().to_string(),
                    source,
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && dbd::kind(f).is_some())
                .collect();
            if found.is_empty() {
                return Err(not_found(format!(
                    "{}: no Slocum binary log (.dbd/.ebd, .mbd/.nbd, .sbd/.tbd) in this folder",
                    p.display()
                )));
            }
            out.append(&mut found);
        } else if !p.is_file() {
            return Err(not_found(format!(
                "{}: no such file or folder",
                p.display()
            )));
        } else if dbd::kind(p).is_some() {
            out.push(p.clone());
        } else {
            let nc = p.extension().is_some_and(|e| e.eq_ignore_ascii_case("nc"));
            return Err(not_found(format!(
                "{}: not a Slocum binary log (.dbd/.ebd, .mbd/.nbd, .sbd/.tbd){}",
                p.display(),
                if nc {
                    ": a NetCDF file (a Seaglider's is read by `vehicle from-seaglider --log`)"
                } else {
                    ""
                }
            )));
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// Every file decoded, in the order given; files whose factored sensor
/// list is inline in a file read later are read again at the end.
pub fn decode_all(files: &[PathBuf], cache_dirs: &[PathBuf]) -> Result<Vec<DbdFile>, IoError> {
    let mut lists = SensorLists::new(cache_dirs);
    let mut out: Vec<(usize, DbdFile)> = Vec::new();
    let mut later = Vec::new();
    for (k, f) in files.iter().enumerate() {
        match DbdFile::read_with(f, &mut lists) {
            Err(DbdError::MissingCache { .. }) => later.push(k),
            r => out.push((k, r?)),
        }
    }
    for k in later {
        out.push((k, DbdFile::read_with(&files[k], &mut lists)?));
    }
    out.sort_by_key(|(k, _)| *k);
    Ok(out.into_iter().map(|(_, d)| d).collect())
}

/// The (glider, mission) a file's header names.
fn names_of(d: &DbdFile) -> (Option<String>, String) {
    let g = d
        .header
        .get("full_filename")
        .and_then(glider_of_full_filename);
    let m = d.header.get("mission_name").unwrap_or("").to_string();
    (g, m)
}

/// A flight file's records with [`FIT_SENSORS`] carried forward.
pub fn series_of(d: &DbdFile, name: &str) -> Result<Series, IoError> {
    let merged = merge_by_time(&[d])?;
    let vals = merged_values(&[d], &merged, &FIT_SENSORS);
    let mut last = [f64::NAN; FIT_SENSORS.len()];
    let mut s = Series {
        name: name.to_string(),
        ..Series::default()
    };
    for (r, v) in merged.iter().zip(vals) {
        for (l, x) in last.iter_mut().zip(v) {
            if let Some(x) = x.filter(|x| x.is_finite()) {
                *l = x;
            }
        }
        s.t.push(r.time_s);
        s.v.push(last);
    }
    Ok(s)
}

/// Whether a sensor has a written value after a file's first record (which
/// holds the values from before the file was opened).
fn written(d: &DbdFile, name: &str) -> bool {
    d.columns(&[name]).iter().skip(1).any(|r| r[0].is_some())
}

/// Reads what a vehicle needs from Slocum binary logs. Every flight file
/// must carry the coulomb counter (`m_coulomb_amphr`); all files must be
/// of one glider.
pub fn read_slocum_facts(
    paths: &[PathBuf],
    cache_dirs: &[PathBuf],
) -> Result<SlocumFacts, IoError> {
    let files = slocum_files(paths)?;
    let decoded = decode_all(&files, cache_dirs)?;
    let mut facts = SlocumFacts {
        files: match paths {
            [one] => one.display().to_string(),
            _ => format!("{} files", files.len()),
        },
        ..SlocumFacts::default()
    };
    let mut first: Option<(String, &Path)> = None;
    for (d, path) in decoded.iter().zip(&files) {
        let (g, m) = names_of(d);
        if let Some(g) = g {
            match &first {
                Some((g0, p0)) if *g0 != g => {
                    return Err(not_found(format!(
                        "{}: a log of the glider `{g}`, where {} is of `{g0}`: give one glider's logs",
                        path.display(),
                        p0.display()
                    )));
                }
                Some(_) => {}
                None => {
                    facts.glider = g.clone();
                    first = Some((g, path));
                }
            }
        }
        if facts.mission.is_empty() {
            facts.mission = m;
        }
    }
    if facts.glider.is_empty() {
        facts.glider = files
            .first()
            .and_then(|f| f.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
    }
    for (d, path) in decoded.iter().zip(&files) {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if dbd::kind(path) == Some(true) {
            if !written(d, "m_coulomb_amphr") {
                return Err(not_found(format!(
                    "{}: no coulomb counter (m_coulomb_amphr is not written): the pump's energy and the hotel load need it",
                    path.display()
                )));
            }
            facts.series.push(series_of(d, &stem)?);
        } else {
            let time = if d.sensor_index("sci_m_present_time").is_some() {
                "sci_m_present_time"
            } else {
                "m_present_time"
            };
            for ins in &INSTRUMENTS {
                if d.sensor_index(ins.sensor).is_none() {
                    continue;
                }
                let times: Vec<f64> = d
                    .columns(&[time, ins.sensor])
                    .iter()
                    .skip(1)
                    .filter_map(|r| r[1].and(r[0]))
                    .filter(|t| t.is_finite())
                    .collect();
                match facts.science.iter_mut().find(|(n, _)| n == ins.sensor) {
                    Some((_, t)) => t.extend(times),
                    None => facts.science.push((ins.sensor.to_string(), times)),
                }
            }
        }
    }
    for (_, t) in &mut facts.science {
        t.sort_by(f64::total_cmp);
    }
    facts.series.sort_by(|a, b| {
        let t = |s: &Series| s.t.first().copied().unwrap_or(f64::INFINITY);
        t(a).total_cmp(&t(b))
    });
    let refs: Vec<&DbdFile> = decoded.iter().collect();
    facts.envelope = super::slocum::envelope_sensors(&refs);
    facts.battery_capacity_ah =
        last_value(&refs, "f_coulomb_battery_capacity").filter(|c| *c > 0.0);
    let battpos: Vec<f64> = facts
        .series
        .iter()
        .flat_map(|s| s.v.iter().map(|v| v[3]))
        .filter(|x| x.is_finite())
        .collect();
    facts.battpos_range_in = battpos
        .iter()
        .copied()
        .reduce(f64::min)
        .zip(battpos.iter().copied().reduce(f64::max));
    Ok(facts)
}

/// The last value written of a sensor over `files` (in order).
pub fn last_value(files: &[&DbdFile], name: &str) -> Option<f64> {
    files
        .iter()
        .rev()
        .find_map(|d| d.columns(&[name]).iter().rev().find_map(|r| r[0]))
        .filter(|v| v.is_finite())
}

/// A Slocum segment (one flight file) as re-planning needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct SlocumSurfacing {
    /// The segment's stem (`comet-2016-174-05-009`).
    pub segment: String,
    /// Its flight file.
    pub file: PathBuf,
    /// The glider's name (the header's `full_filename` before its date).
    pub glider: Option<String>,
    /// The dive, when the segment is one (`None` for a surface-only one).
    pub dive: Option<crate::logs::Dive>,
    /// Its first and last valid fix (`m_gps_status` 0, a position that is
    /// not the glider's 69696969 "no fix"; its first record, the values
    /// from before the file was opened, left out).
    pub fixes: Option<(crate::logs::Fix, crate::logs::Fix)>,
    /// The last `m_coulomb_amphr_total`, Ah.
    pub counter_ah: Option<f64>,
    /// The last `m_battery`, V.
    pub volts: Option<f64>,
    /// The last `f_coulomb_battery_capacity` (first record included: the
    /// glider writes it once), Ah.
    pub capacity_ah: Option<f64>,
}

/// Every flight segment of the Slocum binary logs in `dir`, in time order
/// (a science file's records merged in).
pub fn read_slocum_surfacings(
    dir: &Path,
    cache_dirs: &[PathBuf],
) -> Result<Vec<SlocumSurfacing>, IoError> {
    let files = slocum_files(&[dir.to_path_buf()])?;
    let decoded = decode_all(&files, cache_dirs)?;
    let by_path = |p: &Path| files.iter().position(|f| f == p).map(|k| &decoded[k]);
    let mut out: Vec<(f64, SlocumSurfacing, super::slocum::Segment)> = Vec::new();
    for pair in dbd::pair_files(&files) {
        let Some(fp) = &pair.flight else { continue };
        let Some(flight) = by_path(fp) else { continue };
        let science = pair.science.as_deref().and_then(by_path);
        let (t, seg) = dbd::segment_of(flight, science, &pair.stem)?;
        let valid: Vec<crate::logs::Fix> = seg
            .records
            .iter()
            .filter_map(|r| match (r.gps_lat_deg, r.gps_lon_deg, r.gps_status) {
                (Some(la), Some(lo), Some(0.0)) => Some(crate::logs::Fix {
                    time_s: r.time_s,
                    lat_deg: la,
                    lon_deg: lo,
                }),
                _ => None,
            })
            .collect();
        let last = |f: fn(&super::slocum::Record) -> Option<f64>| {
            seg.records
                .iter()
                .rev()
                .find_map(f)
                .filter(|v| v.is_finite())
        };
        let s = SlocumSurfacing {
            segment: pair.stem.clone(),
            file: fp.clone(),
            glider: names_of(flight).0,
            dive: None,
            fixes: valid.first().copied().zip(valid.last().copied()),
            counter_ah: last(|r| r.coulomb_amphr_total),
            volts: last(|r| r.battery_v),
            capacity_ah: last_value(&[flight], "f_coulomb_battery_capacity"),
        };
        out.push((t, s, seg));
    }
    out.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then_with(|| a.1.segment.cmp(&b.1.segment))
    });
    // A segment that is no whole dive (no fix before or after it, or
    // surface only) re-plans from its fixes alone.
    Ok(out
        .into_iter()
        .enumerate()
        .map(|(k, (_, mut s, mut seg))| {
            seg.id = k as u32;
            s.dive = super::slocum::dives(std::slice::from_ref(&seg))
                .ok()
                .and_then(|d| d.dives.into_iter().next());
            s
        })
        .collect())
}

//! The Slocum merged CSV (`flight_merged.csv`, decoded dbd) mapped onto the
//! canonical dive log (see `docs/log-format.md`): one dive per `segment`
//! (surfacing to surfacing, with its yos); records where `m_depth` was
//! updated, with `m_pitch`/`m_heading` (radians, heading true) carried
//! forward from their last update; valid GPS fixes (`m_gps_status` 0) at
//! the surface; the onboard DAC (`m_water_vy` north, `m_water_vx` east) as
//! last written in the segment; the coulomb counter over the segment times
//! the mean `m_battery`. The same mapping serves the binary files
//! (`super::dbd`), which give the same [`Segment`]s.

use std::path::Path;

use super::csv::{CsvTable, bad, check_fix, check_increasing};
use crate::io::IoError;
use crate::logs::{Current, Dive, DiveSet, Fix, MeasuredEnergy, Sample, Skipped};

/// Deeper than this the glider is diving, m; fixes are taken above it.
pub const SURFACE_DEPTH_M: f64 = 2.0;

/// The sensors the mapping reads, in the order of [`Record::new`]'s values.
pub const SENSORS: [&str; 10] = [
    "m_depth",
    "m_pitch",
    "m_heading",
    "m_gps_lat",
    "m_gps_lon",
    "m_gps_status",
    "m_water_vx",
    "m_water_vy",
    "m_coulomb_amphr_total",
    "m_battery",
];

/// One record of a segment, in the glider's own units; `None` where the
/// sensor was not updated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Where the record is, for errors: the 1-based line of a CSV, the
    /// 1-based record number of a binary file.
    pub line: usize,
    /// Record time, s since 1970.
    pub time_s: f64,
    /// `m_depth`, m.
    pub depth_m: Option<f64>,
    /// `m_pitch`, rad.
    pub pitch_rad: Option<f64>,
    /// `m_heading`, rad true.
    pub heading_rad: Option<f64>,
    /// `m_gps_lat`, decimal degrees.
    pub gps_lat_deg: Option<f64>,
    /// `m_gps_lon`, decimal degrees.
    pub gps_lon_deg: Option<f64>,
    /// `m_gps_status` (0 a valid fix).
    pub gps_status: Option<f64>,
    /// `m_water_vx`, m/s east.
    pub water_vx_mps: Option<f64>,
    /// `m_water_vy`, m/s north.
    pub water_vy_mps: Option<f64>,
    /// `m_coulomb_amphr_total`, Ah.
    pub coulomb_amphr_total: Option<f64>,
    /// `m_battery`, V.
    pub battery_v: Option<f64>,
}

impl Record {
    /// A record from the values of [`SENSORS`], in that order.
    pub fn new(line: usize, time_s: f64, v: [Option<f64>; SENSORS.len()]) -> Self {
        let [
            depth_m,
            pitch_rad,
            heading_rad,
            gps_lat_deg,
            gps_lon_deg,
            gps_status,
            vx,
            vy,
            ah,
            volts,
        ] = v;
        Self {
            line,
            time_s,
            depth_m,
            pitch_rad,
            heading_rad,
            gps_lat_deg,
            gps_lon_deg,
            gps_status,
            water_vx_mps: vx,
            water_vy_mps: vy,
            coulomb_amphr_total: ah,
            battery_v: volts,
        }
    }
}

/// A segment (surfacing to surfacing) as records in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The dive id it becomes.
    pub id: u32,
    /// Segment name, for messages.
    pub name: String,
    /// The file errors point at.
    pub file: String,
    /// What the dive's `source` says.
    pub source: String,
    /// The records.
    pub records: Vec<Record>,
}

/// Reads a Slocum merged CSV.
pub fn read(path: &Path) -> Result<DiveSet, IoError> {
    let t = CsvTable::read(path)?;
    let (cs, ct) = (t.col("segment")?, t.col("time_unix_s")?);
    let mut cols = [0; SENSORS.len()];
    for (c, n) in cols.iter_mut().zip(SENSORS) {
        *c = t.col(n)?;
    }
    check_increasing(
        &t.file,
        "time_unix_s",
        t.rows
            .iter()
            .map(|r| Ok((r.0, t.num(r, ct)?)))
            .collect::<Result<Vec<_>, IoError>>()?
            .into_iter(),
    )?;
    // Segments in file order.
    let mut segs: Vec<Segment> = Vec::new();
    for r in &t.rows {
        let mut v = [None; SENSORS.len()];
        for (x, c) in v.iter_mut().zip(cols) {
            *x = t.opt_num(r, c)?;
        }
        let rec = Record::new(r.0, t.num(r, ct)?, v);
        let name = &r.1[cs];
        match segs.last_mut() {
            Some(s) if &s.name == name => s.records.push(rec),
            _ => segs.push(Segment {
                id: segs.len() as u32,
                name: name.clone(),
                file: t.file.clone(),
                source: format!("{} segment {name}", t.file),
                records: vec![rec],
            }),
        }
    }
    dives(&segs)
}

/// Maps segments onto dives (the mapping of the module's documentation).
pub fn dives(segments: &[Segment]) -> Result<DiveSet, IoError> {
    let mut out = DiveSet::default();
    for seg in segments {
        let (id, name, rows) = (seg.id, &seg.name, &seg.records);
        let source = seg.source.clone();
        let (mut pitch, mut head) = (None, None);
        let mut samples = Vec::new();
        let mut fixes = Vec::new();
        let (mut own, mut ah, mut volts) = (None, Vec::new(), Vec::new());
        for r in rows {
            let time = r.time_s;
            if let Some(p) = r.pitch_rad {
                pitch = Some(p.to_degrees());
            }
            if let Some(h) = r.heading_rad {
                head = Some(h.to_degrees().rem_euclid(360.0));
            }
            let z = r.depth_m;
            if let (Some(z), Some(p), Some(h)) = (z, pitch, head) {
                samples.push(Sample {
                    time_s: time,
                    depth_m: z,
                    pitch_deg: p,
                    heading_deg: h,
                    glide_angle_deg: None,
                });
            }
            if let (Some(la), Some(lo), Some(st)) = (r.gps_lat_deg, r.gps_lon_deg, r.gps_status)
                && st == 0.0
                && z.is_none_or(|z| z < SURFACE_DEPTH_M)
            {
                let f = Fix {
                    time_s: time,
                    lat_deg: la,
                    lon_deg: lo,
                };
                check_fix(&seg.file, r.line, "m_gps_lat", &f)?;
                fixes.push(f);
            }
            if let (Some(vx), Some(vy)) = (r.water_vx_mps, r.water_vy_mps) {
                own = Some(Current {
                    north_mps: vy,
                    east_mps: vx,
                });
            }
            if let Some(a) = r.coulomb_amphr_total {
                if !(0.0..=super::csv::MAX_COUNTER_AH).contains(&a) {
                    return Err(bad(
                        &seg.file,
                        r.line,
                        "m_coulomb_amphr_total",
                        format!("{a} Ah is not a counter reading"),
                    ));
                }
                ah.push((time, a));
            }
            if let Some(v) = r.battery_v {
                volts.push(v);
            }
        }
        let max = samples.iter().map(|s| s.depth_m).fold(0.0, f64::max);
        if max < SURFACE_DEPTH_M {
            out.skipped.push(Skipped {
                dive: id,
                source,
                reason: format!("no dive: deepest record {max:.2} m"),
            });
            continue;
        }
        let first_deep = samples
            .iter()
            .find(|s| s.depth_m >= SURFACE_DEPTH_M)
            .map(|s| s.time_s);
        let last_deep = samples
            .iter()
            .rev()
            .find(|s| s.depth_m >= SURFACE_DEPTH_M)
            .map(|s| s.time_s);
        let (Some(t0), Some(t1)) = (first_deep, last_deep) else {
            continue;
        };
        let first_line = rows.first().map(|r| r.line).unwrap_or(0);
        let last_line = rows.last().map(|r| r.line).unwrap_or(0);
        let start_fix = fixes
            .iter()
            .rev()
            .find(|f| f.time_s <= t0)
            .copied()
            .ok_or_else(|| {
                bad(
                    &seg.file,
                    first_line,
                    "m_gps_lat",
                    format!("segment {name}: no valid fix before the dive"),
                )
            })?;
        let end_fix = fixes
            .iter()
            .find(|f| f.time_s >= t1)
            .copied()
            .ok_or_else(|| {
                bad(
                    &seg.file,
                    last_line,
                    "m_gps_lat",
                    format!("segment {name}: no surfacing fix after the dive"),
                )
            })?;
        // The dive's records: from the start fix to the end fix.
        samples.retain(|s| s.time_s >= start_fix.time_s && s.time_s <= end_fix.time_s);
        let energy = match (ah.first(), ah.last()) {
            (Some(a), Some(b)) if b.0 > a.0 && !volts.is_empty() => {
                let v = volts.iter().sum::<f64>() / volts.len() as f64;
                Some(MeasuredEnergy {
                    energy_j: (b.1 - a.1) * v * 3600.0,
                    span_s: b.0 - a.0,
                })
            }
            _ => None,
        };
        out.dives.push(Dive {
            id,
            source,
            samples,
            start_fix,
            end_fix,
            energy,
            own_dac: own,
            own_dac_qc: None,
            first_fix_time_s: None,
            comms_time_s: 0.0,
            devices: None,
        });
    }
    Ok(out)
}

/// Every update of [`crate::logs::slocum_envelope::ENVELOPE_SENSORS`]
/// over `files`, in the order given, each with its unit as the first file
/// carrying it gives it (sensors no file carries are left out).
pub fn envelope_sensors(
    files: &[&super::dbd::DbdFile],
) -> Vec<crate::logs::slocum_envelope::SensorValues> {
    use crate::logs::slocum_envelope::{ENVELOPE_SENSORS, SensorValues};
    let mut out: Vec<SensorValues> = Vec::new();
    for f in files {
        let cols = f.columns(ENVELOPE_SENSORS);
        for (k, name) in ENVELOPE_SENSORS.iter().enumerate() {
            let Some(i) = f.sensor_index(name) else {
                continue;
            };
            let values = cols.iter().filter_map(|r| r[k]).filter(|v| v.is_finite());
            match out.iter_mut().find(|s| s.name == *name) {
                Some(s) => s.values.extend(values),
                None => out.push(SensorValues {
                    name: (*name).to_string(),
                    unit: f.sensors[i].unit.clone(),
                    values: values.collect(),
                }),
            }
        }
    }
    out
}

/// The envelope a Slocum's decoded dbd/ebd files give, the rest from
/// `defaults` (for `vehicle from-slocum`; `file` names the logs in the
/// notes): [`crate::logs::slocum_envelope::slocum_envelope`] over
/// [`envelope_sensors`].
pub fn slocum_envelope_from_dbd(
    files: &[&super::dbd::DbdFile],
    defaults: &crate::model::Envelope,
    file: &str,
) -> crate::logs::slocum_envelope::SlocumEnvelope {
    crate::logs::slocum_envelope::slocum_envelope(&envelope_sensors(files), defaults, file)
}

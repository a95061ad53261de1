//! The canonical CSV dive log (`docs/log-format.md`): a samples file
//! (`dive,time_s,depth_m,pitch_deg,heading_deg[,glide_angle_deg]`), a
//! dives file (`dive,start_time_s,start_lat,start_lon,end_time_s,end_lat,
//! end_lon[,energy_j][,energy_span_s][,comms_time_s][,dac_north_mps,dac_east_mps][,dac_qc]`)
//! and optionally a devices file (`dive,device,role,seconds,current_ma,volts`).

use std::collections::BTreeMap;
use std::path::Path;

use super::csv::{CsvTable, bad, check_fix, check_increasing};
use crate::io::IoError;
use crate::logs::{
    Current, DeviceLog, DeviceRole, DeviceUse, Dive, DiveSet, Fix, MeasuredEnergy, Sample, Skipped,
};

fn dive_number(t: &CsvTable, row: &(usize, Vec<String>), c: usize) -> Result<u32, IoError> {
    let v = t.num(row, c)?;
    if v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64 {
        Ok(v as u32)
    } else {
        Err(bad(
            &t.file,
            row.0,
            "dive",
            format!("`{v}` is not a dive number"),
        ))
    }
}

/// A device role by its canonical name.
fn role(t: &CsvTable, line: usize, s: &str) -> Result<DeviceRole, IoError> {
    Ok(match s.to_ascii_lowercase().as_str() {
        "pump" => DeviceRole::Pump,
        "valve" => DeviceRole::Valve,
        "pitch" => DeviceRole::Pitch,
        "roll" => DeviceRole::Roll,
        "comms" => DeviceRole::Comms,
        "sensor" => DeviceRole::Sensor,
        "control" => DeviceRole::Control,
        _ => {
            return Err(bad(
                &t.file,
                line,
                "role",
                format!("`{s}`: one of pump, valve, pitch, roll, comms, sensor, control"),
            ));
        }
    })
}

/// Reads a canonical devices file: per dive, each device's on-time, mean
/// current and volts (energy = seconds x mA / 1000 x volts).
fn read_devices(path: &Path) -> Result<BTreeMap<u32, Vec<DeviceUse>>, IoError> {
    let t = CsvTable::read(path)?;
    let (cd, cn, cr, cs, ca, cv) = (
        t.col("dive")?,
        t.col("device")?,
        t.col("role")?,
        t.col("seconds")?,
        t.col("current_ma")?,
        t.col("volts")?,
    );
    let mut out: BTreeMap<u32, Vec<DeviceUse>> = BTreeMap::new();
    for r in &t.rows {
        let id = dive_number(&t, r, cd)?;
        let (secs, ma, volts) = (t.num(r, cs)?, t.num(r, ca)?, t.num(r, cv)?);
        for (v, c, hi) in [(secs, cs, 1e7), (ma, ca, 1e6), (volts, cv, 1000.0)] {
            if !(0.0..=hi).contains(&v) {
                return Err(bad(
                    &t.file,
                    r.0,
                    &t.header[c],
                    format!("{v} is not in 0..{hi}"),
                ));
            }
        }
        let name = r.1[cn].clone();
        if name.is_empty() {
            return Err(bad(&t.file, r.0, "device", "empty device name"));
        }
        out.entry(id).or_default().push(DeviceUse {
            name,
            role: role(&t, r.0, &r.1[cr])?,
            on_time_s: secs,
            energy_j: secs * ma * 1e-3 * volts,
        });
    }
    Ok(out)
}

/// The samples file, and its records by dive with their line numbers
/// (times checked to increase within each dive).
#[allow(clippy::type_complexity)]
fn read_samples(
    samples: &Path,
) -> Result<(CsvTable, BTreeMap<u32, Vec<(usize, Sample)>>), IoError> {
    let s = CsvTable::read(samples)?;
    let (cd, ct, cz, cp, ch) = (
        s.col("dive")?,
        s.col("time_s")?,
        s.col("depth_m")?,
        s.col("pitch_deg")?,
        s.col("heading_deg")?,
    );
    let cg = s.find("glide_angle_deg");
    let mut by_dive: BTreeMap<u32, Vec<(usize, Sample)>> = BTreeMap::new();
    for r in &s.rows {
        let d = dive_number(&s, r, cd)?;
        let glide = match cg {
            Some(c) => s.opt_num(r, c)?,
            None => None,
        };
        by_dive.entry(d).or_default().push((
            r.0,
            Sample {
                time_s: s.num(r, ct)?,
                depth_m: s.num(r, cz)?,
                pitch_deg: s.num(r, cp)?,
                heading_deg: s.num(r, ch)?,
                glide_angle_deg: glide,
            },
        ));
    }
    for recs in by_dive.values() {
        check_increasing(&s.file, "time_s", recs.iter().map(|(l, x)| (*l, x.time_s)))?;
    }
    Ok((s, by_dive))
}

/// Reads a canonical samples + dives pair, and the devices file if given.
pub fn read(samples: &Path, dives: &Path, devices: Option<&Path>) -> Result<DiveSet, IoError> {
    let mut devs = match devices {
        Some(p) => read_devices(p)?,
        None => BTreeMap::new(),
    };
    let (s, mut by_dive) = read_samples(samples)?;

    let t = CsvTable::read(dives)?;
    let c = |n: &str| t.col(n);
    let (kd, ks, kslat, kslon, ke, kelat, kelon) = (
        c("dive")?,
        c("start_time_s")?,
        c("start_lat")?,
        c("start_lon")?,
        c("end_time_s")?,
        c("end_lat")?,
        c("end_lon")?,
    );
    let (ken, ksp, kcom, kdn, kde, kqc) = (
        t.find("energy_j"),
        t.find("energy_span_s"),
        t.find("comms_time_s"),
        t.find("dac_north_mps"),
        t.find("dac_east_mps"),
        t.find("dac_qc"),
    );
    let opt = |r: &(usize, Vec<String>), k: Option<usize>| -> Result<Option<f64>, IoError> {
        match k {
            Some(k) => t.opt_num(r, k),
            None => Ok(None),
        }
    };
    let mut out = DiveSet::default();
    let mut seen = Vec::new();
    for r in &t.rows {
        let id = dive_number(&t, r, kd)?;
        if seen.contains(&id) {
            return Err(bad(
                &t.file,
                r.0,
                "dive",
                format!("dive {id} appears twice"),
            ));
        }
        seen.push(id);
        let fix = |kt: usize, klat: usize, klon: usize, what: &str| -> Result<Fix, IoError> {
            let (tt, la, lo) = (t.opt_num(r, kt)?, t.opt_num(r, klat)?, t.opt_num(r, klon)?);
            match (tt, la, lo) {
                (Some(time_s), Some(lat_deg), Some(lon_deg)) => {
                    let f = Fix {
                        time_s,
                        lat_deg,
                        lon_deg,
                    };
                    check_fix(&t.file, r.0, &t.header[klat], &f)?;
                    Ok(f)
                }
                _ => Err(bad(
                    &t.file,
                    r.0,
                    &t.header[klat],
                    format!("dive {id} has no {what} fix (time, lat and lon are all needed)"),
                )),
            }
        };
        let start_fix = fix(ks, kslat, kslon, "start")?;
        let end_fix = fix(ke, kelat, kelon, "surfacing")?;
        if !(end_fix.time_s > start_fix.time_s) {
            return Err(bad(
                &t.file,
                r.0,
                "end_time_s",
                "must be after start_time_s",
            ));
        }
        let energy = opt(r, ken)?.map(|e| -> Result<MeasuredEnergy, IoError> {
            Ok(MeasuredEnergy {
                energy_j: e,
                span_s: opt(r, ksp)?.unwrap_or(end_fix.time_s - start_fix.time_s),
            })
        });
        let energy = energy.transpose()?;
        let own = match (opt(r, kdn)?, opt(r, kde)?) {
            (Some(n), Some(e)) => Some(Current {
                north_mps: n,
                east_mps: e,
            }),
            _ => None,
        };
        let own_qc = match opt(r, kqc)? {
            Some(q) if (0.0..=9.0).contains(&q) && q.fract() == 0.0 => Some(q as u8),
            Some(q) => {
                return Err(bad(
                    &t.file,
                    r.0,
                    "dac_qc",
                    format!("`{q}` is not a QC flag (0-9, 1 = good)"),
                ));
            }
            None => None,
        };
        let energy = match energy {
            Some(e) if !e.energy_j.is_finite() || !(e.span_s > 0.0) => {
                return Err(bad(&t.file, r.0, "energy_span_s", "must be positive"));
            }
            e => e,
        };
        let source = format!("{} + {}", s.file, t.file);
        let Some(recs) = by_dive.remove(&id) else {
            out.skipped.push(Skipped {
                dive: id,
                source,
                reason: "no records in the samples file".into(),
            });
            continue;
        };
        out.dives.push(Dive {
            id,
            source,
            samples: recs.into_iter().map(|(_, x)| x).collect(),
            start_fix,
            end_fix,
            energy,
            own_dac: own,
            own_dac_qc: own_qc,
            first_fix_time_s: None,
            comms_time_s: opt(r, kcom)?.unwrap_or(0.0),
            devices: devs.remove(&id).map(|devices| DeviceLog {
                devices,
                ..Default::default()
            }),
        });
    }
    for (id, _) in by_dive {
        out.skipped.push(Skipped {
            dive: id,
            source: s.file.clone(),
            reason: format!("no row for dive {id} in {}", t.file),
        });
    }
    out.dives.sort_by_key(|d| d.id);
    Ok(out)
}

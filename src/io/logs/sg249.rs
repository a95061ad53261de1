//! The SG249 basestation CSVs mapped onto the canonical dive log (see
//! `docs/log-format.md` for the column table): `sg249_eng.csv` gives the
//! samples (`heading_mag` + the dive's `magnetic_variation` = true heading),
//! `sg249_dives.csv` the fixes (GPS2 before, GPSE after), the basestation's
//! DAC (`depth_avg_curr_north/east` with its `depth_avg_curr_qc`),
//! the battery counters and the per-device seconds and mA; `sg249_gc.csv`,
//! when present, the motor moves.

use std::collections::BTreeMap;
use std::path::Path;

use super::csv::{CsvTable, check_counter, check_fix, check_increasing};
use super::{Counter, RawDive, ReadOptions, assemble, device_role};
use crate::io::IoError;
use crate::logs::{
    Current, DeviceLog, DeviceRole, DeviceUse, Dive, DiveSet, Fix, PitchMove, PumpMove, Sample,
};

/// A/D counts per cc of the Seaglider VBD when the file does not give it
/// (`sg_cal_vbd_cnts_per_cc` is empty in SG249's export): SG561's
/// `vbd_cnts_per_cc`, the usual value for a Seaglider VBD.
pub const DEFAULT_VBD_COUNTS_PER_CC: f64 = -4.076707;

/// One eng record: (line, time, depth, pitch, magnetic heading).
type EngRec = (usize, f64, f64, f64, f64);

/// The eng file, and its records by dive (times checked to increase).
fn read_eng(eng: &Path) -> Result<(CsvTable, BTreeMap<u32, Vec<EngRec>>), IoError> {
    let e = CsvTable::read(eng)?;
    let (ed, et, ez, ep, eh) = (
        e.col("dive")?,
        e.col("time")?,
        e.col("depth")?,
        e.col("pitch")?,
        e.col("heading_mag")?,
    );
    let mut samples: BTreeMap<u32, Vec<EngRec>> = BTreeMap::new();
    for r in &e.rows {
        let id = e.num(r, ed)? as u32;
        samples.entry(id).or_default().push((
            r.0,
            e.num(r, et)?,
            e.num(r, ez)?,
            e.num(r, ep)?,
            e.num(r, eh)?,
        ));
    }
    for recs in samples.values() {
        check_increasing(&e.file, "time", recs.iter().map(|x| (x.0, x.1)))?;
    }
    Ok((e, samples))
}

/// The gc file's pump and pitch moves by dive.
#[allow(clippy::type_complexity)]
fn read_gc(gc: &Path) -> Result<BTreeMap<u32, (Vec<PumpMove>, Vec<PitchMove>)>, IoError> {
    let mut moves: BTreeMap<u32, (Vec<PumpMove>, Vec<PitchMove>)> = BTreeMap::new();
    let g = CsvTable::read(gc)?;
    let c = |n: &str| g.col(n);
    let (gd, gdepth, gst, gvs, gvi, gvv, gad, gad0, gps, gpi, gpv) = (
        c("dive")?,
        c("gc_depth")?,
        c("gc_st_secs")?,
        c("gc_vbd_secs")?,
        c("gc_vbd_i")?,
        c("gc_vbd_volts")?,
        c("gc_vbd_ad")?,
        c("gc_vbd_ad_start")?,
        c("gc_pitch_secs")?,
        c("gc_pitch_i")?,
        c("gc_pitch_volts")?,
    );
    for r in &g.rows {
        let id = g.num(r, gd)? as u32;
        let m = moves.entry(id).or_default();
        let secs = g.num(r, gvs)?.abs();
        let vol_cc = (g.num(r, gad)? - g.num(r, gad0)?) / DEFAULT_VBD_COUNTS_PER_CC;
        if secs > 0.0 && vol_cc != 0.0 {
            m.0.push(PumpMove {
                depth_m: g.num(r, gdepth)?,
                duration_s: secs,
                volume_m3: vol_cc * 1e-6,
                power_w: g.num(r, gvi)? * g.num(r, gvv)?,
            });
        }
        let ps = g.num(r, gps)?;
        if ps > 0.0 {
            m.1.push(PitchMove {
                time_s: g.num(r, gst)?,
                duration_s: ps,
                power_w: g.num(r, gpi)? * g.num(r, gpv)?,
            });
        }
    }
    Ok(moves)
}

/// The per-device columns of the dives file: device_NAME_s with
/// device_NAME_mA, sensor_NAME_s with sensor_NAME_mA, as (name, sensor,
/// seconds column, mA column).
fn device_columns(d: &CsvTable) -> Vec<(String, bool, usize, usize)> {
    let mut dev_cols = Vec::new();
    for (i, h) in d.header.iter().enumerate() {
        for (prefix, sensor) in [("device_", false), ("sensor_", true)] {
            if let Some(name) = h.strip_prefix(prefix).and_then(|n| n.strip_suffix("_s")) {
                let ma = format!("{prefix}{name}_mA");
                if let Some(j) = d.find(&ma) {
                    dev_cols.push((name.to_string(), sensor, i, j));
                }
            }
        }
    }
    dev_cols
}

/// Reads the SG249-style eng, dives and (optional) gc files.
pub fn read(
    eng: &Path,
    dives: &Path,
    gc: Option<&Path>,
    opts: &ReadOptions,
) -> Result<DiveSet, IoError> {
    let d = CsvTable::read(dives)?;
    let (e, mut samples) = read_eng(eng)?;

    let mut moves = match gc {
        Some(g) => read_gc(g)?,
        None => BTreeMap::new(),
    };

    let c = |n: &str| d.col(n);
    let (kd, k2t, k2la, k2lo, ket, kela, kelo) = (
        c("dive")?,
        c("GPS2_t")?,
        c("GPS2_lat")?,
        c("GPS2_lon")?,
        c("GPSE_t")?,
        c("GPSE_lat")?,
        c("GPSE_lon")?,
    );
    let k1t = d.find("GPS1_t");
    let (kvar, kdn, kde, kqc) = (
        c("magnetic_variation")?,
        c("depth_avg_curr_north")?,
        c("depth_avg_curr_east")?,
        d.find("depth_avg_curr_qc"),
    );
    let (kv24, kah24, kv10, kah10) = (
        d.find("log_24V_AH_volts"),
        d.find("log_24V_AH_cum_Ah"),
        d.find("log_10V_AH_volts"),
        d.find("log_10V_AH_cum_Ah"),
    );
    let dev_cols = device_columns(&d);
    let mut raw = Vec::new();
    for r in &d.rows {
        let id = d.num(r, kd)? as u32;
        let fix = |kt, kla, klo| -> Result<Fix, IoError> {
            let f = Fix {
                time_s: d.num(r, kt)?,
                lat_deg: d.num(r, kla)?,
                lon_deg: d.num(r, klo)?,
            };
            check_fix(&d.file, r.0, &d.header[kla], &f)?;
            Ok(f)
        };
        let start_fix = fix(k2t, k2la, k2lo)?;
        let end_fix = fix(ket, kela, kelo)?;
        let first_fix_time_s = first_fix_time(&d, r, k1t, start_fix.time_s)?;
        let var = match opts.magnetic_variation_deg {
            Some(v) => v,
            None => d.num(r, kvar)?,
        };
        let own_qc = match kqc {
            Some(k) => d.opt_num(r, k)?.map(|q| q.clamp(0.0, 9.0) as u8),
            None => None,
        };
        let own = match (d.opt_num(r, kdn)?, d.opt_num(r, kde)?) {
            (Some(n), Some(e)) => Some(Current {
                north_mps: n,
                east_mps: e,
            }),
            _ => None,
        };
        let num_opt = |k: Option<usize>| -> Result<Option<f64>, IoError> {
            match k {
                Some(k) => d.opt_num(r, k),
                None => Ok(None),
            }
        };
        let pair = |kv, kah| -> Result<Option<(f64, f64)>, IoError> {
            match (num_opt(kv)?, num_opt(kah)?) {
                (Some(v), Some(ah)) => {
                    check_counter(&d.file, r.0, "log_24V_AH/log_10V_AH", v, ah)?;
                    Ok(Some((v, ah)))
                }
                _ => Ok(None),
            }
        };
        let counter = pair(kv24, kah24)?.map(|(v, ah)| -> Result<Counter, IoError> {
            Ok(Counter {
                volts: v,
                amp_hours: ah,
                second: pair(kv10, kah10)?,
                time_s: end_fix.time_s,
            })
        });
        let counter = counter.transpose()?;
        let volts = counter.map(|c| c.volts).unwrap_or(0.0);
        let mut devices = Vec::new();
        for (name, sensor, ks, kma) in &dev_cols {
            let (Some(s), Some(ma)) = (d.opt_num(r, *ks)?, d.opt_num(r, *kma)?) else {
                continue;
            };
            devices.push(DeviceUse {
                name: name.clone(),
                role: if *sensor {
                    DeviceRole::Sensor
                } else {
                    device_role(name)
                },
                on_time_s: s,
                energy_j: s * ma * 1e-3 * volts,
            });
        }
        let comms = devices
            .iter()
            .filter(|u| u.role == DeviceRole::Comms)
            .map(|u| u.on_time_s)
            .sum();
        let (pump_moves, pitch_moves) = moves.remove(&id).unwrap_or_default();
        let recs = samples.remove(&id).unwrap_or_default();
        raw.push(RawDive {
            dive: Dive {
                id,
                source: format!("{} + {}", e.file, d.file),
                samples: recs
                    .iter()
                    .map(|x| Sample {
                        time_s: x.1,
                        depth_m: x.2,
                        pitch_deg: x.3,
                        heading_deg: (x.4 + var).rem_euclid(360.0),
                        glide_angle_deg: None,
                    })
                    .collect(),
                start_fix,
                end_fix,
                energy: None,
                own_dac: own,
                own_dac_qc: own_qc,
                first_fix_time_s,
                comms_time_s: comms,
                devices: (!devices.is_empty()).then_some(DeviceLog {
                    devices,
                    pump_moves,
                    pitch_moves,
                }),
            },
            counter,
        });
    }
    Ok(assemble(raw))
}

/// `GPS1_t` of row `r` (column `k`, where the table has one), where it is
/// a time no later than GPS2's `start_s`, s: it only bounds the surface
/// period the device records miss, so anything else is none.
fn first_fix_time(
    d: &CsvTable,
    r: &(usize, Vec<String>),
    k: Option<usize>,
    start_s: f64,
) -> Result<Option<f64>, IoError> {
    Ok(match k {
        Some(k) => d.opt_num(r, k)?.filter(|t| t.is_finite() && *t <= start_s),
        None => None,
    })
}

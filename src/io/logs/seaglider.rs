//! Seaglider `pGGGNNNN.eng` + `pGGGNNNN.log` pairs as the glider writes them.
//!
//! - `.eng`: `%key: value` header lines, `%columns:` names the columns,
//!   `%data:` then space-separated rows; `elaps_t` s since `%start`,
//!   `depth` cm, `head` magnetic degrees, `pitchAng` degrees.
//! - `.log`: `$NAME,values` lines: `$GPS2` (last fix before the dive),
//!   `$GPS` (first fix after surfacing) as `DDMMYY,HHMMSS,ddmm.mmm,dddmm.mmm`,
//!   `$24V_AH`/`$10V_AH` (volts, cumulative Ah), `$DEVICES` with
//!   `$DEVICE_SECS`/`$DEVICE_MAMPS`, `$SENSORS` with `$SENSOR_SECS`/
//!   `$SENSOR_MAMPS`, `$GCHEAD` naming the `$GC` motor-move columns,
//!   `$VBD_CNV` (cc per A/D count).

use std::path::Path;

use super::csv::{bad, check_counter, check_fix, check_increasing, read_text};
use super::{Counter, RawDive, device_role};
use crate::io::IoError;
use crate::logs::{DeviceLog, DeviceRole, DeviceUse, Dive, Fix, PitchMove, PumpMove, Sample};

/// Days from 1970-01-01 to a civil date (proleptic Gregorian).
pub fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// Unix time of a civil date and time, s.
pub fn unix_time_s(y: i64, mo: i64, d: i64, h: i64, mi: i64, s: f64) -> f64 {
    (days_from_civil(y, mo, d) * 86_400 + h * 3600 + mi * 60) as f64 + s
}

/// Decimal degrees from NMEA-style ddmm.mmm (sign kept).
pub fn ddmm_to_deg(v: f64) -> f64 {
    let a = v.abs();
    let deg = (a / 100.0).trunc();
    v.signum() * (deg + (a - 100.0 * deg) / 60.0)
}

/// A `.log` file's `$NAME,values` lines (also built from a basestation
/// NetCDF file's `log_*` strings, so both read the same way).
pub(crate) struct LogFile {
    pub(crate) file: String,
    /// (line, name, values)
    pub(crate) entries: Vec<(usize, String, Vec<String>)>,
    pub(crate) last_line: usize,
}

impl LogFile {
    /// Parses `.log` text.
    pub(crate) fn parse(text: &str, file: &str) -> Self {
        let mut entries = Vec::new();
        let mut last_line = 0;
        for (i, l) in text.lines().enumerate() {
            last_line = i + 1;
            let l = l.trim();
            if let Some(rest) = l.strip_prefix('$') {
                let mut parts = rest.split(',');
                let name = parts.next().unwrap_or("").to_string();
                entries.push((i + 1, name, parts.map(|s| s.trim().to_string()).collect()));
            }
        }
        Self {
            file: file.to_string(),
            entries,
            last_line,
        }
    }

    pub(crate) fn get(&self, name: &str) -> Option<&(usize, String, Vec<String>)> {
        self.entries.iter().find(|e| e.1 == name)
    }

    fn nums(&self, e: &(usize, String, Vec<String>)) -> Result<Vec<f64>, IoError> {
        e.2.iter()
            .map(|s| {
                // `nan` and `inf` parse as floats but are no log value.
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        bad(
                            &self.file,
                            e.0,
                            &format!("${}", e.1),
                            format!("`{s}` is not a number"),
                        )
                    })
            })
            .collect()
    }

    pub(crate) fn scalar(&self, name: &str) -> Result<Option<f64>, IoError> {
        match self.get(name) {
            None => Ok(None),
            Some(e) => Ok(self.nums(e)?.first().copied()),
        }
    }

    pub(crate) fn fix(&self, name: &str) -> Result<Option<Fix>, IoError> {
        let Some(e) = self.get(name) else {
            return Ok(None);
        };
        let err = |m: &str| bad(&self.file, e.0, &format!("${name}"), m.to_string());
        if e.2.len() < 4 {
            return Err(err("needs DDMMYY,HHMMSS,lat,lon"));
        }
        let (date, time) = (&e.2[0], &e.2[1]);
        let digits = |s: &str, n: usize| s.len() == n && s.bytes().all(|b| b.is_ascii_digit());
        if !digits(date, 6) || !digits(time, 6) {
            return Err(err("date and time must be DDMMYY and HHMMSS"));
        }
        let p = |s: &str, a: usize| s[a..a + 2].parse::<i64>().unwrap_or(0);
        let (d, mo, y) = (p(date, 0), p(date, 2), 2000 + p(date, 4));
        if !(1..=12).contains(&mo) || !(1..=31).contains(&d) {
            return Err(err("date is not a valid DDMMYY"));
        }
        let t = unix_time_s(y, mo, d, p(time, 0), p(time, 2), p(time, 4) as f64);
        let num = |s: &str| {
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(&format!("`{s}` is not a number")))
        };
        let fix = Fix {
            time_s: t,
            lat_deg: ddmm_to_deg(num(&e.2[2])?),
            lon_deg: ddmm_to_deg(num(&e.2[3])?),
        };
        check_fix(&self.file, e.0, &format!("${name}"), &fix)?;
        Ok(Some(fix))
    }

    /// `(volts, cumulative Ah)` of a counter line.
    pub(crate) fn counter(&self, name: &str) -> Result<Option<(f64, f64)>, IoError> {
        match self.get(name) {
            None => Ok(None),
            Some(e) => {
                let v = self.nums(e)?;
                if v.len() < 2 {
                    return Err(bad(
                        &self.file,
                        e.0,
                        &format!("${name}"),
                        "needs volts,amp-hours",
                    ));
                }
                check_counter(&self.file, e.0, &format!("${name}"), v[0], v[1])?;
                Ok(Some((v[0], v[1])))
            }
        }
    }

    /// The battery counters at this surfacing, per pack.
    pub fn pack_counters(&self) -> Result<PackCounters, IoError> {
        let high = self.counter("24V_AH")?;
        let low = self.counter("10V_AH")?;
        // A second pack is in use when it has a capacity or its counter runs.
        let cap = self.scalar("AH0_10V")?.unwrap_or(0.0);
        let two_packs = low.is_some_and(|(_, ah)| cap > 0.0 || ah > 0.0);
        Ok(PackCounters {
            high,
            low,
            two_packs,
        })
    }

    /// Names with their seconds and mA (`$DEVICES`-style triples), each
    /// device's energy at its pack's volts.
    pub(crate) fn device_table(
        &self,
        names: &str,
        secs: &str,
        mamps: &str,
        packs: &PackCounters,
        sensor: bool,
    ) -> Result<Vec<DeviceUse>, IoError> {
        let (Some(n), Some(s), Some(m)) = (self.get(names), self.get(secs), self.get(mamps)) else {
            return Ok(Vec::new());
        };
        let (sv, mv) = (self.nums(s)?, self.nums(m)?);
        if sv.len() != n.2.len() || mv.len() != n.2.len() {
            return Err(bad(
                &self.file,
                s.0,
                &format!("${secs}"),
                format!("{} values for {} devices", sv.len(), n.2.len()),
            ));
        }
        Ok(n.2
            .iter()
            .zip(sv.iter().zip(&mv))
            .filter(|(name, _)| name.as_str() != "nil")
            .map(|(name, (s, ma))| {
                let role = if sensor {
                    DeviceRole::Sensor
                } else {
                    device_role(name)
                };
                DeviceUse {
                    name: name.clone(),
                    role,
                    on_time_s: *s,
                    energy_j: s * ma * 1e-3 * packs.volts(role),
                }
            })
            .collect())
    }
}

/// A Seaglider's battery counters at one surfacing (`$24V_AH`, `$10V_AH`:
/// volts and cumulative Ah). On a glider with two packs the motors (VBD,
/// pitch, roll) draw from the high-voltage pack and the electronics,
/// sensors and radio from the low-voltage one; with one pack (`$AH0_10V`
/// 0 and its counter at 0) everything draws from the first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PackCounters {
    /// `$24V_AH` (volts, cumulative Ah).
    pub high: Option<(f64, f64)>,
    /// `$10V_AH` (volts, cumulative Ah).
    pub low: Option<(f64, f64)>,
    /// Both packs in use.
    pub two_packs: bool,
}

impl PackCounters {
    /// The volts a device of `role` runs at (0 without a counter).
    pub fn volts(&self, role: DeviceRole) -> f64 {
        let high = self.high.map_or(0.0, |c| c.0);
        let low = self.low.filter(|_| self.two_packs).map(|c| c.0);
        crate::logs::own_vehicle::device_volts(role, high, low)
    }
}

/// The battery counters, per pack, of a dive's `.log` or basestation `.nc`
/// (its `log_24V_AH`/`log_10V_AH`/`log_AH0_10V`).
pub fn read_pack_counters(path: &Path) -> Result<PackCounters, IoError> {
    let lf = if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("nc"))
    {
        super::basestation::log_lines(path)?
    } else {
        LogFile::parse(&read_text(path)?, &path.display().to_string())
    };
    lf.pack_counters()
}

/// Reads one `.eng` + `.log` pair. `magnetic_variation_deg` is added to the
/// magnetic heading.
pub fn read_pair(eng: &Path, log: &Path, magnetic_variation_deg: f64) -> Result<RawDive, IoError> {
    let eng_file = eng.display().to_string();
    let log_file = log.display().to_string();
    let text = read_text(eng)?;
    let mut columns: Option<(usize, Vec<String>)> = None;
    let mut start: Option<f64> = None;
    let mut dive_no: Option<u32> = None;
    let mut in_data = false;
    let mut rows: Vec<(usize, Vec<&str>)> = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let line = i + 1;
        let t = l.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(h) = t.strip_prefix('%') {
            let (k, v) = h.split_once(':').unwrap_or((h, ""));
            match k.trim() {
                "columns" => {
                    columns = Some((line, v.split(',').map(|s| s.trim().to_string()).collect()))
                }
                "data" => in_data = true,
                "dive" => dive_no = v.trim().parse().ok(),
                "start" => {
                    let f: Vec<f64> = v
                        .split_whitespace()
                        .filter_map(|x| x.parse().ok())
                        .collect();
                    if f.len() != 6 {
                        return Err(bad(
                            &eng_file,
                            line,
                            "%start",
                            "needs `MM DD YYY HH MM SS` (year since 1900)",
                        ));
                    }
                    start = Some(unix_time_s(
                        1900 + f[2] as i64,
                        f[0] as i64,
                        f[1] as i64,
                        f[3] as i64,
                        f[4] as i64,
                        f[5],
                    ));
                }
                _ => {}
            }
        } else if in_data {
            rows.push((line, t.split_whitespace().collect()));
        }
    }
    let (_, cols) = columns.ok_or_else(|| bad(&eng_file, 1, "%columns", "missing header line"))?;
    let start = start.ok_or_else(|| bad(&eng_file, 1, "%start", "missing header line"))?;
    let find = |name: &str| {
        cols.iter()
            .position(|c| c == name)
            .ok_or_else(|| bad(&eng_file, 1, name, "missing column in %columns"))
    };
    let (ce, cd, ch, cp) = (
        find("elaps_t")?,
        find("depth")?,
        find("head")?,
        find("pitchAng")?,
    );
    let mut samples = Vec::with_capacity(rows.len());
    let mut lines = Vec::with_capacity(rows.len());
    for (line, r) in &rows {
        if r.len() != cols.len() {
            return Err(bad(
                &eng_file,
                *line,
                "row",
                format!("{} values, %columns names {}", r.len(), cols.len()),
            ));
        }
        let num = |c: usize| {
            r[c].parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        &eng_file,
                        *line,
                        &cols[c],
                        format!("`{}` is not a number", r[c]),
                    )
                })
        };
        samples.push(Sample {
            time_s: start + num(ce)?,
            depth_m: num(cd)? / 100.0,
            pitch_deg: num(cp)?,
            heading_deg: (num(ch)? + magnetic_variation_deg).rem_euclid(360.0),
            glide_angle_deg: None,
        });
        lines.push(*line);
    }
    check_increasing(
        &eng_file,
        "elaps_t",
        lines.iter().copied().zip(samples.iter().map(|s| s.time_s)),
    )?;

    let lf = LogFile::parse(&read_text(log)?, &log_file);
    let log_dive = lf.scalar("DIVE")?.map(|d| d as u32);
    let dive = match (dive_no, log_dive) {
        (Some(e), Some(l)) if e != l => {
            let line = lf.get("DIVE").map_or(1, |e| e.0);
            return Err(bad(
                &log_file,
                line,
                "$DIVE",
                format!(
                    "dive {l}, but {eng_file} is dive {e}: the .eng and .log are of different dives"
                ),
            ));
        }
        (Some(d), _) | (None, Some(d)) => d,
        (None, None) => return Err(bad(&eng_file, 1, "%dive", "missing header line")),
    };
    let mut raw = dive_from_log(&lf, dive, samples, format!("{eng_file} + {log_file}"))?;
    let (pump_moves, pitch_moves) = gc_moves(&lf, start)?;
    if !pump_moves.is_empty() || !pitch_moves.is_empty() {
        let log = raw.dive.devices.get_or_insert_with(DeviceLog::default);
        log.pump_moves = pump_moves;
        log.pitch_moves = pitch_moves;
    }
    Ok(raw)
}

/// The dive a log describes, from its `$GPS2`/`$GPS` fixes, `$24V_AH`/
/// `$10V_AH` counters and `$DEVICES`/`$SENSORS` tables (no `$GC` moves),
/// with the given records.
pub(crate) fn dive_from_log(
    lf: &LogFile,
    id: u32,
    samples: Vec<Sample>,
    source: String,
) -> Result<RawDive, IoError> {
    let start_fix = lf
        .fix("GPS2")?
        .ok_or_else(|| bad(&lf.file, lf.last_line, "$GPS2", "no fix before the dive"))?;
    let end_fix = lf.fix("GPS")?.ok_or_else(|| {
        bad(
            &lf.file,
            lf.last_line,
            "$GPS",
            "no surfacing fix after the dive",
        )
    })?;
    let packs = lf.pack_counters()?;
    let (c24, c10) = (packs.high, packs.low);
    let mut devices = lf.device_table("DEVICES", "DEVICE_SECS", "DEVICE_MAMPS", &packs, false)?;
    devices.extend(lf.device_table("SENSORS", "SENSOR_SECS", "SENSOR_MAMPS", &packs, true)?);
    let comms: f64 = devices
        .iter()
        .filter(|d| d.role == DeviceRole::Comms)
        .map(|d| d.on_time_s)
        .sum();
    Ok(RawDive {
        dive: Dive {
            id,
            source,
            samples,
            start_fix,
            end_fix,
            energy: None,
            own_dac: None,
            own_dac_qc: None,
            first_fix_time_s: lf.fix("GPS1")?.map(|f| f.time_s),
            comms_time_s: comms,
            devices: (!devices.is_empty()).then(|| DeviceLog {
                devices,
                ..Default::default()
            }),
        },
        counter: c24.map(|(v, ah)| Counter {
            volts: v,
            amp_hours: ah,
            second: c10,
            time_s: end_fix.time_s,
        }),
    })
}

fn gc_moves(lf: &LogFile, start: f64) -> Result<(Vec<PumpMove>, Vec<PitchMove>), IoError> {
    let Some(head) = lf.get("GCHEAD") else {
        return Ok((Vec::new(), Vec::new()));
    };
    let cnv = lf.scalar("VBD_CNV")?.unwrap_or(-1.0 / 4.076707);
    let idx = |n: &str| head.2.iter().position(|h| h == n);
    let need = |n: &str| {
        idx(n).ok_or_else(|| bad(&lf.file, head.0, "$GCHEAD", format!("no `{n}` column")))
    };
    let (c_st, c_depth, c_vs, c_vi, c_vv) = (
        need("st_secs")?,
        need("depth")?,
        need("vbd_secs")?,
        need("vbd_i")?,
        need("vbd_volts")?,
    );
    let (c_a0, c_a1, c_ad) = (
        need("vbd_pot1_ad_start")?,
        need("vbd_pot2_ad_start")?,
        need("vbd_ad")?,
    );
    let (c_ps, c_pi, c_pv) = (need("pitch_secs")?, need("pitch_i")?, need("pitch_volts")?);
    let mut pumps = Vec::new();
    let mut pitches = Vec::new();
    for e in lf.entries.iter().filter(|e| e.1 == "GC") {
        let v = lf.nums(e)?;
        if v.len() < head.2.len() {
            return Err(bad(
                &lf.file,
                e.0,
                "$GC",
                format!("{} values, $GCHEAD names {}", v.len(), head.2.len()),
            ));
        }
        let secs = v[c_vs].abs();
        let vol_cc = (v[c_ad] - 0.5 * (v[c_a0] + v[c_a1])) * cnv;
        if secs > 0.0 && vol_cc != 0.0 {
            pumps.push(PumpMove {
                depth_m: v[c_depth],
                duration_s: secs,
                volume_m3: vol_cc * 1e-6,
                power_w: v[c_vi] * v[c_vv],
            });
        }
        if v[c_ps] > 0.0 {
            pitches.push(PitchMove {
                time_s: start + v[c_st],
                duration_s: v[c_ps],
                power_w: v[c_pi] * v[c_pv],
            });
        }
    }
    Ok((pumps, pitches))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_and_coordinates() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(2000, 3, 1), 11_017);
        // 4 May 2016 17:16:30 UTC.
        assert_eq!(unix_time_s(2016, 5, 4, 17, 16, 30.0), 1_462_382_190.0);
        assert!((ddmm_to_deg(7018.438) - (70.0 + 18.438 / 60.0)).abs() < 1e-12);
        assert!((ddmm_to_deg(-833.398) + (8.0 + 33.398 / 60.0)).abs() < 1e-12);
    }
}

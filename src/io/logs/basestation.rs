//! Seaglider basestation per-dive NetCDF files (`pGGGDDDD.nc`, NetCDF-3 or
//! NetCDF-4), read with the pure-Rust `netcdf-reader`:
//!
//! - records: `time` (s since 1970), `depth` (m, positive down: the
//!   basestation's pressure-to-depth), `eng_pitchAng` (degrees),
//!   `eng_head` (magnetic degrees) + the file's `magnetic_variation`
//!   (`--magnetic-variation` overrides it); optionally the basestation's
//!   hydrodynamic-model `glide_angle` (on the records' dimension, or on the
//!   CTD's and then interpolated in `ctd_time`);
//! - fixes: `log_gps_time/lat/lon` (GPS1, GPS2, final GPS), else the
//!   `log_GPS2` and `log_GPS` strings;
//! - the counters, `$DEVICES`/`$SENSORS` tables and every other `.log` line:
//!   the `log_*` string variables, read as the `.log` they came from;
//! - the `$GC` table: the `gc_*` variables (volume at `log_VBD_CNV` cc per
//!   count, as in the `.log`);
//! - the basestation's DAC: `depth_avg_curr_north/east` with
//!   `depth_avg_curr_qc` (`--basestation-dac gsm` takes the `_gsm` pair).
//!
//! The vehicle constants (`sg_cal_*`) are read by [`calib_constants`].

use std::path::Path;

use netcdf_reader::NcFile;

use super::seaglider::{LogFile, dive_from_log};
use super::{RawDive, ReadOptions};
use crate::io::IoError;
use crate::logs::{Current, DeviceLog, Fix, PitchMove, PumpMove, Sample};

/// The `.log` lines the readers and `vehicle from-seaglider` use.
const LOG_LINES_USED: &[&str] = &[
    "DIVE",
    "GPS1",
    "GPS2",
    "GPS",
    "24V_AH",
    "10V_AH",
    "AH0_24V",
    "AH0_10V",
    "ID",
    "DEVICES",
    "DEVICE_SECS",
    "DEVICE_MAMPS",
    "SENSORS",
    "SENSOR_SECS",
    "SENSOR_MAMPS",
    "VBD_CNV",
    "PITCH_AD_RATE",
    "PITCH_CNV",
    // The pilot's envelope (io::logs::pilot).
    "SPEED_LIMITS",
    "GLIDE_SLOPE",
    "MAX_BUOY",
    "T_DIVE",
    "T_MISSION",
    "D_TGT",
    "D_ABORT",
    "PITCH_MIN",
    "PITCH_MAX",
    "C_PITCH",
    "PITCH_GAIN",
    "ROLL_DEG",
    "AH0_24V",
    "AH0_10V",
    "MINV_24V",
    "MINV_10V",
    // The pilot's flight model (from-seaglider's hydrodynamics).
    "HD_A",
    "HD_B",
    "HD_C",
];

/// Which of the basestation's DAC estimates is the glider's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BasestationDac {
    /// The hydrodynamic-model DAC (`depth_avg_curr_north/east`).
    #[default]
    Hydrodynamic,
    /// The glide-slope-model DAC (`depth_avg_curr_north_gsm/east_gsm`).
    GlideSlope,
}

fn damaged(file: &str, e: netcdf_reader::Error) -> IoError {
    IoError::NetCdf {
        file: file.to_string(),
        variable: String::new(),
        message: format!("not a readable NetCDF file (truncated or damaged?): {e}"),
    }
}

/// An open basestation file with its name for errors.
struct Nc {
    file: String,
    nc: NcFile,
}

/// The least size a NetCDF-3 (classic or 64-bit offset) file's header
/// implies: the end of its last fixed variable, and of the last record of
/// its record variables (record stride taken unpadded, so a bound from
/// below). `None` for NetCDF-4 (HDF5 checks its own structure).
fn classic_size(nc: &NcFile) -> Option<u64> {
    let numrecs = nc.as_classic()?.numrecs();
    let vars = nc.variables().ok()?;
    let stride: u64 = vars
        .iter()
        .filter(|v| v.is_record_var)
        .map(|v| v.record_size)
        .sum();
    let end = |v: &netcdf_reader::NcVariable| {
        if v.is_record_var {
            numrecs.checked_sub(1).map_or(0, |r| {
                v.data_offset
                    .saturating_add(r.saturating_mul(stride))
                    .saturating_add(v.record_size)
            })
        } else {
            v.data_offset.saturating_add(v._data_size)
        }
    };
    vars.iter().map(end).max()
}

impl Nc {
    fn open(path: &Path) -> Result<Self, IoError> {
        let file = path.display().to_string();
        let nc = NcFile::open(path).map_err(|e| damaged(&file, e))?;
        let len = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
        Self::checked(nc, file, len)
    }

    /// A file held in memory, `name` naming it in messages.
    fn from_bytes(bytes: &[u8], name: &str) -> Result<Self, IoError> {
        let nc = NcFile::from_bytes(bytes).map_err(|e| damaged(name, e))?;
        Self::checked(nc, name.to_string(), bytes.len() as u64)
    }

    /// The open file, once its header is read whole and a classic file is
    /// found to be as long (`len` bytes) as its header says.
    fn checked(nc: NcFile, file: String, len: u64) -> Result<Self, IoError> {
        // Listing the variables reads the whole header: a cut file fails here.
        nc.variables().map_err(|e| damaged(&file, e))?;
        if let Some(need) = classic_size(&nc)
            && len < need
        {
            return Err(IoError::NetCdf {
                file: file.clone(),
                variable: String::new(),
                message: format!(
                    "cut short: {len} bytes, where its header's dimensions need at least {need} ({:.0} % of it is there)",
                    100.0 * len as f64 / need as f64
                ),
            });
        }
        Ok(Self { file, nc })
    }

    fn err(&self, var: &str, message: impl Into<String>) -> IoError {
        IoError::NetCdf {
            file: self.file.clone(),
            variable: var.to_string(),
            message: message.into(),
        }
    }

    fn has(&self, var: &str) -> bool {
        self.nc.variable(var).is_ok()
    }

    /// A numeric variable, scale/offset applied and fill values as NaN.
    fn values(&self, var: &str) -> Result<Vec<f64>, IoError> {
        let a = self
            .nc
            .read_variable_unpacked_masked(var)
            .map_err(|e| self.err(var, format!("cannot read: {e}")))?;
        Ok(a.iter().copied().collect())
    }

    fn opt_values(&self, var: &str) -> Result<Option<Vec<f64>>, IoError> {
        if self.has(var) {
            self.values(var).map(Some)
        } else {
            Ok(None)
        }
    }

    /// A numeric scalar, `None` when absent or NaN.
    fn scalar(&self, var: &str) -> Result<Option<f64>, IoError> {
        Ok(self
            .opt_values(var)?
            .and_then(|v| v.first().copied())
            .filter(|x| !x.is_nan()))
    }

    /// A character variable as text, `None` when absent.
    fn text(&self, var: &str) -> Result<Option<String>, IoError> {
        if !self.has(var) {
            return Ok(None);
        }
        let s = self
            .nc
            .read_variable_as_string(var)
            .map_err(|e| self.err(var, format!("cannot read as text: {e}")))?;
        Ok(Some(s.trim_matches(char::from(0)).trim().to_string()))
    }

    /// The `units` attribute of a variable.
    fn units(&self, var: &str) -> Option<String> {
        let v = self.nc.variable(var).ok()?;
        v.attribute("units")?.value.as_string()
    }

    /// A record variable: present, as long as `n`, every value finite.
    fn records(&self, var: &str, n: usize) -> Result<Vec<f64>, IoError> {
        if !self.has(var) {
            return Err(self.err(var, "missing variable"));
        }
        let v = self.values(var)?;
        if v.len() != n {
            return Err(self.err(var, format!("{} values, `time` has {n}", v.len())));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.err(var, format!("record {i} is {} (not a number)", v[i])));
        }
        Ok(v)
    }

    /// The `log_*` variables as the `.log` lines they came from: text
    /// variables already starting with `$` as they are, other text as
    /// `$NAME,text`, numbers as `$NAME,value`.
    fn log_file(&self) -> Result<LogFile, IoError> {
        let vars = self
            .nc
            .variables()
            .map_err(|e| self.err("variables", format!("cannot list: {e}")))?;
        let mut text = String::new();
        for v in vars {
            let Some(name) = v.name().strip_prefix("log_") else {
                continue;
            };
            // Only the lines the readers use (a file has ~450; reading
            // them all triples the time per file).
            if !LOG_LINES_USED.contains(&name) {
                continue;
            }
            let line = if v.ndim() == 0 {
                match self.scalar(v.name())? {
                    Some(x) => format!("${name},{x}"),
                    None => continue,
                }
            } else {
                match self.nc.read_variable_as_string(v.name()) {
                    Ok(s) => {
                        let s = s.trim_matches(char::from(0)).trim();
                        if s.starts_with('$') {
                            s.to_string()
                        } else {
                            format!("${name},{s}")
                        }
                    }
                    // A numeric array (not a `.log` line).
                    Err(_) => continue,
                }
            };
            text.push_str(&line);
            text.push('\n');
        }
        Ok(LogFile::parse(&text, &self.file))
    }
}

/// Reads one basestation dive file.
pub fn read_dive(path: &Path, opts: &ReadOptions) -> Result<RawDive, IoError> {
    dive_of(&Nc::open(path)?, opts)
}

/// Reads one basestation dive file held in memory, as [`read_dive`] reads
/// it from disk; `name` names it in messages. The fuzz targets' entry point.
pub fn read_dive_from_bytes(
    bytes: &[u8],
    name: &str,
    opts: &ReadOptions,
) -> Result<RawDive, IoError> {
    dive_of(&Nc::from_bytes(bytes, name)?, opts)
}

/// Reads the vehicle constants of a file held in memory, as
/// [`calib_constants`] reads them from disk. The fuzz targets' entry point.
pub fn calib_constants_from_bytes(bytes: &[u8], name: &str) -> Result<Vec<(String, f64)>, IoError> {
    constants_of(&Nc::from_bytes(bytes, name)?)
}

fn dive_of(f: &Nc, opts: &ReadOptions) -> Result<RawDive, IoError> {
    let lf = f.log_file()?;
    let id = match f.scalar("log_DIVE")? {
        Some(d) => d,
        None => f
            .scalar("trajectory")?
            .ok_or_else(|| f.err("log_DIVE", "missing variable (the dive number)"))?,
    };
    if !(id >= 0.0 && id.fract() == 0.0 && id <= u32::MAX as f64) {
        return Err(f.err("log_DIVE", format!("`{id}` is not a dive number")));
    }
    let samples = samples(f, opts)?;
    let mut raw =
        dive_from_log(&lf, id as u32, samples, f.file.clone()).map_err(|e| as_variable(f, e))?;
    if let Some((first_s, start, end)) = gps_fixes(f)? {
        raw.dive.first_fix_time_s = first_s;
        raw.dive.start_fix = start;
        raw.dive.end_fix = end;
        if let Some(c) = &mut raw.counter {
            c.time_s = end.time_s;
        }
    }
    let (pumps, pitches) = gc_moves(f, &lf).map_err(|e| as_variable(f, e))?;
    if !pumps.is_empty() || !pitches.is_empty() {
        let log = raw.dive.devices.get_or_insert_with(DeviceLog::default);
        log.pump_moves = pumps;
        log.pitch_moves = pitches;
    }
    let (n, e) = match opts.basestation_dac {
        BasestationDac::Hydrodynamic => ("depth_avg_curr_north", "depth_avg_curr_east"),
        BasestationDac::GlideSlope => ("depth_avg_curr_north_gsm", "depth_avg_curr_east_gsm"),
    };
    if let (Some(north_mps), Some(east_mps)) = (f.scalar(n)?, f.scalar(e)?) {
        for (var, v) in [(n, north_mps), (e, east_mps)] {
            if !(v.abs() < 10.0) {
                return Err(f.err(var, format!("{v} m/s is not a current")));
            }
        }
        raw.dive.own_dac = Some(Current {
            north_mps,
            east_mps,
        });
        raw.dive.own_dac_qc = match f.text("depth_avg_curr_qc")? {
            Some(q) if !q.is_empty() => Some(
                q.parse::<u8>()
                    .map_err(|_| f.err("depth_avg_curr_qc", format!("`{q}` is not a QC flag")))?,
            ),
            _ => None,
        };
    }
    Ok(raw)
}

/// An error about a `.log` line rebuilt from a `log_*` variable, as an
/// error about that variable (the rebuilt text has no lines of its own).
fn as_variable(f: &Nc, e: IoError) -> IoError {
    match e {
        IoError::Invalid { path, message, .. } => {
            let name = path.trim_start_matches('$');
            f.err(&format!("log_{name}"), message)
        }
        e => e,
    }
}

/// The records: time, depth, pitch, true heading, optional glide angle.
fn samples(f: &Nc, opts: &ReadOptions) -> Result<Vec<Sample>, IoError> {
    if !f.has("time") {
        return Err(f.err("time", "missing variable (the records' times)"));
    }
    if let Some(u) = f.units("time")
        && !u.starts_with("seconds since 1970")
    {
        return Err(f.err(
            "time",
            format!("units `{u}`: expected seconds since 1970-1-1"),
        ));
    }
    let time = f.values("time")?;
    let n = time.len();
    let time = f.records("time", n)?;
    let depth = f.records("depth", n)?;
    if let Some(u) = f.units("depth")
        && !matches!(u.as_str(), "m" | "meter" | "meters" | "metre" | "metres")
    {
        return Err(f.err("depth", format!("units `{u}`: expected meters")));
    }
    let pitch = f.records("eng_pitchAng", n)?;
    let head = f.records("eng_head", n)?;
    let var = match opts.magnetic_variation_deg {
        Some(v) => v,
        None => f.scalar("magnetic_variation")?.ok_or_else(|| {
            f.err(
                "magnetic_variation",
                "missing (the heading is magnetic): give --magnetic-variation",
            )
        })?,
    };
    if !(var.abs() <= 180.0) {
        return Err(f.err(
            "magnetic_variation",
            format!("{var} degrees is not a variation"),
        ));
    }
    let glide = if opts.basestation_glide_angle {
        glide_angles(f, &time)?
    } else {
        vec![None; n]
    };
    if let Some(i) = (1..n).find(|&i| !(time[i] > time[i - 1])) {
        return Err(f.err(
            "time",
            format!(
                "record {i}: time {} does not increase (previous {})",
                time[i],
                time[i - 1]
            ),
        ));
    }
    Ok((0..n)
        .map(|i| Sample {
            time_s: time[i],
            depth_m: depth[i],
            pitch_deg: pitch[i],
            heading_deg: (head[i] + var).rem_euclid(360.0),
            glide_angle_deg: glide[i],
        })
        .collect())
}

/// The basestation's hydrodynamic-model glide angle at each record time:
/// on the records' own dimension, or interpolated from the CTD's
/// (`ctd_time`); `None` where the basestation has none (NaN).
fn glide_angles(f: &Nc, time: &[f64]) -> Result<Vec<Option<f64>>, IoError> {
    let Some(g) = f.opt_values("glide_angle")? else {
        return Err(f.err(
            "glide_angle",
            "missing variable (asked for by --basestation-glide-angle)",
        ));
    };
    let ok = |x: f64| (x.is_finite() && x.abs() <= 90.0).then_some(x);
    if g.len() == time.len() {
        return Ok(g.into_iter().map(ok).collect());
    }
    let t = f
        .opt_values("ctd_time")?
        .filter(|t| t.len() == g.len())
        .ok_or_else(|| {
            f.err(
                "glide_angle",
                "not on the records' dimension and no `ctd_time` of its length",
            )
        })?;
    Ok(time
        .iter()
        .map(|&x| {
            let k = t.partition_point(|&c| c < x);
            if k < t.len() && t[k] == x {
                return ok(g[k]);
            }
            if k == 0 || k == t.len() {
                return None;
            }
            let (a, b) = (ok(g[k - 1])?, ok(g[k])?);
            let w = (x - t[k - 1]) / (t[k] - t[k - 1]);
            Some(a + w * (b - a))
        })
        .collect())
}

/// GPS1's time, s, GPS2 and the final fix.
type GpsFixes = (Option<f64>, Fix, Fix);

/// GPS1's time (where it is a time no later than GPS2's: it only bounds
/// the surface period), GPS2 and the final fix from the `log_gps_*` arrays
/// (GPS1, GPS2, GPS).
fn gps_fixes(f: &Nc) -> Result<Option<GpsFixes>, IoError> {
    let (Some(t), Some(la), Some(lo)) = (
        f.opt_values("log_gps_time")?,
        f.opt_values("log_gps_lat")?,
        f.opt_values("log_gps_lon")?,
    ) else {
        return Ok(None);
    };
    if t.len() != 3 || la.len() != 3 || lo.len() != 3 {
        return Ok(None);
    }
    let fix = |i: usize| -> Result<Fix, IoError> {
        let fx = Fix {
            time_s: t[i],
            lat_deg: la[i],
            lon_deg: lo[i],
        };
        match super::csv::fix_problem(&fx) {
            Some(m) => Err(f.err(&format!("log_gps_lat/lon/time[{i}]"), m)),
            None => Ok(fx),
        }
    };
    let first = Some(t[0]).filter(|x| x.is_finite() && *x <= t[1]);
    Ok(Some((first, fix(1)?, fix(2)?)))
}

/// The `$GC` table's pump, bleed and pitch moves from the `gc_*` variables.
fn gc_moves(f: &Nc, lf: &LogFile) -> Result<(Vec<PumpMove>, Vec<PitchMove>), IoError> {
    if !f.has("gc_st_secs") {
        return Ok((Vec::new(), Vec::new()));
    }
    let st = f.values("gc_st_secs")?;
    let n = st.len();
    let col = |v: &str| -> Result<Vec<f64>, IoError> {
        let x = f.values(v)?;
        if x.len() != n {
            return Err(f.err(v, format!("{} values, `gc_st_secs` has {n}", x.len())));
        }
        if let Some(i) = x.iter().position(|x| !x.is_finite()) {
            return Err(f.err(v, format!("move {i} is {} (not a number)", x[i])));
        }
        Ok(x)
    };
    let (depth, vs, vi, vv) = (
        col("gc_depth")?,
        col("gc_vbd_secs")?,
        col("gc_vbd_i")?,
        col("gc_vbd_volts")?,
    );
    let (ad, a0, a1) = (
        col("gc_vbd_ad")?,
        col("gc_vbd_pot1_ad_start")?,
        col("gc_vbd_pot2_ad_start")?,
    );
    let (ps, pi, pv) = (
        col("gc_pitch_secs")?,
        col("gc_pitch_i")?,
        col("gc_pitch_volts")?,
    );
    let cnv = lf
        .scalar("VBD_CNV")?
        .unwrap_or(-1.0 / super::sg249::DEFAULT_VBD_COUNTS_PER_CC.abs());
    let mut pumps = Vec::new();
    let mut pitches = Vec::new();
    for i in 0..n {
        let secs = vs[i].abs();
        let vol_cc = (ad[i] - 0.5 * (a0[i] + a1[i])) * cnv;
        if secs > 0.0 && vol_cc != 0.0 {
            pumps.push(PumpMove {
                depth_m: depth[i],
                duration_s: secs,
                volume_m3: vol_cc * 1e-6,
                power_w: vi[i] * vv[i],
            });
        }
        if ps[i] > 0.0 {
            pitches.push(PitchMove {
                time_s: st[i],
                duration_s: ps[i],
                power_w: pi[i] * pv[i],
            });
        }
    }
    Ok((pumps, pitches))
}

/// The file's `log_*` variables as the `.log` lines they came from.
pub(crate) fn log_lines(path: &Path) -> Result<LogFile, IoError> {
    Nc::open(path)?.log_file()
}

/// What a basestation file says about its glider beyond the dive: the
/// glider's own CTD density profile and its name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GliderFacts {
    /// (depth m, in-situ density kg/m^3) of every CTD record with both
    /// (`ctd_depth` with `density_insitu`, else `density`).
    pub ctd_density: Vec<(f64, f64)>,
    /// The density variable read (`density_insitu` or `density`).
    pub density_variable: Option<String>,
    /// The glider, e.g. `SG249` (global `platform_id`).
    pub platform: Option<String>,
    /// The mission or project (global `project`, else `mission`).
    pub mission: Option<String>,
    /// (VBD oil volume cc, the basestation's buoyancy g, density kg/m^3,
    /// depth m) at each CTD record with all four: `eng_vbdCC` (relative to
    /// `$C_VBD`) interpolated from the engineering records' `time` to
    /// `ctd_time`, with `buoyancy` and the density read above. Where the
    /// glider is neutral (`logs::envelope::neutral_vbd_cc`).
    pub vbd_buoyancy: Vec<(f64, f64, f64, f64)>,
}

/// The CTD density profile and the glider's name of a basestation file.
pub fn glider_facts(path: &Path) -> Result<GliderFacts, IoError> {
    let f = Nc::open(path)?;
    let attr = |n: &str| {
        f.nc.global_attribute(n)
            .ok()
            .and_then(|a| a.value.as_string())
            .map(|s| s.trim_matches(char::from(0)).trim().to_string())
            .filter(|s| !s.is_empty())
    };
    let mut out = GliderFacts {
        platform: attr("platform_id"),
        mission: attr("project").or_else(|| attr("mission")),
        ..Default::default()
    };
    let var = ["density_insitu", "density"].into_iter().find(|v| f.has(v));
    if let (Some(var), true) = (var, f.has("ctd_depth")) {
        let (z, r) = (f.values("ctd_depth")?, f.values(var)?);
        if z.len() == r.len() {
            if let (Some(b), Some(tc), Some(te), Some(vb)) = (
                f.opt_values("buoyancy")?,
                f.opt_values("ctd_time")?,
                f.opt_values("time")?,
                f.opt_values("eng_vbdCC")?,
            ) && b.len() == r.len()
                && tc.len() == r.len()
                && te.len() == vb.len()
            {
                out.vbd_buoyancy = crate::logs::envelope::vbd_at(&te, &vb, &tc)
                    .into_iter()
                    .zip(b.iter().zip(&r).zip(&z))
                    .filter_map(|(v, ((&b, &r), &z))| Some((v?, b, r, z)))
                    .collect();
            }
            out.ctd_density = z.into_iter().zip(r).collect();
            out.density_variable = Some(var.to_string());
        }
    }
    Ok(out)
}

/// The file's vehicle constants: every numeric `sg_cal_NAME` as (NAME, value).
pub fn calib_constants(path: &Path) -> Result<Vec<(String, f64)>, IoError> {
    constants_of(&Nc::open(path)?)
}

fn constants_of(f: &Nc) -> Result<Vec<(String, f64)>, IoError> {
    let vars =
        f.nc.variables()
            .map_err(|e| f.err("variables", format!("cannot list: {e}")))?;
    let mut out = Vec::new();
    for v in vars {
        if let Some(name) = v.name().strip_prefix("sg_cal_")
            && v.ndim() == 0
            && let Some(x) = f.scalar(v.name())?
        {
            out.push((name.to_string(), x));
        }
    }
    Ok(out)
}

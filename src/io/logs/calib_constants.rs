//! Seaglider `sg_calib_constants.m` (MATLAB assignments, `name = value;`)
//! read as numbers by name.
//!
//! Active assignments are what the basestation uses. Pilots also keep the
//! glider's own constants commented out (`% hd_a=3.836E-03;% FM_ignore`, so
//! that the basestation's flight-model regression does not start from
//! them); those are kept apart, the `FM_ignore`-labelled ones first, and a
//! caller that takes one says so.

use std::collections::BTreeMap;
use std::path::Path;

use super::csv::{bad, read_text};
use crate::io::IoError;

/// One assignment: its line and value.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// 1-based line.
    pub line: usize,
    /// The value as written (numbers are parsed on use).
    pub text: String,
}

/// The assignments of a constants file.
#[derive(Debug, Clone, Default)]
pub struct CalibConstants {
    /// The file, for errors.
    pub file: String,
    /// Active assignments by name (a later one replaces an earlier one, as
    /// MATLAB runs them).
    pub active: BTreeMap<String, Assignment>,
    /// Commented-out assignments by name: the `FM_ignore`-labelled ones
    /// first, then the rest, each in file order.
    pub commented: BTreeMap<String, Vec<Assignment>>,
}

/// Where a value came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// An active assignment at this line.
    Active(usize),
    /// A commented-out assignment at this line.
    Commented(usize),
}

/// Splits `code` into `name = value` statements (`;` or `,` separated),
/// leaving out anything that is not a plain assignment.
fn statements(code: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    // Split on ';' outside quotes.
    let (mut cur, mut quoted) = (String::new(), false);
    let mut parts = Vec::new();
    for c in code.chars() {
        match c {
            '\'' => {
                quoted = !quoted;
                cur.push(c);
            }
            ';' if !quoted => parts.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    parts.push(cur);
    for p in parts {
        let Some((name, value)) = p.split_once('=') else {
            continue;
        };
        let name = name.trim();
        let ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
            && name.chars().next().is_some_and(|c| c.is_ascii_alphabetic());
        if ok && !value.trim().is_empty() && !value.contains('=') {
            out.push((name.to_string(), value.trim().to_string()));
        }
    }
    out
}

/// The code part of a line (before a `%` outside quotes) and the comment.
fn split_comment(line: &str) -> (&str, Option<&str>) {
    let mut quoted = false;
    for (i, c) in line.char_indices() {
        match c {
            '\'' => quoted = !quoted,
            '%' if !quoted => return (&line[..i], Some(&line[i + 1..])),
            _ => {}
        }
    }
    (line, None)
}

impl CalibConstants {
    /// Parses the text of a constants file.
    pub fn parse(text: &str, file: &str) -> Self {
        let mut c = CalibConstants {
            file: file.to_string(),
            ..Default::default()
        };
        let mut labelled: BTreeMap<String, Vec<Assignment>> = BTreeMap::new();
        let mut plain: BTreeMap<String, Vec<Assignment>> = BTreeMap::new();
        for (i, l) in text.lines().enumerate() {
            let line = i + 1;
            let (code, comment) = split_comment(l);
            for (n, v) in statements(code) {
                c.active.insert(n, Assignment { line, text: v });
            }
            let Some(comment) = comment else { continue };
            // A commented-out assignment: `%  name=value;% FM_ignore ...`.
            let body = comment.trim_start_matches('%');
            let (inner, tail) = split_comment(body);
            let fm = tail.is_some_and(|t| t.contains("FM_ignore"));
            for (n, v) in statements(inner) {
                let a = Assignment { line, text: v };
                if fm {
                    labelled.entry(n).or_default().push(a);
                } else {
                    plain.entry(n).or_default().push(a);
                }
            }
        }
        for (n, mut v) in labelled {
            v.extend(plain.remove(&n).unwrap_or_default());
            c.commented.insert(n, v);
        }
        for (n, v) in plain {
            c.commented.insert(n, v);
        }
        c
    }

    /// Reads a constants file.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        let c = Self::parse(&read_text(path)?, &path.display().to_string());
        // An empty, binary or wholly commented file assigns nothing: the
        // vehicle would be made of the defaults (another glider's values).
        if c.active.is_empty() {
            return Err(IoError::NotFound(format!(
                "{}: no assignment (`name = value;` outside a comment): an empty, binary or fully commented sg_calib_constants.m gives no vehicle",
                c.file
            )));
        }
        Ok(c)
    }

    fn number(&self, name: &str, a: &Assignment) -> Result<f64, IoError> {
        a.text
            .trim_matches(|c| c == '\'' || c == ' ')
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                bad(
                    &self.file,
                    a.line,
                    name,
                    format!(
                        "`{}` is not a number (glider-plan reads plain numbers)",
                        a.text
                    ),
                )
            })
    }

    /// An active number; `None` when the file does not assign it. A value
    /// that is not a plain number is an error at its line.
    pub fn active_number(&self, name: &str) -> Result<Option<(f64, usize)>, IoError> {
        match self.active.get(name) {
            Some(a) => Ok(Some((self.number(name, a)?, a.line))),
            None => Ok(None),
        }
    }

    /// The first commented-out number (`FM_ignore`-labelled first).
    pub fn commented_number(&self, name: &str) -> Option<(f64, usize)> {
        self.commented
            .get(name)?
            .iter()
            .find_map(|a| self.number(name, a).ok().map(|v| (v, a.line)))
    }

    /// A text value (`id_str='561'`).
    pub fn text(&self, name: &str) -> Option<String> {
        self.active
            .get(name)
            .map(|a| a.text.trim().trim_matches('\'').trim().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn active_commented_and_labelled_assignments() {
        let c = CalibConstants::parse(
            "  mass=53.959;% kg\n%  volmax=53109;% FM_ignore % cc\n%    glider_length=2;\n%     glider_length=1.8;% FM_ignore\nid_str='5;61'; rho0 = 1028 ; % x=1\nbad = 1 + ;\n",
            "c.m",
        );
        assert_eq!(c.active_number("mass").unwrap(), Some((53.959, 1)));
        assert_eq!(c.active_number("volmax").unwrap(), None);
        assert_eq!(c.commented_number("volmax"), Some((53109.0, 2)));
        // The FM_ignore-labelled value comes first, though later in the file.
        assert_eq!(c.commented_number("glider_length"), Some((1.8, 4)));
        assert_eq!(c.text("id_str").as_deref(), Some("5;61"));
        assert_eq!(c.active_number("rho0").unwrap(), Some((1028.0, 5)));
        assert_eq!(c.commented_number("x"), Some((1.0, 5)));
        let e = c.active_number("bad").unwrap_err().to_string();
        assert!(e.contains("c.m:6") && e.contains("bad"), "{e}");
    }
}

/// What a dive's log says about the vehicle (from `--log`).
#[derive(Debug, Clone, Default)]
pub struct LogFacts {
    /// The log file.
    pub file: String,
    /// `$DEVICES` names with their mean currents, mA.
    pub device_ma: Vec<(String, f64)>,
    /// `$SENSORS` names with mean current (mA) and on-time (s).
    pub sensors: Vec<(String, f64, f64)>,
    /// Battery volts (`$24V_AH`).
    pub volts: Option<f64>,
    /// Pitch A/D counts per s (`$PITCH_AD_RATE`) and cm per count (`$PITCH_CNV`).
    pub pitch_rate: Option<(f64, f64)>,
    /// The dive as read (devices, `$GC` moves, records).
    pub dive: Option<crate::logs::Dive>,
    /// The `.nc`'s vehicle constants (`sg_cal_NAME`), when the log is a `.nc`.
    pub sg_cal: Vec<(String, f64)>,
}

impl LogFacts {
    /// Reads a `.log` (with its `.eng` beside it) or a basestation `.nc`.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        let is_nc = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("nc"));
        let (lf, raw, sg_cal) = if is_nc {
            (
                super::basestation::log_lines(path)?,
                super::basestation::read_dive(path, &super::ReadOptions::default())?,
                super::basestation::calib_constants(path)?,
            )
        } else {
            let (eng, log) = (path.with_extension("eng"), path.with_extension("log"));
            let lf =
                super::seaglider::LogFile::parse(&read_text(&log)?, &log.display().to_string());
            (
                lf,
                super::seaglider::read_pair(&eng, &log, 0.0)?,
                Vec::new(),
            )
        };
        let table = |names: &str, ma: &str| -> Result<Vec<(String, f64, f64)>, IoError> {
            let (Some(n), Some(m)) = (lf.get(names), lf.get(ma)) else {
                return Ok(Vec::new());
            };
            let secs = lf.get(&ma.replace("MAMPS", "SECS")).map(|e| e.2.clone());
            let num = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
            Ok(n.2
                .iter()
                .enumerate()
                .filter(|(_, name)| name.as_str() != "nil")
                .filter_map(|(i, name)| {
                    let a = num(m.2.get(i)?)?;
                    let s = secs.as_ref().and_then(|s| num(s.get(i)?)).unwrap_or(0.0);
                    Some((name.clone(), a, s))
                })
                .collect())
        };
        Ok(Self {
            file: path.display().to_string(),
            device_ma: table("DEVICES", "DEVICE_MAMPS")?
                .into_iter()
                .map(|(n, a, _)| (n, a))
                .collect(),
            sensors: table("SENSORS", "SENSOR_MAMPS")?,
            volts: lf.counter("24V_AH")?.map(|c| c.0),
            pitch_rate: match (lf.scalar("PITCH_AD_RATE")?, lf.scalar("PITCH_CNV")?) {
                (Some(r), Some(c)) => Some((r, c)),
                _ => None,
            },
            dive: Some(raw.dive),
            sg_cal,
        })
    }
}

/// A Seaglider vehicle file from its constants (and a dive's log), with a
/// warning for every value that had to be defaulted or was taken from a
/// commented-out line. Defaults are the built-in `seaglider` (SG561).
pub fn seaglider_vehicle(
    c: &CalibConstants,
    log: Option<&LogFacts>,
) -> Result<(crate::model::Vehicle, Vec<String>), IoError> {
    let mut v = crate::model::Vehicle::builtin("seaglider").expect("built-in seaglider");
    let base = v.clone();
    let mut cs = Constants {
        c,
        log,
        warn: Vec::new(),
    };
    let mass = cs.get("mass")?;
    let rho0 = cs.get("rho0")?;
    let length = cs.get("glider_length")?;
    let (hd_a, hd_b, hd_c) = (cs.get("hd_a")?, cs.get("hd_b")?, cs.get("hd_c")?);
    let rho0 = match rho0 {
        Some(r) => cs.range("rho0", r, 990.0, 1060.0)?,
        None => {
            cs.defaulted(
                "rho0 (for the lift and drag mapping)",
                "1028.025 kg/m^3".into(),
            );
            1028.025
        }
    };
    let l = match length {
        Some(x) => cs.range("glider_length", x, 0.5, 5.0)?,
        None => {
            cs.defaulted("glider_length", "1.8 m".into());
            1.8
        }
    };
    hydrodynamics(&mut cs, &mut v, &base, rho0, l, (hd_a, hd_b, hd_c))?;
    mass_and_ballast(&mut cs, &mut v, &base, mass, rho0)?;
    pumps(&mut cs, &mut v, &base)?;
    if let Some(t) = cs.get("therm_expan")? {
        cs.warn.push(format!(
            "therm_expan = {t}: not used (the model has no hull thermal expansion)"
        ));
    }
    from_log(&mut v, &base, log, &mut cs.warn);
    if let Some(l) = log {
        super::pilot::envelope_from_log(&mut v, Path::new(&l.file), rho0, &mut cs.warn)?;
    }
    let id = c.text("id_str").unwrap_or_default();
    v.name = if id.is_empty() {
        "Seaglider".into()
    } else {
        format!("Seaglider SG{id}")
    };
    v.description = format!(
        "Made by glider-plan vehicle from-seaglider from {}{} (K_L, K_D, K_D0 from hd_a, hd_c, hd_b with rho0 = {rho0} kg/m^3 and l = {l} m, K_D0 at 0.25 m/s; see docs/validation.md). Defaulted or commented-out values: {}.",
        c.file,
        log.map(|l| format!(" and {}", l.file)).unwrap_or_default(),
        cs.warn.len()
    );
    Ok((v, cs.warn))
}

/// The Seaglider flight model (Eriksen et al. 2001) as the ECM's lift and
/// drag coefficients, from hd_a, hd_b, hd_c with density `rho0` (kg/m^3)
/// and hull length `l` (m).
fn hydrodynamics(
    cs: &mut Constants,
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
    rho0: f64,
    l: f64,
    (hd_a, hd_b, hd_c): (Option<f64>, Option<f64>, Option<f64>),
) -> Result<(), IoError> {
    // L = q l^2 hd_a alpha, D = q l^2 (hd_b q^-1/4 + hd_c alpha^2), q = rho V^2/2,
    // alpha in degrees.
    let deg = 180.0 / std::f64::consts::PI;
    let h = &mut v.hydrodynamics;
    match hd_a {
        Some(a) => h.k_l_kg_per_m_rad = rho0 * l * l * cs.range("hd_a", a, 1e-5, 1.0)? * deg / 2.0,
        None => cs.defaulted(
            "hydrodynamics.k_l_kg_per_m_rad",
            base.hydrodynamics.k_l_kg_per_m_rad.to_string(),
        ),
    }
    match hd_c {
        Some(x) => {
            h.k_d_kg_per_m_rad2 = rho0 * l * l * cs.range("hd_c", x, 0.0, 1.0)? * deg * deg / 2.0
        }
        None => cs.defaulted(
            "hydrodynamics.k_d_kg_per_m_rad2",
            base.hydrodynamics.k_d_kg_per_m_rad2.to_string(),
        ),
    }
    match hd_b {
        Some(b) => {
            // Exact at V_REF; the Seaglider's profile drag grows as V^1.5.
            const V_REF_MPS: f64 = 0.25;
            h.k_d0_kg_per_m = rho0
                * l
                * l
                * cs.range("hd_b", b, 1e-5, 1.0)?
                * (rho0 * V_REF_MPS * V_REF_MPS / 2.0).powf(-0.25)
                / 2.0
        }
        None => cs.defaulted(
            "hydrodynamics.k_d0_kg_per_m",
            base.hydrodynamics.k_d0_kg_per_m.to_string(),
        ),
    }
    Ok(())
}

/// The mass, the hull compressibility and the ballast range.
fn mass_and_ballast(
    cs: &mut Constants,
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
    mass: Option<f64>,
    rho0: f64,
) -> Result<(), IoError> {
    match mass {
        Some(m) => {
            let m = cs.range("mass", m, 10.0, 500.0)?;
            v.mass.stationary_mass_kg = m - v.mass.moving_mass_kg;
            cs.warn.push(format!(
                "mass.moving_mass_kg = {}: defaulted (the battery pack; not in the constants), stationary mass = mass - that",
                v.mass.moving_mass_kg
            ));
        }
        None => cs.defaulted(
            "mass.stationary_mass_kg",
            base.mass.stationary_mass_kg.to_string(),
        ),
    }
    match (cs.get("volmax")?, cs.get("abs_compress")?) {
        (Some(vol), Some(k)) => {
            // cc x 1/dbar, a dbar taken as a metre.
            v.mass.hull_compressibility_m3_per_m = cs.range("volmax", vol, 1e3, 1e6)?
                * 1e-6
                * cs.range("abs_compress", k, 0.0, 1e-3)?;
        }
        _ => cs.defaulted(
            "mass.hull_compressibility_m3_per_m (needs volmax and abs_compress)",
            base.mass.hull_compressibility_m3_per_m.to_string(),
        ),
    }
    match (
        cs.get("vbd_min_cnts")?,
        cs.get("vbd_max_cnts")?,
        cs.get("vbd_cnts_per_cc")?,
    ) {
        (Some(lo), Some(hi), Some(k)) if k != 0.0 && hi > lo => {
            // Half the VBD's range either side of neutral.
            v.limits.ballast_max_kg = 0.5 * (hi - lo) / k.abs() * 1e-6 * rho0;
        }
        _ => cs.defaulted(
            "limits.ballast_max_kg (needs vbd_min_cnts, vbd_max_cnts, vbd_cnts_per_cc)",
            base.limits.ballast_max_kg.to_string(),
        ),
    }
    Ok(())
}

/// The pump's power and flow lines.
fn pumps(
    cs: &mut Constants,
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
) -> Result<(), IoError> {
    let p = &mut v.power;
    match (cs.get("pump_power_intercept")?, cs.get("pump_power_slope")?) {
        (Some(a), Some(b)) => {
            p.pump_power.intercept_w = cs.range("pump_power_intercept", a, 0.01, 500.0)?;
            p.pump_power.slope_w_per_m = cs.range("pump_power_slope", b, -1.0, 1.0)?;
        }
        _ => cs.defaulted("power.pump_power", format!("{:?}", base.power.pump_power)),
    }
    match (cs.get("pump_rate_intercept")?, cs.get("pump_rate_slope")?) {
        (Some(a), Some(b)) => {
            // cc/s and cc/s per dbar.
            p.pump_flow.intercept_m3_per_s =
                cs.range("pump_rate_intercept", a, 1e-3, 100.0)? * 1e-6;
            p.pump_flow.slope_m3_per_s_per_m = cs.range("pump_rate_slope", b, -1.0, 1.0)? * 1e-6;
        }
        _ => cs.defaulted("power.pump_flow", format!("{:?}", base.power.pump_flow)),
    }
    Ok(())
}

/// The constants of a `.m` file (and a dive's log) as `seaglider_vehicle`
/// reads them, with the warnings so far.
struct Constants<'a> {
    c: &'a CalibConstants,
    log: Option<&'a LogFacts>,
    warn: Vec<String>,
}

impl Constants<'_> {
    /// The log's `sg_cal_<name>` and the log's file name.
    fn sg_cal(&self, n: &str) -> Option<(f64, String)> {
        self.log.and_then(|l| {
            l.sg_cal
                .iter()
                .find(|(k, _)| k == n)
                .map(|(_, x)| (*x, l.file.clone()))
        })
    }

    /// A constant: active in the .m, else the .nc's sg_cal_*, else commented out.
    fn get(&mut self, name: &str) -> Result<Option<f64>, IoError> {
        let c = self.c;
        if let Some((x, _)) = c.active_number(name)? {
            return Ok(Some(x));
        }
        if let Some((x, f)) = self.sg_cal(name) {
            self.warn.push(format!(
                "{name} = {x}: not in {}; taken from {f}'s sg_cal_{name}",
                c.file
            ));
            return Ok(Some(x));
        }
        if let Some((x, line)) = c.commented_number(name) {
            self.warn.push(format!(
                "{name} = {x}: taken from a commented-out line ({}:{line}); the basestation does not use it",
                c.file
            ));
            return Ok(Some(x));
        }
        Ok(None)
    }

    fn defaulted(&mut self, path: &str, value: String) {
        self.warn.push(format!(
            "{path} = {value}: defaulted (built-in seaglider, SG561)"
        ));
    }

    /// `x` if in lo..=hi, else an error on the constant's line.
    fn range(&self, name: &str, x: f64, lo: f64, hi: f64) -> Result<f64, IoError> {
        let c = self.c;
        if (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            let line = c
                .active
                .get(name)
                .map(|a| a.line)
                .or_else(|| {
                    c.commented
                        .get(name)
                        .and_then(|a| a.first())
                        .map(|a| a.line)
                })
                .unwrap_or(0);
            Err(bad(
                &c.file,
                line,
                name,
                format!("{x} is outside {lo}..{hi}"),
            ))
        }
    }
}

/// The powers and sensors a dive's log gives.
fn from_log(
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
    log: Option<&LogFacts>,
    warn: &mut Vec<String>,
) {
    use crate::logs::DeviceRole;
    let default = |warn: &mut Vec<String>, path: &str, value: String| {
        warn.push(format!(
            "{path} = {value}: defaulted (built-in seaglider, SG561; give --log)"
        ));
    };
    let Some(l) = log else {
        for (p, x) in [
            ("power.valve_power_w", base.power.valve_power_w),
            ("power.valve_flow_m3_per_s", base.power.valve_flow_m3_per_s),
            (
                "power.pitch_motor_power.intercept_w",
                base.power.pitch_motor_power.intercept_w,
            ),
            (
                "power.pitch_mass_speed_mps",
                base.power.pitch_mass_speed_mps,
            ),
            ("power.control_power_w", base.power.control_power_w),
            ("power.comms_power_w", base.power.comms_power_w),
        ] {
            default(warn, p, x.to_string());
        }
        default(warn, "sensors", format!("{} of SG561", base.sensors.len()));
        return;
    };
    let volts = l.volts.unwrap_or_else(|| {
        warn.push("battery volts: no $24V_AH in the log; 14.5 V assumed".into());
        14.5
    });
    let ma = |pred: &dyn Fn(&str) -> bool| {
        l.device_ma
            .iter()
            .filter(|(n, _)| pred(n))
            .map(|(_, a)| *a)
            .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))))
    };
    let p = &mut v.power;
    match ma(&|n| super::device_role(n) == DeviceRole::Valve) {
        Some(a) => p.valve_power_w = a * 1e-3 * volts,
        None => default(
            warn,
            "power.valve_power_w",
            base.power.valve_power_w.to_string(),
        ),
    }
    match ma(&|n| super::device_role(n) == DeviceRole::Comms).filter(|a| *a > 0.0) {
        Some(a) => p.comms_power_w = a * 1e-3 * volts,
        None => default(
            warn,
            "power.comms_power_w",
            base.power.comms_power_w.to_string(),
        ),
    }
    match l.pitch_rate {
        // counts/s x cm/count.
        Some((r, c)) if r > 0.0 && c != 0.0 => p.pitch_mass_speed_mps = r * c.abs() * 1e-2,
        _ => default(
            warn,
            "power.pitch_mass_speed_mps",
            base.power.pitch_mass_speed_mps.to_string(),
        ),
    }
    let dive = l.dive.as_ref();
    let moves = dive.and_then(|d| d.devices.as_ref());
    let pitch: Vec<_> = moves
        .map(|m| m.pitch_moves.iter().filter(|m| m.power_w > 0.0).collect())
        .unwrap_or_default();
    if pitch.is_empty() {
        match ma(&|n| super::device_role(n) == DeviceRole::Pitch) {
            Some(a) => p.pitch_motor_power.intercept_w = a * 1e-3 * volts,
            None => default(
                warn,
                "power.pitch_motor_power.intercept_w",
                base.power.pitch_motor_power.intercept_w.to_string(),
            ),
        }
    } else {
        let t: f64 = pitch.iter().map(|m| m.duration_s).sum();
        p.pitch_motor_power.intercept_w =
            pitch.iter().map(|m| m.power_w * m.duration_s).sum::<f64>() / t;
    }
    p.pitch_motor_power.slope_w_per_deg = 0.0;
    let bleeds: Vec<_> = moves
        .map(|m| {
            m.pump_moves
                .iter()
                .filter(|m| m.volume_m3 < 0.0 && m.duration_s > 1.0)
                .collect()
        })
        .unwrap_or_default();
    if bleeds.is_empty() {
        default(
            warn,
            "power.valve_flow_m3_per_s",
            base.power.valve_flow_m3_per_s.to_string(),
        );
    } else {
        let t: f64 = bleeds.iter().map(|m| m.duration_s).sum();
        p.valve_flow_m3_per_s = bleeds.iter().map(|m| -m.volume_m3).sum::<f64>() / t;
    }
    let span = dive
        .map(|d| d.end_fix.time_s - d.start_fix.time_s)
        .unwrap_or(0.0);
    let control = moves
        .map(|m| m.energy_j(DeviceRole::Control))
        .unwrap_or(0.0);
    if span > 0.0 && control > 0.0 {
        p.control_power_w = control / span;
    } else {
        default(
            warn,
            "power.control_power_w",
            base.power.control_power_w.to_string(),
        );
    }
    // Sensors: power while on; one 1 s sample per (depth profiled / on-time).
    let profiled = 2.0 * dive.map(|d| d.max_depth_m()).unwrap_or(0.0);
    let sensors: Vec<crate::model::vehicle::Sensor> = l
        .sensors
        .iter()
        .filter(|(_, a, s)| *a > 0.0 && *s > 0.0)
        .map(|(n, a, s)| crate::model::vehicle::Sensor {
            name: n.clone(),
            power_w: a * 1e-3 * volts,
            sample_depth_interval_m: if profiled > 0.0 { profiled / s } else { 0.0 },
            sample_time_s: 1.0,
        })
        .collect();
    if sensors.is_empty() {
        default(
            warn,
            "sensors",
            format!("{} of SG561 (the log has no sensor on)", base.sensors.len()),
        );
    } else {
        v.sensors = sensors;
    }
}

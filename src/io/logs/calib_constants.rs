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

use super::calib_sources::Constants;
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

    /// The commented-out number in force: the last one in the file, as
    /// MATLAB would take it were the lines live (pilots append each new
    /// flight-model regression below the older ones).
    pub fn commented_number(&self, name: &str) -> Option<(f64, usize)> {
        self.commented_number_at(name, true)
    }

    /// The last commented-out number (`last`), or the first as read before
    /// issue 20 (`FM_ignore`-labelled first, then file order).
    pub fn commented_number_at(&self, name: &str, last: bool) -> Option<(f64, usize)> {
        let mut all = self
            .commented
            .get(name)?
            .iter()
            .filter_map(|a| self.number(name, a).ok().map(|v| (v, a.line)));
        if last {
            all.max_by_key(|a| a.1)
        } else {
            all.next()
        }
    }

    /// A text value (`id_str='561'`).
    pub fn text(&self, name: &str) -> Option<String> {
        self.active
            .get(name)
            .map(|a| a.text.trim().trim_matches('\'').trim().to_string())
    }
}

/// What a dive's log says about the vehicle (from `--log`).
#[derive(Debug, Clone, Default)]
pub struct LogFacts {
    /// The log file (with any further dives', for messages).
    pub file: String,
    /// The first dive's file, whose `.log` the envelope is read from.
    pub path: std::path::PathBuf,
    /// `$DEVICES` names with their mean currents, mA.
    pub device_ma: Vec<(String, f64)>,
    /// `$SENSORS` names with mean current (mA) and on-time (s).
    pub sensors: Vec<(String, f64, f64)>,
    /// The battery counters per pack (each device's volts).
    pub packs: super::seaglider::PackCounters,
    /// Pitch A/D counts per s (`$PITCH_AD_RATE`) and cm per count (`$PITCH_CNV`).
    pub pitch_rate: Option<(f64, f64)>,
    /// The depth the glider aborts a dive at (`$D_ABORT`), m.
    pub d_abort_m: Option<f64>,
    /// The pilot's flight parameters (`$HD_A`, `$HD_B`, `$HD_C`) as
    /// (`hd_a`, value), ...
    pub pilot: Vec<(String, f64)>,
    /// The dive as read (devices, `$GC` moves, records).
    pub dive: Option<crate::logs::Dive>,
    /// The `.nc`'s vehicle constants (`sg_cal_NAME`), when the log is a `.nc`.
    pub sg_cal: Vec<(String, f64)>,
    /// The `.nc`'s CTD density profile and glider name (empty for a `.log`).
    pub glider: super::basestation::GliderFacts,
    /// The buoyancy moves (`$GC`) of this dive and of any further dives given.
    pub pump_moves: Vec<crate::logs::PumpMove>,
}

impl LogFacts {
    /// Adds what further dives of the same glider say: their CTD records
    /// (a deeper profile), their buoyancy moves (the pump's lines over more
    /// depths) and their `$D_ABORT` (the deepest the pilot allowed).
    pub fn add_dive(&mut self, other: LogFacts) {
        self.glider.ctd_density.extend(other.glider.ctd_density);
        self.glider.vbd_buoyancy.extend(other.glider.vbd_buoyancy);
        if self.glider.density_variable.is_none() {
            self.glider.density_variable = other.glider.density_variable;
        }
        self.pump_moves.extend(other.pump_moves);
        self.d_abort_m = match (self.d_abort_m, other.d_abort_m) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        self.file = format!("{} (+ {})", self.file, other.file);
    }

    /// Reads a `.log` (with its `.eng` beside it) or a basestation `.nc`.
    pub fn read(path: &Path) -> Result<Self, IoError> {
        let is_nc = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("nc"));
        let (lf, raw, sg_cal, glider) = if is_nc {
            (
                super::basestation::log_lines(path)?,
                super::basestation::read_dive(path, &super::ReadOptions::default())?,
                super::basestation::calib_constants(path)?,
                super::basestation::glider_facts(path)?,
            )
        } else {
            let (eng, log) = (path.with_extension("eng"), path.with_extension("log"));
            let lf =
                super::seaglider::LogFile::parse(&read_text(&log)?, &log.display().to_string());
            (
                lf,
                super::seaglider::read_pair(&eng, &log, 0.0)?,
                Vec::new(),
                Default::default(),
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
        let mut pilot = Vec::new();
        for n in ["HD_A", "HD_B", "HD_C"] {
            if let Some(x) = lf.scalar(n)? {
                pilot.push((n.to_ascii_lowercase(), x));
            }
        }
        Ok(Self {
            file: path.display().to_string(),
            path: path.to_path_buf(),
            device_ma: table("DEVICES", "DEVICE_MAMPS")?
                .into_iter()
                .map(|(n, a, _)| (n, a))
                .collect(),
            sensors: table("SENSORS", "SENSOR_MAMPS")?,
            packs: lf.pack_counters()?,
            pitch_rate: match (lf.scalar("PITCH_AD_RATE")?, lf.scalar("PITCH_CNV")?) {
                (Some(r), Some(c)) => Some((r, c)),
                _ => None,
            },
            d_abort_m: lf.scalar("D_ABORT")?.filter(|d| *d > 0.0),
            pilot,
            pump_moves: raw
                .dive
                .devices
                .as_ref()
                .map(|d| d.pump_moves.clone())
                .unwrap_or_default(),
            dive: Some(raw.dive),
            sg_cal,
            glider,
        })
    }
}

/// A Seaglider vehicle file from its constants (`c`, the `.m`) and a dive's
/// log (a `.nc` alone will do: its `sg_cal_*` are the constants), with the
/// warnings: one line per kind of value that did not come from an active
/// assignment (the `.nc`'s, commented-out lines', defaulted ones).
/// Defaults are the built-in `seaglider` (SG561). `without` turns fixes
/// off (research: `--without`, see [`crate::logs::own_vehicle::Fix`]).
pub fn seaglider_vehicle(
    c: Option<&CalibConstants>,
    log: Option<&LogFacts>,
    without: &crate::logs::own_vehicle::Without,
) -> Result<(crate::model::Vehicle, Vec<String>), IoError> {
    use crate::logs::own_vehicle::Fix;
    if c.is_none() && log.is_none_or(|l| l.sg_cal.is_empty()) {
        return Err(IoError::NotFound(
            "no constants: give the glider's sg_calib_constants.m or a basestation .nc with --log (its sg_cal_* are the constants)".into(),
        ));
    }
    let mut v = crate::model::Vehicle::builtin("seaglider").expect("built-in seaglider");
    let base = v.clone();
    let mut cs = Constants {
        c,
        log,
        without: without.clone(),
        ..Default::default()
    };
    let mass = cs.get("mass")?;
    let rho0 = cs.get("rho0")?;
    let length = cs.get("glider_length")?;
    let flight = cs.flight_model()?;
    let rho0 = match rho0 {
        Some(r) => cs.range("rho0", r, 990.0, 1060.0)?,
        None => {
            cs.defaulted("rho0 (for the lift and drag mapping)", "1028.025 kg/m^3");
            1028.025
        }
    };
    let l = match length {
        Some(x) => cs.range("glider_length", x, 0.5, 5.0)?,
        None => {
            cs.defaulted("glider_length", "1.8 m");
            1.8
        }
    };
    hydrodynamics(&mut cs, &mut v, &base, rho0, l, flight)?;
    mass_and_ballast(&mut cs, &mut v, &base, mass, rho0)?;
    pumps(&mut cs, &mut v, &base)?;
    pump_table(&mut cs, &mut v);
    let volmax = cs.get("volmax")?;
    if let Some(t) = cs.get("therm_expan")? {
        cs.notes.push(format!(
            "therm_expan = {t} /degC: not modelled (the hull's {:.1} cc per degC of water colder than temp_ref; no temperature in the model)",
            t * volmax.unwrap_or(0.0)
        ));
    }
    from_log(&mut cs, &mut v, &base);
    environment(&mut cs, &mut v, &base);
    if let Some(l) = log {
        let neutral = crate::logs::envelope::neutral_vbd_cc(&l.glider.vbd_buoyancy)
            .filter(|_| !cs.off(Fix::NeutralCap));
        super::pilot::envelope_from_log(&mut v, &l.path, rho0, neutral, &mut cs.notes)?;
    }
    if !without.is_empty() {
        cs.notes.push(format!(
            "research: fixes turned off ({}): the behaviour before issues 20 and 21 (docs/validation.md)",
            without.names()
        ));
    }
    let name = glider_name(c, log);
    v.name = name;
    v.description = format!(
        "Made by glider-plan vehicle from-seaglider from {} (K_L, K_D, K_D0 from hd_a, hd_c, hd_b, hd_s = {} with rho0 = {rho0} kg/m^3 and l = {l} m, K_D0 exact at 0.25 m/s; see docs/validation.md). Defaulted: {}.",
        [c.map(|c| c.file.clone()), log.map(|l| l.file.clone())]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .join(" and "),
        flight[3].unwrap_or(-0.25),
        if cs.defaulted.is_empty() {
            "nothing".to_string()
        } else {
            cs.defaulted.join(", ")
        }
    );
    Ok((v, cs.warnings()))
}

/// "Seaglider SG249 (NANOOS Apr-2024)": the `.nc`'s `platform_id` and
/// project, else the `.m`'s `id_str` and `mission_title`.
fn glider_name(c: Option<&CalibConstants>, log: Option<&LogFacts>) -> String {
    let g = log.map(|l| &l.glider);
    let id = g
        .and_then(|g| g.platform.clone())
        .or_else(|| c.and_then(|c| c.text("id_str")).map(|s| format!("SG{s}")))
        .filter(|s| !s.is_empty());
    let mission = g
        .and_then(|g| g.mission.clone())
        .or_else(|| c.and_then(|c| c.text("mission_title")))
        .filter(|s| !s.is_empty());
    match (id, mission) {
        (Some(i), Some(m)) => format!("Seaglider {i} ({m})"),
        (Some(i), None) => format!("Seaglider {i}"),
        _ => "Seaglider".into(),
    }
}

/// The Seaglider flight model as the ECM's lift and drag coefficients
/// (`logs::own_vehicle::flight_model_coefficients`), from hd_a, hd_b,
/// hd_c, hd_s with density `rho0` (kg/m^3) and hull length `l` (m); a
/// missing coefficient is the built-in's.
fn hydrodynamics(
    cs: &mut Constants,
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
    rho0: f64,
    l: f64,
    [hd_a, hd_b, hd_c, hd_s]: [Option<f64>; 4],
) -> Result<(), IoError> {
    // Exact at V_REF when hd_s != 0.
    const V_REF_MPS: f64 = 0.25;
    let hd_s = match hd_s {
        Some(s) if !cs.off(crate::logs::own_vehicle::Fix::HdS) => cs.range("hd_s", s, -1.0, 0.5)?,
        _ => -0.25,
    };
    let x = |cs: &Constants, n: &str, x: Option<f64>, lo: f64| -> Result<f64, IoError> {
        x.map_or(Ok(f64::NAN), |x| cs.range(n, x, lo, 1.0))
    };
    let set = [
        x(cs, "hd_a", hd_a, 1e-5)?,
        x(cs, "hd_b", hd_b, 1e-5)?,
        x(cs, "hd_c", hd_c, 0.0)?,
        hd_s,
    ];
    let (k_l, k_d, k_d0) =
        crate::logs::own_vehicle::flight_model_coefficients(set, rho0, l, V_REF_MPS);
    let h = &mut v.hydrodynamics;
    let b = &base.hydrodynamics;
    for (value, slot, was, path) in [
        (
            k_l,
            &mut h.k_l_kg_per_m_rad,
            b.k_l_kg_per_m_rad,
            "k_l_kg_per_m_rad",
        ),
        (
            k_d,
            &mut h.k_d_kg_per_m_rad2,
            b.k_d_kg_per_m_rad2,
            "k_d_kg_per_m_rad2",
        ),
        (k_d0, &mut h.k_d0_kg_per_m, b.k_d0_kg_per_m, "k_d0_kg_per_m"),
    ] {
        if value.is_finite() {
            *slot = value;
        } else {
            cs.defaulted(&format!("hydrodynamics.{path}"), was);
        }
    }
    // The stall limit of this glider's own lift and drag (docs/margins.md).
    if cs.off(crate::logs::own_vehicle::Fix::OwnStall) {
        cs.defaulted(
            "limits.max_attack_deg (own-stall off)",
            base.limits.max_attack_deg.unwrap_or(f64::NAN),
        );
    } else {
        v.limits.max_attack_deg = Some((v.derived_max_attack_deg() * 10.0).floor() / 10.0);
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
            cs.defaulted(
                "mass.moving_mass_kg (the battery pack; stationary mass = mass - that)",
                v.mass.moving_mass_kg,
            );
        }
        None => cs.defaulted("mass.stationary_mass_kg", base.mass.stationary_mass_kg),
    }
    // The basestation's abs_compress pairs with its density_insitu (no
    // pressure term); the sheet's commented-out value does not.
    let nc_k = cs.sg_cal("abs_compress").filter(|_| {
        !cs.off(crate::logs::own_vehicle::Fix::NcCompress)
            && cs.c.is_some_and(|c| !c.active.contains_key("abs_compress"))
    });
    let k = match nc_k {
        Some(k) => {
            cs.from_nc.push(format!("abs_compress = {k}"));
            Some(k)
        }
        None => cs.get("abs_compress")?,
    };
    match (cs.get("volmax")?, k) {
        (Some(vol), Some(k)) => {
            // cc x 1/dbar, a dbar taken as a metre.
            v.mass.hull_compressibility_m3_per_m = cs.range("volmax", vol, 1e3, 1e6)?
                * 1e-6
                * cs.range("abs_compress", k, 0.0, 1e-3)?;
        }
        _ => cs.defaulted(
            "mass.hull_compressibility_m3_per_m (needs volmax and abs_compress)",
            base.mass.hull_compressibility_m3_per_m,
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
        _ => match cs
            .log
            .filter(|_| !cs.off(crate::logs::own_vehicle::Fix::NeutralCap))
            .and_then(|l| crate::logs::envelope::flown_vbd_half_span_cc(&l.glider.vbd_buoyancy))
        {
            Some(half) => {
                v.limits.ballast_max_kg = half * 1e-6 * rho0;
                cs.notes.push(format!(
                    "limits.ballast_max_kg = {:.4} kg: half the {:.0} cc of vbdCC the dives flew (no vbd_min_cnts, vbd_max_cnts, vbd_cnts_per_cc)",
                    v.limits.ballast_max_kg,
                    2.0 * half
                ));
            }
            None => cs.defaulted(
                "limits.ballast_max_kg (needs vbd_min_cnts, vbd_max_cnts, vbd_cnts_per_cc)",
                base.limits.ballast_max_kg,
            ),
        },
    }
    Ok(())
}

/// The pump's power and flow lines: the constants' when active (or the
/// `.nc`'s), else the dive's own `$GC` moves, else commented-out lines.
fn pumps(
    cs: &mut Constants,
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
) -> Result<(), IoError> {
    let names = [
        "pump_power_intercept",
        "pump_power_slope",
        "pump_rate_intercept",
        "pump_rate_slope",
    ];
    let live = names.iter().all(|n| cs.live(n));
    let moves = cs.log.map(|l| l.pump_moves.as_slice()).unwrap_or_default();
    use crate::logs::own_vehicle::Fix;
    let fit = crate::logs::own_vehicle::pump_lines(moves).filter(|_| !cs.off(Fix::PumpGc));
    // A fit over moves at one depth has no slope: the constants' lines
    // (even commented out, the glider's sheet) are better then.
    let spans = fit.is_some_and(|f| f.depth_range_m.1 - f.depth_range_m.0 >= 200.0)
        || cs.off(Fix::PumpSpan);
    let sheet = names
        .iter()
        .all(|n| cs.commented_number(n).is_some() || cs.sg_cal(n).is_some());
    if !live
        && (spans || !sheet)
        && let Some(fit) = fit
    {
        v.power.pump_power = fit.power;
        v.power.pump_flow = fit.flow;
        cs.notes.push(format!(
            "pump lines from the dive's own $GC table ({} pumping moves at {:.0}-{:.0} m): {:.2} W + {:.5} W/m, {:.3} cc/s + {:.6} cc/s/m",
            fit.moves,
            fit.depth_range_m.0,
            fit.depth_range_m.1,
            fit.power.intercept_w,
            fit.power.slope_w_per_m,
            fit.flow.intercept_m3_per_s * 1e6,
            fit.flow.slope_m3_per_s_per_m * 1e6
        ));
        return Ok(());
    }
    let p = &mut v.power;
    match (cs.get(names[0])?, cs.get(names[1])?) {
        (Some(a), Some(b)) => {
            p.pump_power.intercept_w = cs.range(names[0], a, 0.01, 500.0)?;
            p.pump_power.slope_w_per_m = cs.range(names[1], b, -1.0, 1.0)?;
        }
        _ => cs.defaulted("power.pump_power", format!("{:?}", base.power.pump_power)),
    }
    match (cs.get(names[2])?, cs.get(names[3])?) {
        (Some(a), Some(b)) => {
            // cc/s and cc/s per dbar.
            p.pump_flow.intercept_m3_per_s = cs.range(names[2], a, 1e-3, 100.0)? * 1e-6;
            p.pump_flow.slope_m3_per_s_per_m = cs.range(names[3], b, -1.0, 1.0)? * 1e-6;
        }
        _ => cs.defaulted("power.pump_flow", format!("{:?}", base.power.pump_flow)),
    }
    Ok(())
}

/// The pump's power and flow per depth from the dives' own `$GC` moves
/// (`own_vehicle::pump_table`), the lines kept as the fallback.
fn pump_table(cs: &mut Constants, v: &mut crate::model::Vehicle) {
    use crate::logs::own_vehicle::{Fix, PUMP_TABLE_BIN_M, pump_table};
    if cs.off(Fix::PumpTable) {
        return;
    }
    let moves = cs.log.map(|l| l.pump_moves.as_slice()).unwrap_or_default();
    match pump_table(moves, PUMP_TABLE_BIN_M, 200.0) {
        Some(t) => {
            let rows: Vec<String> = t
                .iter()
                .map(|r| {
                    format!(
                        "{:.0} m {:.1} W {:.2} cc/s ({:.1} J/cc)",
                        r.depth_m,
                        r.power_w,
                        r.flow_m3_per_s * 1e6,
                        r.power_w / r.flow_m3_per_s * 1e-6
                    )
                })
                .collect();
            cs.notes.push(format!(
                "power.pump_table from the dives' own $GC moves ({} m bins): {}; the lines above are kept, unused",
                PUMP_TABLE_BIN_M,
                rows.join(", ")
            ));
            v.power.pump_table = Some(t);
        }
        None => cs.notes.push(
            "no power.pump_table: the dives' $GC moves deeper than 10 m do not span 200 m in two or more 50 m bins (give more dives' files as --log); the pump lines are used".into(),
        ),
    }
}

/// The density profile from the glider's own CTD (the `.nc`), and the
/// rated depth from `$D_ABORT`.
fn environment(cs: &mut Constants, v: &mut crate::model::Vehicle, base: &crate::model::Vehicle) {
    use crate::logs::own_vehicle::Fix;
    let log = cs.log;
    match log
        .and_then(|l| l.d_abort_m)
        .filter(|_| !cs.off(Fix::OwnDepth))
    {
        Some(d) => v.limits.rated_depth_m = Some(d),
        None => cs.defaulted(
            "limits.rated_depth_m (no $D_ABORT)",
            base.limits.rated_depth_m.unwrap_or(0.0),
        ),
    }
    let extend = v.limits.rated_depth_m.unwrap_or(0.0);
    let table = log.filter(|_| !cs.off(Fix::OwnDensity)).and_then(|l| {
        crate::logs::own_vehicle::density_profile(&l.glider.ctd_density, 10.0, extend)
    });
    match (table, log) {
        (Some(t), Some(l)) => {
            let deepest = t.depth_m.iter().rev().nth(1).copied().unwrap_or(0.0);
            cs.notes.push(format!(
                "density from the glider's own CTD ({}'s {}): {:.1} kg/m^3 at the surface, {:.1} at {:.0} m; continued on its deepest 100 m's gradient to {:.0} m ({:.1})",
                l.file,
                l.glider.density_variable.as_deref().unwrap_or("density"),
                t.density_kg_per_m3[0],
                t.density_kg_per_m3[t.density_kg_per_m3.len() - 2],
                deepest,
                t.depth_m.last().copied().unwrap_or(0.0),
                t.density_kg_per_m3.last().copied().unwrap_or(0.0),
            ));
            v.environment.density = crate::model::DensityModel::Table(t);
        }
        _ => cs.defaulted(
            "environment.density (no CTD density in the log: give the dive's .nc)",
            "1027.3 + 0.0045 z kg/m^3",
        ),
    }
}

/// The powers and sensors a dive's log gives, each device at its pack's volts.
fn from_log(cs: &mut Constants, v: &mut crate::model::Vehicle, base: &crate::model::Vehicle) {
    use crate::logs::DeviceRole;
    let Some(l) = cs.log else {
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
            cs.defaulted(&format!("{p} (give --log)"), x);
        }
        cs.defaulted(
            "sensors (give --log)",
            format!("{} of SG561", base.sensors.len()),
        );
        return;
    };
    if l.packs.high.is_none() {
        cs.notes
            .push("battery volts: no $24V_AH in the log; 14.5 V assumed".into());
    }
    // With `two-packs` off, every device at the motors' (24 V) pack's volts.
    let one_pack = cs.off(crate::logs::own_vehicle::Fix::TwoPacks);
    let volts =
        |role: DeviceRole| match l
            .packs
            .volts(if one_pack { DeviceRole::Pump } else { role })
        {
            x if x > 0.0 => x,
            _ => 14.5,
        };
    if l.packs.two_packs && !one_pack {
        cs.notes.push(format!(
            "two battery packs: motors at {:.2} V ($24V_AH), electronics, sensors and radio at {:.2} V ($10V_AH)",
            volts(DeviceRole::Pump),
            volts(DeviceRole::Control)
        ));
    }
    let ma = |pred: &dyn Fn(&str) -> bool| {
        l.device_ma
            .iter()
            .filter(|(n, _)| pred(n))
            .map(|(_, a)| *a)
            .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))))
    };
    let role_ma = |r: DeviceRole| ma(&|n| super::device_role(n) == r);
    let p = &mut v.power;
    match role_ma(DeviceRole::Valve) {
        Some(a) => p.valve_power_w = a * 1e-3 * volts(DeviceRole::Valve),
        None => cs.defaulted("power.valve_power_w", base.power.valve_power_w),
    }
    match role_ma(DeviceRole::Comms).filter(|a| *a > 0.0) {
        Some(a) => p.comms_power_w = a * 1e-3 * volts(DeviceRole::Comms),
        None => cs.defaulted(
            "power.comms_power_w (no Iridium current in this dive's log)",
            base.power.comms_power_w,
        ),
    }
    match l.pitch_rate {
        // counts/s x cm/count.
        Some((r, c)) if r > 0.0 && c != 0.0 => p.pitch_mass_speed_mps = r * c.abs() * 1e-2,
        _ => cs.defaulted(
            "power.pitch_mass_speed_mps",
            base.power.pitch_mass_speed_mps,
        ),
    }
    let dive = l.dive.as_ref();
    let moves = dive.and_then(|d| d.devices.as_ref());
    let pitch: Vec<_> = moves
        .map(|m| m.pitch_moves.iter().filter(|m| m.power_w > 0.0).collect())
        .unwrap_or_default();
    if pitch.is_empty() {
        match role_ma(DeviceRole::Pitch) {
            Some(a) => p.pitch_motor_power.intercept_w = a * 1e-3 * volts(DeviceRole::Pitch),
            None => cs.defaulted(
                "power.pitch_motor_power.intercept_w",
                base.power.pitch_motor_power.intercept_w,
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
        cs.defaulted("power.valve_flow_m3_per_s", base.power.valve_flow_m3_per_s);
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
        cs.defaulted("power.control_power_w", base.power.control_power_w);
    }
    sensors(cs, v, base, l, volts(DeviceRole::Sensor));
}

/// The log's sensors, each continuous at its mean power over the dive's
/// flight (its power while on times its on-time over the flight time):
/// the science file samples them in time, so their energy follows time.
fn sensors(
    cs: &mut Constants,
    v: &mut crate::model::Vehicle,
    base: &crate::model::Vehicle,
    l: &LogFacts,
    volts: f64,
) {
    let flight_s = l
        .dive
        .as_ref()
        .and_then(|d| Some(d.samples.last()?.time_s - d.samples.first()?.time_s))
        .unwrap_or(0.0);
    let mut duties = Vec::new();
    let sampled = cs.off(crate::logs::own_vehicle::Fix::SensorDuty);
    let max_depth_m = l.dive.as_ref().map(|d| d.max_depth_m()).unwrap_or(0.0);
    let sensors: Vec<crate::model::vehicle::Sensor> = l
        .sensors
        .iter()
        .filter(|(_, a, s)| *a > 0.0 && *s > 0.0)
        .map(|(n, a, s)| {
            let on_w = a * 1e-3 * volts;
            if sampled {
                // Before issue 20: power while on, sampled in depth.
                let (dz, dt) = crate::logs::own_vehicle::sampled_sensor_spacing(max_depth_m, *s);
                duties.push(format!("{n} every {dz:.3} m"));
                return crate::model::vehicle::Sensor {
                    name: n.clone(),
                    power_w: on_w,
                    sample_depth_interval_m: dz,
                    sample_time_s: dt,
                };
            }
            let (power_w, duty) = crate::logs::own_vehicle::sensor_mean_power_w(on_w, *s, flight_s);
            duties.push(format!("{n} {:.0} %", 100.0 * duty));
            crate::model::vehicle::Sensor {
                name: n.clone(),
                power_w,
                sample_depth_interval_m: 0.0,
                sample_time_s: 0.0,
            }
        })
        .collect();
    if sensors.is_empty() {
        cs.defaulted(
            "sensors (the log has no sensor on)",
            format!("{} of SG561", base.sensors.len()),
        );
    } else {
        cs.notes.push(if sampled {
            format!(
                "sensors at their power while on, a 1 s sample every 2 z_max / on-time (sensor-duty off): {}",
                duties.join(", ")
            )
        } else {
            format!(
                "sensors continuous at their mean power over the dive's {flight_s:.0} s of flight (on-time / flight time: {})",
                duties.join(", ")
            )
        });
        v.sensors = sensors;
    }
}

//! Glider command files from a plan: what a pilot uploads. The plan is read
//! from the plan.json `optimize --output` writes; each format is one file
//! here ([`seaglider`], [`slocum`]) with a writer and a reader, and every
//! file is read back and checked against the plan before anything is
//! written (docs/export.md has the mappings).

pub mod seaglider;
pub mod slocum;

use super::{IoError, json};
use crate::model::Vehicle;
use crate::plan::doc::{PhaseDoc, PlanDoc, WaypointDoc};

// What any glider can fly: the bounds a plan is checked against before
// any file is written.
/// Most legs a plan may have to be exported (Seaglider `cmdfile.legNN`
/// numbers; Slocum's two-digit files stop at 99).
pub const MAX_LEGS: usize = 999;
/// Deepest target depth any glider is taken to, m (the deepest ocean).
pub const MAX_DEPTH_M: f64 = 12_000.0;
/// Largest arrival radius, m.
pub const MAX_RADIUS_M: f64 = 100_000.0;
/// Longest leg, m.
pub const MAX_LEG_M: f64 = 20_000_000.0;
/// Largest |oil| written whatever the vehicle, mL.
pub const MAX_OIL_ML: f64 = 5000.0;
/// Slack on the vehicle's ballast range (fraction of it): the plan's oil is
/// its ballast mass over the water's density, taken here at 1000 kg/m^3.
pub const BALLAST_TOLERANCE: f64 = 0.02;

/// Why a command file does not read, or an export does not read back to
/// its plan (the latter a bug, never the user's).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExportError {
    /// A Seaglider parameter is not in the text.
    #[error("${name} is missing")]
    MissingParameter {
        /// The parameter, without `$`.
        name: String,
    },
    /// A Seaglider parameter's value is not a number.
    #[error("line {line}: ${name},{value} is not a number")]
    NotANumber {
        /// 1-based line.
        line: usize,
        /// The parameter, without `$`.
        name: String,
        /// Its text.
        value: String,
    },
    /// A Seaglider parameter's value is not a whole number.
    #[error("line {line}: ${name},{value} is not a whole number")]
    NotWhole {
        /// 1-based line.
        line: usize,
        /// The parameter, without `$`.
        name: String,
        /// Its text.
        value: String,
    },
    /// A targets field is not `key=value`.
    #[error("line {line}: `{field}` is not key=value")]
    NotKeyValue {
        /// 1-based line.
        line: usize,
        /// The field.
        field: String,
    },
    /// A target lacks one of its fields.
    #[error("line {line}: a target needs lat=, lon=, radius= and goto=")]
    IncompleteTarget {
        /// 1-based line.
        line: usize,
    },
    /// The targets file reads back to another number of targets.
    #[error("targets: read {read} targets back, wrote {wrote}")]
    TargetCount {
        /// Targets read back.
        read: usize,
        /// Targets written.
        wrote: usize,
    },
    /// A target reads back to other values.
    #[error("targets: target {name} reads back as {found}")]
    TargetMismatch {
        /// The target written.
        name: String,
        /// What was read back (debug form).
        found: String,
    },
    /// A .ma argument line does not start with `b_arg:`.
    #[error("line {line}: expected `b_arg:`")]
    ExpectedArg {
        /// 1-based line.
        line: usize,
    },
    /// A .ma argument line lacks its name or value.
    #[error("line {line}: expected `b_arg: name(unit) value`")]
    ExpectedArgValue {
        /// 1-based line.
        line: usize,
    },
    /// A .ma argument's value is not a number.
    #[error("line {line}: `{value}` is not a number")]
    ArgNotANumber {
        /// 1-based line.
        line: usize,
        /// Its text.
        value: String,
    },
    /// A .ma waypoint line is not `lon lat` in DDDMM.MMMM.
    #[error("line {line}: expected `lon lat` in DDDMM.MMMM")]
    ExpectedLonLat {
        /// 1-based line.
        line: usize,
    },
    /// A .ma line outside any section.
    #[error("line {line}: `{text}` is outside any section")]
    OutsideSection {
        /// 1-based line.
        line: usize,
        /// The line.
        text: String,
    },
    /// More legs than Slocum's two-digit file numbers hold.
    #[error("Slocum .ma files are numbered 00-99: a plan of more than 99 legs needs splitting")]
    TooManyLegs,
    /// A file written does not read back to what was written.
    #[error("{file} does not read back as written")]
    NotReadBack {
        /// The file's name.
        file: String,
    },
    /// A file written does not read at all.
    #[error("{file}: {source}")]
    InFile {
        /// The file's name.
        file: String,
        /// Why.
        source: Box<ExportError>,
    },
}

/// A flyable leg: every value the exporters need, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportLeg {
    /// 1-based leg number.
    pub number: usize,
    /// Start waypoint name and position (lat, lon degrees).
    pub from: (String, f64, f64),
    /// End waypoint name and position.
    pub to: (String, f64, f64),
    /// Arrival radius at the end waypoint given by the mission, m.
    pub to_radius_m: Option<f64>,
    /// Leg length, m.
    pub length_m: f64,
    /// Dive depth, m.
    pub depth_m: f64,
    /// Descent and ascent.
    pub phases: [ExportPhase; 2],
    /// Whole dives.
    pub dives: u64,
    /// Fractional cycles.
    pub cycles: f64,
    /// Whether plan.json splits the leg (the export flies its main part).
    pub split: bool,
}

/// A phase with every setting present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportPhase {
    /// V_r, m/s.
    pub speed_mps: f64,
    /// |gamma|, degrees.
    pub gamma_abs_deg: f64,
    /// Pitch, degrees (signed).
    pub pitch_deg: f64,
    /// Oil relative to neutral, mL (signed).
    pub oil_ml: f64,
    /// Vertical speed, m/s.
    pub vertical_speed_mps: f64,
}

/// A plan ready to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportPlan {
    /// Mission name.
    pub name: String,
    /// Vehicle name.
    pub vehicle: String,
    /// Legs in order.
    pub legs: Vec<ExportLeg>,
    /// Height kept above the sea floor, m.
    pub altitude_m: f64,
}

/// One file to write: its name in the output directory and its text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportFile {
    /// File name (no directory).
    pub name: String,
    /// Contents.
    pub text: String,
}

/// Reads plan.json text and checks that every leg can be exported, the
/// ranges against the built-in vehicle the plan names (if it names one).
pub fn read_plan(text: &str, file: &str) -> Result<ExportPlan, IoError> {
    read_plan_for(text, file, None)
}

// Long because: one check after another, each naming its field.
/// [`read_plan`], the depth and oil checked against `vehicle` when given
/// (else against the built-in vehicle the plan names, if any): every value
/// finite and in range, the legs numbered 1, 2, 3, ...
pub fn read_plan_for(
    text: &str,
    file: &str,
    vehicle: Option<&Vehicle>,
) -> Result<ExportPlan, IoError> {
    let p: PlanDoc = json::parse_explained(text, file)?;
    let bad = |path: &str, msg: String| IoError::invalid(file, text, path, msg);
    if p.legs.is_empty() {
        return Err(bad("legs", "the plan has no legs".into()));
    }
    if p.legs.len() > MAX_LEGS {
        return Err(bad(
            "legs",
            format!(
                "the plan has {} legs; at most {MAX_LEGS} are exported (split it)",
                p.legs.len()
            ),
        ));
    }
    let named = vehicle
        .is_none()
        .then(|| Vehicle::builtin_named(&p.vehicle))
        .flatten();
    let limits = vehicle.or(named.as_ref());
    let rated = limits.and_then(|v| v.limits.rated_depth_m.map(|d| (v.name.as_str(), d)));
    // Largest |oil| the buoyancy engine moves, mL, and whose.
    let oil_max = limits.map(|v| {
        let mut ml = v.limits.ballast_max_kg / 1000.0 * 1e6;
        if let Some(o) = v.limits.oil_volume_max_m3 {
            ml = ml.min(o * 1e6);
        }
        (v.name.as_str(), ml * (1.0 + BALLAST_TOLERANCE))
    });
    let mut legs = Vec::with_capacity(p.legs.len());
    for (i, l) in p.legs.iter().enumerate() {
        let path = format!("legs[{i}]");
        if l.leg != i + 1 {
            return Err(bad(
                &format!("{path}.leg"),
                format!(
                    "leg numbers must run 1, 2, 3, ... in order: this is leg {} but is numbered {}",
                    i + 1,
                    l.leg
                ),
            ));
        }
        if !l.feasible {
            return Err(bad(
                &path,
                format!(
                    "leg {} cannot be flown ({}): nothing to export",
                    l.leg,
                    l.reason.as_deref().unwrap_or("infeasible")
                ),
            ));
        }
        let pos = |w: &WaypointDoc, end: &str| {
            let (lat, lon) = match (w.lat, w.lon) {
                (Some(lat), Some(lon)) => (lat, lon),
                _ => {
                    return Err(bad(
                        &format!("{path}.{end}"),
                        "glider command files need lat/lon waypoints (this plan uses x_m/y_m)"
                            .into(),
                    ));
                }
            };
            if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
                return Err(bad(
                    &format!("{path}.{end}.lat"),
                    format!("latitude {lat} is not within -90..90 degrees"),
                ));
            }
            if !(lon.is_finite() && (-180.0..=360.0).contains(&lon)) {
                return Err(bad(
                    &format!("{path}.{end}.lon"),
                    format!("longitude {lon} is not within -180..360 degrees"),
                ));
            }
            if let Some(r) = w.radius_m
                && !(r.is_finite() && r > 0.0 && r <= MAX_RADIUS_M)
            {
                return Err(bad(
                    &format!("{path}.{end}.radius_m"),
                    format!(
                        "arrival radius {r} m is not a positive length of at most {MAX_RADIUS_M} m"
                    ),
                ));
            }
            Ok((w.name.clone(), lat, lon))
        };
        let phase = |p: &Option<PhaseDoc>, name: &str| -> Result<ExportPhase, IoError> {
            let missing = || bad(&format!("{path}.{name}"), "missing or incomplete".into());
            let p = p.as_ref().ok_or_else(missing)?;
            let (Some(pitch), Some(oil)) = (p.pitch_deg, p.oil_ml) else {
                return Err(missing());
            };
            let ok = [p.speed_mps, p.gamma_deg, pitch, oil, p.vertical_speed_mps]
                .iter()
                .all(|v| v.is_finite())
                && p.speed_mps > 0.0
                && p.vertical_speed_mps > 0.0;
            if !ok {
                return Err(bad(
                    &format!("{path}.{name}"),
                    "speeds must be positive and every value finite".into(),
                ));
            }
            for (key, deg) in [("pitch_deg", pitch), ("gamma_deg", p.gamma_deg)] {
                if deg.abs() > 90.0 {
                    return Err(bad(
                        &format!("{path}.{name}.{key}"),
                        format!("{deg} degrees is not within -90..90"),
                    ));
                }
            }
            let oil_path = format!("{path}.{name}.oil_ml");
            if oil.abs() > MAX_OIL_ML {
                return Err(bad(
                    &oil_path,
                    format!("{oil} mL of oil is past any glider's pump (at most {MAX_OIL_ML} mL)"),
                ));
            }
            if let Some((who, max)) = oil_max
                && oil.abs() > max
            {
                return Err(bad(
                    &oil_path,
                    format!("{oil} mL of oil is past {who}'s ballast range (+-{max:.0} mL)"),
                ));
            }
            Ok(ExportPhase {
                speed_mps: p.speed_mps,
                gamma_abs_deg: p.gamma_deg.abs(),
                pitch_deg: pitch,
                oil_ml: oil,
                vertical_speed_mps: p.vertical_speed_mps,
            })
        };
        let depth = l
            .depth_m
            .filter(|d| d.is_finite() && *d > 0.0)
            .ok_or_else(|| bad(&format!("{path}.depth_m"), "missing or not positive".into()))?;
        if depth > MAX_DEPTH_M {
            return Err(bad(
                &format!("{path}.depth_m"),
                format!("{depth} m is deeper than any glider dives (at most {MAX_DEPTH_M} m)"),
            ));
        }
        if let Some((who, rating)) = rated
            && depth > rating * (1.0 + 1e-9)
        {
            return Err(bad(
                &format!("{path}.depth_m"),
                format!("{depth} m is past {who}'s rated depth of {rating} m"),
            ));
        }
        if !(l.length_m.is_finite() && l.length_m > 0.0 && l.length_m <= MAX_LEG_M) {
            return Err(bad(
                &format!("{path}.length_m"),
                format!(
                    "leg length {} m is not a positive length of at most {MAX_LEG_M} m",
                    l.length_m
                ),
            ));
        }
        let (Some(dives), Some(cycles)) = (l.dives, l.cycles) else {
            return Err(bad(&path, "dives and cycles are missing".into()));
        };
        legs.push(ExportLeg {
            number: l.leg,
            from: pos(&l.from, "from")?,
            to: pos(&l.to, "to")?,
            to_radius_m: l.to.radius_m,
            length_m: l.length_m,
            depth_m: depth,
            phases: [phase(&l.descent, "descent")?, phase(&l.ascent, "ascent")?],
            dives,
            cycles,
            split: l.split.unwrap_or(false),
        });
    }
    Ok(ExportPlan {
        name: p.name,
        vehicle: p.vehicle,
        legs,
        altitude_m: p.margins.altitude_m,
    })
}

/// Arrival radius at a leg's end: the mission's, or half the ground a dive
/// covers on the leg (a glider surfacing every dive is then sure to surface
/// inside it once), rounded up to 100 m and at least 500 m.
pub fn arrival_radius_m(leg: &ExportLeg) -> f64 {
    leg.to_radius_m.unwrap_or_else(|| {
        let per_dive = leg.length_m / leg.cycles.max(1e-9);
        (0.5 * per_dive / 100.0).ceil().max(5.0) * 100.0
    })
}

/// Degrees as the gliders write positions: sign, whole degrees, then
/// minutes with `decimals` places (DDMM.MMMM, DDDMM.MMMM).
pub fn deg_to_ddmm(deg: f64, decimals: usize) -> String {
    let scale = 10f64.powi(decimals as i32);
    // Round in minutes first so 59.99995' carries into the degrees.
    let total_min = (deg.abs() * 60.0 * scale).round() / scale;
    let d = (total_min / 60.0).floor();
    let m = total_min - 60.0 * d;
    let sign = if deg < 0.0 && total_min > 0.0 {
        "-"
    } else {
        ""
    };
    format!(
        "{sign}{}{:0w$.p$}",
        d as i64,
        m,
        w = decimals + 3,
        p = decimals
    )
}

/// Inverse of [`deg_to_ddmm`]: decimal degrees from [-]DDDMM.MMMM.
pub fn ddmm_to_deg(s: &str) -> Option<f64> {
    let v: f64 = s.trim().parse().ok()?;
    if !v.is_finite() {
        return None;
    }
    let a = v.abs();
    let d = (a / 100.0).trunc();
    let m = a - 100.0 * d;
    (m < 60.0).then(|| v.signum() * (d + m / 60.0))
}

/// Names as a glider takes them: letters, digits, `_` and `-` (anything
/// else becomes `_`), and unique (a repeat gets `_2`, `_3`, ...).
pub fn glider_names(names: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(names.len());
    for n in names {
        let mut s: String = n
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if s.is_empty() {
            s = "WP".into();
        }
        let base = s.clone();
        let mut k = 2;
        while out.contains(&s) {
            s = format!("{base}_{k}");
            k += 1;
        }
        out.push(s);
    }
    out
}

/// The waypoints of a plan in order: the first leg's start, then each
/// leg's end, as (name, lat, lon, radius m); each radius at most half of
/// the leg after it.
pub fn route(plan: &ExportPlan) -> Vec<(String, f64, f64, f64)> {
    let mut raw = Vec::with_capacity(plan.legs.len() + 1);
    let first = &plan.legs[0];
    raw.push((first.from.clone(), arrival_radius_m(first)));
    for (k, l) in plan.legs.iter().enumerate() {
        // No radius past half of the leg after it: a glider counting a
        // turning point reached sooner would cut the corner it turns.
        let r = arrival_radius_m(l);
        let r = plan
            .legs
            .get(k + 1)
            .map_or(r, |next| r.min(0.5 * next.length_m));
        raw.push((l.to.clone(), r));
    }
    let names = glider_names(&raw.iter().map(|r| r.0.0.clone()).collect::<Vec<_>>());
    raw.into_iter()
        .zip(names)
        .map(|(((_, lat, lon), r), n)| (n, lat, lon, r))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ddmm_round_trips_and_carries() {
        assert_eq!(deg_to_ddmm(18.1, 4), "1806.0000");
        assert_eq!(deg_to_ddmm(-70.5, 4), "-7030.0000");
        assert_eq!(deg_to_ddmm(112.45, 4), "11227.0000");
        // 59.99999' rounds to the next degree, not to "60.0000".
        assert_eq!(deg_to_ddmm(17.999_999_9, 4), "1800.0000");
        assert_eq!(deg_to_ddmm(-0.5, 4), "-030.0000");
        for v in [18.123_456, -45.987_654, 0.001, 179.999] {
            let back = ddmm_to_deg(&deg_to_ddmm(v, 4)).unwrap();
            assert!((back - v).abs() < 1e-4 / 60.0, "{v} -> {back}");
        }
        assert_eq!(ddmm_to_deg("1875.0"), None);
    }

    #[test]
    fn names_are_glider_safe_and_unique() {
        let n = glider_names(&["start".into(), "WP 1".into(), "start".into(), "".into()]);
        assert_eq!(n, vec!["start", "WP_1", "start_2", "WP"]);
    }
}

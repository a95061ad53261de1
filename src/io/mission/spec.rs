//! A mission file parsed and checked into a [`MissionSpec`]: every number
//! within its schema's range (the one source of the ranges), then the
//! rules a range cannot say (frames, pairs of fields, the vehicle's
//! limits), each error naming the file, line and field.

use std::path::{Path, PathBuf};

use super::{
    BaselineSpec, BathymetrySpec, CurrentSpec, DEFAULT_BASELINE, Minimize, MissionFile, OriginSpec,
    WaypointSpec, join_path, knots_hint, radians_hint, swap_hint,
};
use crate::io::{IoError, json, load_vehicle};
use crate::model::{CycleConditions, CycleSetting, DensityModel, Margins, Vehicle};
use crate::plan::{
    Mission, MissionError, MissionInput, Objective, Position, RouteMode, SearchBounds, Waypoint,
};

/// A checked mission: everything but its water and its legs, which depend
/// on the area the planner asks for ([`MissionSpec::read_water`]).
#[derive(Debug, Clone)]
pub struct MissionSpec {
    /// The file's name in errors (`<stdin>` for standard input).
    pub file: String,
    /// Where its relative paths resolve.
    pub base: PathBuf,
    /// Name.
    pub name: String,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The density override, if the mission gives one.
    pub density: Option<DensityModel>,
    /// The margins the plan keeps.
    pub margins: Margins,
    /// The waypoints, checked, named, all in one frame.
    pub waypoints: Vec<Waypoint>,
    /// Surface times and vertical current per cycle.
    pub cond: CycleConditions,
    /// The search box.
    pub bounds: SearchBounds,
    /// The deepest dive the bounds allow, m.
    pub max_depth_m: f64,
    /// One speed and |gamma| for both phases.
    pub symmetric: bool,
    /// What to minimise.
    pub objective: Objective,
    /// The naive plan to compare with.
    pub baseline: CycleSetting,
    /// Start, s since 1970 UTC.
    pub start_s: Option<f64>,
    /// The local frame's origin (lat, lon), degrees.
    pub origin: Option<(f64, f64)>,
    /// How a route planner treats the waypoints.
    pub route: RouteMode,
    /// The route's turn penalty, metres per degree (`route.turn_penalty_m_per_deg`).
    pub turn_penalty_m_per_deg: f64,
    /// Least height a dive keeps above the sea floor, m.
    pub altitude_m: f64,
    /// No-go zones (`avoid`), checked against the waypoints.
    pub zones: crate::plan::Zones,
    /// Values that are legal but look like a slip, each with a "did you mean".
    pub warnings: Vec<String>,
    /// The other files read so far (the vehicle file), so that no output
    /// overwrites them.
    pub files: Vec<PathBuf>,
    /// How `replan` corrects the current with the dives' measured DACs.
    pub correct_with_logs: super::CorrectWithLogs,
    /// What an ensemble plan asks of the members (`None`: one source).
    pub goal: Option<crate::plan::ensemble::RobustGoal>,
    /// The current as written (read by [`MissionSpec::read_water`]).
    pub(super) current: Option<CurrentSpec>,
    /// The bathymetry as written.
    pub(super) bathymetry: Option<BathymetrySpec>,
    /// The text, for the line numbers of later errors.
    text: String,
}

/// Errors of one mission text: names the file and finds each path's line.
pub(super) struct Cx<'a> {
    pub(super) file: &'a str,
    pub(super) text: &'a str,
}

impl Cx<'_> {
    pub(super) fn bad(&self, path: &str, message: String) -> IoError {
        IoError::invalid(self.file, self.text, path, message)
    }
}

impl MissionSpec {
    /// Errors against this mission's text.
    pub(super) fn cx(&self) -> Cx<'_> {
        Cx {
            file: &self.file,
            text: &self.text,
        }
    }

    /// Whether the waypoints are lat/lon (else x_m/y_m).
    pub fn latlon(&self) -> bool {
        matches!(
            self.waypoints.first().map(|w| w.position),
            Some(Position::LatLon { .. })
        )
    }

    /// The waypoints' positions, in order.
    pub fn positions(&self) -> Vec<Position> {
        self.waypoints.iter().map(|w| w.position).collect()
    }

    /// What the planner builds the legs from, in `ocean`.
    pub fn mission_input(&self, ocean: crate::current::Ocean) -> MissionInput {
        MissionInput {
            name: self.name.clone(),
            waypoints: self.waypoints.clone(),
            cond: self.cond,
            bounds: self.bounds,
            max_depth_m: self.max_depth_m,
            symmetric: self.symmetric,
            objective: self.objective,
            baseline: self.baseline,
            start_s: self.start_s,
            ocean,
            route: self.route,
            origin: self.origin,
            zones: self.zones.clone(),
        }
    }

    /// A leg-building error as an error of this file, at the field it
    /// comes from.
    pub fn explain(&self, e: MissionError) -> IoError {
        let path = match &e {
            MissionError::NotCovered { .. } => "current.grid.file".to_string(),
            MissionError::ZeroLength { leg, .. } => format!("waypoints[{leg}]"),
        };
        self.cx().bad(&path, e.to_string())
    }

    /// The checks that need the built legs: a density table deep enough
    /// for every leg's dives.
    pub fn check_built(&self, mission: &Mission) -> Result<(), IoError> {
        if let Some(d) = &self.density {
            let max = d.max_depth_m();
            if self.max_depth_m > max && mission.legs.iter().any(|l| l.depth_cap_m > max) {
                return Err(self.cx().bad(
                    "bounds.depth_m",
                    format!(
                        "dives to {} m go past the density table's last row ({max} m)",
                        self.max_depth_m
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Whether `text` is a plan.json rather than a mission: an object with a
/// plan's `legs`, `total` and `status` and no `waypoints`.
fn is_plan(text: &str) -> bool {
    match serde_json::from_str::<serde_json::Value>(text) {
        Ok(serde_json::Value::Object(o)) => {
            ["legs", "total", "status"]
                .iter()
                .all(|k| o.contains_key(*k))
                && !o.contains_key("waypoints")
        }
        _ => false,
    }
}

/// Parses and checks mission text; `base` resolves relative paths.
pub fn parse_mission_spec(text: &str, file: &str, base: &Path) -> Result<MissionSpec, IoError> {
    let text = json::strip_bom(text);
    let cx = Cx { file, text };
    if is_plan(text) {
        return Err(cx.bad(
            "legs",
            "this is a plan (the plan.json `optimize` or `route` writes), not a mission: give the mission file it was planned from; `export` reads plans".into(),
        ));
    }
    let m: MissionFile = json::parse_explained(text, file)?;
    check_ranges(&cx, &m)?;
    let mut files = Vec::new();
    let mut vehicle = read_vehicle(&cx, &m, base, &mut files)?;
    vehicle.envelope = vehicle.envelope.tightened_by(&m.envelope);
    vehicle.envelope.validate().map_err(|e| {
        cx.bad(
            &format!("envelope.{}", e.path()),
            format!(
                "{} (the vehicle's envelope tightened by the mission's)",
                e.message()
            ),
        )
    })?;
    if let Some(d) = &m.density {
        d.validate()
            .map_err(|e| cx.bad(&format!("density.{}", e.path()), e.message().to_string()))?;
    }
    let cond = check_surface(&cx, &m)?;
    let b = &m.bounds;
    let bounds = SearchBounds::from_ranges(b.speed_mps, b.gamma_deg, b.depth_m)
        .map_err(|e| cx.bad(e.path(), e.message().to_string()))?;
    check_vertical_current(&cx, &m)?;
    // The density must stay physical down to the deepest dive.
    let (dens, dens_path) = match &m.density {
        Some(d) => (d, "density"),
        None => (&vehicle.environment.density, "vehicle.environment.density"),
    };
    dens.check_depths(b.depth_m[1])
        .map_err(|e| cx.bad(&join_path(dens_path, e.path()), e.message().to_string()))?;
    let waypoints = read_waypoints(&cx, &m.waypoints)?;
    let latlon = matches!(waypoints[0].position, Position::LatLon { .. });
    let start_s = match &m.start_time {
        Some(t) => Some(
            crate::io::netcdf::parse_rfc3339(t).map_err(|e| cx.bad("start_time", e.to_string()))?,
        ),
        None => None,
    };
    let altitude_m = m.margins.altitude_m;
    if !(altitude_m.is_finite() && (0.0..=1000.0).contains(&altitude_m)) {
        return Err(cx.bad(
            "margins.altitude_m",
            format!("must be a height in [0, 1000] m, got {altitude_m}"),
        ));
    }
    let origin = read_origin(&cx, m.origin.as_ref(), latlon)?;
    let zones = super::avoid::read_avoid(&cx, &m.avoid, base, &waypoints, &mut files)?;
    m.margins
        .validate(&vehicle.limits)
        .map_err(|e| cx.bad(&format!("margins.{}", e.path()), e.message().to_string()))?;
    let objective = read_objective(&cx, &m)?;
    let goal = super::ensemble::read_goal(&cx, &m)?;
    let baseline = match &m.baseline {
        Some(bs) => read_baseline(&cx, bs)?,
        None => CycleSetting::symmetric(DEFAULT_BASELINE.0, DEFAULT_BASELINE.1, b.depth_m[1]),
    };
    let warnings = [
        knots_hint("bounds.speed_mps", b.speed_mps[0], b.speed_mps[1]),
        radians_hint("bounds.gamma_deg", b.gamma_deg[0], b.gamma_deg[1]),
    ]
    .into_iter()
    .flatten()
    .collect();
    Ok(MissionSpec {
        file: file.to_string(),
        base: base.to_path_buf(),
        max_depth_m: b.depth_m[1],
        name: m.name,
        vehicle,
        density: m.density,
        margins: m.margins,
        waypoints,
        cond,
        bounds,
        symmetric: m.symmetric,
        objective,
        baseline,
        start_s,
        origin,
        route: m.route.mode(),
        turn_penalty_m_per_deg: m.route.turn_penalty_m_per_deg(),
        altitude_m,
        zones,
        warnings,
        files,
        correct_with_logs: m.correct_with_logs,
        goal,
        current: m.current.map(|c| c.0),
        bathymetry: m.bathymetry,
        text: text.to_string(),
    })
}

/// Every number within its schema's physical range, before any is used;
/// angles that look like radians and latitudes that look like longitudes
/// get a hint.
fn check_ranges(cx: &Cx, m: &MissionFile) -> Result<(), IoError> {
    let raw: serde_json::Value =
        serde_json::from_str(cx.text).map_err(|e| cx.bad("", e.to_string()))?;
    crate::model::ranges::check::<MissionFile>(&raw).map_err(|e| {
        let hint = (e.path().starts_with("bounds.gamma_deg"))
            .then(|| {
                let g = m.bounds.gamma_deg;
                radians_hint("bounds.gamma_deg", g[0].min(g[1]), g[0].max(g[1]))
            })
            .flatten()
            .map(|h| format!(" ({h})"))
            .or_else(|| {
                // A latitude beyond +-90 that is a longitude: suggest the swap.
                let i: usize = e
                    .path()
                    .strip_prefix("waypoints[")?
                    .strip_suffix("].lat")?
                    .parse()
                    .ok()?;
                let w = m.waypoints.get(i)?;
                Some(swap_hint(w.lat?, w.lon?))
            })
            .unwrap_or_default();
        cx.bad(e.path(), format!("{}{hint}", e.message()))
    })
}

/// The vehicle: a built-in name, a path (pushed on `files`) or an inline
/// object whose errors keep the mission file's lines.
fn read_vehicle(
    cx: &Cx,
    m: &MissionFile,
    base: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<Vehicle, IoError> {
    let Some(raw) = &m.vehicle else {
        return Ok(Vehicle::petrel_ii());
    };
    let s = raw.get();
    if s.trim_start().starts_with('"') {
        let name: String = serde_json::from_str(s).map_err(|e| cx.bad("vehicle", e.to_string()))?;
        files.push(base.join(&name));
        if base.join(&name).is_dir() {
            return Err(cx.bad(
                "vehicle",
                format!("`{name}` is a folder, not a vehicle file or a built-in name"),
            ));
        }
        return load_vehicle(&name, Some(base)).map_err(|e| match e {
            IoError::NotFound(msg) => cx.bad("vehicle", msg),
            other => other,
        });
    }
    // Parse the inline object on its own, then shift its lines back to
    // the mission file's (the raw value is a copy, so its place is found
    // by its key; it starts on that line).
    let shift = json::line_of_path(cx.text, "vehicle").map_or(0, |l| l - 1);
    match crate::io::vehicle::parse_vehicle(s, cx.file) {
        Ok(v) => Ok(v),
        Err(IoError::Parse {
            line,
            column,
            path,
            message,
            ..
        }) => Err(IoError::Parse {
            file: cx.file.to_string(),
            line: line + shift,
            column,
            path: join_path("vehicle", &path),
            message,
        }),
        Err(IoError::Invalid { path, message, .. }) => {
            Err(cx.bad(&join_path("vehicle", &path), message))
        }
        Err(e) => Err(e),
    }
}

/// Surface times (the modem's within the whole) and the vertical current.
fn check_surface(cx: &Cx, m: &MissionFile) -> Result<CycleConditions, IoError> {
    let s = &m.surface;
    for (p, v) in [
        ("surface.t_add_s", s.t_add_s),
        ("surface.t_com_s", s.t_com_s),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(cx.bad(p, format!("must be a finite number >= 0, got {v}")));
        }
    }
    if s.t_com_s > s.t_add_s {
        return Err(cx.bad(
            "surface.t_com_s",
            format!(
                "modem time {} s is part of the surface time and cannot exceed surface.t_add_s ({} s)",
                s.t_com_s, s.t_add_s
            ),
        ));
    }
    if !m.current_down_mps.is_finite() {
        return Err(cx.bad("current_down_mps", "must be a finite number".into()));
    }
    Ok(CycleConditions {
        current_down_mps: m.current_down_mps,
        t_add_s: s.t_add_s,
        t_com_s: s.t_com_s,
    })
}

/// A vertical current at least the fastest vertical speed through the
/// water stops one phase for any setting within the bounds.
fn check_vertical_current(cx: &Cx, m: &MissionFile) -> Result<(), IoError> {
    let b = &m.bounds;
    let w_max = b.speed_mps[1] * b.gamma_deg[1].to_radians().sin();
    if m.current_down_mps.abs() < w_max {
        return Ok(());
    }
    Err(cx.bad(
        "current_down_mps",
        format!(
            "vertical current {} m/s is at least the fastest vertical speed the bounds allow ({w_max:.3} m/s at {} m/s and {} deg): the glider could not {}",
            m.current_down_mps,
            b.speed_mps[1],
            b.gamma_deg[1],
            if m.current_down_mps > 0.0 {
                "climb"
            } else {
                "dive"
            }
        ),
    ))
}

/// At least two waypoints, each lat/lon or x_m/y_m (all in one frame),
/// named (`WP<i>` where unnamed).
fn read_waypoints(cx: &Cx, ws: &[WaypointSpec]) -> Result<Vec<Waypoint>, IoError> {
    if ws.len() < 2 {
        return Err(cx.bad(
            "waypoints",
            format!("a mission needs at least two waypoints, got {}", ws.len()),
        ));
    }
    let mut out: Vec<Waypoint> = Vec::with_capacity(ws.len());
    for (i, w) in ws.iter().enumerate() {
        let p = format!("waypoints[{i}]");
        let position = read_position(cx, &p, w)?;
        if let Some(first) = out.first()
            && matches!(first.position, Position::LatLon { .. })
                != matches!(position, Position::LatLon { .. })
        {
            return Err(cx.bad(
                &p,
                "all waypoints must use the same frame (lat/lon or x_m/y_m)".into(),
            ));
        }
        if let Some(n) = &w.name
            && (n.trim().is_empty() || n.chars().any(char::is_control))
        {
            return Err(cx.bad(
                &format!("{p}.name"),
                format!("a waypoint name must be non-empty printable text, got {n:?}"),
            ));
        }
        if let Some(r) = w.radius_m
            && !(r.is_finite() && r > 0.0 && r <= 100_000.0)
        {
            return Err(cx.bad(
                &format!("{p}.radius_m"),
                format!("must be a radius in (0, 100000] m, got {r}"),
            ));
        }
        if let Some(d) = w.max_depth_m
            && !(d.is_finite() && d > 0.0)
        {
            return Err(cx.bad(
                &format!("{p}.max_depth_m"),
                format!("must be a positive depth, got {d}"),
            ));
        }
        out.push(Waypoint {
            position,
            name: w
                .name
                .as_ref()
                .map_or_else(|| format!("WP{i}"), |n| n.trim().to_string()),
            radius_m: w.radius_m,
            max_depth_m: w.max_depth_m,
        });
    }
    Ok(out)
}

/// One waypoint's position; `p` is its path.
fn read_position(cx: &Cx, p: &str, w: &WaypointSpec) -> Result<Position, IoError> {
    match (w.lat, w.lon, w.x_m, w.y_m) {
        (Some(lat), Some(lon), None, None) => {
            check_lat_lon(cx, p, lat, lon)?;
            Ok(Position::LatLon {
                lat_deg: lat,
                lon_deg: lon,
            })
        }
        (None, None, Some(x), Some(y)) => {
            if !(x.is_finite() && y.is_finite()) {
                return Err(cx.bad(p, "x_m and y_m must be finite numbers".into()));
            }
            Ok(Position::Local { x_m: x, y_m: y })
        }
        _ => Err(cx.bad(
            p,
            "a waypoint needs either lat and lon, or x_m and y_m (not both, not one)".into(),
        )),
    }
}

/// A latitude within +-90 (with a swap hint) and a longitude within
/// [-180, 360]; `p` is the path of the object holding them.
fn check_lat_lon(cx: &Cx, p: &str, lat: f64, lon: f64) -> Result<(), IoError> {
    if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
        return Err(cx.bad(
            &format!("{p}.lat"),
            format!(
                "latitude {lat} is beyond +-90 degrees{}",
                swap_hint(lat, lon)
            ),
        ));
    }
    if !(lon.is_finite() && (-180.0..=360.0).contains(&lon)) {
        return Err(cx.bad(
            &format!("{p}.lon"),
            format!("longitude {lon} is outside [-180, 360] degrees"),
        ));
    }
    Ok(())
}

/// The origin of x_m/y_m waypoints on the globe (refused for lat/lon ones).
fn read_origin(
    cx: &Cx,
    origin: Option<&OriginSpec>,
    latlon: bool,
) -> Result<Option<(f64, f64)>, IoError> {
    match (origin, latlon) {
        (None, _) => Ok(None),
        (Some(_), true) => Err(cx.bad(
            "origin",
            "origin places x_m/y_m waypoints on the globe; these waypoints are lat/lon".into(),
        )),
        (Some(o), false) => {
            check_lat_lon(cx, "origin", o.lat, o.lon)?;
            Ok(Some((o.lat, o.lon)))
        }
    }
}

/// The objective: least energy (within a deadline, at a least km/day made
/// good, or with a value of time), or least time on a battery. One
/// schedule at a time: each field is refused, by name, beside another.
fn read_objective(cx: &Cx, m: &MissionFile) -> Result<Objective, IoError> {
    let o = &m.objective;
    let given: Vec<(&str, f64)> = [
        ("objective.deadline_h", o.deadline_h),
        ("objective.battery_j", o.battery_j),
        ("objective.min_km_per_day", o.min_km_per_day),
        ("objective.value_of_time_j_per_h", o.value_of_time_j_per_h),
    ]
    .into_iter()
    .filter_map(|(p, v)| v.map(|v| (p, v)))
    .collect();
    if let [(first, _), (second, _), ..] = given[..] {
        return Err(cx.bad(
            second,
            format!("give one of deadline_h, battery_j, min_km_per_day and value_of_time_j_per_h, not {second} beside {first}"),
        ));
    }
    // The schema's ranges were checked first; these say what a number means.
    let positive = |p: &str, v: f64, what: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(cx.bad(p, format!("must be a positive {what}, got {v}")))
        }
    };
    match (o.minimize, given.first().copied()) {
        (Minimize::Energy, None) => Ok(Objective::Energy),
        (Minimize::Energy, Some(("objective.deadline_h", h))) => Ok(Objective::EnergyWithDeadline(
            positive("objective.deadline_h", h, "number of hours")? * 3600.0,
        )),
        (Minimize::Energy, Some(("objective.min_km_per_day", k))) => {
            Ok(Objective::EnergyAtMinMadeGood(
                positive("objective.min_km_per_day", k, "distance per day")? * 1e3 / 86_400.0,
            ))
        }
        (Minimize::Energy, Some(("objective.value_of_time_j_per_h", v))) => {
            if !(v.is_finite() && v >= 0.0) {
                return Err(cx.bad(
                    "objective.value_of_time_j_per_h",
                    format!("must be an energy per hour >= 0, got {v}"),
                ));
            }
            Ok(Objective::EnergyPlusTime(v / 3600.0))
        }
        (Minimize::Energy, Some(_)) => Err(cx.bad(
            "objective.battery_j",
            "battery_j goes with minimize \"time\"".into(),
        )),
        (Minimize::Time, Some(("objective.battery_j", bj))) => Ok(Objective::TimeWithBattery(
            positive("objective.battery_j", bj, "energy")?,
        )),
        (Minimize::Time, None) => Err(cx.bad(
            "objective.battery_j",
            "minimize \"time\" needs battery_j".into(),
        )),
        (Minimize::Time, Some((p, _))) => Err(cx.bad(
            p,
            format!(
                "{} goes with minimize \"energy\"",
                p.trim_start_matches("objective.")
            ),
        )),
    }
}

/// The baseline setting: symmetric phases.
fn read_baseline(cx: &Cx, bs: &BaselineSpec) -> Result<CycleSetting, IoError> {
    if !(bs.speed_mps.is_finite() && bs.speed_mps > 0.0) {
        return Err(cx.bad(
            "baseline.speed_mps",
            format!("must be positive, got {}", bs.speed_mps),
        ));
    }
    if !(bs.gamma_deg.is_finite() && bs.gamma_deg > 0.0 && bs.gamma_deg < 90.0) {
        return Err(cx.bad(
            "baseline.gamma_deg",
            format!("must be in (0, 90), got {}", bs.gamma_deg),
        ));
    }
    if !(bs.depth_m.is_finite() && bs.depth_m > 0.0) {
        return Err(cx.bad(
            "baseline.depth_m",
            format!("must be positive, got {}", bs.depth_m),
        ));
    }
    Ok(CycleSetting::symmetric(
        bs.speed_mps,
        bs.gamma_deg,
        bs.depth_m,
    ))
}

//! Mission files (JSON, documented in docs/mission-format.md) and current
//! grid files: parsing, validation with file, line and JSON path, and the
//! conversion into a [`plan::Mission`](crate::plan::Mission).

use std::path::Path;

use schemars::JsonSchema;
use serde::Deserialize;
use serde_json::value::RawValue;

use super::{IoError, json, load_vehicle};
use crate::current::{Current, CurrentField, CurrentGrid, DepthProfile, Frame, SeaFloor};
use crate::model::{CycleConditions, CycleSetting, DensityModel, Margins, Vehicle};
use crate::plan::{Leg, Mission, Objective, Position, SearchBounds, WaypointTag};

/// Surface time per cycle defaults, s (the paper leaves them open).
pub const DEFAULT_T_ADD_S: f64 = 600.0;
/// Communication time per cycle default, s.
pub const DEFAULT_T_COM_S: f64 = 300.0;
/// Strongest horizontal current a mission or grid may give, m/s (the
/// command line's cap; the strongest ocean currents are about 2.5 m/s).
pub const MAX_CURRENT_MPS: f64 = 5.0;
/// Largest |x_m| or |y_m| of a local waypoint, m (10,000 km).
pub const MAX_LOCAL_M: f64 = 1e7;
/// Legs shorter than this are refused as zero-length, m (the same point
/// written two ways: lon 180 and -180, 0 and 360, two points at a pole).
pub const MIN_LEG_LENGTH_M: f64 = 1.0;
/// Least height above the sea floor a dive keeps by default, m.
pub const DEFAULT_ALTITUDE_M: f64 = 20.0;

/// The mission file as written.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MissionFile {
    /// Mission name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// A built-in vehicle name, a path relative to the mission file, or an
    /// inline vehicle object. Default "petrel-ii".
    #[serde(default)]
    #[schemars(with = "Option<VehicleRef>")]
    pub vehicle: Option<Box<RawValue>>,
    /// Surface times per cycle.
    #[serde(default)]
    pub surface: Surface,
    /// The search box.
    #[serde(default)]
    pub bounds: Bounds,
    /// One speed and |gamma| for both phases (the paper's Figure 8 setting).
    #[serde(default)]
    pub symmetric: bool,
    /// The current field; still water when absent.
    #[serde(default)]
    pub current: Option<CurrentSpec>,
    /// Vertical current V_f3, m/s, positive down. Default 0.
    #[serde(default)]
    #[schemars(range(min = -1.0, max = 1.0))]
    pub current_down_mps: f64,
    /// A seawater density profile in place of the vehicle's.
    #[serde(default)]
    pub density: Option<DensityModel>,
    /// Waypoints, at least two.
    pub waypoints: Vec<WaypointSpec>,
    /// Where x_m = y_m = 0 lies on the globe, for missions in x_m/y_m: lets
    /// the GeoJSON and KML outputs place the route (x/y taken as distance
    /// north and east along the sphere from here, azimuthal equidistant).
    #[serde(default)]
    pub origin: Option<OriginSpec>,
    /// What to minimise. Default energy.
    #[serde(default)]
    pub objective: ObjectiveSpec,
    /// The naive plan to compare with (one setting on every leg).
    #[serde(default)]
    pub baseline: Option<BaselineSpec>,
    /// Reserves kept on the vehicle's limits; on by default (see
    /// docs/margins.md).
    #[serde(default)]
    pub margins: Margins,
    /// When the mission starts (RFC 3339, e.g. "2026-03-01T06:00:00Z");
    /// needed with a current that changes in time.
    #[serde(default)]
    pub start_time: Option<String>,
    /// A bathymetry grid that overrides the current file's own sea floor.
    #[serde(default)]
    pub bathymetry: Option<BathymetrySpec>,
    /// For `glider-plan route`: "waypoints" (default) routes between each
    /// pair of consecutive waypoints; "free" only from the first to the last.
    #[serde(default)]
    pub route: RouteMode,
}

/// How `glider-plan route` treats the waypoints.
#[derive(Debug, Default, Deserialize, JsonSchema, PartialEq, Eq, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum RouteMode {
    /// Visit every waypoint, routing between consecutive ones.
    #[default]
    Waypoints,
    /// Only the first and last waypoints: the route is free in between.
    Free,
}

/// A bathymetry file.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum BathymetrySpec {
    /// A CF NetCDF grid: GEBCO `elevation` (negative below sea level) or a
    /// depth variable (positive down).
    Netcdf {
        /// The file, relative to the mission file.
        path: String,
        /// The variable; default `elevation`, `z`, `depth` or `deptho`.
        #[serde(default)]
        variable: Option<String>,
    },
}

/// Only for the schema: what `vehicle` may hold.
#[derive(JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum VehicleRef {
    /// Built-in name or file path.
    Name(String),
    /// Inline vehicle.
    Inline(Box<Vehicle>),
}

/// Surface times per cycle.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Surface {
    /// Surface time with the control unit on, s. Default 600.
    #[serde(default = "d_t_add")]
    #[schemars(range(min = 0.0, max = 86_400.0))]
    pub t_add_s: f64,
    /// Modem time, s (part of the surface time, at most t_add_s). Default 300.
    #[serde(default = "d_t_com")]
    #[schemars(range(min = 0.0, max = 86_400.0))]
    pub t_com_s: f64,
}
fn d_t_add() -> f64 {
    DEFAULT_T_ADD_S
}
fn d_t_com() -> f64 {
    DEFAULT_T_COM_S
}
impl Default for Surface {
    fn default() -> Self {
        Self {
            t_add_s: DEFAULT_T_ADD_S,
            t_com_s: DEFAULT_T_COM_S,
        }
    }
}

/// The search box; a bound with min = max fixes that variable.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// V_r range, m/s. Default [0.1, 0.8].
    #[serde(default = "d_speed")]
    #[schemars(inner(range(min = 0.01, max = 5.0)))]
    pub speed_mps: [f64; 2],
    /// |gamma| range, degrees. Default [15, 45].
    #[serde(default = "d_gamma")]
    #[schemars(inner(range(min = 1.0, max = 89.0)))]
    pub gamma_deg: [f64; 2],
    /// Dive depth range, m. Default [50, 1000].
    #[serde(default = "d_depth")]
    #[schemars(inner(range(min = 1.0, max = 12_000.0)))]
    pub depth_m: [f64; 2],
}
fn d_speed() -> [f64; 2] {
    [0.1, 0.8]
}
fn d_gamma() -> [f64; 2] {
    [15.0, 45.0]
}
fn d_depth() -> [f64; 2] {
    [50.0, 1000.0]
}
impl Default for Bounds {
    fn default() -> Self {
        Self {
            speed_mps: d_speed(),
            gamma_deg: d_gamma(),
            depth_m: d_depth(),
        }
    }
}

/// The current field, one of three forms.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum CurrentSpec {
    /// The same everywhere, at every depth.
    Uniform {
        /// North component, m/s.
        #[schemars(range(min = -MAX_CURRENT_MPS, max = MAX_CURRENT_MPS))]
        north_mps: f64,
        /// East component, m/s.
        #[schemars(range(min = -MAX_CURRENT_MPS, max = MAX_CURRENT_MPS))]
        east_mps: f64,
    },
    /// Horizontally uniform, varying with depth (linear between depths,
    /// constant past the last).
    Profile {
        /// Depths, m, increasing.
        #[schemars(inner(range(min = 0.0, max = 12_000.0)))]
        depth_m: Vec<f64>,
        /// North component at each depth, m/s.
        #[schemars(inner(range(min = -MAX_CURRENT_MPS, max = MAX_CURRENT_MPS)))]
        north_mps: Vec<f64>,
        /// East component at each depth, m/s.
        #[schemars(inner(range(min = -MAX_CURRENT_MPS, max = MAX_CURRENT_MPS)))]
        east_mps: Vec<f64>,
    },
    /// A gridded field in a JSON file (path relative to the mission file).
    Grid {
        /// The grid file.
        file: String,
    },
    /// A CF NetCDF forecast or reanalysis (CMEMS, HYCOM, ...).
    Netcdf(NetcdfSpec),
}

/// A NetCDF current: one file, or a forecast split along time.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NetcdfSpec {
    /// The file, relative to the mission file.
    #[serde(default)]
    pub path: Option<String>,
    /// Several files along time (instead of `path`).
    #[serde(default)]
    pub paths: Option<Vec<String>>,
    /// Eastward velocity variable (default: by CF standard_name, then uo, water_u, u).
    #[serde(default)]
    pub u: Option<String>,
    /// Northward velocity variable (default: by CF standard_name, then vo, water_v, v).
    #[serde(default)]
    pub v: Option<String>,
}

/// A waypoint: `lat`/`lon` (degrees) or `x_m` (north) / `y_m` (east).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// Name, for the plan.
    #[serde(default)]
    pub name: Option<String>,
    /// Latitude, degrees north.
    #[serde(default)]
    #[schemars(range(min = -90.0, max = 90.0))]
    pub lat: Option<f64>,
    /// Longitude, degrees east.
    #[serde(default)]
    #[schemars(range(min = -180.0, max = 360.0))]
    pub lon: Option<f64>,
    /// Local north coordinate, m.
    #[serde(default)]
    #[schemars(range(min = -MAX_LOCAL_M, max = MAX_LOCAL_M))]
    pub x_m: Option<f64>,
    /// Local east coordinate, m.
    #[serde(default)]
    #[schemars(range(min = -MAX_LOCAL_M, max = MAX_LOCAL_M))]
    pub y_m: Option<f64>,
    /// Deepest dive on the leg that ends here, m.
    #[serde(default)]
    #[schemars(range(min = 1.0, max = 12_000.0))]
    pub max_depth_m: Option<f64>,
    /// Arrival radius, m: the glider counts the waypoint reached within it
    /// (Seaglider targets `radius=`, Slocum `list_when_wpt_dist`). Default:
    /// chosen by `export` from the plan.
    #[serde(default)]
    #[schemars(range(min = 1.0, max = 100_000.0))]
    pub radius_m: Option<f64>,
}

/// The geographic position of a local frame's (0, 0).
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OriginSpec {
    /// Latitude, degrees north.
    #[schemars(range(min = -90.0, max = 90.0))]
    pub lat: f64,
    /// Longitude, degrees east.
    #[schemars(range(min = -180.0, max = 360.0))]
    pub lon: f64,
}

/// What to minimise.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// "energy" (default) or "time".
    #[serde(default)]
    pub minimize: Minimize,
    /// With "energy": the whole mission within this many hours.
    #[serde(default)]
    #[schemars(range(min = 0.01, max = 100_000.0))]
    pub deadline_h: Option<f64>,
    /// With "time": the energy available, J.
    #[serde(default)]
    #[schemars(range(min = 1.0, max = 1e11))]
    pub battery_j: Option<f64>,
}
impl Default for ObjectiveSpec {
    fn default() -> Self {
        Self {
            minimize: Minimize::Energy,
            deadline_h: None,
            battery_j: None,
        }
    }
}

/// The quantity minimised.
#[derive(Debug, Default, Deserialize, JsonSchema, PartialEq, Eq, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum Minimize {
    /// Energy.
    #[default]
    Energy,
    /// Time.
    Time,
}

/// The baseline setting: symmetric phases.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaselineSpec {
    /// V_r, m/s.
    #[schemars(range(min = 0.01, max = 5.0))]
    pub speed_mps: f64,
    /// |gamma|, degrees.
    #[schemars(range(min = 1.0, max = 89.0))]
    pub gamma_deg: f64,
    /// Dive depth, m (capped per leg).
    #[schemars(range(min = 1.0, max = 12_000.0))]
    pub depth_m: f64,
}

/// The default baseline: a common fixed setting (0.35 m/s, 25 deg, as deep
/// as each leg allows).
pub const DEFAULT_BASELINE: (f64, f64) = (0.35, 25.0);

/// The JSON Schema of the mission file, pretty-printed.
pub fn mission_schema() -> String {
    let schema = schemars::schema_for!(MissionFile);
    serde_json::to_string_pretty(&schema).unwrap_or_default()
}

/// A mission read from a file: the plan input and the vehicle it flies.
#[derive(Debug, Clone)]
pub struct LoadedMission {
    /// Ready to plan.
    pub mission: Mission,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The density override, if the mission gives one.
    pub density: Option<DensityModel>,
    /// Waypoint names (`WP<i>` where the mission gives none).
    pub waypoint_names: Vec<String>,
    /// The margins the plan keeps (build the model with
    /// [`AnyCycleModel::with_margins`](crate::model::AnyCycleModel::with_margins)).
    pub margins: Margins,
    /// The current field, for tools that look up currents off the legs.
    pub field: CurrentField,
    /// The sea floor the legs were capped by: the bathymetry file's, else
    /// the NetCDF current's own (fill values); `None` for other currents.
    pub floor: Option<SeaFloor>,
    /// Least height a dive keeps above the sea floor, m.
    pub altitude_m: f64,
    /// What the current (and bathymetry) were read from, for plan.json.
    pub current_source: serde_json::Value,
    /// For x_m/y_m missions: the (lat, lon) of the local origin, degrees,
    /// when the mission gives one.
    pub origin: Option<(f64, f64)>,
    /// Values that are legal but look like a slip (knots for m/s, radians
    /// for degrees), each with the field and a "did you mean"; then what
    /// the current reader says (assumed units, a start past the forecast).
    pub warnings: Vec<String>,
    /// The other files the mission read (its vehicle and grid files), so
    /// that no output overwrites them.
    pub files: Vec<std::path::PathBuf>,
    /// Each leg's depth cap from the bounds and its end waypoint's
    /// `max_depth_m`, before the water lowers it (a route may go round).
    pub leg_caps_m: Vec<f64>,
    /// `"route": "free"`: a route planner goes from the first waypoint to
    /// the last, the waypoints between are not visited.
    pub route_free: bool,
}

/// The name standing for standard input where a mission path is expected.
pub const STDIN_PATH: &str = "-";

/// How much of a NetCDF current or bathymetry file a mission reads.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ReadArea {
    /// The box of the waypoints' track and a few cells around it: what
    /// flying the legs looks up.
    #[default]
    Track,
    /// Also, where the file has it, the area a route search lays its
    /// lattice over: the box of each pair of waypoints it routes (of the
    /// first and last with `"route": "free"`) widened on every side by
    /// `margin_fraction` of the pair's distance.
    Route {
        /// The lattice's margin as a fraction of the pair's distance.
        margin_fraction: f64,
    },
}

/// Reads and validates a mission file; `-` reads standard input (its
/// relative paths resolve against the working directory, and errors name
/// it `<stdin>`).
pub fn load_mission(path: &Path) -> Result<LoadedMission, IoError> {
    load_mission_reading(path, ReadArea::Track)
}

/// [`load_mission`], reading NetCDF files over `area`.
pub fn load_mission_reading(path: &Path, area: ReadArea) -> Result<LoadedMission, IoError> {
    if path.as_os_str() == STDIN_PATH {
        // Bounded: a mission is kilobytes; an endless pipe must not fill memory.
        const MAX_STDIN_BYTES: u64 = 64 << 20;
        let err = |source| IoError::Read {
            file: "<stdin>".into(),
            source,
        };
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut std::io::Read::take(std::io::stdin().lock(), MAX_STDIN_BYTES + 1),
            &mut text,
        )
        .map_err(err)?;
        if text.len() as u64 > MAX_STDIN_BYTES {
            return Err(err(std::io::Error::other(format!(
                "a mission on standard input is at most {} MiB",
                MAX_STDIN_BYTES >> 20
            ))));
        }
        return parse_mission_reading(&text, "<stdin>", Path::new(""), area);
    }
    let file = path.display().to_string();
    let text = json::read_text(path, json::MAX_JSON_BYTES)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_mission_reading(&text, &file, &base, area)
}

/// m/s in one knot.
const MPS_PER_KNOT: f64 = 1852.0 / 3600.0;

/// A "did you mean" for a speed range (m/s) whose top no glider flies
/// (over 1 m/s) but which is a glider's speed in knots; `name` is the
/// field or flag.
pub fn knots_hint(name: &str, lo: f64, hi: f64) -> Option<String> {
    (hi > 1.0 && hi * MPS_PER_KNOT <= 1.0).then(|| {
        format!(
            "{name} {} m/s is faster than gliders fly: if that was knots, did you mean {} m/s?",
            span(lo, hi, 1.0, 3),
            span(lo, hi, MPS_PER_KNOT, 3)
        )
    })
}

/// `lo to hi` (or one value) times `k`, with `d` decimals.
fn span(lo: f64, hi: f64, k: f64, d: usize) -> String {
    if lo == hi {
        format!("{:.d$}", lo * k)
    } else {
        format!("{:.d$} to {:.d$}", lo * k, hi * k)
    }
}

/// A "did you mean" for glide angles (degrees) that all lie at or below
/// pi/2, as radians would; `name` is the field or flag.
pub fn radians_hint(name: &str, lo: f64, hi: f64) -> Option<String> {
    (hi <= std::f64::consts::FRAC_PI_2).then(|| {
        format!(
            "{name} {} degrees looks like radians: did you mean {} degrees?",
            span(lo, hi, 1.0, 3),
            span(lo, hi, 180.0 / std::f64::consts::PI, 1)
        )
    })
}

/// The "did you mean" for a latitude beyond +-90: the pair swapped, when
/// that is a valid position.
fn swap_hint(lat: f64, lon: f64) -> String {
    if lon.is_finite() && lon.abs() <= 90.0 && lat.abs() <= 180.0 {
        format!(" (lat and lon look swapped: did you mean lat {lon}, lon {lat}?)")
    } else {
        String::new()
    }
}

/// `outer.inner`, or `outer` alone for an empty `inner`.
fn join_path(outer: &str, inner: &str) -> String {
    if inner.is_empty() {
        outer.to_string()
    } else if inner.starts_with('[') {
        format!("{outer}{inner}")
    } else {
        format!("{outer}.{inner}")
    }
}

/// Parses and validates mission text; `base` resolves relative paths.
pub fn parse_mission(text: &str, file: &str, base: &Path) -> Result<LoadedMission, IoError> {
    parse_mission_reading(text, file, base, ReadArea::Track)
}

/// [`parse_mission`], reading NetCDF files over `area`.
pub fn parse_mission_reading(
    text: &str,
    file: &str,
    base: &Path,
    area: ReadArea,
) -> Result<LoadedMission, IoError> {
    let text = json::strip_bom(text);
    let m: MissionFile = json::parse_explained(text, file)?;
    let bad = |path: &str, msg: String| IoError::invalid(file, text, path, msg);
    // Every number within its schema's physical range, before any is used.
    let raw: serde_json::Value = serde_json::from_str(text).map_err(|e| bad("", e.to_string()))?;
    crate::model::ranges::check::<MissionFile>(&raw).map_err(|e| {
        // Glide angles out of range that would be sane in radians say so.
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
        bad(e.path(), format!("{}{hint}", e.message()))
    })?;

    let mut files = Vec::new();
    // The vehicle: a name/path string or an inline object.
    let vehicle = match &m.vehicle {
        None => Vehicle::petrel_ii(),
        Some(raw) => {
            let s = raw.get();
            if s.trim_start().starts_with('"') {
                let name: String =
                    serde_json::from_str(s).map_err(|e| bad("vehicle", e.to_string()))?;
                files.push(base.join(&name));
                load_vehicle(&name, Some(base)).map_err(|e| match e {
                    IoError::NotFound(msg) => bad("vehicle", msg),
                    other => other,
                })?
            } else {
                // Parse the inline object on its own, then shift its lines
                // back to the mission file's (the raw value is a copy, so
                // its place is found by its key; it starts on that line).
                let shift = json::line_of_path(text, "vehicle").map_or(0, |l| l - 1);
                match super::vehicle::parse_vehicle(s, file) {
                    Ok(v) => v,
                    Err(IoError::Parse {
                        line,
                        column,
                        path,
                        message,
                        ..
                    }) => {
                        return Err(IoError::Parse {
                            file: file.to_string(),
                            line: line + shift,
                            column,
                            path: join_path("vehicle", &path),
                            message,
                        });
                    }
                    Err(IoError::Invalid { path, message, .. }) => {
                        return Err(bad(&join_path("vehicle", &path), message));
                    }
                    Err(e) => return Err(e),
                }
            }
        }
    };
    if let Some(d) = &m.density {
        d.validate()
            .map_err(|e| bad(&format!("density.{}", e.path()), e.message().to_string()))?;
    }

    // Numbers and ranges.
    let s = &m.surface;
    for (p, v) in [
        ("surface.t_add_s", s.t_add_s),
        ("surface.t_com_s", s.t_com_s),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(p, format!("must be a finite number >= 0, got {v}")));
        }
    }
    if s.t_com_s > s.t_add_s {
        return Err(bad(
            "surface.t_com_s",
            format!(
                "modem time {} s is part of the surface time and cannot exceed surface.t_add_s ({} s)",
                s.t_com_s, s.t_add_s
            ),
        ));
    }
    if !m.current_down_mps.is_finite() {
        return Err(bad("current_down_mps", "must be a finite number".into()));
    }
    let b = &m.bounds;
    let check_range = |p: &str, r: [f64; 2], lo: f64, hi: f64| -> Result<(), IoError> {
        if !(r[0].is_finite() && r[1].is_finite()) {
            return Err(bad(p, "bounds must be finite numbers".into()));
        }
        if r[0] > r[1] {
            return Err(bad(
                p,
                format!("inverted bounds [{}, {}]: min above max", r[0], r[1]),
            ));
        }
        if r[0] <= lo || r[1] >= hi {
            return Err(bad(
                p,
                format!(
                    "must lie strictly between {lo} and {hi}, got [{}, {}]",
                    r[0], r[1]
                ),
            ));
        }
        Ok(())
    };
    check_range("bounds.speed_mps", b.speed_mps, 0.0, 10.0)?;
    check_range("bounds.gamma_deg", b.gamma_deg, 0.0, 90.0)?;
    check_range("bounds.depth_m", b.depth_m, 0.0, 12_000.0)?;
    // A vertical current at least the fastest vertical speed through the
    // water stops one phase for any setting within the bounds.
    let w_max = b.speed_mps[1] * b.gamma_deg[1].to_radians().sin();
    if m.current_down_mps.abs() >= w_max {
        return Err(bad(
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
        ));
    }
    // The density must stay physical down to the deepest dive.
    let (dens, dens_path) = match &m.density {
        Some(d) => (d, "density"),
        None => (&vehicle.environment.density, "vehicle.environment.density"),
    };
    dens.check_depths(b.depth_m[1])
        .map_err(|e| bad(&join_path(dens_path, e.path()), e.message().to_string()))?;
    let bounds = SearchBounds::from_ranges(b.speed_mps, b.gamma_deg, b.depth_m)
        .map_err(|e| bad(e.path(), e.message().to_string()))?;

    // Waypoints.
    if m.waypoints.len() < 2 {
        return Err(bad(
            "waypoints",
            format!(
                "a mission needs at least two waypoints, got {}",
                m.waypoints.len()
            ),
        ));
    }
    let mut positions = Vec::with_capacity(m.waypoints.len());
    let mut frame = None;
    for (i, w) in m.waypoints.iter().enumerate() {
        let p = format!("waypoints[{i}]");
        let pos = match (w.lat, w.lon, w.x_m, w.y_m) {
            (Some(lat), Some(lon), None, None) => {
                if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
                    return Err(bad(
                        &format!("{p}.lat"),
                        format!(
                            "latitude {lat} is beyond +-90 degrees{}",
                            swap_hint(lat, lon)
                        ),
                    ));
                }
                if !(lon.is_finite() && (-180.0..=360.0).contains(&lon)) {
                    return Err(bad(
                        &format!("{p}.lon"),
                        format!("longitude {lon} is outside [-180, 360] degrees"),
                    ));
                }
                Position::LatLon {
                    lat_deg: lat,
                    lon_deg: lon,
                }
            }
            (None, None, Some(x), Some(y)) => {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(bad(&p, "x_m and y_m must be finite numbers".into()));
                }
                Position::Local { x_m: x, y_m: y }
            }
            _ => {
                return Err(bad(
                    &p,
                    "a waypoint needs either lat and lon, or x_m and y_m (not both, not one)"
                        .into(),
                ));
            }
        };
        let f = matches!(pos, Position::LatLon { .. });
        if *frame.get_or_insert(f) != f {
            return Err(bad(
                &p,
                "all waypoints must use the same frame (lat/lon or x_m/y_m)".into(),
            ));
        }
        if let Some(n) = &w.name
            && (n.trim().is_empty() || n.chars().any(char::is_control))
        {
            return Err(bad(
                &format!("{p}.name"),
                format!("a waypoint name must be non-empty printable text, got {n:?}"),
            ));
        }
        if let Some(r) = w.radius_m
            && !(r.is_finite() && r > 0.0 && r <= 100_000.0)
        {
            return Err(bad(
                &format!("{p}.radius_m"),
                format!("must be a radius in (0, 100000] m, got {r}"),
            ));
        }
        if let Some(d) = w.max_depth_m
            && !(d.is_finite() && d > 0.0)
        {
            return Err(bad(
                &format!("{p}.max_depth_m"),
                format!("must be a positive depth, got {d}"),
            ));
        }
        positions.push(pos);
    }
    let latlon = frame == Some(true);
    let start_s = match &m.start_time {
        Some(t) => {
            Some(super::netcdf::parse_rfc3339(t).map_err(|e| bad("start_time", e.to_string()))?)
        }
        None => None,
    };
    let altitude_m = m.margins.altitude_m;
    if !(altitude_m.is_finite() && (0.0..=1000.0).contains(&altitude_m)) {
        return Err(bad(
            "margins.altitude_m",
            format!("must be a height in [0, 1000] m, got {altitude_m}"),
        ));
    }
    let origin = match (&m.origin, latlon) {
        (None, _) => None,
        (Some(_), true) => {
            return Err(bad(
                "origin",
                "origin places x_m/y_m waypoints on the globe; these waypoints are lat/lon".into(),
            ));
        }
        (Some(o), false) => {
            if !(o.lat.is_finite() && (-90.0..=90.0).contains(&o.lat)) {
                return Err(bad(
                    "origin.lat",
                    format!(
                        "latitude {} is beyond +-90 degrees{}",
                        o.lat,
                        swap_hint(o.lat, o.lon)
                    ),
                ));
            }
            if !(o.lon.is_finite() && (-180.0..=360.0).contains(&o.lon)) {
                return Err(bad(
                    "origin.lon",
                    format!("longitude {} is outside [-180, 360] degrees", o.lon),
                ));
            }
            Some((o.lat, o.lon))
        }
    };

    // The current field.
    let mut warnings = Vec::new();
    let mut own_floor = None;
    let mut current_source = serde_json::json!({ "kind": current_kind(&m.current) });
    let field = match &m.current {
        None => CurrentField::Uniform(Current::default()),
        Some(CurrentSpec::Uniform {
            north_mps,
            east_mps,
        }) => {
            if !(north_mps.is_finite() && east_mps.is_finite()) {
                return Err(bad(
                    "current.uniform",
                    "components must be finite numbers".into(),
                ));
            }
            CurrentField::Uniform(Current {
                north_mps: *north_mps,
                east_mps: *east_mps,
            })
        }
        Some(CurrentSpec::Profile {
            depth_m,
            north_mps,
            east_mps,
        }) => CurrentField::Profile(
            DepthProfile::new(
                depth_m.clone(),
                north_mps.clone(),
                east_mps.clone(),
                "current.profile",
            )
            .map_err(|e| {
                let crate::current::CurrentError::Invalid { path, message } = e;
                bad(&path, message)
            })?,
        ),
        Some(CurrentSpec::Grid { file: gf }) => {
            let gp = base.join(gf);
            if !gp.exists() {
                return Err(bad(
                    "current.grid.file",
                    format!("no such file {}", gp.display()),
                ));
            }
            let g = load_grid(&gp)?;
            files.push(gp.clone());
            if (g.frame == Frame::LatLon) != latlon {
                return Err(bad(
                    "current.grid.file",
                    format!(
                        "{} uses other axes than the waypoints (lat/lon vs x_m/y_m)",
                        gp.display()
                    ),
                ));
            }
            CurrentField::Grid(g)
        }
        Some(CurrentSpec::Netcdf(spec)) => {
            if !latlon {
                return Err(bad(
                    "current.netcdf",
                    "a NetCDF current needs lat/lon waypoints".into(),
                ));
            }
            let window = start_s.map(|t| (t, t + mission_horizon_s(&positions)));
            let around = area_points(&positions, area, m.route == RouteMode::Free);
            let r = read_netcdf_current(spec, base, &positions, &around, window, b.depth_m[1])
                .map_err(|(p, e)| bad(p, e))?;
            own_floor = Some(r.floor);
            current_source = r.source;
            warnings.extend(r.warnings);
            r.field
        }
    };
    let floor = match &m.bathymetry {
        None => own_floor,
        Some(BathymetrySpec::Netcdf { path: bp, variable }) => {
            if !latlon {
                return Err(bad(
                    "bathymetry.netcdf",
                    "a bathymetry grid needs lat/lon waypoints".into(),
                ));
            }
            let route = route_points(&positions);
            let around = area_points(&positions, area, m.route == RouteMode::Free);
            let req = super::netcdf::BathymetryRequest {
                path: &base.join(bp),
                variable: variable.as_deref(),
                route: &route,
                around: &around,
            };
            let (f, src) = super::netcdf::read_bathymetry(&req)
                .map_err(|e| bad("bathymetry.netcdf.path", e.to_string()))?;
            current_source["bathymetry"] = src;
            Some(f)
        }
    };

    m.margins
        .validate(&vehicle.limits)
        .map_err(|e| bad(&format!("margins.{}", e.path()), e.message().to_string()))?;
    let names: Vec<String> = m
        .waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| {
            w.name
                .as_ref()
                .map_or_else(|| format!("WP{i}"), |n| n.trim().to_string())
        })
        .collect();
    let tag = |i: usize| WaypointTag {
        name: names[i].clone(),
        radius_m: m.waypoints[i].radius_m,
    };

    // Legs.
    let cap_all = b.depth_m[1];
    let mut legs = Vec::with_capacity(positions.len() - 1);
    let mut leg_caps_m = Vec::with_capacity(positions.len() - 1);
    for i in 1..positions.len() {
        let cap = m.waypoints[i]
            .max_depth_m
            .map_or(cap_all, |d| d.min(cap_all));
        leg_caps_m.push(cap);
        let leg = match (&field, &floor) {
            // The same current everywhere and no sea floor: looked up once,
            // not per segment.
            (CurrentField::Uniform(_) | CurrentField::Profile(_), None) => {
                let (a, z) = (positions[i - 1], positions[i]);
                let (a0, a1) = a.coords();
                match field.local(a0, a1) {
                    Some(c) => Ok(Leg::with_current(i - 1, a, z, cap, c)),
                    None => Err(a),
                }
            }
            _ => Leg::through(
                i - 1,
                positions[i - 1],
                positions[i],
                cap,
                &field,
                floor.as_ref(),
                altitude_m,
            ),
        }
        .map_err(|p| {
            let (a0, a1) = p.coords();
            let ext = match field.grid() {
                Some(g) => {
                    let ((l0, h0), (l1, h1)) = g.extent();
                    format!(" (grid covers [{l0}, {h0}] x [{l1}, {h1}])")
                }
                None => String::new(),
            };
            bad(
                "current.grid.file",
                format!(
                    "the grid does not cover the route: leg {i} passes ({a0:.5}, {a1:.5}){ext}"
                ),
            )
        })?;
        if !(leg.length_m >= MIN_LEG_LENGTH_M) {
            return Err(bad(
                &format!("waypoints[{i}]"),
                format!(
                    "leg {i} has zero length: waypoints[{}] and waypoints[{i}] are the same point ({:.3} m apart)",
                    i - 1,
                    leg.length_m
                ),
            ));
        }
        legs.push(leg.with_tags(tag(i - 1), tag(i)));
    }

    // Objective and baseline.
    let o = &m.objective;
    let objective = match (o.minimize, o.deadline_h, o.battery_j) {
        (Minimize::Energy, None, None) => Objective::Energy,
        (Minimize::Energy, Some(h), None) => {
            if !(h.is_finite() && h > 0.0) {
                return Err(bad(
                    "objective.deadline_h",
                    format!("must be a positive number of hours, got {h}"),
                ));
            }
            Objective::EnergyWithDeadline(h * 3600.0)
        }
        (Minimize::Time, None, Some(bj)) => {
            if !(bj.is_finite() && bj > 0.0) {
                return Err(bad(
                    "objective.battery_j",
                    format!("must be a positive energy, got {bj}"),
                ));
            }
            Objective::TimeWithBattery(bj)
        }
        (Minimize::Time, _, None) => {
            return Err(bad(
                "objective.battery_j",
                "minimize \"time\" needs battery_j".into(),
            ));
        }
        (Minimize::Energy, _, Some(_)) => {
            return Err(bad(
                "objective.battery_j",
                "battery_j goes with minimize \"time\"".into(),
            ));
        }
        (Minimize::Time, Some(_), Some(_)) => {
            return Err(bad(
                "objective.deadline_h",
                "deadline_h goes with minimize \"energy\"".into(),
            ));
        }
    };
    let baseline = match &m.baseline {
        Some(bs) => {
            if !(bs.speed_mps.is_finite() && bs.speed_mps > 0.0) {
                return Err(bad(
                    "baseline.speed_mps",
                    format!("must be positive, got {}", bs.speed_mps),
                ));
            }
            if !(bs.gamma_deg.is_finite() && bs.gamma_deg > 0.0 && bs.gamma_deg < 90.0) {
                return Err(bad(
                    "baseline.gamma_deg",
                    format!("must be in (0, 90), got {}", bs.gamma_deg),
                ));
            }
            if !(bs.depth_m.is_finite() && bs.depth_m > 0.0) {
                return Err(bad(
                    "baseline.depth_m",
                    format!("must be positive, got {}", bs.depth_m),
                ));
            }
            CycleSetting::symmetric(bs.speed_mps, bs.gamma_deg, bs.depth_m)
        }
        None => CycleSetting::symmetric(DEFAULT_BASELINE.0, DEFAULT_BASELINE.1, b.depth_m[1]),
    };
    let density = m.density.clone();
    if let Some(d) = &density {
        let max = d.max_depth_m();
        if b.depth_m[1] > max && legs.iter().any(|l| l.depth_cap_m > max) {
            return Err(bad(
                "bounds.depth_m",
                format!(
                    "dives to {} m go past the density table's last row ({max} m)",
                    b.depth_m[1]
                ),
            ));
        }
    }
    Ok(LoadedMission {
        mission: Mission {
            name: m.name.clone(),
            legs,
            cond: CycleConditions {
                current_down_mps: m.current_down_mps,
                t_add_s: s.t_add_s,
                t_com_s: s.t_com_s,
            },
            bounds,
            symmetric: m.symmetric,
            objective,
            baseline,
            start_s,
        },
        vehicle,
        density,
        waypoint_names: names,
        margins: m.margins,
        field,
        floor,
        altitude_m,
        current_source,
        origin,
        warnings: [
            knots_hint("bounds.speed_mps", b.speed_mps[0], b.speed_mps[1]),
            radians_hint("bounds.gamma_deg", b.gamma_deg[0], b.gamma_deg[1]),
        ]
        .into_iter()
        .flatten()
        .chain(warnings)
        .collect(),
        files,
        leg_caps_m,
        route_free: m.route == RouteMode::Free,
    })
}

/// The name of a current's form, for plan.json's `current_source`.
fn current_kind(c: &Option<CurrentSpec>) -> &'static str {
    match c {
        None => "still",
        Some(CurrentSpec::Uniform { .. }) => "uniform",
        Some(CurrentSpec::Profile { .. }) => "profile",
        Some(CurrentSpec::Grid { .. }) => "grid",
        Some(CurrentSpec::Netcdf(_)) => "netcdf",
    }
}

/// Points along the route as (lat, lon), in order: each leg's ends and
/// the ends and midpoints of its segments (what the legs look up).
fn route_points(positions: &[Position]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for w in positions.windows(2) {
        let (len, _) = crate::plan::geometry::length_and_bearing(&w[0], &w[1]);
        let n = ((len / crate::plan::leg::SEGMENT_LENGTH_M).ceil() as usize).max(1);
        for k in 0..=2 * n {
            let p = crate::plan::geometry::interpolate(&w[0], &w[1], k as f64 / (2 * n) as f64);
            out.push(p.coords());
        }
    }
    out
}

/// The corners (lat, lon) of the boxes `area` adds to the track: each
/// routed pair's box widened by the margin (none for [`ReadArea::Track`]).
fn area_points(positions: &[Position], area: ReadArea, free: bool) -> Vec<(f64, f64)> {
    let ReadArea::Route { margin_fraction } = area else {
        return Vec::new();
    };
    let pairs: Vec<(Position, Position)> = match (free, positions.first(), positions.last()) {
        (true, Some(a), Some(b)) => vec![(*a, *b)],
        _ => positions.windows(2).map(|w| (w[0], w[1])).collect(),
    };
    let m_per_deg = crate::plan::route::lattice::metres_per_degree();
    let mut out = Vec::new();
    for (a, b) in pairs {
        let (dist_m, _) = crate::plan::geometry::length_and_bearing(&a, &b);
        let ((la, lo), (lb, mut ob)) = (a.coords(), b.coords());
        // The pair's longitudes one interval, as the track unrolls them.
        ob = lo + (ob - lo + 180.0).rem_euclid(360.0) - 180.0;
        let (lat0, lat1) = (la.min(lb), la.max(lb));
        let dlat = margin_fraction * dist_m / m_per_deg;
        let (lat0, lat1) = ((lat0 - dlat).max(-90.0), (lat1 + dlat).min(90.0));
        let cos = lat0.abs().max(lat1.abs()).to_radians().cos().max(0.05);
        // Under half a turn in all, so the corners unroll as one interval.
        let most = (0.5 * (179.0 - (ob - lo).abs())).max(0.0);
        let dlon = (margin_fraction * dist_m / (m_per_deg * cos)).min(most);
        let (lon0, lon1) = (lo.min(ob) - dlon, lo.max(ob) + dlon);
        out.extend([(lat0, lon0), (lat1, lon0), (lat1, lon1), (lat0, lon1)]);
    }
    out
}

/// The longest a mission can take, s: its length at 5 cm/s over ground
/// (slower than any glider worth planning), plus a day. Bounds the time
/// steps read.
fn mission_horizon_s(positions: &[Position]) -> f64 {
    let len: f64 = positions
        .windows(2)
        .map(|w| crate::plan::geometry::length_and_bearing(&w[0], &w[1]).0)
        .sum();
    len / 0.05 + 86_400.0
}

/// Reads a NetCDF current over the route; `Err` is (mission field path, message).
fn read_netcdf_current(
    spec: &NetcdfSpec,
    base: &Path,
    positions: &[Position],
    around: &[(f64, f64)],
    window_s: Option<(f64, f64)>,
    max_depth_m: f64,
) -> Result<super::netcdf::FieldRead, (&'static str, String)> {
    let paths: Vec<std::path::PathBuf> = match (&spec.path, &spec.paths) {
        (Some(p), None) => vec![base.join(p)],
        (None, Some(ps)) if !ps.is_empty() => ps.iter().map(|p| base.join(p)).collect(),
        _ => {
            return Err((
                "current.netcdf",
                "give either path (one file) or paths (a non-empty list of files)".into(),
            ));
        }
    };
    let route = route_points(positions);
    let req = super::netcdf::FieldRequest {
        paths: &paths,
        u: spec.u.as_deref(),
        v: spec.v.as_deref(),
        route: &route,
        around,
        window_s,
        max_depth_m,
    };
    let key = if spec.path.is_some() {
        "current.netcdf.path"
    } else {
        "current.netcdf.paths"
    };
    super::netcdf::read_field(&req).map_err(|e| (key, e.to_string()))
}

/// A grid file as written.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct GridFile {
    #[serde(default)]
    lat: Option<Vec<f64>>,
    #[serde(default)]
    lon: Option<Vec<f64>>,
    #[serde(default)]
    x_m: Option<Vec<f64>>,
    #[serde(default)]
    y_m: Option<Vec<f64>>,
    #[serde(default)]
    depth_m: Option<Vec<f64>>,
    north_mps: serde_json::Value,
    east_mps: serde_json::Value,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

/// Reads a current grid file: axes `lat`/`lon` or `x_m`/`y_m`, optional
/// `depth_m`; `north_mps`/`east_mps` as `[i][j]` (first axis, second axis)
/// or `[k][i][j]` with a depth axis.
pub fn load_grid(path: &Path) -> Result<CurrentGrid, IoError> {
    let file = path.display().to_string();
    let text = json::read_text(path, json::MAX_GRID_BYTES)?;
    parse_grid(&text, &file)
}

/// Parses and validates the text of a current grid file (see
/// [`load_grid`]); `file` names it in errors.
pub fn parse_grid(text: &str, file: &str) -> Result<CurrentGrid, IoError> {
    let file = file.to_string();
    let text = json::strip_bom(text);
    let g: GridFile = json::parse_explained(text, &file)?;
    let bad = |p: &str, msg: String| IoError::invalid(&file, text, p, msg);
    let (frame, a0, a1, n0, n1) = match (g.lat, g.lon, g.x_m, g.y_m) {
        (Some(a), Some(b), None, None) => (Frame::LatLon, a, b, "lat", "lon"),
        (None, None, Some(a), Some(b)) => (Frame::Local, a, b, "x_m", "y_m"),
        _ => {
            return Err(bad(
                "",
                "a grid needs axes lat and lon, or x_m and y_m".into(),
            ));
        }
    };
    let depth_axis = g.depth_m.clone().unwrap_or_default();
    let mut axes = vec![(n0, &a0), (n1, &a1)];
    if g.depth_m.is_some() {
        axes.push(("depth_m", &depth_axis));
    }
    for (name, ax) in axes {
        let (lo, hi) = match name {
            "lat" => (-90.0, 90.0),
            "lon" => (-180.0, 360.0),
            "depth_m" => (0.0, 12_000.0),
            _ => (-MAX_LOCAL_M, MAX_LOCAL_M),
        };
        if ax.is_empty() {
            return Err(bad(name, "axis is empty".into()));
        }
        if let Some(i) = ax
            .iter()
            .position(|v| !(v.is_finite() && *v >= lo && *v <= hi))
        {
            return Err(bad(
                &format!("{name}[{i}]"),
                format!("{} is outside [{lo}, {hi}]", ax[i]),
            ));
        }
        if let Some(i) = ax.windows(2).position(|w| w[1] <= w[0]) {
            return Err(bad(
                &format!("{name}[{}]", i + 1),
                "axis must increase strictly".into(),
            ));
        }
    }
    let depths = g.depth_m.clone().unwrap_or_else(|| vec![0.0]);
    let read = |name: &str, v: &serde_json::Value| -> Result<Vec<Vec<Vec<f64>>>, IoError> {
        // Normalise to [k][i][j].
        let layers: Vec<&serde_json::Value> = if g.depth_m.is_some() {
            v.as_array()
                .ok_or_else(|| bad(name, "must be an array over depth_m".into()))?
                .iter()
                .collect()
        } else {
            vec![v]
        };
        if layers.len() != depths.len() {
            return Err(bad(
                name,
                format!(
                    "has {} depth layers, depth_m has {}",
                    layers.len(),
                    depths.len()
                ),
            ));
        }
        let mut out = Vec::new();
        for (k, layer) in layers.iter().enumerate() {
            let pk = if g.depth_m.is_some() {
                format!("{name}[{k}]")
            } else {
                name.to_string()
            };
            let rows = layer
                .as_array()
                .ok_or_else(|| bad(&pk, format!("must be an array over {n0}")))?;
            if rows.len() != a0.len() {
                return Err(bad(
                    &pk,
                    format!("has {} rows, {n0} has {}", rows.len(), a0.len()),
                ));
            }
            let mut lay = Vec::new();
            for (i, r) in rows.iter().enumerate() {
                let pi = format!("{pk}[{i}]");
                let cols = r
                    .as_array()
                    .ok_or_else(|| bad(&pi, format!("must be an array over {n1}")))?;
                if cols.len() != a1.len() {
                    return Err(bad(
                        &pi,
                        format!("has {} values, {n1} has {}", cols.len(), a1.len()),
                    ));
                }
                let mut row = Vec::new();
                for (j, c) in cols.iter().enumerate() {
                    match c.as_f64() {
                        Some(x) if x.is_finite() && x.abs() <= MAX_CURRENT_MPS => row.push(x),
                        // No water at this node (land), checked per node below.
                        _ if c.is_null() => row.push(f64::NAN),
                        _ => {
                            return Err(bad(
                                &format!("{pi}[{j}]"),
                                format!(
                                    "must be a number of m/s within +-{MAX_CURRENT_MPS} (or null where there is no water), got {c}"
                                ),
                            ));
                        }
                    }
                }
                lay.push(row);
            }
            out.push(lay);
        }
        Ok(out)
    };
    let north = read("north_mps", &g.north_mps)?;
    let east = read("east_mps", &g.east_mps)?;
    let mut nodes = Vec::with_capacity(a0.len() * a1.len());
    let mut land = Vec::with_capacity(a0.len() * a1.len());
    for i in 0..a0.len() {
        for j in 0..a1.len() {
            let mut n: Vec<f64> = north.iter().map(|l| l[i][j]).collect();
            let mut e: Vec<f64> = east.iter().map(|l| l[i][j]).collect();
            let dry = n.iter().chain(&e).filter(|v| v.is_nan()).count();
            if dry > 0 && dry < n.len() + e.len() {
                let at = if g.depth_m.is_some() {
                    format!("north_mps[..][{i}][{j}]")
                } else {
                    format!("north_mps[{i}][{j}]")
                };
                return Err(bad(
                    &at,
                    format!(
                        "node ({}, {}) is null (no water) in some components or depths only: \
                         a JSON grid marks a whole node as land, null in every layer of both components",
                        a0[i], a1[j]
                    ),
                ));
            }
            land.push(dry > 0);
            if dry > 0 {
                // Never read (land takes no weight); zeros keep the shared depth axis.
                n.fill(0.0);
                e.fill(0.0);
            }
            nodes.push(
                DepthProfile::new(depths.clone(), n, e, "grid").map_err(|err| {
                    let crate::current::CurrentError::Invalid { path, message } = err;
                    let p = path.strip_prefix("grid.").unwrap_or(&path);
                    bad(p, message)
                })?,
            );
        }
    }
    Ok(CurrentGrid {
        frame,
        axis0: a0,
        axis1: a1,
        nodes,
        land: if land.contains(&true) {
            land
        } else {
            Vec::new()
        },
    })
}

//! Mission files (JSON, documented in docs/mission-format.md) and current
//! grid files: the file types and their schema, parsing and checking into
//! a [`MissionSpec`] with file, line and JSON path in every error
//! ([`spec`]), and reading the water a spec names over the area the
//! planner asks for ([`water`]). Building the legs is the planner's
//! ([`plan::Mission::build`](crate::plan::Mission::build)).

use std::path::Path;

use schemars::JsonSchema;
use serde::Deserialize;
use serde_json::value::RawValue;

use super::{IoError, json};
use crate::model::{DensityModel, Margins, Vehicle};
pub use crate::plan::RouteMode;

mod avoid;
mod ensemble;
mod grid;
pub mod spec;
pub mod water;

pub use avoid::{AvoidSpec, CornerSpec};
pub use grid::{load_grid, parse_grid};
pub use spec::{MissionSpec, parse_mission_spec};
pub use water::MissionWater;

/// Surface time per cycle defaults, s (the paper leaves them open).
pub const DEFAULT_T_ADD_S: f64 = 600.0;
/// Communication time per cycle default, s.
pub const DEFAULT_T_COM_S: f64 = 300.0;
/// Strongest horizontal current a mission or grid may give, m/s (the
/// command line's cap; the strongest ocean currents are about 2.5 m/s).
pub const MAX_CURRENT_MPS: f64 = 5.0;
/// Largest |x_m| or |y_m| of a local waypoint, m (10,000 km).
pub const MAX_LOCAL_M: f64 = 1e7;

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
    #[schemars(with = "Option<CurrentSchema>")]
    pub current: Option<CurrentEntry>,
    /// How `replan` corrects the forecast with the glider's own measured
    /// currents (on by default; docs/replanning.md).
    #[serde(default)]
    pub correct_with_logs: CorrectWithLogs,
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
    /// An operating envelope that tightens the vehicle's, bound by bound
    /// (docs/envelope.md).
    #[serde(default)]
    pub envelope: crate::model::Envelope,
    /// When the mission starts (RFC 3339, e.g. "2026-03-01T06:00:00Z");
    /// needed with a current that changes in time.
    #[serde(default)]
    pub start_time: Option<String>,
    /// A bathymetry grid that overrides the current file's own sea floor.
    #[serde(default)]
    pub bathymetry: Option<BathymetrySpec>,
    /// For `glider-plan route`: "waypoints" (default) routes between each
    /// pair of consecutive waypoints; "free" only from the first to the
    /// last; or an object with that `mode` and the route's options.
    #[serde(default)]
    pub route: RouteSpec,
    /// No-go zones a route keeps out of, each with a buffer (GeoJSON
    /// files or inline polygons); `optimize` refuses a straight leg that
    /// crosses one.
    #[serde(default)]
    pub avoid: Vec<AvoidSpec>,
}

/// The mission's `route`: a mode word, or an object with the mode and the
/// route's options.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema, PartialEq)]
#[serde(untagged)]
pub enum RouteSpec {
    /// "waypoints" or "free".
    Mode(RouteMode),
    /// {"mode": "waypoints", "turn_penalty_m_per_deg": 20}.
    Options(RouteOptions),
}

impl Default for RouteSpec {
    fn default() -> Self {
        RouteSpec::Mode(RouteMode::default())
    }
}

impl RouteSpec {
    /// How the waypoints are treated.
    pub fn mode(&self) -> RouteMode {
        match self {
            RouteSpec::Mode(m) => *m,
            RouteSpec::Options(o) => o.mode,
        }
    }

    /// The turn penalty, metres per degree (0 without one).
    pub fn turn_penalty_m_per_deg(&self) -> f64 {
        match self {
            RouteSpec::Mode(_) => 0.0,
            RouteSpec::Options(o) => o.turn_penalty_m_per_deg,
        }
    }
}

/// The route's options.
#[derive(Debug, Clone, Copy, Default, Deserialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RouteOptions {
    /// "waypoints" (default) or "free", as the word form.
    #[serde(default)]
    pub mode: RouteMode,
    /// Each degree of heading change between lattice edges costs what this
    /// many metres of track cost in still water (energy or time, as the
    /// route minimises); keeps the route from zig-zagging where the cost
    /// barely differs. Default 0: no penalty.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = 1000.0))]
    pub turn_penalty_m_per_deg: f64,
}

/// How `replan` corrects the current with the dives' measured DACs
/// (optimal interpolation, `current::correct`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CorrectWithLogs {
    /// Whether `replan` corrects the current. Default true.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Gaussian length scale L, km. Default 20.
    #[serde(default = "d_length_km")]
    #[schemars(range(min = 1.0, max = 500.0))]
    pub length_km: f64,
    /// Gaussian time scale T, days. Default 2.
    #[serde(default = "d_time_days")]
    #[schemars(range(min = 0.05, max = 60.0))]
    pub time_days: f64,
    /// Observation noise over the misfit field's variance. Default 0.1.
    #[serde(default = "d_noise_ratio")]
    #[schemars(range(min = 0.001, max = 10.0))]
    pub noise_ratio: f64,
}

fn yes() -> bool {
    true
}
fn d_length_km() -> f64 {
    crate::current::correct::OiScales::default().length_m / 1000.0
}
fn d_time_days() -> f64 {
    crate::current::correct::OiScales::default().time_s / 86_400.0
}
fn d_noise_ratio() -> f64 {
    crate::current::correct::OiScales::default().noise_ratio
}

impl Default for CorrectWithLogs {
    fn default() -> Self {
        Self {
            enabled: true,
            length_km: d_length_km(),
            time_days: d_time_days(),
            noise_ratio: d_noise_ratio(),
        }
    }
}

impl CorrectWithLogs {
    /// The interpolation's scales, SI.
    pub fn scales(&self) -> crate::current::correct::OiScales {
        crate::current::correct::OiScales {
            length_m: self.length_km * 1000.0,
            time_s: self.time_days * 86_400.0,
            noise_ratio: self.noise_ratio,
        }
    }
}

/// A bathymetry file.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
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
#[derive(Debug, Clone, Deserialize, JsonSchema)]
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
    /// Several sources planned against together (the members of an
    /// ensemble forecast, or several models side by side):
    /// `{"ensemble": [SOURCE, ...], "weights": [...]}`.
    #[serde(skip)]
    Ensemble(EnsembleSpec),
}

/// Only for the schema: what `current` may hold.
#[derive(JsonSchema)]
#[serde(untagged)]
#[allow(dead_code)]
enum CurrentSchema {
    /// One source.
    One(CurrentSpec),
    /// An ensemble of sources.
    Ensemble(EnsembleSpec),
}

/// A mission's `current` as read: one source (`{"uniform": ...}`, ...)
/// or an ensemble (`{"ensemble": [...], "weights": [...]}`), told apart
/// by the first key so that every error keeps its full path
/// (`current.uniform.north_mps`, `current.ensemble[2].netcdf.path`).
#[derive(Debug, Clone)]
pub struct CurrentEntry(pub CurrentSpec);

impl<'de> Deserialize<'de> for CurrentEntry {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(EntryVisitor)
    }
}

/// Reads a `current` object by its first key.
struct EntryVisitor;

impl<'de> serde::de::Visitor<'de> for EntryVisitor {
    type Value = CurrentEntry;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(
            "an object {\"uniform\": ...}, {\"profile\": ...}, {\"grid\": ...}, {\"netcdf\": ...} or {\"ensemble\": [...]}",
        )
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<CurrentEntry, A::Error> {
        use serde::de::Error as _;
        use serde::de::value::MapAccessDeserializer;
        let Some(first) = map.next_key::<String>()? else {
            return Err(A::Error::custom(
                "an empty object is no current: give one of uniform, profile, grid, netcdf or ensemble",
            ));
        };
        let ensemble = first == "ensemble" || first == "weights";
        let rest = MapAccessDeserializer::new(Prefixed {
            first: Some(first),
            inner: &mut map,
        });
        let spec = if ensemble {
            CurrentSpec::Ensemble(EnsembleSpec::deserialize(rest)?)
        } else {
            CurrentSpec::deserialize(rest)?
        };
        if !ensemble && let Some(k) = map.next_key::<String>()? {
            return Err(A::Error::custom(format!(
                "one form per current: `{k}` beside another"
            )));
        }
        Ok(CurrentEntry(spec))
    }
}

/// A map whose first key was read already, handed back first.
struct Prefixed<'a, A> {
    first: Option<String>,
    inner: &'a mut A,
}

impl<'de, A: serde::de::MapAccess<'de>> serde::de::MapAccess<'de> for Prefixed<'_, A> {
    type Error = A::Error;

    fn next_key_seed<K: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, A::Error> {
        use serde::de::IntoDeserializer;
        match self.first.take() {
            Some(k) => seed
                .deserialize(IntoDeserializer::<A::Error>::into_deserializer(k))
                .map(Some),
            None => self.inner.next_key_seed(seed),
        }
    }

    fn next_value_seed<V: serde::de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, A::Error> {
        self.inner.next_value_seed(seed)
    }
}

/// An ensemble of current sources (docs/mission-format.md).
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EnsembleSpec {
    /// The members, each any single current source (not an ensemble);
    /// at least one, at most [`MAX_MEMBERS`].
    #[schemars(length(min = 1, max = 1000))]
    pub ensemble: Vec<CurrentSpec>,
    /// Each member's weight (> 0; scaled to sum to 1). Default: equal.
    #[serde(default)]
    #[schemars(inner(range(min = 1e-12, max = 1e12)))]
    pub weights: Option<Vec<f64>>,
}

/// Most members an ensemble may have.
pub const MAX_MEMBERS: usize = 1000;

/// A NetCDF current: one file, or a forecast split along time.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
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
    /// For a file with a member dimension: the members' weights, one per
    /// member in file order, each a finite number > 0 (scaled to sum to
    /// 1; default: equal).
    #[serde(default)]
    #[schemars(inner(range(min = 1e-12, max = 1e12)))]
    pub weights: Option<Vec<f64>>,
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
    /// With "energy": least energy with every leg made good at no less
    /// than this many km per day (surface time included). 200 km/day is
    /// 2.3 m/s over ground, past any glider.
    #[serde(default)]
    #[schemars(range(min = 0.1, max = 200.0))]
    pub min_km_per_day: Option<f64>,
    /// With "energy": what an hour of the mission is worth, J; each leg
    /// minimises energy + this x time. 1e6 J/h is 278 W, over a hundred
    /// times a glider's hotel load.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = 1e6))]
    pub value_of_time_j_per_h: Option<f64>,
    /// With an ensemble current: what the plan minimises over the
    /// members' energies. Default "mean".
    #[serde(default)]
    pub robust: Option<crate::plan::ensemble::Robust>,
    /// With `robust: "cvar"`: the level, the mean of the worst
    /// (1 - alpha) of the members by weight. Default 0.9.
    #[serde(default)]
    #[schemars(range(min = 0.5, max = 0.99))]
    pub alpha: Option<f64>,
    /// With an ensemble current and a deadline: the least share of the
    /// members (by weight) the plan must arrive in.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = 1.0))]
    pub p_arrive_min: Option<f64>,
    /// With an ensemble current and a battery: the least share of the
    /// members (by weight) the plan must keep within the battery in.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = 1.0))]
    pub p_reserve_min: Option<f64>,
}
impl Default for ObjectiveSpec {
    fn default() -> Self {
        Self {
            minimize: Minimize::Energy,
            deadline_h: None,
            battery_j: None,
            min_km_per_day: None,
            value_of_time_j_per_h: None,
            robust: None,
            alpha: None,
            p_arrive_min: None,
            p_reserve_min: None,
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

/// The name standing for standard input where a mission path is expected.
pub const STDIN_PATH: &str = "-";

/// Reads and checks a mission file; `-` reads standard input (its
/// relative paths resolve against the working directory, and errors name
/// it `<stdin>`).
pub fn read_mission_spec(path: &Path) -> Result<MissionSpec, IoError> {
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
        return parse_mission_spec(&text, "<stdin>", Path::new(""));
    }
    let file = path.display().to_string();
    let text = json::read_text(path, json::MAX_JSON_BYTES)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_mission_spec(&text, &file, &base)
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
pub(crate) fn swap_hint(lat: f64, lon: f64) -> String {
    if lon.is_finite() && lon.abs() <= 90.0 && lat.abs() <= 180.0 {
        format!(" (lat and lon look swapped: did you mean lat {lon}, lon {lat}?)")
    } else {
        String::new()
    }
}

/// `outer.inner`, or `outer` alone for an empty `inner`.
pub(crate) fn join_path(outer: &str, inner: &str) -> String {
    if inner.is_empty() {
        outer.to_string()
    } else if inner.starts_with('[') {
        format!("{outer}{inner}")
    } else {
        format!("{outer}.{inner}")
    }
}

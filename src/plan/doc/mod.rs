//! plan.json as one type: [`PlanDoc`], what `optimize --output` and
//! `route --output` write, what `export` reads, and what
//! `glider-plan schema plan` describes.
//!
//! The fields of every struct are declared in the order the file has its
//! keys: sorted, because the plan was first written through a
//! `serde_json::Map` (a `BTreeMap` here, no `preserve_order`). Serializing
//! a document directly or through a `serde_json::Value` gives the same
//! bytes, and those bytes are the ones written before this type existed.
//!
//! A JSON `null` stands for a number that is not there (or not finite:
//! serde_json writes NaN and infinities as `null`). Keys that are `null`
//! in today's plans are `Option`s written as `null`; keys that only some
//! plans have (an infeasible leg has no setting, a plan made before start
//! times existed has no `start_time`) are skipped when absent.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::PlanStatus;

pub mod build;
pub mod ensemble;
pub mod replan;

pub use build::{
    FLIGHT_NUMBERS, current_source_doc, flight_json, flight_numbers, main_part, margins_doc,
    plan_doc,
};

/// A key that plans either omit or write, possibly as `null`: absent is
/// `None`, `null` is `Some(None)` (plans older than the key omit it).
mod double_option {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer, T: Serialize>(
        v: &Option<Option<T>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => x.serialize(s),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        d: D,
    ) -> Result<Option<Option<T>>, D::Error> {
        Option::<T>::deserialize(d).map(Some)
    }
}

/// A plan as plan.json holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PlanDoc {
    /// The plan flown with one fixed setting on every leg, for comparison.
    pub baseline: BaselineDoc,
    /// What the current (and bathymetry) were read from. Written by
    /// `optimize` and `route`; absent in plans made before it was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_source: Option<CurrentSource>,
    /// How long the battery lasts to the reserve: written by `replan`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub endurance: Option<replan::EnduranceDoc>,
    /// The plan flown in every member of an ensemble current: written by
    /// `optimize` and `route` with an ensemble source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ensemble: Option<ensemble::EnsembleDoc>,
    /// The legs in order.
    pub legs: Vec<LegDoc>,
    /// The margins the plan asked for.
    pub margins: MarginsDoc,
    /// The cycle model that costed the legs: `paper` or `depth-resolved`.
    pub model: String,
    /// The mission's name.
    pub name: String,
    /// Why the plan is not optimal (`null` when it is).
    pub reason: Option<String>,
    /// Where and when a re-plan at sea started: written by `replan`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replanned_from: Option<replan::ReplannedFromDoc>,
    /// What `route` adds: the straight legs compared, the routed
    /// waypoints, the fixed-depth route and the searches.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub route: Option<RouteDoc>,
    /// How far the plan falls short of the battery or the deadline
    /// (`null` when it does not).
    pub shortfall: Option<Shortfall>,
    /// The mission's start, RFC 3339 UTC (`null` without one; absent in
    /// plans made before start times existed).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "double_option"
    )]
    #[schemars(with = "Option<String>")]
    pub start_time: Option<Option<String>>,
    /// The plan's status.
    pub status: StatusDoc,
    /// Totals over the legs.
    pub total: TotalDoc,
    /// The vehicle's name.
    pub vehicle: String,
    /// Warnings: the loader's (assumed units, a start past the forecast),
    /// then the planner's. Absent in plans made before they were written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warnings: Option<Vec<String>>,
}

/// A plan's status, as [`PlanStatus::name`] spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum StatusDoc {
    /// Every leg flown, within the battery and the deadline, at least cost.
    Optimal,
    /// Some leg cannot be flown.
    Infeasible,
    /// The legs can be flown, but not by the deadline.
    DeadlineMissed,
    /// The legs can be flown, but not on the battery.
    BatteryShort,
}

impl From<PlanStatus> for StatusDoc {
    fn from(s: PlanStatus) -> Self {
        match s {
            PlanStatus::Optimal => StatusDoc::Optimal,
            PlanStatus::Infeasible => StatusDoc::Infeasible,
            PlanStatus::DeadlineMissed => StatusDoc::DeadlineMissed,
            PlanStatus::BatteryShort => StatusDoc::BatteryShort,
        }
    }
}

/// The baseline: every leg at one fixed setting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BaselineDoc {
    /// Its energy, J (`null` when some leg cannot be flown so).
    pub energy_j: Option<f64>,
    /// What the plan saves against it, percent of its energy.
    pub saving_percent: Option<f64>,
    /// Its time, s.
    pub time_s: Option<f64>,
}

/// Totals over a plan's legs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TotalDoc {
    /// Length of the legs, m.
    pub distance_m: f64,
    /// Energy, J (`null` when some leg cannot be flown).
    pub energy_j: Option<f64>,
    /// Time, s (`null` when some leg cannot be flown).
    pub time_s: Option<f64>,
}

/// How far a plan falls short: energy for a battery too small, time for a
/// deadline missed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum Shortfall {
    /// Energy beyond the battery.
    Energy {
        /// Energy beyond the battery, J.
        energy_j: f64,
    },
    /// Time beyond the deadline.
    Time {
        /// Time beyond the deadline, s.
        time_s: f64,
    },
}

/// The margins a plan asked for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MarginsDoc {
    /// Least height kept above the sea floor, m.
    pub altitude_m: f64,
    /// Ballast kept in reserve at each end of the range, fraction of it.
    pub ballast_fraction: f64,
    /// Depth kept below the rating, fraction of the rating.
    pub depth_rating_fraction: f64,
    /// Battery travel kept at each end, m.
    pub r_p1_m: f64,
}

/// A waypoint as a plan's leg names it: lat/lon or x/y, its name and the
/// arrival radius the mission gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WaypointDoc {
    /// Latitude, degrees north (lat/lon missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    /// Longitude, degrees east (lat/lon missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
    /// Name.
    pub name: String,
    /// Arrival radius the mission gives, m (`null` when it gives none).
    pub radius_m: Option<f64>,
    /// East of the origin, m (x/y missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_m: Option<f64>,
    /// North of the origin, m (x/y missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_m: Option<f64>,
}

/// One leg of a plan. A leg that can be flown has the setting of its main
/// part (the part covering most of it) and totals over its parts; a leg
/// that cannot has only `feasible`, `reason` and what is always there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LegDoc {
    /// Arrival, RFC 3339 UTC (`null` without a mission start; absent in
    /// plans made before start times existed).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "double_option"
    )]
    #[schemars(with = "Option<String>")]
    pub arrive_time: Option<Option<String>>,
    /// The main part's ascent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ascent: Option<PhaseDoc>,
    /// The leg's energy at the baseline setting, J (`null` when it cannot
    /// be flown so).
    pub baseline_energy_j: Option<f64>,
    /// The main part's energy per cycle, J.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycle_energy_j: Option<f64>,
    /// The main part's time per cycle, s (present on flown legs, `null`
    /// when the cycle has no time).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "double_option"
    )]
    #[schemars(with = "Option<f64>")]
    pub cycle_time_s: Option<Option<f64>>,
    /// Fractional cycles over the whole leg (all parts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycles: Option<f64>,
    /// Departure, RFC 3339 UTC (as `arrive_time`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "double_option"
    )]
    #[schemars(with = "Option<String>")]
    pub depart_time: Option<Option<String>>,
    /// Deepest dive the leg allows (bounds, waypoint, water), m.
    pub depth_cap_m: f64,
    /// The main part's dive depth, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
    /// The main part's descent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub descent: Option<PhaseDoc>,
    /// Whole dives over the leg (`null` when it cannot be flown).
    pub dives: Option<u64>,
    /// Energy of the whole dives, J.
    pub dives_energy_j: Option<f64>,
    /// Time of the whole dives, s.
    pub dives_time_s: Option<f64>,
    /// Energy over the whole leg by consumer, J.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_breakdown_j: Option<EnergyBreakdownDoc>,
    /// Energy over the whole leg, J.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_j: Option<f64>,
    /// Whether the leg can be flown.
    pub feasible: bool,
    /// Start waypoint.
    pub from: WaypointDoc,
    /// The main part's speed over the ground along the track, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground_speed_mps: Option<f64>,
    /// 1-based leg number.
    pub leg: usize,
    /// Length, m.
    pub length_m: f64,
    /// The parts, each at one setting (two when the allocation splits
    /// the leg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parts: Option<Vec<FlightDoc>>,
    /// Why the leg cannot be flown (`null` when it can).
    pub reason: Option<String>,
    /// Whether the leg is flown at two settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split: Option<bool>,
    /// Time over the whole leg, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
    /// End waypoint.
    pub to: WaypointDoc,
    /// Track from start to end, degrees clockwise from north.
    pub track_deg: f64,
}

/// One flight at one setting: a leg's part, or a whole leg (the Python
/// bindings' `leg_cost`, without `fraction` and `length_m`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FlightDoc {
    /// Ascent.
    pub ascent: PhaseDoc,
    /// Energy per cycle, J.
    pub cycle_energy_j: f64,
    /// Time per cycle, s (`null` when the cycle has no time).
    pub cycle_time_s: Option<f64>,
    /// Fractional cycles over the part.
    pub cycles: f64,
    /// Dive depth, m.
    pub depth_m: f64,
    /// Descent.
    pub descent: PhaseDoc,
    /// Energy over the part by consumer, J.
    pub energy_breakdown_j: EnergyBreakdownDoc,
    /// Energy over the part, J.
    pub energy_j: f64,
    /// Fraction of the leg the part covers (a leg's parts only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fraction: Option<f64>,
    /// Speed over the ground along the track, m/s.
    pub ground_speed_mps: f64,
    /// Length of the part, m (a leg's parts only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Time over the part, s.
    pub time_s: f64,
}

/// One phase (descent or ascent) of a setting. The steady-glide values
/// are `null` where the phase has no steady glide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PhaseDoc {
    /// Angle of attack, degrees.
    pub attack_deg: Option<f64>,
    /// Ballast (net buoyancy as mass), kg; negative is buoyant.
    pub ballast_kg: Option<f64>,
    /// Glide angle, degrees, signed (descent negative).
    pub gamma_deg: f64,
    /// Speed over the ground along the track, m/s.
    pub ground_speed_mps: f64,
    /// Heading through the water, degrees clockwise from north.
    pub heading_deg: f64,
    /// What the phase keeps of its limits (`null` without a steady glide).
    pub margins_kept: Option<MarginsKeptDoc>,
    /// Oil relative to neutral, mL (positive is buoyant).
    pub oil_ml: Option<f64>,
    /// Pitch, degrees, nose up positive.
    pub pitch_deg: Option<f64>,
    /// Battery (moving mass) position, m.
    pub r_p1_m: Option<f64>,
    /// Speed through the water, m/s.
    pub speed_mps: f64,
    /// Vertical speed toward the phase's end, m/s.
    pub vertical_speed_mps: f64,
}

/// The margins a phase keeps from its limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MarginsKeptDoc {
    /// Angle of attack left before the stall, degrees.
    pub attack_deg: Option<f64>,
    /// Ballast left to the end of the range, fraction of the range.
    pub ballast_fraction: f64,
    /// Ballast left to the end of the range, kg.
    pub ballast_kg: f64,
    /// Depth left to the rating, fraction of the rating.
    pub depth_rating_fraction: Option<f64>,
    /// Depth left to the rating, m.
    pub depth_rating_m: Option<f64>,
    /// Battery travel left to the nearer end, m.
    pub r_p1_m: f64,
    /// How far the phase stays inside the operating envelope, each bound
    /// the envelope sets (absent without an envelope).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeKeptDoc>,
}

/// The distance of a phase from each bound of the operating envelope (to
/// the nearer end of a range); absent where the envelope sets no such bound.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EnvelopeKeptDoc {
    /// Speed through the water, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_mps: Option<f64>,
    /// Horizontal speed, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizontal_speed_mps: Option<f64>,
    /// |gamma|, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma_deg: Option<f64>,
    /// |pitch|, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_deg: Option<f64>,
    /// Vertical speed above the min, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical_speed_mps: Option<f64>,
    /// Longest dive less this dive, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dive_time_s: Option<f64>,
    /// Longest time between surfacings less this dive's, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surfacing_interval_s: Option<f64>,
    /// Deepest dive (or the abort depth) less this dive's depth, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
}

/// Energy by consumer, J.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EnergyBreakdownDoc {
    /// Buoyancy pump, J.
    pub buoyancy: f64,
    /// Communications at the surface, J.
    pub comms: f64,
    /// Control and hotel load, J.
    pub control: f64,
    /// Pitch motor, J.
    pub pitch: f64,
    /// Sensors, J.
    pub sensors: f64,
    /// Sum, J.
    pub total: f64,
}

/// What the mission's current was, as the loader states it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CurrentKind {
    /// No current given: still water.
    Still,
    /// One current everywhere.
    Uniform,
    /// A depth profile.
    Profile,
    /// A gridded field in the mission.
    Grid,
    /// A NetCDF forecast.
    Netcdf,
    /// Several sources planned against together (`members`).
    Ensemble,
}

/// What the current (and bathymetry) were read from. Every kind has
/// `kind`; a NetCDF forecast also names its files, variables, the box and
/// the time steps read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CurrentSource {
    /// The bathymetry grid, when the mission gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bathymetry: Option<BathymetrySource>,
    /// The box of the forecast read (NetCDF).
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub grid_box: Option<CurrentBox>,
    /// The forecast's files (NetCDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub files: Option<Vec<String>>,
    /// The kind of current.
    pub kind: CurrentKind,
    /// An ensemble's members' sources, in member order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub members: Option<Vec<CurrentSource>>,
    /// An ensemble's members' names (the file's name, or `member <k>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub names: Option<Vec<String>>,
    /// How many time steps were read (NetCDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_steps: Option<usize>,
    /// The time steps read, RFC 3339 UTC (NetCDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times: Option<Vec<String>>,
    /// The eastward velocity variable (NetCDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<String>,
    /// The northward velocity variable (NetCDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<String>,
    /// How many velocity values were read (NetCDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values_read: Option<usize>,
    /// An ensemble's members' weights, normalised to sum to 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
}

/// The box of a NetCDF forecast read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CurrentBox {
    /// Cells read, (lat, lon).
    pub cells: [usize; 2],
    /// The deepest depth level read, m.
    pub deepest_level_m: f64,
    /// First and last latitude read, degrees north.
    pub lat: [f64; 2],
    /// Depth levels read.
    pub levels: usize,
    /// First and last longitude read, degrees east.
    pub lon: [f64; 2],
}

/// The kind of a bathymetry source (NetCDF is the only one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BathymetryKind {
    /// A NetCDF grid.
    Netcdf,
}

/// The bathymetry grid read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BathymetrySource {
    /// The box read.
    #[serde(rename = "box")]
    pub grid_box: BathymetryBox,
    /// The file.
    pub file: String,
    /// The kind of source.
    pub kind: BathymetryKind,
    /// The variable read.
    pub variable: String,
}

/// The box of a bathymetry grid read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BathymetryBox {
    /// Cells read, (lat, lon).
    pub cells: [usize; 2],
    /// First and last latitude read, degrees north.
    pub lat: [f64; 2],
    /// First and last longitude read, degrees east.
    pub lon: [f64; 2],
}

/// What `route` adds to a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RouteDoc {
    /// What the route saves against the straight legs, percent of their
    /// energy (`null` when either cannot be flown).
    pub energy_saving_percent: Option<f64>,
    /// The GGS2-style route at one depth and speed, for comparison.
    pub fixed_depth: FixedDepthDoc,
    /// Whether the route went from the first waypoint to the last freely
    /// (`"route": "free"`), not visiting the ones between.
    pub free: bool,
    /// Headings of the search lattice (16 or 32).
    pub headings: usize,
    /// What the route minimises.
    pub objective: ObjectiveDoc,
    /// What each search did, one per routed pair of waypoints.
    pub searches: Vec<SearchDoc>,
    /// The straight legs, flown for comparison.
    pub straight: StraightDoc,
    /// What the route saves against the straight legs, percent of their
    /// time.
    pub time_saving_percent: Option<f64>,
    /// The turn penalty the search used, metres of still-water track per
    /// degree of heading change (`--turn-penalty`, else the mission's
    /// `route.turn_penalty_m_per_deg`; 0: none).
    #[serde(default)]
    pub turn_penalty_m_per_deg: f64,
    /// The routed waypoints in order.
    pub waypoints: Vec<RouteWaypointDoc>,
}

/// What a route minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveDoc {
    /// Energy.
    Energy,
    /// Time.
    Time,
}

/// The straight legs flown for comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StraightDoc {
    /// Length, m.
    pub distance_m: f64,
    /// Energy, J (`null` when they cannot be flown).
    pub energy_j: Option<f64>,
    /// Their plan's status.
    pub status: StatusDoc,
    /// Time, s.
    pub time_s: Option<f64>,
}

/// The fixed-depth route, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum FixedDepthDoc {
    /// Routed and flown.
    Flown(FixedDepthFlown),
    /// Not routed.
    None(FixedDepthNone),
}

/// The GGS2-style route: least time at one dive depth and one speed,
/// flown by the same leg cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FixedDepthFlown {
    /// Its dive depth, m.
    pub depth_m: f64,
    /// Its length, m.
    pub distance_m: f64,
    /// Its energy, J.
    pub energy_j: Option<f64>,
    /// What the route saves against it, percent of its energy.
    pub energy_saving_percent: Option<f64>,
    /// Its legs.
    pub legs: usize,
    /// Which planner made it.
    pub planner: String,
    /// Its speed through the water (horizontal), m/s.
    pub speed_mps: f64,
    /// Its plan's status.
    pub status: StatusDoc,
    /// Its time, s.
    pub time_s: Option<f64>,
    /// What the route saves against it, percent of its time.
    pub time_saving_percent: Option<f64>,
}

/// Why there is no fixed-depth route.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FixedDepthNone {
    /// Why.
    pub reason: String,
    /// Always `none`.
    pub status: NoneStatus,
}

/// The status of a fixed-depth route that was not made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum NoneStatus {
    /// No route.
    None,
}

/// A routed waypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RouteWaypointDoc {
    /// Latitude, degrees north (lat/lon missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    /// Longitude, degrees east (lat/lon missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
    /// The mission waypoint it is, 0-based (`null` for one the route adds).
    pub mission_waypoint: Option<usize>,
    /// The mission waypoint's name (`null` for one the route adds or an
    /// unnamed one).
    pub name: Option<String>,
    /// East of the origin, m (x/y missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_m: Option<f64>,
    /// North of the origin, m (x/y missions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y_m: Option<f64>,
}

/// What one route search did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SearchDoc {
    /// Edge costs the search evaluated.
    pub edges_costed: usize,
    /// The A* heuristic's cost per metre (J/m or s/m by the objective).
    pub heuristic_per_m: f64,
    /// Lattice columns.
    pub lattice_cols: usize,
    /// The lattice path's cost under the real leg cost (J or s).
    pub lattice_cost: f64,
    /// Edges of the lattice path.
    pub lattice_edges: usize,
    /// Lattice rows.
    pub lattice_rows: usize,
    /// Legs of the route kept.
    pub legs: usize,
    /// Nodes the search expanded.
    pub nodes_expanded: usize,
    /// The smoothed route's cost under the real leg cost (J or s).
    pub route_cost: f64,
    /// Whether the smoothed route was kept (else the lattice path).
    pub smoothed: bool,
    /// Node spacing along the two axes, m.
    pub spacing_m: [f64; 2],
    /// The lattice path's cost under the cost table (J or s).
    pub table_cost: f64,
    /// Nodes that are walls (land or too shallow).
    pub walls: usize,
}

impl PlanDoc {
    /// The document as plan.json text: pretty-printed, one newline at the end.
    pub fn to_text(&self) -> Result<String, serde_json::Error> {
        Ok(serde_json::to_string_pretty(self)? + "\n")
    }

    /// The JSON Schema of plan.json, pretty-printed.
    pub fn schema_text() -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(&schemars::schema_for!(PlanDoc))
    }
}

//! plan.json's sections of a re-plan at sea: where and when it started
//! (`replanned_from`) and how long the battery lasts (`endurance`). Keys
//! sorted, as in every plan.json struct.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Where a re-plan started: the newest dive of the logs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ReplannedFromDoc {
    /// The forecast corrected by the dives' measured currents.
    pub current_correction: CurrentCorrectionDoc,
    /// The dive's number.
    pub dive: u32,
    /// The file it was read from.
    pub file: String,
    /// The surfacing fix the plan starts at.
    pub fix: FixDoc,
    /// Per battery pack: used and left, from the dive's own counters.
    pub packs: Vec<PackDoc>,
    /// The mission's waypoints already reached (dropped), in order.
    pub reached: Vec<String>,
    /// The share of each pack's capacity kept in reserve (0..1).
    pub reserve_fraction: f64,
    /// A Slocum's segment (the flight file's stem) the fix is from;
    /// absent for a Seaglider's dive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment: Option<String>,
    /// The fix's time, RFC 3339 UTC (the plan's start).
    pub time: String,
}

/// The forecast corrected by the glider's own currents: optimal
/// interpolation of the recent dives' misfits (measured DAC less the
/// forecast's) with a Gaussian covariance of scales L and T.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct CurrentCorrectionDoc {
    /// Whether the correction was applied to the forecast.
    pub applied: bool,
    /// Dives whose misfit went into it.
    pub dives_used: usize,
    /// Length scale L, km.
    pub length_km: f64,
    /// Observation noise over the misfit field's variance.
    pub noise_ratio: f64,
    /// Why it was not applied (`null` when it was).
    pub not_applied: Option<String>,
    /// Time scale T, days.
    pub time_days: f64,
}

/// A GPS fix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FixDoc {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
}

/// One battery pack at the surfacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PackDoc {
    /// Capacity, Ah (the log's `$AH0_*`).
    pub capacity_ah: f64,
    /// Left above the reserve, Ah (negative: the reserve is broached).
    pub left_ah: f64,
    /// Left above the reserve at the pack's volts, J.
    pub left_j: f64,
    /// The pack's name (`24V`, `10V`).
    pub pack: String,
    /// Used so far, Ah (the log's cumulative counter, `$24V_AH`...).
    pub used_ah: f64,
    /// Volts at the surfacing, V.
    pub volts: f64,
}

/// How long the battery lasts to the reserve, per pack, at two rates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct EnduranceDoc {
    /// At the rate the glider used over its last `dives_measured` dives
    /// (`null` with fewer than two dives).
    pub measured: Option<Vec<PackEnduranceDoc>>,
    /// Dives the measured rate is taken over.
    pub dives_measured: usize,
    /// At the plan's rate: its energy over its time (`null` for a plan
    /// with no energy or no time).
    pub plan: Option<Vec<PackEnduranceDoc>>,
    /// The share of each pack's capacity kept in reserve (0..1).
    pub reserve_fraction: f64,
}

/// One pack's endurance at one rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PackEnduranceDoc {
    /// The rate, Ah per day.
    pub ah_per_day: f64,
    /// Days to the reserve (`null`: no drain).
    pub days: Option<f64>,
    /// Dives to the reserve (`null`: no drain).
    pub dives: Option<f64>,
    /// When the reserve is reached, RFC 3339 UTC (`null`: no drain).
    pub end_time: Option<String>,
    /// Ground distance to the reserve, km (`null`: no drain).
    pub km: Option<f64>,
    /// The pack's name.
    pub pack: String,
}

//! Safety margins on the vehicle's limits, and the margin a setting keeps.
//!
//! A plan that sits exactly on a limit (all of the ballast range, the
//! battery at its stop) has nothing left for a density error, fouling or a
//! pump that delivers less at depth. [`Margins`] tightens the limits the
//! model plans against; [`MarginsKept`] says how far a solved phase stays
//! from the vehicle's *true* limits. docs/margins.md explains the defaults.

use serde::{Deserialize, Serialize};

use super::ModelError;
use super::glide::SteadyGlide;
use super::vehicle::Limits;

/// Default reserve on the ballast range: plans use at most 90% of it.
pub const DEFAULT_BALLAST_FRACTION: f64 = 0.1;
/// Default moving-mass travel kept at each end, m.
pub const DEFAULT_R_P1_M: f64 = 0.002;
/// Default reserve on the rated depth: dives to at most 95% of it.
pub const DEFAULT_DEPTH_RATING_FRACTION: f64 = 0.05;
/// Default height kept above the sea floor, m.
pub const DEFAULT_ALTITUDE_M: f64 = 20.0;

/// How much of each limit a plan keeps in reserve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Margins {
    /// Fraction of the ballast range |m_b| <= m_b_max kept in reserve, in
    /// [0, 1): plans use at most (1 - f) m_b_max. Default 0.1.
    #[serde(default = "d_ballast")]
    #[schemars(range(min = 0.0, max = 0.99))]
    pub ballast_fraction: f64,
    /// Moving-mass travel kept in reserve at both ends of [r_p1_min,
    /// r_p1_max], m. Default 0.002.
    #[serde(default = "d_r_p1")]
    #[schemars(range(min = 0.0, max = 1.0))]
    pub r_p1_m: f64,
    /// Fraction of the vehicle's rated depth kept in reserve, in [0, 1):
    /// dives go to at most (1 - f) times the rating. Default 0.05.
    #[serde(default = "d_depth_rating")]
    #[schemars(range(min = 0.0, max = 0.99))]
    pub depth_rating_fraction: f64,
    /// Height kept above the sea floor, m, where the current source knows
    /// the sea floor. Default 20.
    #[serde(default = "d_altitude")]
    #[schemars(range(min = 0.0, max = 1000.0))]
    pub altitude_m: f64,
}

fn d_ballast() -> f64 {
    DEFAULT_BALLAST_FRACTION
}
fn d_r_p1() -> f64 {
    DEFAULT_R_P1_M
}
fn d_depth_rating() -> f64 {
    DEFAULT_DEPTH_RATING_FRACTION
}
fn d_altitude() -> f64 {
    DEFAULT_ALTITUDE_M
}

impl Default for Margins {
    /// The defaults a mission gets when it says nothing: margins on.
    fn default() -> Self {
        Self {
            ballast_fraction: DEFAULT_BALLAST_FRACTION,
            r_p1_m: DEFAULT_R_P1_M,
            depth_rating_fraction: DEFAULT_DEPTH_RATING_FRACTION,
            altitude_m: DEFAULT_ALTITUDE_M,
        }
    }
}

impl Margins {
    /// No reserve at all: the model plans on the vehicle's bare limits
    /// (what [`Ecm::new`](super::Ecm::new) uses, as the paper does).
    pub const NONE: Margins = Margins {
        ballast_fraction: 0.0,
        r_p1_m: 0.0,
        depth_rating_fraction: 0.0,
        altitude_m: 0.0,
    };

    /// Checks the margins against the limits they tighten; paths are
    /// relative to the margins object.
    pub fn validate(&self, limits: &Limits) -> Result<(), ModelError> {
        let bad = |path: &str, message: String| ModelError::InvalidParameter {
            path: path.to_string(),
            message,
        };
        for (k, v) in [
            ("ballast_fraction", self.ballast_fraction),
            ("depth_rating_fraction", self.depth_rating_fraction),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(bad(k, format!("must be a fraction in [0, 1), got {v}")));
            }
        }
        let half_travel = 0.5 * (limits.r_p1_max_m - limits.r_p1_min_m);
        if !(self.r_p1_m.is_finite() && self.r_p1_m >= 0.0 && self.r_p1_m < half_travel) {
            return Err(bad(
                "r_p1_m",
                format!(
                    "must be at least 0 and less than half the battery travel ({half_travel} m), got {}",
                    self.r_p1_m
                ),
            ));
        }
        if !(self.altitude_m.is_finite() && self.altitude_m >= 0.0) {
            return Err(bad(
                "altitude_m",
                format!("must be a height >= 0 m, got {}", self.altitude_m),
            ));
        }
        Ok(())
    }

    /// The limits the planner respects: the ballast range shrunk by
    /// `ballast_fraction`, the battery travel by `r_p1_m` at each end. The
    /// stall and depth limits are kept as they are (the depth reserve is
    /// [`Margins::dive_depth_limit_m`]).
    pub fn tighten(&self, limits: &Limits) -> Limits {
        Limits {
            ballast_max_kg: limits.ballast_max_kg * (1.0 - self.ballast_fraction),
            r_p1_min_m: limits.r_p1_min_m + self.r_p1_m,
            r_p1_max_m: limits.r_p1_max_m - self.r_p1_m,
            ..limits.clone()
        }
    }

    /// Deepest dive the margins allow on a vehicle, m: (1 - f) times the
    /// rated depth, infinite when the vehicle states no rating.
    pub fn dive_depth_limit_m(&self, limits: &Limits) -> f64 {
        limits
            .rated_depth_m
            .map_or(f64::INFINITY, |r| r * (1.0 - self.depth_rating_fraction))
    }
}

/// How far one solved phase stays from the vehicle's true limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MarginsKept {
    /// m_b_max - |m_b|, kg.
    pub ballast_kg: f64,
    /// (m_b_max - |m_b|) / m_b_max.
    pub ballast_fraction: f64,
    /// Distance of r_p1 from the nearer end of its travel, m.
    pub r_p1_m: f64,
    /// Stall limit minus |alpha|, degrees (`None` without a stall limit).
    pub attack_deg: Option<f64>,
    /// Rated depth minus the dive depth, m (`None` without a rating).
    pub depth_rating_m: Option<f64>,
    /// (rated depth - dive depth) / rated depth (`None` without a rating).
    pub depth_rating_fraction: Option<f64>,
    /// How far the phase stays inside the operating envelope (`None`
    /// without one; set by the planner, which knows the dive's times).
    pub envelope: Option<super::envelope::EnvelopeKept>,
}

impl MarginsKept {
    /// The margins a steady phase of a dive to `depth_m` keeps on `limits`.
    pub fn of(limits: &Limits, steady: &SteadyGlide, depth_m: f64) -> Self {
        let ballast_kg = limits.ballast_max_kg - steady.ballast_kg.abs();
        let rated = limits.rated_depth_m;
        Self {
            ballast_kg,
            ballast_fraction: ballast_kg / limits.ballast_max_kg,
            r_p1_m: (steady.r_p1_m - limits.r_p1_min_m).min(limits.r_p1_max_m - steady.r_p1_m),
            attack_deg: limits
                .max_attack_deg
                .map(|a| a - steady.alpha_rad.abs().to_degrees()),
            depth_rating_m: rated.map(|r| r - depth_m),
            depth_rating_fraction: rated.map(|r| (r - depth_m) / r),
            envelope: None,
        }
    }

    /// True when every margin asked for is kept (to a part in 1e9, the
    /// optimizer's rounding at a bound).
    pub fn keeps(&self, m: &Margins) -> bool {
        let tol = 1e-9;
        self.ballast_fraction >= m.ballast_fraction - tol
            && self.r_p1_m >= m.r_p1_m - tol
            && self.attack_deg.is_none_or(|a| a >= -tol)
            && self
                .depth_rating_fraction
                .is_none_or(|f| f >= m.depth_rating_fraction - tol)
            && self.envelope.is_none_or(|e| e.keeps())
    }
}

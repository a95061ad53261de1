//! Depth-averaged current of one dive (Section 3.8, Figure 5, Eqs. 81-87):
//! dead-reckon the glider through the water from its depth, heading and
//! gliding angle, and attribute the difference to the GPS displacement to the
//! current.
//!
//! Two readings of the paper are pinned here (see `docs/validation.md`):
//! - Eq. 82 divides the *signed* vertical speed by |tan gamma|, which would
//!   send an ascending glider backwards; the horizontal speed through the
//!   water is |V_i3| / |tan gamma|, forward along the heading.
//! - A record where the glider is not gliding the way its attitude says
//!   (no steady glide at that pitch, or moving up with the nose down, as at
//!   apogee and at the surface) adds no horizontal motion.

use super::DiveSkip;
use super::geo::displacement_m;
use super::{Current, Dive, LogsError};
use crate::model::GlideModel;

/// Where the gliding angle of each record comes from, in order of preference.
#[derive(Debug, Clone, Default)]
pub struct GlideAngleSource {
    /// The vehicle's steady-glide relation theta = gamma + alpha(gamma)
    /// (Eq. 63), used when the log has no gliding angle.
    pub vehicle: Option<GlideModel>,
    /// Fixed attack angle, degrees: gamma = theta - alpha. Used when the log
    /// has no gliding angle and no vehicle is given.
    pub attack_angle_deg: Option<f64>,
    /// Ignore gliding angles in the log even where present.
    pub ignore_log: bool,
}

/// Which source a dive's gliding angles came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GlideAngleUsed {
    /// The log's own gliding angle.
    Log,
    /// Pitch through the vehicle's steady-glide relation (Eq. 63).
    Vehicle,
    /// Pitch minus a fixed attack angle, degrees.
    FixedAttack(f64),
}

impl GlideAngleUsed {
    /// Short label for tables.
    pub fn label(&self) -> String {
        match self {
            GlideAngleUsed::Log => "log".into(),
            GlideAngleUsed::Vehicle => "vehicle".into(),
            GlideAngleUsed::FixedAttack(a) => format!("attack{a}"),
        }
    }
}

/// One interval between two records, as the estimator flew it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightStep {
    /// Start and end of the interval, s since 1970.
    pub t0_s: f64,
    /// End of the interval, s since 1970.
    pub t1_s: f64,
    /// Depth at the end of the interval, m.
    pub depth_m: f64,
    /// Vertical speed over the interval (Eq. 81), m/s, positive down.
    pub w_mps: f64,
    /// Signed gliding angle at the end of the interval, rad; `None` where
    /// the glider was not gliding.
    pub gamma_rad: Option<f64>,
    /// Horizontal velocity through the water (Eqs. 82-83), m/s.
    pub water: Current,
}

/// The DAC of one dive and what went into it.
#[derive(Debug, Clone, PartialEq)]
pub struct DacEstimate {
    /// Dive number.
    pub dive: u32,
    /// Start fix time, s since 1970.
    pub start_time_s: f64,
    /// End fix time, s since 1970.
    pub end_time_s: f64,
    /// Dead-reckoned displacement through the water (Eqs. 84-85), north, m.
    pub dr_north_m: f64,
    /// Dead-reckoned displacement, east, m.
    pub dr_east_m: f64,
    /// GPS displacement between the fixes, north, m.
    pub gps_north_m: f64,
    /// GPS displacement, east, m.
    pub gps_east_m: f64,
    /// The estimated DAC (Eqs. 86-87).
    pub dac: Current,
    /// The glider's own estimate, when the log has one.
    pub own: Option<Current>,
    /// Its quality flag in the log (1 = good; `None`: no flag, taken as good).
    pub own_qc: Option<u8>,
    /// Where the gliding angles came from.
    pub angle: GlideAngleUsed,
    /// Fraction of the dive's time spent gliding (0-1).
    pub gliding_fraction: f64,
    /// The intervals, in time order.
    pub steps: Vec<FlightStep>,
}

impl DacEstimate {
    /// Time between the fixes, s.
    pub fn duration_s(&self) -> f64 {
        self.end_time_s - self.start_time_s
    }

    /// True when the glider's own DAC is there and not flagged bad.
    pub fn own_is_good(&self) -> bool {
        self.own.is_some() && self.own_qc.is_none_or(|q| q == 1)
    }

    /// Estimated minus the glider's own DAC, m/s, when there is a good one.
    pub fn difference(&self) -> Option<Current> {
        self.own.filter(|_| self.own_is_good()).map(|o| Current {
            north_mps: self.dac.north_mps - o.north_mps,
            east_mps: self.dac.east_mps - o.east_mps,
        })
    }
}

/// Signed gliding angle for pitch `theta_rad` through the steady-glide
/// relation theta = gamma + alpha(gamma) (Eq. 63), rad; `None` where no
/// steady glide gives that pitch.
pub fn gamma_gamma_of_pitch_rad(glide: &GlideModel, theta_rad: f64) -> Option<f64> {
    use crate::model::Phase;
    let phase = if theta_rad < 0.0 {
        Phase::Descent
    } else if theta_rad > 0.0 {
        Phase::Ascent
    } else {
        return None;
    };
    let s = theta_rad.signum();
    // Search |gamma| in (min steady angle, 89.9 deg); f = gamma + alpha - theta
    // has one sign change there when a root exists.
    let f = |g_abs: f64| {
        glide
            .attack_angle_rad(s * g_abs)
            .map(|a| s * g_abs + a - theta_rad)
    };
    let mut lo = glide.min_gamma_rad(phase) * (1.0 + 1e-9) + 1e-12;
    let mut hi = 89.9f64.to_radians();
    let (flo, fhi) = (f(lo)?, f(hi)?);
    // Descent: f(lo) must be above 0 and f(hi) below (signs flip for ascent).
    if flo * fhi > 0.0 {
        return None;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let fm = f(mid)?;
        if (fm > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(s * 0.5 * (lo + hi))
}

impl GlideAngleSource {
    /// Which source this dive will use: the log where any record has a
    /// gliding angle (records without one fall back to the vehicle or the
    /// fixed attack angle, or count as not gliding when neither is given),
    /// else the vehicle, else the fixed attack angle.
    pub fn choose(&self, dive: &Dive) -> Result<GlideAngleUsed, LogsError> {
        let has_log = dive.samples.iter().any(|s| s.glide_angle_deg.is_some());
        if has_log && !self.ignore_log {
            Ok(GlideAngleUsed::Log)
        } else if self.vehicle.is_some() {
            Ok(GlideAngleUsed::Vehicle)
        } else if let Some(a) = self.attack_angle_deg {
            Ok(GlideAngleUsed::FixedAttack(a))
        } else {
            Err(LogsError::InvalidOption {
                name: "--vehicle/--attack-angle".into(),
                message: format!(
                    "dive {} has no gliding angle in its log: give a vehicle (steady-glide relation) or a fixed attack angle",
                    dive.id
                ),
            })
        }
    }

    /// Signed gliding angle of a record, rad.
    fn gamma_rad(&self, used: GlideAngleUsed, s: &super::Sample) -> Option<f64> {
        match used {
            GlideAngleUsed::Log => s
                .glide_angle_deg
                .map(f64::to_radians)
                .or_else(|| self.gamma_of_pitch_rad(s)),
            GlideAngleUsed::Vehicle | GlideAngleUsed::FixedAttack(_) => self.gamma_of_pitch_rad(s),
        }
    }

    /// Gliding angle from pitch: the vehicle's relation when given, else the
    /// fixed attack angle, rad.
    fn gamma_of_pitch_rad(&self, s: &super::Sample) -> Option<f64> {
        if let Some(g) = &self.vehicle {
            return gamma_gamma_of_pitch_rad(g, s.pitch_deg.to_radians());
        }
        let a = self.attack_angle_deg?;
        // gamma = theta - alpha with alpha > 0 diving and < 0 climbing
        // (Eq. 60): |gamma| = |theta| + a.
        let g = s.pitch_deg + a * s.pitch_deg.signum();
        (g * s.pitch_deg > 0.0).then(|| g.to_radians())
    }
}

/// A dive whose records never pass this depth is a surface segment, m: it
/// gets no DAC (its "current" would be surface drift and GPS noise).
pub const SURFACE_ONLY_DEPTH_M: f64 = 2.0;

/// Smallest |tan gamma| taken as gliding: below ~1 degree the horizontal
/// speed |w| / |tan gamma| is noise divided by almost nothing.
const MIN_TAN_GAMMA: f64 = 0.0175;

/// Estimates the DAC of one dive (Eqs. 81-87). Errors only on set-up (no
/// angle source); a dive that cannot be estimated is `Ok(Err(reason))`.
pub fn estimate_dac(
    dive: &Dive,
    source: &GlideAngleSource,
) -> Result<Result<DacEstimate, DiveSkip>, LogsError> {
    let used = source.choose(dive)?;
    if dive.samples.len() < 2 {
        return Ok(Err(DiveSkip::TooFewRecords {
            records: dive.samples.len(),
        }));
    }
    let deepest = dive.max_depth_m();
    if deepest < SURFACE_ONLY_DEPTH_M {
        return Ok(Err(DiveSkip::SurfaceOnly { deepest_m: deepest }));
    }
    let t = dive.end_fix.time_s - dive.start_fix.time_s;
    if !(t > 0.0) {
        return Ok(Err(DiveSkip::FixesOutOfOrder {
            start_s: dive.start_fix.time_s,
            end_s: dive.end_fix.time_s,
        }));
    }
    let mut steps = Vec::with_capacity(dive.samples.len() - 1);
    let (mut x, mut y, mut gliding, mut total) = (0.0, 0.0, 0.0, 0.0);
    for pair in dive.samples.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let dt = b.time_s - a.time_s;
        let w = (b.depth_m - a.depth_m) / dt;
        let gamma = source.gamma_rad(used, b).filter(|g| {
            // Gliding the way the attitude says: down with gamma < 0, up with gamma > 0.
            g.tan().abs() >= MIN_TAN_GAMMA && w * g < 0.0
        });
        let water = match gamma {
            Some(g) => {
                let u = w.abs() / g.tan().abs();
                let psi = b.heading_deg.to_radians();
                Current {
                    north_mps: u * psi.cos(),
                    east_mps: u * psi.sin(),
                }
            }
            None => Current::default(),
        };
        // Eqs. 84-85, the integral as the sum over intervals.
        x += water.north_mps * dt;
        y += water.east_mps * dt;
        total += dt;
        if gamma.is_some() {
            gliding += dt;
        }
        steps.push(FlightStep {
            t0_s: a.time_s,
            t1_s: b.time_s,
            depth_m: b.depth_m,
            w_mps: w,
            gamma_rad: gamma,
            water,
        });
    }
    if gliding == 0.0 {
        return Ok(Err(DiveSkip::NotGliding {
            angle_source: used.label(),
        }));
    }
    let (gn, ge) = displacement_m(&dive.start_fix, &dive.end_fix);
    Ok(Ok(DacEstimate {
        dive: dive.id,
        start_time_s: dive.start_fix.time_s,
        end_time_s: dive.end_fix.time_s,
        dr_north_m: x,
        dr_east_m: y,
        gps_north_m: gn,
        gps_east_m: ge,
        dac: Current {
            north_mps: (gn - x) / t,
            east_mps: (ge - y) / t,
        },
        own: dive.own_dac,
        own_qc: dive.own_dac_qc,
        angle: used,
        gliding_fraction: gliding / total,
        steps,
    }))
}

/// RMS of the vector differences to the gliders' own estimates, m/s, over
/// the estimates that have one; `None` when none has.
pub fn rms_difference_mps(estimates: &[DacEstimate]) -> Option<f64> {
    let d: Vec<Current> = estimates.iter().filter_map(|e| e.difference()).collect();
    if d.is_empty() {
        return None;
    }
    let ss: f64 = d
        .iter()
        .map(|c| c.north_mps * c.north_mps + c.east_mps * c.east_mps)
        .sum();
    Some((ss / d.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logs::{Fix, Sample};
    use crate::model::Vehicle;

    /// A straight glide north at a known speed, fixes that include a known
    /// current: the estimator must give that current back.
    #[test]
    fn recovers_a_known_current() {
        let gamma_deg: f64 = -25.0;
        let w = 0.1;
        let u = w / gamma_deg.to_radians().tan().abs();
        let mut samples = Vec::new();
        for i in 0..=100 {
            let t = i as f64 * 10.0;
            let (z, g) = if i <= 50 {
                (w * t, gamma_deg)
            } else {
                (w * (1000.0 - t), -gamma_deg)
            };
            samples.push(Sample {
                time_s: t,
                depth_m: z,
                pitch_deg: g,
                heading_deg: 0.0,
                glide_angle_deg: Some(g),
            });
        }
        let (cn, ce) = (0.05, -0.02);
        let start = Fix {
            time_s: 0.0,
            lat_deg: 50.0,
            lon_deg: 0.0,
        };
        let north = (u + cn) * 1000.0;
        let east = ce * 1000.0;
        let (lat, lon) = crate::logs::geo::offset(&start, north, east);
        let dive = Dive {
            id: 1,
            source: "synthetic".into(),
            samples,
            start_fix: start,
            end_fix: Fix {
                time_s: 1000.0,
                lat_deg: lat,
                lon_deg: lon,
            },
            energy: None,
            own_dac: None,
            own_dac_qc: None,
            first_fix_time_s: None,
            comms_time_s: 0.0,
            devices: None,
        };
        let e = estimate_dac(&dive, &GlideAngleSource::default())
            .unwrap()
            .unwrap();
        assert_eq!(e.angle, GlideAngleUsed::Log);
        assert!((e.dr_north_m - u * 1000.0).abs() < 1e-9);
        // Flat-earth round trip at 50N: well under a mm/s.
        assert!((e.dac.north_mps - cn).abs() < 1e-4, "{:?}", e.dac);
        assert!((e.dac.east_mps - ce).abs() < 1e-4, "{:?}", e.dac);
    }

    #[test]
    fn pitch_through_the_glide_relation_inverts_eq_63() {
        let g = GlideModel::new(&Vehicle::petrel_ii(), None).unwrap();
        // Petrel-II: alpha(-30 deg) = 0.0384 rad, so theta = -30 deg + 0.0384 rad.
        let theta = -30f64.to_radians() + 0.0384;
        let gamma = gamma_gamma_of_pitch_rad(&g, theta).unwrap();
        assert!(
            (gamma.to_degrees() + 30.0).abs() < 0.01,
            "{}",
            gamma.to_degrees()
        );
        let theta = 30f64.to_radians() - 0.0354;
        let gamma = gamma_gamma_of_pitch_rad(&g, theta).unwrap();
        assert!(
            (gamma.to_degrees() - 30.0).abs() < 0.01,
            "{}",
            gamma.to_degrees()
        );
        // Too shallow a pitch for any steady glide.
        assert!(gamma_gamma_of_pitch_rad(&g, 5f64.to_radians()).is_none());
    }
}

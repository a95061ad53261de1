//! The forecast corrected by the glider's own currents: optimal
//! interpolation of the misfits between each recent dive's measured DAC
//! and the forecast's DAC at that dive's place and time.
//!
//! Each component of the misfit is taken as a zero-mean random field with
//! a Gaussian covariance, `C(d, dt) = exp(-d^2 / (2 L^2) - dt^2 / (2 T^2))`
//! (d the horizontal distance, dt the time apart, L and T the stated
//! length and time scales), and the observations as carrying independent
//! noise of `noise_ratio` times the field's variance. The correction at a
//! point is `c^T (C + noise_ratio I)^-1 d`: near the dives it is close to
//! their misfits, far from them (in space or time) it falls to zero, so
//! the forecast is left as it is where the glider has not been.

use nalgebra::{DMatrix, DVector};

use super::{Current, CurrentError, invalid};

/// Mean Earth radius, m (distances between dives are km: a sphere is
/// far within the scales' own uncertainty).
const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// One dive's misfit: measured DAC less the forecast's, at the dive's mean
/// place and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Misfit {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Time, s since 1970.
    pub time_s: f64,
    /// Measured less forecast, m/s.
    pub misfit: Current,
}

/// The scales of the interpolation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OiScales {
    /// Gaussian length scale L, m.
    pub length_m: f64,
    /// Gaussian time scale T, s.
    pub time_s: f64,
    /// Observation noise variance over the misfit field's variance.
    pub noise_ratio: f64,
}

impl Default for OiScales {
    /// L = 20 km (a few dives apart, under the Norwegian Sea's first
    /// baroclinic deformation radius of ~10-20 km times two), T = 2 days
    /// (forecast errors of mesoscale features persist for days), noise 0.1
    /// (DAC from GPS fixes is good to about a cm/s against misfits of
    /// several).
    fn default() -> Self {
        Self {
            length_m: 20_000.0,
            time_s: 2.0 * 86_400.0,
            noise_ratio: 0.1,
        }
    }
}

/// A correction field made from misfits.
#[derive(Debug, Clone, PartialEq)]
pub struct DacCorrection {
    obs: Vec<Misfit>,
    scales: OiScales,
    weights_north: DVector<f64>,
    weights_east: DVector<f64>,
}

fn covariance(a: (f64, f64, f64), b: (f64, f64, f64), s: &OiScales) -> f64 {
    let mean_lat = (0.5 * (a.0 + b.0)).to_radians();
    let n = (b.0 - a.0).to_radians() * EARTH_RADIUS_M;
    let e = (b.1 - a.1).to_radians() * EARTH_RADIUS_M * mean_lat.cos();
    let dt = b.2 - a.2;
    (-(n * n + e * e) / (2.0 * s.length_m * s.length_m) - dt * dt / (2.0 * s.time_s * s.time_s))
        .exp()
}

impl DacCorrection {
    /// The correction of `obs` at `scales` (at most 2000 observations: the
    /// solve is cubic in them).
    pub fn new(obs: Vec<Misfit>, scales: OiScales) -> Result<Self, CurrentError> {
        if !(scales.length_m > 0.0 && scales.length_m.is_finite()) {
            return Err(invalid("length_m", "must be a positive length"));
        }
        if !(scales.time_s > 0.0 && scales.time_s.is_finite()) {
            return Err(invalid("time_s", "must be a positive time"));
        }
        if !(scales.noise_ratio > 0.0 && scales.noise_ratio.is_finite()) {
            return Err(invalid("noise_ratio", "must be positive"));
        }
        if obs.len() > 2000 {
            return Err(invalid(
                "misfits",
                format!("{} dives: at most 2000", obs.len()),
            ));
        }
        let finite = |m: &Misfit| {
            [
                m.lat_deg,
                m.lon_deg,
                m.time_s,
                m.misfit.north_mps,
                m.misfit.east_mps,
            ]
            .iter()
            .all(|v| v.is_finite())
        };
        if let Some(i) = obs.iter().position(|m| !finite(m)) {
            return Err(invalid(format!("misfits[{i}]"), "not a finite number"));
        }
        let n = obs.len();
        let at = |m: &Misfit| (m.lat_deg, m.lon_deg, m.time_s);
        let k = DMatrix::from_fn(n, n, |i, j| {
            covariance(at(&obs[i]), at(&obs[j]), &scales)
                + if i == j { scales.noise_ratio } else { 0.0 }
        });
        let chol = k
            .cholesky()
            .ok_or_else(|| invalid("misfits", "covariance not positive definite"))?;
        let dn = DVector::from_iterator(n, obs.iter().map(|m| m.misfit.north_mps));
        let de = DVector::from_iterator(n, obs.iter().map(|m| m.misfit.east_mps));
        Ok(Self {
            weights_north: chol.solve(&dn),
            weights_east: chol.solve(&de),
            obs,
            scales,
        })
    }

    /// The correction to add to the forecast at a place and time, m/s.
    pub fn at(&self, lat_deg: f64, lon_deg: f64, time_s: f64) -> Current {
        let mut c = Current::default();
        for (i, m) in self.obs.iter().enumerate() {
            let w = covariance(
                (m.lat_deg, m.lon_deg, m.time_s),
                (lat_deg, lon_deg, time_s),
                &self.scales,
            );
            c.north_mps += w * self.weights_north[i];
            c.east_mps += w * self.weights_east[i];
        }
        c
    }

    /// The scales.
    pub fn scales(&self) -> OiScales {
        self.scales
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The truth: a current turning slowly along the track (m/s).
    fn truth(lat: f64, lon: f64) -> Current {
        Current {
            north_mps: 0.05 + 0.03 * ((lon - 8.6) * 20.0).sin(),
            east_mps: 0.08 - 0.02 * ((lat - 70.0) * 15.0).cos(),
        }
    }

    /// The forecast: the truth plus a smooth bias (scales of ~50 km).
    fn forecast(lat: f64, lon: f64) -> Current {
        let t = truth(lat, lon);
        Current {
            north_mps: t.north_mps - 0.06 + 0.02 * ((lat - 70.0) * 2.0).sin(),
            east_mps: t.east_mps + 0.04 + 0.01 * (lon - 8.6),
        }
    }

    #[test]
    fn next_dive_error_falls_by_more_than_thirty_percent() {
        // 12 dives 3 km apart southward, 4 h each; the 13th is predicted.
        let dive = |k: usize| {
            (
                70.3 - 0.027 * k as f64,
                8.6 + 0.004 * k as f64,
                1.46e9 + 14_400.0 * k as f64,
            )
        };
        // A measured DAC good to ~5 mm/s (a deterministic wobble).
        let measured = |k: usize| {
            let (la, lo, _) = dive(k);
            let t = truth(la, lo);
            Current {
                north_mps: t.north_mps + 0.005 * (k as f64 * 1.7).sin(),
                east_mps: t.east_mps - 0.005 * (k as f64 * 2.3).cos(),
            }
        };
        let obs: Vec<Misfit> = (0..12)
            .map(|k| {
                let (la, lo, t) = dive(k);
                let (m, f) = (measured(k), forecast(la, lo));
                Misfit {
                    lat_deg: la,
                    lon_deg: lo,
                    time_s: t,
                    misfit: Current {
                        north_mps: m.north_mps - f.north_mps,
                        east_mps: m.east_mps - f.east_mps,
                    },
                }
            })
            .collect();
        let c = DacCorrection::new(obs, OiScales::default()).unwrap();
        let (la, lo, t) = dive(12);
        let (tr, f) = (truth(la, lo), forecast(la, lo));
        let k = c.at(la, lo, t);
        let err = |n: f64, e: f64| (n - tr.north_mps).hypot(e - tr.east_mps);
        let raw = err(f.north_mps, f.east_mps);
        let corrected = err(f.north_mps + k.north_mps, f.east_mps + k.east_mps);
        // The bias there (69.976 N, 8.648 E) is (-0.06 + 0.02 sin(-0.048),
        // 0.04 + 0.01 * 0.048) = (-0.06096, 0.04048): 7.32 cm/s, plus
        // nothing else (the truth cancels).
        assert!((raw - 0.07318).abs() < 1e-4, "raw {raw}");
        assert!(corrected < 0.7 * raw, "corrected {corrected} raw {raw}");
        // Far away and long after, the forecast is left as it is.
        let far = c.at(60.0, 0.0, t + 30.0 * 86_400.0);
        assert!(far.north_mps.abs() < 1e-12 && far.east_mps.abs() < 1e-12);
    }

    #[test]
    fn one_observation_by_hand() {
        let m = Misfit {
            lat_deg: 70.0,
            lon_deg: 8.0,
            time_s: 0.0,
            misfit: Current {
                north_mps: 0.11,
                east_mps: -0.11,
            },
        };
        let s = OiScales::default();
        let c = DacCorrection::new(vec![m], s).unwrap();
        // At the dive: 0.11 / (1 + 0.1) = 0.1.
        let at = c.at(70.0, 8.0, 0.0);
        assert!((at.north_mps - 0.1).abs() < 1e-12 && (at.east_mps + 0.1).abs() < 1e-12);
        // One length scale north (20 km = 0.17986 deg): times exp(-1/2).
        let at = c.at(70.0 + (20_000.0 / EARTH_RADIUS_M).to_degrees(), 8.0, 0.0);
        assert!((at.north_mps - 0.1 * (-0.5f64).exp()).abs() < 1e-12);
        assert!(DacCorrection::new(vec![m], OiScales { length_m: 0.0, ..s }).is_err());
    }
}

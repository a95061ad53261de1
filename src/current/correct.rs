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

use super::{
    Current, CurrentError, CurrentField, CurrentGrid, DepthProfile, FieldSeries, Frame, invalid,
};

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

/// Most nodes per axis of the grid a field without one is corrected on.
const MAX_NODES_PER_AXIS: usize = 200;

/// A box in latitude and longitude, degrees: ((south, north), (west, east)).
pub type LatLonBox = ((f64, f64), (f64, f64));

impl DepthProfile {
    /// The profile with `by` added at every depth (its depth average moves
    /// by `by` at every dive depth).
    fn shifted(&self, by: Current) -> DepthProfile {
        let add = |v: &[f64], d: f64| v.iter().map(|x| x + d).collect::<Vec<f64>>();
        let (n, e) = (
            add(&self.north_mps, by.north_mps),
            add(&self.east_mps, by.east_mps),
        );
        let cum = |v: &[f64], d: f64| -> Vec<f64> {
            v.iter()
                .zip(&self.depth_m)
                .map(|(c, z)| c + d * z)
                .collect()
        };
        DepthProfile {
            cum_north: cum(&self.cum_north, by.north_mps),
            cum_east: cum(&self.cum_east, by.east_mps),
            depth_m: self.depth_m.clone(),
            north_mps: n,
            east_mps: e,
        }
    }
}

impl DacCorrection {
    /// `field` with the correction added: a lat/lon grid node by node (land
    /// left alone), a series step by step at each step's own time, and a
    /// field with no grid (uniform, profile) on a lat/lon grid made over
    /// `cover` padded by four length scales (where the correction has
    /// fallen below 0.04 % of a misfit), nodes a quarter length scale apart
    /// (at most 200 per axis). A steady field is corrected as at `time_s`
    /// (the re-plan's start): it says the current does not change, so its
    /// correction persists. `None` for a grid in x_m/y_m (the dives are
    /// lat/lon).
    pub fn apply(
        &self,
        field: &CurrentField,
        time_s: f64,
        cover: LatLonBox,
    ) -> Option<CurrentField> {
        match field {
            CurrentField::Grid(g) => self.on_grid(g, time_s).map(CurrentField::Grid),
            CurrentField::Uniform(_) | CurrentField::Profile(_) => {
                let g = self.cover_grid(field, cover)?;
                self.on_grid(&g, time_s).map(CurrentField::Grid)
            }
            CurrentField::Series(s) => {
                let steps = s
                    .times_s()
                    .iter()
                    .zip(s.steps())
                    .map(|(t, f)| self.apply(f, *t, cover))
                    .collect::<Option<Vec<_>>>()?;
                FieldSeries::new(s.times_s().to_vec(), steps, "current")
                    .ok()
                    .map(CurrentField::Series)
            }
        }
    }

    fn on_grid(&self, g: &CurrentGrid, time_s: f64) -> Option<CurrentGrid> {
        if g.frame != Frame::LatLon {
            return None;
        }
        let n1 = g.axis1.len();
        let nodes = g
            .nodes
            .iter()
            .enumerate()
            .map(|(k, p)| {
                if g.is_land(k) {
                    p.clone()
                } else {
                    p.shifted(self.at(g.axis0[k / n1], g.axis1[k % n1], time_s))
                }
            })
            .collect();
        Some(CurrentGrid { nodes, ..g.clone() })
    }

    /// A uniform or profile field as a lat/lon grid over `cover`.
    fn cover_grid(&self, field: &CurrentField, cover: LatLonBox) -> Option<CurrentGrid> {
        let profile = match field {
            CurrentField::Uniform(c) => {
                DepthProfile::new(vec![0.0], vec![c.north_mps], vec![c.east_mps], "current").ok()?
            }
            CurrentField::Profile(p) => p.clone(),
            _ => return None,
        };
        let ((s, n), (w, e)) = cover;
        if ![s, n, w, e].iter().all(|v| v.is_finite()) {
            return None;
        }
        let pad_lat = (4.0 * self.scales.length_m / EARTH_RADIUS_M).to_degrees();
        let (s, n) = ((s - pad_lat).max(-89.0), (n + pad_lat).min(89.0));
        let cos = s.abs().max(n.abs()).to_radians().cos();
        let (w, e) = (w - pad_lat / cos, e + pad_lat / cos);
        let step_lat = (0.25 * self.scales.length_m / EARTH_RADIUS_M).to_degrees();
        let axis = |a: f64, b: f64, step: f64| {
            let k = (((b - a) / step).ceil() as usize).clamp(1, MAX_NODES_PER_AXIS - 1);
            (0..=k)
                .map(|i| a + (b - a) * i as f64 / k as f64)
                .collect::<Vec<f64>>()
        };
        let (axis0, axis1) = (axis(s, n, step_lat), axis(w, e, step_lat / cos));
        Some(CurrentGrid {
            frame: Frame::LatLon,
            nodes: vec![profile; axis0.len() * axis1.len()],
            axis0,
            axis1,
            land: Vec::new(),
        })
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

    /// One dive at 70 N 8 E at time 0, misfit (0.11, -0.11) m/s.
    fn hand_misfit() -> Misfit {
        Misfit {
            lat_deg: 70.0,
            lon_deg: 8.0,
            time_s: 0.0,
            misfit: Current {
                north_mps: 0.11,
                east_mps: -0.11,
            },
        }
    }

    #[test]
    fn one_observation_by_hand() {
        let m = hand_misfit();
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

    #[test]
    fn apply_adds_the_correction_to_a_uniform_field_on_a_grid() {
        // The same dive as `one_observation_by_hand`, its misfit north only.
        let m = Misfit {
            misfit: Current {
                north_mps: 0.11,
                east_mps: 0.0,
            },
            ..hand_misfit()
        };
        let c = DacCorrection::new(vec![m], OiScales::default()).unwrap();
        let f = CurrentField::Uniform(Current {
            north_mps: 0.2,
            east_mps: -0.1,
        });
        let g = c.apply(&f, 0.0, ((70.0, 70.0), (8.0, 8.0))).unwrap();
        // At a node (the box's corner lies on the grid at its own place
        // plus the 4 L pad: 70 N is then a node), 0.2 + 0.1 north.
        let at = g.dac_at(70.0, 8.0, 100.0, 0.0).unwrap();
        assert!((at.east_mps + 0.1).abs() < 1e-12);
        assert!((at.north_mps - 0.3).abs() < 2e-3, "{at:?}");
        // Four length scales off the forecast is all but left as it was.
        let far = (80_000.0 / EARTH_RADIUS_M).to_degrees();
        let at = g.dac_at(70.0 - far * 0.999, 8.0, 100.0, 0.0).unwrap();
        assert!((at.north_mps - 0.2).abs() < 1e-4, "{at:?}");
        // A grid in x_m/y_m is not corrected.
        let local = CurrentGrid {
            frame: Frame::Local,
            ..c.cover_grid(&f, ((70.0, 70.0), (8.0, 8.0))).unwrap()
        };
        assert!(
            c.apply(&CurrentField::Grid(local), 0.0, ((0.0, 0.0), (0.0, 0.0)))
                .is_none()
        );
    }
}

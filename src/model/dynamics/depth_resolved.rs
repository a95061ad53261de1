//! The depth-resolved energy model: the paper's open-loop settings (m_b and
//! r_p1 fixed per phase, from Eqs. 67 and 72 at the phase's end), but the
//! steady glide solved again at every depth, so the navigation time and the
//! sensors' on-time are integrated over the speed actually flown rather than
//! the final one (the bias the paper names in Section 3.8).
//!
//! At each depth the inverse problem is: given m_b, r_p1 and rho(z), find
//! V_r, alpha and theta with Eqs. 57-59. Eqs. 57-58 give alpha(gamma) (Eq. 63)
//! and V_r^2 = Delta m(z) g / N(gamma) with N = L' cos(gamma) - D' sin(gamma);
//! Eq. 59 then leaves one equation in gamma, solved by Newton with its
//! analytic derivative, warm-started from the neighbouring depth (the first
//! one from the ECM's own solution at the phase's end). Times and on-times
//! are integrated over depth by Gauss-Legendre quadrature.

use super::super::ModelError;
use super::super::energy::{CycleConditions, CycleModel, CycleResult, CycleSetting, Ecm};
use super::super::glide::{Limit, Phase};
use super::super::ocean::{DensityModel, net_mass_kg};
use super::super::vehicle::Vehicle;

/// Default number of Gauss-Legendre nodes per phase.
pub const DEFAULT_NODES: usize = 10;

/// A steady glide at one depth under fixed actuator settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalGlide {
    /// Speed through the water V_r, m/s.
    pub speed_mps: f64,
    /// Glide angle gamma, rad, signed (descent negative).
    pub gamma_rad: f64,
    /// Attack angle alpha, rad.
    pub alpha_rad: f64,
}

impl LocalGlide {
    /// Pitch theta = gamma + alpha, rad.
    pub fn pitch_rad(&self) -> f64 {
        self.gamma_rad + self.alpha_rad
    }
}

/// The depth-resolved cycle model (a [`CycleModel`]).
#[derive(Debug, Clone)]
pub struct DepthResolved {
    ecm: Ecm,
    k_d0: f64,
    k_d: f64,
    k_l0: f64,
    k_l: f64,
    k_m0: f64,
    k_m: f64,
    lambda33_minus_11: f64,
    m_s: f64,
    r_s1: f64,
    r_s3: f64,
    m_p: f64,
    r_p: f64,
    r_b1: f64,
    hull_mass: f64,
    k_vh: f64,
    g: f64,
    rho0: f64,
    control_w: f64,
    continuous_sensors_w: f64,
    /// (power W, depth interval m, sample time s) of the sampled sensors.
    sampled: Vec<(f64, f64, f64)>,
    /// Gauss-Legendre nodes on [0, 1], increasing, and their weights.
    nodes: Vec<(f64, f64)>,
}

/// Gauss-Legendre nodes and weights mapped to [0, 1], increasing.
pub fn gauss_legendre_unit(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        // Newton on P_n from the Chebyshev-like first guess.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 0 { 0.0 } else { p0 };
            dp = n as f64 * (x * pn - pn1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 - x), 0.5 * w));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

impl DepthResolved {
    /// Builds the model with the vehicle's density profile unless `density`
    /// overrides it.
    pub fn new(vehicle: &Vehicle, density: Option<DensityModel>) -> Result<Self, ModelError> {
        Self::with_nodes(vehicle, density, DEFAULT_NODES)
    }

    /// As [`DepthResolved::new`] with `nodes` quadrature nodes per phase (at least 2).
    pub fn with_nodes(
        vehicle: &Vehicle,
        density: Option<DensityModel>,
        nodes: usize,
    ) -> Result<Self, ModelError> {
        let ecm = Ecm::with_density(vehicle, density)?;
        let h = &vehicle.hydrodynamics;
        let m = &vehicle.mass;
        let mut continuous = 0.0;
        let mut sampled = Vec::new();
        for s in &vehicle.sensors {
            if s.sample_depth_interval_m == 0.0 {
                continuous += s.power_w;
            } else {
                sampled.push((s.power_w, s.sample_depth_interval_m, s.sample_time_s));
            }
        }
        Ok(Self {
            k_d0: h.k_d0_kg_per_m,
            k_d: h.k_d_kg_per_m_rad2,
            k_l0: h.k_l0_kg_per_m,
            k_l: h.k_l_kg_per_m_rad,
            k_m0: h.k_m0_kg,
            k_m: h.k_m_kg_per_rad,
            lambda33_minus_11: vehicle.added_mass.lambda33_kg - vehicle.added_mass.lambda11_kg,
            m_s: m.stationary_mass_kg,
            r_s1: m.stationary_mass_offset_m[0],
            r_s3: m.stationary_mass_offset_m[2],
            m_p: m.moving_mass_kg,
            r_p: m.moving_mass_eccentricity_m,
            r_b1: m.ballast_offset_m,
            hull_mass: vehicle.hull_mass_kg(),
            k_vh: m.hull_compressibility_m3_per_m,
            g: vehicle.environment.gravity_mps2,
            rho0: ecm.glide().density().surface_density_kg_per_m3(),
            control_w: vehicle.power.control_power_w,
            continuous_sensors_w: continuous,
            sampled,
            nodes: gauss_legendre_unit(nodes.max(2)),
            ecm,
        })
    }

    /// The steady glide at `depth_m` with ballast `ballast_kg` and battery
    /// at `r_p1_m`, found by Newton from `gamma_guess_rad` (its sign picks
    /// the phase); `None` when there is none near the guess (the glider
    /// would stall or turn back there).
    pub fn steady_glide_at(
        &self,
        ballast_kg: f64,
        r_p1_m: f64,
        depth_m: f64,
        gamma_guess_rad: f64,
    ) -> Option<LocalGlide> {
        let rho = self.ecm.glide().density().density_kg_per_m3(depth_m)?;
        let dm = net_mass_kg(
            ballast_kg,
            self.hull_mass,
            rho,
            self.rho0,
            self.k_vh,
            depth_m,
        );
        // Descent needs a heavy glider, ascent a light one.
        if !(dm * gamma_guess_rad < 0.0) {
            return None;
        }
        let a_mass = self.m_s * self.r_s1 + ballast_kg * self.r_b1 + self.m_p * r_p1_m;
        let b_mass = self.m_s * self.r_s3 + self.m_p * self.r_p;
        let mut gamma = gamma_guess_rad;
        let glide = self.ecm.glide();
        for _ in 0..40 {
            let alpha = glide.attack_angle_rad(gamma)?;
            let (sg, cg) = gamma.sin_cos();
            let d = self.k_d0 + self.k_d * alpha * alpha;
            let l = self.k_l0 + self.k_l * alpha;
            let n = l * cg - d * sg;
            let f_alpha = 2.0 * self.k_d * alpha * cg + self.k_l * sg;
            let dalpha = -n / f_alpha;
            let (st, ct) = (gamma + alpha).sin_cos();
            let gm = self.g * (a_mass * ct + b_mass * st);
            let dgm = self.g * (-a_mass * st + b_mass * ct);
            let (sa, ca) = alpha.sin_cos();
            let mm = self.k_m0 + self.k_m * alpha + self.lambda33_minus_11 * ca * sa;
            let dmm = self.k_m + self.lambda33_minus_11 * (ca * ca - sa * sa);
            let f = gm * n - dm * self.g * mm;
            let dn = (-l * sg - d * cg) + (self.k_l * cg - 2.0 * self.k_d * alpha * sg) * dalpha;
            let df = dgm * (1.0 + dalpha) * n + gm * dn - dm * self.g * dmm * dalpha;
            let step = (f / df).clamp(-0.05, 0.05);
            if !step.is_finite() {
                return None;
            }
            gamma -= step;
            // Quadratic convergence: after a step this small the error is
            // far below 1e-15 rad.
            if step.abs() < 1e-9 {
                let alpha = glide.attack_angle_rad(gamma)?;
                let (sg, cg) = gamma.sin_cos();
                let n = (self.k_l0 + self.k_l * alpha) * cg
                    - (self.k_d0 + self.k_d * alpha * alpha) * sg;
                let v2 = dm * self.g / n;
                if !(v2 > 0.0) || gamma * gamma_guess_rad <= 0.0 {
                    return None;
                }
                return Some(LocalGlide {
                    speed_mps: v2.sqrt(),
                    gamma_rad: gamma,
                    alpha_rad: alpha,
                });
            }
        }
        None
    }

    /// The steady glide of a phase at each quadrature depth, ordered from
    /// the phase's set-point depth outward, with the depths; `Err` carries
    /// the depth where no steady glide toward the phase's end exists.
    pub fn phase_profile(
        &self,
        phase: Phase,
        ballast_kg: f64,
        r_p1_m: f64,
        depth_m: f64,
        gamma_end_rad: f64,
    ) -> Result<Vec<(f64, LocalGlide)>, f64> {
        let mut out = Vec::with_capacity(self.nodes.len());
        let mut guess = gamma_end_rad;
        let mut push = |z: f64| -> Result<(), f64> {
            let lg = self
                .steady_glide_at(ballast_kg, r_p1_m, z, guess)
                .ok_or(z)?;
            guess = lg.gamma_rad;
            out.push((z, lg));
            Ok(())
        };
        match phase {
            Phase::Descent => {
                for &(s, _) in self.nodes.iter().rev() {
                    push(s * depth_m)?;
                }
            }
            Phase::Ascent => {
                for &(s, _) in &self.nodes {
                    push(s * depth_m)?;
                }
            }
        }
        Ok(out)
    }

    /// Time, sampled-sensor energy and the slowest vertical speed of one
    /// phase; `Err(w)` with the offending vertical speed (m/s, <= 0) when
    /// the phase never reaches its end.
    fn integrate_phase(
        &self,
        phase: Phase,
        ballast_kg: f64,
        r_p1_m: f64,
        depth_m: f64,
        gamma_end_rad: f64,
        current_down_mps: f64,
    ) -> Result<(f64, f64), f64> {
        let (mut t, mut e_sampled) = (0.0, 0.0);
        let mut guess = gamma_end_rad;
        // Previous node (depth, gamma), to extrapolate the next guess.
        let mut prev: Option<(f64, f64)> = None;
        let n = self.nodes.len();
        for k in 0..n {
            let (s, w8) = match phase {
                Phase::Descent => self.nodes[n - 1 - k],
                Phase::Ascent => self.nodes[k],
            };
            let z = s * depth_m;
            let lg = self
                .steady_glide_at(ballast_kg, r_p1_m, z, guess)
                .ok_or(0.0)?;
            // gamma varies smoothly with depth: a linear guess saves a
            // Newton iteration at the next node.
            guess = match (prev, k + 1 < n) {
                (Some((z0, g0)), true) => {
                    let (s1, _) = match phase {
                        Phase::Descent => self.nodes[n - 2 - k],
                        Phase::Ascent => self.nodes[k + 1],
                    };
                    let z1 = s1 * depth_m;
                    let g = lg.gamma_rad + (lg.gamma_rad - g0) * (z1 - z) / (z - z0);
                    if g * lg.gamma_rad > 0.0 {
                        g
                    } else {
                        lg.gamma_rad
                    }
                }
                _ => lg.gamma_rad,
            };
            prev = Some((z, lg.gamma_rad));
            let vs = lg.speed_mps * lg.gamma_rad.sin();
            let w = match phase {
                Phase::Descent => -vs + current_down_mps,
                Phase::Ascent => vs - current_down_mps,
            };
            if !(w > 0.0) {
                return Err(w);
            }
            let dz = w8 * depth_m;
            t += dz / w;
            for &(p, dzs, dts) in &self.sampled {
                e_sampled += p * dz * dts / (dzs + dts * w);
            }
        }
        Ok((t, e_sampled))
    }
}

impl CycleModel for DepthResolved {
    fn evaluate_cycle(&self, setting: &CycleSetting, cond: &CycleConditions) -> CycleResult {
        let mut r = self.ecm.evaluate(setting, cond);
        let z = setting.depth_m;
        let (Some(s1), Some(s2)) = (r.descent.steady, r.ascent.steady) else {
            return r;
        };
        if !(z > 0.0) || r.energy.is_none() {
            return r;
        }
        let d = self.integrate_phase(
            Phase::Descent,
            s1.ballast_kg,
            s1.r_p1_m,
            z,
            r.descent.gamma_rad,
            cond.current_down_mps,
        );
        let a = self.integrate_phase(
            Phase::Ascent,
            s2.ballast_kg,
            s2.r_p1_m,
            z,
            r.ascent.gamma_rad,
            cond.current_down_mps,
        );
        if let Err(w) = d {
            r.descent.violations.push(Limit::VerticalSpeed, w, 0.0);
        }
        if let Err(w) = a {
            r.ascent.violations.push(Limit::VerticalSpeed, w, 0.0);
        }
        match (d, a) {
            (Ok((t1, e1)), Ok((t2, e2))) => {
                r.descent.vertical_speed_mps = z / t1;
                r.ascent.vertical_speed_mps = z / t2;
                let t = t1 + t2;
                r.times.descent = Some(t1);
                r.times.ascent = Some(t2);
                r.times.navigation = Some(t);
                r.times.cycle = Some(t + cond.t_add_s);
                if let Some(e) = r.energy.as_mut() {
                    e.control = (t + cond.t_add_s) * self.control_w;
                    e.sensors = self.continuous_sensors_w * t + e1 + e2;
                    e.total = e.buoyancy + e.pitch + e.control + e.sensors + e.comms;
                }
            }
            (d, a) => {
                if d.is_err() {
                    r.times.descent = None;
                }
                if a.is_err() {
                    r.times.ascent = None;
                }
                r.times.navigation = None;
                r.times.cycle = None;
                r.energy = None;
            }
        }
        r
    }

    fn ecm(&self) -> &Ecm {
        &self.ecm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let nodes = gauss_legendre_unit(6);
        let w: f64 = nodes.iter().map(|n| n.1).sum();
        assert!((w - 1.0).abs() < 1e-14);
        // Exact up to degree 2n - 1 = 11.
        let i: f64 = nodes.iter().map(|&(x, w)| w * x.powi(11)).sum();
        assert!((i - 1.0 / 12.0).abs() < 1e-14, "{i}");
    }
}

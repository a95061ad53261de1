//! Steady glide of one phase (Eqs. 57-73): attack angle, required net mass,
//! ballast, pitch, moving-mass position, and the limits they break.

use serde::Serialize;

use super::ModelError;
use super::ocean::{DensityModel, buoyant_mass_kg};
use super::vehicle::Vehicle;

/// Which half of a work cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Descending: gamma < 0, ballast set at the dive depth.
    Descent,
    /// Ascending: gamma > 0, ballast set at the surface.
    Ascent,
}

/// A limit of the model or the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// No steady glide at this |gamma| (Eq. 63's discriminant is negative,
    /// or |gamma| >= 90 deg). Value and bound: |gamma| and the smallest
    /// |gamma| with a steady glide, degrees.
    SteadyGlide,
    /// Speed through the water must be positive; value and bound in m/s.
    Speed,
    /// The phase never reaches its end: vertical speed toward it, m/s, must exceed 0.
    VerticalSpeed,
    /// |m_b| beyond the buoyancy engine's reach, kg.
    Ballast,
    /// r_p1 behind its rearmost position, m.
    RP1Min,
    /// r_p1 ahead of its foremost position, m.
    RP1Max,
    /// The pump's flow line is not positive at this depth, m^3/s.
    PumpFlow,
    /// The dive is deeper than the density table reaches, m.
    DensityDepth,
    /// The dive depth must be positive, m.
    Depth,
    /// Oil moved in one phase beyond the bladder's capacity, m^3.
    OilVolume,
    /// |alpha| beyond the vehicle's stall limit (less any margin), degrees.
    Attack,
    /// The dive is deeper than the vehicle's rated depth (less its margin), m.
    DepthRating,
}

impl Limit {
    /// Every limit, in declaration order (`limit as usize` indexes it).
    pub const ALL: [Limit; 12] = [
        Limit::SteadyGlide,
        Limit::Speed,
        Limit::VerticalSpeed,
        Limit::Ballast,
        Limit::RP1Min,
        Limit::RP1Max,
        Limit::PumpFlow,
        Limit::DensityDepth,
        Limit::Depth,
        Limit::OilVolume,
        Limit::Attack,
        Limit::DepthRating,
    ];

    /// Stable name used in JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            Limit::SteadyGlide => "steady_glide",
            Limit::Speed => "speed",
            Limit::VerticalSpeed => "vertical_speed",
            Limit::Ballast => "ballast",
            Limit::RP1Min => "r_p1_min",
            Limit::RP1Max => "r_p1_max",
            Limit::PumpFlow => "pump_flow",
            Limit::DensityDepth => "density_depth",
            Limit::Depth => "depth",
            Limit::OilVolume => "oil_volume",
            Limit::Attack => "attack",
            Limit::DepthRating => "depth_rating",
        }
    }

    /// Unit of the value and bound.
    pub fn unit(self) -> &'static str {
        match self {
            Limit::SteadyGlide | Limit::Attack => "deg",
            Limit::Speed | Limit::VerticalSpeed => "m/s",
            Limit::Ballast => "kg",
            Limit::RP1Min
            | Limit::RP1Max
            | Limit::DensityDepth
            | Limit::Depth
            | Limit::DepthRating => "m",
            Limit::PumpFlow => "m3/s",
            Limit::OilVolume => "m3",
        }
    }
}

/// One broken limit: which, the value reached, the bound it should respect.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Violation {
    /// The limit.
    pub limit: Limit,
    /// Value reached, in the limit's unit.
    pub value: f64,
    /// The bound, in the limit's unit.
    pub bound: f64,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let u = self.limit.unit();
        let (v, b) = (self.value, self.bound);
        match self.limit {
            Limit::SteadyGlide if b >= 90.0 => {
                write!(f, "no steady glide: |gamma| {v:.2} deg must be below 90")
            }
            Limit::SteadyGlide => write!(
                f,
                "no steady glide at |gamma| {v:.2} deg (needs at least {b:.2} deg)"
            ),
            Limit::Speed => write!(f, "speed {v:.3} {u} must be positive"),
            Limit::VerticalSpeed => write!(
                f,
                "vertical speed {v:.3} {u} toward the phase's end must be positive"
            ),
            Limit::Ballast => write!(f, "ballast |m_b| {v:.3} {u} exceeds {b:.3} {u}"),
            Limit::RP1Min => write!(f, "battery position r_p1 {v:.4} {u} is behind {b:.4} {u}"),
            Limit::RP1Max => write!(f, "battery position r_p1 {v:.4} {u} is ahead of {b:.4} {u}"),
            Limit::PumpFlow => write!(f, "pump flow {v:.3e} {u} is not positive at this depth"),
            Limit::OilVolume => write!(
                f,
                "oil volume {v:.3e} {u} exceeds the bladder's {b:.3e} {u}"
            ),
            Limit::DensityDepth => {
                write!(
                    f,
                    "depth {v:.1} {u} is beyond the {b:.1} {u} the density model holds to (a table's last row, or where a fit leaves seawater)"
                )
            }
            Limit::Depth => write!(f, "dive depth {v:.1} {u} must be positive"),
            Limit::Attack => write!(
                f,
                "attack angle |alpha| {v:.2} {u} exceeds the stall limit {b:.2} {u}"
            ),
            Limit::DepthRating => write!(
                f,
                "dive depth {v:.1} {u} exceeds the rated depth (less its margin) {b:.1} {u}"
            ),
        }
    }
}

/// Most violations one phase (or a cycle's shared checks) can carry: speed,
/// ballast, r_p1, attack, vertical speed, depth or depth rating, pump flow.
const MAX_VIOLATIONS: usize = 7;

/// A short, allocation-free list of violations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violations {
    len: u8,
    items: [Violation; MAX_VIOLATIONS],
}

impl Default for Violations {
    fn default() -> Self {
        let none = Violation {
            limit: Limit::Speed,
            value: 0.0,
            bound: 0.0,
        };
        Self {
            len: 0,
            items: [none; MAX_VIOLATIONS],
        }
    }
}

impl Violations {
    /// Adds one; silently keeps the first `MAX_VIOLATIONS` (more cannot occur).
    #[inline]
    pub fn push(&mut self, limit: Limit, value: f64, bound: f64) {
        if (self.len as usize) < MAX_VIOLATIONS {
            self.items[self.len as usize] = Violation {
                limit,
                value,
                bound,
            };
            self.len += 1;
        }
    }
    /// The violations, in the order found.
    pub fn as_slice(&self) -> &[Violation] {
        &self.items[..self.len as usize]
    }
    /// True when no limit is broken.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Whether a given limit is among them.
    pub fn contains(&self, limit: Limit) -> bool {
        self.as_slice().iter().any(|v| v.limit == limit)
    }
}

/// Where a computation reports the limits it finds broken.
pub(crate) trait LimitSink {
    /// One broken limit: its value and bound, in the units of [`Violation`].
    fn push(&mut self, limit: Limit, value: f64, bound: f64);
}

impl LimitSink for Violations {
    #[inline(always)]
    fn push(&mut self, limit: Limit, value: f64, bound: f64) {
        Violations::push(self, limit, value, bound);
    }
}

/// A solved phase without its list of violations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GlideCore {
    /// Signed glide angle, rad.
    pub gamma_rad: f64,
    /// Vertical speed toward the phase's end, m/s.
    pub vertical_speed_mps: f64,
    /// Horizontal speed through the water, m/s.
    pub horizontal_speed_mps: f64,
    /// The steady solution, if any.
    pub steady: Option<SteadyGlide>,
}

impl Serialize for Violations {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(s)
    }
}

/// The steady-glide solution of a phase, when one exists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyGlide {
    /// Attack angle alpha, rad (Eq. 63).
    pub alpha_rad: f64,
    /// Pitch theta = gamma + alpha, rad (nose up positive).
    pub pitch_rad: f64,
    /// Net mass the glide needs, kg (Eq. 66).
    pub net_mass_kg: f64,
    /// Ballast m_b, kg (Eq. 67), at the phase's ballast depth.
    pub ballast_kg: f64,
    /// Density at the ballast depth, kg/m^3.
    pub density_kg_per_m3: f64,
    /// Moving-mass position r_p1, m (Eq. 72).
    pub r_p1_m: f64,
}

/// One phase of a cycle as the steady model sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseGlide {
    /// Descent or ascent.
    pub phase: Phase,
    /// Final speed through the water V_r, m/s.
    pub speed_mps: f64,
    /// Glide angle gamma, rad, signed (descent negative).
    pub gamma_rad: f64,
    /// Vertical speed toward the phase's end (down for a descent, up for an
    /// ascent), including the vertical current, m/s. For a model that
    /// resolves the glide over depth, the phase's mean (depth / time).
    pub vertical_speed_mps: f64,
    /// Horizontal speed through the water, m/s: V_r cos(gamma) for the
    /// steady model, the phase's mean (distance / time) for a model that
    /// resolves the glide over depth. Crabbing and ground speed use it.
    pub horizontal_speed_mps: f64,
    /// The steady solution, `None` where none exists.
    pub steady: Option<SteadyGlide>,
    /// The limits this phase breaks.
    pub violations: Violations,
}

impl PhaseGlide {
    /// True when the phase has a steady glide within every limit.
    #[inline]
    pub fn feasible(&self) -> bool {
        self.violations.is_empty()
    }
}

/// fdlibm's sine kernel on [-pi/4, pi/4].
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients, as published
pub(super) fn ksin(x: f64) -> f64 {
    let z = x * x;
    let r = 8.333_333_333_322_489e-3
        + z * (-1.984_126_982_985_795e-4
            + z * (2.755_731_370_707_006_8e-6
                + z * (-2.505_076_025_340_686_3e-8 + z * 1.589_690_995_211_55e-10)));
    x + x * z * (-1.666_666_666_666_663_2e-1 + z * r)
}
/// fdlibm's cosine kernel on [-pi/4, pi/4].
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients, as published
pub(super) fn kcos(x: f64) -> f64 {
    let z = x * x;
    let r = z
        * (4.166_666_666_666_66e-2
            + z * (-1.388_888_888_887_411e-3
                + z * (2.480_158_728_947_673e-5
                    + z * (-2.755_731_435_139_066_3e-7
                        + z * (2.087_572_321_298_175e-9 + z * -1.135_964_755_778_819_5e-11)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// sin and cos for |x| <= pi/2 (glide and attack angles), with fdlibm's
/// kernel polynomials on [-pi/4, pi/4] and the co-function beyond: within
/// 2 ulp of the library (tested), at a fraction of its cost, which matters
/// in a cost function called millions of times. Outside that range, the
/// library.
#[inline(always)]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients, as published
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let a = x.abs();
    if a <= FRAC_PI_4 {
        (ksin(x), kcos(x))
    } else if a <= FRAC_PI_2 {
        // pi/2 - a in two parts keeps the reduced angle exact to an ulp.
        let y = (FRAC_PI_2 - a) + 6.123_233_995_736_766e-17;
        let s = kcos(y);
        (if x < 0.0 { -s } else { s }, ksin(y))
    } else {
        x.sin_cos()
    }
}

/// (K_D0, K_D, K_L0, K_L) of a vehicle.
fn polar(vehicle: &Vehicle) -> (f64, f64, f64, f64) {
    let h = &vehicle.hydrodynamics;
    (
        h.k_d0_kg_per_m,
        h.k_d_kg_per_m_rad2,
        h.k_l0_kg_per_m,
        h.k_l_kg_per_m_rad,
    )
}

/// cot(gamma) where the steady glide ends, (ascent, descent): Eq. 63's
/// discriminant vanishes where K_D0 c^2 + K_L0 c = K_L^2 / (4 K_D), one
/// positive root (ascent) and one negative (descent).
pub(crate) fn glide_boundary_cot(vehicle: &Vehicle) -> (f64, f64) {
    let (k_d0, k_d, k_l0, k_l) = polar(vehicle);
    let q = (k_l0 * k_l0 + k_d0 * k_l * k_l / k_d).sqrt();
    ((-k_l0 + q) / (2.0 * k_d0), (-k_l0 - q) / (2.0 * k_d0))
}

/// |alpha| at the end of the steady glide, (ascent, descent), rad: there
/// the discriminant is 0 and alpha = -2 (K_D0 c + K_L0) / K_L.
pub(crate) fn stall_attack_rad(vehicle: &Vehicle) -> (f64, f64) {
    let (k_d0, _, k_l0, k_l) = polar(vehicle);
    let (ca, cd) = glide_boundary_cot(vehicle);
    let alpha = |c: f64| (2.0 * (k_d0 * c + k_l0) / k_l).abs();
    (alpha(ca), alpha(cd))
}

/// The per-vehicle constants of the steady-glide equations, computed once.
#[derive(Debug, Clone)]
pub struct GlideModel {
    pub(super) k_d0: f64,
    pub(super) k_d: f64,
    pub(super) k_l0: f64,
    pub(super) k_l: f64,
    pub(super) k_m0: f64,
    pub(super) k_m: f64,
    pub(super) lambda33_minus_11: f64,
    pub(super) m_s: f64,
    pub(super) r_s1: f64,
    pub(super) r_s3: f64,
    pub(super) m_p: f64,
    pub(super) r_p: f64,
    pub(super) r_b1: f64,
    pub(super) hull_mass: f64,
    pub(super) k_vh: f64,
    pub(super) g: f64,
    /// 1 / g, 1 / (m_p g) and m_hull / rho(0): divisions taken out of the hot path.
    pub(super) inv_g: f64,
    pub(super) inv_mp_g: f64,
    pub(super) hull_volume_m3: f64,
    pub(super) ballast_max: f64,
    pub(super) r_p1_min: f64,
    pub(super) r_p1_max: f64,
    /// Stall limit on |alpha|, rad (infinite without one).
    pub(super) max_attack_rad: f64,
    /// 4 K_D / K_L^2, the discriminant's factor.
    pub(super) disc_factor: f64,
    pub(super) min_gamma_descent_rad: f64,
    pub(super) min_gamma_ascent_rad: f64,
    pub(super) density: DensityModel,
    /// Deepest depth where the density model stays physical, m.
    pub(super) density_valid_m: f64,
    pub(super) rho0: f64,
}

impl GlideModel {
    /// Builds the constants from a vehicle, with the vehicle's own density
    /// model unless `density` overrides it. Validates the vehicle.
    pub fn new(vehicle: &Vehicle, density: Option<DensityModel>) -> Result<Self, ModelError> {
        vehicle.validate()?;
        let density = match density {
            Some(d) => {
                d.validate().map_err(|e| e.prefixed("density"))?;
                d
            }
            None => vehicle.environment.density.clone(),
        };
        let h = &vehicle.hydrodynamics;
        let m = &vehicle.mass;
        let (k_d0, k_d, k_l0, k_l) = polar(vehicle);
        let (c_asc, c_desc) = glide_boundary_cot(vehicle);
        Ok(Self {
            k_d0,
            k_d,
            k_l0,
            k_l,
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
            inv_g: 1.0 / vehicle.environment.gravity_mps2,
            inv_mp_g: 1.0 / (m.moving_mass_kg * vehicle.environment.gravity_mps2),
            hull_volume_m3: vehicle.hull_mass_kg() / density.surface_density_kg_per_m3(),
            ballast_max: vehicle.limits.ballast_max_kg,
            r_p1_min: vehicle.limits.r_p1_min_m,
            r_p1_max: vehicle.limits.r_p1_max_m,
            max_attack_rad: vehicle
                .limits
                .max_attack_deg
                .map_or(f64::INFINITY, f64::to_radians),
            disc_factor: 4.0 * k_d / (k_l * k_l),
            min_gamma_descent_rad: (1.0 / c_desc.abs()).atan(),
            min_gamma_ascent_rad: (1.0 / c_asc.abs()).atan(),
            rho0: density.surface_density_kg_per_m3(),
            density_valid_m: density.valid_depth_m(),
            density,
        })
    }

    /// The density model in use.
    pub fn density(&self) -> &DensityModel {
        &self.density
    }

    /// Gravity g, m/s^2.
    pub fn gravity_mps2(&self) -> f64 {
        self.g
    }

    /// Smallest |gamma| with a steady glide for a phase, rad.
    pub fn min_gamma_rad(&self, phase: Phase) -> f64 {
        match phase {
            Phase::Descent => self.min_gamma_descent_rad,
            Phase::Ascent => self.min_gamma_ascent_rad,
        }
    }

    /// Neutral moving-mass position r_p1^0 = -m_s r_s1 / m_p, m (Eq. 71).
    pub fn neutral_r_p1_m(&self) -> f64 {
        -self.m_s * self.r_s1 / self.m_p
    }

    /// Attack angle for a signed glide angle (Eq. 63, the smaller root),
    /// rad, with its discriminant; `None` without a steady glide.
    ///
    /// Written as alpha = -2 (K_D0 cot + K_L0) / (K_L (1 + sqrt(D))), which is
    /// Eq. 63 multiplied through by its conjugate: no cancellation near
    /// small alpha, no tan(gamma).
    #[inline]
    pub fn attack_angle_rad(&self, gamma_rad: f64) -> Option<f64> {
        let (s, c) = gamma_rad.sin_cos();
        self.attack_angle_from(s, c)
    }

    #[inline]
    fn attack_angle_from(&self, sin_g: f64, cos_g: f64) -> Option<f64> {
        if sin_g == 0.0 || cos_g <= 0.0 {
            return None;
        }
        let cot = cos_g / sin_g;
        let b = self.k_d0 * cot + self.k_l0;
        let disc = 1.0 - self.disc_factor * cot * b;
        if disc.is_nan() || disc < 0.0 {
            return None;
        }
        Some(-2.0 * b / (self.k_l * (1.0 + disc.sqrt())))
    }

    /// Net mass needed for a steady glide at V_r, gamma, alpha (Eq. 66), kg.
    #[inline]
    fn required_net_mass(&self, v2: f64, sin_g: f64, cos_g: f64, alpha: f64) -> f64 {
        (-sin_g * (self.k_d0 + self.k_d * alpha * alpha) + cos_g * (self.k_l0 + self.k_l * alpha))
            * v2
            * self.inv_g
    }

    /// Ballast m_b that gives net mass `net_mass_kg` at depth z with density
    /// rho (Eq. 67), kg.
    #[inline]
    pub fn ballast_for_net_mass_kg(&self, net_mass_kg: f64, rho: f64, depth_m: f64) -> f64 {
        net_mass_kg + buoyant_mass_kg(rho, self.hull_volume_m3, self.k_vh, depth_m) - self.hull_mass
    }

    /// Solves one phase.
    ///
    /// `gamma_abs_rad` is |gamma|; the phase gives the sign. The ballast is
    /// set at `ballast_depth_m` (the dive depth for a descent, 0 for an
    /// ascent). `current_down_mps` is V_f3 (NED, positive down).
    #[inline(always)]
    pub fn phase(
        &self,
        phase: Phase,
        speed_mps: f64,
        gamma_abs_rad: f64,
        ballast_depth_m: f64,
        current_down_mps: f64,
    ) -> PhaseGlide {
        let mut violations = Violations::default();
        let g = self.phase_with(
            phase,
            speed_mps,
            gamma_abs_rad,
            ballast_depth_m,
            current_down_mps,
            &mut violations,
        );
        PhaseGlide {
            phase,
            speed_mps,
            gamma_rad: g.gamma_rad,
            vertical_speed_mps: g.vertical_speed_mps,
            horizontal_speed_mps: g.horizontal_speed_mps,
            steady: g.steady,
            violations,
        }
    }

    /// [`GlideModel::phase`] with the limits it breaks told to `limits`:
    /// the one implementation behind the full record and a cost
    /// function's check that only asks whether any limit is broken.
    #[inline(always)]
    pub(crate) fn phase_with<S: LimitSink>(
        &self,
        phase: Phase,
        speed_mps: f64,
        gamma_abs_rad: f64,
        ballast_depth_m: f64,
        current_down_mps: f64,
        violations: &mut S,
    ) -> GlideCore {
        let gamma = match phase {
            Phase::Descent => -gamma_abs_rad,
            Phase::Ascent => gamma_abs_rad,
        };
        let (sin_g, cos_g) = sin_cos(gamma);
        let vertical = match phase {
            Phase::Descent => -speed_mps * sin_g + current_down_mps,
            Phase::Ascent => speed_mps * sin_g - current_down_mps,
        };
        if !(speed_mps > 0.0) {
            violations.push(Limit::Speed, speed_mps, 0.0);
        }
        let mut steady = None;
        match self.attack_angle_from(sin_g, cos_g) {
            None => {
                let bound = if gamma_abs_rad.abs() >= std::f64::consts::FRAC_PI_2 {
                    90.0
                } else {
                    self.min_gamma_rad(phase).to_degrees()
                };
                violations.push(Limit::SteadyGlide, gamma_abs_rad.abs().to_degrees(), bound);
            }
            Some(alpha) => match self
                .density
                .density_kg_per_m3(ballast_depth_m)
                .filter(|_| ballast_depth_m <= self.density_valid_m)
            {
                None => violations.push(Limit::DensityDepth, ballast_depth_m, self.density_valid_m),
                Some(rho) => {
                    let v2 = speed_mps * speed_mps;
                    let dm = self.required_net_mass(v2, sin_g, cos_g, alpha);
                    let m_b = self.ballast_for_net_mass_kg(dm, rho, ballast_depth_m);
                    let (sin_a, cos_a) = sin_cos(alpha);
                    let sin_t = sin_a * cos_g + cos_a * sin_g;
                    let cos_t = cos_a * cos_g - sin_a * sin_g;
                    let t_dl2 = v2 * (self.k_m0 + self.k_m * alpha);
                    let (u_r, w_r) = (speed_mps * cos_a, speed_mps * sin_a);
                    // Eq. 72 (with m_p in the moving-mass term, as Eq. 59 should read).
                    let r_p1 = ((t_dl2
                        - self.m_s * self.g * (self.r_s1 * cos_t + self.r_s3 * sin_t)
                        - m_b * self.g * self.r_b1 * cos_t
                        + self.lambda33_minus_11 * u_r * w_r)
                        * self.inv_mp_g
                        - self.r_p * sin_t)
                        / cos_t;
                    if m_b.abs() > self.ballast_max {
                        violations.push(Limit::Ballast, m_b.abs(), self.ballast_max);
                    }
                    if r_p1 < self.r_p1_min {
                        violations.push(Limit::RP1Min, r_p1, self.r_p1_min);
                    } else if r_p1 > self.r_p1_max {
                        violations.push(Limit::RP1Max, r_p1, self.r_p1_max);
                    }
                    if alpha.abs() > self.max_attack_rad {
                        violations.push(
                            Limit::Attack,
                            alpha.abs().to_degrees(),
                            self.max_attack_rad.to_degrees(),
                        );
                    }
                    steady = Some(SteadyGlide {
                        alpha_rad: alpha,
                        pitch_rad: alpha + gamma,
                        net_mass_kg: dm,
                        ballast_kg: m_b,
                        density_kg_per_m3: rho,
                        r_p1_m: r_p1,
                    });
                }
            },
        }
        if !(vertical > 0.0) {
            violations.push(Limit::VerticalSpeed, vertical, 0.0);
        }
        GlideCore {
            gamma_rad: gamma,
            vertical_speed_mps: vertical,
            horizontal_speed_mps: speed_mps * cos_g,
            steady,
        }
    }
}

/// A steady glide at one depth under fixed actuator settings (the inverse
/// problem of [`GlideModel::phase`]).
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

impl GlideModel {
    /// The steady glide at `depth_m` with ballast `ballast_kg` and battery
    /// at `r_p1_m`: given m_b, r_p1 and rho(z), find V_r, alpha and theta
    /// from Eqs. 57-59. Eqs. 57-58 give alpha(gamma) (Eq. 63) and
    /// V_r^2 = Delta m(z) g / N with N = L' cos(gamma) - D' sin(gamma); Eq. 59
    /// then leaves one equation in gamma, solved by Newton with its analytic
    /// derivative from `gamma_guess_rad` (whose sign picks the phase).
    /// `None` when no steady glide toward the guess's direction exists
    /// nearby (the glider would stall or turn back there).
    pub fn steady_glide_at(
        &self,
        ballast_kg: f64,
        r_p1_m: f64,
        depth_m: f64,
        gamma_guess_rad: f64,
    ) -> Option<LocalGlide> {
        let rho = self.density.density_kg_per_m3(depth_m)?;
        let dm = super::ocean::net_mass_kg(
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
        // Eq. 59's weight moment is g (a cos(theta) + b sin(theta)).
        let a_mass = self.m_s * self.r_s1 + ballast_kg * self.r_b1 + self.m_p * r_p1_m;
        let b_mass = self.m_s * self.r_s3 + self.m_p * self.r_p;
        let lam = self.lambda33_minus_11;
        let mut gamma = gamma_guess_rad;
        for _ in 0..40 {
            let alpha = self.attack_angle_rad(gamma)?;
            let (sg, cg) = gamma.sin_cos();
            let d = self.k_d0 + self.k_d * alpha * alpha;
            let l = self.k_l0 + self.k_l * alpha;
            let n = l * cg - d * sg;
            // alpha'(gamma) from Eq. 62 held at zero.
            let dalpha = -n / (2.0 * self.k_d * alpha * cg + self.k_l * sg);
            let (st, ct) = (gamma + alpha).sin_cos();
            let gm = self.g * (a_mass * ct + b_mass * st);
            let dgm = self.g * (-a_mass * st + b_mass * ct);
            let (sa, ca) = alpha.sin_cos();
            let mm = self.k_m0 + self.k_m * alpha + lam * ca * sa;
            let dmm = self.k_m + lam * (ca * ca - sa * sa);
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
                let alpha = self.attack_angle_rad(gamma)?;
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
}

#[cfg(test)]
mod limit_tests {
    use super::Limit;

    #[test]
    fn all_is_in_declaration_order() {
        for (i, l) in Limit::ALL.iter().enumerate() {
            assert_eq!(*l as usize, i, "{}", l.name());
        }
        // Exhaustive: a new limit does not compile here until it is
        // listed, and then must be in ALL too.
        let last = |l: Limit| match l {
            Limit::SteadyGlide
            | Limit::Speed
            | Limit::VerticalSpeed
            | Limit::Ballast
            | Limit::RP1Min
            | Limit::RP1Max
            | Limit::PumpFlow
            | Limit::DensityDepth
            | Limit::Depth
            | Limit::OilVolume
            | Limit::Attack => false,
            Limit::DepthRating => true,
        };
        assert!(last(Limit::ALL[Limit::ALL.len() - 1]));
        assert_eq!(Limit::ALL.len(), Limit::DepthRating as usize + 1);
    }
}

#[cfg(test)]
mod sin_cos_tests {
    #[test]
    fn kernel_matches_the_library_within_two_ulp() {
        let ulp = |v: f64| (v.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
        for k in -200_000..=200_000 {
            let x = k as f64 * (std::f64::consts::FRAC_PI_2 / 200_000.0);
            let (s, c) = super::sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 2.0 * ulp(x.sin()),
                "sin {x}: {s} vs {}",
                x.sin()
            );
            assert!(
                (c - x.cos()).abs() <= 2.0 * ulp(x.cos()).max(1e-17),
                "cos {x}: {c} vs {}",
                x.cos()
            );
        }
        // Beyond pi/2 it is the library itself.
        assert_eq!(super::sin_cos(2.0), 2.0f64.sin_cos());
    }
}

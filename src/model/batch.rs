//! The cycle model over many points at once: [`Ecm::evaluate`]'s
//! equations, in blocks of [`LANES`] points laid out as arrays, with no
//! branches on the data, so the compiler turns each step into SIMD
//! instructions (AVX2 where the processor has it, picked at run time).
//!
//! Every number is bit for bit what [`Ecm::evaluate`] gives for the same
//! point: the same operations in the same order, IEEE-exact on every
//! instruction set (no fused multiply-add, which would round differently),
//! and the same sine and cosine kernels. Points the vector path does not
//! cover (a glide angle beyond 90 degrees) are evaluated one by one by
//! [`Ecm::evaluate`] itself. "None" of the scalar model is NaN here.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::ops::Range;

use super::energy::{CycleConditions, CycleSetting, Ecm, PhaseSetting};
use super::glide::{Limit, Phase, PhaseGlide, kcos, ksin};
use super::ocean::DensityModel;

/// Points per block.
pub const LANES: usize = 8;

/// One input of a batch: one value for every point, or a value per point.
#[derive(Debug, Clone, Copy)]
pub enum Column<'a> {
    /// The same value at every point.
    Const(f64),
    /// A value per point (at least as many as the points asked for).
    Values(&'a [f64]),
}

impl Column<'_> {
    #[inline(always)]
    fn at(&self, i: usize) -> f64 {
        match self {
            Column::Const(v) => *v,
            Column::Values(v) => v[i],
        }
    }

    /// Whether the column holds point `i` (a constant holds every point).
    fn holds(&self, i: usize) -> bool {
        match self {
            Column::Const(_) => true,
            Column::Values(v) => i < v.len(),
        }
    }
}

/// The inputs of a batch of cycles, in interface units but for the angles
/// (radians, as [`PhaseSetting`] holds them).
#[derive(Debug, Clone, Copy)]
pub struct CycleColumns<'a> {
    /// Descent speed through the water V_r, m/s.
    pub descent_speed_mps: Column<'a>,
    /// Descent |gamma|, rad.
    pub descent_gamma_rad: Column<'a>,
    /// Ascent speed through the water V_r, m/s.
    pub ascent_speed_mps: Column<'a>,
    /// Ascent |gamma|, rad.
    pub ascent_gamma_rad: Column<'a>,
    /// Dive depth z, m.
    pub depth_m: Column<'a>,
    /// Vertical current V_f3, m/s, positive down.
    pub current_down_mps: Column<'a>,
    /// Surface time per cycle t_add, s.
    pub t_add_s: Column<'a>,
    /// Communication time per cycle t_com, s.
    pub t_com_s: Column<'a>,
}

impl CycleColumns<'_> {
    /// The setting and conditions of point `i`, as [`Ecm::evaluate`] takes them.
    pub fn point(&self, i: usize) -> (CycleSetting, CycleConditions) {
        (
            CycleSetting {
                descent: PhaseSetting {
                    speed_mps: self.descent_speed_mps.at(i),
                    gamma_rad: self.descent_gamma_rad.at(i),
                },
                ascent: PhaseSetting {
                    speed_mps: self.ascent_speed_mps.at(i),
                    gamma_rad: self.ascent_gamma_rad.at(i),
                },
                depth_m: self.depth_m.at(i),
            },
            CycleConditions {
                current_down_mps: self.current_down_mps.at(i),
                t_add_s: self.t_add_s.at(i),
                t_com_s: self.t_com_s.at(i),
            },
        )
    }

    fn all(&self) -> [&Column<'_>; 8] {
        [
            &self.descent_speed_mps,
            &self.descent_gamma_rad,
            &self.ascent_speed_mps,
            &self.ascent_gamma_rad,
            &self.depth_m,
            &self.current_down_mps,
            &self.t_add_s,
            &self.t_com_s,
        ]
    }
}

pub(super) type Lanes = [f64; LANES];

/// One phase of a block of cycles; NaN where the scalar model has `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseLanes {
    /// Speed through the water V_r, m/s.
    pub speed_mps: Lanes,
    /// Signed glide angle gamma, rad (descent negative).
    pub gamma_rad: Lanes,
    /// Vertical speed toward the phase's end, m/s.
    pub vertical_speed_mps: Lanes,
    /// Horizontal speed through the water V_r cos(gamma), m/s.
    pub horizontal_speed_mps: Lanes,
    /// Attack angle alpha, rad (NaN without a steady glide).
    pub alpha_rad: Lanes,
    /// Pitch theta, rad.
    pub pitch_rad: Lanes,
    /// Ballast m_b at the phase's ballast depth, kg.
    pub ballast_kg: Lanes,
    /// Density at the ballast depth, kg/m^3.
    pub density_kg_per_m3: Lanes,
    /// Moving-mass position r_p1, m.
    pub r_p1_m: Lanes,
    /// Phase duration z / w, s (NaN if it never ends).
    pub time_s: Lanes,
    /// Oil moved for the phase |m_b / rho|, m^3.
    pub oil_m3: Lanes,
    /// Pitch motor energy of the phase, J.
    pub pitch_j: Lanes,
    /// Sensor energy of the phase, J.
    pub sensors_j: Lanes,
    /// The limits the phase breaks: bit `limit as usize` of [`Limit`],
    /// with the cycle's own checks (depth, rating, pump flow) on the descent,
    /// as [`Ecm::evaluate`] lists them.
    pub violations: [u32; LANES],
}

/// A block of up to [`LANES`] cycles; NaN where the scalar model has `None`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleLanes {
    /// How many lanes hold points (the rest repeat the last point).
    pub len: usize,
    /// Dive depth z, m.
    pub depth_m: Lanes,
    /// The descents.
    pub descent: PhaseLanes,
    /// The ascents.
    pub ascent: PhaseLanes,
    /// Oil moved per cycle, m^3.
    pub oil_volume_m3: Lanes,
    /// Navigation time, s.
    pub navigation_s: Lanes,
    /// Navigation plus surface time, s.
    pub cycle_s: Lanes,
    /// Buoyancy engine energy, J.
    pub buoyancy_j: Lanes,
    /// Pitch motor energy, J.
    pub pitch_j: Lanes,
    /// Control unit energy, J.
    pub control_j: Lanes,
    /// Sensor energy, J.
    pub sensors_j: Lanes,
    /// Communication energy, J.
    pub comms_j: Lanes,
    /// Total energy, J.
    pub total_j: Lanes,
}

impl CycleLanes {
    /// Whether lane `i` is within every limit.
    #[inline]
    pub fn feasible(&self, i: usize) -> bool {
        (self.descent.violations[i] | self.ascent.violations[i]) == 0
    }
}

const NAN_LANES: Lanes = [f64::NAN; LANES];

impl Default for PhaseLanes {
    fn default() -> Self {
        Self {
            speed_mps: NAN_LANES,
            gamma_rad: NAN_LANES,
            vertical_speed_mps: NAN_LANES,
            horizontal_speed_mps: NAN_LANES,
            alpha_rad: NAN_LANES,
            pitch_rad: NAN_LANES,
            ballast_kg: NAN_LANES,
            density_kg_per_m3: NAN_LANES,
            r_p1_m: NAN_LANES,
            time_s: NAN_LANES,
            oil_m3: NAN_LANES,
            pitch_j: NAN_LANES,
            sensors_j: NAN_LANES,
            violations: [0; LANES],
        }
    }
}

impl Default for CycleLanes {
    fn default() -> Self {
        Self {
            len: 0,
            depth_m: NAN_LANES,
            descent: PhaseLanes::default(),
            ascent: PhaseLanes::default(),
            oil_volume_m3: NAN_LANES,
            navigation_s: NAN_LANES,
            cycle_s: NAN_LANES,
            buoyancy_j: NAN_LANES,
            pitch_j: NAN_LANES,
            control_j: NAN_LANES,
            sensors_j: NAN_LANES,
            comms_j: NAN_LANES,
            total_j: NAN_LANES,
        }
    }
}

/// A block's solved glide, as [`Ecm::phase_tail`] reads it.
pub(super) struct SolvedLanes<'a> {
    /// Signed glide angle, rad.
    pub gamma: &'a Lanes,
    /// Attack angle, rad (meaningless where there is none).
    pub alpha: &'a Lanes,
    /// Whether an attack angle exists.
    pub has_alpha: &'a [bool; LANES],
    /// Whether the glide is steady (an attack angle and a density).
    pub steady: &'a [bool; LANES],
    /// Ballast m_b, kg.
    pub m_b: &'a Lanes,
    /// Moving-mass position r_p1, m.
    pub r_p1: &'a Lanes,
}

/// The inputs of one block.
#[derive(Clone, Copy)]
struct Block {
    v_d: Lanes,
    g_d: Lanes,
    v_a: Lanes,
    g_a: Lanes,
    z: Lanes,
    w_c: Lanes,
    t_add: Lanes,
    t_com: Lanes,
}

/// Points `start..start + len` of a column; lanes past `len` repeat the last point.
#[inline(always)]
fn load(c: &Column<'_>, start: usize, len: usize) -> Lanes {
    match c {
        Column::Const(v) => [*v; LANES],
        Column::Values(v) if len == LANES => {
            let mut out = [0.0; LANES];
            out.copy_from_slice(&v[start..start + LANES]);
            out
        }
        Column::Values(v) => std::array::from_fn(|i| v[start + i.min(len - 1)]),
    }
}

#[inline(always)]
fn bit(limit: Limit) -> u32 {
    1 << limit as u32
}

/// `if c { a } else { b }` by bit masks: both sides are computed, so the
/// compiler keeps the lane loop free of branches (a branch would stop it
/// from vectorising, and the division it guards is needed anyway).
#[inline(always)]
pub(super) fn pick(c: bool, a: f64, b: f64) -> f64 {
    let m = u64::from(c).wrapping_neg();
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// `sin_cos` of glide.rs for |x| <= pi/2, both branches computed and one
/// kept per lane (no branch on the data).
#[inline(always)]
pub(super) fn sin_cos_lanes(x: &Lanes) -> (Lanes, Lanes) {
    let (mut s, mut c) = ([0.0; LANES], [0.0; LANES]);
    // Attack angles, and most glide angles, are within pi/4: one kernel
    // pair then serves the whole block.
    if x.iter().all(|v| v.abs() <= FRAC_PI_4) {
        for i in 0..LANES {
            s[i] = ksin(x[i]);
            c[i] = kcos(x[i]);
        }
        return (s, c);
    }
    for i in 0..LANES {
        let a = x[i].abs();
        let y = (FRAC_PI_2 - a) + 6.123_233_995_736_766e-17;
        let (s_near, c_near) = (ksin(x[i]), kcos(x[i]));
        let s_far = kcos(y);
        let s_far = pick(x[i] < 0.0, -s_far, s_far);
        let c_far = ksin(y);
        let near = a <= FRAC_PI_4;
        s[i] = pick(near, s_near, s_far);
        c[i] = pick(near, c_near, c_far);
    }
    (s, c)
}

impl Ecm {
    /// Evaluates the cycles `range` of `cols` in blocks of [`LANES`],
    /// calling `f(first_index, &block)` for each block in order. Every
    /// value equals [`Ecm::evaluate`]'s for the same point, bit for bit
    /// (`None` is NaN). Panics if a column holds fewer points than `range`
    /// asks for.
    pub fn evaluate_lanes<F: FnMut(usize, &CycleLanes)>(
        &self,
        cols: &CycleColumns<'_>,
        range: Range<usize>,
        mut f: F,
    ) {
        if range.is_empty() {
            return;
        }
        for c in cols.all() {
            assert!(c.holds(range.end - 1), "a column is shorter than the range");
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe { self.lanes_avx2(cols, range, &mut f) };
            return;
        }
        self.lanes_run(cols, range, &mut f);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn lanes_avx2<F: FnMut(usize, &CycleLanes)>(
        &self,
        cols: &CycleColumns<'_>,
        range: Range<usize>,
        f: &mut F,
    ) {
        self.lanes_run(cols, range, f);
    }

    #[inline(always)]
    fn lanes_run<F: FnMut(usize, &CycleLanes)>(
        &self,
        cols: &CycleColumns<'_>,
        range: Range<usize>,
        f: &mut F,
    ) {
        let mut out = CycleLanes::default();
        let surface = self.density_lanes(&[0.0; LANES]);
        let mut start = range.start;
        while start < range.end {
            let len = (range.end - start).min(LANES);
            let b = Block {
                v_d: load(&cols.descent_speed_mps, start, len),
                g_d: load(&cols.descent_gamma_rad, start, len),
                v_a: load(&cols.ascent_speed_mps, start, len),
                g_a: load(&cols.ascent_gamma_rad, start, len),
                z: load(&cols.depth_m, start, len),
                w_c: load(&cols.current_down_mps, start, len),
                t_add: load(&cols.t_add_s, start, len),
                t_com: load(&cols.t_com_s, start, len),
            };
            out.len = len;
            let vector = (0..LANES).all(|i| {
                // Not `<=` on a NaN: NaN angles go the scalar way too.
                b.g_d[i].abs() <= FRAC_PI_2 && b.g_a[i].abs() <= FRAC_PI_2
            });
            if vector {
                self.block(&b, &surface, &mut out);
            } else {
                for i in 0..LANES {
                    let k = start + i.min(len - 1);
                    let (s, c) = cols.point(k);
                    self.put_lane(&mut out, i, &s, &c);
                }
            }
            f(start, &out);
            start += len;
        }
    }

    /// One block through the vector path; `surface` is
    /// [`Ecm::density_lanes`] at the surface, where the ascent's ballast
    /// is set (the same for every block).
    #[inline(always)]
    fn block(&self, b: &Block, surface: &(Lanes, [bool; LANES]), out: &mut CycleLanes) {
        // Descent ballast at the dive depth, ascent ballast at the surface.
        let (rho_d, rho_d_ok) = self.density_lanes(&b.z);
        let (rho_a, rho_a_ok) = surface;
        self.phase_lanes(
            true,
            &b.v_d,
            &b.g_d,
            &b.z,
            &b.z,
            &b.w_c,
            &rho_d,
            &rho_d_ok,
            &mut out.descent,
        );
        let zero = [0.0; LANES];
        self.phase_lanes(
            false,
            &b.v_a,
            &b.g_a,
            &zero,
            &b.z,
            &b.w_c,
            rho_a,
            rho_a_ok,
            &mut out.ascent,
        );
        self.finish_lanes(b, out);
    }

    /// Density at each lane's depth, and whether the model answers there
    /// (as `GlideModel::phase` asks it).
    #[inline(always)]
    pub(super) fn density_lanes(&self, z: &Lanes) -> (Lanes, [bool; LANES]) {
        let gm = &self.glide;
        let mut rho = [0.0; LANES];
        let mut ok = [false; LANES];
        match &gm.density {
            DensityModel::Polynomial(p) => {
                let max = p.max_depth_m.unwrap_or(f64::INFINITY);
                for i in 0..LANES {
                    let z = z[i];
                    rho[i] = (((p.p1_kg_per_m7 * z + p.p2_kg_per_m6) * z + p.p3_kg_per_m5) * z
                        + p.p4_kg_per_m4)
                        * z
                        + p.p5_kg_per_m3;
                    ok[i] = (z <= max) & (z <= gm.density_valid_m);
                }
            }
            DensityModel::Table(_) => {
                for i in 0..LANES {
                    let r = gm
                        .density
                        .density_kg_per_m3(z[i])
                        .filter(|_| z[i] <= gm.density_valid_m);
                    rho[i] = r.unwrap_or(f64::NAN);
                    ok[i] = r.is_some();
                }
            }
        }
        (rho, ok)
    }

    /// One phase of a block, as `GlideModel::phase` and `Ecm::phase_energy`.
    /// Short loops of plain arithmetic, each one a few vector instructions.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn phase_lanes(
        &self,
        descent: bool,
        v: &Lanes,
        g_abs: &Lanes,
        z_ballast: &Lanes,
        z: &Lanes,
        w_c: &Lanes,
        rho: &Lanes,
        rho_ok: &[bool; LANES],
        o: &mut PhaseLanes,
    ) {
        let gm = &self.glide;
        let mut gamma = [0.0; LANES];
        for i in 0..LANES {
            gamma[i] = pick(descent, -g_abs[i], g_abs[i]);
        }
        let (sin_g, cos_g) = sin_cos_lanes(&gamma);
        let mut alpha = [0.0; LANES];
        let mut has_alpha = [false; LANES];
        let mut steady = [false; LANES];
        for i in 0..LANES {
            o.speed_mps[i] = v[i];
            o.gamma_rad[i] = gamma[i];
            o.vertical_speed_mps[i] = if descent {
                -v[i] * sin_g[i] + w_c[i]
            } else {
                v[i] * sin_g[i] - w_c[i]
            };
            o.horizontal_speed_mps[i] = v[i] * cos_g[i];
            // Eq. 63 as in `GlideModel::attack_angle_from`.
            let cot = cos_g[i] / sin_g[i];
            let bb = gm.k_d0 * cot + gm.k_l0;
            let disc = 1.0 - gm.disc_factor * cot * bb;
            has_alpha[i] = (sin_g[i] != 0.0) & (cos_g[i] > 0.0) & (disc >= 0.0);
            alpha[i] = -2.0 * bb / (gm.k_l * (1.0 + disc.sqrt()));
            steady[i] = has_alpha[i] & rho_ok[i];
        }
        let (sin_a, cos_a) = sin_cos_lanes(&alpha);
        let mut m_b = [0.0; LANES];
        let mut r_p1 = [0.0; LANES];
        for i in 0..LANES {
            let (a, sg, cg) = (alpha[i], sin_g[i], cos_g[i]);
            let v2 = v[i] * v[i];
            let dm =
                (-sg * (gm.k_d0 + gm.k_d * a * a) + cg * (gm.k_l0 + gm.k_l * a)) * v2 * gm.inv_g;
            m_b[i] = dm + rho[i] * (gm.hull_volume_m3 - gm.k_vh * z_ballast[i]) - gm.hull_mass;
            let sin_t = sin_a[i] * cg + cos_a[i] * sg;
            let cos_t = cos_a[i] * cg - sin_a[i] * sg;
            let t_dl2 = v2 * (gm.k_m0 + gm.k_m * a);
            let (u_r, w_r) = (v[i] * cos_a[i], v[i] * sin_a[i]);
            // Eq. 72, as in `GlideModel::phase`.
            r_p1[i] = ((t_dl2
                - gm.m_s * gm.g * (gm.r_s1 * cos_t + gm.r_s3 * sin_t)
                - m_b[i] * gm.g * gm.r_b1 * cos_t
                + gm.lambda33_minus_11 * u_r * w_r)
                * gm.inv_mp_g
                - gm.r_p * sin_t)
                / cos_t;
        }
        let solved = SolvedLanes {
            gamma: &gamma,
            alpha: &alpha,
            has_alpha: &has_alpha,
            steady: &steady,
            m_b: &m_b,
            r_p1: &r_p1,
        };
        let pitch_power_w = |i: usize| self.pitch_motor_power_w(g_abs[i].abs());
        self.phase_tail(v, z, rho, rho_ok, &solved, pitch_power_w, o);
    }

    /// The end of one phase of a block, shared by the block and the grid
    /// evaluators: the steady outputs, `Ecm::phase_energy` (time, pitch and
    /// sensor energy) and the phase's limits, from the glide `g` solved at
    /// speeds `v` for a dive to `z` with the ballast density `rho`;
    /// `pitch_power_w(i)` is lane `i`'s pitch motor power, W (a closure:
    /// the block evaluator computes it in place, which keeps its loop as
    /// fast as before, the grid reads it from its angle terms).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn phase_tail(
        &self,
        v: &Lanes,
        z: &Lanes,
        rho: &Lanes,
        rho_ok: &[bool; LANES],
        g: &SolvedLanes<'_>,
        pitch_power_w: impl Fn(usize) -> f64,
        o: &mut PhaseLanes,
    ) {
        let gm = &self.glide;
        let nan = f64::NAN;
        let (gamma, alpha, has_alpha) = (g.gamma, g.alpha, g.has_alpha);
        let (steady, m_b, r_p1) = (g.steady, g.m_b, g.r_p1);
        for i in 0..LANES {
            let st = steady[i];
            o.alpha_rad[i] = pick(st, alpha[i], nan);
            o.pitch_rad[i] = pick(st, alpha[i] + gamma[i], nan);
            o.ballast_kg[i] = pick(st, m_b[i], nan);
            o.density_kg_per_m3[i] = pick(st, rho[i], nan);
            o.r_p1_m[i] = pick(st, r_p1[i], nan);
            o.oil_m3[i] = pick(st, (m_b[i] / rho[i]).abs(), nan);
        }
        // `Ecm::phase_energy`.
        let mut t = [0.0; LANES];
        let mut both = [false; LANES];
        for i in 0..LANES {
            let w = o.vertical_speed_mps[i];
            let timed = (z[i] > 0.0) & (w > 0.0);
            t[i] = z[i] / w;
            o.time_s[i] = pick(timed, t[i], nan);
            both[i] = steady[i] & timed;
            let pitch_j = self.two_over_vp * (r_p1[i] - self.r_p1_neutral).abs() * pitch_power_w(i);
            o.pitch_j[i] = pick(both[i], pitch_j, nan);
        }
        let mut e = [0.0; LANES];
        for i in 0..LANES {
            e[i] = self.continuous_sensors_w * t[i];
        }
        for s in &self.sampled_sensors {
            for i in 0..LANES {
                let denom = s.dz_m + s.dt_s * o.vertical_speed_mps[i];
                e[i] += s.power_w * z[i] * s.dt_s / denom;
            }
        }
        for i in 0..LANES {
            o.sensors_j[i] = pick(both[i], e[i], nan);
        }
        for i in 0..LANES {
            let (st, a) = (steady[i], alpha[i]);
            let rp_min = r_p1[i] < gm.r_p1_min;
            let flag = |c: bool, l: Limit| u32::from(c) << l as u32;
            o.violations[i] = flag(!(v[i] > 0.0), Limit::Speed)
                | flag(!has_alpha[i], Limit::SteadyGlide)
                | flag(has_alpha[i] & !rho_ok[i], Limit::DensityDepth)
                | flag(!(o.vertical_speed_mps[i] > 0.0), Limit::VerticalSpeed)
                | flag(st & (m_b[i].abs() > gm.ballast_max), Limit::Ballast)
                | flag(st & rp_min, Limit::RP1Min)
                | flag(st & !rp_min & (r_p1[i] > gm.r_p1_max), Limit::RP1Max)
                | flag(st & (a.abs() > gm.max_attack_rad), Limit::Attack);
        }
    }

    /// The cycle's shared checks and sums, as `Ecm::finish`.
    #[inline(always)]
    fn finish_lanes(&self, b: &Block, out: &mut CycleLanes) {
        let nan = f64::NAN;
        for i in 0..LANES {
            let z = b.z[i];
            out.depth_m[i] = z;
            let positive = z > 0.0;
            let flag = |c: bool, l: Limit| u32::from(c) << l as u32;
            let depth_bits = flag(!positive, Limit::Depth)
                | flag(positive & (z > self.dive_depth_limit_m), Limit::DepthRating);
            let q = self.pump_flow_m3_per_s(z);
            let pump_ok = q > 0.0;
            let oil_cost = self.pump_power_w(z) / q + self.valve_cost_j_per_m3;
            let (d, a) = (&mut out.descent, &mut out.ascent);
            d.violations[i] |= depth_bits | flag(!pump_ok, Limit::PumpFlow);
            // NaN (no oil) compares false: no oil-volume violation, as `None`.
            d.violations[i] |= flag(d.oil_m3[i] > self.oil_max_m3, Limit::OilVolume);
            a.violations[i] |= flag(a.oil_m3[i] > self.oil_max_m3, Limit::OilVolume);
            let nav = d.time_s[i] + a.time_s[i];
            out.navigation_s[i] = nav;
            out.cycle_s[i] = nav + b.t_add[i];
            let oil = d.oil_m3[i] + a.oil_m3[i];
            out.oil_volume_m3[i] = oil;
            let have = pump_ok
                & !oil.is_nan()
                & !nav.is_nan()
                & !d.pitch_j[i].is_nan()
                & !a.pitch_j[i].is_nan();
            let buoyancy = oil * oil_cost;
            let pitch = d.pitch_j[i] + a.pitch_j[i];
            let control = (nav + b.t_add[i]) * self.control_w;
            let sensors = d.sensors_j[i] + a.sensors_j[i];
            let comms = b.t_com[i] * self.comms_w;
            let total = buoyancy + pitch + control + sensors + comms;
            out.buoyancy_j[i] = pick(have, buoyancy, nan);
            out.pitch_j[i] = pick(have, pitch, nan);
            out.control_j[i] = pick(have, control, nan);
            out.sensors_j[i] = pick(have, sensors, nan);
            out.comms_j[i] = pick(have, comms, nan);
            out.total_j[i] = pick(have, total, nan);
        }
    }
}

impl Ecm {
    /// One phase of a dive to `q.depth_m` for the settings `range` of
    /// `q.speed_mps` and `q.gamma_rad` (|gamma|) under the vertical current
    /// `q.current_down_mps`, in blocks of [`LANES`]: `f(first_index, lanes_used, &block)`.
    /// Each lane is [`Ecm::phase_terms`] bit for bit: the phase's own
    /// limits only (the cycle's depth, rating, pump and oil-volume checks
    /// are not made), `None` as NaN. What a planner's grid of phase
    /// options needs, at half the work of whole cycles.
    pub fn evaluate_phase_lanes<F: FnMut(usize, usize, &PhaseLanes)>(
        &self,
        q: &PhaseColumns<'_>,
        range: Range<usize>,
        mut f: F,
    ) {
        if range.is_empty() {
            return;
        }
        assert!(
            q.speed_mps.holds(range.end - 1) && q.gamma_rad.holds(range.end - 1),
            "a column is shorter than the range"
        );
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe { self.phase_avx2(q, range, &mut f) };
            return;
        }
        self.phase_run(q, range, &mut f);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn phase_avx2<F: FnMut(usize, usize, &PhaseLanes)>(
        &self,
        q: &PhaseColumns<'_>,
        range: Range<usize>,
        f: &mut F,
    ) {
        self.phase_run(q, range, f);
    }

    #[inline(always)]
    fn phase_run<F: FnMut(usize, usize, &PhaseLanes)>(
        &self,
        q: &PhaseColumns<'_>,
        range: Range<usize>,
        f: &mut F,
    ) {
        let descent = q.phase == Phase::Descent;
        let z = [q.depth_m; LANES];
        let w = [q.current_down_mps; LANES];
        let z_ballast = if descent { z } else { [0.0; LANES] };
        let (rho, rho_ok) = self.density_lanes(&z_ballast);
        let mut out = PhaseLanes::default();
        let mut start = range.start;
        while start < range.end {
            let len = (range.end - start).min(LANES);
            let v = load(&q.speed_mps, start, len);
            let g = load(&q.gamma_rad, start, len);
            if g.iter().all(|g| g.abs() <= FRAC_PI_2) {
                self.phase_lanes(descent, &v, &g, &z_ballast, &z, &w, &rho, &rho_ok, &mut out);
            } else {
                for i in 0..LANES {
                    let set = PhaseSetting {
                        speed_mps: v[i],
                        gamma_rad: g[i],
                    };
                    let t = self.phase_terms(q.phase, &set, q.depth_m, q.current_down_mps);
                    self.put_phase(&mut out, i, &t.glide, &set, q.depth_m);
                }
            }
            f(start, len, &out);
            start += len;
        }
    }

    /// Lane `i` of a phase's lanes from the scalar model's glide.
    pub(super) fn put_phase(
        &self,
        o: &mut PhaseLanes,
        i: usize,
        p: &PhaseGlide,
        set: &PhaseSetting,
        z: f64,
    ) {
        let nan = f64::NAN;
        let e = self.phase_energy(p, set, z);
        o.speed_mps[i] = p.speed_mps;
        o.gamma_rad[i] = p.gamma_rad;
        o.vertical_speed_mps[i] = p.vertical_speed_mps;
        o.horizontal_speed_mps[i] = p.horizontal_speed_mps;
        let st = p.steady;
        o.alpha_rad[i] = st.map_or(nan, |s| s.alpha_rad);
        o.pitch_rad[i] = st.map_or(nan, |s| s.pitch_rad);
        o.ballast_kg[i] = st.map_or(nan, |s| s.ballast_kg);
        o.density_kg_per_m3[i] = st.map_or(nan, |s| s.density_kg_per_m3);
        o.r_p1_m[i] = st.map_or(nan, |s| s.r_p1_m);
        o.time_s[i] = e.time_s.unwrap_or(nan);
        o.oil_m3[i] = e.oil_m3.unwrap_or(nan);
        o.pitch_j[i] = e.pitch_j.unwrap_or(nan);
        o.sensors_j[i] = e.sensors_j.unwrap_or(nan);
        o.violations[i] = p
            .violations
            .as_slice()
            .iter()
            .fold(0, |m, v| m | bit(v.limit));
    }
}

/// The inputs of [`Ecm::evaluate_phase_lanes`]: phase settings at one
/// depth and vertical current.
#[derive(Debug, Clone, Copy)]
pub struct PhaseColumns<'a> {
    /// Descent (ballast set at the dive depth) or ascent (at the surface).
    pub phase: Phase,
    /// Speed through the water V_r, m/s.
    pub speed_mps: Column<'a>,
    /// |gamma|, rad.
    pub gamma_rad: Column<'a>,
    /// Dive depth z, m.
    pub depth_m: f64,
    /// Vertical current V_f3, m/s, positive down.
    pub current_down_mps: f64,
}

impl Ecm {
    /// Lane `i` of `out` by the scalar model (the way points the vector
    /// path does not cover are filled).
    fn put_lane(&self, out: &mut CycleLanes, i: usize, s: &CycleSetting, c: &CycleConditions) {
        let r = self.evaluate(s, c);
        let z = s.depth_m;
        let nan = f64::NAN;
        self.put_phase(&mut out.descent, i, &r.descent, &s.descent, z);
        self.put_phase(&mut out.ascent, i, &r.ascent, &s.ascent, z);
        out.depth_m[i] = z;
        out.oil_volume_m3[i] = r.oil_volume_m3.unwrap_or(nan);
        out.navigation_s[i] = r.times.navigation.unwrap_or(nan);
        out.cycle_s[i] = r.times.cycle.unwrap_or(nan);
        let e = r.energy;
        out.buoyancy_j[i] = e.map_or(nan, |e| e.buoyancy);
        out.pitch_j[i] = e.map_or(nan, |e| e.pitch);
        out.control_j[i] = e.map_or(nan, |e| e.control);
        out.sensors_j[i] = e.map_or(nan, |e| e.sensors);
        out.comms_j[i] = e.map_or(nan, |e| e.comms);
        out.total_j[i] = e.map_or(nan, |e| e.total);
    }
}

#[cfg(test)]
pub(crate) mod tests;

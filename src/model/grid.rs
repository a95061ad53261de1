//! The cycle model over tensor grids of settings: what depends on |gamma|
//! alone (sines and cosines, the attack angle, the pitch and the angle
//! factors of Eqs. 66 and 72, the pitch motor power) is computed once per
//! angle ([`AngleTerms`]), what depends on the depth alone (density,
//! buoyant mass, pump flow and oil cost) once per depth ([`DepthTerms`]),
//! and each point does only the arithmetic left: v^2, the net mass, the
//! ballast, r_p1, oil, time, pitch and sensor energy, sums and limits.
//!
//! Grids are laid out with the angles fastest, in blocks of [`LANES`]
//! angles at one depth and speed, so the angle terms load as vectors and
//! the speed and depth terms are the same in every lane. Every number is
//! bit for bit [`Ecm::evaluate`] and [`Ecm::phase_terms`] (the block
//! evaluator's arithmetic on shared terms: same operations, same order, no
//! fused multiply-add); `None` is NaN. Angles beyond 90 degrees, and NaN,
//! go through the scalar model as in [`Ecm::evaluate_lanes`].
//!
//! ```
//! use glider_plan::model::{CycleGrid, Ecm, Pairing, Phase, Vehicle};
//! let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
//! let speeds = [0.3, 0.4, 0.5];
//! let gammas: Vec<f64> = [20.0f64, 25.0, 30.0].iter().map(|g| g.to_radians()).collect();
//! let depths = ecm.depth_terms(&[200.0, 500.0]);
//! let (descent, ascent) = (
//!     ecm.angle_terms(Phase::Descent, &gammas),
//!     ecm.angle_terms(Phase::Ascent, &gammas),
//! );
//! let grid = CycleGrid {
//!     depths: &depths,
//!     descent_speed_mps: &speeds,
//!     descent_angles: &descent,
//!     ascent_speed_mps: &speeds,
//!     ascent_angles: &ascent,
//!     pairing: Pairing::Matched,
//!     current_down_mps: 0.0,
//!     t_add_s: 600.0,
//!     t_com_s: 300.0,
//! };
//! let mut total_j = vec![0.0; grid.len()];
//! ecm.evaluate_cycle_grid(&grid, 0..2, |first, block| {
//!     total_j[first..first + block.len].copy_from_slice(&block.total_j[..block.len]);
//! });
//! // Cycle 13: depth 1 (500 m), speed 1 (0.4 m/s), angle 1 (25 degrees).
//! let (setting, cond) = grid.point(13);
//! assert_eq!((setting.depth_m, setting.descent.speed_mps), (500.0, 0.4));
//! assert_eq!(setting.ascent.gamma_rad, 25f64.to_radians());
//! assert_eq!(total_j[13], ecm.evaluate(&setting, &cond).energy.unwrap().total);
//! ```

use std::f64::consts::FRAC_PI_2;
use std::ops::Range;

use super::batch::{CycleLanes, LANES, Lanes, PhaseLanes, SolvedLanes, pick, sin_cos_lanes};
use super::energy::{CycleConditions, CycleSetting, Ecm, PhaseSetting};
use super::glide::{Limit, Phase};

/// The |gamma|-only terms of one phase for a list of angles, built by
/// [`Ecm::angle_terms`] and usable with that model only.
#[derive(Debug, Clone)]
pub struct AngleTerms<'m> {
    ecm: &'m Ecm,
    phase: Phase,
    gamma_rad: Vec<f64>,
    /// Blocks of [`LANES`] angles; the last repeats its last angle.
    blocks: Vec<AngleLanes>,
    /// Whether every angle of a block is within the vector path.
    vector: Vec<bool>,
}

impl AngleTerms<'_> {
    /// The phase the terms are for.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The angles |gamma|, rad, in the order given.
    pub fn gamma_rad(&self) -> &[f64] {
        &self.gamma_rad
    }

    /// Angles in block `b` (at most [`LANES`]).
    #[inline(always)]
    fn block_len(&self, b: usize) -> usize {
        (self.gamma_rad.len() - b * LANES).min(LANES)
    }
}

/// The depth-only terms for a list of dive depths, built by
/// [`Ecm::depth_terms`] and usable with that model only.
#[derive(Debug, Clone)]
pub struct DepthTerms<'m> {
    ecm: &'m Ecm,
    depth_m: Vec<f64>,
    /// The descent's ballast terms at each depth.
    descent: Vec<BallastTerms>,
    /// The ascent's, at the surface (the same for every depth).
    ascent: BallastTerms,
    /// The cycle's shared checks and oil cost at each depth.
    cycle: Vec<CycleDepth>,
}

impl DepthTerms<'_> {
    /// The dive depths, m, in the order given.
    pub fn depth_m(&self) -> &[f64] {
        &self.depth_m
    }
}

/// What a phase's ballast takes from the depth where it is set.
#[derive(Debug, Clone, Copy)]
struct BallastTerms {
    /// Density there, kg/m^3.
    rho_kg_per_m3: f64,
    /// Whether the density model answers there.
    rho_ok: bool,
    /// Buoyant mass rho (V_hull - k_vh z), kg.
    buoyant_kg: f64,
}

/// Where a block of [`Ecm::evaluate_phase_grid`] lies: lane `i` is the
/// point (`depth`, `speed`, `first_gamma + i`) for `i < len`; the lanes
/// past `len` repeat the last point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseBlockAt {
    /// Index of the depth in the [`DepthTerms`].
    pub depth: usize,
    /// Index of the speed.
    pub speed: usize,
    /// Index of the first angle in the [`AngleTerms`].
    pub first_gamma: usize,
    /// Lanes that hold points.
    pub len: usize,
}

/// How a [`CycleGrid`] pairs its descents with its ascents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pairing {
    /// Descent option k with ascent option k (both phases' speed and angle
    /// lists of the same lengths): the points are depth x speed x |gamma|,
    /// index `(depth * n_speed + speed) * n_gamma + gamma`.
    Matched,
    /// Every descent option with every ascent option: the points are
    /// depth x descent speed x descent |gamma| x ascent speed x ascent
    /// |gamma|, index `(((depth * n_vd + vd) * n_gd + gd) * n_va + va) *
    /// n_ga + ga`. Each phase is solved once per option and depth and
    /// shared by every cycle it is part of.
    Cross,
}

/// A tensor grid of cycles: dive depths x descent options x ascent
/// options (an option is a speed and an |gamma|), under one vertical
/// current and one set of surface times.
#[derive(Debug, Clone, Copy)]
pub struct CycleGrid<'a> {
    /// The dive depths.
    pub depths: &'a DepthTerms<'a>,
    /// Descent speeds V_r, m/s.
    pub descent_speed_mps: &'a [f64],
    /// Descent angles (built for [`Phase::Descent`]).
    pub descent_angles: &'a AngleTerms<'a>,
    /// Ascent speeds V_r, m/s.
    pub ascent_speed_mps: &'a [f64],
    /// Ascent angles (built for [`Phase::Ascent`]).
    pub ascent_angles: &'a AngleTerms<'a>,
    /// How descents and ascents are paired.
    pub pairing: Pairing,
    /// Vertical current V_f3, m/s, positive down.
    pub current_down_mps: f64,
    /// Surface time per cycle t_add, s.
    pub t_add_s: f64,
    /// Communication time per cycle t_com, s.
    pub t_com_s: f64,
}

impl CycleGrid<'_> {
    /// Points per depth.
    fn per_depth(&self) -> usize {
        let d = self.descent_speed_mps.len() * self.descent_angles.gamma_rad.len();
        match self.pairing {
            Pairing::Matched => d,
            Pairing::Cross => d * self.ascent_speed_mps.len() * self.ascent_angles.gamma_rad.len(),
        }
    }

    /// Number of cycles in the grid.
    pub fn len(&self) -> usize {
        self.depths.depth_m.len() * self.per_depth()
    }

    /// Whether the grid has no cycles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The setting and conditions of cycle `index` (see [`Pairing`] for
    /// the order), as [`Ecm::evaluate`] takes them. Panics past the end.
    pub fn point(&self, index: usize) -> (CycleSetting, CycleConditions) {
        assert!(index < self.len(), "cycle {index} is past the grid's end");
        let (vd, gd) = (self.descent_speed_mps, &self.descent_angles.gamma_rad);
        let (va, ga) = (self.ascent_speed_mps, &self.ascent_angles.gamma_rad);
        let k = index / self.per_depth();
        let rest = index % self.per_depth();
        let (d, a) = match self.pairing {
            Pairing::Matched => {
                let (s, g) = (rest / gd.len(), rest % gd.len());
                ((vd[s], gd[g]), (va[s], ga[g]))
            }
            Pairing::Cross => {
                let n_a = va.len() * ga.len();
                let (di, ai) = (rest / n_a, rest % n_a);
                (
                    (vd[di / gd.len()], gd[di % gd.len()]),
                    (va[ai / ga.len()], ga[ai % ga.len()]),
                )
            }
        };
        let set = |(speed_mps, gamma_rad): (f64, f64)| PhaseSetting {
            speed_mps,
            gamma_rad,
        };
        (
            CycleSetting {
                descent: set(d),
                ascent: set(a),
                depth_m: self.depths.depth_m[k],
            },
            CycleConditions {
                current_down_mps: self.current_down_mps,
                t_add_s: self.t_add_s,
                t_com_s: self.t_com_s,
            },
        )
    }
}

impl Ecm {
    /// The |gamma|-only terms of `phase` for the angles `gamma_rad`
    /// (|gamma|, rad), computed once for every grid that uses them.
    pub fn angle_terms(&self, phase: Phase, gamma_rad: &[f64]) -> AngleTerms<'_> {
        let descent = phase == Phase::Descent;
        let n = gamma_rad.len();
        let (mut blocks, mut vector) = (Vec::new(), Vec::new());
        for start in (0..n).step_by(LANES) {
            let len = (n - start).min(LANES);
            let g: Lanes = std::array::from_fn(|i| gamma_rad[start + i.min(len - 1)]);
            // Not `<=` on a NaN: NaN angles go the scalar way.
            vector.push(g.iter().all(|g| g.abs() <= FRAC_PI_2));
            blocks.push(self.angle_lanes(descent, &g));
        }
        AngleTerms {
            ecm: self,
            phase,
            gamma_rad: gamma_rad.to_vec(),
            blocks,
            vector,
        }
    }

    /// The depth-only terms for the dive depths `depth_m` (m).
    pub fn depth_terms(&self, depth_m: &[f64]) -> DepthTerms<'_> {
        let ballast = |z: &Lanes| {
            let (rho, ok) = self.density_lanes(z);
            let buoyant = self.buoyant_lanes(&rho, z);
            (rho, ok, buoyant)
        };
        let mut descent = Vec::with_capacity(depth_m.len());
        for chunk in depth_m.chunks(LANES) {
            let z: Lanes = std::array::from_fn(|i| chunk[i.min(chunk.len() - 1)]);
            let (rho, ok, buoyant) = ballast(&z);
            descent.extend((0..chunk.len()).map(|i| BallastTerms {
                rho_kg_per_m3: rho[i],
                rho_ok: ok[i],
                buoyant_kg: buoyant[i],
            }));
        }
        let (rho, ok, buoyant) = ballast(&[0.0; LANES]);
        DepthTerms {
            ecm: self,
            depth_m: depth_m.to_vec(),
            descent,
            ascent: BallastTerms {
                rho_kg_per_m3: rho[0],
                rho_ok: ok[0],
                buoyant_kg: buoyant[0],
            },
            cycle: depth_m.iter().map(|&z| self.cycle_depth_terms(z)).collect(),
        }
    }

    /// One phase over the grid depths x `speed_mps` (V_r, m/s) x the angles
    /// of `angles`, under the vertical current `current_down_mps` (m/s,
    /// positive down): `f(at, &block)` for each block of [`LANES`] angles
    /// at one depth and speed, depths slowest, angles fastest. Each lane
    /// is [`Ecm::phase_terms`] bit for bit, with the phase's own limits
    /// only (as [`Ecm::evaluate_phase_lanes`]). Panics if the terms were
    /// built by another model.
    pub fn evaluate_phase_grid<F: FnMut(PhaseBlockAt, &PhaseLanes)>(
        &self,
        angles: &AngleTerms<'_>,
        speed_mps: &[f64],
        depths: &DepthTerms<'_>,
        current_down_mps: f64,
        mut f: F,
    ) {
        self.check_terms(angles, depths);
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe { self.phase_grid_avx2(angles, speed_mps, depths, current_down_mps, &mut f) };
            return;
        }
        self.phase_grid_run(angles, speed_mps, depths, current_down_mps, &mut f);
    }

    /// The cycles of `grid` at the depths `depth_range` (indices into
    /// `grid.depths`): `f(first_index, &block)` for each block of
    /// [`LANES`] consecutive cycles (see [`Pairing`] for the order; blocks
    /// never straddle an ascent speed, or a descent speed when matched).
    /// Every value is [`Ecm::evaluate`]'s for [`CycleGrid::point`] bit for
    /// bit (`None` is NaN). Splitting the depths lets threads share a grid.
    /// Panics if the terms were built by another model or for the wrong
    /// phase, if matched lists differ in length, or past the last depth.
    pub fn evaluate_cycle_grid<F: FnMut(usize, &CycleLanes)>(
        &self,
        grid: &CycleGrid<'_>,
        depth_range: Range<usize>,
        mut f: F,
    ) {
        self.check_terms(grid.descent_angles, grid.depths);
        self.check_terms(grid.ascent_angles, grid.depths);
        assert!(
            grid.descent_angles.phase == Phase::Descent
                && grid.ascent_angles.phase == Phase::Ascent,
            "the descent and ascent angle terms are for the other phase"
        );
        if grid.pairing == Pairing::Matched {
            assert!(
                grid.descent_speed_mps.len() == grid.ascent_speed_mps.len()
                    && grid.descent_angles.gamma_rad.len() == grid.ascent_angles.gamma_rad.len(),
                "a matched grid needs speed and angle lists of the same lengths in both phases"
            );
        }
        assert!(
            depth_range.end <= grid.depths.depth_m.len(),
            "depth range {depth_range:?} is past the grid's depths"
        );
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe { self.cycle_grid_avx2(grid, depth_range, &mut f) };
            return;
        }
        self.cycle_grid_run(grid, depth_range, &mut f);
    }

    fn check_terms(&self, angles: &AngleTerms<'_>, depths: &DepthTerms<'_>) {
        assert!(
            std::ptr::eq(angles.ecm, self) && std::ptr::eq(depths.ecm, self),
            "grid terms built by another model"
        );
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn phase_grid_avx2<F: FnMut(PhaseBlockAt, &PhaseLanes)>(
        &self,
        angles: &AngleTerms<'_>,
        speed_mps: &[f64],
        depths: &DepthTerms<'_>,
        current_down_mps: f64,
        f: &mut F,
    ) {
        self.phase_grid_run(angles, speed_mps, depths, current_down_mps, f);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn cycle_grid_avx2<F: FnMut(usize, &CycleLanes)>(
        &self,
        grid: &CycleGrid<'_>,
        depth_range: Range<usize>,
        f: &mut F,
    ) {
        self.cycle_grid_run(grid, depth_range, f);
    }

    #[inline(always)]
    fn phase_grid_run<F: FnMut(PhaseBlockAt, &PhaseLanes)>(
        &self,
        angles: &AngleTerms<'_>,
        speed_mps: &[f64],
        depths: &DepthTerms<'_>,
        current_down_mps: f64,
        f: &mut F,
    ) {
        let mut out = PhaseLanes::default();
        for depth in 0..depths.depth_m.len() {
            for (speed, &v) in speed_mps.iter().enumerate() {
                for b in 0..angles.blocks.len() {
                    self.grid_phase(angles, b, v, depths, depth, current_down_mps, &mut out);
                    let at = PhaseBlockAt {
                        depth,
                        speed,
                        first_gamma: b * LANES,
                        len: angles.block_len(b),
                    };
                    f(at, &out);
                }
            }
        }
    }

    /// Block `b` of `angles` at speed `v` and depth `depth` of `depths`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn grid_phase(
        &self,
        angles: &AngleTerms<'_>,
        b: usize,
        v: f64,
        depths: &DepthTerms<'_>,
        depth: usize,
        current_down_mps: f64,
        out: &mut PhaseLanes,
    ) {
        let z = depths.depth_m[depth];
        if angles.vector[b] {
            let ballast = match angles.phase {
                Phase::Descent => depths.descent[depth],
                Phase::Ascent => depths.ascent,
            };
            self.phase_rest(
                angles.phase == Phase::Descent,
                &angles.blocks[b],
                &[v; LANES],
                &[z; LANES],
                &[current_down_mps; LANES],
                &[ballast.rho_kg_per_m3; LANES],
                &[ballast.rho_ok; LANES],
                &[ballast.buoyant_kg; LANES],
                out,
            );
        } else {
            let len = angles.block_len(b);
            for i in 0..LANES {
                let set = PhaseSetting {
                    speed_mps: v,
                    gamma_rad: angles.gamma_rad[b * LANES + i.min(len - 1)],
                };
                let t = self.phase_terms(angles.phase, &set, z, current_down_mps);
                self.put_phase(out, i, &t.glide, &set, z);
            }
        }
    }

    #[inline(always)]
    fn cycle_grid_run<F: FnMut(usize, &CycleLanes)>(
        &self,
        grid: &CycleGrid<'_>,
        depth_range: Range<usize>,
        f: &mut F,
    ) {
        let (da, aa) = (grid.descent_angles, grid.ascent_angles);
        let (vd, va) = (grid.descent_speed_mps, grid.ascent_speed_mps);
        let (t_add, t_com) = ([grid.t_add_s; LANES], [grid.t_com_s; LANES]);
        let w = grid.current_down_mps;
        let mut out = CycleLanes::default();
        // Cross pairing: every ascent block of one depth, shared by all its descents.
        let mut ascents = Vec::new();
        let mut descent = PhaseLanes::default();
        for k in depth_range {
            let z = [grid.depths.depth_m[k]; LANES];
            let cycle = CycleDepthLanes::splat(grid.depths.cycle[k]);
            let first_of_depth = k * grid.per_depth();
            match grid.pairing {
                Pairing::Matched => {
                    let n_g = da.gamma_rad.len();
                    for s in 0..vd.len() {
                        for b in 0..da.blocks.len() {
                            self.grid_phase(da, b, vd[s], grid.depths, k, w, &mut out.descent);
                            self.grid_phase(aa, b, va[s], grid.depths, k, w, &mut out.ascent);
                            self.finish_rest(&z, &cycle, &t_add, &t_com, &mut out);
                            out.len = da.block_len(b);
                            f(first_of_depth + s * n_g + b * LANES, &out);
                        }
                    }
                }
                Pairing::Cross => {
                    ascents.clear();
                    for &v in va {
                        for b in 0..aa.blocks.len() {
                            let mut p = PhaseLanes::default();
                            self.grid_phase(aa, b, v, grid.depths, k, w, &mut p);
                            ascents.push(p);
                        }
                    }
                    let n_a = va.len() * aa.gamma_rad.len();
                    let mut first = first_of_depth;
                    for &v in vd {
                        for b in 0..da.blocks.len() {
                            self.grid_phase(da, b, v, grid.depths, k, w, &mut descent);
                            for i in 0..da.block_len(b) {
                                let d = lane(&descent, i);
                                for (j, asc) in ascents.iter().enumerate() {
                                    out.descent = d;
                                    out.ascent = *asc;
                                    self.finish_rest(&z, &cycle, &t_add, &t_com, &mut out);
                                    let (s, ab) = (j / aa.blocks.len(), j % aa.blocks.len());
                                    out.len = aa.block_len(ab);
                                    f(first + s * aa.gamma_rad.len() + ab * LANES, &out);
                                }
                                first += n_a;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The terms of one phase that depend on |gamma| alone, for a block of
/// angles: the first half of `GlideModel::phase`, up to the products that
/// need the speed or the depth. Built once per angle on a grid.
#[derive(Debug, Clone, Copy, Default)]
struct AngleLanes {
    /// Signed gamma, rad.
    gamma: Lanes,
    sin_g: Lanes,
    cos_g: Lanes,
    /// Whether Eq. 63 has a root (a steady glide exists at this angle).
    has_alpha: [bool; LANES],
    /// Attack angle, rad (meaningless where `has_alpha` is false).
    alpha: Lanes,
    sin_a: Lanes,
    cos_a: Lanes,
    /// sin and cos of the pitch theta = alpha + gamma.
    sin_t: Lanes,
    cos_t: Lanes,
    /// Eq. 66's angle factor -sin(g) (K_D0 + K_D a^2) + cos(g) (K_L0 + K_L a), kg/m.
    lift_drag: Lanes,
    /// Eq. 72's hydrodynamic moment factor K_M0 + K_M a, kg.
    moment: Lanes,
    /// m_s g (r_s1 cos(theta) + r_s3 sin(theta)), N m.
    stationary: Lanes,
    /// r_p sin(theta), m.
    eccentric: Lanes,
    /// Pitch motor power P_p(|gamma|), W.
    pitch_power_w: Lanes,
}

/// What a cycle's shared checks take from its dive depth alone.
#[derive(Debug, Clone, Copy, Default)]
struct CycleDepth {
    /// Depth, rating and pump-flow bits of [`Limit`].
    violations: u32,
    /// Whether the pump's flow line is positive there.
    pump_ok: bool,
    /// P_pump(z) / q_pump(z) + P_v / q_v, J/m^3 (meaningless without `pump_ok`).
    oil_cost_j_per_m3: f64,
}

/// [`CycleDepth`] for each lane of a block.
#[derive(Debug, Clone, Copy, Default)]
struct CycleDepthLanes {
    violations: [u32; LANES],
    pump_ok: [bool; LANES],
    oil_cost_j_per_m3: Lanes,
}

impl CycleDepthLanes {
    /// The same depth in every lane.
    #[inline(always)]
    fn splat(d: CycleDepth) -> Self {
        Self {
            violations: [d.violations; LANES],
            pump_ok: [d.pump_ok; LANES],
            oil_cost_j_per_m3: [d.oil_cost_j_per_m3; LANES],
        }
    }
}

/// The grid's kernels: the arithmetic of the block evaluator's
/// `phase_lanes` and `finish_lanes`, split where a grid shares terms. The
/// block evaluator keeps its own fused loops (for distinct points, storing
/// the angle terms between loops measured 13% slower); both are tested bit
/// for bit against the scalar model.
impl Ecm {
    /// The buoyant mass rho (V_hull - k_vh z) of each lane, kg (Eq. 67's
    /// depth term, as `buoyant_mass_kg`).
    #[inline(always)]
    fn buoyant_lanes(&self, rho: &Lanes, z_ballast: &Lanes) -> Lanes {
        let gm = &self.glide;
        std::array::from_fn(|i| rho[i] * (gm.hull_volume_m3 - gm.k_vh * z_ballast[i]))
    }

    /// The terms of a block of one phase that depend on |gamma| alone (the
    /// first half of `GlideModel::phase`).
    #[inline(always)]
    fn angle_lanes(&self, descent: bool, g_abs: &Lanes) -> AngleLanes {
        let gm = &self.glide;
        let mut gamma = [0.0; LANES];
        for i in 0..LANES {
            gamma[i] = pick(descent, -g_abs[i], g_abs[i]);
        }
        let (sin_g, cos_g) = sin_cos_lanes(&gamma);
        let mut alpha = [0.0; LANES];
        let mut has_alpha = [false; LANES];
        for i in 0..LANES {
            // Eq. 63 as in `GlideModel::attack_angle_from`.
            let cot = cos_g[i] / sin_g[i];
            let bb = gm.k_d0 * cot + gm.k_l0;
            let disc = 1.0 - gm.disc_factor * cot * bb;
            has_alpha[i] = (sin_g[i] != 0.0) & (cos_g[i] > 0.0) & (disc >= 0.0);
            alpha[i] = -2.0 * bb / (gm.k_l * (1.0 + disc.sqrt()));
        }
        let (sin_a, cos_a) = sin_cos_lanes(&alpha);
        let mut a = AngleLanes {
            gamma,
            sin_g,
            cos_g,
            has_alpha,
            alpha,
            sin_a,
            cos_a,
            ..AngleLanes::default()
        };
        for i in 0..LANES {
            let (al, sg, cg) = (alpha[i], sin_g[i], cos_g[i]);
            a.lift_drag[i] = -sg * (gm.k_d0 + gm.k_d * al * al) + cg * (gm.k_l0 + gm.k_l * al);
            a.sin_t[i] = sin_a[i] * cg + cos_a[i] * sg;
            a.cos_t[i] = cos_a[i] * cg - sin_a[i] * sg;
            a.moment[i] = gm.k_m0 + gm.k_m * al;
            a.stationary[i] = gm.m_s * gm.g * (gm.r_s1 * a.cos_t[i] + gm.r_s3 * a.sin_t[i]);
            a.eccentric[i] = gm.r_p * a.sin_t[i];
            a.pitch_power_w[i] = self.pitch_motor_power_w(g_abs[i].abs());
        }
        a
    }

    /// The rest of one phase of a block from its angle terms `a`: what
    /// depends on the speed and the depth (the ballast depth's density
    /// `rho` and buoyant mass `buoyant`). Short loops of plain arithmetic,
    /// each one a few vector instructions.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn phase_rest(
        &self,
        descent: bool,
        a: &AngleLanes,
        v: &Lanes,
        z: &Lanes,
        w_c: &Lanes,
        rho: &Lanes,
        rho_ok: &[bool; LANES],
        buoyant: &Lanes,
        o: &mut PhaseLanes,
    ) {
        let gm = &self.glide;
        let (sin_g, cos_g, alpha) = (&a.sin_g, &a.cos_g, &a.alpha);
        let mut steady = [false; LANES];
        let mut m_b = [0.0; LANES];
        let mut r_p1 = [0.0; LANES];
        for i in 0..LANES {
            o.speed_mps[i] = v[i];
            o.gamma_rad[i] = a.gamma[i];
            o.vertical_speed_mps[i] = if descent {
                -v[i] * sin_g[i] + w_c[i]
            } else {
                v[i] * sin_g[i] - w_c[i]
            };
            o.horizontal_speed_mps[i] = v[i] * cos_g[i];
            steady[i] = a.has_alpha[i] & rho_ok[i];
            let v2 = v[i] * v[i];
            // Eq. 66's product in the scalar model's order: the angle
            // factor times v^2, then 1/g.
            let dm = a.lift_drag[i] * v2 * gm.inv_g;
            m_b[i] = dm + buoyant[i] - gm.hull_mass;
            let cos_t = a.cos_t[i];
            let t_dl2 = v2 * a.moment[i];
            let (u_r, w_r) = (v[i] * a.cos_a[i], v[i] * a.sin_a[i]);
            // Eq. 72, as in `GlideModel::phase`.
            r_p1[i] = ((t_dl2 - a.stationary[i] - m_b[i] * gm.g * gm.r_b1 * cos_t
                + gm.lambda33_minus_11 * u_r * w_r)
                * gm.inv_mp_g
                - a.eccentric[i])
                / cos_t;
        }
        let solved = SolvedLanes {
            gamma: &a.gamma,
            alpha,
            has_alpha: &a.has_alpha,
            steady: &steady,
            m_b: &m_b,
            r_p1: &r_p1,
        };
        self.phase_tail(v, z, rho, rho_ok, &solved, |i| a.pitch_power_w[i], o);
    }

    /// What the cycle's shared checks take from the dive depth `z` alone.
    #[inline(always)]
    fn cycle_depth_terms(&self, z: f64) -> CycleDepth {
        let positive = z > 0.0;
        let flag = |c: bool, l: Limit| u32::from(c) << l as u32;
        let q = self.pump_flow_m3_per_s(z);
        let pump_ok = q > 0.0;
        CycleDepth {
            violations: flag(!positive, Limit::Depth)
                | flag(positive & (z > self.dive_depth_limit_m), Limit::DepthRating)
                | flag(!pump_ok, Limit::PumpFlow),
            pump_ok,
            oil_cost_j_per_m3: self.pump_power_w(z) / q + self.valve_cost_j_per_m3,
        }
    }

    /// The cycle's sums and its oil-volume checks, from the depth terms.
    #[inline(always)]
    fn finish_rest(
        &self,
        z: &Lanes,
        depth: &CycleDepthLanes,
        t_add: &Lanes,
        t_com: &Lanes,
        out: &mut CycleLanes,
    ) {
        let nan = f64::NAN;
        for i in 0..LANES {
            out.depth_m[i] = z[i];
            let flag = |c: bool, l: Limit| u32::from(c) << l as u32;
            let pump_ok = depth.pump_ok[i];
            let (d, a) = (&mut out.descent, &mut out.ascent);
            d.violations[i] |= depth.violations[i];
            // NaN (no oil) compares false: no oil-volume violation, as `None`.
            d.violations[i] |= flag(d.oil_m3[i] > self.oil_max_m3, Limit::OilVolume);
            a.violations[i] |= flag(a.oil_m3[i] > self.oil_max_m3, Limit::OilVolume);
            let nav = d.time_s[i] + a.time_s[i];
            out.navigation_s[i] = nav;
            out.cycle_s[i] = nav + t_add[i];
            let oil = d.oil_m3[i] + a.oil_m3[i];
            out.oil_volume_m3[i] = oil;
            let have = pump_ok
                & !oil.is_nan()
                & !nav.is_nan()
                & !d.pitch_j[i].is_nan()
                & !a.pitch_j[i].is_nan();
            let buoyancy = oil * depth.oil_cost_j_per_m3[i];
            let pitch = d.pitch_j[i] + a.pitch_j[i];
            let control = (nav + t_add[i]) * self.control_w;
            let sensors = d.sensors_j[i] + a.sensors_j[i];
            let comms = t_com[i] * self.comms_w;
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

/// Lane `i` of a phase's block in every lane.
#[inline(always)]
fn lane(p: &PhaseLanes, i: usize) -> PhaseLanes {
    let s = |x: &Lanes| [x[i]; LANES];
    PhaseLanes {
        speed_mps: s(&p.speed_mps),
        gamma_rad: s(&p.gamma_rad),
        vertical_speed_mps: s(&p.vertical_speed_mps),
        horizontal_speed_mps: s(&p.horizontal_speed_mps),
        alpha_rad: s(&p.alpha_rad),
        pitch_rad: s(&p.pitch_rad),
        ballast_kg: s(&p.ballast_kg),
        density_kg_per_m3: s(&p.density_kg_per_m3),
        r_p1_m: s(&p.r_p1_m),
        time_s: s(&p.time_s),
        oil_m3: s(&p.oil_m3),
        pitch_j: s(&p.pitch_j),
        sensors_j: s(&p.sensors_j),
        violations: [p.violations[i]; LANES],
    }
}

#[cfg(test)]
mod tests;

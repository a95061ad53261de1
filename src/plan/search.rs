//! The per-leg search: a coarse grid over the phases (using the separable
//! structure of the cycle energy) finds the feasible region and starting
//! points; Nelder-Mead ([`super::simplex`], argmin's steps) refines from
//! the best few on the exact leg cost. Deterministic: no randomness, fixed
//! order everywhere.

use argmin::core::{CostFunction, Error as ArgminError};
use rayon::prelude::*;

use crate::model::{
    AngleTerms, BrokenLimits, CycleConditions, CycleModel, CycleSetting, DiveFlight, Ecm, Limit,
    Phase, PhaseFlight, PhaseSetting,
};

use super::leg::{Leg, LegFlight, LegInfeasibility, describe_position, fly_leg, leg_cycles};
pub use super::simplex::SimplexPoint;

/// The box the search stays in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchBounds {
    /// Speed through the water V_r, m/s (min, max).
    pub speed_mps: (f64, f64),
    /// |gamma|, rad (min, max).
    pub gamma_rad: (f64, f64),
    /// Dive depth, m (min, max); the max is already capped for the leg.
    pub depth_m: (f64, f64),
}

impl SearchBounds {
    /// The box from ranges in interface units (m/s, degrees, m), each
    /// checked as a mission's `bounds` are: finite, min <= max, strictly
    /// inside (0, 10) m/s, (0, 90) degrees and (0, 12000) m. The error's
    /// path is `bounds.speed_mps`, `bounds.gamma_deg` or `bounds.depth_m`.
    pub fn from_ranges(
        speed_mps: [f64; 2],
        gamma_deg: [f64; 2],
        depth_m: [f64; 2],
    ) -> Result<Self, crate::model::ModelError> {
        let check = |p: &str, r: [f64; 2], lo: f64, hi: f64| {
            let message = if !(r[0].is_finite() && r[1].is_finite()) {
                "bounds must be finite numbers".to_string()
            } else if r[0] > r[1] {
                format!("inverted bounds [{}, {}]: min above max", r[0], r[1])
            } else if r[0] <= lo || r[1] >= hi {
                format!(
                    "must lie strictly between {lo} and {hi}, got [{}, {}]",
                    r[0], r[1]
                )
            } else {
                return Ok((r[0], r[1]));
            };
            Err(crate::model::ModelError::InvalidParameter {
                path: p.into(),
                message,
            })
        };
        let speed_mps = check("bounds.speed_mps", speed_mps, 0.0, 10.0)?;
        let (g0, g1) = check("bounds.gamma_deg", gamma_deg, 0.0, 90.0)?;
        let depth_m = check("bounds.depth_m", depth_m, 0.0, 12_000.0)?;
        Ok(Self {
            speed_mps,
            gamma_rad: (g0.to_radians(), g1.to_radians()),
            depth_m,
        })
    }
}

/// Settings of the search (not of the problem).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchSettings {
    /// Grid levels in speed.
    pub grid_speed: usize,
    /// Grid levels in |gamma|.
    pub grid_gamma: usize,
    /// Grid levels in depth.
    pub grid_depth: usize,
    /// How many of the best grid points Nelder-Mead starts from.
    pub starts: usize,
    /// Nelder-Mead iterations per round.
    pub max_iters: u64,
    /// Nelder-Mead rounds (each restarts from the best with a smaller simplex).
    pub rounds: usize,
}

impl Default for SearchSettings {
    fn default() -> Self {
        Self {
            grid_speed: 16,
            grid_gamma: 16,
            grid_depth: 12,
            starts: 2,
            max_iters: 200,
            rounds: 2,
        }
    }
}

/// One leg's optimisation problem: minimise energy + `time_weight_w` x time.
pub struct LegProblem<'a, M: CycleModel + ?Sized> {
    /// The cycle model.
    pub model: &'a M,
    /// The leg.
    pub leg: &'a Leg,
    /// Surface times and vertical current.
    pub cond: CycleConditions,
    /// The search box.
    pub bounds: SearchBounds,
    /// One speed and |gamma| for both phases.
    pub symmetric: bool,
    /// Price of time, W (J per s); 0 minimises energy alone.
    pub time_weight_w: f64,
}

// By hand: a derive would ask `M: Clone`, but only the reference is copied.
impl<M: CycleModel + ?Sized> Clone for LegProblem<'_, M> {
    fn clone(&self) -> Self {
        Self {
            model: self.model,
            leg: self.leg,
            cond: self.cond,
            bounds: self.bounds,
            symmetric: self.symmetric,
            time_weight_w: self.time_weight_w,
        }
    }
}

/// Infeasible points cost at least this, so every feasible point beats them.
const PENALTY: f64 = 1e15;

impl<M: CycleModel + ?Sized> LegProblem<'_, M> {
    /// Number of decision variables: 3 symmetric, 5 otherwise.
    pub fn dims(&self) -> usize {
        if self.symmetric { 3 } else { 5 }
    }

    /// The setting at normalised coordinates `x` in [0, 1]^dims.
    pub fn setting(&self, x: &[f64]) -> CycleSetting {
        let b = &self.bounds;
        let lerp = |r: (f64, f64), t: f64| r.0 + t * (r.1 - r.0);
        let d = PhaseSetting {
            speed_mps: lerp(b.speed_mps, x[0]),
            gamma_rad: lerp(b.gamma_rad, x[1]),
        };
        let (a, z) = if self.symmetric {
            (d, x[2])
        } else {
            (
                PhaseSetting {
                    speed_mps: lerp(b.speed_mps, x[2]),
                    gamma_rad: lerp(b.gamma_rad, x[3]),
                },
                x[4],
            )
        };
        CycleSetting {
            descent: d,
            ascent: a,
            depth_m: lerp(b.depth_m, z),
        }
    }

    /// Normalised coordinates of a setting.
    pub fn coords(&self, s: &CycleSetting) -> Vec<f64> {
        let b = &self.bounds;
        let inv = |r: (f64, f64), v: f64| {
            if r.1 > r.0 {
                (v - r.0) / (r.1 - r.0)
            } else {
                0.0
            }
        };
        let mut x = vec![
            inv(b.speed_mps, s.descent.speed_mps),
            inv(b.gamma_rad, s.descent.gamma_rad),
        ];
        if !self.symmetric {
            x.push(inv(b.speed_mps, s.ascent.speed_mps));
            x.push(inv(b.gamma_rad, s.ascent.gamma_rad));
        }
        x.push(inv(b.depth_m, s.depth_m));
        x
    }

    /// The objective of a flight, J.
    pub fn objective(&self, f: &LegFlight) -> f64 {
        f.energy_j.total + self.time_weight_w * f.time_s
    }

    /// Flies the leg at a setting.
    pub fn fly(&self, s: &CycleSetting) -> Result<LegFlight, LegInfeasibility> {
        fly_leg(self.model, self.leg, s, &self.cond)
    }

    /// A penalty that grows with how far a setting is from feasible, so the
    /// simplex is pushed back toward the feasible region: from the limits
    /// the cycle breaks, or, when the cycle itself is feasible, from the
    /// leg's own reason `crab`.
    fn penalty(&self, broken: Option<&BrokenLimits>, crab: Option<&LegInfeasibility>) -> f64 {
        let excess = match (broken, crab) {
            (Some(b), _) => b
                .descent
                .as_slice()
                .iter()
                .chain(b.ascent.as_slice())
                .map(|v| {
                    let scale = match v.limit {
                        Limit::Ballast => 0.1,
                        Limit::RP1Min | Limit::RP1Max => 0.01,
                        Limit::SteadyGlide | Limit::Attack => 1.0,
                        Limit::DepthRating => 10.0,
                        _ => 0.01,
                    };
                    ((v.value - v.bound).abs() / scale).min(1e6)
                })
                .sum::<f64>(),
            (
                None,
                Some(LegInfeasibility::CrossCurrent {
                    cross_mps,
                    horizontal_mps,
                    ..
                }),
            ) => (cross_mps - horizontal_mps) / 0.01,
            (None, Some(LegInfeasibility::HeadCurrent { ground_mps, .. })) => -ground_mps / 0.01,
            // A leg's reason that is the cycle's own carries its limits.
            (None, Some(LegInfeasibility::Cycle(v))) => {
                let (d, a) = &**v;
                return self.penalty(
                    Some(&BrokenLimits {
                        descent: *d,
                        ascent: *a,
                    }),
                    None,
                );
            }
            (None, Some(LegInfeasibility::Envelope(vs))) => vs
                .iter()
                .map(|v| ((v.value - v.bound).abs() / v.limit.scale()).min(1e6))
                .sum::<f64>(),
            (None, None) => 0.0,
        };
        PENALTY * (1.0 + excess.clamp(0.0, 1e9))
    }
}

impl<M: CycleModel + ?Sized> CostFunction for LegProblem<'_, M> {
    type Param = SimplexPoint;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        let out: f64 = x.iter().map(|v| (-v).max(v - 1.0).max(0.0)).sum();
        if out > 0.0 {
            return Ok(PENALTY * (10.0 + out));
        }
        let s = self.setting(x);
        // The cycle cost without the full record; its limits when broken.
        let c = match self.model.cycle_cost(&s, &self.cond) {
            Ok(c) => c,
            Err(broken) => return Ok(self.penalty(Some(&broken), None)),
        };
        let (t1, t2) = (c.descent_s, c.ascent_s);
        let envelope = &self.model.ecm().vehicle().envelope;
        if !envelope.is_empty() {
            let dive = DiveFlight::of_cost(self.model.ecm().glide(), &c, &s, self.cond.t_add_s);
            let mut excess = 0.0;
            envelope.each_violation(&dive, &mut |v| {
                excess += ((v.value - v.bound).abs() / v.limit.scale()).min(1e6);
            });
            if excess > 0.0 {
                return Ok(PENALTY * (1.0 + excess.clamp(0.0, 1e9)));
            }
        }
        let u = c.horizontal_speed_mps;
        Ok(
            match leg_cycles(self.leg, u, s.depth_m, t1, t2, self.cond.t_add_s) {
                Ok(n) => n * (c.total_j + self.time_weight_w * (t1 + t2 + self.cond.t_add_s)),
                Err(err) => self.penalty(None, Some(&err)),
            },
        )
    }
}

/// The result of one leg's search.
#[derive(Debug, Clone, PartialEq)]
pub struct LegSearch {
    /// The best feasible flight, or why there is none.
    pub best: Result<LegFlight, String>,
    /// Nelder-Mead iterations the refinement used (grid excluded).
    pub refinements: usize,
}

fn levels(r: (f64, f64), n: usize) -> Vec<f64> {
    if n <= 1 || r.1 <= r.0 {
        return vec![0.5 * (r.0 + r.1)];
    }
    (0..n)
        .map(|i| r.0 + (r.1 - r.0) * i as f64 / (n - 1) as f64)
        .collect()
}

/// One phase option on the grid, with its separable energy terms.
#[derive(Clone, Copy)]
struct Opt {
    /// Energy (with the time price) that depends on this phase alone, J.
    cost: f64,
    /// Ground distance this phase covers, m (with the leg's mean current).
    dist: f64,
}

/// Minimises (A_i + B_j + c) / (D_i + D_j) over pairs by Dinkelbach's
/// method: exact on the grid, linear in the number of options.
fn best_pair(desc: &[Opt], asc: &[Opt], c: f64) -> Option<(usize, usize, f64)> {
    if desc.is_empty() || asc.is_empty() {
        return None;
    }
    let ratio =
        |i: usize, j: usize| (desc[i].cost + asc[j].cost + c) / (desc[i].dist + asc[j].dist);
    let argmin = |o: &[Opt], lam: f64| {
        let mut best = (0, f64::INFINITY);
        for (k, p) in o.iter().enumerate() {
            let v = p.cost - lam * p.dist;
            if v < best.1 {
                best = (k, v);
            }
        }
        best.0
    };
    let (mut i, mut j) = (0, 0);
    let mut lam = ratio(i, j);
    for _ in 0..50 {
        let (ni, nj) = (argmin(desc, lam), argmin(asc, lam));
        let nl = ratio(ni, nj);
        if !(nl < lam) {
            break;
        }
        (i, j, lam) = (ni, nj, nl);
    }
    Some((i, j, lam))
}

/// What one depth level of the grid found.
#[derive(Default)]
struct DepthPick {
    cand: Option<(f64, CycleSetting, LegFlight)>,
    err: Option<String>,
    fastest_u: f64,
    worst_cross: f64,
}

/// One phase option at one depth, with the terms that do not depend on
/// the current (the route planner's cost table shares them).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PhaseOption {
    /// The phase setting.
    pub setting: PhaseSetting,
    /// Oil, pitch and sensor energy of the phase, J (control power excluded).
    pub base_j: f64,
    /// Phase duration, s.
    pub time_s: f64,
    /// Horizontal speed through the water, m/s.
    pub u_mps: f64,
}

/// The phase options of one depth level, indexed by option id
/// (speed-major), `None` where the phase breaks a limit.
pub(crate) struct DepthOptions {
    /// Descent and ascent options.
    pub phases: [Vec<Option<PhaseOption>>; 2],
    /// Fastest horizontal speed of any feasible option, m/s.
    pub fastest_u_mps: f64,
}

/// The grid of phase settings a search level uses (speed-major).
pub(crate) fn option_grid(b: &SearchBounds, st: &SearchSettings) -> Vec<PhaseSetting> {
    let speeds = levels(b.speed_mps, st.grid_speed);
    let gammas = levels(b.gamma_rad, st.grid_gamma);
    speeds
        .iter()
        .flat_map(|&v| {
            gammas.iter().map(move |&g| PhaseSetting {
                speed_mps: v,
                gamma_rad: g,
            })
        })
        .collect()
}

/// The depth levels a search uses, m.
pub(crate) fn depth_levels(b: &SearchBounds, st: &SearchSettings) -> Vec<f64> {
    levels(b.depth_m, st.grid_depth)
}

/// One phase option's own energy terms (`Ecm::phase_terms` less the
/// glide); NaN where the model has `None`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OptionTerms {
    /// Within the phase's own limits (the cycle's checks aside).
    pub feasible: bool,
    /// Phase duration, s.
    pub time_s: f64,
    /// Oil moved for the phase, m^3.
    pub oil_m3: f64,
    /// Pitch motor energy, J.
    pub pitch_j: f64,
    /// Sensor energy, J.
    pub sensors_j: f64,
}

/// The terms of the phase of `angles` for every option of `speeds` x the
/// angles (speed-major), at depth `z` under the vertical current `w`:
/// `Ecm::phase_terms` through the grid evaluator (bit for bit the same
/// numbers, the angle terms shared by every speed and depth).
fn option_terms(
    ecm: &Ecm,
    speeds: &[f64],
    angles: &AngleTerms<'_>,
    z: f64,
    w: f64,
) -> Vec<OptionTerms> {
    let mut out = Vec::with_capacity(speeds.len() * angles.gamma_rad().len());
    let depth = ecm.depth_terms(&[z]);
    ecm.evaluate_phase_grid(angles, speeds, &depth, w, |at, p| {
        for i in 0..at.len {
            out.push(OptionTerms {
                feasible: p.violations[i] == 0,
                time_s: p.time_s[i],
                oil_m3: p.oil_m3[i],
                pitch_j: p.pitch_j[i],
                sensors_j: p.sensors_j[i],
            });
        }
    });
    out
}

/// The option grid of a search with what does not depend on the depth:
/// the speed levels and the descent's angle terms for the grid evaluator,
/// each option's horizontal speed and its ascent terms at 1 m (they scale
/// with depth, time and sampling being linear in it, so one table serves
/// every depth level).
pub(crate) struct OptionGrid<'m> {
    /// The phase settings (speed-major).
    pub settings: Vec<PhaseSetting>,
    /// The speed levels V_r, m/s.
    pub speeds_mps: Vec<f64>,
    /// The descent's terms at the |gamma| levels.
    pub descent: AngleTerms<'m>,
    /// V_r cos(|gamma|) of each option, m/s.
    pub u_mps: Vec<f64>,
    /// Ascent terms at 1 m of each option.
    pub ascent_1m: Vec<OptionTerms>,
}

impl<'m> OptionGrid<'m> {
    /// The grid of `b` and `st` under the vertical current `current_down_mps`.
    pub fn new(ecm: &'m Ecm, b: &SearchBounds, st: &SearchSettings, current_down_mps: f64) -> Self {
        let settings = option_grid(b, st);
        let speeds_mps = levels(b.speed_mps, st.grid_speed);
        let gammas = levels(b.gamma_rad, st.grid_gamma);
        let w = current_down_mps;
        let ascent = ecm.angle_terms(Phase::Ascent, &gammas);
        Self {
            u_mps: settings
                .iter()
                .map(|s| s.speed_mps * s.gamma_rad.cos())
                .collect(),
            ascent_1m: option_terms(ecm, &speeds_mps, &ascent, 1.0, w),
            descent: ecm.angle_terms(Phase::Descent, &gammas),
            settings,
            speeds_mps,
        }
    }
}

/// The phase options at depth `z`, or `None` where the pump cannot work.
pub(crate) fn depth_options(
    ecm: &Ecm,
    grid: &OptionGrid<'_>,
    z: f64,
    current_down_mps: f64,
) -> Option<DepthOptions> {
    let oil_cost = ecm.oil_cost_j_per_m3(z)?;
    let options = &grid.settings;
    let envelope = &ecm.vehicle().envelope;
    let in_envelope = |k: usize, s: &PhaseSetting, u: f64, time_s: f64| {
        if envelope.is_empty() {
            return true;
        }
        let sign = if k == 0 { -1.0 } else { 1.0 };
        let g = sign * s.gamma_rad;
        envelope.phase_ok(&PhaseFlight {
            speed_mps: s.speed_mps,
            gamma_abs_rad: s.gamma_rad.abs(),
            pitch_abs_rad: envelope
                .pitch_deg
                .and_then(|_| ecm.glide().attack_angle_rad(g))
                .map(|a| (g + a).abs()),
            horizontal_speed_mps: u,
            vertical_speed_mps: z / time_s,
        })
    };
    let descent = option_terms(ecm, &grid.speeds_mps, &grid.descent, z, current_down_mps);
    let mut fastest_u: f64 = 0.0;
    let mut phases: [Vec<Option<PhaseOption>>; 2] = [Vec::new(), Vec::new()];
    for (k, table) in phases.iter_mut().enumerate() {
        let (terms, scale) = if k == 0 {
            (&descent[..], 1.0)
        } else {
            (&grid.ascent_1m[..], z)
        };
        // Zipped slices have a known length: one allocation, no check per entry.
        table.extend(
            options
                .iter()
                .zip(terms)
                .zip(&grid.u_mps)
                .map(|((s, t), &u)| {
                    let known = !(t.time_s.is_nan()
                        || t.oil_m3.is_nan()
                        || t.pitch_j.is_nan()
                        || t.sensors_j.is_nan());
                    (t.feasible && known && in_envelope(k, s, u, t.time_s * scale)).then(|| {
                        fastest_u = fastest_u.max(u);
                        PhaseOption {
                            setting: *s,
                            base_j: oil_cost * t.oil_m3 + t.pitch_j + t.sensors_j * scale,
                            time_s: t.time_s * scale,
                            u_mps: u,
                        }
                    })
                }),
        );
    }
    Some(DepthOptions {
        phases,
        fastest_u_mps: fastest_u,
    })
}

/// Prices of time, W, a depth level of the grid tries in turn when its
/// best pair of phases dives longer than the envelope allows.
const ENVELOPE_TIME_PRICES_W: [f64; 8] = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 1e4];

/// What a pair of phase options is scored by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PairCost {
    /// Energy plus a price of time, W (the cost per option adds control power).
    Energy {
        /// Control unit power, W.
        control_w: f64,
        /// Price of time, W.
        price_w: f64,
    },
    /// Time alone.
    Time,
}

impl PairCost {
    #[inline]
    pub(crate) fn of(self, o: &PhaseOption) -> f64 {
        match self {
            PairCost::Energy { control_w, price_w } => o.base_j + (control_w + price_w) * o.time_s,
            PairCost::Time => o.time_s,
        }
    }
}

/// The best (descent id, ascent id, cost per metre of ground) at one depth
/// under an along-track `ca` and cross-track `cc` current (m/s), for the
/// per-cycle surface cost `c0`; options need `u > u_need` to hold the
/// track. Exact over the grid (Dinkelbach for free pairs).
pub(crate) fn best_option_pair(
    o: &DepthOptions,
    ca: f64,
    cc: f64,
    u_need: f64,
    cost: PairCost,
    c0: f64,
    symmetric: bool,
) -> Option<(usize, usize, f64)> {
    let opt = |p: &Option<PhaseOption>| -> Option<Opt> {
        let p = p.as_ref()?;
        let ground = (p.u_mps * p.u_mps - cc * cc).max(0.0).sqrt() + ca;
        (p.u_mps > u_need && ground > 0.0).then(|| Opt {
            cost: cost.of(p),
            dist: ground * p.time_s,
        })
    };
    if symmetric {
        // The same option in both phases.
        let mut best: Option<(usize, usize, f64)> = None;
        for (id, (d, a)) in o.phases[0].iter().zip(&o.phases[1]).enumerate() {
            if let (Some(d), Some(a)) = (opt(d), opt(a)) {
                let r = (d.cost + a.cost + c0) / (d.dist + a.dist);
                if best.is_none_or(|b| r < b.2) {
                    best = Some((id, id, r));
                }
            }
        }
        return best;
    }
    let collect = |t: &[Option<PhaseOption>]| -> (Vec<usize>, Vec<Opt>) {
        // Sized up front: a filtered unzip would grow both one at a time.
        let (mut ids, mut opts) = (Vec::with_capacity(t.len()), Vec::with_capacity(t.len()));
        for (id, p) in t.iter().enumerate() {
            if let Some(x) = opt(p) {
                ids.push(id);
                opts.push(x);
            }
        }
        (ids, opts)
    };
    let (di, d) = collect(&o.phases[0]);
    let (ai, a) = collect(&o.phases[1]);
    best_pair(&d, &a, c0).map(|(i, j, r)| (di[i], ai[j], r))
}

/// A rough ground speed including surface time, m/s: mid-box speed and
/// |gamma|, a mid-box dive. Only places the grid's look at a current that
/// changes in time.
fn nominal_ground_speed_mps<M: CycleModel + ?Sized>(p: &LegProblem<'_, M>) -> f64 {
    let b = &p.bounds;
    let v = 0.5 * (b.speed_mps.0 + b.speed_mps.1);
    let g = 0.5 * (b.gamma_rad.0 + b.gamma_rad.1);
    let z = 0.5 * (b.depth_m.0 + b.depth_m.1);
    let glide_s = 2.0 * z / (v * g.sin()).max(1e-3);
    let u = v * g.cos();
    (u * glide_s / (glide_s + p.cond.t_add_s)).max(0.05)
}

/// Grid candidates: for each depth level the best pair of phase options
/// under the leg's mean current, re-costed exactly. Sorted best first.
fn grid_candidates<M: CycleModel + ?Sized>(
    p: &LegProblem<'_, M>,
    st: &SearchSettings,
) -> (Vec<(f64, CycleSetting, LegFlight)>, Option<String>) {
    let ecm = p.model.ecm();
    let b = &p.bounds;
    let depths = depth_levels(b, st);
    let power = &ecm.vehicle().power;
    let mu = p.time_weight_w;
    let c0 = (power.control_power_w + mu) * p.cond.t_add_s + power.comms_power_w * p.cond.t_com_s;
    let grid = OptionGrid::new(ecm, b, st, p.cond.current_down_mps);
    let pair_cost = PairCost::Energy {
        control_w: power.control_power_w,
        price_w: mu,
    };
    let nominal_mps = nominal_ground_speed_mps(p);
    // Depth levels run in parallel and are collected in order.
    let per_depth = |z: f64| -> DepthPick {
        let mut worst_cross: f64 = 0.0;
        let Some(opts) = depth_options(ecm, &grid, z, p.cond.current_down_mps) else {
            return DepthPick::default();
        };
        // Mean along/cross current over the leg at this depth, and the
        // horizontal speed every segment needs.
        let (mut ca_m, mut cc_m, mut u_need) = (0.0, 0.0, 0.0f64);
        let mut along_m = 0.0;
        for seg in &p.leg.segments {
            // A current that changes in time is taken when a glider at the
            // nominal speed enters the segment (the grid only seeds the
            // refinement, which costs the leg exactly).
            let now = p.leg.depart_s + along_m / nominal_mps;
            along_m += seg.length_m;
            let (ca, cc) = p.leg.split(seg.current.dac_at(z, now));
            let w = seg.length_m / p.leg.length_m;
            ca_m += w * ca;
            cc_m += w * cc.abs();
            let need = if ca >= 0.0 { cc.abs() } else { ca.hypot(cc) };
            u_need = u_need.max(need);
            worst_cross = worst_cross.max(cc.abs());
        }
        let mut pick = best_option_pair(&opts, ca_m, cc_m, u_need, pair_cost, c0, p.symmetric);
        // A dive longer than the envelope allows: price time until the
        // best pair is short enough (the times are a pair's, not a phase's).
        let envelope = &ecm.vehicle().envelope;
        let pair_time = |(i, j, _): (usize, usize, f64)| {
            let t = |k: usize, id: usize| opts.phases[k][id].map_or(f64::INFINITY, |o| o.time_s);
            t(0, i) + t(1, j)
        };
        for price_w in ENVELOPE_TIME_PRICES_W {
            match pick {
                Some(x) if !envelope.times_ok(pair_time(x), p.cond.t_add_s) => {
                    let cost = PairCost::Energy {
                        control_w: power.control_power_w,
                        price_w: mu + price_w,
                    };
                    pick = best_option_pair(&opts, ca_m, cc_m, u_need, cost, c0, p.symmetric);
                }
                _ => break,
            }
        }
        let mut out = DepthPick {
            fastest_u: opts.fastest_u_mps,
            worst_cross,
            ..DepthPick::default()
        };
        if let Some((i, j, _)) = pick {
            let (d, a) = (&opts.phases[0], &opts.phases[1]);
            let (Some(d), Some(a)) = (d[i], a[j]) else {
                return out;
            };
            let s = CycleSetting {
                descent: d.setting,
                ascent: a.setting,
                depth_m: z,
            };
            match p.fly(&s) {
                Ok(f) => out.cand = Some((p.objective(&f), s, f)),
                Err(e) => out.err = Some(e.to_string()),
            }
        }
        out
    };
    let picks: Vec<DepthPick> = depths.par_iter().map(|&z| per_depth(z)).collect();
    let mut out = Vec::new();
    let mut first_err: Option<String> = None;
    let (mut fastest_u, mut worst_cross) = (0.0f64, 0.0f64);
    for d in picks {
        fastest_u = fastest_u.max(d.fastest_u);
        worst_cross = worst_cross.max(d.worst_cross);
        if let Some(c) = d.cand {
            out.push(c);
        }
        if let Some(e) = d.err {
            first_err.get_or_insert(e);
        }
    }
    // Stable: ties keep depth order.
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    let reason = if out.is_empty() {
        Some(if fastest_u == 0.0 {
            // Name what the middle of the box breaks, so the pilot sees
            // which limit (the stall, the ballast, ...) closes it.
            let mid = p.setting(&vec![0.5; p.dims()]);
            match p.fly(&mid) {
                Err(e) => format!(
                    "no setting within the bounds satisfies the vehicle's limits (the bounds' middle breaks {e})"
                ),
                Ok(_) => "no setting within the bounds satisfies the vehicle's limits".to_string(),
            }
        } else if worst_cross >= fastest_u {
            format!(
                "cross-current {worst_cross:.3} m/s exceeds the fastest horizontal speed {fastest_u:.3} m/s"
            )
        } else {
            first_err.unwrap_or_else(|| {
                format!(
                    "the current leaves no positive ground speed (fastest horizontal speed {fastest_u:.3} m/s)"
                )
            })
        })
    } else {
        None
    };
    (out, reason)
}

fn nelder_mead<M: CycleModel + ?Sized>(
    p: &LegProblem<'_, M>,
    x0: &[f64],
    step: f64,
    iters: u64,
    tol: f64,
) -> Option<(Vec<f64>, u64)> {
    let n = x0.len();
    let mut simplex = vec![SimplexPoint::new(x0)];
    for k in 0..n {
        let mut x = SimplexPoint::new(x0);
        // Step inward from a face of the box.
        x[k] = if x[k] + step <= 1.0 {
            x[k] + step
        } else {
            x[k] - step
        };
        simplex.push(x);
    }
    let (best, iters) = super::simplex::minimize(p, &simplex, tol, iters)?;
    Some((best.to_vec(), iters))
}

/// Optimises one leg: the grid, then Nelder-Mead from the best few grid
/// points. The answer is the best strictly feasible flight found.
pub fn optimize_leg<M: CycleModel + ?Sized>(
    p: &LegProblem<'_, M>,
    st: &SearchSettings,
) -> LegSearch {
    if let Some(why) = &p.leg.blocked {
        return LegSearch {
            best: Err(why.clone()),
            refinements: 0,
        };
    }
    let envelope = &p.model.ecm().vehicle().envelope;
    let tight;
    let p = if envelope.is_empty() {
        p
    } else {
        match p.bounds.within(envelope) {
            Ok(bounds) => {
                tight = LegProblem {
                    bounds,
                    ..p.clone()
                };
                &tight
            }
            Err(why) => {
                return LegSearch {
                    best: Err(why),
                    refinements: 0,
                };
            }
        }
    };
    if p.bounds.depth_m.1 < p.bounds.depth_m.0 {
        let water = match p.leg.shallowest {
            Some((d, at)) => format!(
                " (the shallowest water along the leg is {d:.1} m, near {})",
                describe_position(&at)
            ),
            _ => String::new(),
        };
        return LegSearch {
            best: Err(format!(
                "the leg's depth cap {:.1} m is shallower than the minimum dive depth {:.1} m{water}",
                p.bounds.depth_m.1, p.bounds.depth_m.0
            )),
            refinements: 0,
        };
    }
    let (cands, reason) = grid_candidates(p, st);
    let Some((mut best_obj, _, first)) = cands.first().cloned() else {
        return LegSearch {
            best: Err(reason.unwrap_or_else(|| "no feasible setting".into())),
            refinements: 0,
        };
    };
    let mut best = first;
    let mut evals = 0;
    for (_, s, _) in cands.iter().take(st.starts.max(1)) {
        let mut x = p.coords(s);
        let mut step = 0.08;
        for _ in 0..st.rounds.max(1) {
            // Converged when the simplex's costs agree to a part in 1e8.
            let tol = 1e-8 * best_obj.abs().max(1.0);
            let Some((xn, iters)) = nelder_mead(p, &x, step, st.max_iters, tol) else {
                break;
            };
            evals += iters as usize;
            // Keep only strictly feasible improvements.
            if let Ok(f) = p.fly(&p.setting(&xn)) {
                let o = p.objective(&f);
                if o < best_obj {
                    best_obj = o;
                    best = f;
                }
                x = xn;
            }
            step *= 0.25;
        }
    }
    LegSearch {
        best: Ok(best),
        refinements: evals,
    }
}

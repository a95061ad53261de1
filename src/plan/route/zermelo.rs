//! Zermelo's navigation problem with known answers: the least time for a
//! vehicle of constant speed through the water in a steady current, to
//! hold the route search to (tests/glider/zermelo.rs, docs/routing.md).
//!
//! Three currents, each known in closed form with its gradient
//! ([`Flow`]): uniform, a linear shear u = a y, and a Rankine vortex. They
//! are written in Zermelo's frame, x east and y north, headings theta
//! counter-clockwise from east; [`ZermeloField`] shows one to the router
//! in the mission's local frame (x_m north, y_m east).
//!
//! The answers. Uniform current: the closed form of [`uniform_time_s`].
//! Linear shear: the closed form of [`shear_endpoint`] and
//! [`shear_least_time_s`] (the heading law tan theta = tan theta0 - a t).
//! Any of them (and the vortex, which has no closed form): shooting on the
//! heading ODE, [`least_times_s`] (a fan of extremals, refined where it
//! spreads, and the moment its front first winds round each target) and
//! [`front_radius_m`] (the fan's front at one time). docs/routing.md derives the heading law.

use super::field::RouteField;
use super::lattice::Extent;
use crate::current::{Current, LocalCurrent};
use crate::plan::geometry::Position;

/// A steady current known in closed form, in Zermelo's frame (x east, y
/// north, m; u east and v north, m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Flow {
    /// The same current everywhere.
    Uniform {
        /// East component, m/s.
        east_mps: f64,
        /// North component, m/s.
        north_mps: f64,
    },
    /// u = a y east, v = 0: a current along x that varies across it.
    Shear {
        /// a, 1/s.
        rate_per_s: f64,
    },
    /// A Rankine vortex, counter-clockwise for a positive peak: solid-body
    /// rotation inside the core, speed falling as 1/r outside it.
    Rankine {
        /// Centre (x east, y north), m.
        centre_m: (f64, f64),
        /// Core radius, m (> 0).
        core_m: f64,
        /// Speed at the core's edge, m/s.
        peak_mps: f64,
    },
}

impl Flow {
    /// Velocity and gradient at (x, y), m: [u, v, du/dx, du/dy, dv/dx,
    /// dv/dy], m/s and 1/s.
    pub fn at(&self, x: f64, y: f64) -> [f64; 6] {
        match *self {
            Flow::Uniform {
                east_mps,
                north_mps,
            } => [east_mps, north_mps, 0.0, 0.0, 0.0, 0.0],
            Flow::Shear { rate_per_s: a } => [a * y, 0.0, 0.0, a, 0.0, 0.0],
            Flow::Rankine {
                centre_m,
                core_m,
                peak_mps,
            } => {
                let (dx, dy) = (x - centre_m.0, y - centre_m.1);
                let r2 = dx * dx + dy * dy;
                if r2 <= core_m * core_m {
                    let w = peak_mps / core_m;
                    [-w * dy, w * dx, 0.0, -w, w, 0.0]
                } else {
                    // Circulation k = peak R: u = -k dy / r^2, v = k dx / r^2.
                    let k = peak_mps * core_m;
                    let r4 = r2 * r2;
                    [
                        -k * dy / r2,
                        k * dx / r2,
                        2.0 * k * dx * dy / r4,
                        -k * (dx * dx - dy * dy) / r4,
                        k * (dy * dy - dx * dx) / r4,
                        -2.0 * k * dx * dy / r4,
                    ]
                }
            }
        }
    }
}

/// A [`Flow`] as the router sees it: in the mission's local frame (x_m
/// north, y_m east), the same at every depth, water everywhere in
/// `extent` (frame coordinates: (north range, east range), m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZermeloField {
    /// The current.
    pub flow: Flow,
    /// Where the field has water, ((lo, hi) north, (lo, hi) east), m.
    pub extent: Extent,
}

impl RouteField for ZermeloField {
    fn local(&self, pos: &Position) -> Option<LocalCurrent> {
        let (north, east) = pos.coords();
        let ((a0, b0), (a1, b1)) = self.extent;
        if !((a0..=b0).contains(&north) && (a1..=b1).contains(&east)) {
            return None;
        }
        let w = self.flow.at(east, north);
        Some(LocalCurrent::Uniform(Current {
            north_mps: w[1],
            east_mps: w[0],
        }))
    }

    fn extent(&self) -> Option<Extent> {
        Some(self.extent)
    }
}

/// Zermelo's least time from the origin to `d` = (east, north), m, at
/// speed `v_mps` through the water in a uniform current `w` = (east,
/// north), m/s (|w| < v): the t with |d - w t| = v t, s.
pub fn uniform_time_s(d: (f64, f64), w: (f64, f64), v_mps: f64) -> f64 {
    let dw = d.0 * w.0 + d.1 * w.1;
    let dd = d.0 * d.0 + d.1 * d.1;
    let a = v_mps * v_mps - (w.0 * w.0 + w.1 * w.1);
    (-dw + (dw * dw + a * dd).sqrt()) / a
}

/// Where the optimal heading law of the linear shear u = a y takes a
/// vehicle of speed `v_mps` from the origin in time `t_s` with initial
/// heading `theta0` (rad from east; cos theta0 != 0), closed form
/// (docs/routing.md): tan theta = tan theta0 - a t,
/// y = (v / a)(sec theta0 - sec theta),
/// x = -(1 / a)[F(theta) - F(theta0)] with
/// F = (v / 2) ln|sec + tan| + v sec theta0 tan - (v / 2) sec tan.
/// Returns (x east, y north, theta at `t_s`), m and rad.
pub fn shear_endpoint(a: f64, v_mps: f64, theta0: f64, t_s: f64) -> (f64, f64, f64) {
    let c0 = theta0.cos();
    // Theta stays on theta0's side of +-90 degrees (cos^2 theta = 0 is a
    // fixed point of theta' = -a cos^2 theta): sec keeps its sign.
    let sign = c0.signum();
    let tan0 = theta0.tan();
    let tan = tan0 - a * t_s;
    let sec0 = 1.0 / c0;
    let sec = sign * (1.0 + tan * tan).sqrt();
    let k = v_mps * sec0;
    let f = |sec: f64, tan: f64| {
        0.5 * v_mps * (sec + tan).abs().ln() + k * tan - 0.5 * v_mps * sec * tan
    };
    let y = v_mps / a * (sec0 - sec);
    let x = -(f(sec, tan) - f(sec0, tan0)) / a;
    // theta on theta0's branch.
    let theta = if sign > 0.0 {
        tan.atan()
    } else {
        tan.atan() + std::f64::consts::PI
    };
    (x, y, theta)
}

/// Solves `f(theta0, t) = 0` (a miss vector, m) by damped Newton from
/// (`theta0`, `t_s`), the Jacobian by finite differences; the root within
/// 0.01 m, or `None` if it does not converge (or t goes negative).
fn newton2(
    f: &dyn Fn(f64, f64) -> (f64, f64),
    mut theta0: f64,
    mut t_s: f64,
) -> Option<(f64, f64)> {
    for _ in 0..60 {
        let r = f(theta0, t_s);
        if r.0.hypot(r.1) < 0.01 {
            return Some((theta0, t_s));
        }
        let (dth, dt) = (1e-6, 1e-3 * t_s.max(10.0));
        let a = f(theta0 + dth, t_s);
        let b = f(theta0, t_s + dt);
        let j = [
            [(a.0 - r.0) / dth, (b.0 - r.0) / dt],
            [(a.1 - r.1) / dth, (b.1 - r.1) / dt],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let d0 = -(j[1][1] * r.0 - j[0][1] * r.1) / det;
        let d1 = -(-j[1][0] * r.0 + j[0][0] * r.1) / det;
        // Damped: at most 0.3 rad and a quarter of the time per step.
        let s = (0.3 / d0.abs()).min(0.25 * t_s / d1.abs()).min(1.0);
        theta0 += s * d0;
        t_s += s * d1;
        if !(t_s > 0.0) {
            return None;
        }
    }
    None
}

/// Zermelo's least time from the origin to `target` = (x east, y north),
/// m, in the linear shear u = a y at speed `v_mps`, s, from the closed
/// form of [`shear_endpoint`]: Newton on (theta0, t) from several starts
/// about the uniform-current answer for the mean current a y / 2 on the
/// straight line, the least converged time kept. `None` if none converge.
pub fn shear_least_time_s(a: f64, v_mps: f64, target: (f64, f64)) -> Option<f64> {
    let w = (0.5 * a * target.1, 0.0);
    let t0 = uniform_time_s(target, w, v_mps);
    let h = (target.1 - w.1 * t0).atan2(target.0 - w.0 * t0);
    let miss = |th: f64, t: f64| {
        let (x, y, _) = shear_endpoint(a, v_mps, th, t);
        (x - target.0, y - target.1)
    };
    let mut best: Option<f64> = None;
    for dh in [0.0, 0.2, -0.2, 0.5, -0.5] {
        for ft in [1.0, 0.8, 1.25] {
            if let Some((_, t)) = newton2(&miss, h + dh, ft * t0)
                && best.is_none_or(|b| t < b)
            {
                best = Some(t);
            }
        }
    }
    best
}

/// The state derivative of the heading ODE: (x, y, theta) moved at speed
/// `v` along theta through `flow`, theta turned by
/// dtheta/dt = sin^2 v_x + sin cos (u_x - v_y) - cos^2 u_y.
#[inline]
fn rate(flow: &Flow, v: f64, s: [f64; 3]) -> [f64; 3] {
    let g = flow.at(s[0], s[1]);
    let (sn, cs) = s[2].sin_cos();
    [
        v * cs + g[0],
        v * sn + g[1],
        sn * sn * g[4] + sn * cs * (g[2] - g[5]) - cs * cs * g[3],
    ]
}

/// One classical Runge-Kutta step of length `h`, s.
#[inline]
fn rk4(flow: &Flow, v: f64, s: [f64; 3], h: f64) -> [f64; 3] {
    let add =
        |a: [f64; 3], k: [f64; 3], f: f64| [a[0] + f * k[0], a[1] + f * k[1], a[2] + f * k[2]];
    let k1 = rate(flow, v, s);
    let k2 = rate(flow, v, add(s, k1, 0.5 * h));
    let k3 = rate(flow, v, add(s, k2, 0.5 * h));
    let k4 = rate(flow, v, add(s, k3, h));
    [
        s[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        s[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        s[2] + h / 6.0 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
    ]
}

/// The extremal from `start` (x east, y north, m) with initial heading
/// `theta0` integrated for `t_s` by RK4 in steps of `dt_s` (the last one
/// shorter, so the end is continuous in `t_s`): (x, y, theta).
pub fn shoot(
    flow: &Flow,
    v_mps: f64,
    start: (f64, f64),
    theta0: f64,
    t_s: f64,
    dt_s: f64,
) -> [f64; 3] {
    let mut s = [start.0, start.1, theta0];
    let n = (t_s / dt_s).floor() as usize;
    for _ in 0..n {
        s = rk4(flow, v_mps, s, dt_s);
    }
    let rest = t_s - n as f64 * dt_s;
    if rest > 0.0 {
        s = rk4(flow, v_mps, s, rest);
    }
    s
}

/// Winding number of the closed polygon `poly` about `p`.
fn winding(poly: &[(f64, f64)], p: (f64, f64)) -> i32 {
    let mut w = 0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let cross = (b.0 - a.0) * (p.1 - a.1) - (p.0 - a.0) * (b.1 - a.1);
        if a.1 <= p.1 {
            if b.1 > p.1 && cross > 0.0 {
                w += 1;
            }
        } else if b.1 <= p.1 && cross < 0.0 {
            w -= 1;
        }
    }
    w
}

/// How [`least_times_s`] and [`front_radius_m`] shoot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shooting {
    /// Initial headings of the fan, evenly round the circle (more are
    /// shot where its ends spread apart).
    pub headings: usize,
    /// Time step of the fan, s.
    pub fan_dt_s: f64,
}

impl Default for Shooting {
    fn default() -> Self {
        Self {
            headings: 720,
            fan_dt_s: 60.0,
        }
    }
}

/// Halvings of a fan step that pin a first arrival: 2^-12 of the step.
const BISECTIONS: usize = 12;

/// Widest gap between neighbouring ends of a fan, m: where the extremals
/// spread apart (behind a vortex) new ones are shot between them.
const MAX_GAP_M: f64 = 100.0;

/// Most extremals a fan may grow to.
const MAX_FAN: usize = 100_000;

/// Shoots new extremals (from `start`, to time `t_s`, steps `dt_s`) between
/// neighbouring ends of `fan` more than [`MAX_GAP_M`] apart, their initial
/// headings halfway between, until no gap is wider or the fan holds
/// [`MAX_FAN`]; `theta0` holds each extremal's initial heading, in order
/// round the circle.
fn refine(
    flow: &Flow,
    v_mps: f64,
    start: (f64, f64),
    (t_s, dt_s): (f64, f64),
    theta0: &mut Vec<f64>,
    fan: &mut Vec<[f64; 3]>,
) {
    let mut i = 0;
    while i < fan.len() && fan.len() < MAX_FAN {
        let j = (i + 1) % fan.len();
        let gap = (fan[i][0] - fan[j][0]).hypot(fan[i][1] - fan[j][1]);
        let hi = if j == 0 {
            theta0[0] + std::f64::consts::TAU
        } else {
            theta0[j]
        };
        let mid = 0.5 * (theta0[i] + hi);
        // Headings as close as f64 holds them cannot be split further.
        if gap > MAX_GAP_M && mid > theta0[i] && mid < hi {
            theta0.insert(i + 1, mid);
            fan.insert(i + 1, shoot(flow, v_mps, start, mid, t_s, dt_s));
        } else {
            i += 1;
        }
    }
}

/// Least times from `start` to each of `targets` (x east, y north, m) at
/// speed `v_mps` through `flow`, s, by shooting: a fan of extremals from
/// every initial heading is stepped in time, and a target's least time is
/// the moment the front (the closed curve of the fan's ends) first winds
/// round it, pinned by halving the fan step [`BISECTIONS`] times from the
/// front before it. Before each step the fan is refined where its ends
/// spread more than [`MAX_GAP_M`] apart. Folded fronts (swallowtails) are no trouble: the front
/// is never solved for the extremal that arrives, only asked whether the
/// target is inside it yet. The answer is as fine as the fan: between two
/// ends the front is a chord at most [`MAX_GAP_M`] long. `None` for a
/// target not reached by `max_s`.
pub fn least_times_s(
    flow: &Flow,
    v_mps: f64,
    start: (f64, f64),
    targets: &[(f64, f64)],
    max_s: f64,
    sh: &Shooting,
) -> Vec<Option<f64>> {
    let n = sh.headings.max(8);
    let mut theta0: Vec<f64> = (0..n)
        .map(|k| k as f64 * std::f64::consts::TAU / n as f64)
        .collect();
    let mut fan: Vec<[f64; 3]> = theta0.iter().map(|&th| [start.0, start.1, th]).collect();
    let inside = |fan: &[[f64; 3]], p: (f64, f64)| {
        let front: Vec<(f64, f64)> = fan.iter().map(|s| (s[0], s[1])).collect();
        winding(&front, p) != 0
    };
    let step = |fan: &[[f64; 3]], h: f64| -> Vec<[f64; 3]> {
        fan.iter().map(|s| rk4(flow, v_mps, *s, h)).collect()
    };
    let mut out = vec![None; targets.len()];
    let mut pending: Vec<usize> = (0..targets.len()).collect();
    let mut t = 0.0;
    while !pending.is_empty() && t < max_s {
        refine(flow, v_mps, start, (t, sh.fan_dt_s), &mut theta0, &mut fan);
        let before = fan.clone();
        fan = step(&fan, sh.fan_dt_s);
        t += sh.fan_dt_s;
        pending.retain(|&i| {
            let p = targets[i];
            if !inside(&fan, p) {
                return true;
            }
            // The arrival is in (lo, lo + h]: halve h, moving lo up while
            // the front at lo + h/2 is still short of the target.
            let (mut lo_fan, mut lo, mut h) = (before.clone(), t - sh.fan_dt_s, sh.fan_dt_s);
            for _ in 0..BISECTIONS {
                h *= 0.5;
                let mid = step(&lo_fan, h);
                if !inside(&mid, p) {
                    lo_fan = mid;
                    lo += h;
                }
            }
            out[i] = Some(lo + 0.5 * h);
            false
        });
    }
    out
}

/// The front at time `t_s` from `start` (x east, y north, m) along each of
/// `directions` (unit vectors, east and north): the farthest crossing of
/// the ray with the fan's front (the boundary of the reachable set where
/// that set is star-shaped about the start), m; NaN where the ray misses.
pub fn front_radius_m(
    flow: &Flow,
    v_mps: f64,
    start: (f64, f64),
    t_s: f64,
    directions: &[(f64, f64)],
    sh: &Shooting,
) -> Vec<f64> {
    let n = sh.headings.max(8);
    let mut theta0: Vec<f64> = (0..n)
        .map(|k| k as f64 * std::f64::consts::TAU / n as f64)
        .collect();
    let mut fan: Vec<[f64; 3]> = theta0
        .iter()
        .map(|&th| shoot(flow, v_mps, start, th, t_s, sh.fan_dt_s))
        .collect();
    refine(
        flow,
        v_mps,
        start,
        (t_s, sh.fan_dt_s),
        &mut theta0,
        &mut fan,
    );
    let front: Vec<(f64, f64)> = fan
        .iter()
        .map(|e| (e[0] - start.0, e[1] - start.1))
        .collect();
    let n = front.len();
    directions
        .iter()
        .map(|&(dx, dy)| {
            let mut best = f64::NAN;
            for i in 0..n {
                let (a, b) = (front[i], front[(i + 1) % n]);
                // Solve r (dx, dy) = a + s (b - a), 0 <= s <= 1, r >= 0.
                let (ex, ey) = (b.0 - a.0, b.1 - a.1);
                let det = ex * dy - ey * dx;
                if det == 0.0 {
                    continue;
                }
                let s = (a.1 * dx - a.0 * dy) / det;
                let r = (a.1 * ex - a.0 * ey) / det;
                if (0.0..=1.0).contains(&s) && r >= 0.0 && !(r <= best) {
                    best = r;
                }
            }
            best
        })
        .collect()
}

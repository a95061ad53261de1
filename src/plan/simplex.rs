//! Nelder-Mead on a simplex held on the stack: the leg search's refinement.
//!
//! The steps are those of argmin's own `NelderMead` (reflection 1,
//! expansion 2, contraction 0.5, shrink 0.5, the same stopping rule on the
//! standard deviation of the vertices' costs; the same arithmetic in the
//! same order, ties kept in the same order), so a search takes the same
//! path either way; a test holds the two to the same points.
//!
//! Why not argmin's solver and executor: the leg search runs several
//! hundred steps per leg, each worth about one 100-ns cost evaluation.
//! argmin's `NelderMead` sorts a heap-allocated simplex and formats a log
//! entry at every step, and its `Executor` moves a 392-byte state several
//! times per step and counts every cost call in a hashed map: measured with
//! callgrind, that book-keeping took more instructions than the cost
//! function itself. [`StackNelderMead`] is still an argmin [`Solver`], so
//! an `Executor` (with observers, checkpoints, a time limit) runs it as any
//! other; [`minimize`] runs the same steps in a plain loop for the planner.

use argmin::core::{
    CostFunction, Error, IterState, KV, Problem, Solver, TerminationReason, TerminationStatus,
};
use argmin_math::{ArgminAdd, ArgminMul, ArgminSub};

/// Most coordinates of a point (the asymmetric leg search has 5).
const MAX_DIMS: usize = 5;

/// Normalised search coordinates (3 symmetric, 5 otherwise) held on the
/// stack, so no step allocates. The arithmetic is element-wise, exactly as
/// argmin's `Vec<f64>` implementation does it, so argmin's Nelder-Mead
/// takes the same steps on either. Unused coordinates stay 0 and are
/// computed with the rest (fixed-length loops vectorise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplexPoint {
    x: [f64; MAX_DIMS],
    n: usize,
}

impl SimplexPoint {
    /// A point of the given coordinates (at most 5; more are dropped).
    pub fn new(x: &[f64]) -> Self {
        let mut p = Self {
            x: [0.0; MAX_DIMS],
            n: x.len().min(MAX_DIMS),
        };
        p.x[..p.n].copy_from_slice(&x[..p.n]);
        p
    }

    #[inline(always)]
    fn zip(&self, o: &Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = *self;
        for k in 0..MAX_DIMS {
            r.x[k] = f(self.x[k], o.x[k]);
        }
        r
    }
}

impl std::ops::Deref for SimplexPoint {
    type Target = [f64];
    #[inline(always)]
    fn deref(&self) -> &[f64] {
        &self.x[..self.n]
    }
}

impl std::ops::DerefMut for SimplexPoint {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.x[..self.n]
    }
}

impl ArgminAdd<SimplexPoint, SimplexPoint> for SimplexPoint {
    #[inline(always)]
    fn add(&self, o: &SimplexPoint) -> SimplexPoint {
        self.zip(o, |a, b| a + b)
    }
}

impl ArgminSub<SimplexPoint, SimplexPoint> for SimplexPoint {
    #[inline(always)]
    fn sub(&self, o: &SimplexPoint) -> SimplexPoint {
        self.zip(o, |a, b| a - b)
    }
}

impl ArgminMul<f64, SimplexPoint> for SimplexPoint {
    #[inline(always)]
    fn mul(&self, k: &f64) -> SimplexPoint {
        self.zip(self, |a, _| a * k)
    }
}

/// Most vertices: a simplex in 5 dimensions.
const MAX_VERTICES: usize = MAX_DIMS + 1;

/// Reflection, expansion, contraction and shrink coefficients (argmin's defaults).
const ALPHA: f64 = 1.0;
const GAMMA: f64 = 2.0;
const RHO: f64 = 0.5;
const SIGMA: f64 = 0.5;

/// The solver and its simplex, best vertex first once initialised.
#[derive(Debug, Clone)]
pub struct StackNelderMead {
    vertices: [(SimplexPoint, f64); MAX_VERTICES],
    n: usize,
    sd_tolerance: f64,
}

impl StackNelderMead {
    /// A solver from the simplex's vertices (dims + 1 of them, at most 6,
    /// all of the same dimension); it stops when the sample standard
    /// deviation of the vertices' costs falls below `sd_tolerance`.
    pub fn new(vertices: &[SimplexPoint], sd_tolerance: f64) -> Result<Self, Error> {
        let n = vertices.len();
        if !(2..=MAX_VERTICES).contains(&n) || vertices.iter().any(|v| v.len() + 1 != n) {
            return Err(Error::msg(format!(
                "a simplex needs dims + 1 vertices (2 to {MAX_VERTICES}), got {n}"
            )));
        }
        let mut s = Self {
            vertices: [(vertices[0], f64::NAN); MAX_VERTICES],
            n,
            sd_tolerance,
        };
        for (slot, v) in s.vertices.iter_mut().zip(vertices) {
            slot.0 = *v;
        }
        Ok(s)
    }

    /// The best vertex and its cost.
    pub fn best(&self) -> (SimplexPoint, f64) {
        self.vertices[0]
    }

    /// Costs every vertex and sorts them.
    pub fn start(
        &mut self,
        cost: &mut impl FnMut(&SimplexPoint) -> Result<f64, Error>,
    ) -> Result<(), Error> {
        for (p, c) in self.vertices[..self.n].iter_mut() {
            *c = cost(p)?;
        }
        self.sort();
        Ok(())
    }

    /// Whether the vertices' costs agree within the tolerance.
    pub fn converged(&self) -> bool {
        let v = &self.vertices[..self.n];
        let n = v.len() as f64;
        let c0 = v.iter().map(|(_, c)| *c).sum::<f64>() / n;
        let s = (1.0 / (n - 1.0) * v.iter().map(|(_, c)| (*c - c0).powi(2)).sum::<f64>()).sqrt();
        s < self.sd_tolerance
    }

    /// One Nelder-Mead step: reflect the worst vertex through the centroid
    /// of the others, then expand, contract or shrink.
    pub fn step(
        &mut self,
        cost: &mut impl FnMut(&SimplexPoint) -> Result<f64, Error>,
    ) -> Result<(), Error> {
        let last = self.n - 1;
        let x0 = self.centroid();
        let best = self.vertices[0].1;
        let second_worst = self.vertices[last - 1].1;
        let (worst_p, worst) = self.vertices[last];
        let xr = x0.add(&x0.sub(&worst_p).mul(&ALPHA));
        let xr_cost = cost(&xr)?;
        let mut shrink = false;
        if xr_cost < second_worst && xr_cost >= best {
            self.vertices[last] = (xr, xr_cost);
        } else if xr_cost < best {
            let xe = x0.add(&xr.sub(&x0).mul(&GAMMA));
            let xe_cost = cost(&xe)?;
            self.vertices[last] = if xe_cost < xr_cost {
                (xe, xe_cost)
            } else {
                (xr, xr_cost)
            };
        } else if xr_cost >= second_worst {
            // Outside the simplex if the reflection beat the worst, else inside.
            let outside = xr_cost < worst;
            let toward = if outside { &xr } else { &worst_p };
            let xc = x0.add(&toward.sub(&x0).mul(&RHO));
            let xc_cost = cost(&xc)?;
            let keep = if outside {
                xc_cost <= xr_cost
            } else {
                xc_cost < worst
            };
            if keep {
                self.vertices[last] = (xc, xc_cost);
            } else {
                shrink = true;
            }
        } else {
            // Only a NaN cost gets here (every comparison false).
            return Err(Error::msg("Nelder-Mead: a cost is NaN"));
        }
        if shrink {
            let x_best = self.vertices[0].0;
            for (p, c) in self.vertices[1..self.n].iter_mut() {
                *p = x_best.add(&p.sub(&x_best).mul(&SIGMA));
                *c = cost(p)?;
            }
        }
        self.sort();
        Ok(())
    }

    /// Stable insertion sort by cost: what a stable sort gives, and for the
    /// usual step (one new vertex, the rest sorted) a single pass.
    fn sort(&mut self) {
        let v = &mut self.vertices[..self.n];
        for i in 1..v.len() {
            // Past every vertex before it that costs no more (ties keep
            // their order), found first, then moved there in one rotation.
            let c = v[i].1;
            let mut j = i;
            while j > 0 && c < v[j - 1].1 {
                j -= 1;
            }
            v[j..=i].rotate_right(1);
        }
    }

    /// Centroid of all vertices but the worst.
    fn centroid(&self) -> SimplexPoint {
        let m = self.n - 1;
        let c = self.vertices[1..m]
            .iter()
            .fold(self.vertices[0].0, |acc, (p, _)| acc.add(p));
        c.mul(&(1.0 / m as f64))
    }
}

type NmState = IterState<SimplexPoint, (), (), (), (), f64>;

impl<O> Solver<O, NmState> for StackNelderMead
where
    O: CostFunction<Param = SimplexPoint, Output = f64>,
{
    fn name(&self) -> &str {
        "Nelder-Mead (stack simplex)"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: NmState,
    ) -> Result<(NmState, Option<KV>), Error> {
        self.start(&mut |x| problem.cost(x))?;
        let (p, c) = self.best();
        Ok((state.param(p).cost(c), None))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: NmState,
    ) -> Result<(NmState, Option<KV>), Error> {
        self.step(&mut |x| problem.cost(x))?;
        let (p, c) = self.best();
        Ok((state.param(p).cost(c), None))
    }

    fn terminate(&mut self, _state: &NmState) -> TerminationStatus {
        if self.converged() {
            TerminationStatus::Terminated(TerminationReason::SolverConverged)
        } else {
            TerminationStatus::NotTerminated
        }
    }
}

/// Runs [`StackNelderMead`] on `problem` from the simplex `vertices` for at
/// most `max_iters` steps, as argmin's `Executor` would (the convergence
/// check before each step): the best point and the steps taken, or `None`
/// if the simplex is malformed or a cost fails.
///
/// The best point is the first vertex: it changes only when a step finds
/// a strictly lower cost, which is also when argmin's state takes a new
/// best.
pub fn minimize<O>(
    problem: &O,
    vertices: &[SimplexPoint],
    sd_tolerance: f64,
    max_iters: u64,
) -> Option<(SimplexPoint, u64)>
where
    O: CostFunction<Param = SimplexPoint, Output = f64>,
{
    let mut nm = StackNelderMead::new(vertices, sd_tolerance).ok()?;
    let mut cost = |x: &SimplexPoint| problem.cost(x);
    nm.start(&mut cost).ok()?;
    let mut iters = 0;
    while iters < max_iters && !nm.converged() {
        nm.step(&mut cost).ok()?;
        iters += 1;
    }
    Some((nm.best().0, iters))
}

#[cfg(test)]
mod tests {
    use super::*;
    use argmin::core::{Executor, State};
    use argmin::solver::neldermead::NelderMead;

    /// A bent valley with a wall: a non-smooth cost, like the leg search's
    /// penalties, so every kind of step is taken.
    struct Valley;

    fn valley(x: &[f64]) -> f64 {
        let mut c = 0.0;
        for k in 0..x.len() {
            let t = x[k] - 0.3 - 0.1 * k as f64;
            c += (1.0 + k as f64) * t * t;
            if k > 0 {
                c += 2.0 * (x[k] - x[k - 1] * x[k - 1]).abs();
            }
        }
        if x.iter().any(|v| *v > 0.9) {
            c + 1e3
        } else {
            c
        }
    }

    impl CostFunction for Valley {
        type Param = SimplexPoint;
        type Output = f64;
        fn cost(&self, x: &SimplexPoint) -> Result<f64, Error> {
            Ok(valley(x))
        }
    }

    /// argmin's own solver on the same problem with `Vec<f64>`.
    struct VecValley;

    impl CostFunction for VecValley {
        type Param = Vec<f64>;
        type Output = f64;
        fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
            Ok(valley(x))
        }
    }

    fn simplex(n: usize, step: f64) -> Vec<Vec<f64>> {
        let x0: Vec<f64> = (0..n).map(|k| 0.1 + 0.15 * k as f64).collect();
        let mut s = vec![x0.clone()];
        for k in 0..n {
            let mut x = x0.clone();
            x[k] += step;
            s.push(x);
        }
        s
    }

    #[test]
    fn takes_argmins_steps_bit_for_bit() {
        for (n, iters, tol) in [(2, 300, 1e-12), (3, 40, 1e-9), (5, 500, 1e-10), (5, 7, 0.0)] {
            let s = simplex(n, 0.08);
            let theirs = Executor::new(
                VecValley,
                NelderMead::new(s.clone()).with_sd_tolerance(tol).unwrap(),
            )
            .configure(|st| st.max_iters(iters))
            .run()
            .unwrap();
            let ts = theirs.state();
            let points: Vec<SimplexPoint> = s.iter().map(|x| SimplexPoint::new(x)).collect();
            let (best, steps) = minimize(&Valley, &points, tol, iters).unwrap();
            assert_eq!(&best[..], &ts.get_best_param().unwrap()[..], "n = {n}");
            assert_eq!(steps, ts.get_iter(), "n = {n}");
            // The same solver under argmin's executor.
            let ours = Executor::new(Valley, StackNelderMead::new(&points, tol).unwrap())
                .configure(|st| st.max_iters(iters))
                .run()
                .unwrap();
            assert_eq!(ours.state().get_best_param().unwrap(), &best);
            assert_eq!(ours.state().get_iter(), steps);
            // And it is a search: the cost fell by a quarter at least
            // (in 5 dimensions the valley's bend stops it at 1.66 from 2.85).
            if tol > 0.0 {
                assert!(valley(&best) < valley(&s[0]) * 0.75, "n = {n}");
            }
        }
    }

    #[test]
    fn refuses_a_malformed_simplex() {
        let p = |x: &[f64]| SimplexPoint::new(x);
        assert!(StackNelderMead::new(&[p(&[0.0])], 1e-8).is_err());
        assert!(StackNelderMead::new(&[p(&[0.0, 1.0]), p(&[1.0, 0.0])], 1e-8).is_err());
        assert!(minimize(&Valley, &[p(&[0.0]), p(&[1.0, 0.0])], 1e-8, 10).is_none());
    }
}

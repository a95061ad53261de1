//! Time integrators: classical fixed-step RK4 and adaptive Dormand-Prince
//! 5(4). Both take single steps no longer than the caller allows, so the
//! caller can land exactly on actuator and phase events.

use nalgebra::SVector;

/// Which integrator flies the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// Classical 4th-order Runge-Kutta with a fixed step, s.
    Rk4 {
        /// Step, s.
        step_s: f64,
    },
    /// Dormand-Prince 5(4) with error control.
    DormandPrince {
        /// Relative tolerance per state component.
        rtol: f64,
        /// Absolute tolerance per state component (state units).
        atol: f64,
        /// Longest step allowed, s.
        max_step_s: f64,
    },
}

impl Integrator {
    /// RK4 with a step that stays stable for Petrel-II-like gliders up to
    /// about 0.7 m/s: the roll mode's damping |K_p| V_r^2 / J_xx reaches
    /// -25 /s there, and RK4 needs |h lambda| < 2.78.
    pub const RK4_DEFAULT: Integrator = Integrator::Rk4 { step_s: 0.1 };
}

/// One RK4 step of length `h` from `(t, y)`.
#[inline]
pub fn rk4_step<const N: usize, F>(
    f: &mut F,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, &(y + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(y + k2 * (0.5 * h)));
    let k4 = f(t + h, &(y + k3 * h));
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// b - b* (5th minus embedded 4th order weights).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// One Dormand-Prince step of length `h`: the 5th-order solution and the
/// error estimate vector (difference to the embedded 4th-order one).
#[inline]
pub fn dopri_step<const N: usize, F>(
    f: &mut F,
    t: f64,
    y: &SVector<f64, N>,
    h: f64,
) -> (SVector<f64, N>, SVector<f64, N>)
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k1 = f(t, y);
    let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)));
    let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
    let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
    let k5 = f(
        t + C5 * h,
        &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
    );
    let k6 = f(
        t + h,
        &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
    );
    let y5 = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
    let k7 = f(t + h, &y5);
    let err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    (y5, err)
}

/// A stepper: remembers the adaptive step size between calls.
#[derive(Debug, Clone)]
pub struct Stepper {
    integrator: Integrator,
    h: f64,
    /// Accepted steps so far.
    pub steps: usize,
    /// Rejected trial steps so far (adaptive only).
    pub rejected: usize,
}

impl Stepper {
    /// A stepper for `integrator`; the adaptive one starts at 0.1 s.
    pub fn new(integrator: Integrator) -> Self {
        let h = match integrator {
            Integrator::Rk4 { step_s } => step_s,
            Integrator::DormandPrince { max_step_s, .. } => 0.1f64.min(max_step_s),
        };
        Self {
            integrator,
            h,
            steps: 0,
            rejected: 0,
        }
    }

    /// Advances from `(t, y)` by one accepted step of at most `h_max`;
    /// returns the step taken and the new state.
    pub fn advance<const N: usize, F>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &SVector<f64, N>,
        h_max: f64,
    ) -> (f64, SVector<f64, N>)
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        self.steps += 1;
        match self.integrator {
            Integrator::Rk4 { step_s } => {
                let h = step_s.min(h_max);
                (h, rk4_step(f, t, y, h))
            }
            Integrator::DormandPrince {
                rtol,
                atol,
                max_step_s,
            } => loop {
                let h = self.h.min(h_max).min(max_step_s);
                let (y5, e) = dopri_step(f, t, y, h);
                let mut norm = 0.0f64;
                for i in 0..N {
                    let sc = atol + rtol * y[i].abs().max(y5[i].abs());
                    norm = norm.max((e[i] / sc).abs());
                }
                let factor = if norm > 0.0 {
                    (0.9 * norm.powf(-0.2)).clamp(0.2, 5.0)
                } else {
                    5.0
                };
                if norm <= 1.0 || h <= 1e-6 {
                    // Keep the grown step for the next call, unless this one
                    // was clipped by the caller.
                    if h == self.h.min(max_step_s) || factor < 1.0 {
                        self.h = (h * factor).min(max_step_s);
                    }
                    return (h, y5);
                }
                self.rejected += 1;
                self.h = h * factor;
            },
        }
    }

    /// One step of exactly `h` (for landing on an event inside an accepted
    /// step; `h` is shorter than a step just accepted).
    pub fn exact<const N: usize, F>(
        &self,
        f: &mut F,
        t: f64,
        y: &SVector<f64, N>,
        h: f64,
    ) -> SVector<f64, N>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        match self.integrator {
            Integrator::Rk4 { .. } => rk4_step(f, t, y, h),
            Integrator::DormandPrince { .. } => dopri_step(f, t, y, h).0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    // y'' = -y: exact cos/sin; both integrators must track it.
    fn osc(_t: f64, y: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(y[1], -y[0])
    }

    #[test]
    fn rk4_is_fourth_order() {
        let run = |h: f64| {
            let mut y = Vector2::new(1.0, 0.0);
            let n = (10.0 / h).round() as usize;
            let mut f = osc;
            for i in 0..n {
                y = rk4_step(&mut f, i as f64 * h, &y, h);
            }
            (y[0] - 10f64.cos()).abs()
        };
        let ratio = run(0.1) / run(0.05);
        assert!((14.0..18.0).contains(&ratio), "{ratio}");
    }

    #[test]
    fn dopri_meets_its_tolerance() {
        let mut s = Stepper::new(Integrator::DormandPrince {
            rtol: 1e-9,
            atol: 1e-12,
            max_step_s: 1.0,
        });
        let (mut t, mut y) = (0.0, Vector2::new(1.0, 0.0));
        let mut f = osc;
        while t < 10.0 {
            let (h, y1) = s.advance(&mut f, t, &y, 10.0 - t);
            t += h;
            y = y1;
        }
        assert!((y[0] - 10f64.cos()).abs() < 1e-7, "{}", y[0] - 10f64.cos());
        assert!(s.steps < 400, "{}", s.steps);
    }
}

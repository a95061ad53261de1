//! The mission optimizer: against dense brute-force searches, budgets,
//! determinism, and the CLI.

use glider_plan::current::{Current, LocalCurrent};
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, PhaseSetting, Vehicle};
use glider_plan::plan::*;

use crate::common::*;

fn leg(north: f64, east: f64, len_m: f64, bearing_deg: f64, cap: f64) -> Leg {
    let b = bearing_deg.to_radians();
    Leg::new(
        0,
        Position::Local { x_m: 0.0, y_m: 0.0 },
        Position::Local {
            x_m: len_m * b.cos(),
            y_m: len_m * b.sin(),
        },
        cap,
        |_| {
            Some(LocalCurrent::Uniform(Current {
                north_mps: north,
                east_mps: east,
            }))
        },
    )
    .unwrap()
}

fn bounds() -> SearchBounds {
    SearchBounds {
        speed_mps: (0.1, 0.8),
        gamma_rad: (15f64.to_radians(), 45f64.to_radians()),
        depth_m: (50.0, 1000.0),
    }
}

fn cond() -> CycleConditions {
    CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    }
}

fn lin(lo: f64, hi: f64, n: usize, i: usize) -> f64 {
    lo + (hi - lo) * i as f64 / (n - 1) as f64
}

/// Dense brute force over (V, |gamma|, z), symmetric phases.
fn brute_symmetric(ecm: &Ecm, leg: &Leg, n: usize, nz: usize) -> f64 {
    let b = bounds();
    let mut best = f64::INFINITY;
    for i in 0..n {
        for j in 0..n {
            for k in 0..nz {
                let s = CycleSetting {
                    descent: PhaseSetting {
                        speed_mps: lin(b.speed_mps.0, b.speed_mps.1, n, i),
                        gamma_rad: lin(b.gamma_rad.0, b.gamma_rad.1, n, j),
                    },
                    ascent: PhaseSetting {
                        speed_mps: lin(b.speed_mps.0, b.speed_mps.1, n, i),
                        gamma_rad: lin(b.gamma_rad.0, b.gamma_rad.1, n, j),
                    },
                    depth_m: lin(b.depth_m.0, b.depth_m.1.min(leg.depth_cap_m), nz, k),
                };
                if let Ok(f) = fly_leg(ecm, leg, &s, &cond()) {
                    best = best.min(f.energy_j.total);
                }
            }
        }
    }
    best
}

/// Dense brute force over (V1, |gamma1|, V2, |gamma2|, z).
fn brute_asymmetric(ecm: &Ecm, leg: &Leg, n: usize, nz: usize) -> f64 {
    let b = bounds();
    let ph = |i: usize, j: usize| PhaseSetting {
        speed_mps: lin(b.speed_mps.0, b.speed_mps.1, n, i),
        gamma_rad: lin(b.gamma_rad.0, b.gamma_rad.1, n, j),
    };
    let mut best = f64::INFINITY;
    for k in 0..nz {
        let z = lin(b.depth_m.0, b.depth_m.1.min(leg.depth_cap_m), nz, k);
        for i1 in 0..n {
            for j1 in 0..n {
                // Skip descents that break a limit on their own.
                let d = ph(i1, j1);
                let probe = ecm.evaluate(
                    &CycleSetting {
                        descent: d,
                        ascent: d,
                        depth_m: z,
                    },
                    &cond(),
                );
                if !probe.descent.feasible() {
                    continue;
                }
                for i2 in 0..n {
                    for j2 in 0..n {
                        let s = CycleSetting {
                            descent: d,
                            ascent: ph(i2, j2),
                            depth_m: z,
                        };
                        if let Ok(f) = fly_leg(ecm, leg, &s, &cond()) {
                            best = best.min(f.energy_j.total);
                        }
                    }
                }
            }
        }
    }
    best
}

fn optimum(ecm: &Ecm, leg: &Leg, symmetric: bool) -> LegFlight {
    let p = LegProblem {
        model: ecm,
        leg,
        cond: cond(),
        bounds: SearchBounds {
            depth_m: (50.0, 1000f64.min(leg.depth_cap_m)),
            ..bounds()
        },
        symmetric,
        time_weight_w: 0.0,
    };
    optimize_leg(&p, &SearchSettings::default()).best.unwrap()
}

#[test]
fn symmetric_optimum_matches_dense_brute_force() {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    for (n, e, brg, cap) in [
        (0.0, 0.0, 0.0, 1000.0),
        (-0.1, 0.05, 45.0, 600.0),
        (0.15, -0.1, 200.0, 1000.0),
    ] {
        let l = leg(n, e, 20_000.0, brg, cap);
        let opt = optimum(&ecm, &l, true);
        let brute = brute_symmetric(&ecm, &l, 90, 60);
        let o = opt.energy_j.total;
        eprintln!("sym current ({n},{e}) brg {brg}: opt {o:.1} brute {brute:.1}");
        assert!(opt.cycle.feasible());
        assert!(o <= brute * 1.001, "optimizer {o} vs brute force {brute}");
        assert!(
            o >= brute * 0.99,
            "optimizer {o} implausibly below brute force {brute}"
        );
    }
}

#[test]
fn asymmetric_optimum_matches_dense_brute_force() {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    for (n, e, brg, cap) in [(0.0, 0.0, 0.0, 1000.0), (-0.15, 0.1, 30.0, 800.0)] {
        let l = leg(n, e, 20_000.0, brg, cap);
        let opt = optimum(&ecm, &l, false);
        let brute = brute_asymmetric(&ecm, &l, 22, 16);
        let o = opt.energy_j.total;
        eprintln!("asym current ({n},{e}) brg {brg}: opt {o:.1} brute {brute:.1}");
        assert!(opt.cycle.feasible());
        assert!(o <= brute * 1.001, "optimizer {o} vs brute force {brute}");
        assert!(
            o >= brute * 0.98,
            "optimizer {o} implausibly below brute force {brute}"
        );
        // Freeing the ascent from the descent's setting never costs more.
        let sym = optimum(&ecm, &l, true).energy_j.total;
        assert!(
            o <= sym * (1.0 + 1e-9),
            "asymmetric {o} above symmetric {sym}"
        );
    }
}

//! Tests of the grid evaluator: every point bit for bit what the scalar model gives.

use super::*;
use crate::model::batch::tests::{Lcg, assert_lane, assert_phase_lane, models};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// `n` values spread over [lo, hi]: evenly spaced, each moved at
/// random within its own step (so no two grids share values).
fn column(g: &mut Lcg, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    let step = (hi - lo) / n as f64;
    (0..n)
        .map(|i| lo + step * (i as f64 + g.range(0.0, 1.0)))
        .collect()
}

/// Axes of a test grid: (descent speeds, descent angles, ascent speeds,
/// ascent angles, depths). `wide` reaches past every limit: stalls,
/// negative speeds and depths, angles beyond 90 degrees and NaN, dives
/// past the density table and the rating. Lengths are not multiples
/// of the block, so every row ends in a partial block.
type Axes = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn axes(seed: u64, wide: bool, pairing: Pairing) -> Axes {
    let mut g = Lcg(seed);
    let (n_vd, n_gd, n_va, n_ga, n_z) = match pairing {
        Pairing::Matched => (5, 19, 5, 19, 9),
        Pairing::Cross => (3, 11, 2, 13, 4),
    };
    if wide {
        let mut gd = column(&mut g, n_gd, -0.2, 1.9);
        gd[4] = f64::NAN;
        (
            column(&mut g, n_vd, -0.1, 1.5),
            gd,
            column(&mut g, n_va, -0.1, 1.5),
            column(&mut g, n_ga, 0.0, 1.7),
            column(&mut g, n_z, -50.0, 1500.0),
        )
    } else {
        (
            column(&mut g, n_vd, 0.1, 0.8),
            column(&mut g, n_gd, 0.26, 0.79),
            column(&mut g, n_va, 0.1, 0.8),
            column(&mut g, n_ga, 0.26, 0.79),
            column(&mut g, n_z, 50.0, 1000.0),
        )
    }
}

/// Evaluates a grid in two depth ranges (a split as threads would make
/// it) and calls `f(index, &block, lane)` for every cycle; checks that
/// each cycle comes exactly once.
fn each_cycle(ecm: &Ecm, grid: &CycleGrid<'_>, mut f: impl FnMut(usize, &CycleLanes, usize)) {
    let n_z = grid.depths.depth_m().len();
    let mut seen = vec![false; grid.len()];
    for r in [0..n_z / 2, n_z / 2..n_z] {
        ecm.evaluate_cycle_grid(grid, r, |first, b| {
            assert!((1..=LANES).contains(&b.len));
            for i in 0..b.len {
                assert!(!seen[first + i], "cycle {} twice", first + i);
                seen[first + i] = true;
                f(first + i, b, i);
            }
        });
    }
    assert!(seen.iter().all(|&s| s), "a cycle is missing");
}

/// Every cycle of a grid equals `Ecm::evaluate` bit for bit; returns
/// (cycles, feasible ones).
fn check(ecm: &Ecm, seed: u64, wide: bool, pairing: Pairing) -> (usize, usize) {
    let (vd, gd, va, ga, z) = axes(seed, wide, pairing);
    let (da, aa) = (
        ecm.angle_terms(Phase::Descent, &gd),
        ecm.angle_terms(Phase::Ascent, &ga),
    );
    let depths = ecm.depth_terms(&z);
    let grid = CycleGrid {
        depths: &depths,
        descent_speed_mps: &vd,
        descent_angles: &da,
        ascent_speed_mps: &va,
        ascent_angles: &aa,
        pairing,
        current_down_mps: if wide { 0.02 } else { -0.004 },
        t_add_s: 600.0,
        t_com_s: 300.0,
    };
    let mut feasible = 0;
    each_cycle(ecm, &grid, |k, b, i| {
        let (s, c) = grid.point(k);
        feasible += usize::from(assert_lane(ecm, &s, &c, b, i, k));
    });
    (grid.len(), feasible)
}

#[test]
fn cycle_grids_equal_the_scalar_model_bit_for_bit() {
    for (m, ecm) in models().iter().enumerate() {
        for pairing in [Pairing::Matched, Pairing::Cross] {
            let (n, ok) = check(ecm, 11 + m as u64, false, pairing);
            // Both sides of the feasibility boundary are exercised.
            assert!(
                ok > n / 20 && ok < n - n / 20,
                "model {m} {pairing:?}: {ok} of {n} feasible"
            );
            let (n, ok) = check(ecm, 200 + m as u64, true, pairing);
            assert!(
                ok < n / 2,
                "model {m} {pairing:?}: {ok} of {n} feasible in the wide box"
            );
        }
    }
}

#[test]
fn the_grid_order_is_the_documented_one() {
    let ecm = &models()[0];
    let (vd, gd, va, ga, z) = axes(5, false, Pairing::Cross);
    let (da, aa) = (
        ecm.angle_terms(Phase::Descent, &gd),
        ecm.angle_terms(Phase::Ascent, &ga),
    );
    let depths = ecm.depth_terms(&z);
    let mut grid = CycleGrid {
        depths: &depths,
        descent_speed_mps: &vd,
        descent_angles: &da,
        ascent_speed_mps: &va,
        ascent_angles: &aa,
        pairing: Pairing::Cross,
        current_down_mps: 0.0,
        t_add_s: 0.0,
        t_com_s: 0.0,
    };
    // Hand-decoded: depth 2, descent speed 1, angle 7, ascent speed 1, angle 12.
    let k = (((2 * 3 + 1) * 11 + 7) * 2 + 1) * 13 + 12;
    let (s, _) = grid.point(k);
    assert_eq!(grid.len(), 4 * 3 * 11 * 2 * 13);
    assert_eq!(
        (s.depth_m, s.descent.speed_mps, s.descent.gamma_rad),
        (z[2], vd[1], gd[7])
    );
    assert_eq!((s.ascent.speed_mps, s.ascent.gamma_rad), (va[1], ga[12]));
    grid.pairing = Pairing::Matched;
    grid.ascent_speed_mps = &vd;
    let aa = ecm.angle_terms(Phase::Ascent, &gd);
    grid.ascent_angles = &aa;
    let (s, _) = grid.point((3 * 3 + 2) * 11 + 10);
    assert_eq!(grid.len(), 4 * 3 * 11);
    assert_eq!((s.depth_m, s.descent.speed_mps), (z[3], vd[2]));
    assert_eq!((s.ascent.speed_mps, s.ascent.gamma_rad), (vd[2], gd[10]));
}

#[test]
fn phase_grids_equal_phase_terms_bit_for_bit() {
    for (m, ecm) in models().iter().enumerate() {
        let mut g = Lcg(42 + m as u64);
        let v = column(&mut g, 6, -0.1, 1.2);
        let mut gam = column(&mut g, 21, 0.0, 1.8);
        gam[20] = f64::NAN;
        // The surface, a mid depth, past the table and the rating, above the surface.
        let z = [1.0, 350.0, 1400.0, -5.0];
        let depths = ecm.depth_terms(&z);
        let mut feasible = 0;
        for phase in [Phase::Descent, Phase::Ascent] {
            let angles = ecm.angle_terms(phase, &gam);
            for w in [0.0, 0.004, -0.02] {
                let mut seen = 0;
                ecm.evaluate_phase_grid(&angles, &v, &depths, w, |at, p| {
                    for i in 0..at.len {
                        seen += 1;
                        let set = PhaseSetting {
                            speed_mps: v[at.speed],
                            gamma_rad: gam[at.first_gamma + i],
                        };
                        let k = (at.depth * v.len() + at.speed) * gam.len() + at.first_gamma + i;
                        let ok = assert_phase_lane(ecm, phase, &set, z[at.depth], w, p, i, k);
                        feasible += usize::from(ok);
                    }
                });
                assert_eq!(seen, z.len() * v.len() * gam.len());
            }
        }
        assert!(feasible > 10, "model {m}: {feasible}");
    }
}

#[test]
fn a_lane_one_ulp_off_fails_the_check() {
    // The bit-for-bit check is only worth something if it can fail:
    // nudge one output of one cycle by one ulp (or flip one limit bit)
    // and the check must reject it.
    let ecm = &models()[1];
    let (vd, gd, va, ga, z) = axes(3, false, Pairing::Matched);
    let (da, aa) = (
        ecm.angle_terms(Phase::Descent, &gd),
        ecm.angle_terms(Phase::Ascent, &ga),
    );
    let depths = ecm.depth_terms(&z);
    let grid = CycleGrid {
        depths: &depths,
        descent_speed_mps: &vd,
        descent_angles: &da,
        ascent_speed_mps: &va,
        ascent_angles: &aa,
        pairing: Pairing::Matched,
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    };
    // A feasible cycle, so every output is a number.
    let mut found = None;
    each_cycle(ecm, &grid, |k, b, i| {
        if found.is_none() && b.feasible(i) {
            found = Some((k, *b, i));
        }
    });
    let (k, block, i) = found.expect("a feasible cycle");
    let (s, c) = grid.point(k);
    assert!(assert_lane(ecm, &s, &c, &block, i, k));
    fn up(x: &mut f64) {
        *x = f64::from_bits(x.to_bits() + 1);
    }
    let mutations: [fn(&mut CycleLanes, usize); 6] = [
        |b, i| up(&mut b.descent.oil_m3[i]),
        |b, i| up(&mut b.ascent.r_p1_m[i]),
        |b, i| up(&mut b.descent.sensors_j[i]),
        |b, i| up(&mut b.ascent.alpha_rad[i]),
        |b, i| up(&mut b.total_j[i]),
        |b, i| b.ascent.violations[i] ^= 1 << Limit::Ballast as u32,
    ];
    for (n, m) in mutations.iter().enumerate() {
        let mut b = block;
        m(&mut b, i);
        let caught = catch_unwind(AssertUnwindSafe(|| assert_lane(ecm, &s, &c, &b, i, k)));
        assert!(caught.is_err(), "mutation {n} passed the check");
    }
}

#[test]
fn the_portable_path_equals_the_dispatched_one() {
    let ecm = &models()[3];
    let (vd, gd, va, ga, z) = axes(9, true, Pairing::Cross);
    let (da, aa) = (
        ecm.angle_terms(Phase::Descent, &gd),
        ecm.angle_terms(Phase::Ascent, &ga),
    );
    let depths = ecm.depth_terms(&z);
    for pairing in [Pairing::Cross, Pairing::Matched] {
        let (va, aa) = match pairing {
            Pairing::Cross => (&va, &aa),
            Pairing::Matched => (&vd, &ecm.angle_terms(Phase::Ascent, &gd)),
        };
        let grid = CycleGrid {
            depths: &depths,
            descent_speed_mps: &vd,
            descent_angles: &da,
            ascent_speed_mps: va,
            ascent_angles: aa,
            pairing,
            current_down_mps: 0.0,
            t_add_s: 60.0,
            t_com_s: 30.0,
        };
        let (mut a, mut b) = (Vec::new(), Vec::new());
        ecm.evaluate_cycle_grid(&grid, 0..z.len(), |k, l| {
            a.extend((0..l.len).map(|i| (k + i, l.total_j[i].to_bits())))
        });
        ecm.cycle_grid_run(&grid, 0..z.len(), &mut |k, l: &CycleLanes| {
            b.extend((0..l.len).map(|i| (k + i, l.total_j[i].to_bits())))
        });
        assert_eq!(a.len(), grid.len());
        assert_eq!(a, b);
    }
}

//! The energy model against hand-worked values, the paper's claims and
//! invariants.

use approx::assert_relative_eq;
use glider_plan::model::*;

fn ecm() -> Ecm {
    Ecm::new(&Vehicle::petrel_ii()).unwrap()
}

fn sym(v: f64, g: f64, z: f64) -> CycleResult {
    ecm().evaluate(
        &CycleSetting::symmetric(v, g, z),
        &CycleConditions::default(),
    )
}

#[test]
fn attack_angle_matches_the_notes() {
    let g = ecm();
    let a_desc = g.glide().attack_angle_rad((-30f64).to_radians()).unwrap();
    let a_asc = g.glide().attack_angle_rad(30f64.to_radians()).unwrap();
    assert!((a_desc - 0.0384).abs() < 5e-5, "{a_desc}");
    assert!((a_asc + 0.0354).abs() < 5e-5, "{a_asc}");
    // Eq. 63 as printed (with tan and the -1 + sqrt form) gives the same root.
    let (kl, kd, kd0, kl0) = (381.73f64, 357.97f64, 7.65f64, -0.5f64);
    let gm = (-30f64).to_radians();
    let printed = 0.5 * kl / kd
        * gm.tan()
        * (-1.0 + (1.0 - 4.0 * kd / (kl * kl) / gm.tan() * (kd0 / gm.tan() + kl0)).sqrt());
    assert_relative_eq!(a_desc, printed, max_relative = 1e-12);
}

#[test]
fn no_steady_glide_below_about_15_3_degrees() {
    let g = ecm();
    for s in [-1.0, 1.0] {
        assert!(g.glide().attack_angle_rad(s * 15f64.to_radians()).is_none());
        assert!(
            g.glide()
                .attack_angle_rad(s * 15.5f64.to_radians())
                .is_some()
        );
    }
    let d = g.glide().min_gamma_rad(Phase::Descent).to_degrees();
    let a = g.glide().min_gamma_rad(Phase::Ascent).to_degrees();
    assert!(
        (15.0..15.5).contains(&d) && (15.0..15.5).contains(&a),
        "{d} {a}"
    );
    let r = sym(0.3, 15.0, 200.0);
    assert!(r.descent.violations.contains(Limit::SteadyGlide));
    assert!(r.ascent.violations.contains(Limit::SteadyGlide));
    assert!(r.energy.is_none());
}

#[test]
fn density_at_1000_m() {
    let v = Vehicle::petrel_ii();
    let rho = v.environment.density.density_kg_per_m3(1000.0).unwrap();
    assert!((rho - 1032.1).abs() < 0.05, "{rho}");
    assert_eq!(v.environment.density.density_kg_per_m3(0.0), Some(1022.7));
}

#[test]
fn hand_worked_cycle_at_300_m() {
    // Worked by hand from Eqs. 63-80 for V_r = 0.4 m/s, |gamma| = 35 deg,
    // z = 300 m, t_add = 600 s, t_com = 300 s.
    let e = ecm();
    let cond = CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    };
    let r = e.evaluate(&CycleSetting::symmetric(0.4, 35.0, 300.0), &cond);
    let g1 = (-35f64).to_radians();
    let (kl, kd, kd0, kl0) = (381.73f64, 357.97f64, 7.65f64, -0.5f64);
    let cot = 1.0 / g1.tan();
    let a1 = 0.5 * kl / kd
        * g1.tan()
        * (-1.0 + (1.0 - 4.0 * kd / (kl * kl) * cot * (kd0 * cot + kl0)).sqrt());
    let dm1 = (-g1.sin() * (kd0 + kd * a1 * a1) + g1.cos() * (kl0 + kl * a1)) * 0.16 / 9.8;
    let z: f64 = 300.0;
    let rho = -5.083e-12 * z.powi(4) + 1.95e-8 * z.powi(3) - 2.75e-5 * z * z + 0.02248 * z + 1022.7;
    let mb1 = dm1 + rho * (68.9 / 1022.7 - 0.27172e-6 * z) - 68.9;
    let s = r.descent.steady.unwrap();
    assert_relative_eq!(s.alpha_rad, a1, max_relative = 1e-12);
    assert_relative_eq!(s.ballast_kg, mb1, max_relative = 1e-10);
    let th = a1 + g1;
    let rp1 = (0.16 * (0.3 - 61.02 * a1)
        - 50.0 * 9.8 * (-0.00271 * th.cos() + 0.0199 * th.sin())
        - mb1 * 9.8 * 0.9 * th.cos()
        + (79.66 - 1.30) * 0.4 * a1.cos() * 0.4 * a1.sin())
        / (18.9 * 9.8 * th.cos())
        - 0.016 * th.tan();
    assert_relative_eq!(s.r_p1_m, rp1, max_relative = 1e-10);
    let t1 = z / (0.4 * 35f64.to_radians().sin());
    assert_relative_eq!(r.times.descent.unwrap(), t1, max_relative = 1e-12);
    let en = r.energy.unwrap();
    assert_relative_eq!(en.control, (2.0 * t1 + 600.0) * 2.0, max_relative = 1e-12);
    assert_relative_eq!(en.comms, 900.0, max_relative = 1e-12);
    let w = 0.4 * 35f64.to_radians().sin();
    let sensors = 0.2 * 2.0 * t1 + 2.0 * 1.92 * z * 3.0 / (30.0 + 3.0 * w);
    assert_relative_eq!(en.sensors, sensors, max_relative = 1e-12);
    let mb2 = r.ascent.steady.unwrap().ballast_kg;
    let oil = (mb1 / rho).abs() + (mb2 / 1022.7).abs();
    let eb = oil * ((0.017841 * z + 28.212) / (-1.98e-10 * z + 1.7e-6) + 5.0 / 7.5e-6);
    assert_relative_eq!(en.buoyancy, eb, max_relative = 1e-12);
    let rp0 = 50.0 * 0.00271 / 18.9;
    let rp2 = r.ascent.steady.unwrap().r_p1_m;
    let ep = 2.0 * (rp1 - rp0).abs() / 0.001 * (0.063 * 35.0 + 1.26)
        + 2.0 * (rp2 - rp0).abs() / 0.001 * (0.063 * 35.0 + 1.26);
    assert_relative_eq!(en.pitch, ep, max_relative = 1e-10);
    assert_relative_eq!(
        en.total,
        eb + ep + en.control + sensors + 900.0,
        max_relative = 1e-12
    );
}

#[test]
fn energy_rises_with_depth_and_falls_with_gamma() {
    // The paper's first claim (Section 4), at feasible points.
    for g in [25.0, 35.0, 45.0] {
        let mut last = 0.0;
        for z in [200.0, 400.0, 600.0, 800.0, 1000.0] {
            let e = sym(0.35, g, z).energy.unwrap().total;
            assert!(e > last, "|gamma| {g}: E({z}) = {e} not above {last}");
            last = e;
        }
    }
    for z in [200.0, 600.0, 1000.0] {
        let mut last = f64::INFINITY;
        for g in [20.0, 25.0, 30.0, 35.0, 40.0, 45.0] {
            let e = sym(0.35, g, z).energy.unwrap().total;
            assert!(e < last, "z {z}: E(|gamma| {g}) = {e} not below {last}");
            last = e;
        }
    }
}

#[test]
fn energy_is_u_shaped_in_speed() {
    for z in [400.0, 1000.0] {
        let es: Vec<f64> = (0..60)
            .map(|i| sym(0.2 + 0.01 * i as f64, 35.0, z).energy.unwrap().total)
            .collect();
        let (imin, _) = es
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        assert!(
            imin > 2 && imin < es.len() - 3,
            "minimum at the edge: {imin}"
        );
        assert!(es[..=imin].windows(2).all(|w| w[1] <= w[0]));
        assert!(es[imin..].windows(2).all(|w| w[1] >= w[0]));
    }
}

#[test]
fn vertical_current_changes_times_in_ned_sense() {
    let e = ecm();
    let s = CycleSetting::symmetric(0.4, 30.0, 500.0);
    let down = CycleConditions {
        current_down_mps: 0.05,
        ..Default::default()
    };
    let r0 = e.evaluate(&s, &CycleConditions::default());
    let r = e.evaluate(&s, &down);
    // A downwelling speeds the descent and slows the ascent.
    assert_relative_eq!(
        r.times.descent.unwrap(),
        500.0 / (0.2 + 0.05),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        r.times.ascent.unwrap(),
        500.0 / (0.2 - 0.05),
        max_relative = 1e-12
    );
    assert!(r.times.descent.unwrap() < r0.times.descent.unwrap());
    // Faster than the ascent can climb: never reaches the surface.
    let strong = CycleConditions {
        current_down_mps: 0.25,
        ..Default::default()
    };
    let r = e.evaluate(&s, &strong);
    assert!(r.ascent.violations.contains(Limit::VerticalSpeed));
    assert!(r.times.ascent.is_none() && r.energy.is_none());
}

#[test]
fn limits_are_reported_with_values() {
    // Deep and fast: the descent ballast exceeds 0.7 kg.
    let r = sym(0.7, 25.0, 1000.0);
    let v = r
        .descent
        .violations
        .as_slice()
        .iter()
        .find(|v| v.limit == Limit::Ballast)
        .copied()
        .unwrap();
    assert!(v.value > 0.7 && v.bound == 0.7);
    // Energy is still reported (sweeps show that region).
    assert!(r.energy.is_some() && !r.feasible());
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn finite_result(r: &CycleResult) -> bool {
        let mut ok = true;
        for p in [&r.descent, &r.ascent] {
            ok &= p.vertical_speed_mps.is_finite() && p.gamma_rad.is_finite();
            if let Some(s) = p.steady {
                ok &= [
                    s.alpha_rad,
                    s.pitch_rad,
                    s.net_mass_kg,
                    s.ballast_kg,
                    s.r_p1_m,
                    s.density_kg_per_m3,
                ]
                .iter()
                .all(|v| v.is_finite());
            }
            ok &= p
                .violations
                .as_slice()
                .iter()
                .all(|v| v.value.is_finite() && v.bound.is_finite());
        }
        let t = &r.times;
        ok &= [t.descent, t.ascent, t.navigation, t.cycle]
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0);
        ok &= r.oil_volume_m3.is_none_or(|v| v.is_finite() && v >= 0.0);
        if let Some(e) = r.energy {
            ok &= [e.buoyancy, e.pitch, e.control, e.sensors, e.comms, e.total]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0);
        }
        ok
    }

    fn setting(v1: f64, g1: f64, v2: f64, g2: f64, z: f64) -> CycleSetting {
        CycleSetting {
            descent: PhaseSetting::from_deg(v1, g1),
            ascent: PhaseSetting::from_deg(v2, g2),
            depth_m: z,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn no_nan_no_infinity_energies_non_negative(
            v1 in -2.0f64..5.0, g1 in -120.0f64..120.0,
            v2 in -2.0f64..5.0, g2 in -120.0f64..120.0,
            z in -100.0f64..12_000.0, w in -1.0f64..1.0,
            t_add in 0.0f64..1e5, t_com in 0.0f64..1e5,
        ) {
            let e = ecm();
            let cond = CycleConditions { current_down_mps: w, t_add_s: t_add, t_com_s: t_com };
            let r = e.evaluate(&setting(v1, g1, v2, g2, z), &cond);
            prop_assert!(finite_result(&r), "{r:?}");
            // Feasible means no violation anywhere, and then an energy exists.
            if r.feasible() {
                prop_assert!(r.energy.is_some());
            }
        }

        #[test]
        fn control_energy_is_linear_in_t_add(
            v in 0.2f64..0.7, g in 16.0f64..45.0, z in 50.0f64..1000.0, t_add in 0.0f64..5000.0,
        ) {
            let e = ecm();
            let s = CycleSetting::symmetric(v, g, z);
            let base = e.evaluate(&s, &CycleConditions::default()).energy.unwrap();
            let more = e.evaluate(&s, &CycleConditions { t_add_s: t_add, ..Default::default() }).energy.unwrap();
            let expected = base.control + 2.0 * t_add;
            prop_assert!((more.control - expected).abs() <= 1e-9 * expected.max(1.0));
            prop_assert!((more.total - base.total - 2.0 * t_add).abs() <= 1e-9 * more.total);
        }

        #[test]
        fn a_stricter_limit_never_makes_a_point_feasible(
            v1 in 0.1f64..0.8, g1 in 15.0f64..45.0, v2 in 0.1f64..0.8, g2 in 15.0f64..45.0,
            z in 50.0f64..1000.0, shrink_b in 0.0f64..0.5, shrink_lo in 0.0f64..0.02, shrink_hi in 0.0f64..0.02,
        ) {
            let loose = ecm();
            let mut v = Vehicle::petrel_ii();
            v.limits.ballast_max_kg *= 1.0 - shrink_b;
            v.limits.r_p1_min_m += shrink_lo;
            v.limits.r_p1_max_m -= shrink_hi;
            let strict = Ecm::new(&v).unwrap();
            let s = setting(v1, g1, v2, g2, z);
            let c = CycleConditions::default();
            let (a, b) = (loose.evaluate(&s, &c), strict.evaluate(&s, &c));
            prop_assert!(!b.feasible() || a.feasible());
            // Limits change feasibility only, never the physics.
            prop_assert_eq!(a.energy, b.energy);
        }
    }
}

#[test]
fn figure_9_energy_is_u_shaped_in_the_north_current() {
    // Fixed ground speed 0.2 m/s north, heading north, no roll: V_r =
    // (V_i1 - V_f1) / cos(gamma). Energy per cycle falls, then rises, with V_f1.
    for (g, z) in [(25.0f64, 400.0), (30.0, 600.0), (35.0, 1000.0)] {
        let es: Vec<f64> = (0..=60)
            .map(|i| {
                let vf1 = -0.5 + 0.01 * i as f64;
                let vr = (0.2 - vf1) / g.to_radians().cos();
                sym(vr, g, z).energy.unwrap().total
            })
            .collect();
        let (imin, _) = es
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        assert!(
            imin > 2 && imin < es.len() - 3,
            "|gamma| {g} z {z}: minimum at the edge ({imin})"
        );
        assert!(es[..=imin].windows(2).all(|w| w[1] <= w[0]));
        assert!(es[imin..].windows(2).all(|w| w[1] >= w[0]));
    }
}

/// The search's lean cycle cost is the full evaluation's numbers, bit for
/// bit, where the cycle is within every limit, and its lists of broken
/// limits where it is not: on four
/// models (bare, margins, a density table, the Seaglider), inside the
/// usual box and far outside it.
#[test]
fn cycle_cost_is_evaluate_bit_for_bit() {
    let petrel = Vehicle::petrel_ii();
    let seaglider = Vehicle::builtin("seaglider").unwrap();
    let table = DensityModel::Table(DensityTable {
        depth_m: vec![0.0, 100.0, 400.0, 1200.0],
        density_kg_per_m3: vec![1021.0, 1024.5, 1027.0, 1031.0],
    });
    let models = [
        Ecm::new(&petrel).unwrap(),
        Ecm::with_margins(&petrel, None, Margins::default()).unwrap(),
        Ecm::with_density(&petrel, Some(table)).unwrap(),
        Ecm::with_margins(&seaglider, None, Margins::default()).unwrap(),
    ];
    let mut seed = 12345u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for (m, ecm) in models.iter().enumerate() {
        for wide in [false, true] {
            let (mut feasible, n) = (0, 3000);
            for k in 0..n {
                let (v, g, z, w) = if wide {
                    ((-0.1, 1.5), (-0.2, 1.9), (-50.0, 1500.0), (-0.3, 0.3))
                } else {
                    ((0.1, 0.8), (0.26, 0.79), (50.0, 1000.0), (-0.01, 0.01))
                };
                let s = CycleSetting {
                    descent: PhaseSetting {
                        speed_mps: uniform(v.0, v.1),
                        gamma_rad: uniform(g.0, g.1),
                    },
                    ascent: PhaseSetting {
                        speed_mps: uniform(v.0, v.1),
                        gamma_rad: uniform(g.0, g.1),
                    },
                    depth_m: uniform(z.0, z.1),
                };
                let c = CycleConditions {
                    current_down_mps: uniform(w.0, w.1),
                    t_add_s: 600.0,
                    t_com_s: 300.0,
                };
                let full = ecm.evaluate(&s, &c);
                let lean = ecm.cycle_cost(&s, &c);
                assert_eq!(lean.is_ok(), full.feasible(), "model {m} point {k}");
                match (&lean, CycleCost::of(&full)) {
                    (Ok(lean), Ok(full)) => {
                        let bits = |c: &CycleCost| {
                            [c.total_j, c.descent_s, c.ascent_s]
                                .into_iter()
                                .chain(c.horizontal_speed_mps)
                                .map(f64::to_bits)
                                .collect::<Vec<u64>>()
                        };
                        assert_eq!(bits(lean), bits(&full), "model {m} point {k}");
                    }
                    // The same limits, values and bounds, in the same order.
                    (Err(lean), Err(full)) => {
                        for (a, b) in [(&lean.descent, &full.descent), (&lean.ascent, &full.ascent)]
                        {
                            let key = |v: &Violations| {
                                v.as_slice()
                                    .iter()
                                    .map(|x| (x.limit, x.value.to_bits(), x.bound.to_bits()))
                                    .collect::<Vec<_>>()
                            };
                            assert_eq!(key(a), key(b), "model {m} point {k}");
                        }
                    }
                    _ => panic!("model {m} point {k}: one side feasible"),
                }
                feasible += usize::from(lean.is_ok());
            }
            // Both sides of the limits are exercised in the usual box; the
            // wide one is nearly all outside them.
            if wide {
                assert!(feasible < n / 10, "model {m}: {feasible} of {n}");
            } else {
                assert!(
                    feasible > n / 50 && feasible < n - n / 50,
                    "model {m}: {feasible} of {n}"
                );
            }
        }
    }
}

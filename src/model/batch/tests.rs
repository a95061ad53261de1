//! Tests of the block evaluator: every lane bit for bit what the scalar model gives.

use super::*;
use crate::model::{DensityTable, Margins, Vehicle};

/// A small deterministic generator (no dependency, same points on every machine).
pub(crate) struct Lcg(pub(crate) u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

pub(crate) fn same(a: f64, b: Option<f64>, what: &str, k: usize) {
    match b {
        None => assert!(
            a.is_nan(),
            "{what} at {k}: {a} where the scalar model has None"
        ),
        Some(b) => assert_eq!(a.to_bits(), b.to_bits(), "{what} at {k}: {a} vs {b}"),
    }
}

/// Asserts that lane `i` of `b` is `Ecm::evaluate(s, c)` bit for bit
/// (`k` names the point in messages); returns whether it is feasible.
pub(crate) fn assert_lane(
    ecm: &Ecm,
    s: &CycleSetting,
    c: &CycleConditions,
    b: &CycleLanes,
    i: usize,
    k: usize,
) -> bool {
    let r = ecm.evaluate(s, c);
    assert_eq!(b.feasible(i), r.feasible(), "feasible at {k}");
    for (lanes, p, set) in [
        (&b.descent, &r.descent, &s.descent),
        (&b.ascent, &r.ascent, &s.ascent),
    ] {
        let bits = p
            .violations
            .as_slice()
            .iter()
            .fold(0, |m, v| m | bit(v.limit));
        assert_eq!(
            lanes.violations[i], bits,
            "violations at {k}: {:?}",
            p.violations
        );
        same(lanes.speed_mps[i], Some(p.speed_mps), "speed", k);
        same(lanes.gamma_rad[i], Some(p.gamma_rad), "gamma", k);
        same(
            lanes.vertical_speed_mps[i],
            Some(p.vertical_speed_mps),
            "w",
            k,
        );
        same(
            lanes.horizontal_speed_mps[i],
            Some(p.horizontal_speed_mps),
            "u",
            k,
        );
        let st = p.steady;
        same(lanes.alpha_rad[i], st.map(|s| s.alpha_rad), "alpha", k);
        same(lanes.pitch_rad[i], st.map(|s| s.pitch_rad), "pitch", k);
        same(lanes.ballast_kg[i], st.map(|s| s.ballast_kg), "m_b", k);
        same(
            lanes.density_kg_per_m3[i],
            st.map(|s| s.density_kg_per_m3),
            "rho",
            k,
        );
        same(lanes.r_p1_m[i], st.map(|s| s.r_p1_m), "r_p1", k);
        let e = ecm.phase_energy(p, set, s.depth_m);
        same(lanes.time_s[i], e.time_s, "time", k);
        same(lanes.oil_m3[i], e.oil_m3, "oil", k);
        same(lanes.pitch_j[i], e.pitch_j, "pitch_j", k);
        same(lanes.sensors_j[i], e.sensors_j, "sensors_j", k);
    }
    same(b.depth_m[i], Some(s.depth_m), "z", k);
    same(b.oil_volume_m3[i], r.oil_volume_m3, "oil volume", k);
    same(b.navigation_s[i], r.times.navigation, "navigation", k);
    same(b.cycle_s[i], r.times.cycle, "cycle", k);
    let e = r.energy;
    same(b.buoyancy_j[i], e.map(|e| e.buoyancy), "E_b", k);
    same(b.pitch_j[i], e.map(|e| e.pitch), "E_p", k);
    same(b.control_j[i], e.map(|e| e.control), "E_c", k);
    same(b.sensors_j[i], e.map(|e| e.sensors), "E_d", k);
    same(b.comms_j[i], e.map(|e| e.comms), "E_com", k);
    same(b.total_j[i], e.map(|e| e.total), "E", k);
    r.feasible()
}

/// Asserts that lane `i` of `p` is `Ecm::phase_terms` at `set`, `z`,
/// `w` bit for bit (`k` names the point); returns whether the phase
/// keeps its own limits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn assert_phase_lane(
    ecm: &Ecm,
    phase: Phase,
    set: &PhaseSetting,
    z: f64,
    w: f64,
    p: &PhaseLanes,
    i: usize,
    k: usize,
) -> bool {
    let t = ecm.phase_terms(phase, set, z, w);
    let bits = t
        .glide
        .violations
        .as_slice()
        .iter()
        .fold(0, |m, x| m | bit(x.limit));
    assert_eq!(p.violations[i], bits, "{phase:?} at {k}");
    let g = &t.glide;
    same(p.speed_mps[i], Some(g.speed_mps), "speed", k);
    same(p.gamma_rad[i], Some(g.gamma_rad), "gamma", k);
    same(p.vertical_speed_mps[i], Some(g.vertical_speed_mps), "w", k);
    same(
        p.horizontal_speed_mps[i],
        Some(g.horizontal_speed_mps),
        "u",
        k,
    );
    let st = g.steady;
    same(p.alpha_rad[i], st.map(|s| s.alpha_rad), "alpha", k);
    same(p.pitch_rad[i], st.map(|s| s.pitch_rad), "pitch", k);
    same(p.ballast_kg[i], st.map(|s| s.ballast_kg), "m_b", k);
    same(
        p.density_kg_per_m3[i],
        st.map(|s| s.density_kg_per_m3),
        "rho",
        k,
    );
    same(p.r_p1_m[i], st.map(|s| s.r_p1_m), "r_p1", k);
    same(p.time_s[i], t.time_s, "time", k);
    same(p.oil_m3[i], t.oil_m3, "oil", k);
    same(p.pitch_j[i], t.pitch_j, "pitch_j", k);
    same(p.sensors_j[i], t.sensors_j, "sensors_j", k);
    bits == 0
}

/// Every lane equals `Ecm::evaluate` and `Ecm::phase_terms` bit for bit.
fn check(ecm: &Ecm, n: usize, seed: u64, wide: bool) -> (usize, usize) {
    let mut g = Lcg(seed);
    let mut col = |lo: f64, hi: f64| -> Vec<f64> { (0..n).map(|_| g.range(lo, hi)).collect() };
    // `wide` reaches past every limit: stalls, negative speeds and
    // depths, angles beyond 90 degrees, dives past the density model.
    let (vd, gd, va, ga, z, w) = if wide {
        (
            col(-0.1, 1.5),
            col(-0.2, 1.9),
            col(-0.1, 1.5),
            col(0.0, 1.7),
            col(-50.0, 1500.0),
            col(-0.3, 0.3),
        )
    } else {
        (
            col(0.1, 0.8),
            col(0.26, 0.79),
            col(0.1, 0.8),
            col(0.26, 0.79),
            col(50.0, 1000.0),
            col(-0.01, 0.01),
        )
    };
    let cols = CycleColumns {
        descent_speed_mps: Column::Values(&vd),
        descent_gamma_rad: Column::Values(&gd),
        ascent_speed_mps: Column::Values(&va),
        ascent_gamma_rad: Column::Values(&ga),
        depth_m: Column::Values(&z),
        current_down_mps: Column::Values(&w),
        t_add_s: Column::Const(600.0),
        t_com_s: Column::Const(300.0),
    };
    let (mut seen, mut feasible) = (0, 0);
    // An odd start and end: partial blocks at both ends.
    ecm.evaluate_lanes(&cols, 3..n - 2, |start, b| {
        for i in 0..b.len {
            let k = start + i;
            seen += 1;
            let (s, c) = cols.point(k);
            feasible += usize::from(assert_lane(ecm, &s, &c, b, i, k));
        }
    });
    assert_eq!(seen, n - 5);
    (seen, feasible)
}

/// The models the bit-for-bit tests run: bare, with margins, with a
/// density table (to 1200 m), and the Seaglider.
pub(crate) fn models() -> [Ecm; 4] {
    let petrel = Vehicle::petrel_ii();
    // SG561 with its VBD range (0.42 kg), not the built-in's MAX_BUOY cap
    // (0.1542 kg): under the cap only 3.5 % of the random grids are
    // feasible, too few to exercise both sides of the boundary.
    let mut seaglider = Vehicle::builtin("seaglider").unwrap();
    seaglider.limits.ballast_max_kg = 0.42;
    let table = DensityModel::Table(DensityTable {
        depth_m: vec![0.0, 100.0, 400.0, 1200.0],
        density_kg_per_m3: vec![1021.0, 1024.5, 1027.0, 1031.0],
    });
    [
        Ecm::new(&petrel).unwrap(),
        Ecm::with_margins(&petrel, None, Margins::default()).unwrap(),
        Ecm::with_density(&petrel, Some(table)).unwrap(),
        Ecm::with_margins(&seaglider, None, Margins::default()).unwrap(),
    ]
}

#[test]
fn lanes_equal_the_scalar_model_bit_for_bit() {
    for (m, ecm) in models().iter().enumerate() {
        let (n, ok) = check(ecm, 4001, 7 + m as u64, false);
        // Both sides of the feasibility boundary are exercised.
        assert!(
            ok > n / 20 && ok < n - n / 20,
            "model {m}: {ok} of {n} feasible"
        );
        let (n, ok) = check(ecm, 4001, 100 + m as u64, true);
        assert!(
            ok < n / 2,
            "model {m}: {ok} of {n} feasible in the wide box"
        );
    }
}

#[test]
fn phase_lanes_equal_phase_terms_bit_for_bit() {
    let ecm = Ecm::with_margins(&Vehicle::petrel_ii(), None, Margins::default()).unwrap();
    let mut g = Lcg(42);
    let n = 2003;
    let v: Vec<f64> = (0..n).map(|_| g.range(-0.1, 1.2)).collect();
    let gam: Vec<f64> = (0..n).map(|_| g.range(0.0, 1.8)).collect();
    let mut feasible = 0;
    for phase in [Phase::Descent, Phase::Ascent] {
        for (z, w) in [(1.0, 0.0), (350.0, 0.004), (1400.0, -0.02)] {
            let q = PhaseColumns {
                phase,
                speed_mps: Column::Values(&v),
                gamma_rad: Column::Values(&gam),
                depth_m: z,
                current_down_mps: w,
            };
            let mut seen = 0;
            ecm.evaluate_phase_lanes(&q, 1..n, |start, len, p| {
                for i in 0..len {
                    let k = start + i;
                    seen += 1;
                    let set = PhaseSetting {
                        speed_mps: v[k],
                        gamma_rad: gam[k],
                    };
                    let ok = assert_phase_lane(&ecm, phase, &set, z, w, p, i, k);
                    feasible += usize::from(ok);
                }
            });
            assert_eq!(seen, n - 1);
        }
    }
    assert!(feasible > 100, "{feasible}");
}

#[test]
fn the_portable_path_equals_the_dispatched_one() {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let v: Vec<f64> = (0..103).map(|i| 0.1 + 0.007 * i as f64).collect();
    let cols = CycleColumns {
        descent_speed_mps: Column::Values(&v),
        descent_gamma_rad: Column::Const(0.4),
        ascent_speed_mps: Column::Values(&v),
        ascent_gamma_rad: Column::Const(0.45),
        depth_m: Column::Const(700.0),
        current_down_mps: Column::Const(0.0),
        t_add_s: Column::Const(0.0),
        t_com_s: Column::Const(0.0),
    };
    let mut a = Vec::new();
    ecm.evaluate_lanes(&cols, 0..103, |_, b| {
        a.extend_from_slice(&b.total_j[..b.len])
    });
    let mut b = Vec::new();
    ecm.lanes_run(&cols, 0..103, &mut |_, l: &CycleLanes| {
        b.extend_from_slice(&l.total_j[..l.len])
    });
    assert_eq!(a.len(), 103);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    // A hand check of one lane against the scalar model's total.
    let (s, c) = cols.point(50);
    assert_eq!(a[50], ecm.evaluate(&s, &c).energy.unwrap().total);
}

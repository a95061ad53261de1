//! Issue 21's blocker: a vehicle made from SG249's own `.nc` alone must
//! need, at the speed and glide angle SG249 flew, the buoyancy its VBD gave
//! it (the basestation's `buoyancy`, from `vbdCC`, volmax, mass, hull
//! compressibility and the in-situ density), and its ballast cap must let
//! it dive as SG249 dived.

use crate::common::*;

/// The steady glide's buoyancy (N) at speed `v` (m/s) and glide angle
/// `gamma` (rad, magnitude) for lift K_L alpha V^2 and drag
/// (K_D0 + K_D alpha^2) V^2: D / L = tan(gamma), the smaller alpha.
fn needed_n(v: f64, gamma: f64, k_l: f64, k_d: f64, k_d0: f64) -> f64 {
    let t = gamma.tan();
    let disc = (k_l * t).powi(2) - 4.0 * k_d * k_d0;
    let alpha = (k_l * t - disc.max(0.0).sqrt()) / (2.0 * k_d);
    k_l * alpha * v * v / gamma.cos()
}

/// (speed m/s, |glide angle| rad, |buoyancy| kg, descending) of a dive's
/// mid-water records of `sg249_flight.csv` (50 m below the surface to 50 m
/// above the deepest, speed over 5 cm/s).
fn flown(dive: u32) -> Vec<(f64, f64, f64, bool)> {
    records(dive, |z, deepest| z > 50.0 && z < deepest - 50.0)
}

/// The records of a dive whose depth and the dive's deepest pass `keep`.
fn records(dive: u32, keep: impl Fn(f64, f64) -> bool) -> Vec<(f64, f64, f64, bool)> {
    let text =
        std::fs::read_to_string(shared_data().join("seaglider-sg249/sg249_flight.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (cd, cz, cs, cg, cb) = (
        col("dive"),
        col("depth"),
        col("speed"),
        col("glide_angle"),
        col("buoyancy"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .filter(|r: &Vec<f64>| r[cd] == dive as f64 && r[cb].is_finite())
        .collect();
    let deepest = rows.iter().map(|r| r[cz]).fold(0.0, f64::max);
    rows.iter()
        .filter(|r| keep(r[cz], deepest) && r[cs] > 5.0)
        .map(|r| {
            (
                r[cs] / 100.0,
                r[cg].abs().to_radians(),
                r[cb].abs() / 1000.0,
                r[cg] < 0.0,
            )
        })
        .collect()
}

/// As `flown`, the records at 5-20 m.
fn shallow(dive: u32) -> Vec<(f64, f64, f64, bool)> {
    records(dive, |z, _| z > 5.0 && z < 20.0)
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

#[test]
fn sg249_needs_the_buoyancy_it_flew_with_and_its_cap_allows_it() {
    let dir = tempfile::tempdir().unwrap();
    for dive in 10..=15u32 {
        let nc = shared_data().join(format!("seaglider-sg249/nc/p{:07}.nc", 2490000 + dive));
        let out = dir.path().join(format!("{dive}.json"));
        let o = run(&[
            "vehicle",
            "from-seaglider",
            "--log",
            nc.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let said = format!("{}{}", stdout(&o), stderr(&o));
        assert!(said.contains("hd_s = 0"), "{said}");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let h = &v["hydrodynamics"];
        let k = |n: &str| h[n].as_f64().unwrap();
        let (k_l, k_d, k_d0) = (
            k("k_l_kg_per_m_rad"),
            k("k_d_kg_per_m_rad2"),
            k("k_d0_kg_per_m"),
        );
        let g = v["environment"]["gravity_mps2"].as_f64().unwrap();
        let rec = flown(dive);
        assert!(rec.len() > 300, "dive {dive}: {}", rec.len());
        let ratio = |down: bool| {
            median(
                rec.iter()
                    .filter(|r| r.3 == down)
                    .map(|&(s, gm, b, _)| needed_n(s, gm, k_l, k_d, k_d0) / g / b)
                    .collect(),
            )
        };
        let (down, up) = (ratio(true), ratio(false));
        eprintln!("dive {dive}: needed / flown buoyancy descent {down:.4} climb {up:.4}");
        // Measured 0.996-1.002 (the basestation's g is 9.82, ours 9.8);
        // the pilot's $HD_* read with hd_s = -1/4 gave 1.27-1.30.
        for r in [down, up] {
            assert!((r - 1.0).abs() < 0.01, "dive {dive}: {r}");
        }
        // Measured 0.85-1.07: where under 1, the VBD range (half the vbdCC
        // span one dive flew, no vbd_*_cnts in SG249's files) binds, not
        // $MAX_BUOY. The cap, in the model's frame (ballast zero where the hull is
        // neutral in its surface water), lets the plan start a dive as heavy
        // as the glider did: $MAX_BUOY 110-120 cc below $C_VBD plus the
        // neutral point's 190-230 cc above it, against the basestation's
        // buoyancy on the descent's first 5-20 m.
        let cap = v["limits"]["ballast_max_kg"].as_f64().unwrap();
        let heavy = median(
            shallow(dive)
                .into_iter()
                .filter(|r| r.3)
                .map(|r| r.2)
                .collect(),
        );
        eprintln!("dive {dive}: ballast cap {cap:.4} kg, flown descent at 5-20 m {heavy:.4} kg");
        assert!(
            cap >= 0.8 * heavy && cap <= 1.3 * heavy,
            "dive {dive}: cap {cap} flown {heavy}"
        );
    }
}

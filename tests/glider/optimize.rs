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

/// Dense brute force over (V1, |gamma1|, V2, |gamma2|, z): a full 5-D grid,
/// then a 7^5 grid spanning one coarse step either side of its best point.
fn brute_asymmetric(ecm: &Ecm, leg: &Leg, n: usize, nz: usize) -> f64 {
    let b = bounds();
    let zr = (b.depth_m.0, b.depth_m.1.min(leg.depth_cap_m));
    let steps = [
        (b.speed_mps.1 - b.speed_mps.0) / (n - 1) as f64,
        (b.gamma_rad.1 - b.gamma_rad.0) / (n - 1) as f64,
        (b.speed_mps.1 - b.speed_mps.0) / (n - 1) as f64,
        (b.gamma_rad.1 - b.gamma_rad.0) / (n - 1) as f64,
        (zr.1 - zr.0) / (nz - 1) as f64,
    ];
    let energy = |x: [f64; 5]| -> Option<f64> {
        let s = CycleSetting {
            descent: PhaseSetting {
                speed_mps: x[0],
                gamma_rad: x[1],
            },
            ascent: PhaseSetting {
                speed_mps: x[2],
                gamma_rad: x[3],
            },
            depth_m: x[4],
        };
        fly_leg(ecm, leg, &s, &cond())
            .ok()
            .map(|f| f.energy_j.total)
    };
    let mut best = (f64::INFINITY, [0.0; 5]);
    for k in 0..nz {
        let z = lin(zr.0, zr.1, nz, k);
        for i1 in 0..n {
            for j1 in 0..n {
                let d = PhaseSetting {
                    speed_mps: lin(b.speed_mps.0, b.speed_mps.1, n, i1),
                    gamma_rad: lin(b.gamma_rad.0, b.gamma_rad.1, n, j1),
                };
                // Skip descents that break a limit on their own.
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
                        let x = [
                            d.speed_mps,
                            d.gamma_rad,
                            lin(b.speed_mps.0, b.speed_mps.1, n, i2),
                            lin(b.gamma_rad.0, b.gamma_rad.1, n, j2),
                            z,
                        ];
                        if let Some(e) = energy(x)
                            && e < best.0
                        {
                            best = (e, x);
                        }
                    }
                }
            }
        }
    }
    let lo = [
        b.speed_mps.0,
        b.gamma_rad.0,
        b.speed_mps.0,
        b.gamma_rad.0,
        zr.0,
    ];
    let hi = [
        b.speed_mps.1,
        b.gamma_rad.1,
        b.speed_mps.1,
        b.gamma_rad.1,
        zr.1,
    ];
    let centre = best.1;
    for idx in 0..7usize.pow(5) {
        let mut x = [0.0; 5];
        let mut r = idx;
        for d in 0..5 {
            let o = (r % 7) as f64 / 3.0 - 1.0;
            r /= 7;
            x[d] = (centre[d] + o * steps[d]).clamp(lo[d], hi[d]);
        }
        if let Some(e) = energy(x)
            && e < best.0
        {
            best = (e, x);
        }
    }
    best.0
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

fn write(dir: &std::path::Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const BASE: &str = r#"{
  "name": "test",
  "bounds": {"speed_mps": [0.1, 0.8], "gamma_deg": [15, 45], "depth_m": [50, 1000]},
  "current": {"uniform": {"north_mps": -0.1, "east_mps": 0.05}},
  "waypoints": [{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1, "max_depth_m": 600}],
  "objective": {"minimize": "energy"}
}"#;

#[test]
fn optimize_writes_plan_and_geojson() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.json", BASE);
    let plan = dir.path().join("plan.json");
    let geo = dir.path().join("route.geojson");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--output",
        plan.to_str().unwrap(),
        "--geojson",
        geo.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("total:"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    assert_eq!(v["status"], "optimal");
    let leg = &v["legs"][0];
    // Haversine length of the leg, by hand: 15.34 km.
    assert!(
        (leg["length_m"].as_f64().unwrap() - 15_340.0).abs() < 10.0,
        "{}",
        leg["length_m"]
    );
    assert!(leg["depth_m"].as_f64().unwrap() <= 600.0 + 1e-9);
    for k in [
        "speed_mps",
        "gamma_deg",
        "pitch_deg",
        "ballast_kg",
        "oil_ml",
        "r_p1_m",
        "heading_deg",
    ] {
        assert!(
            leg["descent"][k].is_number() && leg["ascent"][k].is_number(),
            "{k}"
        );
    }
    assert!(leg["descent"]["gamma_deg"].as_f64().unwrap() < 0.0);
    assert!(leg["descent"]["ballast_kg"].as_f64().unwrap().abs() <= 0.7);
    let e = leg["energy_j"].as_f64().unwrap();
    let sum: f64 = ["buoyancy", "pitch", "control", "sensors", "comms"]
        .iter()
        .map(|k| leg["energy_breakdown_j"][k].as_f64().unwrap())
        .sum();
    assert!(rel(sum, e) < 1e-9);
    assert!(rel(v["total"]["energy_j"].as_f64().unwrap(), e) < 1e-12);
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geo).unwrap()).unwrap();
    assert_eq!(g["type"], "FeatureCollection");
    assert_eq!(g["features"][0]["geometry"]["coordinates"][0][0], 112.0);
}

#[test]
fn plans_are_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let m = crate::common::repo()
        .join("missions")
        .join("counter-current-grid.json");
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let p = dir.path().join(format!("plan{threads}.json"));
        let o = std::process::Command::new(bin())
            .args([
                "optimize",
                m.to_str().unwrap(),
                "--output",
                p.to_str().unwrap(),
                "--quiet",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        outs.push(std::fs::read(&p).unwrap());
    }
    assert_eq!(outs[0], outs[1]);
}

#[test]
fn bad_missions_exit_2_with_path_and_line_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(String, &str)> = vec![
        (BASE.replace("\"name\": \"test\",", ""), "name"),
        (
            BASE.replace("\"symmetric\"", "\"x\"")
                .replace("\"objective\"", "\"objectiv\""),
            "objectiv",
        ),
        (
            BASE.replace(
                ", {\"lat\": 18.1, \"lon\": 112.1, \"max_depth_m\": 600}",
                "",
            ),
            "waypoints",
        ),
        (
            BASE.replace(
                "{\"lat\": 18.1, \"lon\": 112.1, \"max_depth_m\": 600}",
                "{\"lat\": 18.0, \"lon\": 112.0}",
            ),
            "waypoints[1]",
        ),
        (
            BASE.replace("\"lat\": 18.1", "\"lat\": 91.0"),
            "waypoints[1].lat",
        ),
        (BASE.replace("[0.1, 0.8]", "[0.8, 0.1]"), "bounds.speed_mps"),
        (BASE.replace("[0.1, 0.8]", "[]"), "bounds.speed_mps"),
        (BASE.replace("-0.1", "NaN"), "current"),
        (
            BASE.replace("\"north_mps\": -0.1", "\"north_mps\": \"fast\""),
            "current.uniform.north_mps",
        ),
        (
            BASE.replace(
                "{\"uniform\": {\"north_mps\": -0.1, \"east_mps\": 0.05}}",
                "{\"grid\": {\"file\": \"g.json\"}}",
            ),
            "current.grid.file",
        ),
    ];
    // A grid that stops short of the route.
    write(
        dir.path(),
        "g.json",
        r#"{"lat": [17.0, 18.05], "lon": [111.0, 113.0], "north_mps": [[0, 0], [0, 0]], "east_mps": [[0, 0], [0, 0]]}"#,
    );
    for (text, path) in cases {
        let m = write(dir.path(), "bad.json", &text);
        let out = dir.path().join("plan.json");
        let o = run(&[
            "optimize",
            m.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{path}: {err}");
        assert!(err.contains("bad.json:"), "{path}: {err}");
        assert!(err.contains(path), "expected `{path}` in: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{path}: an output was written");
    }
}

#[test]
fn infeasible_leg_is_reported_and_the_rest_planned() {
    let dir = tempfile::tempdir().unwrap();
    // A 0.9 m/s eastward current east of y = 10 km (a grid in x/y): the
    // first leg runs east with it, the second north across it.
    write(
        dir.path(),
        "g.json",
        r#"{"x_m": [-1000, 30000], "y_m": [-1000, 10000, 10001, 30000],
        "north_mps": [[0, 0, 0, 0], [0, 0, 0, 0]], "east_mps": [[0, 0, 0.9, 0.9], [0, 0, 0.9, 0.9]]}"#,
    );
    let m = write(
        dir.path(),
        "m.json",
        r#"{"name": "x", "current": {"grid": {"file": "g.json"}},
        "waypoints": [{"x_m": 0, "y_m": 0}, {"x_m": 0, "y_m": 12000}, {"x_m": 20000, "y_m": 12000}]}"#,
    );
    let out = dir.path().join("plan.json");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["legs"][0]["feasible"], true);
    assert_eq!(v["legs"][1]["feasible"], false);
    let why = v["legs"][1]["reason"].as_str().unwrap();
    assert!(
        why.contains("cross-current") && why.contains("exceeds"),
        "{why}"
    );
}

fn small_mission(objective: Objective) -> Mission {
    let legs: Vec<Leg> = [
        (0.1, 0.0, 15_000.0, 10.0, 1000.0),
        (-0.1, 0.05, 20_000.0, 80.0, 500.0),
        (0.0, -0.15, 12_000.0, 300.0, 1000.0),
    ]
    .iter()
    .enumerate()
    .map(|(i, &(n, e, l, b, c))| {
        let mut g = leg(n, e, l, b, c);
        g.index = i;
        g
    })
    .collect();
    Mission {
        name: "budget".into(),
        legs,
        cond: cond(),
        bounds: bounds(),
        symmetric: false,
        objective,
        baseline: CycleSetting::symmetric(0.35, 25.0, 1000.0),
        start_s: None,
        ocean: Default::default(),
        leg_caps_m: Default::default(),
        route: Default::default(),
        origin: Default::default(),
        waypoint_names: Default::default(),
        zones: Default::default(),
    }
}

fn plan(objective: Objective) -> Plan {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    plan_mission(
        &ecm,
        &small_mission(objective),
        &SearchSettings::default(),
        &|| {},
    )
    .unwrap()
}

/// The exact allocation by hand: start every leg at its fastest point and
/// buy back energy along the hull segments, best rate first.
fn greedy_deadline(curves: &[TradeoffCurve], deadline: f64) -> f64 {
    let mut t: f64 = curves.iter().map(|c| c.min_time_s()).sum();
    let mut e: f64 = curves.iter().map(|c| c.points[0].energy_j.total).sum();
    let mut segs: Vec<(f64, f64, f64)> = Vec::new();
    for c in curves {
        for w in c.points.windows(2) {
            let dt = w[1].time_s - w[0].time_s;
            let de = w[0].energy_j.total - w[1].energy_j.total;
            segs.push((de / dt, dt, de));
        }
    }
    segs.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (rate, dt, _) in segs {
        let take = dt.min((deadline - t).max(0.0));
        t += take;
        e -= rate * take;
    }
    e
}

#[test]
fn deadline_allocation_is_the_exact_lp_optimum() {
    let free = plan(Objective::Energy);
    let fastest = plan(Objective::TimeWithBattery(1e12));
    assert_eq!(free.status, PlanStatus::Optimal);
    // A deadline halfway between the fastest and the least-energy plan.
    let d = 0.5 * (free.time_s.unwrap() + fastest.time_s.unwrap());
    let p = plan(Objective::EnergyWithDeadline(d));
    assert_eq!(p.status, PlanStatus::Optimal);
    assert!(
        p.time_s.unwrap() <= d * (1.0 + 1e-9),
        "{} > {d}",
        p.time_s.unwrap()
    );
    assert!(p.energy_j.unwrap() >= free.energy_j.unwrap());
    // At most one leg is split, and the plan says which.
    let split = p
        .legs
        .iter()
        .filter(|l| l.parts.as_ref().unwrap().len() > 1)
        .count();
    assert!(split <= 1);
    // Same energy as the exact greedy allocation over the same curves.
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let m = small_mission(Objective::Energy);
    let curves: Vec<TradeoffCurve> = m
        .legs
        .iter()
        .map(|l| {
            let flights = glider_plan::plan::allocate::TIME_PRICES_W
                .iter()
                .filter_map(|&mu| {
                    let mut b = m.bounds;
                    b.depth_m.1 = b.depth_m.1.min(l.depth_cap_m);
                    let pr = LegProblem {
                        model: &ecm,
                        leg: l,
                        cond: m.cond,
                        bounds: b,
                        symmetric: false,
                        time_weight_w: mu,
                    };
                    optimize_leg(&pr, &SearchSettings::default()).best.ok()
                })
                .collect();
            TradeoffCurve::from_flights(flights)
        })
        .collect();
    let exact = greedy_deadline(&curves, d);
    assert!(
        rel(p.energy_j.unwrap(), exact) < 1e-6,
        "LP {} vs greedy {exact}",
        p.energy_j.unwrap()
    );
}

#[test]
fn impossible_budgets_are_statuses_with_shortfalls() {
    let fastest = plan(Objective::TimeWithBattery(1e12));
    let p = plan(Objective::EnergyWithDeadline(0.5 * fastest.time_s.unwrap()));
    assert_eq!(p.status, PlanStatus::DeadlineMissed);
    assert!(rel(p.shortfall.unwrap(), 0.5 * fastest.time_s.unwrap()) < 1e-9);
    assert!(rel(p.time_s.unwrap(), fastest.time_s.unwrap()) < 1e-9);
    let free = plan(Objective::Energy);
    let p = plan(Objective::TimeWithBattery(0.8 * free.energy_j.unwrap()));
    assert_eq!(p.status, PlanStatus::BatteryShort);
    assert!(rel(p.shortfall.unwrap(), 0.2 * free.energy_j.unwrap()) < 1e-9);
    // A battery that suffices: time falls as the battery grows.
    let mid = plan(Objective::TimeWithBattery(1.1 * free.energy_j.unwrap()));
    assert_eq!(mid.status, PlanStatus::Optimal);
    assert!(mid.energy_j.unwrap() <= 1.1 * free.energy_j.unwrap() * (1.0 + 1e-9));
    assert!(
        mid.time_s.unwrap() < free.time_s.unwrap()
            && mid.time_s.unwrap() >= fastest.time_s.unwrap()
    );
}

#[test]
fn schema_lists_the_mission_fields() {
    let o = run(&["schema", "mission"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let props = &v["properties"];
    for k in [
        "name",
        "vehicle",
        "surface",
        "bounds",
        "symmetric",
        "current",
        "waypoints",
        "objective",
        "baseline",
    ] {
        assert!(props.get(k).is_some(), "{k}");
    }
}

#[test]
fn example_missions_plan() {
    for (m, code) in [
        ("scs-transect", 0),
        ("counter-current-grid", 0),
        ("deadline", 0),
        ("battery", 0),
    ] {
        let p = crate::common::repo()
            .join("missions")
            .join(format!("{m}.json"));
        let o = run(&["optimize", p.to_str().unwrap(), "--quiet", "--json"]);
        assert_eq!(o.status.code(), Some(code), "{m}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["status"], "optimal", "{m}");
        // The optimum never loses to the fixed baseline.
        assert!(
            v["baseline"]["saving_percent"].as_f64().unwrap() >= 0.0,
            "{m}"
        );
    }
}

#[test]
fn depth_resolved_model_plans_with_shorter_cycles() {
    // The paper's model times each phase at its final (slowest) speed; the
    // depth-resolved model integrates the faster glide above, so the same
    // mission costs less with it (Section 3.8's stated bias).
    let m = crate::common::repo()
        .join("missions")
        .join("scs-transect.json");
    let mut total = Vec::new();
    for model in ["paper", "depth-resolved"] {
        let o = run(&[
            "optimize",
            m.to_str().unwrap(),
            "--quiet",
            "--json",
            "--model",
            model,
        ]);
        assert_eq!(o.status.code(), Some(0), "{model}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["model"], model);
        total.push(v["total"]["energy_j"].as_f64().unwrap());
    }
    assert!(total[1] < total[0], "{total:?}");
    assert!(total[1] > 0.7 * total[0], "{total:?}");
}

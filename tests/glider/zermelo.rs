//! The least-time route search and reach held to Zermelo's exact answers
//! (plan::route::zermelo): a uniform current and a linear shear in closed
//! form (the shear's formula itself checked against shooting on the
//! heading ODE), a Rankine vortex by shooting (checked for convergence).
//! The lattice's error in time and in the front's position shrinks as
//! spacing and headings refine. The table in docs/routing.md is printed by
//! the ignored `zermelo_error_table` (run once with `--ignored`).

use glider_plan::plan::Position;
use glider_plan::plan::route::reach::reach;
use glider_plan::plan::route::zermelo::{
    Flow, Shooting, ZermeloField, front_radius_m, least_times_s, shear_endpoint,
    shear_least_time_s, shoot, uniform_time_s,
};
use glider_plan::plan::route::*;

/// Speed through the water, m/s.
const V: f64 = 0.5;
/// The fields reach 40 km from the origin each way.
const HALF: f64 = 40_000.0;

/// Zermelo's (x east, y north) in the mission's local frame.
fn local((x, y): (f64, f64)) -> Position {
    Position::Local { x_m: y, y_m: x }
}

struct Case {
    name: &'static str,
    flow: Flow,
    start: (f64, f64),
    /// Targets (x east, y north), m: all on the coarsest lattice's nodes.
    targets: Vec<(f64, f64)>,
    /// When the front is measured, s.
    front_s: f64,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "uniform 0.2 m/s east, 0.1 m/s north",
            flow: Flow::Uniform {
                east_mps: 0.2,
                north_mps: 0.1,
            },
            start: (0.0, 0.0),
            targets: vec![(24e3, 16e3), (-16e3, 24e3), (8e3, -28e3)],
            front_s: 12.0 * 3600.0,
        },
        Case {
            name: "linear shear u = 1e-5 y (0.4 m/s at 40 km)",
            flow: Flow::Shear { rate_per_s: 1e-5 },
            start: (0.0, 0.0),
            targets: vec![(32e3, 16e3), (8e3, 28e3), (-16e3, -20e3), (24e3, -12e3)],
            front_s: 12.0 * 3600.0,
        },
        Case {
            name: "Rankine vortex (6 km core, 0.3 m/s peak), start 24 km west",
            flow: Flow::Rankine {
                centre_m: (0.0, 0.0),
                core_m: 6e3,
                peak_mps: 0.3,
            },
            start: (-24e3, 0.0),
            targets: vec![(24e3, 0.0), (0.0, 16e3), (-8e3, -20e3), (8e3, 8e3)],
            front_s: 7.0 * 3600.0,
        },
    ]
}

/// The eight rays the front is measured along: lattice moves (d north,
/// d east) that land on nodes.
const RAYS: [(i64, i64); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

fn ray_unit((di, dj): (i64, i64)) -> (f64, f64) {
    let l = (di as f64).hypot(dj as f64);
    (dj as f64 / l, di as f64 / l)
}

/// Zermelo's least time to each target, s.
fn exact_times(c: &Case) -> Vec<f64> {
    match c.flow {
        Flow::Uniform {
            east_mps,
            north_mps,
        } => c
            .targets
            .iter()
            .map(|t| uniform_time_s((t.0 - c.start.0, t.1 - c.start.1), (east_mps, north_mps), V))
            .collect(),
        Flow::Shear { rate_per_s } => c
            .targets
            .iter()
            .map(|&t| shear_least_time_s(rate_per_s, V, t).expect("the closed form converges"))
            .collect(),
        Flow::Rankine { .. } => {
            least_times_s(&c.flow, V, c.start, &c.targets, 4e5, &Shooting::default())
                .into_iter()
                .map(|t| t.expect("shooting reaches every target"))
                .collect()
        }
    }
}

/// The exact front at `c.front_s` along the rays, m.
fn exact_front(c: &Case) -> Vec<f64> {
    let dirs: Vec<(f64, f64)> = RAYS.iter().map(|&r| ray_unit(r)).collect();
    front_radius_m(&c.flow, V, c.start, c.front_s, &dirs, &Shooting::default())
}

/// What one lattice gives: the least time to each target (reach's labels
/// and, for the first target, the A* route search), and the front along
/// each ray, m.
struct Run {
    times: Vec<f64>,
    route_time_s: f64,
    front_m: Vec<f64>,
}

fn lattice_run(c: &Case, res_m: f64, headings: usize) -> Run {
    let field = ZermeloField {
        flow: c.flow,
        extent: ((-HALF, HALF), (-HALF, HALF)),
    };
    let lat = Lattice::between(
        &local(c.start),
        &local(c.targets[0]),
        res_m,
        2.0 * HALF,
        headings,
        field.extent(),
    )
    .unwrap();
    let depth = vec![Some(f64::INFINITY); lat.len()];
    let g = RouteGraph::new(lat, depth, (50.0, 1000.0), 20.0);
    let currents = NodeCurrents::new(&field, &g.lattice, &g.water, &[500.0]).unwrap();
    let cost = FixedDepthTimeCost {
        currents: &currents,
        speed_mps: V,
    };
    let lat = &g.lattice;
    let s = lat.node_at(&local(c.start)).unwrap();
    let r = reach(&g, &cost, s, 0.0, f64::INFINITY);
    let times = c
        .targets
        .iter()
        .map(|&t| r.arrive_s[lat.node_at(&local(t)).expect("targets on nodes")])
        .collect();
    let goal = lat.node_at(&local(c.targets[0])).unwrap();
    let route_time_s = search(&g, &cost, s, goal, 0.0, true).unwrap().time_s;
    let (i0, j0) = lat.ij(s);
    let front_m = RAYS
        .iter()
        .map(|&(di, dj)| {
            let len = (di as f64 * lat.step.0).hypot(dj as f64 * lat.step.1);
            let (mut r0, mut t0) = (0.0, 0.0);
            for k in 1i64.. {
                let (i, j) = (i0 as i64 + k * di, j0 as i64 + k * dj);
                if i < 0 || j < 0 || i >= lat.rows as i64 || j >= lat.cols as i64 {
                    return f64::NAN;
                }
                let tk = r.arrive_s[lat.index(i as usize, j as usize)];
                let rk = k as f64 * len;
                if tk > c.front_s {
                    return r0 + (c.front_s - t0) / (tk - t0) * (rk - r0);
                }
                (r0, t0) = (rk, tk);
            }
            f64::NAN
        })
        .collect();
    Run {
        times,
        route_time_s,
        front_m,
    }
}

/// (largest relative time error over the targets, %; largest front error
/// over the rays, m; the lattice's least (time - exact) / exact, %).
fn errors(run: &Run, exact_t: &[f64], exact_r: &[f64]) -> (f64, f64, f64) {
    let rel: Vec<f64> = run
        .times
        .iter()
        .zip(exact_t)
        .map(|(t, e)| 100.0 * (t - e) / e)
        .collect();
    let front = run
        .front_m
        .iter()
        .zip(exact_r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (
        rel.iter().fold(0.0f64, |m, r| m.max(r.abs())),
        front,
        rel.iter().copied().fold(f64::INFINITY, f64::min),
    )
}

#[test]
fn shear_closed_form_matches_shooting_on_the_heading_ode() {
    let a = 1e-5;
    let flow = Flow::Shear { rate_per_s: a };
    // The trajectory: closed form against RK4 (10 s steps) on
    // x' = V cos + a y, y' = V sin, theta' = -a cos^2 theta.
    for (th0, t) in [
        (0.6, 40_000.0),
        (-0.3, 70_000.0),
        (2.5, 50_000.0),
        (1.2, 20_000.0),
    ] {
        let (x, y, th) = shear_endpoint(a, V, th0, t);
        let e = shoot(&flow, V, (0.0, 0.0), th0, t, 10.0);
        assert!(
            (x - e[0]).hypot(y - e[1]) < 0.05,
            "theta0 {th0}, {t} s: closed form ({x:.3}, {y:.3}) vs shooting ({:.3}, {:.3})",
            e[0],
            e[1]
        );
        let dth = (th - e[2]).rem_euclid(std::f64::consts::TAU);
        assert!(
            dth.min(std::f64::consts::TAU - dth) < 1e-9,
            "{th} vs {}",
            e[2]
        );
    }
    // The least time: closed form against the shooting fan's first
    // arrival (a chord of at most 100 m between ends: well under 1e-5).
    let targets = [(32e3, 16e3), (8e3, 28e3), (-16e3, -20e3), (24e3, -12e3)];
    let shot = least_times_s(&flow, V, (0.0, 0.0), &targets, 4e5, &Shooting::default());
    for (p, s) in targets.iter().zip(&shot) {
        let exact = shear_least_time_s(a, V, *p).unwrap();
        let s = s.expect("shooting reaches the target");
        assert!(
            (exact - s).abs() < 1e-5 * exact,
            "{p:?}: closed form {exact} s, shooting {s} s"
        );
        // Never slower than crossing at full speed with no help, never
        // faster than the strongest current on the way could give.
        let d = p.0.hypot(p.1);
        let umax = a * p.1.abs().max(d);
        assert!(
            exact > d / (V + umax) && exact < 2.0 * d / V,
            "{p:?}: {exact}"
        );
    }
    // Hand check: straight downstream along y = 0 the current is zero on
    // the line, so the path bends north into the current; it must beat
    // the still-water time 32 km / 0.5 m/s = 64,000 s.
    let t = shear_least_time_s(a, V, (32e3, 0.0)).unwrap();
    assert!(t < 64_000.0 && t > 32e3 / (V + a * 32e3), "{t}");
}

#[test]
fn rankine_vortex_shooting_answer_is_converged() {
    let c = &cases()[2];
    let coarse = exact_times(c);
    let fine = least_times_s(
        &c.flow,
        V,
        c.start,
        &c.targets,
        4e5,
        &Shooting {
            headings: 1440,
            fan_dt_s: 30.0,
        },
    );
    for ((a, b), p) in coarse.iter().zip(&fine).zip(&c.targets) {
        let b = b.expect("the finer fan reaches it too");
        // Twice the fan and a sixth of its step agree within 1e-4 (10 s
        // in 1e5 s): a reference a hundred times finer than the lattice's
        // errors it measures.
        assert!((a - b).abs() < 1e-4 * a, "{p:?}: {a} s vs {b} s");
        // The current helps at most 0.3 m/s and never more than V itself.
        let d = (p.0 - c.start.0).hypot(p.1 - c.start.1);
        assert!(*a > d / (V + 0.3), "{p:?}: {a}");
    }
}

/// Spacing and headings of the asserted runs.
const QUICK: [(f64, usize); 6] = [
    (4000.0, 16),
    (2000.0, 16),
    (1000.0, 16),
    (4000.0, 32),
    (2000.0, 32),
    (1000.0, 32),
];

#[test]
fn lattice_time_and_front_errors_shrink_as_the_lattice_refines() {
    for c in cases() {
        let (et, er) = (exact_times(&c), exact_front(&c));
        assert!(er.iter().all(|r| r.is_finite() && *r > 0.0), "{er:?}");
        let errs: Vec<(f64, f64, f64)> = QUICK
            .iter()
            .map(|&(res, h)| {
                let run = lattice_run(&c, res, h);
                // The A* route search and reach share their labels.
                assert!(
                    (run.route_time_s - run.times[0]).abs() <= 1e-9 * run.times[0],
                    "{}: route {} s, reach {} s",
                    c.name,
                    run.route_time_s,
                    run.times[0]
                );
                errors(&run, &et, &er)
            })
            .collect();
        eprintln!("{}: {errs:?}", c.name);
        let (coarse, finest) = (errs[0], errs[5]);
        // Within 1.5 % of the exact time at 1 km and 32 headings, and
        // the front within 400 m (3 % of V T).
        assert!(finest.0 < 1.5, "{}: {finest:?}", c.name);
        assert!(finest.1 < 400.0, "{}: {finest:?}", c.name);
        // The finest lattice at least halves the coarsest's time error.
        assert!(
            finest.0 < 0.5 * coarse.0,
            "{}: {coarse:?} -> {finest:?}",
            c.name
        );
        // 32 headings beat 16 at every spacing.
        for k in 0..3 {
            assert!(errs[k + 3].0 <= errs[k].0 + 1e-9, "{}: {errs:?}", c.name);
        }
        // No lattice path beats the exact least time by more than the
        // trapezoid edge cost's own error (tenths of a percent); in the
        // vortex only on the finest lattice: edges of 4 km (two thirds of
        // its 6 km core) average the swirl optimistically (measured: -2.2 %
        // at 4 km with 32 headings, -0.46 % at 2 km, -0.03 % at 1 km).
        let vortex = matches!(c.flow, Flow::Rankine { .. });
        for e in if vortex { &errs[5..] } else { &errs[..] } {
            assert!(e.2 > -0.3, "{}: {e:?}", c.name);
        }
        if vortex {
            assert!(errs[5].2.abs() < errs[3].2.abs(), "{}: {errs:?}", c.name);
        }
    }
}

/// Prints docs/routing.md's table: run with
/// `cargo test --test glider zermelo_error_table -- --ignored --nocapture`.
#[test]
#[ignore]
fn zermelo_error_table() {
    println!(
        "| field | spacing | headings | time error, largest over targets | least (lattice - exact) / exact | front error, largest over 8 rays |"
    );
    println!("|---|---|---|---|---|---|");
    for c in cases() {
        let (et, er) = (exact_times(&c), exact_front(&c));
        println!(
            "<!-- {}: exact times {:?} s, front radii {:?} m at {} h -->",
            c.name,
            et.iter().map(|t| t.round()).collect::<Vec<_>>(),
            er.iter().map(|r| r.round()).collect::<Vec<_>>(),
            c.front_s / 3600.0
        );
        for h in [16, 32] {
            for res in [4000.0, 2000.0, 1000.0, 500.0, 250.0] {
                let (t, f, lo) = errors(&lattice_run(&c, res, h), &et, &er);
                println!(
                    "| {} | {:.2} km | {h} | {t:.2} % | {lo:+.2} % | {f:.0} m ({:.2} % of V T) |",
                    c.name,
                    res / 1e3,
                    100.0 * f / (V * c.front_s)
                );
            }
        }
    }
}

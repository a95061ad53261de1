//! Speed of the mission optimizer: one leg in a uniform current (one core),
//! and a 1000-leg mission in a gridded, depth-varying field (two cores).

use criterion::{Criterion, criterion_group, criterion_main};
use glider_plan::current::{Current, CurrentField, CurrentGrid, DepthProfile, Frame, LocalCurrent};
use glider_plan::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
use glider_plan::plan::*;

fn cond() -> CycleConditions {
    CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    }
}

fn bounds() -> SearchBounds {
    SearchBounds {
        speed_mps: (0.1, 0.8),
        gamma_rad: (15f64.to_radians(), 45f64.to_radians()),
        depth_m: (50.0, 1000.0),
    }
}

/// A field over 17-19 N, 111-114 E with a depth axis: a meandering jet.
fn field() -> CurrentField {
    let lat: Vec<f64> = (0..21).map(|i| 17.0 + 0.1 * i as f64).collect();
    let lon: Vec<f64> = (0..31).map(|j| 111.0 + 0.1 * j as f64).collect();
    let depth = vec![0.0, 100.0, 300.0, 600.0, 1000.0];
    let mut nodes = Vec::new();
    for la in &lat {
        for lo in &lon {
            let jet = (-((la - 18.0 - 0.3 * (lo * 3.0f64).sin()) / 0.2).powi(2)).exp();
            let n: Vec<f64> = depth
                .iter()
                .map(|d: &f64| 0.05 * (-d / 400.0).exp())
                .collect();
            let e: Vec<f64> = depth
                .iter()
                .map(|d: &f64| -0.3 * jet * (-d / 300.0).exp() + 0.02)
                .collect();
            nodes.push(DepthProfile::new(depth.clone(), n, e, "bench").unwrap());
        }
    }
    CurrentField::Grid(CurrentGrid {
        frame: Frame::LatLon,
        axis0: lat,
        axis1: lon,
        nodes,
        land: Vec::new(),
    })
}

fn big_mission() -> Mission {
    let f = field();
    // A deterministic lawnmower of 1001 waypoints, legs of 4-9 km.
    let mut pts = Vec::new();
    for k in 0..1001usize {
        let row = k / 50;
        let col = if row % 2 == 0 { k % 50 } else { 49 - k % 50 };
        pts.push(Position::LatLon {
            lat_deg: 17.2 + 0.07 * row as f64 + 0.01 * ((k * 7) % 5) as f64,
            lon_deg: 111.2 + 0.05 * col as f64,
        });
    }
    let legs = (1..pts.len())
        .map(|i| {
            Leg::new(i - 1, pts[i - 1], pts[i], 1000.0, |p| {
                let (a, b) = p.coords();
                f.local(a, b)
            })
            .unwrap()
        })
        .collect();
    Mission {
        name: "bench".into(),
        legs,
        cond: cond(),
        bounds: bounds(),
        symmetric: false,
        objective: Objective::Energy,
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

fn bench(c: &mut Criterion) {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let leg = Leg::new(
        0,
        Position::LatLon {
            lat_deg: 18.0,
            lon_deg: 112.0,
        },
        Position::LatLon {
            lat_deg: 18.1,
            lon_deg: 112.1,
        },
        1000.0,
        |_| {
            Some(LocalCurrent::Uniform(Current {
                north_mps: -0.1,
                east_mps: 0.05,
            }))
        },
    )
    .unwrap();
    let st = SearchSettings::default();
    // "One core": the leg's parallel grid runs in a one-thread pool.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for symmetric in [false, true] {
        let p = LegProblem {
            model: &ecm,
            leg: &leg,
            cond: cond(),
            bounds: bounds(),
            symmetric,
            time_weight_w: 0.0,
        };
        let name = if symmetric {
            "optimize/one_leg_uniform_symmetric"
        } else {
            "optimize/one_leg_uniform"
        };
        c.bench_function(name, |b| {
            b.iter(|| one.install(|| optimize_leg(&p, &st).best.unwrap().energy_j.total))
        });
    }
    let m = big_mission();
    let mut g = c.benchmark_group("optimize/mission_1000_legs_grid");
    g.sample_size(10);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| pool.install(|| plan_mission(&ecm, &m, &st, &|| {}).unwrap().energy_j))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Speed of the energy model: one cycle, and 1e6 cycles with rayon.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use glider_plan::model::{
    Column, CycleColumns, CycleConditions, CycleGrid, CycleLanes, CycleSetting, Ecm, Pairing,
    Phase, Vehicle,
};
use rayon::prelude::*;
use std::hint::black_box;

fn grid(n: usize) -> Vec<CycleSetting> {
    (0..n)
        .map(|i| {
            let f = i as f64 / n as f64;
            CycleSetting::symmetric(
                0.2 + 0.5 * f,
                16.0 + 29.0 * ((i * 7919) % n) as f64 / n as f64,
                50.0 + 950.0 * ((i * 104729) % n) as f64 / n as f64,
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let cond = CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    };
    let s = CycleSetting::symmetric(0.4, 30.0, 500.0);
    // The caller keeps what it needs (here the total), as a cost function does.
    c.bench_function("ecm/one_cycle", |b| {
        b.iter(|| {
            ecm.evaluate(black_box(&s), black_box(&cond))
                .energy
                .map_or(0.0, |e| e.total)
        })
    });
    let pts = grid(1_000_000);
    // One pool per thread count, for both groups.
    let pools: Vec<(usize, rayon::ThreadPool)> = [1usize, 2]
        .map(|threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            (threads, pool)
        })
        .into();
    let mut g = c.benchmark_group("ecm/batch_1e6");
    g.sample_size(10);
    g.throughput(Throughput::Elements(pts.len() as u64));
    for (threads, pool) in &pools {
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter_batched(
                || (),
                |_| {
                    pool.install(|| {
                        pts.par_iter()
                            .map(|p| ecm.evaluate(p, &cond).energy.map_or(0.0, |e| e.total))
                            .sum::<f64>()
                    })
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();

    // The same points through the block evaluator (`Ecm::evaluate_lanes`),
    // laid out as columns: the cost function of a caller with many points.
    let col = |f: fn(&CycleSetting) -> f64| pts.iter().map(f).collect::<Vec<f64>>();
    let (v_d, g_d) = (col(|p| p.descent.speed_mps), col(|p| p.descent.gamma_rad));
    let (v_a, g_a) = (col(|p| p.ascent.speed_mps), col(|p| p.ascent.gamma_rad));
    let z = col(|p| p.depth_m);
    let cols = CycleColumns {
        descent_speed_mps: Column::Values(&v_d),
        descent_gamma_rad: Column::Values(&g_d),
        ascent_speed_mps: Column::Values(&v_a),
        ascent_gamma_rad: Column::Values(&g_a),
        depth_m: Column::Values(&z),
        current_down_mps: Column::Const(cond.current_down_mps),
        t_add_s: Column::Const(cond.t_add_s),
        t_com_s: Column::Const(cond.t_com_s),
    };
    let n = pts.len();
    let mut g = c.benchmark_group("ecm/lanes_1e6");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    for (threads, pool) in &pools {
        g.bench_function(format!("{threads}_threads"), |b| {
            b.iter(|| {
                pool.install(|| {
                    (0..n.div_ceil(4096))
                        .into_par_iter()
                        .map(|k| {
                            let mut sum = 0.0;
                            ecm.evaluate_lanes(&cols, k * 4096..((k + 1) * 4096).min(n), |_, l| {
                                for e in &l.total_j[..l.len] {
                                    if !e.is_nan() {
                                        sum += e;
                                    }
                                }
                            });
                            sum
                        })
                        .sum::<f64>()
                })
            })
        });
    }
    g.finish();

    // Tensor grids through `Ecm::evaluate_cycle_grid`, the angle and depth
    // terms computed once per angle and per depth (inside the timing).
    // Matched: 100 depths x 100 speeds x 100 |gamma|, the same ranges as
    // above, each ascent flying its descent's speed and angle. Cross: 10
    // depths x 10 x 10 descent options x 10 x 100 ascent options, each
    // phase solved once per option and depth.
    let lin = |lo: f64, hi: f64, n: usize| -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    };
    let speeds = lin(0.2, 0.7, 100);
    let gammas = lin(16f64.to_radians(), 45f64.to_radians(), 100);
    let depths = lin(50.0, 1000.0, 100);
    let cross_speeds = lin(0.2, 0.7, 10);
    let cross_gammas = lin(16f64.to_radians(), 45f64.to_radians(), 10);
    let cross_depths = lin(50.0, 1000.0, 10);
    for (name, pairing) in [
        ("ecm/grid_1e6", Pairing::Matched),
        ("ecm/grid_cross_1e6", Pairing::Cross),
    ] {
        let (vd, gd, va, ga, z) = match pairing {
            Pairing::Matched => (&speeds, &gammas, &speeds, &gammas, &depths),
            Pairing::Cross => (
                &cross_speeds,
                &cross_gammas,
                &cross_speeds,
                &gammas,
                &cross_depths,
            ),
        };
        let mut g = c.benchmark_group(name);
        g.sample_size(10);
        g.throughput(Throughput::Elements(1_000_000));
        for (threads, pool) in &pools {
            g.bench_function(format!("{threads}_threads"), |b| {
                b.iter(|| {
                    let depths = ecm.depth_terms(z);
                    let (da, aa) = (
                        ecm.angle_terms(Phase::Descent, gd),
                        ecm.angle_terms(Phase::Ascent, ga),
                    );
                    let grid = CycleGrid {
                        depths: &depths,
                        descent_speed_mps: vd,
                        descent_angles: &da,
                        ascent_speed_mps: va,
                        ascent_angles: &aa,
                        pairing,
                        current_down_mps: cond.current_down_mps,
                        t_add_s: cond.t_add_s,
                        t_com_s: cond.t_com_s,
                    };
                    assert_eq!(grid.len(), 1_000_000);
                    pool.install(|| {
                        (0..z.len())
                            .into_par_iter()
                            .map(|k| {
                                let mut sum = 0.0;
                                ecm.evaluate_cycle_grid(&grid, k..k + 1, |_, l: &CycleLanes| {
                                    for e in &l.total_j[..l.len] {
                                        if !e.is_nan() {
                                            sum += e;
                                        }
                                    }
                                });
                                sum
                            })
                            .sum::<f64>()
                    })
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Speed of the 6-DOF simulation and the depth-resolved model: one 1000 m
//! work cycle flown (RK4 and adaptive), and one depth-resolved evaluation.

use criterion::{Criterion, criterion_group, criterion_main};
use glider_plan::model::dynamics::{DepthResolved, Integrator, SimulationConfig, Simulator};
use glider_plan::model::{CycleConditions, CycleModel, CycleSetting, Ecm, Vehicle};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let v = Vehicle::petrel_ii();
    let sim = Simulator::new(&v, None).unwrap();
    let setting = CycleSetting::symmetric(0.4, 25.0, 1000.0);
    let mut cfg = SimulationConfig::new(setting);
    let flight = sim.run(&cfg).unwrap().cycles[0].times.navigation_s;
    eprintln!("simulated flight of one cycle: {flight:.0} s");
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    g.bench_function("cycle_1000m_adaptive", |b| {
        b.iter(|| sim.run(black_box(&cfg)).unwrap())
    });
    cfg.integrator = Integrator::RK4_DEFAULT;
    g.bench_function("cycle_1000m_rk4_0.1s", |b| {
        b.iter(|| sim.run(black_box(&cfg)).unwrap())
    });
    g.finish();

    let dr = DepthResolved::new(&v, None).unwrap();
    let ecm = Ecm::new(&v).unwrap();
    let cond = CycleConditions {
        current_down_mps: 0.0,
        t_add_s: 600.0,
        t_com_s: 300.0,
    };
    c.bench_function("depth_resolved/one_cycle_1000m", |b| {
        b.iter(|| dr.evaluate_cycle(black_box(&setting), black_box(&cond)))
    });
    c.bench_function("depth_resolved/paper_same_cycle", |b| {
        b.iter(|| ecm.evaluate(black_box(&setting), black_box(&cond)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

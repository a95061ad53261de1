//! Prints the tables of `docs/model-comparison.md`: navigation time and
//! energy of one work cycle from the paper's model, the depth-resolved model
//! and the 6-DOF simulation, and the simulation's sensitivity to the
//! stationary-mass inertia J_s.
//!
//! Run with `cargo run --release --example model_comparison`.

use glider_plan::model::dynamics::{DepthResolved, SimulationConfig, Simulator};
use glider_plan::model::vehicle::StationaryInertia;
use glider_plan::model::{CycleConditions, CycleModel, CycleSetting, Ecm, PhaseSetting, Vehicle};

fn pct(a: f64, b: f64) -> String {
    format!("{:+.1}%", 100.0 * (a - b) / b)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let v = Vehicle::petrel_ii();
    let ecm = Ecm::new(&v)?;
    let dr = DepthResolved::new(&v, None)?;
    let sim = Simulator::new(&v, None)?;
    let cond = CycleConditions::default();
    let sym = CycleSetting::symmetric;
    let settings = [
        sym(0.4, 25.0, 200.0),
        sym(0.5, 30.0, 200.0),
        sym(0.6, 35.0, 200.0),
        sym(0.35, 25.0, 400.0),
        sym(0.3, 20.0, 600.0),
        sym(0.4, 25.0, 600.0),
        sym(0.35, 25.0, 800.0),
        sym(0.25, 20.0, 1000.0),
        sym(0.3, 25.0, 1000.0),
        sym(0.4, 25.0, 1000.0),
        CycleSetting {
            descent: PhaseSetting::from_deg(0.45, 35.0),
            ascent: PhaseSetting::from_deg(0.35, 25.0),
            depth_m: 1000.0,
        },
    ];
    println!(
        "| depth m | descent V_r m/s, abs(gamma) deg | ascent V_r m/s, abs(gamma) deg | t paper s | t depth-resolved s | t 6-DOF s (of which inflection) | E paper kJ | E depth-resolved kJ | E 6-DOF kJ | DR vs paper t, E | 6-DOF vs DR t, E | deepest m | V_r at surface m/s (start of ascent end) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for s in &settings {
        let p = ecm.evaluate(s, &cond);
        if !p.feasible() {
            println!(
                "| {} | infeasible in the paper's model | | | | | | | | | | | |",
                s.depth_m
            );
            continue;
        }
        let d = dr.evaluate_cycle(s, &cond);
        let o = sim.run(&SimulationConfig::new(*s))?;
        let c = &o.cycles[0];
        let (tp, td, ts) = (
            p.times.navigation.unwrap_or(f64::NAN),
            d.times.navigation.unwrap_or(f64::NAN),
            c.times.navigation_s,
        );
        let (ep, ed, es) = (
            p.energy.map_or(f64::NAN, |e| e.total),
            d.energy.map_or(f64::NAN, |e| e.total),
            c.energy.total,
        );
        // Speed just after leaving the surface is not steady; report the
        // depth-resolved steady speed at the top of the descent instead.
        let top = dr
            .phase_profile(
                glider_plan::model::Phase::Descent,
                p.descent.steady.map_or(0.0, |x| x.ballast_kg),
                p.descent.steady.map_or(0.0, |x| x.r_p1_m),
                s.depth_m,
                p.descent.gamma_rad,
            )
            .ok()
            .and_then(|v| v.last().map(|x| x.1.speed_mps))
            .unwrap_or(f64::NAN);
        println!(
            "| {:.0} | {:.2}, {:.0} | {:.2}, {:.0} | {:.0} | {:.0} | {:.0} ({:.0}) | {:.2} | {:.2} | {:.2} | {}, {} | {}, {} | {:.1} | {:.3} |",
            s.depth_m,
            s.descent.speed_mps,
            s.descent.gamma_rad.to_degrees(),
            s.ascent.speed_mps,
            s.ascent.gamma_rad.to_degrees(),
            tp,
            td,
            ts,
            c.times.inflection_s,
            ep / 1e3,
            ed / 1e3,
            es / 1e3,
            pct(td, tp),
            pct(ed, ep),
            pct(ts, td),
            pct(es, ed),
            c.max_depth_m,
            top,
        );
    }

    println!();
    println!("J_s sensitivity (6-DOF simulation, one cycle):");
    println!();
    println!(
        "| setting | J_s scale | J_s kg m^2 | t navigation s | inflection s | E kJ | V_r descent end m/s | V_r ascent end m/s | deepest m | peak pitch rate, first 120 s, deg/s | heading turned with 15 deg battery roll, deg |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let base = v
        .stationary_inertia
        .map(|j| j.diagonal_kg_m2)
        .unwrap_or([0.3, 13.0, 13.0]);
    for s in [sym(0.4, 25.0, 200.0), sym(0.3, 25.0, 1000.0)] {
        for k in [0.25, 0.5, 1.0, 2.0, 4.0] {
            let mut vk = v.clone();
            vk.stationary_inertia = Some(StationaryInertia {
                diagonal_kg_m2: [base[0] * k, base[1] * k, base[2] * k],
            });
            let simk = Simulator::new(&vk, None)?;
            let mut cfg = SimulationConfig::new(s);
            cfg.sample_interval_s = Some(0.5);
            let o = simk.run(&cfg)?;
            let c = &o.cycles[0];
            let q_peak = o
                .samples
                .iter()
                .filter(|x| x.time_s <= 120.0)
                .map(|x| x.state[10].abs().to_degrees())
                .fold(0.0, f64::max);
            let mut rolled = SimulationConfig::new(s);
            rolled.roll_rad = 15f64.to_radians();
            rolled.sample_interval_s = Some(60.0);
            let r = simk.run(&rolled)?;
            // Unwrapped heading change over the cycle.
            let psi: Vec<f64> = r.samples.iter().map(|x| x.state[5]).collect();
            let turn = (psi.last().copied().unwrap_or(0.0) - psi[0]).to_degrees();
            println!(
                "| {:.0} m, {:.2} m/s, {:.0} deg | {k} | [{:.3}, {:.2}, {:.2}] | {:.1} | {:.1} | {:.3} | {:.5} | {:.5} | {:.2} | {:.3} | {:.1} |",
                s.depth_m,
                s.descent.speed_mps,
                s.descent.gamma_rad.to_degrees(),
                base[0] * k,
                base[1] * k,
                base[2] * k,
                c.times.navigation_s,
                c.times.inflection_s,
                c.energy.total / 1e3,
                c.descent_end.speed_mps,
                c.ascent_end.speed_mps,
                c.max_depth_m,
                q_peak,
                turn,
            );
        }
    }
    Ok(())
}

use glider_plan::model::dynamics::*;
use glider_plan::model::*;
use nalgebra::Vector3;
fn main() {
    let v = Vehicle::petrel_ii();
    let sim = Simulator::new(&v, None).unwrap();
    let d = sim.dynamics();
    println!("J est {:?}", d.stationary_inertia_kg_m2());
    let ecm = Ecm::new(&v).unwrap();
    let r = ecm.evaluate(&CycleSetting::symmetric(0.3, 30.0, 500.0), &CycleConditions::default());
    let s1 = r.descent.steady.unwrap();
    let s2 = r.ascent.steady.unwrap();
    println!("desc mb {} rp {} pitch {} ; asc mb {} rp {} neutral {}", s1.ballast_kg, s1.r_p1_m, s1.pitch_rad.to_degrees(), s2.ballast_kg, s2.r_p1_m, ecm.glide().neutral_r_p1_m());
    // settle at fixed depth 500
    let u = ControlInputs { ballast_kg: s1.ballast_kg, r_p1_m: s1.r_p1_m, roll_rad: 0.0 };
    let mut y = State::zeros();
    y[4] = d.static_pitch_rad(u.ballast_kg, u.r_p1_m);
    let vf = Vector3::zeros();
    let mut f = |_t: f64, s: &State| d.derivative(s, &u, &vf, Some(500.0));
    let h = 0.25;
    for i in 0..=8000 {
        if i % 800 == 0 { let fa = d.flow_angles(&y); println!("t {} V {:.6} gamma {:.6} theta {:.4} alpha {:.4}", i as f64*h, fa.speed_mps, fa.gamma_rad.to_degrees(), y[4].to_degrees(), fa.alpha_rad.to_degrees()); }
        y = integrate::rk4_step(&mut f, i as f64 * h, &y, h);
    }
    for g in [20.0,25.0,30.0,35.0,40.0,45.0] { let mut line = format!("g {g}:"); for vv in [0.2,0.25,0.3,0.35,0.4,0.5,0.6] { for z in [200.0, 1000.0] { let r = ecm.evaluate(&CycleSetting::symmetric(vv, g, z), &CycleConditions::default()); line += match (r.descent.feasible(), r.ascent.feasible()) {(true,true)=>" B",(true,false)=>" d",(false,true)=>" a",_=>" ."}; } line += " |"; } println!("{line}"); }
    for (z, g, vv) in [(500.0, 25.0, 0.35), (1000.0, 25.0, 0.3), (200.0, 25.0, 0.4)] {
        let cfg = SimulationConfig::new(CycleSetting::symmetric(vv, g, z));
        let t = std::time::Instant::now();
        let out = sim.run(&cfg).unwrap();
        let el = t.elapsed();
        let c = &out.cycles[0];
        println!("{z} {g} {vv}: steps {} {:?}; desc end V {:.4} g {:.3}; asc end V {:.4} g {:.3}; times {:?}; E {:.0} max {:.1}", out.steps, el, c.descent_end.speed_mps, c.descent_end.gamma_rad.to_degrees(), c.ascent_end.speed_mps, c.ascent_end.gamma_rad.to_degrees(), c.times, c.energy.total, c.max_depth_m);
        println!("   ecm times {:?} E {:.0}", out.plan.times, out.plan.energy.unwrap().total);
        let dr = DepthResolved::new(&v, None).unwrap();
        let rr = dr.evaluate_cycle(&cfg.setting, &CycleConditions::default());
        println!("   dr times {:?} E {:.0}", rr.times, rr.energy.map(|e| e.total).unwrap_or(0.0));
        println!("   sim E {:?}\n   ecm E {:?}", c.energy, out.plan.energy.unwrap());
    }
}

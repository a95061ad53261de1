use glider_plan::model::dynamics::*;
use glider_plan::model::*;
fn main() {
    let v = Vehicle::petrel_ii();
    let dr = DepthResolved::new(&v, None).unwrap();
    let ecm = Ecm::new(&v).unwrap();
    let s = CycleSetting::symmetric(0.4, 25.0, 1000.0);
    let r = ecm.evaluate(&s, &CycleConditions::default());
    let st = r.descent.steady.unwrap();
    let prof = dr
        .phase_profile(
            Phase::Descent,
            st.ballast_kg,
            st.r_p1_m,
            1000.0,
            r.descent.gamma_rad,
        )
        .unwrap();
    for (z, lg) in &prof {
        println!(
            "{z:.1} V {:.4} g {:.4}",
            lg.speed_mps,
            lg.gamma_rad.to_degrees()
        );
    }
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..10000 {
        acc += dr
            .steady_glide_at(st.ballast_kg, st.r_p1_m, 500.0, r.descent.gamma_rad)
            .unwrap()
            .speed_mps;
    }
    println!("one solve {:?} {acc}", t.elapsed() / 10000);
    for n in [6, 8, 10, 12, 64] {
        let d = DepthResolved::with_nodes(&v, None, n).unwrap();
        let x = d.evaluate_cycle(&s, &CycleConditions::default());
        println!("{n}: {:.9}", x.times.navigation.unwrap());
    }
}

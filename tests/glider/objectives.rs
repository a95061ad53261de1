//! Objectives a pilot states (issue 21): a value of time (each leg
//! minimises E + v T, checked against a fine grid) and a least km/day made
//! good (met on every leg, binding where the least-energy plan is slower,
//! named in the table), on the Norwegian Sea mission flown by SG561.

use glider_plan::app::{LoadedMission, load_mission};
use glider_plan::model::{AnyCycleModel, CycleModelKind, CycleSetting, PhaseSetting};
use glider_plan::plan::{
    LegFlight, Objective, Plan, PlanStatus, SearchSettings, WaterUse, fly_leg, made_good_mps,
    plan_mission,
};

use super::common::{exit_2_saying, repo, run, stderr, stdout};

/// The Norwegian Sea mission with `objective` (JSON members after
/// `"minimize": "energy"`) written to a temporary file.
fn mission_with(objective: &str, tag: &str) -> std::path::PathBuf {
    let src = repo().join("missions/norwegian-sea-seaglider.json");
    let text = std::fs::read_to_string(&src).unwrap();
    let sep = if objective.is_empty() { "" } else { ", " };
    let text = text
        .replace(
            "\"objective\": {\"minimize\": \"energy\"}",
            &format!("\"objective\": {{\"minimize\": \"energy\"{sep}{objective}}}"),
        )
        .replace("../vehicles/seaglider.json", "seaglider");
    let p = std::env::temp_dir().join(format!("obj-{tag}-{}.json", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

fn load(objective: &str, tag: &str) -> LoadedMission {
    let p = mission_with(objective, tag);
    let m = load_mission(&p, WaterUse::Track).unwrap();
    let _ = std::fs::remove_file(&p);
    m
}

fn model(m: &LoadedMission) -> AnyCycleModel {
    AnyCycleModel::with_margins(
        CycleModelKind::Paper,
        &m.vehicle,
        m.density.clone(),
        m.margins,
    )
    .unwrap()
}

fn plan(m: &LoadedMission) -> Plan {
    plan_mission(&model(m), &m.mission, &SearchSettings::default(), &|| {}).unwrap()
}

/// Each leg's single flight.
fn flights(p: &Plan) -> Vec<LegFlight> {
    p.legs
        .iter()
        .map(|l| {
            let parts = l.parts.as_ref().unwrap();
            assert_eq!(parts.len(), 1);
            parts[0].flight.clone()
        })
        .collect()
}

#[test]
fn value_of_time_is_read_in_watts_and_km_per_day_in_metres_per_second() {
    let m = load("\"value_of_time_j_per_h\": 1800", "v-units");
    assert_eq!(m.mission.objective, Objective::EnergyPlusTime(0.5));
    let m = load("\"min_km_per_day\": 17.28", "k-units");
    match m.mission.objective {
        Objective::EnergyAtMinMadeGood(v) => assert!((v - 0.2).abs() < 1e-12, "{v}"),
        o => panic!("{o:?}"),
    }
}

/// The least of E + v T on leg `k` over a grid of `n` speeds and |gamma|
/// per phase and `nd` depths inside the mission's box and SG561's
/// envelope (settings the model or the envelope refuse skipped).
fn grid_min(m: &LoadedMission, k: usize, v_w: f64, n: usize, nd: usize) -> (f64, usize) {
    let model = model(m);
    let b = m.mission.bounds.within(&m.vehicle.envelope).unwrap();
    let leg = &m.mission.legs[k];
    let lerp = |r: (f64, f64), i: usize, n: usize| r.0 + (r.1 - r.0) * i as f64 / (n - 1) as f64;
    let cap = b.depth_m.1.min(leg.depth_cap_m);
    let phases: Vec<PhaseSetting> = (0..n)
        .flat_map(|i| {
            (0..n).map(move |j| PhaseSetting {
                speed_mps: lerp(b.speed_mps, i, n),
                gamma_rad: lerp(b.gamma_rad, j, n),
            })
        })
        .collect();
    let (mut best, mut feasible) = (f64::INFINITY, 0);
    for z in 0..nd {
        let depth_m = lerp((b.depth_m.0, cap), z, nd);
        for d in &phases {
            for a in &phases {
                let s = CycleSetting {
                    descent: *d,
                    ascent: *a,
                    depth_m,
                };
                if let Ok(f) = fly_leg(&model, leg, &s, &m.mission.cond) {
                    feasible += 1;
                    best = best.min(f.energy_j.total + v_w * f.time_s);
                }
            }
        }
    }
    (best, feasible)
}

#[test]
fn value_of_time_setting_minimises_energy_plus_value_times_time_over_a_fine_grid() {
    // 1800 J/h = 0.5 W, twice SG561's own hotel load.
    let m = load("\"value_of_time_j_per_h\": 1800", "v-grid");
    let p = plan(&m);
    assert_eq!(p.status, PlanStatus::Optimal);
    let f = flights(&p);
    for k in [1, 2] {
        let chosen = f[k].energy_j.total + 0.5 * f[k].time_s;
        let (grid, feasible) = grid_min(&m, k, 0.5, 14, 9);
        assert!(feasible > 1000, "leg {k}: {feasible} feasible grid points");
        // Never worse than any of the 350,000 grid settings; and the grid,
        // 1/13 of the box a step, comes within 1 % of it.
        assert!(
            chosen <= grid * (1.0 + 1e-9),
            "leg {k}: {chosen} J vs grid {grid} J"
        );
        assert!(
            chosen >= grid * 0.99,
            "leg {k}: {chosen} J vs grid {grid} J"
        );
    }
}

#[test]
fn a_dearer_hour_buys_time_with_energy() {
    let mut last: Option<(f64, f64)> = None;
    let mut totals = Vec::new();
    for v in [0.0, 360.0, 1800.0, 3600.0] {
        let m = load(&format!("\"value_of_time_j_per_h\": {v}"), "v-trade");
        let p = plan(&m);
        let (e, t) = (p.energy_j.unwrap(), p.time_s.unwrap());
        if let Some((e0, t0)) = last {
            assert!(
                e >= e0 * (1.0 - 1e-6) && t <= t0 * (1.0 + 1e-6),
                "{v} J/h: {e} J {t} s"
            );
        }
        last = Some((e, t));
        totals.push((e, t));
    }
    // Value 0 is the least-energy plan (202.7 kJ, 131.3 h); 1 W buys
    // 32.1 h for 23.9 kJ (docs/envelope.md's table).
    let least = plan(&load("", "v-least"));
    assert!((totals[0].0 - least.energy_j.unwrap()).abs() < 1e-6);
    assert!((totals[0].0 / 1e3 - 202.7).abs() < 0.1, "{totals:?}");
    assert!((totals[0].1 / 3600.0 - 131.3).abs() < 0.1, "{totals:?}");
    assert!((totals[3].1 / 3600.0 - 99.2).abs() < 0.1, "{totals:?}");
    assert!((totals[3].0 / 1e3 - 226.6).abs() < 0.1, "{totals:?}");
}

#[test]
fn min_km_per_day_is_met_on_every_leg_and_binds_where_the_least_energy_leg_is_slower() {
    let least = flights(&plan(&load("", "k-least")));
    let m = load("\"min_km_per_day\": 16", "k16");
    let p = plan(&m);
    assert_eq!(p.status, PlanStatus::Optimal, "{:?}", p.reason);
    let k_mps = 16.0 / 86.4;
    for (lp, (f, f0)) in p.legs.iter().zip(flights(&p).iter().zip(&least)) {
        let u = made_good_mps(&lp.leg, f);
        let u0 = made_good_mps(&lp.leg, f0);
        assert!(
            u >= k_mps * (1.0 - 1e-12),
            "leg {}: {u} m/s",
            lp.leg.number()
        );
        if u0 >= k_mps {
            // Fast enough at least energy (legs 2 and 3: 16.4, 21.5 km/d):
            // left as it was.
            assert_eq!(f, f0, "leg {}", lp.leg.number());
        } else {
            // Legs 1 and 4 (12.9 and 13.8 km/d at least energy): on 16 km/d,
            // within half a percent, and dearer than least energy.
            assert!(u <= k_mps * 1.005, "leg {}: {u} m/s", lp.leg.number());
            assert!(f.energy_j.total > f0.energy_j.total);
        }
    }
    let slow: Vec<usize> = least
        .iter()
        .zip(&p.legs)
        .filter(|(f0, lp)| made_good_mps(&lp.leg, f0) < k_mps)
        .map(|(_, lp)| lp.leg.number())
        .collect();
    assert_eq!(slow, [1, 4]);
}

#[test]
fn min_km_per_day_setting_is_the_least_energy_one_that_makes_it_on_a_fine_grid() {
    let m = load("\"min_km_per_day\": 16", "k-grid");
    let p = plan(&m);
    let f = &flights(&p)[0];
    let model = model(&m);
    let leg = &m.mission.legs[0];
    let b = m.mission.bounds.within(&m.vehicle.envelope).unwrap();
    let k_mps = 16.0 / 86.4;
    let n = 14;
    let lerp = |r: (f64, f64), i: usize| r.0 + (r.1 - r.0) * i as f64 / (n - 1) as f64;
    let mut best = f64::INFINITY;
    for z in 0..9 {
        let depth_m =
            b.depth_m.0 + (b.depth_m.1.min(leg.depth_cap_m) - b.depth_m.0) * z as f64 / 8.0;
        for i in 0..n * n {
            for j in 0..n * n {
                let ph = |q: usize| PhaseSetting {
                    speed_mps: lerp(b.speed_mps, q / n),
                    gamma_rad: lerp(b.gamma_rad, q % n),
                };
                let s = CycleSetting {
                    descent: ph(i),
                    ascent: ph(j),
                    depth_m,
                };
                if let Ok(g) = fly_leg(&model, leg, &s, &m.mission.cond)
                    && made_good_mps(leg, &g) >= k_mps
                {
                    best = best.min(g.energy_j.total);
                }
            }
        }
    }
    assert!(best.is_finite());
    assert!(
        f.energy_j.total <= best * (1.0 + 1e-3),
        "{} J vs grid {best} J",
        f.energy_j.total
    );
}

#[test]
fn the_table_names_km_per_day_where_it_binds() {
    let p = mission_with("\"min_km_per_day\": 16", "k-table");
    let o = run(&["optimize", p.to_str().unwrap()]);
    let _ = std::fs::remove_file(&p);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = stdout(&o);
    let held: Vec<&str> = t
        .lines()
        .skip_while(|l| *l != "binding:")
        .skip(1)
        .take_while(|l| l.starts_with("  leg "))
        .collect();
    assert_eq!(held.len(), 4, "{t}");
    for (l, binds) in held.iter().zip([true, false, false, true]) {
        assert_eq!(l.contains("km/day"), binds, "{l}");
    }
}

#[test]
fn a_leg_that_cannot_make_its_km_per_day_is_infeasible_exit_3_with_the_reason() {
    // Leg 1 runs into the current: 16.74 km/d at the fastest SG561's
    // envelope and MAX_BUOY allow (0.26 m/s horizontal, 5 h dives).
    let p = mission_with("\"min_km_per_day\": 18", "k18");
    let o = run(&["optimize", p.to_str().unwrap(), "--json", "-q"]);
    let _ = std::fs::remove_file(&p);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("leg 1") && e.contains("16.74 km/day") && e.contains("min_km_per_day 18.00"),
        "{e}"
    );
}

#[test]
fn bad_objective_fields_exit_2_naming_the_field() {
    for (obj, field) in [
        ("\"min_km_per_day\": 500", "objective.min_km_per_day"),
        ("\"min_km_per_day\": 0", "objective.min_km_per_day"),
        (
            "\"value_of_time_j_per_h\": -1",
            "objective.value_of_time_j_per_h",
        ),
        (
            "\"value_of_time_j_per_h\": 1e9",
            "objective.value_of_time_j_per_h",
        ),
        (
            "\"deadline_h\": 100, \"min_km_per_day\": 10",
            "objective.min_km_per_day",
        ),
        (
            "\"battery_j\": 1e6, \"value_of_time_j_per_h\": 10",
            "objective.value_of_time_j_per_h",
        ),
    ] {
        let p = mission_with(obj, "bad");
        let o = run(&["optimize", p.to_str().unwrap()]);
        let _ = std::fs::remove_file(&p);
        assert_eq!(o.status.code(), Some(2), "{obj}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{obj}: {}", stderr(&o));
    }
    // With minimize "time" a schedule for "energy" is named.
    let src = mission_with("", "time");
    let text = std::fs::read_to_string(&src).unwrap().replace(
        "{\"minimize\": \"energy\"}",
        "{\"minimize\": \"time\", \"min_km_per_day\": 10}",
    );
    std::fs::write(&src, text).unwrap();
    let o = run(&["optimize", src.to_str().unwrap()]);
    let _ = std::fs::remove_file(&src);
    exit_2_saying(&o, "objective.min_km_per_day");
}

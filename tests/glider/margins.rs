//! Safety margins and the new vehicle limits: a tighter margin never buys
//! energy and is kept, the example missions keep every margin, the stall
//! limit removes the Seaglider's high-attack plans, and the model refuses
//! depths past its density fit and the rating.

use glider_plan::app::{LoadedMission, load_mission};
use glider_plan::model::*;
use glider_plan::plan::WaterUse;
use glider_plan::plan::{Plan, SearchSettings, plan_mission};

use crate::common::*;

fn plan_with(m: &LoadedMission, vehicle: &Vehicle, margins: Margins) -> Plan {
    let model =
        AnyCycleModel::with_margins(CycleModelKind::Paper, vehicle, m.density.clone(), margins)
            .unwrap();
    plan_mission(&model, &m.mission, &SearchSettings::default(), &|| {}).unwrap()
}

/// Every (flight, phase) margin of a plan.
fn kept(p: &Plan) -> Vec<MarginsKept> {
    p.legs
        .iter()
        .flat_map(|l| l.parts.as_ref().unwrap().iter())
        .flat_map(|part| part.flight.margins_kept.iter().map(|k| k.unwrap()))
        .collect()
}

#[test]
fn a_tighter_ballast_margin_never_lowers_energy_and_is_kept() {
    let m = load_mission(&repo().join("missions/scs-transect.json"), WaterUse::Track).unwrap();
    let mut last = 0.0;
    let mut tightest_at_zero = f64::INFINITY;
    for f in [0.0, 0.05, 0.1, 0.2, 0.3] {
        let margins = Margins {
            ballast_fraction: f,
            ..Margins::default()
        };
        let p = plan_with(&m, &m.vehicle, margins);
        let e = p.energy_j.unwrap();
        // The optimizer is a search: allow it a part in 1e4 of noise.
        assert!(
            e >= last * (1.0 - 1e-4),
            "ballast margin {f}: {e} J < {last} J"
        );
        for k in kept(&p) {
            assert!(
                k.ballast_fraction >= f - 1e-9,
                "margin {f}: kept {}",
                k.ballast_fraction
            );
            assert!(k.keeps(&margins), "{k:?}");
        }
        if f == 0.0 {
            tightest_at_zero = kept(&p)
                .iter()
                .map(|k| k.ballast_fraction)
                .fold(f64::INFINITY, f64::min);
        }
        last = e;
    }
    // Without a margin the plan does use the ballast range's last tenth:
    // the margin changes the plan, it is not idle.
    assert!(tightest_at_zero < 0.05, "{tightest_at_zero}");
}

#[test]
fn no_plan_of_the_example_missions_violates_a_margin() {
    let mut n = 0;
    for e in std::fs::read_dir(repo().join("missions")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "json") {
            continue;
        }
        let m = load_mission(&path, WaterUse::Track).unwrap();
        let p = plan_with(&m, &m.vehicle, m.margins);
        assert_eq!(p.margins, m.margins);
        for lp in &p.legs {
            for part in lp.parts.as_ref().unwrap() {
                let f = &part.flight;
                assert!(f.cycle.feasible());
                for k in &f.margins_kept {
                    let k = k.unwrap();
                    assert!(
                        k.keeps(&m.margins),
                        "{}: leg {}: {k:?}",
                        path.display(),
                        lp.leg.number()
                    );
                    assert!(k.attack_deg.unwrap() >= 0.0);
                    assert!(k.depth_rating_m.unwrap() >= 0.0);
                }
            }
        }
        n += 1;
    }
    assert!(n >= 5, "{n} missions");
}

/// Largest |alpha| over a plan's flown phases, degrees (0 for no flights).
fn max_attack_deg(p: &Plan) -> f64 {
    p.legs
        .iter()
        .filter_map(|l| l.parts.as_ref().ok())
        .flatten()
        .flat_map(|part| {
            let c = &part.flight.cycle;
            [c.descent.steady.unwrap(), c.ascent.steady.unwrap()]
        })
        .map(|s| s.alpha_rad.abs().to_degrees())
        .fold(0.0, f64::max)
}

#[test]
fn the_shipped_stall_limits_are_derived_from_lift_and_drag() {
    for (file, want) in [("petrel-ii.json", 4.9), ("seaglider.json", 12.2)] {
        let v = glider_plan::io::load_vehicle(
            repo().join("vehicles").join(file).to_str().unwrap(),
            None,
        )
        .unwrap();
        let d = v.derived_max_attack_deg();
        assert_eq!(v.limits.max_attack_deg, Some(want), "{file}");
        assert!(d >= want && d < want + 0.1, "{file}: derived {d}");
    }
    // By hand for the Seaglider (K_L0 = 0): sqrt(7.05 / 53.85) rad / 1.69.
    let sg = glider_plan::io::load_vehicle(
        repo().join("vehicles/seaglider.json").to_str().unwrap(),
        None,
    )
    .unwrap();
    let hand = (7.05f64 / 53.85).sqrt().to_degrees() / 1.69;
    assert!((sg.derived_max_attack_deg() - hand).abs() < 1e-12);
}

#[test]
fn the_stall_limit_removes_the_seaglider_high_attack_plans() {
    let mut m = load_mission(
        &repo().join("missions/norwegian-sea-seaglider.json"),
        WaterUse::Track,
    )
    .unwrap();
    // The stall alone: SG561's operating envelope (glide angle at least
    // 10 deg) would refuse these glides before the stall does.
    m.vehicle.envelope = Default::default();
    let limit = m.vehicle.limits.max_attack_deg.unwrap();
    let mut stall_free = m.vehicle.clone();
    stall_free.limits.max_attack_deg = None;
    // Glides flatter than the stall allows (the steady glide exists down to
    // 6.08 deg, but |alpha| there climbs toward 20.7 deg): without the
    // limit they are planned at high attack; with it, every leg is refused
    // and the stall is the reason.
    m.mission.bounds.gamma_rad = (6.3f64.to_radians(), 6.9f64.to_radians());
    let free = plan_with(&m, &stall_free, m.margins);
    assert_eq!(free.status, glider_plan::plan::PlanStatus::Optimal);
    assert!(
        max_attack_deg(&free) > limit,
        "{:.2} deg",
        max_attack_deg(&free)
    );
    let p = plan_with(&m, &m.vehicle, m.margins);
    assert_eq!(p.status, glider_plan::plan::PlanStatus::Infeasible);
    for l in &p.legs {
        let why = l.parts.as_ref().unwrap_err();
        assert!(why.contains("stall limit"), "{why}");
    }
    assert!(p.energy_j.is_none());
    // Given room down to the minimum glide, the planner stays within it.
    m.mission.bounds.gamma_rad = (6.2f64.to_radians(), 40f64.to_radians());
    let p = plan_with(&m, &m.vehicle, m.margins);
    assert_eq!(p.status, glider_plan::plan::PlanStatus::Optimal);
    assert!(
        max_attack_deg(&p) <= limit + 1e-9,
        "{:.2} deg",
        max_attack_deg(&p)
    );
}

#[test]
fn attack_and_depth_rating_are_violations_like_the_others() {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    // 16 deg has a steady glide (above 15.46) but an attack angle of
    // 6.4 deg, past Petrel-II's 4.9.
    let r = ecm.evaluate(
        &CycleSetting::symmetric(0.3, 16.0, 500.0),
        &CycleConditions::default(),
    );
    assert!(
        r.descent.violations.contains(Limit::Attack),
        "{:?}",
        r.descent.violations
    );
    let v = r
        .descent
        .violations
        .as_slice()
        .iter()
        .find(|v| v.limit == Limit::Attack)
        .unwrap();
    assert_eq!(v.bound, 4.9);
    assert!(v.value > 4.9 && v.to_string().contains("stall"));
    assert!(
        ecm.evaluate(
            &CycleSetting::symmetric(0.3, 25.0, 500.0),
            &CycleConditions::default()
        )
        .feasible()
    );
    // A 500 m rating with a 10% margin: 450 m is the deepest dive.
    let mut v = Vehicle::petrel_ii();
    v.limits.rated_depth_m = Some(500.0);
    let margins = Margins {
        depth_rating_fraction: 0.1,
        ..Margins::NONE
    };
    let ecm = Ecm::with_margins(&v, None, margins).unwrap();
    assert_eq!(ecm.max_dive_depth_m(), 450.0);
    let at = |z| {
        ecm.evaluate(
            &CycleSetting::symmetric(0.4, 25.0, z),
            &CycleConditions::default(),
        )
    };
    assert!(at(449.0).feasible());
    let r = at(460.0);
    assert!(r.descent.violations.contains(Limit::DepthRating));
    assert_eq!(Limit::DepthRating.name(), "depth_rating");
    // The ballast margin tightens the bound the violation names.
    let margins = Margins {
        ballast_fraction: 0.5,
        ..Margins::NONE
    };
    let ecm = Ecm::with_margins(&Vehicle::petrel_ii(), None, margins).unwrap();
    let r = ecm.evaluate(
        &CycleSetting::symmetric(0.5, 30.0, 500.0),
        &CycleConditions::default(),
    );
    let b = r
        .descent
        .violations
        .as_slice()
        .iter()
        .find(|v| v.limit == Limit::Ballast)
        .unwrap();
    assert_eq!(b.bound, 0.35);
    // Margins that leave nothing are refused with their path.
    let e = Ecm::with_margins(
        &Vehicle::petrel_ii(),
        None,
        Margins {
            r_p1_m: 0.04,
            ..Margins::NONE
        },
    )
    .unwrap_err();
    assert_eq!(e.path(), "margins.r_p1_m");
}

#[test]
fn the_density_fit_is_not_extrapolated() {
    // Petrel-II's quartic is fitted to 1000 m; past it the model refuses.
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let r = ecm.evaluate(
        &CycleSetting::symmetric(0.3, 30.0, 1200.0),
        &CycleConditions::default(),
    );
    assert!(r.descent.violations.contains(Limit::DensityDepth));
    assert!(ecm.glide().density().density_kg_per_m3(1000.0).is_some());
    assert!(ecm.glide().density().density_kg_per_m3(1000.5).is_none());
    let o = run(&[
        "evaluate", "--speed", "0.3", "--gamma", "30", "--depth", "1200",
    ]);
    exit_2_saying(&o, "1000");
    // A mission margin that leaves nothing is bad input naming its field.
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("bad.json");
    std::fs::write(
        &p,
        r#"{"name": "m", "margins": {"ballast_fraction": 1.5},
  "waypoints": [{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}]}"#,
    )
    .unwrap();
    let o = run(&["optimize", p.to_str().unwrap()]);
    exit_2_saying(&o, "margins.ballast_fraction");
}

//! A [`Plan`] written as its plan.json document ([`PlanDoc`]): the
//! settings a pilot sends, times and energy per leg, and the flight
//! numbers the Python bindings' arrays carry.

use serde::Deserialize as _;
use serde_json::Value;

use super::{
    BaselineDoc, CurrentSource, EnergyBreakdownDoc, FlightDoc, LegDoc, MarginsDoc, MarginsKeptDoc,
    PhaseDoc, PlanDoc, Shortfall, TotalDoc, WaypointDoc,
};
use crate::model::{EnergyBreakdown, Margins, MarginsKept, PhaseGlide};
use crate::plan::clock::format_rfc3339;
use crate::plan::{LegFlight, LegPart, LegPlan, Plan, PlanStatus, Position, WaypointTag};

fn kept_doc(k: &MarginsKept) -> MarginsKeptDoc {
    MarginsKeptDoc {
        attack_deg: k.attack_deg,
        ballast_fraction: k.ballast_fraction,
        ballast_kg: k.ballast_kg,
        depth_rating_fraction: k.depth_rating_fraction,
        depth_rating_m: k.depth_rating_m,
        r_p1_m: k.r_p1_m,
        envelope: k.envelope.map(|e| super::EnvelopeKeptDoc {
            speed_mps: e.speed_mps,
            horizontal_speed_mps: e.horizontal_speed_mps,
            gamma_deg: e.gamma_deg,
            pitch_deg: e.pitch_deg,
            vertical_speed_mps: e.vertical_speed_mps,
            dive_time_s: e.dive_time_s,
            surfacing_interval_s: e.surfacing_interval_s,
            depth_m: e.depth_m,
        }),
    }
}

/// The margins a plan asked for, as written in plan.json.
pub fn margins_doc(m: &Margins) -> MarginsDoc {
    MarginsDoc {
        altitude_m: m.altitude_m,
        ballast_fraction: m.ballast_fraction,
        depth_rating_fraction: m.depth_rating_fraction,
        r_p1_m: m.r_p1_m,
    }
}

fn phase_doc(
    p: &PhaseGlide,
    heading_rad: f64,
    ground_mps: f64,
    kept: &Option<MarginsKept>,
) -> PhaseDoc {
    let s = p.steady.as_ref();
    PhaseDoc {
        attack_deg: s.map(|s| s.alpha_rad.to_degrees()),
        ballast_kg: s.map(|s| s.ballast_kg),
        gamma_deg: p.gamma_rad.to_degrees(),
        ground_speed_mps: ground_mps,
        heading_deg: heading_rad.to_degrees(),
        margins_kept: kept.as_ref().map(kept_doc),
        oil_ml: s.map(|s| -s.ballast_kg / s.density_kg_per_m3 * 1e6),
        pitch_deg: s.map(|s| s.pitch_rad.to_degrees()),
        r_p1_m: s.map(|s| s.r_p1_m),
        speed_mps: p.speed_mps,
        vertical_speed_mps: p.vertical_speed_mps,
    }
}

fn breakdown_doc(e: &EnergyBreakdown) -> EnergyBreakdownDoc {
    EnergyBreakdownDoc {
        buoyancy: e.buoyancy,
        comms: e.comms,
        control: e.control,
        pitch: e.pitch,
        sensors: e.sensors,
        total: e.total,
    }
}

/// A flight scaled to `fraction` of its leg (no `fraction`/`length_m`).
fn flight_doc(f: &LegFlight, fraction: f64) -> FlightDoc {
    let c = &f.cycle;
    FlightDoc {
        ascent: phase_doc(
            &c.ascent,
            f.heading_rad[1],
            f.phase_ground_speed_mps[1],
            &f.margins_kept[1],
        ),
        cycle_energy_j: f.cycle_energy_j.total,
        cycle_time_s: c.times.cycle,
        cycles: f.cycles * fraction,
        depth_m: f.setting.depth_m,
        descent: phase_doc(
            &c.descent,
            f.heading_rad[0],
            f.phase_ground_speed_mps[0],
            &f.margins_kept[0],
        ),
        energy_breakdown_j: breakdown_doc(&f.energy_j.scaled(fraction)),
        energy_j: f.energy_j.total * fraction,
        fraction: None,
        ground_speed_mps: f.ground_speed_mps,
        length_m: None,
        time_s: f.time_s * fraction,
    }
}
/// The numbers of [`flight_json`] by JSON path, for column-wise outputs
/// (the Python bindings' `leg_cost`).
pub const FLIGHT_NUMBERS: [&str; 16] = [
    "cycle_time_s",
    "cycle_energy_j",
    "cycles",
    "time_s",
    "energy_j",
    "energy_breakdown_j.buoyancy",
    "energy_breakdown_j.pitch",
    "energy_breakdown_j.control",
    "energy_breakdown_j.sensors",
    "energy_breakdown_j.comms",
    "energy_breakdown_j.total",
    "ground_speed_mps",
    "descent.heading_deg",
    "descent.ground_speed_mps",
    "ascent.heading_deg",
    "ascent.ground_speed_mps",
];

/// The values of [`flight_json`] at [`FLIGHT_NUMBERS`], without building it
/// (`None` where it has `null`).
pub fn flight_numbers(f: &LegFlight) -> [Option<f64>; 16] {
    let e = &f.energy_j;
    [
        f.cycle.times.cycle,
        Some(f.cycle_energy_j.total),
        Some(f.cycles),
        Some(f.time_s),
        Some(e.total),
        Some(e.buoyancy),
        Some(e.pitch),
        Some(e.control),
        Some(e.sensors),
        Some(e.comms),
        Some(e.total),
        Some(f.ground_speed_mps),
        Some(f.heading_rad[0].to_degrees()),
        Some(f.phase_ground_speed_mps[0]),
        Some(f.heading_rad[1].to_degrees()),
        Some(f.phase_ground_speed_mps[1]),
    ]
}

/// One flight over a whole leg as a plan file's leg writes it (`depth_m`,
/// `descent`, `ascent`, `cycle_time_s`, `cycle_energy_j`, `cycles`,
/// `time_s`, `energy_j`, `energy_breakdown_j`, `ground_speed_mps`).
pub fn flight_json(f: &LegFlight) -> Value {
    // A FlightDoc is numbers, strings and maps only: it always converts.
    serde_json::to_value(flight_doc(f, 1.0)).unwrap_or(Value::Null)
}

/// The part covering most of a leg (the first on a tie): the leg's setting
/// where one is shown.
pub fn main_part(parts: &[LegPart]) -> &LegPart {
    // The part covering most of the leg (the first on a tie).
    parts.iter().fold(
        &parts[0],
        |a, p| if p.fraction > a.fraction { p } else { a },
    )
}

fn waypoint_doc(p: &Position, tag: &WaypointTag) -> WaypointDoc {
    let (lat, lon, x_m, y_m) = match *p {
        Position::LatLon { lat_deg, lon_deg } => (Some(lat_deg), Some(lon_deg), None, None),
        Position::Local { x_m, y_m } => (None, None, Some(x_m), Some(y_m)),
    };
    WaypointDoc {
        lat,
        lon,
        name: tag.name.clone(),
        radius_m: tag.radius_m,
        x_m,
        y_m,
    }
}

/// One leg of plan.json: the main part's setting and the totals over the
/// parts where it can be flown, why not where it cannot.
fn leg_doc(plan: &Plan, lp: &LegPlan) -> LegDoc {
    let leg = &lp.leg;
    let et = lp.dives_energy_time();
    let (depart_time, arrive_time) = leg_times(plan, lp);
    let mut d = LegDoc {
        arrive_time: Some(arrive_time),
        ascent: None,
        baseline_energy_j: lp.baseline.as_ref().ok().map(|f| f.energy_j.total),
        cycle_energy_j: None,
        cycle_time_s: None,
        cycles: None,
        depart_time: Some(depart_time),
        depth_cap_m: leg.depth_cap_m,
        depth_m: None,
        descent: None,
        dives: lp.dives(),
        dives_energy_j: et.map(|x| x.0),
        dives_time_s: et.map(|x| x.1),
        energy_breakdown_j: None,
        energy_j: None,
        feasible: lp.parts.is_ok(),
        from: waypoint_doc(&leg.start, &leg.from),
        ground_speed_mps: None,
        leg: leg.number(),
        length_m: leg.length_m,
        parts: None,
        reason: lp.parts.as_ref().err().cloned(),
        split: None,
        time_s: None,
        to: waypoint_doc(&leg.end, &leg.to),
        track_deg: leg.bearing_rad.to_degrees(),
    };
    if let Ok(parts) = &lp.parts {
        let main = flight_doc(&main_part(parts).flight, 1.0);
        d.ascent = Some(main.ascent);
        d.cycle_energy_j = Some(main.cycle_energy_j);
        d.cycle_time_s = Some(main.cycle_time_s);
        d.depth_m = Some(main.depth_m);
        d.descent = Some(main.descent);
        d.ground_speed_mps = Some(main.ground_speed_mps);
        // Totals over the parts, not the main part's.
        d.cycles = Some(lp.cycles());
        d.time_s = Some(lp.time_s());
        let e = lp.energy_j();
        d.energy_j = Some(e.total);
        d.energy_breakdown_j = Some(breakdown_doc(&e));
        d.split = Some(parts.len() > 1);
        d.parts = Some(
            parts
                .iter()
                .map(|p| FlightDoc {
                    fraction: Some(p.fraction),
                    length_m: Some(p.fraction * leg.length_m),
                    ..flight_doc(&p.flight, p.fraction)
                })
                .collect(),
        );
    }
    d
}

/// The plan as plan.json holds it (the `--output` file), without the
/// `current_source` and `route` that `optimize` and `route` add.
pub fn plan_doc(plan: &Plan, vehicle: &str, model: &str) -> PlanDoc {
    PlanDoc {
        baseline: BaselineDoc {
            energy_j: plan.baseline_energy_j,
            saving_percent: plan.saving_percent(),
            time_s: plan.baseline_time_s,
        },
        current_source: None,
        endurance: None,
        ensemble: None,
        legs: plan.legs.iter().map(|lp| leg_doc(plan, lp)).collect(),
        margins: margins_doc(&plan.margins),
        model: model.to_string(),
        name: plan.name.clone(),
        reason: plan.reason.clone(),
        replanned_from: None,
        route: None,
        shortfall: plan.shortfall.map(|s| match plan.status {
            PlanStatus::DeadlineMissed => Shortfall::Time { time_s: s },
            _ => Shortfall::Energy { energy_j: s },
        }),
        start_time: Some(plan.start_s.map(format_rfc3339)),
        status: plan.status.into(),
        total: TotalDoc {
            distance_m: plan.distance_m,
            energy_j: plan.energy_j,
            time_s: plan.time_s,
        },
        vehicle: vehicle.to_string(),
        warnings: Some(plan.warnings.clone()),
    }
}

/// The loader's statement of what the current was read from, typed.
pub fn current_source_doc(v: &Value) -> Result<CurrentSource, serde_json::Error> {
    CurrentSource::deserialize(v)
}

/// A leg's departure and arrival as RFC 3339 UTC, or nulls when the
/// mission gives no start_time.
fn leg_times(plan: &Plan, lp: &LegPlan) -> (Option<String>, Option<String>) {
    match plan.start_s {
        Some(_) => (
            Some(format_rfc3339(lp.depart_s)),
            Some(format_rfc3339(lp.arrive_s)),
        ),
        None => (None, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::{Current, LocalCurrent};
    use crate::model::{CycleConditions, CycleSetting, Ecm, Vehicle};
    use crate::plan::{Leg, fly_leg};

    #[test]
    fn flight_numbers_are_the_flight_json_values_at_their_paths() {
        let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
        let c = LocalCurrent::Uniform(Current {
            north_mps: -0.1,
            east_mps: 0.15,
        });
        let leg = Leg::straight(20_000.0, c, 1000.0).unwrap();
        let cond = CycleConditions {
            current_down_mps: 0.0,
            t_add_s: 600.0,
            t_com_s: 300.0,
        };
        let f = fly_leg(
            &ecm,
            &leg,
            &CycleSetting::symmetric(0.4, 25.0, 500.0),
            &cond,
        )
        .unwrap();
        let json = flight_json(&f);
        for (path, v) in FLIGHT_NUMBERS.iter().zip(flight_numbers(&f)) {
            let at = path.split('.').fold(&json, |j, k| &j[k]);
            assert_eq!(at.as_f64(), v, "{path}");
        }
        // Crabbing into a current from starboard: the heading is left of the track.
        assert!(json["descent"]["heading_deg"].as_f64().unwrap() > 270.0);
    }
}

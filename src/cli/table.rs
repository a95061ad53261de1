//! The plan table printed on the terminal: one row per leg (or leg
//! part) with its settings, times and energy, then the totals, the
//! baseline, the clock times and the warnings.

use std::fmt::Write as _;

use crate::model::PhaseGlide;
use crate::plan::clock::format_rfc3339;
use crate::plan::{LegFlight, LegPlan, Plan};

/// Smallest margin a flight keeps over both phases: (ballast fraction,
/// battery travel m); NaN where a phase has none.
fn least_kept(f: &LegFlight) -> (f64, f64) {
    let mut b = f64::INFINITY;
    let mut r = f64::INFINITY;
    for k in f.margins_kept.iter() {
        match k {
            Some(k) => {
                b = b.min(k.ballast_fraction);
                r = r.min(k.r_p1_m);
            }
            None => return (f64::NAN, f64::NAN),
        }
    }
    (b, r)
}

/// "a→b" for a leg, cut to `width` characters.
fn route_label(lp: &LegPlan, width: usize) -> String {
    let s = format!("{}→{}", lp.leg.from.name, lp.leg.to.name);
    if s.chars().count() > width {
        let mut t: String = s.chars().take(width.saturating_sub(1)).collect();
        t.push('…');
        t
    } else {
        s
    }
}

/// The lines under the plan table: totals, the baseline and the saving,
/// the legs' clock times and the warnings.
fn plan_totals(o: &mut String, plan: &Plan) {
    let na = |v: Option<f64>, scale: f64, prec: usize| {
        v.map_or("n/a".to_string(), |x| format!("{:.prec$}", x / scale))
    };
    let _ = writeln!(
        *o,
        "total: {:.2} km, {} h ({} days), {} kJ",
        plan.distance_m / 1e3,
        na(plan.time_s, 3600.0, 1),
        na(plan.time_s, 86400.0, 2),
        na(plan.energy_j, 1e3, 1),
    );
    let what = match plan.objective {
        crate::plan::Objective::TimeWithBattery(_) => "time",
        _ => "energy",
    };
    match (plan.baseline_energy_j, plan.baseline_time_s) {
        (Some(b), Some(t)) => {
            let saving = plan
                .saving_percent()
                .map_or(String::new(), |s| format!("; {what} saving {s:.1}%"));
            let _ = writeln!(
                *o,
                "baseline (one fixed setting): {:.1} kJ, {:.1} h{saving}",
                b / 1e3,
                t / 3600.0
            );
        }
        _ => {
            let _ = writeln!(*o, "baseline (one fixed setting): cannot fly every leg");
        }
    }
    if plan.start_s.is_some() {
        let _ = writeln!(*o, "times (UTC):");
        for lp in &plan.legs {
            let _ = writeln!(
                *o,
                "  leg {:>3}  depart {}  arrive {}",
                lp.leg.index + 1,
                format_rfc3339(lp.depart_s),
                format_rfc3339(lp.arrive_s)
            );
        }
    }
    for w in &plan.warnings {
        let _ = writeln!(*o, "warning: {w}");
    }
}

/// The readable plan table for stdout.
pub fn plan_table(plan: &Plan, vehicle: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{} — {} — {}", plan.name, vehicle, plan.status.name());
    if let Some(r) = &plan.reason {
        let _ = writeln!(o, "  {r}");
    }
    let m = &plan.margins;
    let _ = writeln!(
        o,
        "margins: ballast {:.0}% of range, battery {:.1} mm at each end, depth {:.0}% of rating, altitude {:.0} m",
        100.0 * m.ballast_fraction,
        1e3 * m.r_p1_m,
        100.0 * m.depth_rating_fraction,
        m.altitude_m
    );
    let rw = plan
        .legs
        .iter()
        .map(|lp| route_label(lp, usize::MAX).chars().count())
        .max()
        .unwrap_or(5)
        .clamp(5, 24);
    let _ = writeln!(
        o,
        "{:>3} {:<rw$} {:>7} {:>6} {:>14} {:>14} {:>13} {:>13} {:>13} {:>11} {:>6} {:>6} {:>5} {:>7} {:>7} {:>8} {:>10} {:>6} {:>6}  binding",
        "leg",
        "route",
        "len km",
        "dep m",
        "desc Vr/gam",
        "asc Vr/gam",
        "pitch d/a",
        "oil mL d/a",
        "batt mm d/a",
        "hdg d/a",
        "gs m/s",
        "cyc",
        "dives",
        "time h",
        "E kJ",
        "base kJ",
        "kept b%/mm",
        "km/d",
        "h/dive",
    );
    for lp in &plan.legs {
        let base = lp.baseline.as_ref().map_or("-".to_string(), |f| {
            format!("{:.1}", f.energy_j.total / 1e3)
        });
        let route = route_label(lp, rw);
        match &lp.parts {
            Ok(parts) => {
                let dives = lp.dives().map_or("-".into(), |d| d.to_string());
                for (k, p) in parts.iter().enumerate() {
                    let f = &p.flight;
                    let (d, a) = (&f.cycle.descent, &f.cycle.ascent);
                    let st = |g: &PhaseGlide, v: fn(&crate::model::SteadyGlide) -> f64| {
                        g.steady.as_ref().map_or(f64::NAN, v)
                    };
                    let label = if parts.len() > 1 {
                        format!("{}{}", lp.leg.number(), (b'a' + k as u8) as char)
                    } else {
                        format!("{}", lp.leg.number())
                    };
                    let (kb, kr) = least_kept(f);
                    let _ = writeln!(
                        o,
                        "{:>3} {:<rw$} {:>7.2} {:>6.0} {:>6.3}/{:>6.2}° {:>6.3}/{:>6.2}° {:>6.1}/{:>6.1} {:>6.0}/{:>6.0} {:>6.1}/{:>6.1} {:>5.0}/{:>5.0} {:>6.3} {:>6.1} {:>5} {:>7.2} {:>7.1} {:>8} {:>5.1}/{:>4.1} {:>6.1} {:>6.2}  {}",
                        label,
                        if k == 0 { route.as_str() } else { "" },
                        p.fraction * lp.leg.length_m / 1e3,
                        f.setting.depth_m,
                        d.speed_mps,
                        d.gamma_rad.to_degrees(),
                        a.speed_mps,
                        a.gamma_rad.to_degrees(),
                        st(d, |s| s.pitch_rad.to_degrees()),
                        st(a, |s| s.pitch_rad.to_degrees()),
                        st(d, |s| -s.ballast_kg / s.density_kg_per_m3 * 1e6),
                        st(a, |s| -s.ballast_kg / s.density_kg_per_m3 * 1e6),
                        st(d, |s| s.r_p1_m * 1e3),
                        st(a, |s| s.r_p1_m * 1e3),
                        f.heading_rad[0].to_degrees(),
                        f.heading_rad[1].to_degrees(),
                        f.ground_speed_mps,
                        p.fraction * f.cycles,
                        if k == 0 { dives.as_str() } else { "" },
                        p.fraction * f.time_s / 3600.0,
                        p.fraction * f.energy_j.total / 1e3,
                        if k == 0 { base.clone() } else { String::new() },
                        100.0 * kb,
                        1e3 * kr,
                        lp.leg.length_m / f.time_s * 86_400.0 / 1e3,
                        f.time_s / f.cycles / 3600.0,
                        crate::plan::binding_constraints(f, &plan.margins, lp.leg.depth_cap_m)
                            .join(", "),
                    );
                }
            }
            Err(why) => {
                let _ = writeln!(
                    o,
                    "{:>3} {:<rw$} {:>7.2}  INFEASIBLE: {why}",
                    lp.leg.number(),
                    route,
                    lp.leg.length_m / 1e3
                );
            }
        }
    }
    plan_totals(&mut o, plan);
    o
}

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
        crate::plan::Objective::EnergyPlusTime(_) => "energy + value of time",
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

/// Width of the default table, characters: a laptop terminal.
pub const TABLE_WIDTH: usize = 100;

/// A column of the leg table: its key, heading, width and whether the
/// default (100-character) table shows it; `--wide` shows every column.
/// New columns go to the end of the list and, unless they fit the
/// default's 100 characters, are `wide` only.
struct Column {
    head: &'static str,
    width: usize,
    default: bool,
}

/// The columns after `leg` and `route`, in order: energy first.
const COLUMNS: [Column; 17] = [
    Column {
        head: "E kJ",
        width: 7,
        default: true,
    },
    Column {
        head: "time h",
        width: 6,
        default: true,
    },
    Column {
        head: "len km",
        width: 6,
        default: false,
    },
    Column {
        head: "dep m",
        width: 5,
        default: true,
    },
    Column {
        head: "desc V/γ°",
        width: 11,
        default: true,
    },
    Column {
        head: "asc V/γ°",
        width: 11,
        default: true,
    },
    Column {
        head: "pitch° d/a",
        width: 11,
        default: true,
    },
    Column {
        head: "oil mL d/a",
        width: 10,
        default: true,
    },
    Column {
        head: "batt mm d/a",
        width: 11,
        default: false,
    },
    Column {
        head: "hdg° d/a",
        width: 9,
        default: false,
    },
    Column {
        head: "gs m/s",
        width: 6,
        default: false,
    },
    Column {
        head: "cyc",
        width: 6,
        default: false,
    },
    Column {
        head: "dives",
        width: 5,
        default: false,
    },
    Column {
        head: "base kJ",
        width: 8,
        default: false,
    },
    Column {
        head: "kept b%/mm",
        width: 10,
        default: false,
    },
    // Issue 21: what the schedule costs, beside the energy.
    Column {
        head: "km/d",
        width: 5,
        default: true,
    },
    Column {
        head: "h/dive",
        width: 6,
        default: true,
    },
];

/// Widest route label ("from→to") in the default table.
const ROUTE_WIDTH: usize = 14;

/// One line of the table: `leg`, `route`, then the cells of the shown
/// columns, right-aligned in their widths.
fn table_line(o: &mut String, leg: &str, route: &str, rw: usize, cells: &[String], wide: bool) {
    let _ = write!(o, "{leg:>3} {route:<rw$}");
    for (c, v) in COLUMNS.iter().zip(cells) {
        if wide || c.default {
            let _ = write!(o, " {v:>w$}", w = c.width);
        }
    }
    o.push('\n');
}

/// The cells of one leg part, in [`COLUMNS`] order.
fn part_cells(lp: &LegPlan, p: &crate::plan::LegPart, first: bool, base: &str) -> Vec<String> {
    let f = &p.flight;
    let (d, a) = (&f.cycle.descent, &f.cycle.ascent);
    let st = |g: &PhaseGlide, v: fn(&crate::model::SteadyGlide) -> f64| {
        g.steady.as_ref().map_or(f64::NAN, v)
    };
    let (kb, kr) = least_kept(f);
    let dives = lp.dives().map_or("-".into(), |d| d.to_string());
    vec![
        format!("{:.1}", p.fraction * f.energy_j.total / 1e3),
        format!("{:.2}", p.fraction * f.time_s / 3600.0),
        format!("{:.2}", p.fraction * lp.leg.length_m / 1e3),
        format!("{:.0}", f.setting.depth_m),
        format!("{:.3}/{:.1}", d.speed_mps, d.gamma_rad.to_degrees()),
        format!("{:.3}/{:.1}", a.speed_mps, a.gamma_rad.to_degrees()),
        format!(
            "{:.1}/{:.1}",
            st(d, |s| s.pitch_rad.to_degrees()),
            st(a, |s| s.pitch_rad.to_degrees())
        ),
        format!(
            "{:.0}/{:.0}",
            st(d, |s| -s.ballast_kg / s.density_kg_per_m3 * 1e6),
            st(a, |s| -s.ballast_kg / s.density_kg_per_m3 * 1e6)
        ),
        format!(
            "{:.1}/{:.1}",
            st(d, |s| s.r_p1_m * 1e3),
            st(a, |s| s.r_p1_m * 1e3)
        ),
        format!(
            "{:.0}/{:.0}",
            f.heading_rad[0].to_degrees(),
            f.heading_rad[1].to_degrees()
        ),
        format!("{:.3}", f.ground_speed_mps),
        format!("{:.1}", p.fraction * f.cycles),
        if first { dives } else { String::new() },
        if first {
            base.to_string()
        } else {
            String::new()
        },
        format!("{:.1}/{:.1}", 100.0 * kb, 1e3 * kr),
        // Made good along the leg, and one dive's time with its surfacing.
        format!("{:.1}", lp.leg.length_m / f.time_s * 86_400.0 / 1e3),
        format!("{:.2}", f.time_s / f.cycles / 3600.0),
    ]
}

/// The readable plan table for stdout: the columns that fit
/// [`TABLE_WIDTH`] characters, or with `wide` every column.
pub fn plan_table(plan: &Plan, vehicle: &str, wide: bool) -> String {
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
        .clamp(5, if wide { 24 } else { ROUTE_WIDTH });
    let heads: Vec<String> = COLUMNS.iter().map(|c| c.head.to_string()).collect();
    table_line(&mut o, "leg", "route", rw, &heads, wide);
    for lp in &plan.legs {
        let base = lp.baseline.as_ref().map_or("-".to_string(), |f| {
            format!("{:.1}", f.energy_j.total / 1e3)
        });
        let route = route_label(lp, rw);
        match &lp.parts {
            Ok(parts) => {
                for (k, p) in parts.iter().enumerate() {
                    let label = if parts.len() > 1 {
                        format!("{}{}", lp.leg.number(), (b'a' + k as u8) as char)
                    } else {
                        format!("{}", lp.leg.number())
                    };
                    let r = if k == 0 { route.as_str() } else { "" };
                    table_line(
                        &mut o,
                        &label,
                        r,
                        rw,
                        &part_cells(lp, p, k == 0, &base),
                        wide,
                    );
                }
            }
            Err(why) => {
                let _ = writeln!(
                    o,
                    "{:>3} {:<rw$} {:>7.2} km  INFEASIBLE: {why}",
                    lp.leg.number(),
                    route,
                    lp.leg.length_m / 1e3
                );
            }
        }
    }
    binding_lines(&mut o, plan);
    plan_totals(&mut o, plan);
    o
}

/// "binding:" and one line per leg naming what holds its setting (the
/// envelope, the margins or the depth cap); nothing when no leg is held.
fn binding_lines(o: &mut String, plan: &Plan) {
    let mut lines = Vec::new();
    for lp in &plan.legs {
        let Ok(parts) = &lp.parts else { continue };
        for (k, p) in parts.iter().enumerate() {
            let mut b =
                crate::plan::binding_constraints(&p.flight, &plan.margins, lp.leg.depth_cap_m);
            if let Some(o) = crate::plan::objective_binding(plan.objective, &lp.leg, &p.flight) {
                b.retain(|n| *n != "none");
                b.insert(0, o);
            }
            if b.is_empty() {
                continue;
            }
            let label = if parts.len() > 1 {
                format!("{}{}", lp.leg.number(), (b'a' + k as u8) as char)
            } else {
                format!("{}", lp.leg.number())
            };
            lines.push(format!("  leg {label}: {}", b.join(", ")));
        }
    }
    if !lines.is_empty() {
        o.push_str("binding:\n");
        for l in lines {
            o.push_str(&l);
            o.push('\n');
        }
    }
}

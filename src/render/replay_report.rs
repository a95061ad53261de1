//! The HTML report of `replay` (a real deployment against the planner): the
//! notes first, the totals and the verdict on the saving, the figure, and a
//! leg table with energy first that scrolls in its own box.

use std::fmt::Write as _;

use serde_json::Value;

use super::RenderError;
use super::plot::{Figure, to_svg};
use super::report_html::STYLE;
use crate::io::route_out::xml_escape as esc;

/// A number of `v` (scaled by `k`) with `d` decimals, "-" where there is none.
fn num(v: &Value, k: f64, d: usize) -> String {
    v.as_f64()
        .map_or("-".to_string(), |x| format!("{:.*}", d, x * k))
}

/// The strings of a JSON array, joined by "; " (none: empty).
fn joined(v: &Value) -> String {
    v.as_array()
        .map(|b| {
            b.iter()
                .filter_map(Value::as_str)
                .collect::<Vec<_>>()
                .join("; ")
        })
        .unwrap_or_default()
}

/// The report of `json` (what `replay --json` prints) with `figure` drawn in.
pub fn replay_report(json: &Value, figure: &Figure) -> Result<String, RenderError> {
    let mut o = String::new();
    let vehicle = json["vehicle"].as_str().unwrap_or("glider");
    o.push_str("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n");
    o.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n");
    let _ = writeln!(
        o,
        "<title>{}: glider-plan replay</title>\n<style>{STYLE}</style>\n</head>\n<body>",
        esc(vehicle)
    );
    let _ = writeln!(
        o,
        "<header>\n<h1>Replay of a deployment</h1>\n<p class=\"sub\">vehicle {}</p>",
        esc(vehicle)
    );
    // The notes (defaulted values, limits the pilot broke) and the skipped
    // dives first: they say how far the numbers below can be trusted.
    let mut notes: Vec<String> = json["notes"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|n| n.as_str().map(str::to_string))
        .collect();
    for s in json["skipped"].as_array().into_iter().flatten() {
        notes.push(format!(
            "dive {} skipped: {}",
            s["dive"],
            s["reason"].as_str().unwrap_or("")
        ));
    }
    if !notes.is_empty() {
        o.push_str("<div class=\"warnings\" id=\"warnings\">\n<h2>Notes</h2>\n<ul>\n");
        for n in &notes {
            let _ = writeln!(o, "<li>{}</li>", esc(n));
        }
        o.push_str("</ul>\n</div>\n");
    }
    o.push_str("</header>\n");
    totals(&mut o, &json["totals"]);
    let svg = to_svg(figure)?;
    let svg = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
    let _ = writeln!(
        o,
        "<section id=\"figure\">\n<h2>Energy per km along the deployment</h2>\n<figure>{svg}<figcaption>Measured (the battery counters), modelled for the settings the pilot flew, and planned for the same leg inside the same envelope.</figcaption></figure>\n</section>"
    );
    legs(
        &mut o,
        json["legs"].as_array().map_or(&[][..], Vec::as_slice),
    );
    let _ = writeln!(
        o,
        "<footer>glider-plan {} · replay</footer>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION")
    );
    Ok(o)
}

/// The summary: totals and the verdict on the saving.
fn totals(o: &mut String, t: &Value) {
    o.push_str("<section id=\"summary\">\n<h2>Summary</h2>\n<table class=\"summary\">\n");
    let verdict = match (t["saving_pct"].as_f64(), t["saving_shown"].as_bool()) {
        (Some(s), Some(shown)) => format!(
            "{s:.1} % of the model's energy for the pilot's settings ({}: the model's MAPE on these dives is {} %)",
            if shown { "shown" } else { "not shown" },
            num(&t["model_mape_pct"], 1.0, 1)
        ),
        _ => "no leg could be planned".to_string(),
    };
    let rows = [
        ("legs", num(&t["legs"], 1.0, 0)),
        (
            "distance made good",
            format!("{} km", num(&t["length_m"], 1e-3, 2)),
        ),
        (
            "measured energy (counters)",
            format!("{} kJ", num(&t["measured_j"], 1e-3, 1)),
        ),
        (
            "model, the pilot's settings",
            format!("{} kJ", num(&t["model_j"], 1e-3, 1)),
        ),
        (
            "plan, same legs and envelope",
            format!("{} kJ", num(&t["plan_j"], 1e-3, 1)),
        ),
        ("saving", verdict),
        (
            "km/day: measured / model / plan",
            format!(
                "{} / {} / {}",
                num(&t["measured_km_per_day"], 1.0, 1),
                num(&t["model_km_per_day"], 1.0, 1),
                num(&t["plan_km_per_day"], 1.0, 1)
            ),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(o, "<tr><td>{}</td><td>{}</td></tr>", esc(k), esc(&v));
    }
    o.push_str("</table>\n</section>\n");
}

/// Column headings of the leg table, energy first among the numbers.
const LEG_COLUMNS: [&str; 14] = [
    "dive",
    "measured (kJ)",
    "model (kJ)",
    "plan (kJ)",
    "saving (%)",
    "length (km)",
    "measured km/day",
    "plan km/day",
    "model error (%)",
    "pilot: speed (m/s) / angle (°) / depth (m)",
    "plan: descent speed (m/s) / angle (°)",
    "plan: depth (m)",
    "plan binding",
    "pilot outside limits",
];

/// One row per replayed dive, in a box that scrolls by itself.
fn legs(o: &mut String, legs: &[Value]) {
    o.push_str(
        "<section id=\"legs\">\n<h2>Legs</h2>\n<div class=\"wide\">\n<table class=\"legs\">\n<tr>",
    );
    for h in LEG_COLUMNS {
        let _ = write!(o, "<th>{}</th>", esc(h));
    }
    o.push_str("</tr>\n");
    for l in legs {
        let p = &l["plan"];
        let plan_cells = if p.get("infeasible").is_some() {
            let why = esc(p["infeasible"].as_str().unwrap_or(""));
            [format!("infeasible: {why}"), String::new(), String::new()]
        } else {
            [
                format!(
                    "{} / {}",
                    num(&p["descent"]["speed_mps"], 1.0, 3),
                    num(&p["descent"]["gamma_deg"], 1.0, 1)
                ),
                num(&p["depth_m"], 1.0, 0),
                esc(&joined(&p["binding"])),
            ]
        };
        let outside = joined(&l["pilot"]["outside_limits"]);
        let saving = match l["saving_shown"].as_bool() {
            Some(false) => format!("{} (not shown)", num(&l["saving_pct"], 1.0, 1)),
            _ => num(&l["saving_pct"], 1.0, 1),
        };
        let cells = [
            l["dive"].to_string(),
            num(&l["measured"]["energy_j"], 1e-3, 2),
            num(&l["model"]["energy_j"], 1e-3, 2),
            num(&p["energy_j"], 1e-3, 2),
            saving,
            num(&l["length_m"], 1e-3, 2),
            num(&l["measured"]["km_per_day"], 1.0, 1),
            num(&p["km_per_day"], 1.0, 1),
            num(&l["model"]["error_pct"], 1.0, 1),
            format!(
                "{} / {} / {}",
                num(&l["pilot"]["speed_mps"], 1.0, 3),
                num(&l["pilot"]["gamma_deg"], 1.0, 1),
                num(&l["pilot"]["depth_m"], 1.0, 0)
            ),
        ];
        o.push_str("<tr>");
        for c in &cells {
            let _ = write!(o, "<td>{}</td>", esc(c));
        }
        for c in &plan_cells {
            let _ = write!(o, "<td class=\"l\">{c}</td>");
        }
        let _ = write!(o, "<td class=\"l\">{}</td>", esc(&outside));
        o.push_str("</tr>\n");
    }
    o.push_str("</table>\n</div>\n</section>\n");
}

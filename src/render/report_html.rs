//! The plan report (`optimize --report plan.html`): one self-contained
//! HTML file to share (no scripts, no fonts or images fetched: the figures
//! are inline SVG) with the summary, the map, the per-leg table with the
//! settings, arrival times and margins, and the energy by leg and unit.
//!
//! The leg table reads the plan JSON (the `--output` file), so whatever the
//! plan file holds (times, margins) the report shows with the same names.
//! The markup is well-formed XML (polyglot HTML5), so XML tools read it too.

use std::fmt::Write as _;

use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::Value;

use super::RenderError;
use super::map::PlanMap;
use super::plot::{Drawing, palette, to_svg};
use crate::io::route_out::xml_escape as esc;
use crate::plan::waypoints::{waypoint_label, waypoints};
use crate::plan::{Plan, Position};

/// What the report is made of.
pub struct ReportInput<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// The plan as its JSON file has it.
    pub plan_json: &'a Value,
    /// The plan's map.
    pub map: &'a PlanMap<'a>,
    /// The mission file's name, for the header.
    pub mission_file: &'a str,
}

/// The energy units of the breakdown, as named in the plan JSON.
const UNITS: [(&str, &str); 5] = [
    ("buoyancy", "buoyancy engine"),
    ("pitch", "pitch motor"),
    ("control", "control unit"),
    ("sensors", "sensors"),
    ("comms", "communication"),
];

/// Energy by unit per leg, kJ, stacked bars.
pub struct EnergyChart {
    /// Per leg: its label and energy per unit (buoyancy, pitch, control,
    /// sensors, comms), kJ.
    pub legs: Vec<(String, [f64; 5])>,
}

impl EnergyChart {
    /// The chart of the plan JSON's legs (infeasible legs at zero).
    pub fn of(plan_json: &Value) -> Self {
        let legs = legs_of(plan_json)
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let b = &l["energy_breakdown_j"];
                let kj = UNITS.map(|(k, _)| b[k].as_f64().unwrap_or(0.0) / 1e3);
                (leg_number(l, i), kj)
            })
            .collect();
        Self { legs }
    }
}

impl Drawing for EnergyChart {
    fn size_px(&self) -> (u32, u32) {
        (1000, 420)
    }

    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), RenderError> {
        let e = RenderError::draw::<DB::ErrorType>;
        root.fill(&WHITE).map_err(e)?;
        let n = self.legs.len().max(1);
        let top = self
            .legs
            .iter()
            .map(|(_, v)| v.iter().sum::<f64>())
            .fold(0.0, f64::max);
        // Headroom above the tallest bar for the legend.
        let top = if top > 0.0 { 1.45 * top } else { 1.0 };
        let labels: Vec<String> = self.legs.iter().map(|l| l.0.clone()).collect();
        let fmt = move |x: &f64| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 1.0 && k as usize <= labels.len() {
                labels[k as usize - 1].clone()
            } else {
                String::new()
            }
        };
        let mut chart = ChartBuilder::on(root)
            .caption("Energy by leg and unit", ("sans-serif", 20))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(0.5..n as f64 + 0.5, 0.0..top)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n.min(40) + 1)
            .x_label_formatter(&fmt)
            .x_desc("leg")
            .y_desc("energy (kJ)")
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        let half = 0.36;
        for (u, (_, name)) in UNITS.iter().enumerate() {
            let c = palette(u);
            let bars = self.legs.iter().enumerate().map(move |(i, (_, v))| {
                let base: f64 = v[..u].iter().sum();
                let x = i as f64 + 1.0;
                Rectangle::new([(x - half, base), (x + half, base + v[u])], c.filled())
            });
            chart
                .draw_series(bars)
                .map_err(e)?
                .label(*name)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        Ok(())
    }
}

fn legs_of(plan_json: &Value) -> Vec<Value> {
    plan_json["legs"].as_array().cloned().unwrap_or_default()
}

/// A leg's number: its place in the plan, from 1 (as the table and the
/// messages number legs).
fn leg_number(_l: &Value, i: usize) -> String {
    (i + 1).to_string()
}

/// A number with `d` decimals, or "n/a".
fn f(v: &Value, d: usize) -> String {
    match v.as_f64() {
        Some(x) if x.is_finite() => format!("{x:.d$}"),
        _ => "n/a".into(),
    }
}

fn scaled(v: &Value, k: f64, d: usize) -> String {
    f(&v.as_f64().map_or(Value::Null, |x| Value::from(x * k)), d)
}

/// The text of a waypoint reference in plan.json: a name, a position
/// object, or a string.
fn place(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Object(o) => {
            if let Some(n) = o.get("name").and_then(Value::as_str) {
                return n.to_string();
            }
            match (o.get("lat"), o.get("lon"), o.get("x_m"), o.get("y_m")) {
                (Some(la), Some(lo), _, _) => format!("{}, {}", f(la, 4), f(lo, 4)),
                (_, _, Some(x), Some(y)) => format!("x {} m, y {} m", f(x, 0), f(y, 0)),
                _ => v.to_string(),
            }
        }
        Value::Null => String::new(),
        other => other.to_string(),
    }
}

pub(super) const STYLE: &str = "
body { font-family: 'DejaVu Sans', Verdana, Arial, sans-serif; margin: 24px auto; max-width: 1320px; color: #1a1a1a; padding: 0 16px; }
h1 { font-size: 26px; margin: 0 0 4px 0; }
h2 { font-size: 19px; margin: 28px 0 8px 0; border-bottom: 1px solid #ccc; padding-bottom: 4px; }
p.sub { color: #555; margin: 0 0 12px 0; }
.status { font-weight: bold; padding: 2px 8px; border-radius: 4px; }
.status.ok { background: #d9f2e1; color: #14532d; }
.status.bad { background: #fde2e1; color: #7f1d1d; }
table { border-collapse: collapse; font-size: 12px; }
th, td { border: 1px solid #d0d0d0; padding: 3px 4px; text-align: right; white-space: nowrap; }
th { background: #f2f4f7; }
td.l, th.l { text-align: left; }
tr.infeasible td { background: #fff1f0; }
table.summary td:first-child { text-align: left; font-weight: bold; }
.wide { overflow-x: auto; max-width: 100%; }
.warnings { background: #fff8e1; border: 1px solid #e0b000; border-radius: 4px; padding: 4px 14px; margin: 12px 0; }
.warnings h2 { border: none; margin: 6px 0 0 0; font-size: 17px; }
.warnings li { margin: 3px 0; }
figure { margin: 0; }
figure svg { max-width: 100%; height: auto; }
figcaption, p.note { color: #555; font-size: 13px; margin-top: 4px; }
footer { color: #777; font-size: 12px; margin-top: 32px; }
";

/// The report as one HTML document.
pub fn plan_report(r: &ReportInput) -> Result<String, RenderError> {
    let j = r.plan_json;
    let mut o = String::new();
    let title = format!(
        "{}: glider-plan report",
        j["name"].as_str().unwrap_or("plan")
    );
    o.push_str("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n");
    o.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n");
    let _ = writeln!(o, "<title>{}</title>", esc(&title));
    let _ = writeln!(o, "<style>{STYLE}</style>\n</head>\n<body>");
    summary(&mut o, r);
    route_comparison(&mut o, j);
    let caption = if r.map.overlays.tracks.is_empty() {
        "Legs coloured by energy per km; arrows: the current averaged over each leg's planned dive; grey: land where the current grid has no water."
    } else {
        "The route's legs coloured by energy per km, the straight legs dashed, the fixed-depth least-time (GGS2-style) route in green; arrows: the current averaged over each leg's planned dive; grey: land; sand: water too shallow to dive."
    };
    let _ = writeln!(
        o,
        "<section id=\"map\">\n<h2>Map</h2>\n<figure>{}<figcaption>{caption}</figcaption></figure>\n</section>",
        inline_svg(&to_svg(r.map)?)
    );
    waypoint_table(&mut o, r);
    leg_table(&mut o, j, r.map.names);
    margins(&mut o, j);
    let any_flown = legs_of(j).iter().any(|l| l["feasible"] == true);
    let chart = if any_flown {
        format!(
            "<figure>{}<figcaption>Energy of each leg by unit (kJ), the whole leg's dives including surface time.</figcaption></figure>",
            inline_svg(&to_svg(&EnergyChart::of(j))?)
        )
    } else {
        "<p class=\"note\">No leg can be flown: there is no energy to show.</p>".to_string()
    };
    let _ = writeln!(
        o,
        "<section id=\"energy\">\n<h2>Energy by leg</h2>\n{chart}\n</section>"
    );
    let _ = writeln!(
        o,
        "<footer>glider-plan {} · mission {} · energy model of Energy Consumption Modeling for Underwater Gliders Considering Ocean Currents and Seawater Density Variation</footer>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION"),
        esc(r.mission_file)
    );
    Ok(o)
}

/// An SVG document as an element inside the HTML (without any XML prolog).
fn inline_svg(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(k) => &svg[k..],
        None => svg,
    }
}

fn summary(o: &mut String, r: &ReportInput) {
    let j = r.plan_json;
    let status = j["status"].as_str().unwrap_or("?");
    let class = if status == "optimal" { "ok" } else { "bad" };
    let _ = writeln!(
        o,
        "<header>\n<h1>{}</h1>\n<p class=\"sub\">vehicle {} · model {} · <span class=\"status {class}\">{}</span></p>",
        esc(j["name"].as_str().unwrap_or("")),
        esc(j["vehicle"].as_str().unwrap_or("")),
        esc(j["model"].as_str().unwrap_or("")),
        esc(status)
    );
    if let Some(why) = j["reason"].as_str() {
        let _ = writeln!(o, "<p class=\"reason\">{}</p>", esc(why));
    }
    // The plan's warnings first: a forecast that ends before the arrival,
    // assumed units, defaulted vehicle values.
    if let Some(ws) = j["warnings"].as_array().filter(|w| !w.is_empty()) {
        o.push_str("<div class=\"warnings\" id=\"warnings\">\n<h2>Warnings</h2>\n<ul>\n");
        for w in ws {
            let _ = writeln!(o, "<li>{}</li>", esc(w.as_str().unwrap_or("")));
        }
        o.push_str("</ul>\n</div>\n");
    }
    o.push_str(
        "</header>\n<section id=\"summary\">\n<h2>Summary</h2>\n<table class=\"summary\">\n",
    );
    let t = &j["total"];
    let b = &j["baseline"];
    let legs = legs_of(j);
    let feasible = legs.iter().filter(|l| l["feasible"] == true).count();
    // Totals over some legs only are no totals: say so.
    let infeasible = feasible < legs.len();
    let with_unit = |v: &Value, k: f64, d: usize, unit: &str| {
        if infeasible {
            "n/a (not every leg can be flown)".to_string()
        } else {
            let x = scaled(v, k, d);
            if x == "n/a" { x } else { format!("{x} {unit}") }
        }
    };
    let days = |v: &Value| match v.as_f64() {
        Some(s) if !infeasible => format!(" ({:.2} days)", s / 86400.0),
        _ => String::new(),
    };
    let rows = [
        ("legs", format!("{} ({} feasible)", legs.len(), feasible)),
        (
            "distance",
            format!("{} km", scaled(&t["distance_m"], 1e-3, 2)),
        ),
        (
            "time",
            with_unit(&t["time_s"], 1.0 / 3600.0, 1, "h") + &days(&t["time_s"]),
        ),
        ("energy", with_unit(&t["energy_j"], 1e-3, 1, "kJ")),
        (
            "energy per km",
            match (t["energy_j"].as_f64(), t["distance_m"].as_f64()) {
                (Some(e), Some(d)) if d > 0.0 && !infeasible => format!("{:.2} kJ/km", e / d),
                _ => "n/a".into(),
            },
        ),
        (
            "baseline (one fixed setting)",
            match (b["energy_j"].as_f64(), b["time_s"].as_f64()) {
                (Some(e), Some(t)) => format!("{:.1} kJ, {:.1} h", e / 1e3, t / 3600.0),
                _ => "n/a (cannot fly every leg)".into(),
            },
        ),
        (
            "saving against the baseline",
            with_unit(&b["saving_percent"], 1.0, 1, "%"),
        ),
    ];
    for (k, v) in rows {
        let _ = writeln!(o, "<tr><td>{}</td><td>{}</td></tr>", esc(k), esc(&v));
    }
    if let Some(s) = j["shortfall"].as_object() {
        for (k, v) in s {
            let _ = writeln!(
                o,
                "<tr><td>shortfall ({})</td><td>{}</td></tr>",
                esc(k),
                f(v, 1)
            );
        }
    }
    for (k, v) in replanned_rows(&j["replanned_from"]) {
        let _ = writeln!(o, "<tr><td>{}</td><td>{}</td></tr>", esc(k), esc(&v));
    }
    let _ = writeln!(
        o,
        "<tr><td>mission file</td><td>{}</td></tr>\n</table>\n</section>",
        esc(r.mission_file)
    );
    let _ = r.plan;
}

/// The summary rows of a re-plan (`replanned_from`; none for a plan made
/// before launch): the surfacing it starts at, the waypoints it dropped,
/// each pack's battery, and whether the dives corrected the forecast.
fn replanned_rows(r: &Value) -> Vec<(&'static str, String)> {
    let Some(dive) = r["dive"].as_u64() else {
        return Vec::new();
    };
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let mut rows = vec![(
        "re-planned from",
        format!(
            "dive {dive} ({}), {} at {:.5}°N {:.5}°E",
            r["file"].as_str().unwrap_or("?"),
            r["time"].as_str().unwrap_or("?"),
            num(&r["fix"]["lat_deg"]),
            num(&r["fix"]["lon_deg"]),
        ),
    )];
    let reached: Vec<&str> = r["reached"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    if !reached.is_empty() {
        rows.push(("waypoints reached", reached.join(", ")));
    }
    for p in r["packs"].as_array().into_iter().flatten() {
        rows.push((
            "battery",
            format!(
                "{}: used {:.3} of {:.0} Ah, {:.2} Ah left above the {:.0} % reserve",
                p["pack"].as_str().unwrap_or("?"),
                num(&p["used_ah"]),
                num(&p["capacity_ah"]),
                num(&p["left_ah"]),
                100.0 * num(&r["reserve_fraction"]),
            ),
        ));
    }
    let c = &r["current_correction"];
    if c["applied"] == true {
        rows.push((
            "forecast corrected",
            format!(
                "by {} dives' measured currents (L {} km, T {} d)",
                c["dives_used"], c["length_km"], c["time_days"]
            ),
        ));
    }
    rows
}

/// Column headings of the leg table (units in them).
/// Energy comes first among the numbers: on a narrow screen the table
/// scrolls in its own box and what is cut off is the detail, not the energy.
const LEG_COLUMNS: [&str; 17] = [
    "leg",
    "from",
    "to",
    "energy (kJ)",
    "energy per km (kJ/km)",
    "time (h)",
    "length (km)",
    "dive depth (m)",
    "descent speed (m/s) / angle (°)",
    "ascent speed (m/s) / angle (°)",
    "pitch (°) d/a",
    "oil (mL) d/a",
    "battery (mm) d/a",
    "heading (°) d/a",
    "over ground (m/s)",
    "dives",
    "depart – arrive",
];

/// The waypoints: number, name, position.
fn waypoint_table(o: &mut String, r: &ReportInput) {
    o.push_str("<section id=\"waypoints\">\n<h2>Waypoints</h2>\n<table class=\"waypoints\">\n<thead><tr><th>#</th><th class=\"l\">name</th><th>position</th></tr></thead>\n<tbody>\n");
    for (i, p) in waypoints(r.plan).iter().enumerate() {
        let name = r.map.names.get(i).map_or("", |s| s.as_str());
        let pos = match *p {
            Position::LatLon { lat_deg, lon_deg } => format!(
                "{:.5}°{}, {:.5}°{}",
                lat_deg.abs(),
                if lat_deg < 0.0 { "S" } else { "N" },
                lon_deg.abs(),
                if lon_deg < 0.0 { "W" } else { "E" }
            ),
            Position::Local { x_m, y_m } => format!("x {x_m:.0} m north, y {y_m:.0} m east"),
        };
        let _ = writeln!(
            o,
            "<tr><td>{}</td><td class=\"l\">{}</td><td>{}</td></tr>",
            i + 1,
            esc(name),
            esc(&pos)
        );
    }
    o.push_str("</tbody>\n</table>\n</section>\n");
}

fn leg_table(o: &mut String, j: &Value, names: &[String]) {
    o.push_str("<section id=\"legs\">\n<h2>Legs</h2>\n<div class=\"wide\">\n<table class=\"legs\">\n<thead><tr>");
    for (k, c) in LEG_COLUMNS.iter().enumerate() {
        let cls = if (1..=2).contains(&k) {
            " class=\"l\""
        } else {
            ""
        };
        let _ = write!(o, "<th{cls}>{}</th>", esc(c));
    }
    o.push_str("</tr></thead>\n<tbody>\n");
    let mut elapsed_s = 0.0;
    for (i, l) in legs_of(j).iter().enumerate() {
        let n = leg_number(l, i);
        // Waypoint labels (name or number) as on the map; the plan file's
        // own names when it has them.
        let label = |v: &Value, k: usize| match v["name"].as_str().or(v.as_str()) {
            Some(s) if !s.is_empty() => s.to_string(),
            _ => waypoint_label(names, k),
        };
        let (from, to) = (label(&l["from"], i), label(&l["to"], i + 1));
        let depart = elapsed_s;
        elapsed_s += l["time_s"].as_f64().unwrap_or(0.0);
        let times = (
            time_text(&l["depart_time"], depart),
            time_text(&l["arrive_time"], elapsed_s),
        );
        if l["feasible"] != true {
            let _ = writeln!(
                o,
                "<tr class=\"infeasible\" data-leg=\"{n}\"><td>{n}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\" colspan=\"{}\">infeasible: {} (length {} km)</td></tr>",
                esc(&from),
                esc(&to),
                LEG_COLUMNS.len() - 3,
                esc(l["reason"].as_str().unwrap_or("")),
                scaled(&l["length_m"], 1e-3, 2)
            );
            continue;
        }
        let parts = l["parts"].as_array().cloned().unwrap_or_default();
        if parts.len() > 1 {
            // A split leg: one row per setting, then its totals.
            for (k, p) in parts.iter().enumerate() {
                let label = format!("{n}{}", (b'a' + k as u8) as char);
                leg_row(o, &label, &from, &to, p, ("", ""), "part");
            }
        }
        leg_row(o, &n, &from, &to, l, (&times.0, &times.1), "leg");
    }
    o.push_str("</tbody>\n</table>\n</div>\n<p class=\"note\">d/a: descent / ascent. Depart and arrive: hours from the start unless the plan has clock times. Dives: whole dives (fractional in parentheses).</p>\n</section>\n");
}

fn time_text(v: &Value, elapsed_s: f64) -> String {
    match v.as_str() {
        Some(s) => s.to_string(),
        None => format!("+{:.1} h", elapsed_s / 3600.0),
    }
}

/// One row of the leg table from a leg (or part) object of the plan JSON.
fn leg_row(
    o: &mut String,
    n: &str,
    from: &str,
    to: &str,
    l: &Value,
    times: (&str, &str),
    kind: &str,
) {
    let (d, a) = (&l["descent"], &l["ascent"]);
    let pair =
        |k: &str, s: f64, dp: usize| format!("{} / {}", scaled(&d[k], s, dp), scaled(&a[k], s, dp));
    let phase = |p: &Value| format!("{} / {}", f(&p["speed_mps"], 3), f(&p["gamma_deg"], 1));
    let length_m = l["length_m"].as_f64().unwrap_or(f64::NAN);
    let per_km = l["energy_j"]
        .as_f64()
        .map_or("n/a".into(), |e| format!("{:.2}", e / length_m));
    let dives = match (
        l["dives"].as_f64().or(l["whole_cycles"].as_f64()),
        l["cycles"].as_f64(),
    ) {
        (Some(w), Some(c)) => format!("{w:.0} ({c:.2})"),
        (None, Some(c)) => format!("{c:.2}"),
        _ => "n/a".into(),
    };
    let cells = [
        esc(from),
        esc(to),
        scaled(&l["energy_j"], 1e-3, 1),
        per_km,
        scaled(&l["time_s"], 1.0 / 3600.0, 2),
        scaled(&l["length_m"], 1e-3, 2),
        f(&l["depth_m"], 0),
        phase(d),
        phase(a),
        pair("pitch_deg", 1.0, 1),
        pair("oil_ml", 1.0, 0),
        pair("r_p1_m", 1e3, 1),
        pair("heading_deg", 1.0, 0),
        f(&l["ground_speed_mps"], 3),
        dives,
        if times.0.is_empty() {
            String::new()
        } else {
            format!("{} – {}", esc(times.0), esc(times.1))
        },
    ];
    let _ = write!(
        o,
        "<tr class=\"{kind}\" data-leg=\"{}\"><td>{}</td>",
        esc(n),
        esc(n)
    );
    for (k, c) in cells.iter().enumerate() {
        let cls = if k < 2 { " class=\"l\"" } else { "" };
        let _ = write!(o, "<td{cls}>{c}</td>");
    }
    o.push_str("</tr>\n");
}

/// The margins each leg keeps, when the plan reports them (`margins_kept`
/// on the leg or per phase): one row per leg and phase, one column per limit.
fn margins(o: &mut String, j: &Value) {
    let mut rows: Vec<(String, &str, serde_json::Map<String, Value>)> = Vec::new();
    let legs = legs_of(j);
    for (i, l) in legs.iter().enumerate() {
        let n = leg_number(l, i);
        for (phase, v) in [
            ("leg", &l["margins_kept"]),
            ("descent", &l["descent"]["margins_kept"]),
            ("ascent", &l["ascent"]["margins_kept"]),
        ] {
            if let Some(m) = v.as_object() {
                rows.push((n.clone(), phase, flatten(m)));
            }
        }
    }
    if rows.is_empty() {
        return;
    }
    let mut keys: Vec<String> = Vec::new();
    for (_, _, m) in &rows {
        for k in m.keys() {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    o.push_str("<section id=\"margins\">\n<h2>Margins kept</h2>\n<div class=\"wide\">\n<table class=\"margins\">\n<thead><tr><th>leg</th><th class=\"l\">phase</th>");
    for k in &keys {
        let _ = write!(o, "<th title=\"{}\">{}</th>", esc(k), esc(&readable(k)));
    }
    o.push_str("</tr></thead>\n<tbody>\n");
    for (n, phase, m) in &rows {
        let _ = write!(o, "<tr><td>{}</td><td class=\"l\">{phase}</td>", esc(n));
        for k in &keys {
            let v = m.get(k).map_or(String::new(), |v| match v.as_f64() {
                Some(x) => format!("{x:.3}"),
                None => place(v),
            });
            let _ = write!(o, "<td>{}</td>", esc(&v));
        }
        o.push_str("</tr>\n");
    }
    o.push_str("</tbody>\n</table>\n</div>\n</section>\n");
}

/// A plan.json key as a column heading: words for the underscores, the
/// unit suffix in parentheses, dotted parts joined by a colon
/// (`ballast.oil_ml` reads "ballast: oil (mL)").
pub fn readable(key: &str) -> String {
    const UNITS: [(&str, &str); 12] = [
        ("_percent", "%"),
        ("_deg", "°"),
        ("_mps", "m/s"),
        ("_ml", "mL"),
        ("_kg", "kg"),
        ("_kj", "kJ"),
        ("_j", "J"),
        ("_km", "km"),
        ("_mm", "mm"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
    ];
    key.split('.')
        .map(|part| {
            let (stem, unit) = UNITS
                .iter()
                .find_map(|(suf, u)| part.strip_suffix(suf).map(|s| (s, Some(*u))))
                .unwrap_or((part, None));
            let words = stem.replace('_', " ");
            match unit {
                Some(u) => format!("{words} ({u})"),
                None => words,
            }
        })
        .collect::<Vec<_>>()
        .join(": ")
}

/// The route's comparison, when the plan is a route's (`route` section):
/// the straight legs and the fixed-depth least-time (GGS2-style) route,
/// flown by the same leg cost, and what the route saves against each.
fn route_comparison(o: &mut String, j: &Value) {
    let r = &j["route"];
    if !r.is_object() {
        return;
    }
    let t = &j["total"];
    let row = |name: &str, v: &Value, saving_e: &Value, saving_t: &Value| {
        format!(
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(name),
            scaled(&v["energy_j"], 1e-3, 1),
            scaled(&v["time_s"], 1.0 / 3600.0, 1),
            scaled(&v["distance_m"], 1e-3, 1),
            f(saving_e, 1),
            f(saving_t, 1)
        )
    };
    o.push_str("<section id=\"route\">\n<h2>Route against the straight legs</h2>\n<div class=\"wide\">\n<table class=\"route\">\n<thead><tr><th class=\"l\">flown</th><th>energy (kJ)</th><th>time (h)</th><th>distance (km)</th><th>route saves, energy (%)</th><th>route saves, time (%)</th></tr></thead>\n<tbody>\n");
    o.push_str(&row("this route", t, &Value::Null, &Value::Null));
    o.push_str(&row(
        "straight legs",
        &r["straight"],
        &r["energy_saving_percent"],
        &r["time_saving_percent"],
    ));
    let fd = &r["fixed_depth"];
    if fd["energy_j"].is_number() || fd["time_s"].is_number() {
        let name = format!(
            "fixed-depth least-time route (GGS2-style, {} m at {} m/s)",
            f(&fd["depth_m"], 0),
            f(&fd["speed_mps"], 2)
        );
        o.push_str(&row(
            &name,
            fd,
            &fd["energy_saving_percent"],
            &fd["time_saving_percent"],
        ));
    } else if let Some(why) = fd["reason"].as_str() {
        let _ = writeln!(
            o,
            "<tr><td class=\"l\">fixed-depth least-time route (GGS2-style)</td><td class=\"l\" colspan=\"5\">none: {}</td></tr>",
            esc(why)
        );
    }
    o.push_str("</tbody>\n</table>\n</div>\n</section>\n");
}

/// Nested objects flattened to dotted keys.
fn flatten(m: &serde_json::Map<String, Value>) -> serde_json::Map<String, Value> {
    let mut out = serde_json::Map::new();
    for (k, v) in m {
        match v.as_object() {
            Some(inner) => {
                for (k2, v2) in flatten(inner) {
                    out.insert(format!("{k}.{k2}"), v2);
                }
            }
            None => {
                out.insert(k.clone(), v.clone());
            }
        }
    }
    out
}

//! What pilots see (issue 26): the route's map, report, KML and GPX; the
//! report's warnings and leg table; GeoJSON without float noise; the
//! terminal table's width, `--wide` and `-q`.

use std::path::Path;

use serde_json::Value;

use crate::common::{repo, run, stderr, stdout};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn mission(name: &str) -> String {
    repo()
        .join("missions")
        .join(format!("{name}.json"))
        .display()
        .to_string()
}

fn parse(text: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse_with_options(
        text,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("well-formed XML")
}

/// The report's structure that keeps it inside 1280 px: every table of
/// more than six columns sits in a `div.wide` (which scrolls by itself:
/// `overflow-x: auto`), and the leg table's energy is its fourth column.
fn check_report_fits(text: &str) {
    assert!(
        text.contains(".wide { overflow-x: auto; max-width: 100%; }"),
        "the wide box scrolls"
    );
    let doc = parse(text);
    for t in doc.descendants().filter(|n| n.has_tag_name("table")) {
        let cols = t
            .descendants()
            .find(|n| n.has_tag_name("tr"))
            .map_or(0, |tr| tr.children().filter(|c| c.is_element()).count());
        if cols > 6 {
            assert!(
                t.parent_element()
                    .is_some_and(|d| d.attribute("class") == Some("wide")),
                "a {cols}-column table {:?} outside a scrolling box",
                t.attribute("class")
            );
        }
    }
    let legs = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("legs"))
        .expect("leg table");
    let heads: Vec<&str> = legs
        .descendants()
        .filter(|n| n.has_tag_name("th"))
        .filter_map(|n| n.text())
        .collect();
    assert_eq!(
        &heads[..5],
        ["leg", "from", "to", "energy (kJ)", "energy per km (kJ/km)"]
    );
    assert!(heads.iter().all(|h| !h.contains('_')), "{heads:?}");
}

#[test]
fn the_forecast_report_states_the_warnings_at_the_top() {
    let dir = tempfile::tempdir().unwrap();
    let (html, plan) = (dir.path().join("r.html"), dir.path().join("p.json"));
    let o = run(&[
        "optimize",
        &mission("netcdf-forecast"),
        "-q",
        "-o",
        s(&plan),
        "--report",
        s(&html),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&html).unwrap();
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let warnings = p["warnings"].as_array().unwrap();
    // The forecast ends 96.8 h before the last arrival: the report says so.
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("96.8 h past"))
    );
    let at = text.find("id=\"warnings\"").expect("a warnings box");
    assert!(
        at < text.find("id=\"summary\"").unwrap(),
        "warnings before the summary"
    );
    for w in warnings {
        let escaped = w.as_str().unwrap().replace('\'', "&apos;");
        assert!(text.contains(&format!("<li>{escaped}</li>")), "{w}");
    }
    check_report_fits(&text);
}

#[test]
fn route_writes_report_kml_gpx_and_a_lat_lon_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n);
    let o = run(&[
        "route",
        &mission("netcdf-route"),
        "-o",
        s(&d("p.json")),
        "--report",
        s(&d("r.html")),
        "--kml",
        s(&d("r.kml")),
        "--gpx",
        s(&d("r.gpx")),
        "--plot",
        s(&d("m.svg")),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // One summary line naming every file.
    let said = stderr(&o);
    let wrote: Vec<&str> = said.lines().filter(|l| l.starts_with("wrote ")).collect();
    assert_eq!(wrote.len(), 1, "{said}");
    for n in ["p.json", "r.html", "r.kml", "r.gpx", "m.svg"] {
        assert!(wrote[0].contains(n), "{}", wrote[0]);
    }
    let p: Value = serde_json::from_str(&std::fs::read_to_string(d("p.json")).unwrap()).unwrap();
    let legs = p["legs"].as_array().unwrap();
    let route = &p["route"];

    // The report: the comparison with the straight legs and the GGS2-style route.
    let html = std::fs::read_to_string(d("r.html")).unwrap();
    check_report_fits(&html);
    assert!(html.contains("<h2>Route against the straight legs</h2>"));
    let straight_kj = route["straight"]["energy_j"].as_f64().unwrap() / 1e3;
    assert!(
        html.contains(&format!("<td>{straight_kj:.1}</td>")),
        "{straight_kj}"
    );
    let saving = route["energy_saving_percent"].as_f64().unwrap();
    assert!((saving - 10.9).abs() < 0.05, "{saving}");
    assert!(html.contains(&format!("<td>{saving:.1}</td>")));
    assert!(html.contains("fixed-depth least-time route (GGS2-style, 1000 m"));

    // KML: each leg its own colour (energy per km), pop-ups with readable names.
    let kml = std::fs::read_to_string(d("r.kml")).unwrap();
    let doc = parse(&kml);
    let colours: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Placemark"))
        .filter_map(|pm| pm.descendants().find(|n| n.has_tag_name("color")))
        .filter_map(|c| c.text())
        .collect();
    assert_eq!(colours.len(), legs.len());
    let mut distinct = colours.clone();
    distinct.sort();
    distinct.dedup();
    assert!(distinct.len() >= 4, "{colours:?}");
    // The dearest leg per km is the scale's yellow end (viridis 1: 253, 231, 37).
    assert!(colours.contains(&"ff25e7fd"), "{colours:?}");
    let e1 = legs[0]["energy_j"].as_f64().unwrap() / 1e3;
    assert!(kml.contains("Energy (kJ)") && kml.contains("Descent oil (mL)"));
    assert!(!kml.contains("energy_j") && !kml.contains("descent_oil_ml"));
    assert!(kml.contains(&format!("{e1:.1}")), "{e1}");

    // GPX: the route's waypoints, named where the mission names them.
    let gpx = std::fs::read_to_string(d("r.gpx")).unwrap();
    let g = parse(&gpx);
    let pts: Vec<_> = g
        .descendants()
        .filter(|n| n.has_tag_name("rtept"))
        .collect();
    assert_eq!(pts.len(), legs.len() + 1);
    let wps = route["waypoints"].as_array().unwrap();
    for (pt, w) in pts.iter().zip(wps) {
        let lat: f64 = pt.attribute("lat").unwrap().parse().unwrap();
        let lon: f64 = pt.attribute("lon").unwrap().parse().unwrap();
        assert!((lat - w["lat"].as_f64().unwrap()).abs() < 1e-7);
        assert!((lon - w["lon"].as_f64().unwrap()).abs() < 1e-7);
    }
    let name = |n: &roxmltree::Node| {
        n.children()
            .find(|c| c.has_tag_name("name"))
            .and_then(|c| c.text())
            .unwrap_or("")
            .to_string()
    };
    assert_eq!(name(&pts[0]), "West");
    assert_eq!(name(pts.last().unwrap()), "East");

    // The map: degrees on the axes, the names, the straight legs, the bank.
    let svg = std::fs::read_to_string(d("m.svg")).unwrap();
    for t in [
        "°N",
        "°E",
        "West",
        "East",
        "straight legs",
        "GGS2-style",
        "floor above",
        "leg number",
        "0.2 m/s",
        "20 km",
    ] {
        assert!(svg.contains(t), "{t}");
    }
}

/// Decimals in the text of a JSON number ("18.2" has 1).
fn decimals(t: &str) -> usize {
    let mantissa = t.split(['e', 'E']).next().unwrap();
    mantissa.split('.').nth(1).map_or(0, str::len)
}

#[test]
fn geojson_numbers_carry_no_float_noise() {
    let dir = tempfile::tempdir().unwrap();
    for (cmd, m) in [("optimize", "scs-transect"), ("route", "netcdf-route")] {
        let g = dir.path().join(format!("{m}.geojson"));
        let o = run(&[cmd, &mission(m), "-q", "--geojson", s(&g)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = std::fs::read_to_string(&g).unwrap();
        assert!(!text.contains("0000000"), "{m}: float noise");
        assert!(!text.contains("9999999"), "{m}: float noise");
        let v: Value = serde_json::from_str(&text).unwrap();
        for f in v["features"].as_array().unwrap() {
            for c in f["geometry"]["coordinates"]
                .to_string()
                .split([',', '[', ']'])
            {
                if !c.is_empty() {
                    assert!(decimals(c) <= 7, "{m}: coordinate {c}");
                }
            }
            for (k, x) in f["properties"].as_object().unwrap() {
                if let Some(n) = x.as_f64().filter(|_| x.is_f64()) {
                    // Six significant digits.
                    let digits: String = format!("{n:e}")
                        .split('e')
                        .next()
                        .unwrap()
                        .chars()
                        .filter(char::is_ascii_digit)
                        .collect();
                    assert!(digits.len() <= 6, "{m}: {k} = {n}");
                }
            }
        }
        // The first leg's energy still to a part in a million.
        let p0 = &v["features"][0]["properties"];
        assert!(p0["energy_j"].as_f64().unwrap() > 1e4);
    }
}

#[test]
fn the_table_fits_100_columns_unless_wide_and_quiet_prints_nothing() {
    for m in [
        "scs-transect",
        "netcdf-forecast",
        "norwegian-sea-seaglider",
        "battery",
    ] {
        let o = run(&["optimize", &mission(m)]);
        let out = stdout(&o);
        let table: Vec<&str> = out
            .lines()
            .take_while(|l| !l.starts_with("total:"))
            .collect();
        assert!(table.len() >= 4, "{m}: {out}");
        for l in &table {
            assert!(
                l.chars().count() <= 100,
                "{m}: {} chars: {l}",
                l.chars().count()
            );
        }
        let head = table.iter().find(|l| l.starts_with("leg ")).unwrap();
        assert!(
            head.contains("E kJ") && head.contains("oil mL d/a"),
            "{head}"
        );
        assert!(!head.contains("kept"), "{head}");
        let wide = stdout(&run(&["optimize", &mission(m), "--wide"]));
        let wide_head = wide.lines().find(|l| l.starts_with("leg ")).unwrap();
        for c in ["batt mm d/a", "hdg° d/a", "gs m/s", "base kJ", "kept b%/mm"] {
            assert!(wide_head.contains(c), "{c}: {wide_head}");
        }
        let q = run(&["optimize", &mission(m), "-q"]);
        assert!(q.stdout.is_empty(), "{m}: {}", stdout(&q));
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.json");
    let q = run(&["route", &mission("netcdf-route"), "-q", "-o", s(&p)]);
    assert_eq!(q.status.code(), Some(0));
    assert!(q.stdout.is_empty() && q.stderr.is_empty(), "{}", stderr(&q));
    assert!(p.exists());
}

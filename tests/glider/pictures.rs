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

pub(crate) fn parse(text: &str) -> roxmltree::Document<'_> {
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
pub(crate) fn check_report_fits(text: &str) {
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

/// The SVG's text elements: (text trimmed, x, y), px.
fn svg_texts(svg: &str) -> Vec<(String, f64, f64)> {
    let num = |n: &roxmltree::Node, a: &str| n.attribute(a).and_then(|v| v.parse().ok());
    parse(svg)
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| Some((n.text()?.trim().to_string(), num(&n, "x")?, num(&n, "y")?)))
        .collect()
}

/// The x, px, of the SVG's text elements that read `label`.
fn svg_text_x(svg: &str, label: &str) -> Vec<f64> {
    svg_texts(svg)
        .into_iter()
        .filter(|t| t.0 == label)
        .map(|t| t.1)
        .collect()
}

/// Decodes a PNG file: (width, height, RGB pixels).
fn png(path: &Path) -> image::RgbImage {
    image::load_from_memory(&std::fs::read(path).unwrap())
        .expect("a PNG that decodes")
        .to_rgb8()
}

#[test]
fn validate_figure_keeps_its_legend_beside_the_plot_in_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let sg = repo().join("tests/data/seaglider-sg561");
    let v = repo().join("vehicles/seaglider.json");
    for ext in ["png", "svg"] {
        let f = dir.path().join(format!("v.{ext}"));
        let o = run(&[
            "validate",
            s(&sg),
            "--vehicle",
            s(&v),
            "--plot",
            s(&f),
            "-q",
        ]);
        assert!(f.exists(), "{}", stderr(&o));
    }
    // The 720 x 540 panel, the title's 40 px, and the 300 px legend column.
    let img = png(&dir.path().join("v.png"));
    assert_eq!(img.dimensions(), (1020, 580));
    let svg = std::fs::read_to_string(dir.path().join("v.svg")).unwrap();
    assert!(svg.contains("width=\"1020\"") && svg.contains("height=\"580\""));
    // Every legend label starts right of the panel, where no point is.
    for label in [
        "model = measured",
        "with DAC (V_r through the water)",
        "without DAC (ground speed)",
    ] {
        let xs = svg_text_x(&svg, label);
        assert_eq!(xs.len(), 1, "{label} once");
        assert!(xs[0] > 720.0, "{label} at x {}", xs[0]);
    }
    // The PNG draws the legend there too: the filled blue point of "with
    // DAC" (palette 0) in the column, and no white-only column.
    let blue = (720..1020)
        .flat_map(|x| (0..580).map(move |y| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0 == [0, 114, 178])
        .count();
    assert!(blue > 10, "{blue} legend pixels");
}

#[test]
fn sweep_figure_has_one_legend_in_the_empty_cell_and_no_negative_zero() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("f9.svg");
    let o = run(&[
        "sweep",
        "--ground-speed",
        "0.2",
        "--current-north",
        "-0.5:0.1:0.01",
        "--gamma",
        "15:45:5",
        "--depth",
        "200:1000:200",
        "-o",
        s(&dir.path().join("f9.csv")),
        "--plot",
        s(&f),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&f).unwrap();
    // Three 560 px columns and no legend column: the legend sits in the
    // sixth cell (right of x = 1120, below the first row at 40 + 400).
    assert!(svg.contains("width=\"1680\""), "{}", &svg[..200]);
    let xs = svg_text_x(&svg, "|γ| = 20°");
    assert_eq!(xs.len(), 1, "one legend");
    assert!(xs[0] > 1120.0, "{xs:?}");
    let texts = svg_texts(&svg);
    let ticks: Vec<&str> = texts.iter().map(|t| t.0.as_str()).collect();
    assert!(
        ticks.contains(&"0") && ticks.contains(&"-0.50"),
        "{ticks:?}"
    );
    assert!(
        ticks
            .iter()
            .all(|t| !(t.starts_with('-') && t.parse::<f64>() == Ok(0.0))),
        "a negative zero tick"
    );
    let png_path = dir.path().join("f9.png");
    let o = run(&[
        "sweep",
        "--depth",
        "200:1000:200",
        "--gamma",
        "15:45:5",
        "--speed",
        "0.198:0.766:0.008",
        "-o",
        s(&dir.path().join("f8.csv")),
        "--plot",
        s(&png_path),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(png(&png_path).dimensions(), (1680, 840));
    let bytes = std::fs::metadata(&png_path).unwrap().len();
    assert!(bytes < 200_000, "{bytes} bytes");
}

#[test]
fn simulate_draws_depth_positive_down() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("s.svg");
    let o = run(&[
        "simulate",
        "--speed",
        "0.35",
        "--gamma",
        "25",
        "--depth",
        "500",
        "--plot",
        s(&f),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&f).unwrap();
    let texts = svg_texts(&svg);
    let has = |label: &str| texts.iter().any(|t| t.0 == label);
    let y_of = |label: &str| -> f64 {
        texts
            .iter()
            .find(|t| t.0 == label)
            .map(|t| t.2)
            .unwrap_or_else(|| panic!("tick {label}"))
    };
    assert!(has("depth (m)") && !svg.contains("minus depth"));
    assert!(!has("-500") && !has("-250"));
    // 500 m is drawn below 100 m, in the depth panel (the top 340 px).
    let (y100, y500) = (y_of("100"), y_of("500"));
    assert!(y500 > y100 && y500 < 340.0, "{y100} {y500}");
}

#[test]
fn currents_map_covers_the_routed_box_with_an_arrow_key() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, map) = (dir.path().join("c.csv"), dir.path().join("c.svg"));
    let o = run(&[
        "currents",
        &mission("netcdf-route"),
        "-o",
        s(&csv),
        "--plot",
        s(&map),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lats: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let lo = lats.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = lats.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // The routed detour reaches 35.86 N and its GGS2-style rival 35.83 N
    // (docs/routing.md); the map read for the route's box spans both.
    assert!(lo < 35.8 && hi > 36.3, "{lo} {hi}");
    let svg = std::fs::read_to_string(&map).unwrap();
    let texts = svg_texts(&svg);
    let has = |f: &dyn Fn(&str) -> bool| texts.iter().any(|t| f(&t.0));
    assert!(has(&|t| t == "arrow: current"));
    assert!(
        has(&|t| t.ends_with(" m/s") && t.len() < 10),
        "the key's speed"
    );
    assert!(has(&|t| t == "West") && has(&|t| t == "East"));
}

#[test]
fn simulate_flies_the_planned_settings_of_a_leg() {
    let dir = tempfile::tempdir().unwrap();
    let m = mission("norwegian-sea-seaglider");
    let plan = dir.path().join("p.json");
    let o = run(&["optimize", &m, "-q", "-o", s(&plan)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let o = run(&[
        "simulate",
        "--mission",
        &m,
        "--leg",
        "2",
        "--plan",
        s(&plan),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let r: Value = serde_json::from_str(&stdout(&o)).unwrap();
    // The cycle flown is leg 2's: its depth, speeds and |gamma| as planned.
    let (leg, flown) = (&p["legs"][1], &r["plan"]);
    let f = |v: &Value| v.as_f64().unwrap();
    assert_eq!(f(&flown["depth_m"]), f(&leg["depth_m"]));
    for ph in ["descent", "ascent"] {
        assert_eq!(f(&flown[ph]["speed_mps"]), f(&leg[ph]["speed_mps"]), "{ph}");
        let (a, b) = (f(&flown[ph]["gamma_deg"]), f(&leg[ph]["gamma_deg"]));
        assert!((a.abs() - b.abs()).abs() < 1e-9, "{ph}: {a} vs {b}");
    }
    // The settings come from the plan: giving them too is refused, as is
    // a leg the plan does not have.
    let o = run(&[
        "simulate",
        "--mission",
        &m,
        "--plan",
        s(&plan),
        "--speed",
        "0.3",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&[
        "simulate",
        "--mission",
        &m,
        "--leg",
        "99",
        "--plan",
        s(&plan),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // Without --plan the three settings are still required.
    let o = run(&["simulate", "--speed", "0.3"]);
    assert_eq!(o.status.code(), Some(2));
}

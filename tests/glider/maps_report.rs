//! From plan to people: the map, GeoJSON across the antimeridian, KML, the
//! HTML report (its structure always; rendered in headless Chromium when
//! /usr/bin/chromium exists), completions and man pages, missions from
//! standard input, and the "did you mean" hints.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::common::*;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Off Fiji, across 180: leg 1 crosses the antimeridian eastward, leg 2
/// stays west of it.
const ANTIMERIDIAN: &str = r#"{
  "name": "Across the date line",
  "current": {"uniform": {"north_mps": 0.05, "east_mps": 0.1}},
  "waypoints": [
    {"name": "Koro Sea", "lat": -17.0, "lon": 179.7},
    {"name": "Lau east", "lat": -17.3, "lon": -179.6},
    {"lat": -17.8, "lon": -179.2}
  ]
}"#;

/// The latitude at which the great circle through (lat1, lon1) and (lat2,
/// lon2) meets the meridian `lon` (all degrees), by the closed form
/// tan(lat) = (tan(lat1) sin(lon - lon2) - tan(lat2) sin(lon - lon1)) / sin(lon1 - lon2).
fn great_circle_lat_at(lat1: f64, lon1: f64, lat2: f64, lon2: f64, lon: f64) -> f64 {
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let (l1, l2, l) = (lon1.to_radians(), lon2.to_radians(), lon.to_radians());
    ((p1.tan() * (l - l2).sin() - p2.tan() * (l - l1).sin()) / (l1 - l2).sin())
        .atan()
        .to_degrees()
}

#[test]
fn geojson_legs_are_cut_at_the_antimeridian_with_waypoints_as_points() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.json", ANTIMERIDIAN);
    let (geo, plan) = (dir.path().join("r.geojson"), dir.path().join("p.json"));
    let o = run(&[
        "optimize",
        s(&m),
        "-q",
        "-o",
        s(&plan),
        "--geojson",
        s(&geo),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let g = read_json(&geo);
    let p = read_json(&plan);
    let f = g["features"].as_array().unwrap();
    assert_eq!(f.len(), 2 + 3, "two legs, three waypoints");
    // Leg 1: two parts meeting at +-180 at the same latitude, that of the
    // great circle there.
    assert_eq!(f[0]["geometry"]["type"], "MultiLineString");
    let parts = f[0]["geometry"]["coordinates"].as_array().unwrap();
    assert_eq!(parts.len(), 2);
    let (a, b) = (parts[0].as_array().unwrap(), parts[1].as_array().unwrap());
    let end = a.last().unwrap();
    let start = &b[0];
    assert_eq!(end[0], 180.0);
    assert_eq!(start[0], -180.0);
    assert_eq!(end[1], start[1]);
    let lat_x = great_circle_lat_at(-17.0, 179.7, -17.3, 180.4, 180.0);
    assert!(
        (end[1].as_f64().unwrap() - lat_x).abs() < 1e-5,
        "{end} vs {lat_x}"
    );
    assert_eq!(a[0][0], 179.7);
    assert_eq!(b.last().unwrap()[0], -179.6);
    for part in parts {
        for q in part.as_array().unwrap() {
            let lon = q[0].as_f64().unwrap();
            assert!((-180.0..=180.0).contains(&lon), "{lon}");
        }
        // Each part stays on its side: no step longer than a degree.
        for w in part.as_array().unwrap().windows(2) {
            assert!((w[1][0].as_f64().unwrap() - w[0][0].as_f64().unwrap()).abs() < 1.0);
        }
    }
    // Leg 2 does not cross: one LineString.
    assert_eq!(f[1]["geometry"]["type"], "LineString");
    // Each leg's settings in its properties, equal to the plan's.
    for (k, leg) in p["legs"].as_array().unwrap().iter().enumerate() {
        let props = &f[k]["properties"];
        assert_eq!(props["leg"], k + 1);
        // Six significant digits (the GeoJSON's documented precision).
        let close = |a: &Value, b: &Value| {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!((a - b).abs() <= 5e-6 * b.abs(), "{a} against {b}");
        };
        close(&props["energy_j"], &leg["energy_j"]);
        close(&props["depth_m"], &leg["depth_m"]);
        close(&props["descent_pitch_deg"], &leg["descent"]["pitch_deg"]);
        close(&props["ascent_oil_ml"], &leg["ascent"]["oil_ml"]);
        close(
            &props["descent_heading_deg"],
            &leg["descent"]["heading_deg"],
        );
    }
    assert_eq!(f[0]["properties"]["from"], "Koro Sea");
    assert_eq!(f[0]["properties"]["to"], "Lau east");
    assert_eq!(f[1]["properties"]["to"], "WP2", "unnamed: WP and its place");
    // Waypoints as points, [lon, lat].
    assert_eq!(f[2]["geometry"]["type"], "Point");
    assert_eq!(
        f[2]["geometry"]["coordinates"],
        serde_json::json!([179.7, -17.0])
    );
    assert_eq!(
        f[3]["geometry"]["coordinates"],
        serde_json::json!([-179.6, -17.3])
    );
    assert_eq!(f[3]["properties"]["name"], "Lau east");
    assert_eq!(f[4]["properties"]["waypoint"], 3);
}

#[test]
fn kml_is_well_formed_with_a_placemark_per_leg_and_waypoint() {
    let dir = tempfile::tempdir().unwrap();
    let m = crate::common::repo()
        .join("missions")
        .join("counter-current-grid.json");
    let (kml, plan) = (dir.path().join("r.kml"), dir.path().join("p.json"));
    let o = run(&["optimize", s(&m), "-q", "-o", s(&plan), "--kml", s(&kml)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&kml).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "kml");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.opengis.net/kml/2.2")
    );
    let placemarks: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Placemark"))
        .collect();
    assert_eq!(placemarks.len(), 3 + 4, "three legs, four waypoints");
    let name = |n: &roxmltree::Node| {
        n.children()
            .find(|c| c.has_tag_name("name"))
            .and_then(|c| c.text())
            .unwrap_or("")
            .to_string()
    };
    assert_eq!(name(&placemarks[0]), "Leg 1: west to band-west");
    assert_eq!(name(&placemarks[6]), "east");
    // The leg's description holds its settings, equal to the plan's.
    let p = read_json(&plan);
    let desc = placemarks[1]
        .children()
        .find(|c| c.has_tag_name("description"))
        .and_then(|c| c.text())
        .unwrap();
    let depth = p["legs"][1]["depth_m"].as_f64().unwrap();
    assert!(desc.contains("Dive depth (m)"), "{desc}");
    assert!(desc.contains(&format!("{depth:.0}")), "{desc}");
    // Leg lines run waypoint to waypoint, lon,lat,alt.
    let coords = placemarks[0]
        .descendants()
        .find(|c| c.has_tag_name("coordinates"))
        .and_then(|c| c.text())
        .unwrap();
    let pts: Vec<&str> = coords.split_whitespace().collect();
    assert!(pts[0].starts_with("112.0000000,18.2000000,0"), "{}", pts[0]);
    assert!(pts.last().unwrap().starts_with("112.2500000,18.2000000"));
}

const LOCAL: &str = r#"{
  "name": "Local box",
  "current": {"uniform": {"north_mps": 0.0, "east_mps": 0.1}},
  "waypoints": [{"name": "A", "x_m": 0, "y_m": 0}, {"x_m": 10000, "y_m": 0}, {"x_m": 10000, "y_m": 8000}]
}"#;

#[test]
fn xy_missions_need_an_origin_for_geojson_and_kml() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.json", LOCAL);
    let plan = dir.path().join("p.json");
    for flag in ["--geojson", "--kml"] {
        let out = dir.path().join("route.out");
        let o = run(&["optimize", s(&m), "-q", "-o", s(&plan), flag, s(&out)]);
        assert_eq!(o.status.code(), Some(2), "{flag}");
        assert!(stderr(&o).contains("origin"), "{}", stderr(&o));
        assert!(!out.exists() && !plan.exists(), "nothing written");
    }
    // With an origin: (0, 0) is the origin; 10 km north is 10 km / R of arc.
    let with = LOCAL.replace(
        "\"name\": \"Local box\",",
        "\"name\": \"Local box\", \"origin\": {\"lat\": -33.9, \"lon\": 151.3},",
    );
    let m = write(dir.path(), "m2.json", &with);
    let geo = dir.path().join("r.geojson");
    let o = run(&["optimize", s(&m), "-q", "--geojson", s(&geo)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let g = read_json(&geo);
    let pt = |k: usize| {
        let c = &g["features"][k]["geometry"]["coordinates"];
        (c[1].as_f64().unwrap(), c[0].as_f64().unwrap())
    };
    let (lat0, lon0) = pt(2);
    // Coordinates to 1e-7 degree.
    assert!((lat0 + 33.9).abs() < 1e-12 && (lon0 - 151.3).abs() < 1e-12);
    let (lat1, lon1) = pt(3);
    let dlat = (10_000.0 / 6_371_000.0f64).to_degrees();
    assert!((lat1 - (-33.9 + dlat)).abs() < 5.1e-8 && (lon1 - 151.3).abs() < 5.1e-8);
    let (_, lon2) = pt(4);
    assert!(lon2 > lon1, "east is east");
    // An origin on a lat/lon mission is refused.
    let bad = ANTIMERIDIAN.replace(
        "\"name\": \"Across the date line\",",
        "\"name\": \"x\", \"origin\": {\"lat\": 0, \"lon\": 0},",
    );
    let m = write(dir.path(), "m3.json", &bad);
    let o = run(&["optimize", s(&m), "-q"]);
    exit_2_saying(&o, "origin");
}

/// An x/y mission in a grid with an island of null (land) nodes at the
/// north-west corner, away from the route.
fn island_mission(dir: &Path) -> PathBuf {
    let xs: Vec<f64> = (0..9).map(|i| -20_000.0 + 10_000.0 * i as f64).collect();
    let ys: Vec<f64> = (0..10).map(|j| -20_000.0 + 10_000.0 * j as f64).collect();
    let field = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<Value>> {
        (0..xs.len())
            .map(|i| {
                (0..ys.len())
                    .map(|j| {
                        if i >= 6 && j <= 2 {
                            Value::Null
                        } else {
                            serde_json::json!(f(i, j))
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let grid = serde_json::json!({
        "x_m": xs, "y_m": ys,
        "north_mps": field(&|_, j| 0.05 + 0.002 * j as f64),
        "east_mps": field(&|i, _| 0.1 - 0.005 * i as f64),
    });
    write(dir, "grid.json", &grid.to_string());
    write(
        dir,
        "island.json",
        r#"{"name": "Island box", "current": {"grid": {"file": "grid.json"}},
            "waypoints": [{"name": "A", "x_m": 0, "y_m": 0}, {"x_m": 20000, "y_m": 30000},
                          {"name": "C", "x_m": 40000, "y_m": 50000}]}"#,
    )
}

fn count_pixels(png: &Path, pred: impl Fn([u8; 3]) -> bool) -> (usize, (u32, u32)) {
    let img = image::open(png).unwrap().to_rgb8();
    let n = img.pixels().filter(|p| pred(p.0)).count();
    (n, img.dimensions())
}

#[test]
fn map_shows_land_legs_in_colour_and_refuses_other_formats() {
    let dir = tempfile::tempdir().unwrap();
    let m = island_mission(dir.path());
    let png = dir.path().join("map.png");
    let svg = dir.path().join("map.svg");
    for p in [&png, &svg] {
        let o = run(&["optimize", s(&m), "-q", "--plot", s(p)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    // Land grey (196, 193, 184): the island is 3 x 3 nodes of a 9 x 10
    // grid, partly in view: thousands of pixels.
    let (land, (w, h)) = count_pixels(&png, |p| p == [196, 193, 184]);
    assert!(w == 1100 && h > 400, "{w} x {h}");
    assert!(land > 2_000, "{land} land pixels");
    // The legs in viridis ends: the cheaper leg dark purple, the dearer yellow.
    let (purple, _) = count_pixels(&png, |p| p == [68, 1, 84]);
    let (yellow, _) = count_pixels(&png, |p| p == [253, 231, 37]);
    assert!(purple > 300 && yellow > 300, "{purple} {yellow}");
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in ["east (km)", "north (km)", "kJ/km", "m/s", "km", "land"] {
        assert!(text.contains(label), "{label}");
    }
    // Names where given, WP<i> (i from 0, as plan.json names them) elsewhere.
    let labels: Vec<&str> = text
        .split("</text>")
        .filter_map(|t| t.rsplit('>').next().map(str::trim))
        .collect();
    for l in ["A", "WP1", "C"] {
        assert!(labels.contains(&l), "{l} in {labels:?}");
    }
    // Without land in the field, no grey.
    let still = write(dir.path(), "still.json", LOCAL);
    let o = run(&["optimize", s(&still), "-q", "--plot", s(&png)]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(count_pixels(&png, |p| p == [196, 193, 184]).0, 0);
    // Not a figure format: refused before planning, nothing written.
    let jpg = dir.path().join("map.jpg");
    let o = run(&["optimize", s(&m), "-q", "--plot", s(&jpg)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!jpg.exists());
}

#[test]
fn a_leg_across_land_is_refused_with_where() {
    let dir = tempfile::tempdir().unwrap();
    island_mission(dir.path());
    let m = write(
        dir.path(),
        "over.json",
        r#"{"name": "Over the island", "current": {"grid": {"file": "grid.json"}},
            "waypoints": [{"x_m": 0, "y_m": 0}, {"x_m": 50000, "y_m": -10000}]}"#,
    );
    // Issue 9: a leg over land is infeasible with where (exit 3), not bad input.
    let o = run(&["optimize", s(&m), "-q"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("crosses land near"), "{}", stderr(&o));
}

/// Fields of a report's leg rows: the `td` texts of each `tr.leg`.
fn leg_rows(doc: &roxmltree::Document) -> Vec<Vec<String>> {
    doc.descendants()
        .filter(|n| n.has_tag_name("tr") && n.attribute("class") == Some("leg"))
        .map(|tr| {
            tr.children()
                .filter(|c| c.has_tag_name("td"))
                .map(|c| c.text().unwrap_or("").to_string())
                .collect()
        })
        .collect()
}

#[test]
fn html_report_is_self_contained_with_summary_map_legs_and_chart() {
    let dir = tempfile::tempdir().unwrap();
    let m = crate::common::repo().join("missions").join("deadline.json");
    let (html, plan) = (dir.path().join("plan.html"), dir.path().join("p.json"));
    let o = run(&[
        "optimize",
        s(&m),
        "-q",
        "-o",
        s(&plan),
        "--report",
        s(&html),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(text.starts_with("<!DOCTYPE html>"));
    // Nothing fetched: no scripts, links, images or URLs other than XML namespaces.
    for bad in ["<script", "<link", "<img", "<iframe", "@import", "url("] {
        assert!(!text.contains(bad), "{bad}");
    }
    let urls = text.matches("http").count();
    let namespaces = text.matches("http://www.w3.org/").count();
    assert_eq!(urls, namespaces, "only namespace URIs");
    let doc = roxmltree::Document::parse_with_options(
        &text,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("well-formed (polyglot) HTML");
    let p = read_json(&plan);
    let by_tag = |t: &'static str| doc.descendants().filter(move |n| n.has_tag_name(t));
    let h1 = by_tag("h1").next().unwrap().text().unwrap();
    assert_eq!(h1, p["name"].as_str().unwrap());
    let sections: Vec<&str> = by_tag("section")
        .filter_map(|n| n.attribute("id"))
        .collect();
    let margins = p["legs"][0]["descent"]["margins_kept"].is_object();
    if margins {
        assert_eq!(
            sections,
            ["summary", "map", "waypoints", "legs", "margins", "energy"]
        );
    } else {
        assert_eq!(sections, ["summary", "map", "waypoints", "legs", "energy"]);
    }
    // Two inline figures: the map and the energy chart.
    let svgs: Vec<_> = by_tag("svg").collect();
    assert_eq!(svgs.len(), 2);
    assert!(
        svgs.iter()
            .all(|n| n.ancestors().any(|a| a.has_tag_name("figure")))
    );
    // One leg row per leg (a split leg adds part rows), with the plan's numbers.
    let legs = p["legs"].as_array().unwrap();
    let rows = leg_rows(&doc);
    assert_eq!(rows.len(), legs.len());
    for (k, (row, leg)) in rows.iter().zip(legs).enumerate() {
        assert_eq!(row[0], format!("{}", k + 1));
        let e = leg["energy_j"].as_f64().unwrap() / 1e3;
        // Energy first among the numbers, after leg, from and to.
        assert_eq!(row[3], format!("{e:.1}"), "leg {}", k + 1);
        let depth = leg["depth_m"].as_f64().unwrap();
        assert_eq!(row[7], format!("{depth:.0}"));
        let pitch = leg["descent"]["pitch_deg"].as_f64().unwrap();
        assert!(
            row[10].starts_with(&format!("{pitch:.1} / ")),
            "{}",
            row[10]
        );
    }
    let splits = legs.iter().filter(|l| l["split"] == true).count();
    let parts = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("part"))
        .count();
    assert_eq!(parts, 2 * splits, "a split leg shows both settings");
    // Arrival times: the last leg arrives at the plan's total time.
    let total_h = p["total"]["time_s"].as_f64().unwrap() / 3600.0;
    assert!(
        rows.last().unwrap()[16].ends_with(&format!("+{total_h:.1} h")),
        "{}",
        rows.last().unwrap()[16]
    );
    let summary = by_tag("table")
        .find(|n| n.attribute("class") == Some("summary"))
        .unwrap();
    let cells: Vec<&str> = summary.descendants().filter_map(|n| n.text()).collect();
    let e = p["total"]["energy_j"].as_f64().unwrap() / 1e3;
    assert!(cells.contains(&format!("{e:.1} kJ").as_str()), "{cells:?}");
    render_in_chromium(&html, dir.path());
}

#[test]
fn html_report_of_an_infeasible_plan_says_why_and_totals_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(
        dir.path(),
        "jet.json",
        r#"{"name": "Against a strong jet", "current": {"uniform": {"north_mps": -0.9, "east_mps": 0.0}},
            "waypoints": [{"name": "S", "lat": 18.0, "lon": 112.0}, {"name": "N", "lat": 18.2, "lon": 112.0}]}"#,
    );
    let html = dir.path().join("r.html");
    let o = run(&["optimize", s(&m), "-q", "--report", s(&html)]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let text = std::fs::read_to_string(&html).unwrap();
    let doc = roxmltree::Document::parse_with_options(
        &text,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .unwrap();
    let row = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("infeasible"))
        .expect("an infeasible row");
    assert_eq!(row.attribute("data-leg"), Some("1"));
    assert!(text.contains("no positive ground speed"));
    assert!(text.contains("<td>energy</td><td>n/a"), "no total energy");
    assert!(!text.contains("0.0 kJ"));
    // No chart of nothing: one figure (the map).
    assert_eq!(
        doc.descendants().filter(|n| n.has_tag_name("svg")).count(),
        1
    );
}

/// Renders the report headless and checks the screenshot has content: a
/// blank or unstyled page has almost no colour.
fn render_in_chromium(html: &Path, dir: &Path) {
    let chromium = Path::new("/usr/bin/chromium");
    if !chromium.exists() {
        eprintln!("/usr/bin/chromium not installed: report not rendered");
        return;
    }
    let shot = dir.join("shot.png");
    let profile = dir.join("profile");
    std::fs::create_dir(&profile).unwrap();
    let o = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            &format!("--user-data-dir={}", profile.display()),
            &format!("--screenshot={}", shot.display()),
            "--window-size=1400,2400",
            &format!("file://{}", html.display()),
        ])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(shot.exists(), "no screenshot: {}", stderr(&o));
    let img = image::open(&shot).unwrap().to_rgb8();
    let total = img.pixels().count();
    let ink = img
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c < 200))
        .count();
    let coloured = img
        .pixels()
        .filter(|p| {
            let [r, g, b] = p.0;
            r.max(g).max(b) - r.min(g).min(b) > 60
        })
        .count();
    // Text, tables, the map's legs and arrows and the chart's bars.
    assert!(ink > total / 100, "{ink} of {total} pixels inked");
    assert!(coloured > total / 200, "{coloured} coloured pixels");
}

#[test]
fn completions_and_man_pages_name_the_subcommands() {
    for shell in ["bash", "zsh", "fish"] {
        let o = run(&["completions", shell]);
        assert_eq!(o.status.code(), Some(0), "{shell}");
        let t = stdout(&o);
        assert!(t.len() > 1000, "{shell}: {} bytes", t.len());
        for sub in ["optimize", "simulate", "sweep", "calibrate", "man"] {
            assert!(t.contains(sub), "{shell} lacks {sub}");
        }
    }
    assert_eq!(run(&["completions", "tcsh"]).status.code(), Some(2));
    let o = run(&["man"]);
    assert_eq!(o.status.code(), Some(0));
    let t = stdout(&o);
    assert!(t.contains(".TH glider-plan 1"));
    for sub in [
        "glider\\-plan\\-optimize",
        "glider\\-plan\\-sweep",
        "glider\\-plan\\-completions",
    ] {
        assert!(t.contains(sub), "{sub}");
    }
    let dir = tempfile::tempdir().unwrap();
    let o = run(&["man", "-o", s(dir.path())]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let page = std::fs::read_to_string(dir.path().join("glider-plan-optimize.1")).unwrap();
    assert!(page.contains("\\-\\-report") && page.contains("\\-\\-kml"));
    assert!(std::fs::read_dir(dir.path()).unwrap().count() >= 12);
}

/// Runs the binary with `args`, `feed` writing its standard input on a
/// thread of its own (closed when `feed` returns) while the output is
/// read.
fn with_stdin(
    args: &[&str],
    feed: impl FnOnce(std::process::ChildStdin) + Send + 'static,
) -> std::process::Output {
    let mut child = Command::new(bin())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let input = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || feed(input));
    let o = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    o
}

#[test]
fn a_mission_on_stdin_plans_as_the_file_does() {
    let m = crate::common::repo()
        .join("missions")
        .join("scs-transect.json");
    let from_file = run(&["optimize", s(&m), "--json", "-q"]);
    assert_eq!(from_file.status.code(), Some(0));
    let text = std::fs::read(&m).unwrap();
    let from_stdin = with_stdin(&["optimize", "-", "--json", "-q"], move |mut i| {
        i.write_all(&text).unwrap()
    });
    assert_eq!(from_stdin.status.code(), Some(0), "{}", stderr(&from_stdin));
    assert!(!from_stdin.stdout.is_empty());
    assert_eq!(from_stdin.stdout, from_file.stdout);
    // Errors name standard input.
    let o = with_stdin(&["optimize", "-"], |mut i| {
        i.write_all(b"{\"name\": 3}").unwrap()
    });
    exit_2_saying(&o, "<stdin>:1");
    // An endless stream is cut off, not read into memory.
    let o = with_stdin(&["optimize", "-"], |mut input| {
        let block = vec![b' '; 1 << 20];
        // The reader stops early: a broken pipe ends the feed.
        for _ in 0..80 {
            if input.write_all(&block).is_err() {
                break;
            }
        }
    });
    exit_2_saying(&o, "at most 64 MiB");
}

#[test]
fn knots_radians_and_swapped_coordinates_get_a_did_you_mean() {
    let dir = tempfile::tempdir().unwrap();
    let base = r#"{"name": "h", "bounds": BOUNDS,
        "waypoints": [{"lat": 18.0, "lon": 112.0}, {"lat": 18.1, "lon": 112.1}]}"#;
    // 0.5-1.5 "m/s" is 0.257-0.772 m/s in knots: a warning, the plan runs.
    let m = write(
        dir.path(),
        "kn.json",
        &base.replace("BOUNDS", r#"{"speed_mps": [0.5, 1.5]}"#),
    );
    let o = run(&["optimize", s(&m), "-q"]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning") && e.contains("knots") && e.contains("0.257 to 0.772 m/s"),
        "{e}"
    );
    // Radians for degrees: 0.26-0.79 "degrees" is 15-45 degrees.
    let m = write(
        dir.path(),
        "rad.json",
        &base.replace("BOUNDS", r#"{"gamma_deg": [0.2618, 0.7854]}"#),
    );
    let o = run(&["optimize", s(&m), "-q"]);
    let e = stderr(&o);
    assert!(
        e.contains("radians") && e.contains("15.0 to 45.0 degrees"),
        "{e}"
    );
    // The default bounds warn of nothing.
    let m = write(dir.path(), "ok.json", &base.replace("BOUNDS", "{}"));
    let o = run(&["optimize", s(&m), "-q"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // Swapped lat/lon: impossible, so an error, with the swap suggested.
    let m = write(
        dir.path(),
        "sw.json",
        r#"{"name": "s", "waypoints": [{"lat": 112.0, "lon": 18.0}, {"lat": 18.1, "lon": 112.1}]}"#,
    );
    let o = run(&["optimize", s(&m), "-q"]);
    exit_2_saying(&o, "did you mean lat 18, lon 112");
    // The CLI flags warn too.
    let o = run(&[
        "evaluate", "--speed", "1.2", "--gamma", "0.4", "--depth", "500",
    ]);
    let e = stderr(&o);
    assert!(e.contains("--speed") && e.contains("knots"), "{e}");
    assert!(e.contains("--gamma") && e.contains("22.9 degrees"), "{e}");
}

#[test]
fn commands_that_write_files_take_short_flags() {
    for (cmd, quiet) in [
        ("optimize", true),
        ("simulate", true),
        ("sweep", true),
        ("batch", true),
        ("dac", true),
        ("validate", true),
        ("calibrate", false),
        ("man", false),
        ("export", false),
    ] {
        let help = stdout(&run(&[cmd, "--help"]));
        assert!(help.contains("-o, --output"), "{cmd}");
        assert_eq!(help.contains("-q, --quiet"), quiet, "{cmd}");
    }
}

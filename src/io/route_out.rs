//! The route on the globe: GeoJSON (RFC 7946) and KML (OGC 2.2) for GIS
//! tools and Google Earth. Legs follow their great circles (x/y legs their
//! straight lines) as dense polylines; GeoJSON legs are cut at the
//! antimeridian (RFC 7946 3.1.9); waypoints are points with their names.
//! An x/y mission needs its `origin` to be placed on the globe.

use std::fmt::Write as _;

use serde_json::{Value, json};

use crate::plan::doc::main_part;
use crate::plan::geometry::{interpolate, local_to_latlon};
use crate::plan::waypoints::{waypoint_label, waypoints};
use crate::plan::zones::ZoneOutline as MapZone;
use crate::plan::{Leg, LegPlan, Plan, Position};

/// Longest step between the points of a leg's polyline, m.
const TRACK_STEP_M: f64 = 10_000.0;
/// Most points per leg polyline.
const MAX_TRACK_POINTS: usize = 256;

/// A plan placed on the globe, for the GeoJSON and KML writers.
pub struct RouteGeo<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// One name per waypoint ("" where none: numbered from 1).
    pub names: &'a [String],
    /// (lat, lon) of the local origin, degrees, for x/y plans.
    pub origin: Option<(f64, f64)>,
    /// Per leg, the colour of its KML line as (red, green, blue) (the
    /// map's energy-per-km colour); empty: one green for every feasible leg.
    pub leg_rgb: Vec<Option<(u8, u8, u8)>>,
    /// No-go zones, written after the legs and waypoints.
    pub zones: &'a [MapZone],
}

/// Why a route cannot be placed on the globe.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RouteError {
    /// x/y waypoints and no `origin`.
    #[error(
        "the waypoints are x_m/y_m: give the mission an `origin` {{\"lat\": .., \"lon\": ..}} to place them on the globe"
    )]
    NoOrigin,
}

impl<'a> RouteGeo<'a> {
    /// The route of `plan`; an x/y plan without `origin` is refused.
    pub fn new(
        plan: &'a Plan,
        names: &'a [String],
        origin: Option<(f64, f64)>,
    ) -> Result<Self, RouteError> {
        let local = plan
            .legs
            .first()
            .is_some_and(|l| matches!(l.leg.start, Position::Local { .. }));
        if local && origin.is_none() {
            return Err(RouteError::NoOrigin);
        }
        Ok(Self {
            plan,
            names,
            origin,
            leg_rgb: Vec::new(),
            zones: &[],
        })
    }

    /// The route with each leg's KML colour.
    pub fn with_leg_colours(mut self, rgb: Vec<Option<(u8, u8, u8)>>) -> Self {
        self.leg_rgb = rgb;
        self
    }

    /// The route with the no-go zones it keeps out of.
    pub fn with_zones(mut self, zones: &'a [MapZone]) -> Self {
        self.zones = zones;
        self
    }

    /// Each zone's polygons as (lat, lon) rings.
    fn zone_rings(&self, z: &MapZone) -> Vec<Vec<Vec<(f64, f64)>>> {
        z.polygons
            .iter()
            .map(|p| {
                p.iter()
                    .map(|r| r.iter().map(|q| self.latlon(q)).collect())
                    .collect()
            })
            .collect()
    }

    /// (lat, lon) of a position, lon in [-180, 180).
    fn latlon(&self, p: &Position) -> (f64, f64) {
        match (*p, self.origin) {
            (Position::LatLon { lat_deg, lon_deg }, _) => {
                (lat_deg, (lon_deg + 180.0).rem_euclid(360.0) - 180.0)
            }
            (Position::Local { x_m, y_m }, Some(o)) => local_to_latlon(o, x_m, y_m),
            // Refused in `new`.
            (Position::Local { x_m, y_m }, None) => (x_m, y_m),
        }
    }

    /// The leg as a dense polyline, (lat, lon) with lon in [-180, 180).
    fn track(&self, leg: &Leg) -> Vec<(f64, f64)> {
        let n = ((leg.length_m / TRACK_STEP_M).ceil() as usize).clamp(1, MAX_TRACK_POINTS - 1);
        (0..=n)
            .map(|k| self.latlon(&interpolate(&leg.start, &leg.end, k as f64 / n as f64)))
            .collect()
    }

    fn waypoint_names(&self) -> Vec<String> {
        (0..=self.plan.legs.len())
            .map(|i| waypoint_label(self.names, i))
            .collect()
    }
}

/// A polyline cut where it crosses the antimeridian, as GeoJSON positions
/// [lon, lat]: each crossing ends one part at +-180 and starts the next at
/// -+180, at the latitude interpolated across the gap.
pub fn split_at_antimeridian(track: &[(f64, f64)]) -> Vec<Vec<[f64; 2]>> {
    let mut parts = vec![Vec::new()];
    for (k, &(lat, lon)) in track.iter().enumerate() {
        if k > 0 {
            let (lat0, lon0) = track[k - 1];
            let d = lon - lon0;
            if d.abs() > 180.0 {
                // Unwrap the step, find where it passes 180 (or -180).
                let east = d < 0.0; // e.g. 179 -> -179 runs east
                let lon1 = if east { lon + 360.0 } else { lon - 360.0 };
                let edge = if east { 180.0 } else { -180.0 };
                let f = (edge - lon0) / (lon1 - lon0);
                let lat_x = lat0 + f * (lat - lat0);
                if let Some(p) = parts.last_mut() {
                    p.push([edge, lat_x]);
                }
                parts.push(vec![[-edge, lat_x]]);
            }
        }
        if let Some(p) = parts.last_mut() {
            p.push([lon, lat]);
        }
    }
    parts.retain(|p| p.len() >= 2);
    parts
}

/// A leg's settings, flat and in reading order (leg, waypoints, depth,
/// descent, ascent, totals): the GeoJSON properties and the KML description.
fn leg_settings(lp: &LegPlan, from: &str, to: &str) -> Vec<(String, Value)> {
    let leg = &lp.leg;
    let mut m = Settings(Vec::new());
    m.insert("leg".into(), json!(leg.index + 1));
    m.insert("from".into(), json!(from));
    m.insert("to".into(), json!(to));
    m.insert("length_m".into(), json!(leg.length_m));
    m.insert("track_deg".into(), json!(leg.bearing_rad.to_degrees()));
    match &lp.parts {
        Ok(parts) => {
            let f = &main_part(parts).flight;
            m.insert("feasible".into(), json!(true));
            m.insert("depth_m".into(), json!(f.setting.depth_m));
            for (name, ph, hdg) in [
                ("descent", &f.cycle.descent, f.heading_rad[0]),
                ("ascent", &f.cycle.ascent, f.heading_rad[1]),
            ] {
                let s = ph.steady.as_ref();
                let mut put = |k: &str, v: Value| {
                    m.insert(format!("{name}_{k}"), v);
                };
                put("speed_mps", json!(ph.speed_mps));
                put("gamma_deg", json!(ph.gamma_rad.to_degrees()));
                put("pitch_deg", json!(s.map(|s| s.pitch_rad.to_degrees())));
                put(
                    "oil_ml",
                    json!(s.map(|s| -s.ballast_kg / s.density_kg_per_m3 * 1e6)),
                );
                put("r_p1_m", json!(s.map(|s| s.r_p1_m)));
                put("heading_deg", json!(hdg.to_degrees()));
            }
            m.insert("cycles".into(), json!(lp.cycles()));
            m.insert("dives".into(), json!(lp.dives()));
            m.insert("time_s".into(), json!(lp.time_s()));
            let e = lp.energy_j().total;
            m.insert("energy_j".into(), json!(e));
            m.insert("energy_per_km_j".into(), json!(e / (leg.length_m / 1e3)));
            m.insert("split".into(), json!(parts.len() > 1));
        }
        Err(why) => {
            m.insert("feasible".into(), json!(false));
            m.insert("reason".into(), json!(why));
        }
    }
    m.0
}

/// Settings in insertion order (a JSON map would sort them).
struct Settings(Vec<(String, Value)>);

impl Settings {
    fn insert(&mut self, k: String, v: Value) {
        self.0.push((k, v));
    }
}

/// Decimals of GeoJSON coordinates: 1e-7 degree, 1.1 cm of latitude.
pub const GEOJSON_COORD_DECIMALS: i32 = 7;
/// Significant digits of other GeoJSON numbers (settings, energies, times):
/// a part in a million, far finer than any setting a glider takes, and
/// free of float noise (`18.200000000000003` is written `18.2`).
pub const GEOJSON_SIGNIFICANT: usize = 6;

/// `x` to `d` decimals (the nearest double to the decimal: serde_json then
/// writes the short form).
fn round_decimals(x: f64, d: i32) -> f64 {
    let k = 10f64.powi(d);
    let r = (x * k).round() / k;
    if r.is_finite() { r } else { x }
}

/// `x` to [`GEOJSON_SIGNIFICANT`] significant digits.
fn round_significant(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.*e}", GEOJSON_SIGNIFICANT - 1)
        .parse()
        .unwrap_or(x)
}

/// Every float in `v` rounded to [`GEOJSON_SIGNIFICANT`] digits, except
/// under `coordinates`, rounded to [`GEOJSON_COORD_DECIMALS`] decimals.
fn round_json(v: &mut Value, coords: bool) {
    match v {
        Value::Number(n) if n.is_f64() => {
            if let Some(x) = n.as_f64() {
                let r = if coords {
                    round_decimals(x, GEOJSON_COORD_DECIMALS)
                } else {
                    round_significant(x)
                };
                *v = json!(r);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(|x| round_json(x, coords)),
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                round_json(x, coords || k == "coordinates");
            }
        }
        _ => {}
    }
}

/// The route as a GeoJSON FeatureCollection: one feature per leg (a
/// LineString, or a MultiLineString when it crosses the antimeridian) with
/// its settings as properties, then one Point per waypoint. Coordinates
/// are rounded to [`GEOJSON_COORD_DECIMALS`] decimals, other numbers to
/// [`GEOJSON_SIGNIFICANT`] significant digits.
pub fn route_geojson(r: &RouteGeo) -> Value {
    let mut v = route_geojson_exact(r);
    round_json(&mut v, false);
    v
}

/// [`route_geojson`] before rounding.
fn route_geojson_exact(r: &RouteGeo) -> Value {
    let names = r.waypoint_names();
    let mut features: Vec<Value> = r
        .plan
        .legs
        .iter()
        .map(|lp| {
            let i = lp.leg.index;
            let parts = split_at_antimeridian(&r.track(&lp.leg));
            let geometry = if parts.len() == 1 {
                json!({"type": "LineString", "coordinates": parts[0]})
            } else {
                json!({"type": "MultiLineString", "coordinates": parts})
            };
            json!({
                "type": "Feature",
                "geometry": geometry,
                "properties": Value::Object(leg_settings(lp, &names[i], &names[i + 1]).into_iter().collect()),
            })
        })
        .collect();
    for (i, p) in waypoints(r.plan).iter().enumerate() {
        let (lat, lon) = r.latlon(p);
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": [lon, lat]},
            "properties": {"waypoint": i + 1, "name": names[i]},
        }));
    }
    for z in r.zones {
        let polys: Vec<Vec<Vec<[f64; 2]>>> = r
            .zone_rings(z)
            .into_iter()
            .map(|p| {
                p.into_iter()
                    .map(|ring| ring.into_iter().map(|(lat, lon)| [lon, lat]).collect())
                    .collect()
            })
            .collect();
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "MultiPolygon", "coordinates": polys},
            "properties": {"no_go_zone": z.name, "buffer_m": z.buffer_m},
        }));
    }
    json!({
        "type": "FeatureCollection",
        "name": r.plan.name,
        "features": features,
    })
}

/// Escapes text for XML content and attributes.
pub fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            // Control characters other than tab and newlines are not XML.
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => {}
            c => o.push(c),
        }
    }
    o
}

/// A settings value as text: numbers to four significant places.
fn show(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => {
                let digits = (3 - x.abs().max(1e-300).log10().floor() as i32).clamp(0, 6) as usize;
                format!("{x:.digits$}")
            }
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Null => "n/a".into(),
        other => other.to_string(),
    }
}

/// The pop-up rows of a leg in reading order, energy first: a heading a
/// pilot reads (unit in parentheses) and the settings key it shows, with
/// the factor from the key's unit to the heading's.
const KML_ROWS: [(&str, &str, f64); 21] = [
    ("Energy (kJ)", "energy_j", 1e-3),
    ("Energy per km (kJ/km)", "energy_per_km_j", 1e-3),
    ("Time (h)", "time_s", 1.0 / 3600.0),
    ("Length (km)", "length_m", 1e-3),
    ("Track (°)", "track_deg", 1.0),
    ("Dive depth (m)", "depth_m", 1.0),
    ("Dives", "dives", 1.0),
    ("Cycles", "cycles", 1.0),
    ("Descent speed (m/s)", "descent_speed_mps", 1.0),
    ("Descent glide angle (°)", "descent_gamma_deg", 1.0),
    ("Descent pitch (°)", "descent_pitch_deg", 1.0),
    ("Descent oil (mL)", "descent_oil_ml", 1.0),
    ("Descent battery position (mm)", "descent_r_p1_m", 1e3),
    ("Descent heading (°)", "descent_heading_deg", 1.0),
    ("Ascent speed (m/s)", "ascent_speed_mps", 1.0),
    ("Ascent glide angle (°)", "ascent_gamma_deg", 1.0),
    ("Ascent pitch (°)", "ascent_pitch_deg", 1.0),
    ("Ascent oil (mL)", "ascent_oil_ml", 1.0),
    ("Ascent battery position (mm)", "ascent_r_p1_m", 1e3),
    ("Ascent heading (°)", "ascent_heading_deg", 1.0),
    ("Split in parts", "split", 1.0),
];

/// A leg's KML pop-up: a two-column table of [`KML_ROWS`] (and the reason
/// for an infeasible leg).
fn kml_description(settings: &[(String, Value)]) -> String {
    let get = |k: &str| settings.iter().find(|(n, _)| n == k).map(|(_, v)| v);
    let mut desc = String::from("<table>");
    let mut row = |label: &str, text: String| {
        let _ = write!(
            desc,
            "<tr><th align=\"left\">{}</th><td align=\"right\">{}</td></tr>",
            xml_escape(label),
            xml_escape(&text)
        );
    };
    if let Some(why) = get("reason") {
        row("Infeasible", show(why));
    }
    for (label, key, k) in KML_ROWS {
        let Some(v) = get(key) else { continue };
        let text = match v {
            Value::Bool(b) => (if *b { "yes" } else { "no" }).to_string(),
            Value::Number(n) if n.is_f64() || k != 1.0 => {
                show(&json!(n.as_f64().unwrap_or(f64::NAN) * k))
            }
            other => show(other),
        };
        row(label, text);
    }
    desc.push_str("</table>");
    desc
}

/// A KML colour (`aabbggrr`, opaque) of (red, green, blue).
fn kml_colour((r, g, b): (u8, u8, u8)) -> String {
    format!("ff{b:02x}{g:02x}{r:02x}")
}

/// The route as KML: a folder of leg placemarks (LineStrings, tessellated,
/// each coloured as [`RouteGeo::leg_rgb`] says (the map's energy-per-km
/// colours), else green; red for an infeasible leg) whose pop-ups show the
/// leg's energy, time and settings under readable headings, and a folder
/// of waypoint placemarks.
pub fn route_kml(r: &RouteGeo) -> String {
    let names = r.waypoint_names();
    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(o, r#"<kml xmlns="http://www.opengis.net/kml/2.2">"#);
    let _ = writeln!(o, "<Document>");
    let _ = writeln!(o, "<name>{}</name>", xml_escape(&r.plan.name));
    for (id, colour) in [("leg", "ff00aa00"), ("infeasible", "ff0000dd")] {
        let _ = writeln!(
            o,
            r#"<Style id="{id}"><LineStyle><color>{colour}</color><width>4</width></LineStyle></Style>"#
        );
    }
    let _ = writeln!(o, "<Folder><name>Legs</name>");
    for (k, lp) in r.plan.legs.iter().enumerate() {
        let i = lp.leg.index;
        let settings = leg_settings(lp, &names[i], &names[i + 1]);
        let desc = kml_description(&settings);
        let _ = writeln!(o, "<Placemark>");
        let _ = writeln!(
            o,
            "<name>Leg {}: {} to {}</name>",
            i + 1,
            xml_escape(&names[i]),
            xml_escape(&names[i + 1])
        );
        let _ = writeln!(o, "<description>{}</description>", xml_escape(&desc));
        match (lp.parts.is_ok(), r.leg_rgb.get(k).copied().flatten()) {
            (true, Some(rgb)) => {
                let _ = writeln!(
                    o,
                    "<Style><LineStyle><color>{}</color><width>5</width></LineStyle></Style>",
                    kml_colour(rgb)
                );
            }
            (true, None) => {
                let _ = writeln!(o, "<styleUrl>#leg</styleUrl>");
            }
            (false, _) => {
                let _ = writeln!(o, "<styleUrl>#infeasible</styleUrl>");
            }
        }
        let coords: Vec<String> = r
            .track(&lp.leg)
            .iter()
            .map(|(lat, lon)| format!("{lon:.7},{lat:.7},0"))
            .collect();
        let _ = writeln!(
            o,
            "<LineString><tessellate>1</tessellate><coordinates>{}</coordinates></LineString>",
            coords.join(" ")
        );
        let _ = writeln!(o, "</Placemark>");
    }
    let _ = writeln!(o, "</Folder>");
    let _ = writeln!(o, "<Folder><name>Waypoints</name>");
    for (i, p) in waypoints(r.plan).iter().enumerate() {
        let (lat, lon) = r.latlon(p);
        let _ = writeln!(
            o,
            "<Placemark><name>{}</name><description>waypoint {}: {lat:.6}, {lon:.6}</description><Point><coordinates>{lon:.7},{lat:.7},0</coordinates></Point></Placemark>",
            xml_escape(&names[i]),
            i + 1
        );
    }
    let _ = writeln!(o, "</Folder>");
    if !r.zones.is_empty() {
        let _ = writeln!(o, "<Folder><name>No-go zones</name>");
        for z in r.zones {
            let _ = writeln!(
                o,
                "<Placemark><name>{}</name><description>no-go zone, {:.0} m buffer</description><Style><LineStyle><color>ff1e1ec8</color><width>2</width></LineStyle><PolyStyle><color>401e1ec8</color></PolyStyle></Style><MultiGeometry>",
                xml_escape(&z.name),
                z.buffer_m
            );
            for poly in r.zone_rings(z) {
                let _ = write!(o, "<Polygon>");
                for (k, ring) in poly.iter().enumerate() {
                    let c: Vec<String> = ring
                        .iter()
                        .map(|(lat, lon)| format!("{lon:.7},{lat:.7},0"))
                        .collect();
                    let tag = if k == 0 {
                        "outerBoundaryIs"
                    } else {
                        "innerBoundaryIs"
                    };
                    let _ = write!(
                        o,
                        "<{tag}><LinearRing><coordinates>{}</coordinates></LinearRing></{tag}>",
                        c.join(" ")
                    );
                }
                let _ = writeln!(o, "</Polygon>");
            }
            let _ = writeln!(o, "</MultiGeometry></Placemark>");
        }
        let _ = writeln!(o, "</Folder>");
    }
    let _ = writeln!(o, "</Document>");
    let _ = writeln!(o, "</kml>");
    o
}

/// The route as GPX 1.1 (chart plotters, OpenCPN, handheld GPS): the
/// waypoints as `wpt`, one `rte` through them whose points carry the
/// names and, from the second on, the leg that ends there (number,
/// energy, time) in `desc`, and one `trk` along the legs' great circles. Coordinates to 1e-7 degree, longitudes in
/// [-180, 180).
pub fn route_gpx(r: &RouteGeo) -> String {
    let names = r.waypoint_names();
    let pts = waypoints(r.plan);
    let mut o = String::new();
    let _ = writeln!(o, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        o,
        r#"<gpx version="1.1" creator="glider-plan" xmlns="http://www.topografix.com/GPX/1/1">"#
    );
    let _ = writeln!(
        o,
        "<metadata><name>{}</name></metadata>",
        xml_escape(&r.plan.name)
    );
    for (i, p) in pts.iter().enumerate() {
        let (lat, lon) = r.latlon(p);
        let _ = writeln!(
            o,
            r#"<wpt lat="{lat:.7}" lon="{lon:.7}"><name>{}</name></wpt>"#,
            xml_escape(&names[i])
        );
    }
    let _ = writeln!(o, "<rte><name>{}</name>", xml_escape(&r.plan.name));
    for (i, p) in pts.iter().enumerate() {
        let (lat, lon) = r.latlon(p);
        let desc = match i.checked_sub(1).and_then(|k| r.plan.legs.get(k)) {
            Some(lp) => match &lp.parts {
                Ok(_) => format!(
                    "end of leg {}: {:.1} kJ, {:.1} h",
                    i,
                    lp.energy_j().total / 1e3,
                    lp.time_s() / 3600.0
                ),
                Err(why) => format!("end of leg {i}: infeasible ({why})"),
            },
            None => "start".to_string(),
        };
        let _ = writeln!(
            o,
            r#"<rtept lat="{lat:.7}" lon="{lon:.7}"><name>{}</name><desc>{}</desc></rtept>"#,
            xml_escape(&names[i]),
            xml_escape(&desc)
        );
    }
    let _ = writeln!(o, "</rte>");
    // The track: each leg along its great circle (points every 10 km at
    // most), for plotters that draw a route's legs as rhumb lines.
    let _ = writeln!(o, "<trk><name>{}</name><trkseg>", xml_escape(&r.plan.name));
    for (k, lp) in r.plan.legs.iter().enumerate() {
        let t = r.track(&lp.leg);
        // Each leg after the first starts where the one before ended.
        for (lat, lon) in t.iter().skip(usize::from(k > 0)) {
            let _ = writeln!(o, r#"<trkpt lat="{lat:.7}" lon="{lon:.7}"/>"#);
        }
    }
    let _ = writeln!(o, "</trkseg></trk>");
    let _ = writeln!(o, "</gpx>");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_track_across_180_is_cut_there_on_both_sides() {
        let parts = split_at_antimeridian(&[(10.0, 179.0), (12.0, -179.0), (13.0, -178.0)]);
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0], vec![[179.0, 10.0], [180.0, 11.0]]);
        assert_eq!(
            parts[1],
            vec![[-180.0, 11.0], [-179.0, 12.0], [-178.0, 13.0]]
        );
        // Westward.
        let parts = split_at_antimeridian(&[(0.0, -179.5), (1.0, 179.5)]);
        assert_eq!(
            parts,
            vec![
                vec![[-179.5, 0.0], [-180.0, 0.5]],
                vec![[180.0, 0.5], [179.5, 1.0]]
            ]
        );
        // No crossing: one part unchanged.
        assert_eq!(split_at_antimeridian(&[(0.0, 10.0), (1.0, 11.0)]).len(), 1);
    }

    #[test]
    fn xml_text_is_escaped() {
        assert_eq!(xml_escape("a<b & \"c\"\u{1}"), "a&lt;b &amp; &quot;c&quot;");
    }
}

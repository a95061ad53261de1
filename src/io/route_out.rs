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
        })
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

/// The route as a GeoJSON FeatureCollection: one feature per leg (a
/// LineString, or a MultiLineString when it crosses the antimeridian) with
/// its settings as properties, then one Point per waypoint.
pub fn route_geojson(r: &RouteGeo) -> Value {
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

/// The route as KML: a folder of leg placemarks (LineStrings, tessellated,
/// coloured green or red for feasible or not) whose descriptions hold the
/// leg's settings, and a folder of waypoint placemarks.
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
    for lp in &r.plan.legs {
        let i = lp.leg.index;
        let settings = leg_settings(lp, &names[i], &names[i + 1]);
        let mut desc = String::from("<table>");
        for (k, v) in &settings {
            let _ = write!(
                desc,
                "<tr><td>{k}</td><td>{}</td></tr>",
                xml_escape(&show(v))
            );
        }
        desc.push_str("</table>");
        let style = if lp.parts.is_ok() {
            "leg"
        } else {
            "infeasible"
        };
        let _ = writeln!(o, "<Placemark>");
        let _ = writeln!(
            o,
            "<name>Leg {}: {} to {}</name>",
            i + 1,
            xml_escape(&names[i]),
            xml_escape(&names[i + 1])
        );
        let _ = writeln!(o, "<description>{}</description>", xml_escape(&desc));
        let _ = writeln!(o, "<styleUrl>#{style}</styleUrl>");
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
    let _ = writeln!(o, "</Document>");
    let _ = writeln!(o, "</kml>");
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

//! A mission's `avoid` list read into no-go zones: GeoJSON files (a
//! FeatureCollection, a Feature or a bare Polygon/MultiPolygon, WGS84
//! [lon, lat] as GeoJSON has it) and inline polygons. The checks are the
//! planner's ([`Zones::new`]); this file only reads and says where.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::Deserialize;
use serde_json::Value;

use super::spec::Cx;
use crate::io::{IoError, json};
use crate::plan::zones::{Rings, looks_swapped};
use crate::plan::{Position, Waypoint, Zone, Zones};

/// Largest GeoJSON file read, bytes.
const MAX_GEOJSON_BYTES: u64 = 16 << 20;
/// A zone all of whose corners lie this far from every waypoint while
/// swapped they would be near one is refused as swapped, m.
const SWAP_FAR_M: f64 = 1_000_000.0;

/// One corner of an inline polygon, as waypoints are written.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CornerSpec {
    /// Latitude, degrees north.
    #[serde(default)]
    #[schemars(range(min = -90.0, max = 90.0))]
    pub lat: Option<f64>,
    /// Longitude, degrees east.
    #[serde(default)]
    #[schemars(range(min = -180.0, max = 360.0))]
    pub lon: Option<f64>,
    /// Local north coordinate, m.
    #[serde(default)]
    #[schemars(range(min = -super::MAX_LOCAL_M, max = super::MAX_LOCAL_M))]
    pub x_m: Option<f64>,
    /// Local east coordinate, m.
    #[serde(default)]
    #[schemars(range(min = -super::MAX_LOCAL_M, max = super::MAX_LOCAL_M))]
    pub y_m: Option<f64>,
}

/// A no-go zone: a GeoJSON file or one inline polygon, with a buffer.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AvoidSpec {
    /// A GeoJSON file (relative to the mission file) of Polygons and
    /// MultiPolygons in WGS84 [lon, lat]; each feature is a zone named by
    /// its `name` property.
    #[serde(default)]
    pub geojson: Option<String>,
    /// An inline polygon: rings of corners (the first the outside, the
    /// rest holes), each closed (last corner = first).
    #[serde(default)]
    pub polygon: Option<Vec<Vec<CornerSpec>>>,
    /// Name of the inline polygon, for errors and maps.
    #[serde(default)]
    pub name: Option<String>,
    /// How far a route keeps off the zone, m. Default 0.
    #[serde(default)]
    #[schemars(range(min = 0.0, max = 500_000.0))]
    pub buffer_m: f64,
}

/// The zones of `avoid`, checked against each other and the waypoints;
/// the GeoJSON files read are pushed on `files`. Every error names the
/// `avoid` entry, and for GeoJSON the file, line and feature.
pub(super) fn read_avoid(
    cx: &Cx,
    avoid: &[AvoidSpec],
    base: &std::path::Path,
    waypoints: &[Waypoint],
    files: &mut Vec<PathBuf>,
) -> Result<Zones, IoError> {
    let latlon = matches!(waypoints[0].position, Position::LatLon { .. });
    let positions: Vec<Position> = waypoints.iter().map(|w| w.position).collect();
    let mut zones = Vec::new();
    for (i, a) in avoid.iter().enumerate() {
        let at = format!("avoid[{i}]");
        // (zone, error location: file, text, path).
        let found: Vec<(Zone, String, String, String)> = match (&a.geojson, &a.polygon) {
            (Some(path), None) => {
                if !latlon {
                    return Err(cx.bad(
                        &format!("{at}.geojson"),
                        "GeoJSON zones are in lon/lat: they need lat/lon waypoints".into(),
                    ));
                }
                let full = base.join(path);
                files.push(full.clone());
                let text = json::read_text(&full, MAX_GEOJSON_BYTES)?;
                let file = full.display().to_string();
                let value: Value = serde_json::from_str(&text).map_err(|e| IoError::Parse {
                    file: file.clone(),
                    line: e.line(),
                    column: e.column(),
                    path: String::new(),
                    message: e.to_string(),
                })?;
                geojson_zones(&value, &at, a.buffer_m)
                    .map_err(|(p, m)| IoError::invalid(&file, &text, &p, m))?
                    .into_iter()
                    .map(|(z, p)| (z, file.clone(), text.clone(), p))
                    .collect()
            }
            (None, Some(rings)) => {
                let name = a.name.clone().unwrap_or_else(|| at.clone());
                let rings = inline_rings(cx, rings, &at, latlon)?;
                let zone = Zone {
                    name,
                    polygons: vec![rings],
                    buffer_m: a.buffer_m,
                };
                vec![(
                    zone,
                    cx.file.into(),
                    cx.text.into(),
                    format!("{at}.polygon"),
                )]
            }
            _ => {
                return Err(cx.bad(
                    &at,
                    "give one of `geojson` (a file) or `polygon` (inline rings)".into(),
                ));
            }
        };
        for (z, file, text, path) in found {
            Zones::new(vec![z.clone()], latlon)
                .map_err(|e| IoError::invalid(&file, &text, &path, e.to_string()))?;
            if latlon && looks_swapped(&z, &positions, SWAP_FAR_M) {
                return Err(IoError::invalid(
                    &file,
                    &text,
                    &path,
                    format!(
                        "{}: every corner is over {} km from the waypoints, but with latitude and longitude swapped it lies on the mission: GeoJSON gives [longitude, latitude]",
                        z.name,
                        SWAP_FAR_M / 1e3
                    ),
                ));
            }
            let one = Zones::new(vec![z], latlon).expect("checked above");
            let named: Vec<(String, Position)> = waypoints
                .iter()
                .map(|w| (w.name.clone(), w.position))
                .collect();
            one.check_waypoints(&named)
                .map_err(|e| IoError::invalid(&file, &text, &path, e.to_string()))?;
            zones.extend(one.zones);
        }
    }
    Zones::new(zones, latlon).map_err(|e| cx.bad("avoid", e.to_string()))
}

/// Inline rings in the mission's frame.
fn inline_rings(
    cx: &Cx,
    rings: &[Vec<CornerSpec>],
    at: &str,
    latlon: bool,
) -> Result<Vec<Vec<(f64, f64)>>, IoError> {
    rings
        .iter()
        .enumerate()
        .map(|(r, ring)| {
            ring.iter()
                .enumerate()
                .map(|(k, c)| match (latlon, c.lat, c.lon, c.x_m, c.y_m) {
                    (true, Some(a), Some(b), None, None)
                    | (false, None, None, Some(a), Some(b)) => Ok((a, b)),
                    _ => Err(cx.bad(
                        &format!("{at}.polygon[{r}][{k}]"),
                        format!(
                            "a corner gives {} as the waypoints do",
                            if latlon { "lat and lon" } else { "x_m and y_m" }
                        ),
                    )),
                })
                .collect()
        })
        .collect()
}

/// The zones of a GeoJSON value with the JSON path of each, or the path
/// and message of what is wrong.
fn geojson_zones(
    v: &Value,
    at: &str,
    buffer_m: f64,
) -> Result<Vec<(Zone, String)>, (String, String)> {
    let kind = v.get("type").and_then(Value::as_str).unwrap_or("");
    let features: Vec<(&Value, String)> = match kind {
        "FeatureCollection" => v
            .get("features")
            .and_then(Value::as_array)
            .ok_or((
                "features".to_string(),
                "a FeatureCollection needs `features`".to_string(),
            ))?
            .iter()
            .enumerate()
            .map(|(k, f)| (f, format!("features[{k}]")))
            .collect(),
        "Feature" => vec![(v, String::new())],
        "Polygon" | "MultiPolygon" => {
            return Ok(vec![(
                Zone {
                    name: at.to_string(),
                    polygons: polygons(v, "")?,
                    buffer_m,
                },
                "coordinates".into(),
            )]);
        }
        other => {
            return Err((
                "type".into(),
                format!(
                    "`{other}`: a zone file is a FeatureCollection, Feature, Polygon or MultiPolygon"
                ),
            ));
        }
    };
    features
        .into_iter()
        .enumerate()
        .map(|(k, (f, path))| {
            let geometry = f
                .get("geometry")
                .ok_or((path.clone(), "a feature needs a `geometry`".to_string()))?;
            let gpath = json_join(&path, "geometry");
            let name = f
                .pointer("/properties/name")
                .and_then(Value::as_str)
                .map_or_else(
                    || format!("{at} feature {k}"),
                    |n| format!("{at} feature {k} ({n})"),
                );
            let polygons =
                polygons(geometry, &gpath).map_err(|(p, m)| (p, format!("{name}: {m}")))?;
            Ok((
                Zone {
                    name,
                    polygons,
                    buffer_m,
                },
                json_join(&gpath, "coordinates"),
            ))
        })
        .collect()
}

fn json_join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else {
        format!("{a}.{b}")
    }
}

/// A Polygon's or MultiPolygon's rings as (lat, lon) (GeoJSON holds
/// [lon, lat, ...]).
fn polygons(g: &Value, path: &str) -> Result<Vec<Rings>, (String, String)> {
    let kind = g.get("type").and_then(Value::as_str).unwrap_or("");
    let cpath = json_join(path, "coordinates");
    let coords = g
        .get("coordinates")
        .ok_or((cpath.clone(), "a geometry needs `coordinates`".to_string()))?;
    let bad = |m: &str| (cpath.clone(), m.to_string());
    let ring = |r: &Value| -> Result<Vec<(f64, f64)>, (String, String)> {
        r.as_array()
            .ok_or(bad("a ring is an array of positions"))?
            .iter()
            .map(|p| match p.as_array().map(|a| a.as_slice()) {
                Some([lon, lat, ..]) => match (lon.as_f64(), lat.as_f64()) {
                    (Some(lon), Some(lat)) => Ok((lat, lon)),
                    _ => Err(bad("a position is [longitude, latitude] in numbers")),
                },
                _ => Err(bad("a position is [longitude, latitude]")),
            })
            .collect()
    };
    let polygon = |p: &Value| -> Result<Rings, (String, String)> {
        p.as_array()
            .ok_or(bad("a polygon is an array of rings"))?
            .iter()
            .map(ring)
            .collect()
    };
    match kind {
        "Polygon" => Ok(vec![polygon(coords)?]),
        "MultiPolygon" => coords
            .as_array()
            .ok_or(bad("a MultiPolygon is an array of polygons"))?
            .iter()
            .map(polygon)
            .collect(),
        other => Err((
            json_join(path, "type"),
            format!("a `{other}` cannot be a zone: only Polygon and MultiPolygon"),
        )),
    }
}

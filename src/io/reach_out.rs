//! `reach --geojson`: the isochrones as a GeoJSON FeatureCollection (RFC
//! 7946: [lon, lat], outside rings counter-clockwise, holes clockwise),
//! one MultiPolygon per hour, then the start (or target) point and the
//! no-go zones.

use serde_json::{Value, json};

/// (lat, lon) rings of one polygon: the outside ring, then the holes.
pub type LatLonPolygon = Vec<Vec<(f64, f64)>>;

/// One isochrone as the GeoJSON writes it.
#[derive(Debug, Clone)]
pub struct GeoFront {
    /// Hours from the start (forward) or before the arrival (backward).
    pub hours: f64,
    /// Its polygons.
    pub polygons: Vec<LatLonPolygon>,
    /// Properties beside `hours` (area, energy range, ...).
    pub properties: serde_json::Map<String, Value>,
}

/// The point the sets are reached from (or to).
#[derive(Debug, Clone)]
pub struct GeoPoint {
    /// (lat, lon), degrees.
    pub lat_lon: (f64, f64),
    /// Properties (its name, its role, the time).
    pub properties: serde_json::Map<String, Value>,
}

/// A no-go zone: name, buffer (m) and polygons.
pub type GeoZone = (String, f64, Vec<LatLonPolygon>);

/// [lon, lat] coordinates of polygons.
fn coordinates(polys: &[LatLonPolygon]) -> Vec<Vec<Vec<[f64; 2]>>> {
    polys
        .iter()
        .map(|p| {
            p.iter()
                .map(|r| r.iter().map(|&(lat, lon)| [lon, lat]).collect())
                .collect()
        })
        .collect()
}

/// The FeatureCollection named `name`: one MultiPolygon feature per front
/// (properties `hours` and the front's own), the point, the zones.
pub fn reach_geojson(
    name: &str,
    fronts: &[GeoFront],
    point: &GeoPoint,
    zones: &[GeoZone],
) -> Value {
    let mut features = Vec::new();
    for f in fronts {
        let mut props = f.properties.clone();
        props.insert("hours".into(), json!(f.hours));
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "MultiPolygon", "coordinates": coordinates(&f.polygons)},
            "properties": props,
        }));
    }
    let (lat, lon) = point.lat_lon;
    features.push(json!({
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": [lon, lat]},
        "properties": point.properties,
    }));
    for (zone, buffer_m, polys) in zones {
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "MultiPolygon", "coordinates": coordinates(polys)},
            "properties": {"no_go_zone": zone, "buffer_m": buffer_m},
        }));
    }
    json!({"type": "FeatureCollection", "name": name, "features": features})
}

//! Routes for operations (issue 25): waypoint names and arrival radii
//! through a route, and no-go zones (tests/data/zones/shipping-lane.geojson,
//! made by make_zones.py there) on the NetCDF route fixture.

use glider_plan::model::Ecm;
use glider_plan::plan::geometry::{interpolate, length_and_bearing};
use glider_plan::plan::route::*;
use glider_plan::plan::{Position, SearchSettings, WaterUse};
use serde_json::{Value, json};

use crate::common::{repo, run, stderr};

/// The fixture lane's centreline ends (lat, lon) and half-width, m, as
/// make_zones.py lays it.
const LANE_A: (f64, f64) = (35.80, 14.92);
const LANE_B: (f64, f64) = (36.25, 15.04);
const BUFFER_M: f64 = 2_000.0;

fn lane_file() -> std::path::PathBuf {
    repo().join("tests/data/zones/shipping-lane.geojson")
}

/// missions/netcdf-route.json with `edit` applied.
fn mission_json(edit: &dyn Fn(&mut Value)) -> Value {
    let text = std::fs::read_to_string(repo().join("missions/netcdf-route.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["current"]["netcdf"]["path"] = json!(
        repo()
            .join("tests/data/netcdf/routing-eddy.nc")
            .to_str()
            .unwrap()
    );
    edit(&mut v);
    v
}

fn load(v: &Value) -> glider_plan::app::LoadedMission {
    let dir = repo().join("missions");
    glider_plan::app::parse_mission(&v.to_string(), "zones.json", &dir, WaterUse::Route).unwrap()
}

fn with_lane(v: &mut Value) {
    v["avoid"] = json!([{"geojson": lane_file().to_str().unwrap(), "buffer_m": BUFFER_M}]);
}

/// Light settings at a 5 km lattice (the CLI's margin).
fn settings() -> RouteSettings {
    let light = SearchSettings {
        grid_speed: 10,
        grid_gamma: 10,
        grid_depth: 8,
        starts: 1,
        max_iters: 60,
        rounds: 1,
    };
    RouteSettings {
        resolution_m: Some(5_000.0),
        table_grid: SearchSettings {
            grid_speed: 12,
            grid_gamma: 12,
            grid_depth: 8,
            ..SearchSettings::default()
        },
        leg_search: light,
        flight_search: light,
        ..RouteSettings::default()
    }
}

fn route(loaded: &glider_plan::app::LoadedMission) -> RoutedMission {
    let ecm = Ecm::with_margins(&loaded.vehicle, loaded.density.clone(), loaded.margins).unwrap();
    let p = RouteProblem::of_mission(&ecm, &loaded.mission);
    route_mission(&p, false, &settings()).unwrap()
}

fn energy_j(r: &RoutedMission) -> f64 {
    r.pairs.iter().map(|p| p.stats.route_cost).sum()
}

#[test]
fn routed_waypoints_keep_the_mission_names_and_radii_fit_the_next_leg() {
    let v = mission_json(&|v| {
        v["waypoints"][0]["radius_m"] = json!(45_000.0);
        v["waypoints"][1]["radius_m"] = json!(3_000.0);
    });
    let r = route(&load(&v));
    let legs = &r.mission.legs;
    assert!(legs.len() >= 3, "{} legs", legs.len());
    assert_eq!(legs[0].from.name, "West");
    assert_eq!(legs.last().unwrap().to.name, "East");
    for (k, l) in legs.iter().enumerate().skip(1) {
        assert_eq!(l.from.name, format!("West+{k}"));
        assert_eq!(
            l.from,
            legs[k - 1].to,
            "leg {k} starts where the one before ends"
        );
    }
    // The start's 45 km radius is over half of every routed first leg
    // (each at most 100 km long, here under 90): lowered, with a warning.
    let half = 0.5 * legs[0].length_m;
    assert!(half < 45_000.0);
    assert_eq!(legs[0].from.radius_m, Some(half));
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("West") && w.contains("45000 m")),
        "{:?}",
        r.warnings
    );
    // The end keeps its own 3 km; the turning points get none.
    assert_eq!(legs.last().unwrap().to.radius_m, Some(3_000.0));
    for l in &legs[1..] {
        assert_eq!(l.from.radius_m, None);
    }
}

/// (north, east) m of `p` from `o`, equirectangular at `o`'s latitude.
fn plane(o: (f64, f64), p: (f64, f64)) -> (f64, f64) {
    let m = 6_371_000.0f64.to_radians();
    ((p.0 - o.0) * m, (p.1 - o.1) * m * o.0.to_radians().cos())
}

/// Distance from `c` to the polygon `ring` ((lat, lon) closed), m, 0 inside:
/// brute force, a point at a time (independent of plan::zones).
fn point_to_ring_m(c: (f64, f64), ring: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = ring.iter().map(|&q| plane(c, q)).collect();
    let mut inside = false;
    let mut d = f64::INFINITY;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a.1 > 0.0) != (b.1 > 0.0) && 0.0 < a.0 + (0.0 - a.1) / (b.1 - a.1) * (b.0 - a.0) {
            inside = !inside;
        }
        let ab = (b.0 - a.0, b.1 - a.1);
        let t = (-(a.0 * ab.0 + a.1 * ab.1) / (ab.0 * ab.0 + ab.1 * ab.1)).clamp(0.0, 1.0);
        d = d.min((a.0 + t * ab.0).hypot(a.1 + t * ab.1));
    }
    if inside { 0.0 } else { d }
}

fn lane_ring() -> Vec<(f64, f64)> {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(lane_file()).unwrap()).unwrap();
    v["features"][0]["geometry"]["coordinates"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[1].as_f64().unwrap(), p[0].as_f64().unwrap()))
        .collect()
}

/// The least distance from the lane to the legs, sampled every 100 m, m.
fn closest_approach_m(r: &RoutedMission) -> f64 {
    let ring = lane_ring();
    let mut least = f64::INFINITY;
    for l in &r.mission.legs {
        let n = (l.length_m / 100.0).ceil() as usize;
        for k in 0..=n {
            let (lat, lon) = interpolate(&l.start, &l.end, k as f64 / n as f64).coords();
            least = least.min(point_to_ring_m((lat, lon), &ring));
        }
    }
    least
}

fn ll(p: (f64, f64)) -> Position {
    Position::LatLon {
        lat_deg: p.0,
        lon_deg: p.1,
    }
}

#[test]
fn a_route_round_a_buffered_lane_keeps_out_of_the_buffer_and_pays_for_the_detour() {
    let free = route(&load(&mission_json(&|_| {})));
    // Without the zone the route crosses the lane: the zone matters.
    assert_eq!(closest_approach_m(&free), 0.0);
    let loaded = load(&mission_json(&with_lane));
    assert_eq!(loaded.mission.zones.zones.len(), 2);
    let r = route(&loaded);
    // Every leg, sampled every 100 m (a sample may fall 50 m past the
    // closest point), stays outside the lane's 2 km buffer.
    let d = closest_approach_m(&r);
    assert!(d >= BUFFER_M - 50.0, "comes within {d:.0} m of the lane");
    // The detour: a path round the lane crosses the lane's centreline
    // beyond one of its buffered ends, so it is at least as long as the
    // path through that end (|W p| + |p E| grows along the line away
    // from the lane).
    let (w, e) = (r.mission.legs[0].start, r.mission.legs.last().unwrap().end);
    let through = |tip: (f64, f64), away: (f64, f64)| {
        let (len, _) = length_and_bearing(&ll(away), &ll(tip));
        let f = (len + BUFFER_M) / len;
        let p = ll((away.0 + f * (tip.0 - away.0), away.1 + f * (tip.1 - away.1)));
        length_and_bearing(&w, &p).0 + length_and_bearing(&p, &e).0
    };
    let bound = through(LANE_A, LANE_B).min(through(LANE_B, LANE_A));
    let dist: f64 = r.mission.legs.iter().map(|l| l.length_m).sum();
    let free_dist: f64 = free.mission.legs.iter().map(|l| l.length_m).sum();
    assert!(
        dist >= bound,
        "route {dist:.0} m, shorter than any way round ({bound:.0} m)"
    );
    assert!(
        dist <= 1.25 * bound,
        "route {dist:.0} m against {bound:.0} m round the end"
    );
    // A wall can only raise the least energy (smoothing's noise aside).
    let (ez, ef) = (energy_j(&r), energy_j(&free));
    assert!(
        ez >= 0.995 * ef,
        "with the zone {ez:.0} J, without {ef:.0} J"
    );
    eprintln!(
        "lane: route {:.1} km, {:.1} kJ; without the zone {:.1} km, {:.1} kJ; bound {:.1} km; closest {d:.0} m",
        dist / 1e3,
        ez / 1e3,
        free_dist / 1e3,
        ef / 1e3,
        bound / 1e3
    );
}

/// Runs `optimize` on mission `v` written in a fresh folder; (exit code,
/// stderr, whether the plan was written).
fn optimize(v: &Value) -> (Option<i32>, String, bool) {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.json");
    std::fs::write(&m, v.to_string()).unwrap();
    let out = dir.path().join("plan.json");
    let o = run(&[
        "optimize",
        m.to_str().unwrap(),
        "-q",
        "-o",
        out.to_str().unwrap(),
    ]);
    (o.status.code(), stderr(&o), out.exists())
}

fn inline(ring: &[(f64, f64)]) -> Value {
    json!([ring
        .iter()
        .map(|&(lat, lon)| json!({"lat": lat, "lon": lon}))
        .collect::<Vec<_>>()])
}

#[test]
fn bad_zones_exit_2_naming_the_feature() {
    let sq = [
        (35.5, 14.5),
        (35.5, 14.6),
        (35.6, 14.6),
        (35.6, 14.5),
        (35.5, 14.5),
    ];
    let unclosed = &sq[..4];
    let bow = [
        (35.5, 14.5),
        (35.6, 14.6),
        (35.6, 14.5),
        (35.5, 14.6),
        (35.5, 14.5),
    ];
    let round_west = [
        (35.9, 14.1),
        (35.9, 14.3),
        (36.1, 14.3),
        (36.1, 14.1),
        (35.9, 14.1),
    ];
    let dir = tempfile::tempdir().unwrap();
    // The lane with [lat, lon] written: every corner 1,000 km off.
    let swapped = dir.path().join("swapped.geojson");
    let mut lane: Value =
        serde_json::from_str(&std::fs::read_to_string(lane_file()).unwrap()).unwrap();
    for p in lane["features"][0]["geometry"]["coordinates"][0]
        .as_array_mut()
        .unwrap()
    {
        let (a, b) = (p[0].clone(), p[1].clone());
        *p = json!([b, a]);
    }
    std::fs::write(&swapped, lane.to_string()).unwrap();
    let cases: Vec<(Value, &str)> = vec![
        (
            json!([{"name": "Open", "polygon": inline(unclosed)}]),
            "not closed",
        ),
        (
            json!([{"name": "Bow tie", "polygon": inline(&bow)}]),
            "crosses itself",
        ),
        (
            json!([{"name": "Harbour", "polygon": inline(&round_west), "buffer_m": 0}]),
            "waypoint West",
        ),
        (
            json!([{"name": "Near", "polygon": inline(&sq), "buffer_m": 60_000}]),
            "waypoint West",
        ),
        (json!([{"geojson": swapped.to_str().unwrap()}]), "swapped"),
    ];
    for (avoid, says) in cases {
        let v = mission_json(&|v| v["avoid"] = avoid.clone());
        let (code, err, wrote) = optimize(&v);
        assert_eq!(code, Some(2), "{avoid}: {err}");
        assert!(err.contains(says), "{avoid}: {err}");
        assert!(!wrote);
        let named = ["Open", "Bow tie", "Harbour", "Near", "Lane"]
            .iter()
            .any(|n| err.contains(n));
        assert!(named, "names the feature: {err}");
    }
}

#[test]
fn optimize_refuses_a_straight_leg_across_a_zone() {
    let (code, err, wrote) = optimize(&mission_json(&with_lane));
    assert_eq!(code, Some(3), "{err}");
    assert!(
        err.contains("leg 1 (West -> East)") && err.contains("Lane"),
        "{err}"
    );
    assert!(!wrote);
}

#[test]
fn route_cli_draws_and_writes_the_zones() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("m.json");
    std::fs::write(&m, mission_json(&with_lane).to_string()).unwrap();
    let f = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let o = run(&[
        "route",
        m.to_str().unwrap(),
        "-q",
        "--resolution-km",
        "5",
        "--geojson",
        &f("r.geojson"),
        "--kml",
        &f("r.kml"),
        "--plot",
        &f("map.png"),
        "--gpx",
        &f("r.gpx"),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let g: Value = serde_json::from_str(&std::fs::read_to_string(f("r.geojson")).unwrap()).unwrap();
    let zones: Vec<&Value> = g["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["properties"].get("no_go_zone").is_some())
        .collect();
    assert_eq!(zones.len(), 2);
    assert_eq!(
        zones[0]["properties"]["no_go_zone"],
        "avoid[0] feature 0 (Lane)"
    );
    assert_eq!(zones[0]["properties"]["buffer_m"], 2000.0);
    // The wind farm: two polygons, the first with its hole.
    let farm = zones[1]["geometry"]["coordinates"].as_array().unwrap();
    assert_eq!((farm.len(), farm[0].as_array().unwrap().len()), (2, 2));
    let kml = std::fs::read_to_string(f("r.kml")).unwrap();
    assert!(kml.contains("<name>No-go zones</name>") && kml.contains("innerBoundaryIs"));
    assert!(std::fs::metadata(f("map.png")).unwrap().len() > 10_000);
    // GPX: the waypoints named from the mission, and a track along the legs.
    let gpx = std::fs::read_to_string(f("r.gpx")).unwrap();
    let wpts = gpx.matches("<wpt ").count();
    assert!(wpts >= 3 && gpx.contains("<name>West+1</name>"), "{gpx}");
    assert_eq!(gpx.matches("<rtept ").count(), wpts);
    assert!(gpx.matches("<trkpt ").count() > wpts, "{gpx}");
    if let Ok(keep) = std::env::var("GLIDER_KEEP_MAP") {
        std::fs::copy(f("map.png"), keep).unwrap();
    }
}

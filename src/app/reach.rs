//! `reach`: where the glider can be by when. Forward from a waypoint at the
//! mission's start, or (`--to`) backward from a point to be reached by a
//! time (pickup planning): the route search's own time-dependent Dijkstra
//! over the lattice, with land, the sea floor and the no-go zones as walls,
//! run to no goal ([`plan::route::reach`](crate::plan::route::reach)); the
//! fronts are the isochrones of the nodes' times, as polygons.

use serde_json::{Map, Value, json};

use super::optimize::{map_zones, mission_model};
use super::{AppError, LoadedMission};
use crate::current::Frame;
use crate::io::reach_out::{GeoFront, GeoPoint, GeoZone, LatLonPolygon, reach_geojson};
use crate::model::CycleModelKind;
use crate::plan::geometry::{length_and_bearing, local_to_latlon};
use crate::plan::route::isochrone::{RingPolygon, area_m2, isochrone};
use crate::plan::route::reach::{reach, reach_back};
use crate::plan::route::{
    CostTable, Lattice, RouteError, RouteField, RouteGraph, RouteObjective, RouteSettings,
    TableCost, default_resolution_m, node_water_depths, sample_node_currents,
};
use crate::plan::{Plan, PlanStatus, Position};
use crate::render::map::{MapIsochrone, PlanMap, Walls};

/// Most hours `reach` looks ahead (or back).
pub const MAX_HOURS: f64 = 1000.0;

/// Current assumed beside the glider's top speed when sizing the lattice,
/// m/s: the lattice reaches (top speed + this) x the longest horizon round
/// the point (clipped to the field); a front that meets its edge is warned.
pub const SIZING_CURRENT_MPS: f64 = 1.0;

/// Most nodes along a side of a default `reach` lattice: the spacing is
/// coarsened past the field's own to keep it (`--resolution-km` sets it).
pub const MAX_SIDE_NODES: f64 = 400.0;

/// What to compute, beside the mission.
#[derive(Debug, Clone)]
pub struct ReachRequest {
    /// The cycle model that costs the edges.
    pub model: CycleModelKind,
    /// The horizons, h (each in (0, [`MAX_HOURS`]]).
    pub hours: Vec<f64>,
    /// The waypoint to start from (forward; default: the first).
    pub from: Option<String>,
    /// The point to reach (backward): a waypoint's name or `LAT,LON`
    /// (`X,Y` metres for an x/y mission).
    pub to: Option<String>,
    /// When the point must be reached, h after the mission's start
    /// (backward; default: the longest of `hours`).
    pub by_hours: Option<f64>,
    /// What each node's label minimises.
    pub objective: RouteObjective,
    /// Lattice spacing, km (`None`: the field's grid spacing, coarsened
    /// to at most [`MAX_SIDE_NODES`] a side).
    pub resolution_km: Option<f64>,
    /// Headings per node: 16 or 32.
    pub headings: usize,
    /// The mission's name in errors.
    pub mission_file: String,
}

/// One isochrone and what it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Front {
    /// Hours of travel (from the start, or to the target).
    pub hours: f64,
    /// Its polygons in the mission's frame (see [`isochrone`]).
    pub polygons: Vec<RingPolygon>,
    /// The area inside, km².
    pub area_km2: f64,
    /// Lattice nodes inside.
    pub nodes: usize,
    /// The farthest node inside from the point, km (great circle).
    pub farthest_km: f64,
    /// Least and most energy over the front's nodes (the nodes inside next
    /// to water outside), J; `None` where the set has no such node.
    pub front_energy_j: Option<(f64, f64)>,
    /// Whether the set touches the lattice's edge (cut by the field).
    pub at_edge: bool,
}

/// A reachability result.
#[derive(Debug, Clone)]
pub struct Reached {
    /// Backward (`--to`) or forward.
    pub backward: bool,
    /// The start (forward) or the target (backward).
    pub point: Position,
    /// Its name (a waypoint's, or `LAT,LON` as given).
    pub point_name: String,
    /// Backward: when the target must be reached, h after the start.
    pub by_hours: Option<f64>,
    /// The labels' objective.
    pub objective: RouteObjective,
    /// One per hour, in increasing order.
    pub fronts: Vec<Front>,
    /// The lattice searched.
    pub lattice: Lattice,
    /// Node spacing (first axis, second axis), m.
    pub spacing_m: (f64, f64),
    /// Per node: hours of travel from the start (or to the target);
    /// infinite where not reached.
    pub time_s: Vec<f64>,
    /// Per node: that path's energy, J; infinite where not reached.
    pub energy_j: Vec<f64>,
    /// Nodes the search expanded.
    pub expanded: usize,
    /// Lattice nodes on land (no field there), and in water too shallow to
    /// dive: the walls the map draws.
    pub walls: (Vec<usize>, Vec<usize>),
    /// What the pilot should know (the loader's first).
    pub warnings: Vec<String>,
    /// An empty plan of the mission (its name, margins, start), which the
    /// map draws under the isochrones.
    pub plan: Plan,
}

fn arg(flag: &str, message: String) -> AppError {
    AppError::Argument {
        flag: flag.into(),
        message,
    }
}

/// The horizons, checked, sorted and without repeats.
pub fn check_hours(hours: &[f64]) -> Result<Vec<f64>, AppError> {
    if hours.is_empty() {
        return Err(arg("--hours", "give at least one horizon, h".into()));
    }
    for &h in hours {
        if !(h.is_finite() && h > 0.0 && h <= MAX_HOURS) {
            return Err(arg(
                "--hours",
                format!("{h}: each horizon must be a number of hours in (0, {MAX_HOURS}]"),
            ));
        }
    }
    let mut v = hours.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    Ok(v)
}

/// The mission's waypoints: (name, position).
fn waypoints(loaded: &LoadedMission) -> Vec<(String, Position)> {
    let m = &loaded.mission;
    let pts = m
        .legs
        .first()
        .map(|l| l.start)
        .into_iter()
        .chain(m.legs.iter().map(|l| l.end));
    pts.enumerate()
        .map(|(i, p)| {
            let name = m
                .waypoint_names
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("WP{}", i + 1));
            (name, p)
        })
        .collect()
}

/// The waypoint named `name` (case as given), or an error naming `flag`
/// and the mission's waypoints.
fn waypoint(loaded: &LoadedMission, flag: &str, name: &str) -> Result<Position, AppError> {
    let w = waypoints(loaded);
    w.iter()
        .find(|(n, _)| n == name)
        .map(|w| w.1)
        .ok_or_else(|| {
            let names: Vec<&str> = w.iter().map(|w| w.0.as_str()).collect();
            arg(
                flag,
                format!(
                    "{name}: no such waypoint; the mission's are {}",
                    names.join(", ")
                ),
            )
        })
}

/// `--to`: a waypoint's name, or two numbers `A,B` (lat,lon, or x_m,y_m
/// for an x/y mission).
fn target(loaded: &LoadedMission, to: &str) -> Result<Position, AppError> {
    let nums: Vec<Option<f64>> = to.split(',').map(|s| s.trim().parse().ok()).collect();
    let local = matches!(
        loaded.mission.legs.first().map(|l| l.start),
        Some(Position::Local { .. })
    );
    match nums.as_slice() {
        [Some(a), Some(b)] if a.is_finite() && b.is_finite() => {
            if local {
                Ok(Position::Local { x_m: *a, y_m: *b })
            } else if a.abs() > 90.0 || b.abs() > 360.0 {
                Err(arg(
                    "--to",
                    format!("{to}: LAT,LON must be a latitude in [-90, 90] and a longitude"),
                ))
            } else {
                Ok(Position::LatLon {
                    lat_deg: *a,
                    lon_deg: *b,
                })
            }
        }
        _ => waypoint(loaded, "--to", to),
    }
}

/// The lattice round `point` for horizons up to `max_h` hours.
fn lattice(
    loaded: &LoadedMission,
    req: &ReachRequest,
    point: &Position,
    flag: &str,
    max_h: f64,
) -> Result<Lattice, AppError> {
    let m = &loaded.mission;
    let field = &*m.ocean;
    let margin_m = margin_m(m, max_h);
    let res_m = match req.resolution_km {
        Some(k) if k.is_finite() && (0.01..=1000.0).contains(&k) => k * 1e3,
        Some(k) => {
            return Err(arg(
                "--resolution-km",
                format!("{k}: must be a finite number in [0.01, 1000]"),
            ));
        }
        None => default_resolution_m(field, point, 0.0).max(2.0 * margin_m / MAX_SIDE_NODES),
    };
    if req.headings != 16 && req.headings != 32 {
        return Err(arg(
            "--headings",
            format!("{}: the lattice has 16 or 32 headings", req.headings),
        ));
    }
    Lattice::between(point, point, res_m, margin_m, req.headings, field.extent()).map_err(|e| {
        match e {
            RouteError::Lattice(msg) if msg.contains("outside the current field") => {
                let (a, b) = point.coords();
                arg(
                    flag,
                    format!("({a:.5}, {b:.5}) lies outside the current field"),
                )
            }
            e @ RouteError::TooLarge { .. } if req.resolution_km.is_some() => {
                arg("--resolution-km", e.to_string())
            }
            e => AppError::Mission {
                file: req.mission_file.clone(),
                message: format!("{e} (set --resolution-km)"),
            },
        }
    })
}

/// Runs `reach` on a loaded mission (read with
/// [`WaterUse::Route`](crate::plan::WaterUse::Route)). `say` hears each
/// step as it starts.
// Long because: one use case read top to bottom (check the flags, lay the
// lattice, search, cut the fronts); its parts are the helpers above.
pub fn reach_mission(
    loaded: &LoadedMission,
    req: &ReachRequest,
    say: &dyn Fn(&str),
) -> Result<Reached, AppError> {
    let hours = check_hours(&req.hours)?;
    let max_h = hours[hours.len() - 1];
    let m = &loaded.mission;
    let backward = req.to.is_some();
    if backward && req.from.is_some() {
        return Err(arg(
            "--from",
            "not with --to: a backward search starts at the target".into(),
        ));
    }
    let by_hours = match (backward, req.by_hours) {
        (false, Some(_)) => return Err(arg("--by", "only with --to".into())),
        (false, None) => None,
        (true, None) => Some(max_h),
        (true, Some(b)) if b.is_finite() && b > 0.0 && b <= MAX_HOURS => {
            if max_h > b {
                return Err(arg(
                    "--by",
                    format!(
                        "{b}: the longest of --hours ({max_h}) would leave before the mission starts"
                    ),
                ));
            }
            Some(b)
        }
        (true, Some(b)) => {
            return Err(arg(
                "--by",
                format!("{b}: must be a number of hours in (0, {MAX_HOURS}]"),
            ));
        }
    };
    let (flag, point, point_name) = match (&req.to, &req.from) {
        (Some(to), _) => ("--to", target(loaded, to)?, to.clone()),
        (None, Some(f)) => ("--from", waypoint(loaded, "--from", f)?, f.clone()),
        (None, None) => {
            let w = waypoints(loaded);
            let Some((n, p)) = w.first().cloned() else {
                return Err(AppError::Mission {
                    file: req.mission_file.clone(),
                    message: "the mission has no waypoints".into(),
                });
            };
            ("--from", p, n)
        }
    };
    let model = mission_model(loaded, req.model, &req.mission_file)?;
    say("reach: laying the lattice");
    let lat = lattice(loaded, req, &point, flag, max_h)?;
    let field = &*m.ocean;
    let mut bounds = m.bounds;
    let cap = m.leg_caps_m.iter().copied().fold(0.0, f64::max);
    if cap > 0.0 {
        bounds.depth_m.1 = bounds.depth_m.1.min(cap);
    }
    let depth = node_water_depths(field, &lat);
    let st = RouteSettings::default();
    let land: Vec<bool> = depth.iter().map(Option::is_none).collect();
    let graph =
        RouteGraph::new(lat, depth, bounds.depth_m, field.altitude_m).with_zones(m.zones.clone());
    let lat = &graph.lattice;
    let walls: (Vec<usize>, Vec<usize>) = (
        (0..lat.len()).filter(|&n| land[n]).collect(),
        (0..lat.len())
            .filter(|&n| !graph.water[n] && !land[n])
            .collect(),
    );
    let Some(node) = lat.node_at(&point).filter(|n| graph.water[*n]) else {
        return Err(arg(
            flag,
            format!(
                "{point_name}: on land or in water shallower than {:.0} m plus the {:.0} m clearance",
                bounds.depth_m.0, field.altitude_m
            ),
        ));
    };
    say("reach: sampling the currents and tabulating the edge cost");
    let currents =
        sample_node_currents(field, &graph, &bounds, &st).map_err(|e| AppError::Mission {
            file: req.mission_file.clone(),
            message: e.to_string(),
        })?;
    let table = CostTable::new(
        &model,
        &m.cond,
        &bounds,
        m.symmetric,
        req.objective,
        &st.table_grid,
        &currents.max_speed_mps,
        st.table_step_mps,
    );
    let cost = TableCost {
        table: &table,
        currents: &currents,
    };
    say("reach: searching the lattice");
    let t0 = m.start_s.unwrap_or(0.0);
    let horizon_s = max_h * 3600.0;
    let (time_s, energy_j, expanded): (Vec<f64>, Vec<f64>, usize) = if let Some(by) = by_hours {
        let arrive = t0 + by * 3600.0;
        let r = reach_back(&graph, &cost, node, arrive, horizon_s);
        let t = r
            .depart_s
            .iter()
            .map(|d| {
                if d.is_nan() {
                    f64::INFINITY
                } else {
                    arrive - d
                }
            })
            .collect();
        (t, r.energy_j, r.expanded)
    } else {
        let r = reach(&graph, &cost, node, t0, horizon_s);
        let t = r.arrive_s.iter().map(|a| a - t0).collect();
        (t, r.energy_j, r.expanded)
    };
    let fronts = hours
        .iter()
        .map(|&h| front(&graph, &point, &time_s, &energy_j, h))
        .collect::<Vec<_>>();
    let mut warnings = loaded.warnings.clone();
    for f in fronts.iter().filter(|f| f.at_edge) {
        warnings.push(format!(
            "the {} h set reaches the edge of the searched area (where the current field ends, or {:.0} km round the point): it may be larger than shown",
            f.hours,
            margin_km(m, max_h)
        ));
    }
    if let Some(&last) = field.time_steps_s().last() {
        let end = t0 + by_hours.unwrap_or(max_h) * 3600.0;
        if field.time_steps_s().len() > 1 && end > last {
            warnings.push(format!(
                "the horizon ends {:.1} h past the current's last time step; the last step is held",
                (end - last) / 3600.0
            ));
        }
    }
    let spacing_m = lat.spacing_m();
    let plan = Plan {
        name: m.name.clone(),
        status: PlanStatus::Optimal,
        reason: None,
        shortfall: None,
        legs: Vec::new(),
        energy_j: None,
        time_s: None,
        distance_m: 0.0,
        baseline_energy_j: None,
        baseline_time_s: None,
        objective: m.objective,
        start_s: m.start_s,
        warnings: Vec::new(),
        margins: loaded.margins,
    };
    Ok(Reached {
        backward,
        point,
        point_name,
        by_hours,
        objective: req.objective,
        fronts,
        lattice: graph.lattice.clone(),
        spacing_m,
        time_s,
        energy_j,
        expanded,
        walls,
        warnings,
        plan,
    })
}

/// How far the lattice reaches round the point for horizons up to `max_h`
/// hours, m: (top speed + [`SIZING_CURRENT_MPS`]) x the horizon.
fn margin_m(m: &crate::plan::Mission, max_h: f64) -> f64 {
    (m.bounds.speed_mps.1 + SIZING_CURRENT_MPS) * max_h * 3600.0
}

/// [`margin_m`] in km.
fn margin_km(m: &crate::plan::Mission, max_h: f64) -> f64 {
    margin_m(m, max_h) / 1e3
}

/// The front `hours` h out: its polygons and figures.
fn front(g: &RouteGraph, point: &Position, time_s: &[f64], energy_j: &[f64], hours: f64) -> Front {
    let lat = &g.lattice;
    let limit = hours * 3600.0;
    let polygons = isochrone(lat, time_s, limit);
    let area_km2 = area_m2(lat.frame, &polygons) / 1e6;
    let (mut nodes, mut farthest, mut at_edge) = (0usize, 0.0f64, false);
    let mut range: Option<(f64, f64)> = None;
    for n in 0..lat.len() {
        if !(time_s[n] <= limit) {
            continue;
        }
        nodes += 1;
        let (i, j) = lat.ij(n);
        at_edge |= i == 0 || j == 0 || i + 1 == lat.rows || j + 1 == lat.cols;
        farthest = farthest.max(length_and_bearing(point, &lat.position(n)).0);
        let outside = [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
            .iter()
            .any(|&(di, dj)| {
                let (a, b) = (i as i64 + di as i64, j as i64 + dj as i64);
                a >= 0 && b >= 0 && (a as usize) < lat.rows && (b as usize) < lat.cols && {
                    let k = lat.index(a as usize, b as usize);
                    g.water[k] && !(time_s[k] <= limit)
                }
            });
        if outside {
            let e = energy_j[n];
            range = Some(range.map_or((e, e), |(lo, hi)| (lo.min(e), hi.max(e))));
        }
    }
    Front {
        hours,
        polygons,
        area_km2,
        nodes,
        farthest_km: farthest / 1e3,
        front_energy_j: range,
        at_edge,
    }
}

/// (lat, lon) of a frame point (x/y through the mission's `origin`).
fn latlon_of(
    frame: Frame,
    origin: Option<(f64, f64)>,
    p: (f64, f64),
) -> Result<(f64, f64), String> {
    match (frame, origin) {
        (Frame::LatLon, _) => Ok((p.0, (p.1 + 180.0).rem_euclid(360.0) - 180.0)),
        (Frame::Local, Some(o)) => Ok(local_to_latlon(o, p.0, p.1)),
        (Frame::Local, None) => Err(
            "the waypoints are x_m/y_m: give the mission an `origin` {\"lat\": .., \"lon\": ..} to place the isochrones on the globe".into(),
        ),
    }
}

/// The objective's name in the outputs.
fn objective_name(o: RouteObjective) -> &'static str {
    match o {
        RouteObjective::Time => "time",
        RouteObjective::Energy => "energy",
    }
}

/// The properties of a front, as the GeoJSON and `--json` give them.
fn front_properties(f: &Front) -> Map<String, Value> {
    let mut p = Map::new();
    p.insert("area_km2".into(), json!(f.area_km2));
    p.insert("farthest_km".into(), json!(f.farthest_km));
    p.insert("nodes".into(), json!(f.nodes));
    p.insert("at_lattice_edge".into(), json!(f.at_edge));
    p.insert(
        "front_energy_j".into(),
        f.front_energy_j
            .map_or(Value::Null, |(lo, hi)| json!({"least": lo, "most": hi})),
    );
    p
}

/// The result as `--json` prints it (fronts' figures; the polygons are the
/// GeoJSON's).
pub fn reach_json(r: &Reached) -> Value {
    let (a, b) = r.point.coords();
    json!({
        "direction": if r.backward { "backward" } else { "forward" },
        "point": {"name": r.point_name, "coords": [a, b]},
        "by_hours": r.by_hours,
        "objective": objective_name(r.objective),
        "lattice": {
            "rows": r.lattice.rows,
            "cols": r.lattice.cols,
            "spacing_m": [r.spacing_m.0, r.spacing_m.1],
            "nodes_expanded": r.expanded,
        },
        "fronts": r.fronts.iter().map(|f| {
            let mut p = front_properties(f);
            p.insert("hours".into(), json!(f.hours));
            p.insert("pieces".into(), json!(f.polygons.len()));
            p.insert("holes".into(), json!(f.polygons.iter().map(|p| p.len() - 1).sum::<usize>()));
            Value::Object(p)
        }).collect::<Vec<_>>(),
        "warnings": r.warnings,
    })
}

/// The GeoJSON FeatureCollection of a result: one MultiPolygon per hour,
/// the point, the mission's zones.
pub fn reach_geojson_text(r: &Reached, loaded: &LoadedMission) -> Result<String, AppError> {
    let m = &loaded.mission;
    let frame = r.lattice.frame;
    let bad = |message: String| AppError::Mission {
        file: "--geojson".into(),
        message,
    };
    let ll = |p: (f64, f64)| latlon_of(frame, m.origin, p).map_err(bad);
    let conv = |polys: &[Vec<Vec<(f64, f64)>>]| -> Result<Vec<LatLonPolygon>, AppError> {
        polys
            .iter()
            .map(|p| {
                p.iter()
                    .map(|ring| ring.iter().map(|&q| ll(q)).collect())
                    .collect()
            })
            .collect()
    };
    let mut fronts = Vec::new();
    for f in &r.fronts {
        fronts.push(GeoFront {
            hours: f.hours,
            polygons: conv(&f.polygons)?,
            properties: front_properties(f),
        });
    }
    let mut props = Map::new();
    props.insert("name".into(), json!(r.point_name));
    props.insert(
        "role".into(),
        json!(if r.backward { "target" } else { "start" }),
    );
    props.insert("objective".into(), json!(objective_name(r.objective)));
    if let Some(b) = r.by_hours {
        props.insert("by_hours".into(), json!(b));
    }
    let point = GeoPoint {
        lat_lon: ll(r.point.coords())?,
        properties: props,
    };
    let mut zones: Vec<GeoZone> = Vec::new();
    for z in map_zones(m) {
        let polys: Vec<Vec<Vec<(f64, f64)>>> = z
            .polygons
            .iter()
            .map(|p| {
                p.iter()
                    .map(|ring| ring.iter().map(|q| q.coords()).collect())
                    .collect()
            })
            .collect();
        zones.push((z.name.clone(), z.buffer_m, conv(&polys)?));
    }
    let v = reach_geojson(&m.name, &fronts, &point, &zones);
    serde_json::to_string_pretty(&v)
        .map(|s| s + "\n")
        .map_err(|e| AppError::Output {
            file: "GeoJSON".into(),
            message: e.to_string(),
        })
}

/// The map of a result: the isochrones over the current field (arrows at
/// the mission's baseline depth), land, zones, the point.
pub fn reach_map<'a>(r: &'a Reached, loaded: &'a LoadedMission) -> PlanMap<'a> {
    let m = &loaded.mission;
    let lat = &r.lattice;
    let to_pos = |q: &(f64, f64)| lat.make_position(q.0, q.1);
    let isochrones: Vec<MapIsochrone> = r
        .fronts
        .iter()
        .map(|f| MapIsochrone {
            label: if r.backward {
                format!("{} h or less to {}", f.hours, r.point_name)
            } else {
                format!("{} h", f.hours)
            },
            polygons: f
                .polygons
                .iter()
                .map(|p| {
                    p.iter()
                        .map(|ring| ring.iter().map(to_pos).collect())
                        .collect()
                })
                .collect(),
        })
        .collect();
    let mut map = PlanMap::new(&r.plan, &[], &m.ocean.field);
    map.overlays.zones = map_zones(m);
    map.overlays.walls = Walls {
        land: r.walls.0.iter().map(|&n| lat.position(n)).collect(),
        shallow: r.walls.1.iter().map(|&n| lat.position(n)).collect(),
        floor: Vec::new(),
        deepest_m: m.bounds.depth_m.1,
        cell: lat.step,
    };
    map.arrow_depth_m = m.baseline.depth_m.min(m.bounds.depth_m.1);
    map = map.with_isochrones(isochrones, vec![(r.point, r.point_name.clone())]);
    let hours: Vec<String> = r.fronts.iter().map(|f| format!("{}", f.hours)).collect();
    map.title = if r.backward {
        format!(
            "{}: from where the glider reaches {} by {} h ({} h)",
            m.name,
            r.point_name,
            r.by_hours.unwrap_or(0.0),
            hours.join(", ")
        )
    } else {
        format!(
            "{}: where the glider can be {} h after leaving {}",
            m.name,
            hours.join(", "),
            r.point_name
        )
    };
    map
}

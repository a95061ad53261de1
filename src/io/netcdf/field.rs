//! Current fields and bathymetry from CF NetCDF files, read over the
//! route's box.

use std::path::{Path, PathBuf};

use netcdf_reader::{NcFile, NcVariable};
use serde_json::{Value, json};

use super::NetcdfError;
use super::axes::{AxisPick, Dim, Role, dims_of, member_name, pick_lon, pick_plain, show};
use super::slab::{Picks, read_members, read_slab};
use super::time::{cf_times_to_unix, format_rfc3339};
use crate::current::{CurrentField, CurrentGrid, DepthProfile, FieldSeries, Frame, SeaFloor};

/// Extra cells read around the route's box on each side.
const MARGIN_CELLS: usize = 2;

/// Most values of one velocity component a read may hold (a bound on
/// memory whatever the file: about 40 MB of profiles per million).
const MAX_VALUES: usize = 4_000_000;

/// Most values of one velocity component a read of all the members of a
/// file with a member dimension may hold, together (twice one field's
/// bound: an ensemble is worth more memory, but not without end).
const MAX_MEMBER_VALUES: usize = 2 * MAX_VALUES;

/// What to read from a current file.
#[derive(Debug, Clone)]
pub struct FieldRequest<'a> {
    /// The files, one forecast split along time (or one file).
    pub paths: &'a [PathBuf],
    /// Eastward velocity variable, if the mission names it.
    pub u: Option<&'a str>,
    /// Northward velocity variable, if the mission names it.
    pub v: Option<&'a str>,
    /// Points along the route (lat, lon in degrees), in route order.
    pub route: &'a [(f64, f64)],
    /// Further points (lat, lon in degrees) to read where the file has
    /// them, clipped to its box: the area a route search may go round
    /// through. Empty: the route's box alone.
    pub around: &'a [(f64, f64)],
    /// The mission's start and the latest it can end, s since 1970 UTC;
    /// `None` when the mission gives no start_time.
    pub window_s: Option<(f64, f64)>,
    /// The deepest dive the mission allows, m (levels below are not read).
    pub max_depth_m: f64,
}

/// A current field read from NetCDF.
#[derive(Debug, Clone)]
pub struct FieldRead {
    /// The field over the route's box (a series when it has several steps);
    /// for a file with a member dimension, its first member's.
    pub field: CurrentField,
    /// For a file with a member dimension (of more than one member): every
    /// member's field, named `member <coordinate value>`, in file order,
    /// all on one grid over the same box and time steps. Empty otherwise.
    pub members: Vec<(String, CurrentField)>,
    /// The sea floor its fill values give (infinite depth where the column
    /// is valid down to the last level read).
    pub floor: SeaFloor,
    /// What was read: files, variables, time steps, box (for plan.json).
    pub source: Value,
    /// Things the pilot should know (assumed units).
    pub warnings: Vec<String>,
}

fn err(file: &Path, message: impl Into<String>) -> NetcdfError {
    NetcdfError {
        file: file.display().to_string(),
        message: message.into(),
    }
}

fn open(path: &Path) -> Result<NcFile, NetcdfError> {
    if !path.exists() {
        return Err(err(path, "no such file"));
    }
    NcFile::open(path).map_err(|e| {
        err(
            path,
            format!("not a readable NetCDF file (truncated, or another format): {e}"),
        )
    })
}

fn attr(v: &NcVariable, name: &str) -> Option<String> {
    v.attribute(name).and_then(|a| a.value.as_string())
}

/// The route's box: latitudes (min, max) and longitudes (min, max)
/// unrolled along the route so a crossing of the antimeridian stays one
/// interval.
fn route_box(route: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    let mut lat = (f64::INFINITY, f64::NEG_INFINITY);
    let mut lon = (f64::INFINITY, f64::NEG_INFINITY);
    let mut prev: Option<f64> = None;
    for &(la, lo) in route {
        let lo = match prev {
            Some(p) => p + (lo - p + 180.0).rem_euclid(360.0) - 180.0,
            None => lo,
        };
        prev = Some(lo);
        lat = (lat.0.min(la), lat.1.max(la));
        lon = (lon.0.min(lo), lon.1.max(lo));
    }
    (lat, lon)
}

/// The variable holding one velocity component: the mission's name, else
/// by CF standard_name, else by the usual names.
fn find_velocity<'f>(
    file: &'f NcFile,
    path: &Path,
    given: Option<&str>,
    east: bool,
) -> Result<&'f NcVariable, NetcdfError> {
    let vars = file.variables().map_err(|e| err(path, e.to_string()))?;
    let listing = || {
        vars.iter()
            .map(|v| v.name().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (key, std, names): (&str, &str, [&str; 3]) = if east {
        ("u", "eastward_sea_water_velocity", ["uo", "water_u", "u"])
    } else {
        ("v", "northward_sea_water_velocity", ["vo", "water_v", "v"])
    };
    if let Some(name) = given {
        return vars.iter().find(|v| v.name() == name).ok_or_else(|| {
            err(
                path,
                format!(
                    "no variable `{name}` (current.netcdf.{key}); the file has: {}",
                    listing()
                ),
            )
        });
    }
    let by_std = vars
        .iter()
        .find(|v| attr(v, "standard_name").is_some_and(|s| s.trim() == std));
    let by_name = || {
        names
            .iter()
            .find_map(|n| vars.iter().find(|v| v.name() == *n))
    };
    by_std.or_else(by_name).ok_or_else(|| {
        err(
            path,
            format!(
                "no {} velocity variable found (standard_name {std}, or named {}); the file has: {} (name it with current.netcdf.{key})",
                if east { "eastward" } else { "northward" },
                names.join("/"),
                listing()
            ),
        )
    })
}

/// Metres per second in one unit of a velocity, or `None` if not a speed.
/// A missing `units` is taken as m/s (with a warning).
fn speed_scale(var: &NcVariable) -> Option<Option<f64>> {
    let Some(u) = attr(var, "units") else {
        return Some(None);
    };
    let u = u.trim().to_lowercase().replace(' ', "");
    match u.as_str() {
        "m/s" | "ms-1" | "m.s-1" | "m*s-1" | "ms**-1" | "meter/second" | "meters/second"
        | "metre/second" | "metres/second" | "meterssecond-1" | "metersecond-1"
        | "metressecond-1" | "metresecond-1" | "mps" | "ms^-1" => Some(Some(1.0)),
        "cm/s" | "cms-1" | "cm.s-1" | "cm*s-1" | "centimeters/second" => Some(Some(0.01)),
        _ => None,
    }
}

/// One file's part of the field.
struct FilePart {
    times_s: Vec<f64>,
    depth_m: Vec<f64>,
    lat: Vec<f64>,
    lon: Vec<f64>,
    /// East and north, m/s, per member (one without a member dimension),
    /// [t][z][i][j]; NaN where missing.
    east: Vec<Vec<f64>>,
    north: Vec<Vec<f64>>,
    /// The members' names (empty without a member dimension).
    members: Vec<String>,
    u_name: String,
    v_name: String,
    file_times: Option<(f64, f64)>,
}

/// Indices of the time steps a window needs: the last at or before its
/// start, those inside, the first at or after its end.
fn time_range(times: &[f64], window: Option<(f64, f64)>) -> (usize, usize) {
    let Some((a, b)) = window else {
        return (0, times.len());
    };
    let i0 = times.partition_point(|&t| t <= a).saturating_sub(1);
    let i1 = times.partition_point(|&t| t < b).min(times.len() - 1);
    (i0, (i1 + 1).max(i0 + 1))
}

/// The box's message form: "lat [a, b], lon [c, d]".
fn describe_box(lat: (f64, f64), lon: (f64, f64)) -> String {
    format!("lat [{}, {}], lon [{}, {}]", lat.0, lat.1, lon.0, lon.1)
}

/// Picks the horizontal axes for the route, naming the first route point
/// outside the file's box; then widens them to the box of the route and
/// `around` together, clipped to the file's box.
fn pick_horizontal(
    path: &Path,
    dims: &[Dim],
    route: &[(f64, f64)],
    around: &[(f64, f64)],
) -> Result<(AxisPick, AxisPick), NetcdfError> {
    let picks = pick_route(path, dims, route)?;
    if around.is_empty() {
        return Ok(picks);
    }
    let values = |r| &dims.iter().find(|d| d.role == r).expect("checked").values;
    let (lat_v, lon_v) = (values(Role::Lat), values(Role::Lon));
    let all: Vec<(f64, f64)> = route.iter().chain(around).copied().collect();
    let ((la0, la1), (lo0, lo1)) = route_box(&all);
    let (ya, yb) = axis_range(lat_v);
    let lat = pick_plain(lat_v, la0.max(ya), la1.min(yb), MARGIN_CELLS).unwrap_or(picks.0);
    let lon = pick_lon(lon_v, lo0, lo1, MARGIN_CELLS).or_else(|_| {
        // A regional axis: shift by the whole turns that bring the route
        // in (as pick_lon does), clip there, and shift back.
        let (xa, xb) = axis_range(lon_v);
        let track_lo = route_box(route).1.0;
        let shift = 360.0 * ((xa - track_lo) / 360.0).ceil();
        let (a, b) = ((lo0 + shift).max(xa) - shift, (lo1 + shift).min(xb) - shift);
        pick_lon(lon_v, a, b, MARGIN_CELLS)
    });
    Ok((lat, lon.unwrap_or(picks.1)))
}

/// The least and greatest values of an axis.
fn axis_range(v: &[f64]) -> (f64, f64) {
    (
        v.iter().copied().fold(f64::INFINITY, f64::min),
        v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// Picks the horizontal axes for the route's box, naming the first route
/// point outside the file's box.
fn pick_route(
    path: &Path,
    dims: &[Dim],
    route: &[(f64, f64)],
) -> Result<(AxisPick, AxisPick), NetcdfError> {
    let values = |r| &dims.iter().find(|d| d.role == r).expect("checked").values;
    let (lat_v, lon_v) = (values(Role::Lat), values(Role::Lon));
    let ((la0, la1), (lo0, lo1)) = route_box(route);
    let range = |v: &[f64]| {
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let outside = |lat_ok: &dyn Fn(f64) -> bool, lon_ok: &dyn Fn(f64) -> bool| {
        let p = route
            .iter()
            .find(|(a, b)| !lat_ok(*a) || !lon_ok(*b))
            .copied()
            .unwrap_or(route[0]);
        err(
            path,
            format!(
                "the route passes ({:.4}, {:.4}), outside the file's box {}",
                p.0,
                p.1,
                describe_box(range(lat_v), range(lon_v))
            ),
        )
    };
    let (ya, yb) = range(lat_v);
    let lat = pick_plain(lat_v, la0, la1, MARGIN_CELLS)
        .map_err(|_| outside(&|a| a >= ya && a <= yb, &|_| true))?;
    let lon = pick_lon(lon_v, lo0, lo1, MARGIN_CELLS).map_err(|_| {
        let (xa, xb) = range(lon_v);
        // Regional: a point is inside if some whole turn brings it in.
        let ok = move |b: f64| {
            let s = b + 360.0 * ((xa - b) / 360.0).ceil();
            s <= xb
        };
        outside(&|_| true, &ok)
    })?;
    Ok((lat, lon))
}

/// The depth levels to read: down to the first at or below the deepest
/// dive (all of them when none is).
fn depth_range(depths: &[f64], max_depth_m: f64) -> (usize, usize) {
    let k = depths.partition_point(|&d| d < max_depth_m);
    (0, (k + 1).min(depths.len()).max(1))
}

/// Opens the file a path names: read from disk, or (the from-bytes entry
/// points) made from bytes already in memory.
type Opener<'a> = &'a dyn Fn(&Path) -> Result<NcFile, NetcdfError>;

/// An in-memory file, `path` naming it in messages.
fn from_bytes(path: &Path, bytes: &[u8]) -> Result<NcFile, NetcdfError> {
    NcFile::from_bytes(bytes).map_err(|e| {
        err(
            path,
            format!("not a readable NetCDF file (truncated, or another format): {e}"),
        )
    })
}

fn read_one(
    path: &Path,
    open: Opener<'_>,
    req: &FieldRequest<'_>,
    warnings: &mut Vec<String>,
) -> Result<FilePart, NetcdfError> {
    let file = open(path)?;
    let u = find_velocity(&file, path, req.u, true)?;
    let v = find_velocity(&file, path, req.v, false)?;
    let dims = dims_of(&file, u).map_err(|m| err(path, m))?;
    let vdims: Vec<&str> = v.dimensions().iter().map(|d| d.name.as_str()).collect();
    let udims: Vec<&str> = u.dimensions().iter().map(|d| d.name.as_str()).collect();
    if udims != vdims {
        return Err(err(
            path,
            format!(
                "`{}` has dimensions ({}) but `{}` has ({})",
                u.name(),
                udims.join(", "),
                v.name(),
                vdims.join(", ")
            ),
        ));
    }
    let mut scale = [1.0; 2];
    for (k, var) in [u, v].into_iter().enumerate() {
        match speed_scale(var) {
            Some(Some(s)) => scale[k] = s,
            Some(None) => warnings.push(format!(
                "{}: `{}` has no units; taken as m/s",
                path.display(),
                var.name()
            )),
            None => {
                return Err(err(
                    path,
                    format!(
                        "`{}` is in {:?}, not a speed (m s-1 or cm s-1)",
                        var.name(),
                        attr(var, "units").unwrap_or_default()
                    ),
                ));
            }
        }
    }
    let (lat, lon) = pick_horizontal(path, &dims, req.route, req.around)?;
    let tdim = dims.iter().find(|d| d.role == Role::Time);
    let times_s = match tdim {
        Some(d) => {
            let c = file
                .variables()
                .ok()
                .and_then(|vs| vs.iter().find(|c| c.is_coordinate_variable_for(&d.name)))
                .expect("time has a coordinate");
            let t = cf_times_to_unix(c, &d.values).map_err(|m| err(path, m.to_string()))?;
            if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
                return Err(err(
                    path,
                    format!("times must increase: step {} is not after step {i}", i + 1),
                ));
            }
            t
        }
        None => Vec::new(),
    };
    let file_times = (!times_s.is_empty()).then(|| (times_s[0], times_s[times_s.len() - 1]));
    let trange = if times_s.is_empty() {
        (0, 1)
    } else {
        time_range(&times_s, req.window_s)
    };
    let zdim = dims.iter().find(|d| d.role == Role::Depth);
    let all_depths = zdim.map_or(vec![0.0], |d| d.values.clone());
    if let Some(i) = all_depths.windows(2).position(|w| w[1] <= w[0]) {
        return Err(err(
            path,
            format!(
                "depth levels of `{}` must increase downwards: level {} is not below level {i}",
                zdim.map_or("depth", |d| d.name.as_str()),
                i + 1
            ),
        ));
    }
    let drange = if zdim.is_some() {
        depth_range(&all_depths, req.max_depth_m)
    } else {
        (0, 1)
    };
    let n = (trange.1 - trange.0) * (drange.1 - drange.0) * lat.len() * lon.len();
    let mdim = dims.iter().find(|d| d.role == Role::Member);
    let members: Vec<String> = mdim.map_or(Vec::new(), |d| {
        d.values.iter().map(|&v| member_name(v)).collect()
    });
    let nm = members.len().max(1);
    if let Some(d) = mdim
        && n.saturating_mul(nm) > MAX_MEMBER_VALUES
    {
        return Err(err(
            path,
            format!(
                "the route's box needs {n} values of `{}` per member, {} for the {nm} members of `{}`, more than the {MAX_MEMBER_VALUES} read at once: shorten the route or the mission's time window",
                u.name(),
                n.saturating_mul(nm),
                d.name
            ),
        ));
    }
    if n > MAX_VALUES {
        return Err(err(
            path,
            format!(
                "the route's box needs {n} values of `{}` ({} steps x {} levels x {} x {} cells), more than the {MAX_VALUES} read at once: shorten the route or the mission's time window",
                u.name(),
                trange.1 - trange.0,
                drange.1 - drange.0,
                lat.len(),
                lon.len()
            ),
        ));
    }
    let picks = Picks {
        time: trange,
        depth: drange,
        lat: &lat,
        lon: &lon,
        member: 0,
    };
    let (east, north) =
        read_members(&file, [u, v], scale, &dims, &picks, &members).map_err(|m| err(path, m))?;
    Ok(FilePart {
        times_s: if times_s.is_empty() {
            Vec::new()
        } else {
            times_s[trange.0..trange.1].to_vec()
        },
        depth_m: all_depths[drange.0..drange.1].to_vec(),
        lat: lat.coords,
        lon: lon.coords,
        east,
        north,
        members,
        u_name: u.name().to_string(),
        v_name: v.name().to_string(),
        file_times,
    })
}

/// Valid levels from the surface down at each node of the first step
/// (both components finite, in every member): 0 is land. The members of
/// one file share this floor.
fn valid_levels(p: &FilePart) -> Vec<usize> {
    let (nz, ny, nx) = (p.depth_m.len(), p.lat.len(), p.lon.len());
    (0..ny * nx)
        .map(|node| {
            (0..nz)
                .take_while(|&z| {
                    let k = z * ny * nx + node;
                    (0..p.east.len()).all(|m| p.east[m][k].is_finite() && p.north[m][k].is_finite())
                })
                .count()
        })
        .collect()
}

/// The grid of member `m`'s time step `t`; levels missing where the first
/// step had them hold the value above (or still water at the surface).
fn step_grid(p: &FilePart, m: usize, t: usize, levels: &[usize]) -> CurrentGrid {
    let (nz, ny, nx) = (p.depth_m.len(), p.lat.len(), p.lon.len());
    let base = t * nz * ny * nx;
    let (east, north) = (&p.east[m], &p.north[m]);
    let mut nodes = Vec::with_capacity(ny * nx);
    for (node, &kv) in levels.iter().enumerate() {
        let kv = kv.max(1);
        let (mut n, mut e) = (Vec::with_capacity(kv), Vec::with_capacity(kv));
        for z in 0..kv {
            let k = base + z * ny * nx + node;
            let hold = |v: &[f64], out: &Vec<f64>| {
                if v[k].is_finite() {
                    v[k]
                } else {
                    out.last().copied().unwrap_or(0.0)
                }
            };
            let (nv, ev) = (hold(north, &n), hold(east, &e));
            n.push(nv);
            e.push(ev);
        }
        let profile = DepthProfile::new(p.depth_m[..kv].to_vec(), n, e, "netcdf")
            .expect("increasing depths and finite values");
        nodes.push(profile);
    }
    CurrentGrid {
        frame: Frame::LatLon,
        axis0: p.lat.clone(),
        axis1: p.lon.clone(),
        nodes,
        land: levels.iter().map(|&k| k == 0).collect(),
    }
}

/// The sea floor of the first step: the deepest valid level's depth, or
/// infinite where the column is valid to the last level of the file.
fn floor_of(p: &FilePart, levels: &[usize]) -> SeaFloor {
    let nz = p.depth_m.len();
    let depth = levels
        .iter()
        .map(|&k| {
            if k == 0 {
                f64::NAN
            } else if k == nz {
                f64::INFINITY
            } else {
                p.depth_m[k - 1]
            }
        })
        .collect();
    SeaFloor::new(Frame::LatLon, p.lat.clone(), p.lon.clone(), depth, "netcdf")
        .expect("axes checked")
}

/// Reads a current field over the route's box from one or more files.
pub fn read_field(req: &FieldRequest<'_>) -> Result<FieldRead, NetcdfError> {
    read_field_with(req, &open)
}

/// Reads a current field from one file held in memory, as [`read_field`]
/// reads it from disk; `req.paths` names it in messages (each name is
/// given the same bytes). The fuzz targets' entry point.
pub fn read_field_from_bytes(
    bytes: &[u8],
    req: &FieldRequest<'_>,
) -> Result<FieldRead, NetcdfError> {
    read_field_with(req, &|path| from_bytes(path, bytes))
}

fn read_field_with(req: &FieldRequest<'_>, open: Opener<'_>) -> Result<FieldRead, NetcdfError> {
    let mut warnings = Vec::new();
    let mut parts: Vec<(PathBuf, FilePart)> = Vec::new();
    for path in req.paths {
        let part = read_one(path, open, req, &mut warnings)?;
        if let Some((q, first)) = parts.first() {
            let same =
                first.lat == part.lat && first.lon == part.lon && first.depth_m == part.depth_m;
            if !same {
                return Err(err(
                    path,
                    format!(
                        "its grid (latitudes, longitudes or depths) differs from {}'s",
                        q.display()
                    ),
                ));
            }
            if first.times_s.is_empty() != part.times_s.is_empty() {
                return Err(err(path, "one file has a time axis and another not"));
            }
            if first.members != part.members {
                return Err(err(
                    path,
                    format!(
                        "its members ({}) differ from {}'s ({})",
                        listed(&part.members),
                        q.display(),
                        listed(&first.members)
                    ),
                ));
            }
        }
        parts.push((path.clone(), part));
    }
    let (first_path, first) = &parts[0];
    let levels = valid_levels(first);
    let floor = floor_of(first, &levels);
    let mut members: Vec<Vec<(f64, CurrentGrid)>> = (0..first.east.len())
        .map(|m| member_steps(&parts, m, &levels))
        .collect();
    let steps = &members[0];
    let file_span = parts
        .iter()
        .filter_map(|(_, p)| p.file_times)
        .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
    if let (Some((start, _)), Some((t0, t1))) = (req.window_s, file_span)
        && start < t0
    {
        return Err(err(
            first_path,
            format!(
                "the mission starts at {} (start_time), before the file's first time {} (it covers {} to {})",
                format_rfc3339(start),
                format_rfc3339(t0),
                format_rfc3339(t0),
                format_rfc3339(t1)
            ),
        ));
    }
    if let (Some((start, _)), Some((_, t1))) = (req.window_s, file_span)
        && start > t1
    {
        warnings.push(format!(
            "the mission starts at {}, after the current's last time {}: the last step is held",
            format_rfc3339(start),
            format_rfc3339(t1)
        ));
    }
    if req.window_s.is_none() && steps.len() > 1 {
        let (t0, t1) = file_span.expect("times");
        return Err(err(
            first_path,
            format!(
                "the current changes in time ({} steps from {} to {}): give the mission a start_time",
                steps.len(),
                format_rfc3339(t0),
                format_rfc3339(t1)
            ),
        ));
    }
    let source = source_json(&parts, steps);
    let mut fields = Vec::with_capacity(members.len());
    for steps in members.drain(..) {
        fields.push(field_of(steps).map_err(|m| err(first_path, m))?);
    }
    let field = fields[0].clone();
    let members = if first.members.is_empty() {
        Vec::new()
    } else {
        first.members.iter().cloned().zip(fields).collect()
    };
    Ok(FieldRead {
        field,
        members,
        floor,
        source,
        warnings,
    })
}

/// Names for a message: "member 0, member 1" (or "none").
fn listed(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// Member `m`'s steps in every file, by time; a time two files share is
/// read once.
fn member_steps(
    parts: &[(PathBuf, FilePart)],
    m: usize,
    levels: &[usize],
) -> Vec<(f64, CurrentGrid)> {
    let mut steps: Vec<(f64, CurrentGrid)> = Vec::new();
    for (_, p) in parts {
        if p.times_s.is_empty() {
            steps.push((f64::NAN, step_grid(p, m, 0, levels)));
        } else {
            for (t, &ts) in p.times_s.iter().enumerate() {
                steps.push((ts, step_grid(p, m, t, levels)));
            }
        }
    }
    steps.sort_by(|a, b| a.0.total_cmp(&b.0));
    steps.dedup_by(|a, b| a.0 == b.0);
    steps
}

/// One grid, or a series of them.
fn field_of(mut steps: Vec<(f64, CurrentGrid)>) -> Result<CurrentField, String> {
    if steps.len() == 1 {
        return Ok(CurrentField::Grid(steps.pop().expect("one").1));
    }
    let (times, grids): (Vec<f64>, Vec<CurrentGrid>) = steps.into_iter().unzip();
    let steps = grids.into_iter().map(CurrentField::Grid).collect();
    Ok(CurrentField::Series(
        FieldSeries::new(times, steps, "netcdf").map_err(|e| e.to_string())?,
    ))
}

fn source_json(parts: &[(PathBuf, FilePart)], steps: &[(f64, CurrentGrid)]) -> Value {
    let p = &parts[0].1;
    let times: Vec<Value> = steps
        .iter()
        .filter(|s| s.0.is_finite())
        .map(|s| json!(format_rfc3339(s.0)))
        .collect();
    let values: usize = parts
        .iter()
        .flat_map(|(_, p)| p.east.iter().map(|e| 2 * e.len()))
        .sum();
    let mut out = json!({
        "kind": "netcdf",
        "files": parts.iter().map(|(f, _)| f.display().to_string()).collect::<Vec<_>>(),
        "u": p.u_name,
        "v": p.v_name,
        "time_steps": times.len(),
        "times": times,
        "box": {
            "lat": [p.lat[0], p.lat[p.lat.len() - 1]],
            "lon": [p.lon[0], p.lon[p.lon.len() - 1]],
            "cells": [p.lat.len(), p.lon.len()],
            "levels": p.depth_m.len(),
            "deepest_level_m": p.depth_m[p.depth_m.len() - 1],
        },
        "values_read": values,
    });
    if !p.members.is_empty() {
        // plan.json's `current_source.names`, as an ensemble list's.
        out["names"] = json!(p.members);
    }
    out
}

/// Deepest water and highest land a bathymetry value may give, m (the
/// deepest trench is about 11 km, the highest peak under 9 km).
const MAX_FLOOR_M: f64 = 12_000.0;

/// Metres in one unit of a bathymetry variable: lengths are converted; a
/// missing `units` is taken as metres (GEBCO writes "m"); anything else
/// (degrees, a speed) is refused naming the variable.
fn bathymetry_scale(var: &NcVariable) -> Result<f64, String> {
    let Some(units) = attr(var, "units") else {
        return Ok(1.0);
    };
    let scale = match units.trim().to_lowercase().as_str() {
        "" | "m" | "meter" | "meters" | "metre" | "metres" => 1.0,
        "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => 0.01,
        "km" | "kilometer" | "kilometers" | "kilometre" | "kilometres" => 1000.0,
        "ft" | "foot" | "feet" | "international_foot" => 0.3048,
        "fathom" | "fathoms" | "fm" => 1.8288,
        _ => {
            return Err(format!(
                "`{}` is in {units:?}, not a length (m, cm, km, ft or fathoms)",
                var.name()
            ));
        }
    };
    Ok(scale)
}

/// What to read from a bathymetry file.
#[derive(Debug, Clone)]
pub struct BathymetryRequest<'a> {
    /// The file.
    pub path: &'a Path,
    /// The variable, if the mission names it (else `elevation`, `z`, `depth`, `deptho`).
    pub variable: Option<&'a str>,
    /// Points along the route (lat, lon in degrees), in route order.
    pub route: &'a [(f64, f64)],
    /// Further points to read where the file has them (see
    /// [`FieldRequest::around`]).
    pub around: &'a [(f64, f64)],
}

/// Reads a bathymetry grid over the route's box: GEBCO-style elevation
/// (negative below sea level, land at or above 0), or a depth variable
/// (`positive = "down"` or a standard_name with "depth": positive below).
pub fn read_bathymetry(req: &BathymetryRequest<'_>) -> Result<(SeaFloor, Value), NetcdfError> {
    read_bathymetry_in(open(req.path)?, req)
}

/// Reads a bathymetry grid from a file held in memory, as
/// [`read_bathymetry`] reads it from disk; `req.path` names it in
/// messages. The fuzz targets' entry point.
pub fn read_bathymetry_from_bytes(
    bytes: &[u8],
    req: &BathymetryRequest<'_>,
) -> Result<(SeaFloor, Value), NetcdfError> {
    read_bathymetry_in(from_bytes(req.path, bytes)?, req)
}

fn read_bathymetry_in(
    file: NcFile,
    req: &BathymetryRequest<'_>,
) -> Result<(SeaFloor, Value), NetcdfError> {
    let path = req.path;
    let vars = file.variables().map_err(|e| err(path, e.to_string()))?;
    let names = ["elevation", "z", "depth", "deptho", "Band1"];
    let var = match req.variable {
        Some(n) => vars.iter().find(|v| v.name() == n),
        None => names.iter().find_map(|n| {
            vars.iter()
                .find(|v| v.name() == *n && v.ndim() == 2)
        }),
    }
    .ok_or_else(|| {
        let have: Vec<&str> = vars.iter().map(|v| v.name()).collect();
        err(
            path,
            format!(
                "no bathymetry variable (named {}; or give bathymetry.netcdf.variable); the file has: {}",
                req.variable.map_or(names.join("/"), str::to_string),
                have.join(", ")
            ),
        )
    })?;
    let dims = dims_of(&file, var).map_err(|m| err(path, m))?;
    if dims
        .iter()
        .any(|d| matches!(d.role, Role::Time | Role::Depth | Role::Member))
    {
        return Err(err(
            path,
            format!("`{}` must be a 2-D (lat, lon) grid", var.name()),
        ));
    }
    let (lat, lon) = pick_horizontal(path, &dims, req.route, req.around)?;
    if lat.len() * lon.len() > MAX_VALUES {
        return Err(err(
            path,
            format!(
                "the route's box needs {} bathymetry cells, more than {MAX_VALUES}",
                lat.len() * lon.len()
            ),
        ));
    }
    let picks = Picks {
        time: (0, 1),
        depth: (0, 1),
        lat: &lat,
        lon: &lon,
        member: 0,
    };
    let scale = bathymetry_scale(var).map_err(|m| err(path, m))?;
    let raw = read_slab(&file, var, &dims, &picks).map_err(|m| err(path, m))?;
    if let Some(k) = raw.iter().position(|x| (x * scale).abs() > MAX_FLOOR_M) {
        let (i, j) = (k / lon.len(), k % lon.len());
        return Err(err(
            path,
            format!(
                "`{}` holds {} ({} m) at lat {}, lon {}: no sea floor or land lies beyond {MAX_FLOOR_M} m",
                var.name(),
                show(raw[k]),
                show(raw[k] * scale),
                lat.coords[i],
                lon.coords[j]
            ),
        ));
    }
    let positive_down = attr(var, "positive")
        .is_some_and(|p| p.trim().eq_ignore_ascii_case("down"))
        || attr(var, "standard_name").is_some_and(|s| s.contains("depth"))
        || matches!(var.name(), "depth" | "deptho");
    let depth: Vec<f64> = raw
        .iter()
        .map(|&x| {
            let x = x * scale;
            let d = if positive_down { x } else { -x };
            if d > 0.0 { d } else { f64::NAN }
        })
        .collect();
    let source = json!({
        "kind": "netcdf",
        "file": path.display().to_string(),
        "variable": var.name(),
        "box": {
            "lat": [lat.coords[0], lat.coords[lat.len() - 1]],
            "lon": [lon.coords[0], lon.coords[lon.len() - 1]],
            "cells": [lat.len(), lon.len()],
        },
    });
    let floor = SeaFloor::new(Frame::LatLon, lat.coords, lon.coords, depth, "bathymetry")
        .map_err(|e| err(path, e.to_string()))?;
    Ok((floor, source))
}

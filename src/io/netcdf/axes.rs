//! CF coordinates of a variable's dimensions, found by their attributes
//! (`axis`, `standard_name`, `units`, `positive`), and the index ranges a
//! route box needs on each (longitudes -180..180 or 0..360, across the
//! antimeridian).

use netcdf_reader::cf::{CfAxisType, identify_axis};
use netcdf_reader::{NcFile, NcVariable};

/// What a dimension of a field is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Time.
    Time,
    /// Depth (or height: converted).
    Depth,
    /// Latitude, degrees north.
    Lat,
    /// Longitude, degrees east.
    Lon,
    /// A dimension of size one with no coordinate (read at index 0).
    Single,
    /// The members of an ensemble (CF `standard_name: realization`, or a
    /// dimension named `member`, `realization`, `ensemble` or `number`),
    /// of more than one member: each is read as a field of its own.
    Member,
}

/// Dimension names taken as an ensemble's members when no attribute says
/// what the dimension is (`number` is ECMWF's).
const MEMBER_NAMES: [&str; 4] = ["member", "realization", "ensemble", "number"];

/// Whether dimension `name` (with coordinate `coord`, if any) counts the
/// members of an ensemble: the coordinate's CF standard_name
/// `realization` first, as CF says; else the dimension's name, unless the
/// coordinate's attributes make it a space or time axis.
fn is_member_dim(name: &str, coord: Option<&NcVariable>) -> bool {
    if coord.is_some_and(|c| attr(c, "standard_name").is_some_and(|s| s.trim() == "realization")) {
        return true;
    }
    MEMBER_NAMES.contains(&name.to_lowercase().as_str())
        && coord.is_none_or(|c| matches!(identify_axis(c), CfAxisType::Unknown))
}

/// One dimension of a field with its coordinate values.
#[derive(Debug, Clone)]
pub struct Dim {
    /// Dimension name.
    pub name: String,
    /// What it is.
    pub role: Role,
    /// Coordinate values as stored (depths positive down, times Unix
    /// seconds once converted; empty for `Single`).
    pub values: Vec<f64>,
}

fn attr(v: &NcVariable, name: &str) -> Option<String> {
    v.attribute(name).and_then(|a| a.value.as_string())
}

fn is_degrees(units: &str, north: bool) -> bool {
    let u = units.trim().to_lowercase();
    let n = [
        "degrees_north",
        "degree_north",
        "degrees_n",
        "degree_n",
        "degreen",
        "degreesn",
    ];
    let e = [
        "degrees_east",
        "degree_east",
        "degrees_e",
        "degree_e",
        "degreee",
        "degreese",
    ];
    if north {
        n.contains(&u.as_str())
    } else {
        e.contains(&u.as_str())
    }
}

/// The metres in one unit of a vertical coordinate, or `None` if the unit
/// is not a length.
fn metres_per_unit(units: &str) -> Option<f64> {
    match units.trim().to_lowercase().as_str() {
        "m" | "meter" | "meters" | "metre" | "metres" => Some(1.0),
        "km" | "kilometer" | "kilometers" | "kilometre" | "kilometres" => Some(1000.0),
        "cm" | "centimeter" | "centimeters" => Some(0.01),
        _ => None,
    }
}

/// The role and coordinate values of each dimension of `var`, in its
/// dimension order. `Err` says which dimension cannot be placed.
pub fn dims_of(file: &NcFile, var: &NcVariable) -> Result<Vec<Dim>, String> {
    let mut out = Vec::new();
    for d in var.dimensions() {
        let size = d.size as usize;
        let coord = file
            .variables()
            .ok()
            .and_then(|vs| vs.iter().find(|c| c.is_coordinate_variable_for(&d.name)));
        // A member dimension of one member is read as before (a field);
        // of none, there is nothing to read.
        if is_member_dim(&d.name, coord) && size != 1 {
            out.push(member_dim(file, &d.name, coord, size)?);
            continue;
        }
        let Some(c) = coord else {
            if size == 1 {
                out.push(Dim {
                    name: d.name.clone(),
                    role: Role::Single,
                    values: Vec::new(),
                });
                continue;
            }
            return Err(format!(
                "dimension `{}` of `{}` has no coordinate variable: a rectilinear grid with 1-D latitude, longitude{} coordinates is needed (curvilinear grids are not read)",
                d.name,
                var.name(),
                if var.ndim() > 2 {
                    ", depth and time"
                } else {
                    ""
                }
            ));
        };
        let units = attr(c, "units").unwrap_or_default();
        let values = file
            .read_variable_as_f64(&c.name)
            .map_err(|e| format!("coordinate `{}`: {e}", c.name))?
            .iter()
            .copied()
            .collect::<Vec<f64>>();
        if values.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "coordinate `{}` holds a value that is not finite",
                c.name
            ));
        }
        let role = match identify_axis(c) {
            CfAxisType::Y if is_degrees(&units, true) => Role::Lat,
            CfAxisType::X if is_degrees(&units, false) => Role::Lon,
            CfAxisType::X | CfAxisType::Y => {
                return Err(format!(
                    "coordinate `{}` is a projected or grid axis (units {units:?}): a latitude/longitude grid in degrees is needed",
                    c.name
                ));
            }
            CfAxisType::T => Role::Time,
            CfAxisType::Z => Role::Depth,
            CfAxisType::Unknown if size == 1 => Role::Single,
            CfAxisType::Unknown => {
                return Err(format!(
                    "coordinate `{}` is none of latitude, longitude, depth or time (no axis, standard_name or units says so)",
                    c.name
                ));
            }
        };
        let values = if role == Role::Depth {
            depth_values(c, &units, values)?
        } else {
            values
        };
        check_axis(&c.name, role, &values)?;
        out.push(Dim {
            name: d.name.clone(),
            role,
            values,
        });
    }
    let count = |r| out.iter().filter(|d| d.role == r).count();
    for (r, name) in [
        (Role::Member, "member"),
        (Role::Lat, "latitude"),
        (Role::Lon, "longitude"),
        (Role::Depth, "depth"),
        (Role::Time, "time"),
    ] {
        if count(r) > 1 {
            return Err(format!(
                "`{}` has more than one {name} dimension",
                var.name()
            ));
        }
    }
    if count(Role::Lat) == 0 || count(Role::Lon) == 0 {
        return Err(format!(
            "`{}` needs a latitude and a longitude dimension (CF units degrees_north / degrees_east)",
            var.name()
        ));
    }
    Ok(out)
}

/// The member dimension `name` of `size` members: its coordinate's values
/// (each finite and distinct, as names are), or 0, 1, ... without one.
fn member_dim(
    file: &NcFile,
    name: &str,
    coord: Option<&NcVariable>,
    size: usize,
) -> Result<Dim, String> {
    if size == 0 {
        return Err(format!(
            "the member dimension `{name}` has size 0: the file holds no members"
        ));
    }
    // Before its coordinate is read or its names compared (pairwise).
    let most = crate::io::mission::MAX_MEMBERS;
    if size > most {
        return Err(format!(
            "the member dimension `{name}` has {size} members, more than the {most} an ensemble may have: give a file of fewer members (or list some members' files in current.ensemble)"
        ));
    }
    let values: Vec<f64> = match coord {
        None => (0..size).map(|k| k as f64).collect(),
        Some(c) => file
            .read_variable_as_f64(&c.name)
            .map_err(|e| format!("coordinate `{}`: {e}", c.name))?
            .iter()
            .copied()
            .collect(),
    };
    if values.len() != size {
        return Err(format!(
            "member coordinate `{name}` holds {} values for {size} members",
            values.len()
        ));
    }
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(format!(
            "member coordinate `{name}` holds a value that is not finite at index {k}"
        ));
    }
    if let Some(k) = (1..size).find(|&k| values[..k].contains(&values[k])) {
        return Err(format!(
            "member coordinate `{name}` repeats {} at index {k}: members need distinct names",
            show(values[k])
        ));
    }
    Ok(Dim {
        name: name.to_string(),
        role: Role::Member,
        values,
    })
}

/// A member's name from its coordinate value: `member 3`.
pub fn member_name(value: f64) -> String {
    if value.fract() == 0.0 && value.abs() < 1e15 {
        format!("member {}", value as i64)
    } else {
        format!("member {}", show(value))
    }
}

/// Deepest depth level a coordinate may hold, m (the deepest trench is
/// about 11 km).
pub const MAX_LEVEL_M: f64 = 12_000.0;

/// Refuses a coordinate that no route can be read on: latitude, longitude
/// and depth must be strictly monotonic (increasing, or decreasing, which
/// is read reversed) and within their physical ranges. Without this an
/// unsorted or repeated axis reaches the interpolators, which assume
/// strictly increasing axes, and panics there.
fn check_axis(name: &str, role: Role, values: &[f64]) -> Result<(), String> {
    let (what, lo, hi) = match role {
        Role::Lat => ("latitude", -90.0, 90.0),
        // The missions' own range: -180..180 and 0..360 files both fit.
        Role::Lon => ("longitude", -180.0, 360.0),
        Role::Depth => ("depth", 0.0, MAX_LEVEL_M),
        Role::Time | Role::Single | Role::Member => return Ok(()),
    };
    if let Some(k) = values.iter().position(|v| !(lo..=hi).contains(v)) {
        let why = if role == Role::Depth && values[k] < 0.0 {
            " (a depth above the surface: is its `positive` attribute right?)"
        } else {
            ""
        };
        return Err(format!(
            "{what} coordinate `{name}` holds {} at index {k}, outside [{lo}, {hi}]{why}",
            show(values[k])
        ));
    }
    if role == Role::Lon && values.len() > 1 {
        let span = (values[values.len() - 1] - values[0]).abs();
        if span > 360.0 {
            return Err(format!(
                "longitude coordinate `{name}` spans {span} degrees, more than one turn"
            ));
        }
    }
    let up = values.len() > 1 && values[1] > values[0];
    if let Some(k) = values
        .windows(2)
        .position(|w| if up { w[1] <= w[0] } else { w[1] >= w[0] })
    {
        let (a, b) = (values[k], values[k + 1]);
        let fault = if a == b {
            "repeats"
        } else {
            "is not monotonic at"
        };
        return Err(format!(
            "{what} coordinate `{name}` {fault} index {} ({a} then {b}): a coordinate must strictly increase or strictly decrease",
            k + 1
        ));
    }
    Ok(())
}

/// A value for a message: exponent form when huge or tiny (1e300, not
/// three hundred digits).
pub fn show(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Depths in metres, positive down, from a vertical coordinate.
fn depth_values(c: &NcVariable, units: &str, values: Vec<f64>) -> Result<Vec<f64>, String> {
    let Some(scale) = metres_per_unit(units) else {
        return Err(format!(
            "depth coordinate `{}` is not in metres (units {units:?})",
            c.name
        ));
    };
    let up = attr(c, "positive").is_some_and(|p| p.trim().eq_ignore_ascii_case("up"));
    let sign = if up { -1.0 } else { 1.0 };
    let d: Vec<f64> = values.iter().map(|v| sign * scale * v).collect();
    // A positive-up axis may hold -0.0 at the surface.
    Ok(d.into_iter()
        .map(|v| if v == 0.0 { 0.0 } else { v })
        .collect())
}

/// Index runs of an axis that a coordinate interval needs: contiguous file
/// index ranges (start, end exclusive) in the order they are laid side by
/// side, with the coordinate each read index gets (increasing).
#[derive(Debug, Clone, PartialEq)]
pub struct AxisPick {
    /// (start, end) index runs in the file, end exclusive.
    pub runs: Vec<(usize, usize)>,
    /// The coordinate of each picked index, increasing (longitudes unrolled).
    pub coords: Vec<f64>,
    /// Whether the picked indices run backwards in the file (a decreasing axis).
    pub reversed: bool,
}

impl AxisPick {
    /// Number of picked indices.
    pub fn len(&self) -> usize {
        self.coords.len()
    }
}

/// Picks a latitude-like axis (or any non-periodic one) for [lo, hi] with
/// `margin` extra cells each side. `Err` is the axis's range when it does
/// not cover [lo, hi].
pub fn pick_plain(values: &[f64], lo: f64, hi: f64, margin: usize) -> Result<AxisPick, (f64, f64)> {
    let n = values.len();
    let reversed = n > 1 && values[n - 1] < values[0];
    let inc: Vec<f64> = if reversed {
        values.iter().rev().copied().collect()
    } else {
        values.to_vec()
    };
    let (a, b) = (inc[0], inc[n - 1]);
    if lo < a || hi > b {
        return Err((a, b));
    }
    let i0 = inc.partition_point(|&x| x <= lo).saturating_sub(1);
    let i1 = inc.partition_point(|&x| x < hi).min(n - 1);
    let i0 = i0.saturating_sub(margin);
    let i1 = (i1 + margin).min(n - 1);
    let coords = inc[i0..=i1].to_vec();
    let run = if reversed {
        (n - 1 - i1, n - i0)
    } else {
        (i0, i1 + 1)
    };
    Ok(AxisPick {
        runs: vec![run],
        coords,
        reversed,
    })
}

/// Whether a longitude axis goes all the way round (its spacing closes the circle).
fn is_global(lon: &[f64]) -> bool {
    let n = lon.len();
    if n < 3 {
        return false;
    }
    let span = (lon[n - 1] - lon[0]).abs();
    let step = span / (n - 1) as f64;
    span + 1.5 * step >= 360.0
}

/// Picks a longitude axis for the route interval [lo, hi] (degrees east,
/// unrolled: hi - lo < 360, any offset) with `margin` cells each side. A
/// global axis wraps across its seam (the antimeridian or 0 degrees); a
/// regional one is matched by shifting the route a whole turn. Returned
/// coordinates are unrolled to increase through the seam. `Err` is the
/// axis's range when it does not cover the route.
pub fn pick_lon(values: &[f64], lo: f64, hi: f64, margin: usize) -> Result<AxisPick, (f64, f64)> {
    let n = values.len();
    let reversed = n > 1 && values[n - 1] < values[0];
    let inc: Vec<f64> = if reversed {
        values.iter().rev().copied().collect()
    } else {
        values.to_vec()
    };
    let to_file = |k: usize| if reversed { n - 1 - k } else { k };
    let (a, b) = (inc[0], inc[n - 1]);
    if !is_global(&inc) {
        // Shift the route by whole turns into the axis's range.
        let shift = 360.0 * ((a - lo) / 360.0).ceil();
        return pick_plain(values, lo + shift, hi + shift, margin).map_err(|_| (a, b));
    }
    // Unrolled index k (any integer) has coordinate inc[k mod n] + 360 floor(k / n).
    let coord = |k: i64| {
        let m = k.div_euclid(n as i64);
        inc[k.rem_euclid(n as i64) as usize] + 360.0 * m as f64
    };
    let turns = ((lo - a) / 360.0).floor();
    let lo_u = lo - 360.0 * turns;
    let hi_u = hi - 360.0 * turns;
    // First index at or below lo_u, last at or above hi_u.
    let mut k0 = inc.partition_point(|&x| x <= lo_u) as i64 - 1;
    let mut k1 = k0;
    while coord(k1) < hi_u {
        k1 += 1;
    }
    k0 -= margin as i64;
    k1 += margin as i64;
    // Never more than one full turn of the axis.
    if k1 - k0 + 1 > n as i64 {
        k1 = k0 + n as i64 - 1;
    }
    let coords: Vec<f64> = (k0..=k1).map(coord).collect();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for k in k0..=k1 {
        let f = to_file(k.rem_euclid(n as i64) as usize);
        match runs.last_mut() {
            Some((_, e)) if !reversed && *e == f => *e = f + 1,
            Some((s, _)) if reversed && *s == f + 1 => *s = f,
            _ => runs.push((f, f + 1)),
        }
    }
    Ok(AxisPick {
        runs,
        coords,
        reversed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_pick_with_margin_and_reversed_axis() {
        let lat: Vec<f64> = (0..11).map(|i| 40.0 + i as f64).collect();
        let p = pick_plain(&lat, 43.5, 45.0, 2).unwrap();
        assert_eq!(p.runs, [(1, 8)]);
        assert_eq!(p.coords, [41.0, 42.0, 43.0, 44.0, 45.0, 46.0, 47.0]);
        let rev: Vec<f64> = lat.iter().rev().copied().collect();
        let r = pick_plain(&rev, 43.5, 45.0, 2).unwrap();
        assert_eq!(r.coords, p.coords);
        assert!(r.reversed);
        // File indices 3..10 hold 47 down to 41.
        assert_eq!(r.runs, [(3, 10)]);
        assert_eq!(pick_plain(&lat, 39.0, 41.0, 0), Err((40.0, 50.0)));
    }

    #[test]
    fn longitudes_across_the_seam() {
        // A global 0..359 axis, route from 358.5 E to 1.5 E (unrolled to 361.5).
        let lon: Vec<f64> = (0..360).map(f64::from).collect();
        let p = pick_lon(&lon, 358.5, 361.5, 1).unwrap();
        assert_eq!(p.coords, [357.0, 358.0, 359.0, 360.0, 361.0, 362.0, 363.0]);
        assert_eq!(p.runs, [(357, 360), (0, 4)]);
        // The same route given as -1.5 .. 1.5 on a -180..179 axis.
        let lon2: Vec<f64> = (-180..180).map(f64::from).collect();
        let q = pick_lon(&lon2, -1.5, 1.5, 1).unwrap();
        assert_eq!(q.coords, [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(q.runs, [(177, 184)]);
        // Antimeridian on the -180..179 axis: 179.5 .. 180.5.
        let r = pick_lon(&lon2, 179.5, 180.5, 0).unwrap();
        assert_eq!(r.coords, [179.0, 180.0, 181.0]);
        assert_eq!(r.runs, [(359, 360), (0, 2)]);
        // A regional 0..360 axis answers a route given in -180..180.
        let reg: Vec<f64> = (200..=260).map(f64::from).collect();
        let s = pick_lon(&reg, -150.5, -149.5, 0).unwrap();
        assert_eq!(s.coords, [209.0, 210.0, 211.0]);
        assert!(pick_lon(&reg, 10.0, 11.0, 0).is_err());
    }
}

//! Current grid files (JSON): axes `lat`/`lon` or `x_m`/`y_m`, optional
//! `depth_m`, and the two components with `null` where there is no water.

use std::path::Path;

use schemars::JsonSchema;
use serde::Deserialize;

use super::{MAX_CURRENT_MPS, MAX_LOCAL_M};
use crate::current::{CurrentGrid, DepthProfile, Frame};
use crate::io::{IoError, json};

/// A grid file as written.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct GridFile {
    #[serde(default)]
    lat: Option<Vec<f64>>,
    #[serde(default)]
    lon: Option<Vec<f64>>,
    #[serde(default)]
    x_m: Option<Vec<f64>>,
    #[serde(default)]
    y_m: Option<Vec<f64>>,
    #[serde(default)]
    depth_m: Option<Vec<f64>>,
    north_mps: serde_json::Value,
    east_mps: serde_json::Value,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

/// Reads a current grid file: axes `lat`/`lon` or `x_m`/`y_m`, optional
/// `depth_m`; `north_mps`/`east_mps` as `[i][j]` (first axis, second axis)
/// or `[k][i][j]` with a depth axis.
pub fn load_grid(path: &Path) -> Result<CurrentGrid, IoError> {
    let file = path.display().to_string();
    let text = json::read_text(path, json::MAX_GRID_BYTES)?;
    parse_grid(&text, &file)
}

/// Parses and validates the text of a current grid file (see
/// [`load_grid`]); `file` names it in errors.
pub fn parse_grid(text: &str, file: &str) -> Result<CurrentGrid, IoError> {
    let text = json::strip_bom(text);
    let g: GridFile = json::parse_explained(text, file)?;
    let cx = Cx { file, text };
    let (frame, a0, a1, n0, n1) = match (g.lat, g.lon, g.x_m, g.y_m) {
        (Some(a), Some(b), None, None) => (Frame::LatLon, a, b, "lat", "lon"),
        (None, None, Some(a), Some(b)) => (Frame::Local, a, b, "x_m", "y_m"),
        _ => {
            return Err(cx.bad("", "a grid needs axes lat and lon, or x_m and y_m".into()));
        }
    };
    check_axis(&cx, n0, &a0)?;
    check_axis(&cx, n1, &a1)?;
    if let Some(d) = &g.depth_m {
        check_axis(&cx, "depth_m", d)?;
    }
    let shape = Shape {
        layered: g.depth_m.is_some(),
        depths: g.depth_m.as_ref().map_or(1, Vec::len),
        rows: (n0, a0.len()),
        cols: (n1, a1.len()),
    };
    let north = read_component(&cx, "north_mps", &g.north_mps, &shape)?;
    let east = read_component(&cx, "east_mps", &g.east_mps, &shape)?;
    let depths = g.depth_m.clone().unwrap_or_else(|| vec![0.0]);
    let (nodes, land) = grid_nodes(&cx, &north, &east, &depths, &a0, &a1, shape.layered)?;
    Ok(CurrentGrid {
        frame,
        axis0: a0,
        axis1: a1,
        nodes,
        land: if land.contains(&true) {
            land
        } else {
            Vec::new()
        },
    })
}

/// Errors of one grid text: names the file and finds each path's line.
struct Cx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Cx<'_> {
    fn bad(&self, path: &str, message: String) -> IoError {
        IoError::invalid(self.file, self.text, path, message)
    }
}

/// A grid axis: not empty, within its physical range, strictly increasing.
fn check_axis(cx: &Cx, name: &str, ax: &[f64]) -> Result<(), IoError> {
    let (lo, hi) = match name {
        "lat" => (-90.0, 90.0),
        "lon" => (-180.0, 360.0),
        "depth_m" => (0.0, 12_000.0),
        _ => (-MAX_LOCAL_M, MAX_LOCAL_M),
    };
    if ax.is_empty() {
        return Err(cx.bad(name, "axis is empty".into()));
    }
    if let Some(i) = ax
        .iter()
        .position(|v| !(v.is_finite() && *v >= lo && *v <= hi))
    {
        return Err(cx.bad(
            &format!("{name}[{i}]"),
            format!("{} is outside [{lo}, {hi}]", ax[i]),
        ));
    }
    if let Some(i) = ax.windows(2).position(|w| w[1] <= w[0]) {
        return Err(cx.bad(
            &format!("{name}[{}]", i + 1),
            "axis must increase strictly".into(),
        ));
    }
    Ok(())
}

/// The shape a component must have: `[k][i][j]` over depth (`layered`),
/// else `[i][j]`; rows and columns as (axis name, length).
struct Shape {
    layered: bool,
    depths: usize,
    rows: (&'static str, usize),
    cols: (&'static str, usize),
}

/// One component as `[k][i][j]`, m/s, NaN where the node has no water.
fn read_component(
    cx: &Cx,
    name: &str,
    v: &serde_json::Value,
    shape: &Shape,
) -> Result<Vec<Vec<Vec<f64>>>, IoError> {
    let layers: Vec<&serde_json::Value> = if shape.layered {
        v.as_array()
            .ok_or_else(|| cx.bad(name, "must be an array over depth_m".into()))?
            .iter()
            .collect()
    } else {
        vec![v]
    };
    if layers.len() != shape.depths {
        return Err(cx.bad(
            name,
            format!(
                "has {} depth layers, depth_m has {}",
                layers.len(),
                shape.depths
            ),
        ));
    }
    let mut out = Vec::new();
    for (k, layer) in layers.iter().enumerate() {
        let pk = if shape.layered {
            format!("{name}[{k}]")
        } else {
            name.to_string()
        };
        out.push(read_layer(cx, &pk, layer, shape)?);
    }
    Ok(out)
}

/// One depth layer `[i][j]` of a component; `pk` is its path.
fn read_layer(
    cx: &Cx,
    pk: &str,
    layer: &serde_json::Value,
    shape: &Shape,
) -> Result<Vec<Vec<f64>>, IoError> {
    let ((n0, len0), (n1, len1)) = (shape.rows, shape.cols);
    let rows = layer
        .as_array()
        .ok_or_else(|| cx.bad(pk, format!("must be an array over {n0}")))?;
    if rows.len() != len0 {
        return Err(cx.bad(pk, format!("has {} rows, {n0} has {len0}", rows.len())));
    }
    let mut lay = Vec::with_capacity(len0);
    for (i, r) in rows.iter().enumerate() {
        let pi = format!("{pk}[{i}]");
        let cols = r
            .as_array()
            .ok_or_else(|| cx.bad(&pi, format!("must be an array over {n1}")))?;
        if cols.len() != len1 {
            return Err(cx.bad(&pi, format!("has {} values, {n1} has {len1}", cols.len())));
        }
        let mut row = Vec::with_capacity(len1);
        for (j, c) in cols.iter().enumerate() {
            match c.as_f64() {
                Some(x) if x.is_finite() && x.abs() <= MAX_CURRENT_MPS => row.push(x),
                // No water at this node (land), checked per node below.
                _ if c.is_null() => row.push(f64::NAN),
                _ => {
                    return Err(cx.bad(
                        &format!("{pi}[{j}]"),
                        format!(
                            "must be a number of m/s within +-{MAX_CURRENT_MPS} (or null where there is no water), got {c}"
                        ),
                    ));
                }
            }
        }
        lay.push(row);
    }
    Ok(lay)
}

/// The grid's profiles, and which nodes are land (null in every layer of
/// both components; null in some only is refused).
#[allow(clippy::too_many_arguments)]
fn grid_nodes(
    cx: &Cx,
    north: &[Vec<Vec<f64>>],
    east: &[Vec<Vec<f64>>],
    depths: &[f64],
    a0: &[f64],
    a1: &[f64],
    layered: bool,
) -> Result<(Vec<DepthProfile>, Vec<bool>), IoError> {
    let mut nodes = Vec::with_capacity(a0.len() * a1.len());
    let mut land = Vec::with_capacity(a0.len() * a1.len());
    for i in 0..a0.len() {
        for j in 0..a1.len() {
            let mut n: Vec<f64> = north.iter().map(|l| l[i][j]).collect();
            let mut e: Vec<f64> = east.iter().map(|l| l[i][j]).collect();
            let dry = n.iter().chain(&e).filter(|v| v.is_nan()).count();
            if dry > 0 && dry < n.len() + e.len() {
                let at = if layered {
                    format!("north_mps[..][{i}][{j}]")
                } else {
                    format!("north_mps[{i}][{j}]")
                };
                return Err(cx.bad(
                    &at,
                    format!(
                        "node ({}, {}) is null (no water) in some components or depths only: \
                         a JSON grid marks a whole node as land, null in every layer of both components",
                        a0[i], a1[j]
                    ),
                ));
            }
            land.push(dry > 0);
            if dry > 0 {
                // Never read (land takes no weight); zeros keep the shared depth axis.
                n.fill(0.0);
                e.fill(0.0);
            }
            nodes.push(
                DepthProfile::new(depths.to_vec(), n, e, "grid").map_err(|err| {
                    let crate::current::CurrentError::Invalid { path, message } = err;
                    let p = path.strip_prefix("grid.").unwrap_or(&path);
                    cx.bad(p, message)
                })?,
            );
        }
    }
    Ok((nodes, land))
}

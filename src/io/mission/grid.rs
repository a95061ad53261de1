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
    let file = file.to_string();
    let text = json::strip_bom(text);
    let g: GridFile = json::parse_explained(text, &file)?;
    let bad = |p: &str, msg: String| IoError::invalid(&file, text, p, msg);
    let (frame, a0, a1, n0, n1) = match (g.lat, g.lon, g.x_m, g.y_m) {
        (Some(a), Some(b), None, None) => (Frame::LatLon, a, b, "lat", "lon"),
        (None, None, Some(a), Some(b)) => (Frame::Local, a, b, "x_m", "y_m"),
        _ => {
            return Err(bad(
                "",
                "a grid needs axes lat and lon, or x_m and y_m".into(),
            ));
        }
    };
    let depth_axis = g.depth_m.clone().unwrap_or_default();
    let mut axes = vec![(n0, &a0), (n1, &a1)];
    if g.depth_m.is_some() {
        axes.push(("depth_m", &depth_axis));
    }
    for (name, ax) in axes {
        let (lo, hi) = match name {
            "lat" => (-90.0, 90.0),
            "lon" => (-180.0, 360.0),
            "depth_m" => (0.0, 12_000.0),
            _ => (-MAX_LOCAL_M, MAX_LOCAL_M),
        };
        if ax.is_empty() {
            return Err(bad(name, "axis is empty".into()));
        }
        if let Some(i) = ax
            .iter()
            .position(|v| !(v.is_finite() && *v >= lo && *v <= hi))
        {
            return Err(bad(
                &format!("{name}[{i}]"),
                format!("{} is outside [{lo}, {hi}]", ax[i]),
            ));
        }
        if let Some(i) = ax.windows(2).position(|w| w[1] <= w[0]) {
            return Err(bad(
                &format!("{name}[{}]", i + 1),
                "axis must increase strictly".into(),
            ));
        }
    }
    let depths = g.depth_m.clone().unwrap_or_else(|| vec![0.0]);
    let read = |name: &str, v: &serde_json::Value| -> Result<Vec<Vec<Vec<f64>>>, IoError> {
        // Normalise to [k][i][j].
        let layers: Vec<&serde_json::Value> = if g.depth_m.is_some() {
            v.as_array()
                .ok_or_else(|| bad(name, "must be an array over depth_m".into()))?
                .iter()
                .collect()
        } else {
            vec![v]
        };
        if layers.len() != depths.len() {
            return Err(bad(
                name,
                format!(
                    "has {} depth layers, depth_m has {}",
                    layers.len(),
                    depths.len()
                ),
            ));
        }
        let mut out = Vec::new();
        for (k, layer) in layers.iter().enumerate() {
            let pk = if g.depth_m.is_some() {
                format!("{name}[{k}]")
            } else {
                name.to_string()
            };
            let rows = layer
                .as_array()
                .ok_or_else(|| bad(&pk, format!("must be an array over {n0}")))?;
            if rows.len() != a0.len() {
                return Err(bad(
                    &pk,
                    format!("has {} rows, {n0} has {}", rows.len(), a0.len()),
                ));
            }
            let mut lay = Vec::new();
            for (i, r) in rows.iter().enumerate() {
                let pi = format!("{pk}[{i}]");
                let cols = r
                    .as_array()
                    .ok_or_else(|| bad(&pi, format!("must be an array over {n1}")))?;
                if cols.len() != a1.len() {
                    return Err(bad(
                        &pi,
                        format!("has {} values, {n1} has {}", cols.len(), a1.len()),
                    ));
                }
                let mut row = Vec::new();
                for (j, c) in cols.iter().enumerate() {
                    match c.as_f64() {
                        Some(x) if x.is_finite() && x.abs() <= MAX_CURRENT_MPS => row.push(x),
                        // No water at this node (land), checked per node below.
                        _ if c.is_null() => row.push(f64::NAN),
                        _ => {
                            return Err(bad(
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
            out.push(lay);
        }
        Ok(out)
    };
    let north = read("north_mps", &g.north_mps)?;
    let east = read("east_mps", &g.east_mps)?;
    let mut nodes = Vec::with_capacity(a0.len() * a1.len());
    let mut land = Vec::with_capacity(a0.len() * a1.len());
    for i in 0..a0.len() {
        for j in 0..a1.len() {
            let mut n: Vec<f64> = north.iter().map(|l| l[i][j]).collect();
            let mut e: Vec<f64> = east.iter().map(|l| l[i][j]).collect();
            let dry = n.iter().chain(&e).filter(|v| v.is_nan()).count();
            if dry > 0 && dry < n.len() + e.len() {
                let at = if g.depth_m.is_some() {
                    format!("north_mps[..][{i}][{j}]")
                } else {
                    format!("north_mps[{i}][{j}]")
                };
                return Err(bad(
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
                DepthProfile::new(depths.clone(), n, e, "grid").map_err(|err| {
                    let crate::current::CurrentError::Invalid { path, message } = err;
                    let p = path.strip_prefix("grid.").unwrap_or(&path);
                    bad(p, message)
                })?,
            );
        }
    }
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

//! `currents`: the depth-averaged current a glider diving to one depth
//! would see over a mission's box at one moment, as CSV rows and a map
//! (the first look at a forecast).

use std::fmt::Write as _;
use std::path::Path;

use super::{AppError, LoadedMission};
use crate::current::{LocalCurrent, Probe, Water};
use crate::io::netcdf::{format_rfc3339, parse_rfc3339};
use crate::plan::Position;
use crate::plan::geometry::interpolate;
use crate::render::current_map::{DacMap, MapCell, dac_map_bytes};

/// What to show, beside the mission.
#[derive(Debug, Clone, Default)]
pub struct CurrentsRequest {
    /// Dive depth the current is averaged over, m (default: the mission's
    /// deepest allowed dive).
    pub depth_m: Option<f64>,
    /// The moment, RFC 3339 (default: the mission's start, else the
    /// field's first time).
    pub time: Option<String>,
}

impl CurrentsRequest {
    /// The dive depth for mission `m`, m: the request's, else the
    /// mission's deepest allowed dive; refused outside (0, 12000] m.
    pub fn depth_for(&self, m: &LoadedMission) -> Result<f64, AppError> {
        let depth_m = self.depth_m.unwrap_or(m.mission.bounds.depth_m.1);
        if !(depth_m.is_finite() && depth_m > 0.0 && depth_m <= 12_000.0) {
            return Err(AppError::Argument {
                flag: "--depth".into(),
                message: format!("{depth_m}: must be a depth in (0, 12000] m"),
            });
        }
        Ok(depth_m)
    }
}

/// The current over a mission's box at one moment.
pub struct Currents {
    nodes: Vec<Node>,
    axes: (Vec<f64>, Vec<f64>),
    /// The moment shown, s since 1970 UTC (0 for a field with no clock).
    pub time_s: f64,
    /// Whether `time_s` is a clock time.
    pub clock: bool,
    /// The dive depth averaged over, m.
    pub depth_m: f64,
    /// Whether the frame is lat/lon (else x_m/y_m).
    pub geographic: bool,
}

/// Samples the mission's water at the field's own grid nodes (a 25 x 25
/// lattice over the route's box for fields that are not gridded).
pub fn currents(m: &LoadedMission, req: &CurrentsRequest) -> Result<Currents, AppError> {
    currents_at_nodes_of(m, m, req)
}

/// [`currents`] of `m`'s water at the nodes `nodes_of`'s water would be
/// sampled at (a corrected field at the raw forecast's nodes).
pub fn currents_at_nodes_of(
    m: &LoadedMission,
    nodes_of: &LoadedMission,
    req: &CurrentsRequest,
) -> Result<Currents, AppError> {
    let depth_m = req.depth_for(m)?;
    let (time_s, clock) = moment(req.time.as_deref(), m)?;
    let (ax0, ax1) = lattice(nodes_of);
    let nodes: Vec<Node> = ax0
        .iter()
        .flat_map(|&a0| ax1.iter().map(move |&a1| (a0, a1)))
        .map(|(a0, a1)| sample(m, a0, a1, depth_m, time_s))
        .collect();
    Ok(Currents {
        nodes,
        axes: (ax0, ax1),
        time_s,
        clock,
        depth_m,
        geographic: matches!(m.mission.legs[0].start, Position::LatLon { .. }),
    })
}

impl Currents {
    /// The lattice's axes (a0 values, a1 values), row-major as the nodes.
    pub(crate) fn axes(&self) -> (&[f64], &[f64]) {
        (&self.axes.0, &self.axes.1)
    }

    /// The sampled points in map order: (a0, a1, land).
    pub(crate) fn nodes(&self) -> impl Iterator<Item = (f64, f64, bool)> + '_ {
        self.nodes.iter().map(|n| (n.a0, n.a1, n.cell.land))
    }

    /// The moment as RFC 3339, empty without a clock.
    pub(crate) fn time_text(&self) -> String {
        if self.clock {
            format_rfc3339(self.time_s)
        } else {
            String::new()
        }
    }

    /// CSV: `lat,lon,time,dac_east_mps,dac_north_mps,dac_speed_mps,water_depth_m`
    /// (`x_m,y_m,...` in local frames); land rows have water depth 0, an
    /// unknown floor is empty.
    pub fn csv(&self) -> String {
        csv_text(&self.nodes, self.geographic, &self.time_text())
    }

    /// The map, drawn as `path`'s extension says: true aspect, arrows,
    /// speed colour, land grey, the route and its named waypoints.
    pub fn map(&self, m: &LoadedMission, path: &Path) -> Result<Vec<u8>, AppError> {
        Ok(dac_map_bytes(&self.dac_map(m), path)?)
    }

    /// Each node's DAC, (east, north) m/s, row-major like the map's cells.
    pub fn dac_cells(&self) -> Vec<Option<(f64, f64)>> {
        self.nodes.iter().map(|n| n.cell.dac_mps).collect()
    }

    /// The map's content (see [`Currents::map`]).
    pub fn dac_map(&self, m: &LoadedMission) -> DacMap {
        let (ax0, ax1) = &self.axes;
        let (xs, ys): (Vec<f64>, Vec<f64>) = if self.geographic {
            (ax1.clone(), ax0.clone())
        } else {
            (
                ax1.iter().map(|v| v / 1e3).collect(),
                ax0.iter().map(|v| v / 1e3).collect(),
            )
        };
        let route = route_points(m, xs[0], self.geographic);
        let mut waypoints = vec![(route[0].0, route[0].1, m.mission.waypoint_names[0].clone())];
        for (k, name) in m.mission.waypoint_names.iter().enumerate().skip(1) {
            let p = route[33 * k - 1];
            waypoints.push((p.0, p.1, name.clone()));
        }
        let at = if self.clock {
            format!(" at {}", self.time_text())
        } else {
            String::new()
        };
        let depth_m = self.depth_m;
        DacMap {
            title: format!(
                "{}: depth-averaged current 0-{depth_m:.0} m{at}",
                m.mission.name
            ),
            geographic: self.geographic,
            xs,
            ys,
            cells: self.nodes.iter().map(|n| n.cell).collect(),
            route,
            waypoints,
            bar_label: format!("DAC speed 0-{depth_m:.0} m, m/s"),
        }
    }

    /// The field's last time, s since 1970 UTC, when the moment shown is
    /// past it (the last step is then shown).
    pub fn past_last_time_s(&self, m: &LoadedMission) -> Option<f64> {
        m.mission
            .ocean
            .field
            .time_range_s()
            .map(|(_, t1)| t1)
            .filter(|t1| self.time_s > *t1)
    }
}

/// One node of the box: position in the frame, and what is there.
struct Node {
    a0: f64,
    a1: f64,
    cell: MapCell,
    water_m: Option<f64>,
}

/// The nodes the map and CSV show: the grid's own nodes, or a 25 x 25
/// lattice over the route's box for fields that are not gridded.
fn lattice(m: &LoadedMission) -> (Vec<f64>, Vec<f64>) {
    if let Some(g) = m.mission.ocean.field.grid() {
        return (g.axis0.clone(), g.axis1.clone());
    }
    let pts: Vec<(f64, f64)> = m
        .mission
        .legs
        .iter()
        .flat_map(|l| [l.start.coords(), l.end.coords()])
        .collect();
    let r = |f: fn(&(f64, f64)) -> f64| {
        let lo = pts.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.1 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let axis = |(lo, hi): (f64, f64)| -> Vec<f64> {
        (0..25).map(|k| lo + (hi - lo) * k as f64 / 24.0).collect()
    };
    (axis(r(|p| p.0)), axis(r(|p| p.1)))
}

/// What is at (`a0`, `a1`): the depth-averaged current to `depth_m` (or
/// the clearance above a shallower floor) at `time_s`, land, the water depth.
fn sample(m: &LoadedMission, a0: f64, a1: f64, depth_m: f64, time_s: f64) -> Node {
    let floor = m
        .mission
        .ocean
        .floor
        .as_ref()
        .and_then(|f| f.water_at(a0, a1));
    let local: Option<LocalCurrent> = match m.mission.ocean.field.probe(a0, a1) {
        Probe::Water(l) => Some(l),
        Probe::Coast(l) if matches!(floor, Some(Water::Depth(_))) => Some(l),
        Probe::Outside => {
            return Node {
                a0,
                a1,
                cell: MapCell {
                    dac_mps: None,
                    land: false,
                },
                water_m: None,
            };
        }
        _ => None,
    };
    let (land, water_m) = match (local.is_none(), floor) {
        (true, _) | (_, Some(Water::Land)) => (true, Some(0.0)),
        (_, Some(Water::Depth(d))) => (false, d.is_finite().then_some(d)),
        _ => (false, None),
    };
    let dac_mps = local.filter(|_| !land).map(|l| {
        let cap = water_m.map_or(depth_m, |w| {
            depth_m.min(w - m.mission.ocean.altitude_m).max(0.0)
        });
        let c = l.dac_at(cap, time_s);
        (c.east_mps, c.north_mps)
    });
    Node {
        a0,
        a1,
        cell: MapCell { dac_mps, land },
        water_m,
    }
}

/// The moment to show, s since 1970 UTC, and whether it is a clock time.
fn moment(time: Option<&str>, m: &LoadedMission) -> Result<(f64, bool), AppError> {
    let t = match time {
        Some(t) => Some(parse_rfc3339(t).map_err(|e| AppError::Unreadable {
            flag: "--time".into(),
            message: e.to_string(),
        })?),
        None => m.mission.start_s,
    };
    let range = m.mission.ocean.field.time_range_s();
    if let (Some(t), Some((t0, t1))) = (t, range)
        && t < t0
    {
        return Err(AppError::Argument {
            flag: "--time".into(),
            message: format!(
                "{} is before the current's first time {} (it covers {} to {})",
                format_rfc3339(t),
                format_rfc3339(t0),
                format_rfc3339(t0),
                format_rfc3339(t1)
            ),
        });
    }
    Ok(match (t, range) {
        (Some(t), _) => (t, true),
        (None, Some((t0, _))) => (t0, true),
        (None, None) => (0.0, false),
    })
}

/// A coordinate to 6 decimals (a micro-degree, 1 um), trailing zeros cut:
/// the file's float32 axes print as written.
pub(crate) fn coord(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// The CSV rows of the nodes with water or land.
fn csv_text(nodes: &[Node], geographic: bool, time: &str) -> String {
    let mut csv = String::from(if geographic {
        "lat,lon,time,dac_east_mps,dac_north_mps,dac_speed_mps,water_depth_m\n"
    } else {
        "x_m,y_m,time,dac_east_mps,dac_north_mps,dac_speed_mps,water_depth_m\n"
    });
    for n in nodes
        .iter()
        .filter(|n| n.cell.land || n.cell.dac_mps.is_some())
    {
        let (e, nn, s) = match n.cell.dac_mps {
            Some((e, nn)) => (
                format!("{e:.5}"),
                format!("{nn:.5}"),
                format!("{:.5}", e.hypot(nn)),
            ),
            None => Default::default(),
        };
        let w = n.water_m.map(|w| format!("{w:.1}")).unwrap_or_default();
        let _ = writeln!(
            csv,
            "{},{},{time},{e},{nn},{s},{w}",
            coord(n.a0),
            coord(n.a1)
        );
    }
    csv
}

/// The route as map points (lon unrolled onto the map's x range; local km).
fn route_points(m: &LoadedMission, x0: f64, geographic: bool) -> Vec<(f64, f64)> {
    let to_xy = |p: &Position| {
        let (a0, a1) = p.coords();
        if geographic {
            (x0 + (a1 - x0).rem_euclid(360.0), a0)
        } else {
            (a1 / 1e3, a0 / 1e3)
        }
    };
    let mut out = Vec::new();
    for l in &m.mission.legs {
        for k in 0..=32 {
            out.push(to_xy(&interpolate(&l.start, &l.end, f64::from(k) / 32.0)));
        }
    }
    // A point exactly on the wrap can land a turn away: keep it continuous.
    for k in 1..out.len() {
        if geographic {
            let d = out[k].0 - out[k - 1].0;
            out[k].0 -= 360.0 * (d / 360.0).round();
        }
    }
    out
}

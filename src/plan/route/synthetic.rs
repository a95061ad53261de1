//! Synthetic current fields with known answers, in a local frame (x_m
//! north, y_m east), for tests, benches and the comparisons in
//! docs/routing.md: a route from (0, 0) to (0, `length_m`) due east
//! across a jet, around an eddy, along a counter-current at depth, around
//! a sea mount, and an eddy that drifts in time. Each is sampled on a
//! 2 km grid ([`SPACING_M`]) reaching 40 km past the route, as a mission's
//! JSON grid would hold it.

use super::field::OceanView;
use crate::current::{CurrentField, CurrentGrid, DepthProfile, FieldSeries, Frame, SeaFloor};

/// The current at (x_m, y_m) as a profile: (depths, north, east), m and m/s.
type Profile = (Vec<f64>, Vec<f64>, Vec<f64>);

/// A synthetic ocean: a gridded current field (a series of grids for one
/// that changes in time) and, for some, a sea floor; the same types a
/// mission's JSON grid gives.
pub struct Synthetic {
    /// What the field is, for reports.
    pub name: String,
    /// The current field.
    pub field: CurrentField,
    /// The sea floor, if any.
    pub floor: Option<SeaFloor>,
}

impl Synthetic {
    /// The ocean the router and the legs see (20 m clearance).
    pub fn ocean(&self) -> OceanView<'_> {
        OceanView {
            field: &self.field,
            floor: self.floor.as_ref(),
            altitude_m: 20.0,
        }
    }
}

/// Grid spacing of the synthetic fields, m.
pub const SPACING_M: f64 = 2_000.0;
/// How far the synthetic fields reach past the route's ends and sides, m.
pub const MARGIN_M: f64 = 40_000.0;

fn axes(length_m: f64) -> (Vec<f64>, Vec<f64>) {
    let n0 = (2.0 * MARGIN_M / SPACING_M) as usize;
    let n1 = ((length_m + 2.0 * MARGIN_M) / SPACING_M).ceil() as usize;
    (
        (0..=n0).map(|i| -MARGIN_M + i as f64 * SPACING_M).collect(),
        (0..=n1).map(|j| -MARGIN_M + j as f64 * SPACING_M).collect(),
    )
}

/// A grid sampled from a profile function of (x_m, y_m).
fn sample(length_m: f64, f: &dyn Fn(f64, f64) -> Profile) -> CurrentField {
    let (axis0, axis1) = axes(length_m);
    let mut nodes = Vec::with_capacity(axis0.len() * axis1.len());
    for &x in &axis0 {
        for &y in &axis1 {
            let (d, n, e) = f(x, y);
            nodes.push(
                DepthProfile::new(d, n, e, "synthetic").expect("synthetic profiles are valid"),
            );
        }
    }
    CurrentField::Grid(CurrentGrid {
        frame: Frame::Local,
        axis0,
        axis1,
        nodes,
        land: Vec::new(),
    })
}

fn flat(north_mps: f64, east_mps: f64) -> Profile {
    (vec![0.0], vec![north_mps], vec![east_mps])
}

/// The same current everywhere.
pub fn uniform_field(length_m: f64, north_mps: f64, east_mps: f64) -> Synthetic {
    Synthetic {
        name: format!("uniform current {north_mps} m/s north, {east_mps} m/s east"),
        field: sample(length_m, &|_, _| flat(north_mps, east_mps)),
        floor: None,
    }
}

/// A northward jet across the route, `speed_mps` at its axis (y = half
/// the route), wide (10 km half-width) near the route and narrow (3 km)
/// 15 km north of it, the same at every depth.
pub fn jet_across(length_m: f64, speed_mps: f64) -> Synthetic {
    let mid = 0.5 * length_m;
    Synthetic {
        name: format!("{speed_mps} m/s northward jet across the route, narrow 15 km north"),
        field: sample(length_m, &|x, y| {
            let w = 10_000.0 - 7_000.0 * (-((x - 15_000.0) / 8_000.0).powi(2)).exp();
            flat(speed_mps * (-((y - mid) / w).powi(2)).exp(), 0.0)
        }),
        floor: None,
    }
}

/// The eddy's current at (dn, de) from its centre: counter-clockwise,
/// strongest `speed_mps` at 12 km radius (v = V s exp((1 - s^2) / 2)).
fn eddy_at(dn: f64, de: f64, speed_mps: f64) -> (f64, f64) {
    let r = 12_000.0;
    let k = speed_mps / r * (0.5 * (1.0 - (dn * dn + de * de) / (r * r))).exp();
    (k * de, -k * dn)
}

/// A counter-clockwise eddy centred `north_m` north of the route's
/// midpoint, the same at every depth.
pub fn eddy(length_m: f64, speed_mps: f64, north_m: f64) -> Synthetic {
    let mid = 0.5 * length_m;
    Synthetic {
        name: format!(
            "{speed_mps} m/s eddy centred {} km north of the route's middle",
            north_m / 1e3
        ),
        field: sample(length_m, &|x, y| {
            let (n, e) = eddy_at(x - north_m, y - mid, speed_mps);
            flat(n, e)
        }),
        floor: None,
    }
}

/// A 0.12 m/s head current in the top 150 m everywhere, and below 400 m a
/// 0.25 m/s eastward (favourable) counter-current only in a band 8-20 km
/// north of the route.
pub fn deep_counter_current(length_m: f64) -> Synthetic {
    deep_counter_current_with(length_m, 0.25)
}

/// As [`deep_counter_current`] with the band's deep eastward current
/// `deep_mps` (negative: a weaker head current).
pub fn deep_counter_current_with(length_m: f64, deep_mps: f64) -> Synthetic {
    Synthetic {
        name: format!(
            "0.12 m/s head current in the top 150 m, {deep_mps} m/s east below 400 m in a band 8-20 km north"
        ),
        field: sample(length_m, &|x, _| {
            let band = (-((x - 14_000.0) / 6_000.0).powi(8)).exp();
            let deep = -0.12 + band * (deep_mps + 0.12);
            (
                vec![0.0, 150.0, 400.0, 1000.0],
                vec![0.0; 4],
                vec![-0.12, -0.12, deep, deep],
            )
        }),
        floor: None,
    }
}

/// A sea mount on the route's midpoint rising from 2000 m to 40 m (a wall
/// at its top), under a 0.2 m/s head current in the top 200 m with still
/// water below 300 m: deep dives average the head current away, shallow
/// dives over the mount feel all of it.
pub fn sea_mount(length_m: f64) -> Synthetic {
    let mid = 0.5 * length_m;
    let (axis0, axis1) = axes(length_m);
    let mut depth = Vec::with_capacity(axis0.len() * axis1.len());
    for &x in &axis0 {
        for &y in &axis1 {
            let r2 = (x * x + (y - mid).powi(2)) / (9_000.0f64).powi(2);
            depth.push(2000.0 - 1960.0 * (-r2).exp());
        }
    }
    Synthetic {
        name:
            "sea mount (2000 m to 40 m) on the route's middle under a 0.2 m/s surface head current"
                .into(),
        field: sample(length_m, &|_, _| {
            (vec![0.0, 200.0, 300.0], vec![0.0; 3], vec![-0.2, -0.2, 0.0])
        }),
        floor: Some(
            SeaFloor::new(Frame::Local, axis0, axis1, depth, "synthetic").expect("valid floor"),
        ),
    }
}

/// The eddy of [`eddy`] starting `north_m` north of the route's midpoint
/// and drifting north at `drift_mps`, one grid every 6 h over `days`.
pub fn drifting_eddy(
    length_m: f64,
    speed_mps: f64,
    north_m: f64,
    drift_mps: f64,
    days: f64,
) -> Synthetic {
    let mid = 0.5 * length_m;
    let steps = (days * 4.0).ceil() as usize;
    let times: Vec<f64> = (0..=steps).map(|k| k as f64 * 21_600.0).collect();
    let grids = times
        .iter()
        .map(|&t| {
            sample(length_m, &|x, y| {
                let (n, e) = eddy_at(x - north_m - drift_mps * t, y - mid, speed_mps);
                flat(n, e)
            })
        })
        .collect();
    Synthetic {
        name: format!(
            "{speed_mps} m/s eddy starting {} km north of the route's middle, drifting north at {drift_mps} m/s",
            north_m / 1e3
        ),
        field: CurrentField::Series(
            FieldSeries::new(times, grids, "synthetic").expect("valid series"),
        ),
        floor: None,
    }
}

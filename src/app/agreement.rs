//! `currents --agreement`: where an ensemble's members agree, over the
//! mission's box at one moment: per point the members' weighted mean
//! depth-averaged current, the spread of their speeds and directions and
//! the weight of the members that agree with the mean
//! ([`crate::current::agreement`] says how each is defined), as CSV or
//! GeoJSON and as a map shaded by agreement with the mean's arrows.

use std::fmt::Write as _;
use std::path::Path;

use serde_json::{Value, json};

use super::currents::{Currents, CurrentsRequest, coord, currents};
use super::{AppError, LoadedMission};
use crate::current::Ensemble;
use crate::current::agreement::{AgreeWithin, Agreement, agreement_at};
use crate::plan::Position;
use crate::render::agreement_map::{AgreementMap, agreement_map_bytes};
use crate::render::map::AgreementShade;

/// What to show: the moment and dive depth (as `currents`), and how close
/// a member must come to the mean to agree.
#[derive(Debug, Clone, Default)]
pub struct AgreementRequest {
    /// Dive depth, moment (as [`CurrentsRequest`]).
    pub at: CurrentsRequest,
    /// The agreement tolerance.
    pub within: AgreeWithin,
}

/// The members' agreement at the points of the mission's box.
pub struct AgreementField {
    /// The points, the moment, the depth and land (of the mean field).
    base: Currents,
    /// Per point (row-major like the map), `None` on land or outside.
    stats: Vec<Option<Agreement>>,
    /// The tolerance used.
    pub within: AgreeWithin,
    /// How many members the ensemble has.
    pub members: usize,
}

/// The ensemble a mission's current is, or an error saying one is needed.
pub fn ensemble_of(m: &LoadedMission) -> Result<&Ensemble, AppError> {
    m.ensemble.as_ref().map(|e| &e.members).ok_or_else(|| AppError::Argument {
        flag: "--agreement".into(),
        message: "needs an ensemble: the mission's current is one source (give a NetCDF file with a member dimension, or a list of members in current.ensemble)".into(),
    })
}

/// The shading `optimize --agreement` and `route --agreement` put under
/// their maps: the members' agreement at the mission's start for its
/// deepest dive, at the default tolerance (as `currents --agreement`).
pub fn plan_shade(m: &LoadedMission) -> Result<AgreementShade, AppError> {
    Ok(agreement(m, &AgreementRequest::default())?.shade())
}

/// Checks a tolerance: `abs_mps` in [0, 5] m/s, `rel` in [0, 10], not both 0.
fn check_within(w: &AgreeWithin) -> Result<(), AppError> {
    let bad = |flag: &str, message: String| AppError::Argument {
        flag: flag.into(),
        message,
    };
    if !(w.abs_mps.is_finite() && (0.0..=5.0).contains(&w.abs_mps)) {
        return Err(bad(
            "--agree-mps",
            format!("{}: must be in [0, 5] m/s", w.abs_mps),
        ));
    }
    if !(w.rel.is_finite() && (0.0..=10.0).contains(&w.rel)) {
        return Err(bad("--agree-rel", format!("{}: must be in [0, 10]", w.rel)));
    }
    if w.abs_mps == 0.0 && w.rel == 0.0 {
        return Err(bad(
            "--agree-mps",
            "0 with --agree-rel 0: no member could agree".into(),
        ));
    }
    Ok(())
}

/// The members' agreement at the points `currents` samples (the first
/// gridded member's nodes, or a 25 x 25 lattice over the route's box).
pub fn agreement(m: &LoadedMission, req: &AgreementRequest) -> Result<AgreementField, AppError> {
    let e = ensemble_of(m)?;
    check_within(&req.within)?;
    let base = currents(m, &req.at)?;
    let stats = base
        .nodes()
        .map(|(a0, a1, land)| {
            if land {
                None
            } else {
                agreement_at(e, (a0, a1), base.depth_m, base.time_s, &req.within)
            }
        })
        .collect();
    Ok(AgreementField {
        base,
        stats,
        within: req.within,
        members: e.len(),
    })
}

impl AgreementField {
    /// The per-point statistics, row-major like the map's cells.
    pub fn stats(&self) -> &[Option<Agreement>] {
        &self.stats
    }

    /// The sampled points as (a0, a1) in the frame (lat, lon or x_m, y_m).
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.base.nodes().map(|(a0, a1, _)| (a0, a1)).collect()
    }

    /// The dive depth averaged over, m.
    pub fn depth_m(&self) -> f64 {
        self.base.depth_m
    }

    /// CSV: `lat,lon,time,mean_east_mps,mean_north_mps,mean_speed_mps,
    /// speed_spread_mps,direction_spread,direction_spread_deg,
    /// agree_fraction,members` (`x_m,y_m,...` in local frames), one row per
    /// point with water.
    pub fn csv(&self) -> String {
        let mut csv = String::from(if self.base.geographic {
            "lat,lon"
        } else {
            "x_m,y_m"
        });
        csv.push_str(",time,mean_east_mps,mean_north_mps,mean_speed_mps,speed_spread_mps,direction_spread,direction_spread_deg,agree_fraction,members\n");
        let time = self.base.time_text();
        for ((a0, a1), s) in self.points().into_iter().zip(&self.stats) {
            let Some(s) = s else { continue };
            let _ = writeln!(
                csv,
                "{},{},{time},{:.5},{:.5},{:.5},{:.5},{:.5},{:.2},{:.4},{}",
                coord(a0),
                coord(a1),
                s.mean.east_mps,
                s.mean.north_mps,
                s.mean.east_mps.hypot(s.mean.north_mps),
                s.speed_spread_mps,
                s.direction_spread,
                s.direction_spread_deg,
                s.agree_fraction,
                s.members
            );
        }
        csv
    }

    /// GeoJSON: a FeatureCollection of points (lon, lat) with the CSV's
    /// values as properties; only for lat/lon missions.
    pub fn geojson(&self) -> Result<String, AppError> {
        if !self.base.geographic {
            return Err(AppError::Argument {
                flag: "--output".into(),
                message: "GeoJSON needs lat/lon waypoints: write .csv for an x_m/y_m mission"
                    .into(),
            });
        }
        let r = |v: f64, k: f64| (v * k).round() / k;
        let time = self.base.time_text();
        let features: Vec<Value> = self
            .points()
            .into_iter()
            .zip(&self.stats)
            .filter_map(|((lat, lon), s)| {
                let s = s.as_ref()?;
                Some(json!({
                    "type": "Feature",
                    "geometry": {"type": "Point", "coordinates": [r(lon, 1e6), r(lat, 1e6)]},
                    "properties": {
                        "time": time,
                        "mean_east_mps": r(s.mean.east_mps, 1e5),
                        "mean_north_mps": r(s.mean.north_mps, 1e5),
                        "mean_speed_mps": r(s.mean.east_mps.hypot(s.mean.north_mps), 1e5),
                        "speed_spread_mps": r(s.speed_spread_mps, 1e5),
                        "direction_spread": r(s.direction_spread, 1e5),
                        "direction_spread_deg": r(s.direction_spread_deg, 1e2),
                        "agree_fraction": r(s.agree_fraction, 1e4),
                        "members": s.members,
                    }
                }))
            })
            .collect();
        let doc = json!({
            "type": "FeatureCollection",
            "properties": {
                "depth_m": self.base.depth_m,
                "agree_within_mps": self.within.abs_mps,
                "agree_within_rel": self.within.rel,
                "members": self.members,
            },
            "features": features,
        });
        Ok(serde_json::to_string_pretty(&doc).expect("JSON values") + "\n")
    }

    /// The map's content: the mean field's map (route, land, the mean's
    /// arrows) shaded by the agreement fraction.
    pub fn map_content(&self, m: &LoadedMission) -> AgreementMap {
        let mut dac = self.base.dac_map(m);
        for (cell, s) in dac.cells.iter_mut().zip(&self.stats) {
            cell.dac_mps = s.map(|s| (s.mean.east_mps, s.mean.north_mps));
        }
        let w = &self.within;
        dac.title = format!(
            "{}: where {} members agree, DAC 0-{:.0} m{}",
            m.mission.name,
            self.members,
            self.base.depth_m,
            if self.base.clock {
                format!(" at {}", self.base.time_text())
            } else {
                String::new()
            }
        );
        dac.bar_label = format!(
            "members within max({} m/s, {} x |mean|) of the mean",
            w.abs_mps, w.rel
        );
        AgreementMap {
            fraction: self
                .stats
                .iter()
                .map(|s| s.map(|s| s.agree_fraction))
                .collect(),
            dac,
        }
    }

    /// The agreement as a shading under a route map
    /// ([`crate::render::map::PlanMap::with_agreement`]): a cell per point
    /// with water, the lattice's spacing wide.
    pub fn shade(&self) -> AgreementShade {
        let (ax0, ax1) = self.base.axes();
        let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 1.0 };
        let cells = self
            .points()
            .into_iter()
            .zip(&self.stats)
            .filter_map(|((a0, a1), s)| {
                let p = if self.base.geographic {
                    Position::LatLon {
                        lat_deg: a0,
                        lon_deg: a1,
                    }
                } else {
                    Position::Local { x_m: a0, y_m: a1 }
                };
                Some((p, s.as_ref()?.agree_fraction))
            })
            .collect();
        AgreementShade {
            cells,
            cell: (step(ax0), step(ax1)),
            members: self.members,
            tolerance: format!(
                "max({} m/s, {} |mean|)",
                self.within.abs_mps, self.within.rel
            ),
        }
    }

    /// The map, drawn as `path`'s extension says (.png or .svg).
    pub fn map(&self, m: &LoadedMission, path: &Path) -> Result<Vec<u8>, AppError> {
        Ok(agreement_map_bytes(&self.map_content(m), path)?)
    }
}

//! A mission's water read as its spec says, over the area the planner
//! asks for: the current (still, uniform, a profile, a JSON grid or CF
//! NetCDF forecasts) and the sea floor (the forecast's own, or a
//! bathymetry file's).

use std::path::{Path, PathBuf};

use super::spec::MissionSpec;
use super::{BathymetrySpec, CurrentSpec, NetcdfSpec, load_grid};
use crate::current::{Current, CurrentField, DepthProfile, Ensemble, Frame, Ocean, SeaFloor};
use crate::io::{IoError, netcdf};
use crate::plan::WaterArea;

/// A mission's water and where it came from.
#[derive(Debug, Clone)]
pub struct MissionWater {
    /// The field, the floor and the clearance; for an ensemble source,
    /// the members' weighted mean ([`Ensemble::mean_ocean`]).
    pub ocean: Ocean,
    /// The members, when the current is an ensemble (a list of sources or
    /// a NetCDF file with a member dimension); `None` for one source.
    pub ensemble: Option<Ensemble>,
    /// What the current (and bathymetry) were read from, for plan.json.
    pub source: serde_json::Value,
    /// What the readers say (assumed units, a start past the forecast).
    pub warnings: Vec<String>,
    /// The files read (a JSON grid, the NetCDF current files, the
    /// bathymetry), so that no output overwrites them.
    pub files: Vec<PathBuf>,
}

impl MissionSpec {
    /// Reads the mission's current and sea floor over `area` (NetCDF files
    /// read only there, and only over the mission's time window).
    pub fn read_water(&self, area: &WaterArea) -> Result<MissionWater, IoError> {
        let (mut water, mut members) = match &self.current {
            Some(CurrentSpec::Ensemble(e)) => {
                let (w, m) = self.read_ensemble(e, area)?;
                (w, Some(m))
            }
            c => (self.read_current(c.as_ref(), area)?, None),
        };
        if let Some(BathymetrySpec::Netcdf { path, variable }) = &self.bathymetry {
            let cx = self.cx();
            if !self.latlon() {
                return Err(cx.bad(
                    "bathymetry.netcdf",
                    "a bathymetry grid needs lat/lon waypoints".into(),
                ));
            }
            let req = netcdf::BathymetryRequest {
                path: &self.base.join(path),
                variable: variable.as_deref(),
                route: &area.track,
                around: &area.around,
            };
            water.files.push(self.base.join(path));
            let (f, src) = netcdf::read_bathymetry(&req)
                .map_err(|e| cx.bad("bathymetry.netcdf.path", e.to_string()))?;
            water.source["bathymetry"] = src;
            // A bathymetry file is every member's floor.
            for m in members.iter_mut().flatten() {
                m.2.floor = Some(f.clone());
            }
            // So do the members of a file with a member dimension.
            if let Some(e) = &water.ensemble {
                water.ensemble = Some(with_floor(e, &f));
            }
            water.ocean.floor = Some(f);
        }
        if let Some(members) = members {
            self.set_ensemble(&mut water, members)?;
        }
        Ok(water)
    }

    /// The current field, with the NetCDF file's own sea floor.
    pub(super) fn read_current(
        &self,
        current: Option<&CurrentSpec>,
        area: &WaterArea,
    ) -> Result<MissionWater, IoError> {
        let cx = self.cx();
        let mut water = MissionWater {
            ocean: Ocean {
                field: CurrentField::Uniform(Current::default()),
                floor: None,
                altitude_m: self.altitude_m,
            },
            source: serde_json::json!({ "kind": current_kind(current) }),
            ensemble: None,
            warnings: Vec::new(),
            files: Vec::new(),
        };
        water.ocean.field = match current {
            None => CurrentField::Uniform(Current::default()),
            Some(CurrentSpec::Uniform {
                north_mps,
                east_mps,
            }) => {
                if !(north_mps.is_finite() && east_mps.is_finite()) {
                    return Err(cx.bad(
                        "current.uniform",
                        "components must be finite numbers".into(),
                    ));
                }
                CurrentField::Uniform(Current {
                    north_mps: *north_mps,
                    east_mps: *east_mps,
                })
            }
            Some(CurrentSpec::Profile {
                depth_m,
                north_mps,
                east_mps,
            }) => CurrentField::Profile(
                DepthProfile::new(
                    depth_m.clone(),
                    north_mps.clone(),
                    east_mps.clone(),
                    "current.profile",
                )
                .map_err(|e| {
                    let crate::current::CurrentError::Invalid { path, message } = e;
                    cx.bad(&path, message)
                })?,
            ),
            Some(CurrentSpec::Grid { file: gf }) => {
                let gp = self.base.join(gf);
                if !gp.exists() {
                    return Err(cx.bad(
                        "current.grid.file",
                        format!("no such file {}", gp.display()),
                    ));
                }
                let g = load_grid(&gp)?;
                water.files.push(gp.clone());
                if (g.frame == Frame::LatLon) != self.latlon() {
                    return Err(cx.bad(
                        "current.grid.file",
                        format!(
                            "{} uses other axes than the waypoints (lat/lon vs x_m/y_m)",
                            gp.display()
                        ),
                    ));
                }
                CurrentField::Grid(g)
            }
            Some(CurrentSpec::Netcdf(spec)) => {
                if !self.latlon() {
                    return Err(cx.bad(
                        "current.netcdf",
                        "a NetCDF current needs lat/lon waypoints".into(),
                    ));
                }
                // Inputs before the read, so no output can replace them.
                let paths = spec.path.iter().chain(spec.paths.iter().flatten());
                water.files.extend(paths.map(|p| self.base.join(p)));
                let window = self.start_s.map(|t| (t, t + area.horizon_s));
                let r = read_netcdf_current(spec, &self.base, area, window, self.max_depth_m)
                    .map_err(|(p, e)| cx.bad(p, e))?;
                water.source = r.source;
                water.warnings.extend(r.warnings);
                let file = water.files[0].display().to_string();
                let members = netcdf_members(spec, &file, r.members, &r.floor, self.altitude_m)
                    .map_err(|m| cx.bad("current.netcdf.weights", m))?;
                water.ocean.floor = Some::<SeaFloor>(r.floor);
                match members {
                    None => r.field,
                    // The members of one file: the mean stands in the
                    // mission's field for everything that plans in one.
                    Some(e) => {
                        let mean = e.mean_ocean().field;
                        let weights: Vec<f64> = e.members().iter().map(|m| m.weight).collect();
                        water.source["weights"] = serde_json::json!(weights);
                        water.ensemble = Some(e);
                        mean
                    }
                }
            }
            Some(CurrentSpec::Ensemble(_)) => {
                return Err(cx.bad(
                    "current.ensemble",
                    "an ensemble's member cannot be an ensemble: list all the members in one"
                        .into(),
                ));
            }
        };
        Ok(water)
    }
}

/// The members of a file with a member dimension as an ensemble, each on
/// the file's floor, weighted as `spec.weights` says (equal without);
/// `None` for a file without one. `Err` names the weight at fault.
fn netcdf_members(
    spec: &NetcdfSpec,
    file: &str,
    members: Vec<(String, CurrentField)>,
    floor: &SeaFloor,
    altitude_m: f64,
) -> Result<Option<Ensemble>, String> {
    if members.is_empty() {
        return match spec.weights {
            Some(_) => Err(format!(
                "{file} has no member dimension (CF standard_name realization, or a dimension named member, realization, ensemble or number): weights are for a file of members"
            )),
            None => Ok(None),
        };
    }
    let weights = match &spec.weights {
        None => vec![1.0; members.len()],
        Some(w) if w.len() != members.len() => {
            return Err(format!(
                "{} weights for the {} members of {file}: give one per member, in file order",
                w.len(),
                members.len()
            ));
        }
        Some(w) => w.clone(),
    };
    for ((name, _), w) in members.iter().zip(&weights) {
        if !(w.is_finite() && *w > 0.0) {
            return Err(format!(
                "{file}: the weight of {name} must be a finite number > 0, got {w}"
            ));
        }
    }
    let members = members
        .into_iter()
        .zip(weights)
        .map(|((name, field), w)| {
            let ocean = Ocean {
                field,
                floor: Some(floor.clone()),
                altitude_m,
            };
            (name, w, ocean)
        })
        .collect();
    Ensemble::new(members)
        .map(Some)
        .map_err(|e| format!("{file}: {e}"))
}

/// The ensemble `e` with every member on the floor `floor`.
fn with_floor(e: &Ensemble, floor: &SeaFloor) -> Ensemble {
    let members = e
        .members()
        .iter()
        .map(|m| {
            let ocean = Ocean {
                floor: Some(floor.clone()),
                ..(*m.ocean).clone()
            };
            (m.name.clone(), m.weight, ocean)
        })
        .collect();
    // The members were an ensemble already: the same names and weights.
    Ensemble::new(members).expect("an ensemble stays one")
}

/// The name of a current's form, for plan.json's `current_source`.
fn current_kind(c: Option<&CurrentSpec>) -> &'static str {
    match c {
        None => "still",
        Some(CurrentSpec::Uniform { .. }) => "uniform",
        Some(CurrentSpec::Profile { .. }) => "profile",
        Some(CurrentSpec::Grid { .. }) => "grid",
        Some(CurrentSpec::Netcdf(_)) => "netcdf",
        Some(CurrentSpec::Ensemble(_)) => "ensemble",
    }
}

/// Reads a NetCDF current over `area`; `Err` is (mission field path, message).
fn read_netcdf_current(
    spec: &NetcdfSpec,
    base: &Path,
    area: &WaterArea,
    window_s: Option<(f64, f64)>,
    max_depth_m: f64,
) -> Result<netcdf::FieldRead, (&'static str, String)> {
    let paths: Vec<PathBuf> = match (&spec.path, &spec.paths) {
        (Some(p), None) => vec![base.join(p)],
        (None, Some(ps)) if !ps.is_empty() => ps.iter().map(|p| base.join(p)).collect(),
        _ => {
            return Err((
                "current.netcdf",
                "give either path (one file) or paths (a non-empty list of files)".into(),
            ));
        }
    };
    let req = netcdf::FieldRequest {
        paths: &paths,
        u: spec.u.as_deref(),
        v: spec.v.as_deref(),
        route: &area.track,
        around: &area.around,
        window_s,
        max_depth_m,
    };
    let key = if spec.path.is_some() {
        "current.netcdf.path"
    } else {
        "current.netcdf.paths"
    };
    netcdf::read_field(&req).map_err(|e| (key, e.to_string()))
}

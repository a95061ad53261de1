//! Seaglider: the `targets` file (waypoints the glider steers to) and one
//! `cmdfile` per leg with the parameters that realise the planned dive.
//!
//! A Seaglider is not commanded with a speed and an angle. It is given a
//! target depth `$D_TGT` (m) and a dive time `$T_DIVE` (min), from which it
//! takes its vertical speed w_d = 2 D_TGT / T_DIVE; it then flies the
//! shallowest glide (most ground per dive) whose buoyancy for w_d stays
//! within `$MAX_BUOY` (cc), no steeper than `$GLIDE_SLOPE` (deg). The SG561
//! logs show exactly that (`$MHEAD_RNG_PITCHd_Wd`: the glide it picked
//! needs 146 cc of the 150 allowed). So a planned (V_r, gamma, depth) maps
//! to D_TGT = depth, T_DIVE = the planned descent + ascent time, MAX_BUOY =
//! the planned buoyancy and GLIDE_SLOPE = the planned |gamma| rounded up
//! (a cap that does not bind); [`mapped_glide`] maps parameters back.

use super::{ExportError, ExportFile, ExportLeg, ExportPlan, ddmm_to_deg, deg_to_ddmm, route};
use crate::model::{Ecm, Phase};

/// The cmdfile parameters of one leg's dives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DiveParameters {
    /// `$D_TGT`: target depth, m.
    pub d_tgt_m: u32,
    /// `$T_DIVE`: time for the dive and climb, min.
    pub t_dive_min: u32,
    /// `$T_MISSION`: longest a dive may take before the glider gives up, min.
    pub t_mission_min: u32,
    /// `$GLIDE_SLOPE`: steepest glide, degrees.
    pub glide_slope_deg: u32,
    /// `$MAX_BUOY`: most buoyancy the VBD may use, cc.
    pub max_buoy_cc: u32,
}

impl DiveParameters {
    /// The parameters that fly a leg's planned dive (see the module docs).
    pub fn from_leg(leg: &ExportLeg) -> Self {
        let z = leg.depth_m;
        let [d, a] = leg.phases;
        let t_s = z / d.vertical_speed_mps + z / a.vertical_speed_mps;
        let t_dive = ((t_s / 60.0).round() as u32).max(1);
        Self {
            d_tgt_m: (z.round() as u32).max(1),
            t_dive_min: t_dive,
            // A quarter more, at least 10 minutes, as pilots allow.
            t_mission_min: t_dive + ((0.25 * t_dive as f64).ceil() as u32).max(10),
            glide_slope_deg: (d.gamma_abs_deg.max(a.gamma_abs_deg).ceil() as u32).min(89),
            max_buoy_cc: (d.oil_ml.abs().max(a.oil_ml.abs()).ceil() as u32).max(1),
        }
    }

    /// The vertical speed the glider aims for, w_d = 2 D_TGT / T_DIVE, m/s.
    pub fn vertical_speed_mps(&self) -> f64 {
        2.0 * self.d_tgt_m as f64 / (60.0 * self.t_dive_min as f64)
    }

    /// The cmdfile lines, ending with the `$GO` directive. `$HEADING,-1`
    /// steers to the targets file.
    pub fn cmdfile(&self) -> String {
        format!(
            "$D_TGT,{}\n$T_DIVE,{}\n$T_MISSION,{}\n$GLIDE_SLOPE,{}\n$MAX_BUOY,{}\n$HEADING,-1\n$GO\n",
            self.d_tgt_m,
            self.t_dive_min,
            self.t_mission_min,
            self.glide_slope_deg,
            self.max_buoy_cc
        )
    }

    /// The parameters from `$NAME,value` lines (a cmdfile or a dive's
    /// `.log`); `Err` names the first one missing or not a whole number.
    pub fn from_lines(text: &str) -> Result<Self, ExportError> {
        let params = parse_parameters(text);
        let get = |name: &str| -> Result<u32, ExportError> {
            let v = params.iter().find(|(_, n, _)| n == name).ok_or_else(|| {
                ExportError::MissingParameter {
                    name: name.to_string(),
                }
            })?;
            let x: f64 = v.2.parse().map_err(|_| ExportError::NotANumber {
                line: v.0,
                name: name.to_string(),
                value: v.2.clone(),
            })?;
            if !(x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x < 1e9) {
                return Err(ExportError::NotWhole {
                    line: v.0,
                    name: name.to_string(),
                    value: v.2.clone(),
                });
            }
            Ok(x as u32)
        };
        Ok(Self {
            d_tgt_m: get("D_TGT")?,
            t_dive_min: get("T_DIVE")?,
            t_mission_min: get("T_MISSION")?,
            glide_slope_deg: get("GLIDE_SLOPE")?,
            max_buoy_cc: get("MAX_BUOY")?,
        })
    }
}

/// `$NAME,value` lines as (line, NAME, value), in order.
pub fn parse_parameters(text: &str) -> Vec<(usize, String, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let rest = l.trim().strip_prefix('$')?;
            let (n, v) = rest.split_once(',').unwrap_or((rest, ""));
            Some((i + 1, n.to_string(), v.trim().to_string()))
        })
        .collect()
}

/// One line of a targets file.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Name.
    pub name: String,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Arrival radius, m.
    pub radius_m: f64,
    /// The target after this one.
    pub goto: String,
}

/// The targets file: the route's waypoints in order, each going to the
/// next, the last to itself (the glider holds there).
pub fn targets_text(plan: &ExportPlan) -> String {
    let wps = route(plan);
    let mut o = format!(
        "/ Targets for {} ({}), written by glider-plan from its plan\n/ NAME lat=DDMM.MMMM lon=DDDMM.MMMM radius=M goto=NEXT\n",
        plan.name, plan.vehicle
    );
    for (i, (name, lat, lon, r)) in wps.iter().enumerate() {
        let next = &wps[(i + 1).min(wps.len() - 1)].0;
        o.push_str(&format!(
            "{name} lat={} lon={} radius={:.0} goto={next}\n",
            deg_to_ddmm(*lat, 4),
            deg_to_ddmm(*lon, 4),
            r
        ));
    }
    o
}

/// Reads a targets file (`/` starts a comment line).
pub fn parse_targets(text: &str) -> Result<Vec<Target>, ExportError> {
    let mut out = Vec::new();
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('/') {
            continue;
        }
        let mut it = l.split_whitespace();
        let name = it.next().unwrap_or_default().to_string();
        let (mut lat, mut lon, mut radius, mut goto) = (None, None, None, None);
        for kv in it {
            let (k, v) = kv.split_once('=').ok_or_else(|| ExportError::NotKeyValue {
                line: i + 1,
                field: kv.to_string(),
            })?;
            match k {
                "lat" => lat = ddmm_to_deg(v),
                "lon" => lon = ddmm_to_deg(v),
                "radius" => radius = v.parse::<f64>().ok(),
                "goto" => goto = Some(v.to_string()),
                _ => {}
            }
        }
        match (lat, lon, radius, goto) {
            (Some(lat_deg), Some(lon_deg), Some(radius_m), Some(goto)) => out.push(Target {
                name,
                lat_deg,
                lon_deg,
                radius_m,
                goto,
            }),
            _ => {
                return Err(ExportError::IncompleteTarget { line: i + 1 });
            }
        }
    }
    Ok(out)
}

/// Name of leg `n`'s cmdfile.
pub fn cmdfile_name(n: usize) -> String {
    format!("cmdfile.leg{n:02}")
}

/// Every file of a Seaglider export, each read back and checked against
/// the plan; `Err` says what did not match (a bug, never the user's).
pub fn files(plan: &ExportPlan) -> Result<Vec<ExportFile>, ExportError> {
    let targets = targets_text(plan);
    let back = parse_targets(&targets)?;
    let wps = route(plan);
    if back.len() != wps.len() {
        return Err(ExportError::TargetCount {
            read: back.len(),
            wrote: wps.len(),
        });
    }
    for (i, (t, w)) in back.iter().zip(&wps).enumerate() {
        let next = &wps[(i + 1).min(wps.len() - 1)].0;
        // DDMM.MMMM holds a position to 1e-4 minute.
        let tol = 0.6e-4 / 60.0 + 1e-12;
        if t.name != w.0
            || (t.lat_deg - w.1).abs() > tol
            || (t.lon_deg - w.2).abs() > tol
            || (t.radius_m - w.3).abs() > 0.5
            || &t.goto != next
        {
            return Err(ExportError::TargetMismatch {
                name: w.0.clone(),
                found: format!("{t:?}"),
            });
        }
    }
    let mut out = vec![ExportFile {
        name: "targets".into(),
        text: targets,
    }];
    for leg in &plan.legs {
        let p = DiveParameters::from_leg(leg);
        let text = p.cmdfile();
        let name = cmdfile_name(leg.number);
        if DiveParameters::from_lines(&text)? != p || !text.trim_end().ends_with("$GO") {
            return Err(ExportError::NotReadBack { file: name });
        }
        out.push(ExportFile { name, text });
    }
    Ok(out)
}

/// The glide a Seaglider flies for its parameters, in a model's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MappedGlide {
    /// Speed through the water, m/s.
    pub speed_mps: f64,
    /// |gamma|, degrees.
    pub gamma_abs_deg: f64,
    /// Vertical speed, m/s.
    pub vertical_speed_mps: f64,
    /// Buoyancy used, cc.
    pub buoyancy_cc: f64,
}

/// The glide a Seaglider flies in one phase of a dive with parameters `p`,
/// by the rule of the module docs: at w_d, the shallowest |gamma| whose
/// buoyancy (the model's |m_b| / rho, at D_TGT for the descent, at the
/// surface for the climb) is within MAX_BUOY, capped at GLIDE_SLOPE (where
/// the cap binds, the speed MAX_BUOY gives at GLIDE_SLOPE). `None` when the
/// model has no steady glide there.
pub fn mapped_glide(ecm: &Ecm, p: &DiveParameters, phase: Phase) -> Option<MappedGlide> {
    let g = ecm.glide();
    let z = p.d_tgt_m as f64;
    let ballast_depth = if phase == Phase::Descent { z } else { 0.0 };
    let buoy = |v: f64, gamma: f64| -> Option<f64> {
        let s = g.phase(phase, v, gamma, ballast_depth, 0.0).steady?;
        Some((s.ballast_kg / s.density_kg_per_m3).abs() * 1e6)
    };
    let w = p.vertical_speed_mps();
    let cap = (p.glide_slope_deg as f64).to_radians();
    let max = p.max_buoy_cc as f64;
    let lo = g.min_gamma_rad(phase) + 1e-6;
    if !(cap > lo) {
        return None;
    }
    let at = |gamma: f64| buoy(w / gamma.sin(), gamma);
    let (gamma, v) = if at(cap)? > max {
        // Not even the steepest glide allowed makes w_d: MAX_BUOY at GLIDE_SLOPE.
        let (mut a, mut b) = (1e-3, w / cap.sin());
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if buoy(m, cap)? > max { b = m } else { a = m }
        }
        (cap, a)
    } else if at(lo).is_some_and(|b| b <= max) {
        (lo, w / lo.sin())
    } else {
        // Buoyancy falls as the glide steepens at a fixed w: bisect.
        let (mut a, mut b) = (lo, cap);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            match at(m) {
                Some(x) if x <= max => b = m,
                _ => a = m,
            }
        }
        (b, w / b.sin())
    };
    Some(MappedGlide {
        speed_mps: v,
        gamma_abs_deg: gamma.to_degrees(),
        vertical_speed_mps: v * gamma.sin(),
        buoyancy_cc: buoy(v, gamma)?,
    })
}

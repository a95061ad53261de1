//! Slocum: per leg NN a `goto_lNN.ma` (the waypoints from the leg's end to
//! the route's end, in Slocum's [-]DDDMM.MMMM, longitude first) and a
//! `yoNN.ma` (dive and climb depths, pitch in radians, buoyancy pump
//! volume in cc). A mission file reads them with `b_arg:
//! args_from_file(enum) NN` in its goto_list and yo behaviours, which is
//! why the names are `goto_lNN.ma` and `yoNN.ma` (no underscore in `yo`).

use std::collections::BTreeMap;

use super::{ExportError, ExportFile, ExportLeg, ExportPlan, ddmm_to_deg, deg_to_ddmm, route};

/// Climb target depth, m: the yo turns there and the surface behaviour
/// takes the glider up (the plan's cycle surfaces every dive).
pub const CLIMB_TARGET_M: f64 = 3.0;

/// Name of leg `n`'s goto file.
pub fn goto_name(n: usize) -> String {
    format!("goto_l{n:02}.ma")
}

/// Name of leg `n`'s yo file.
pub fn yo_name(n: usize) -> String {
    format!("yo{n:02}.ma")
}

/// The goto_list file of leg `k` (0-based in `plan.legs`).
pub fn goto_text(plan: &ExportPlan, k: usize) -> String {
    let wps = route(plan);
    let leg = &plan.legs[k];
    let rest = &wps[k + 1..];
    let mut o = format!(
        "behavior_name=goto_list\n# {}: leg {} of {} ({} to {}), then on to the route's end\n# written by glider-plan from its plan\n\n<start:b_arg>\n",
        goto_name(leg.number),
        leg.number,
        plan.name,
        wps[k].0,
        wps[k + 1].0
    );
    o.push_str("b_arg: num_legs_to_run(nodim) -2 # traverse the list once\n");
    o.push_str("b_arg: start_when(enum) 0 # BAW_IMMEDIATELY\n");
    o.push_str("b_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST\n");
    o.push_str(&format!(
        "b_arg: list_when_wpt_dist(m) {:.0} # arrival radius\n",
        rest[0].3
    ));
    o.push_str("b_arg: initial_wpt(enum) 0 # the first waypoint below\n");
    o.push_str(&format!("b_arg: num_waypoints(nodim) {}\n", rest.len()));
    o.push_str("<end:b_arg>\n<start:waypoints>\n# LONGITUDE LATITUDE\n");
    for (name, lat, lon, _) in rest {
        o.push_str(&format!(
            "{} {} # {name}\n",
            deg_to_ddmm(*lon, 4),
            deg_to_ddmm(*lat, 4)
        ));
    }
    o.push_str("<end:waypoints>\n");
    o
}

/// The yo file of a leg; `altitude_m` > 0 turns the dive that high above
/// the sea floor (the altimeter's `d_target_altitude`), else off (-1).
pub fn yo_text(plan: &ExportPlan, leg: &ExportLeg) -> String {
    let [d, a] = leg.phases;
    let alt = if plan.altitude_m > 0.0 {
        format!("{:.0}", plan.altitude_m)
    } else {
        "-1".into()
    };
    let mut o = format!(
        "behavior_name=yo\n# {}: leg {} of {} ({} to {}), written by glider-plan from its plan\n",
        yo_name(leg.number),
        leg.number,
        plan.name,
        leg.from.0,
        leg.to.0
    );
    o.push_str(&format!(
        "# planned: descent V_r {:.3} m/s at {:.1} deg, ascent V_r {:.3} m/s at {:.1} deg, {} dives{}\n\n",
        d.speed_mps,
        d.gamma_abs_deg,
        a.speed_mps,
        a.gamma_abs_deg,
        leg.dives,
        if leg.split {
            " (the plan splits this leg; this is its main setting)"
        } else {
            ""
        }
    ));
    o.push_str("<start:b_arg>\n");
    o.push_str("b_arg: start_when(enum) 2 # BAW_PITCH_IDLE\n");
    o.push_str(
        "b_arg: num_half_cycles_to_do(nodim) 2 # one dive and one climb per surfacing, as planned\n",
    );
    o.push_str("# arguments for dive_to\n");
    o.push_str(&format!("b_arg: d_target_depth(m) {:.0}\n", leg.depth_m));
    o.push_str(&format!("b_arg: d_target_altitude(m) {alt}\n"));
    o.push_str("b_arg: d_use_bpump(enum) 2 # absolute, cc from neutral\n");
    o.push_str(&format!("b_arg: d_bpump_value(X) {:.1}\n", d.oil_ml));
    o.push_str("b_arg: d_use_pitch(enum) 3 # servo on pitch, rad\n");
    o.push_str(&format!(
        "b_arg: d_pitch_value(X) {:.4} # {:.1} deg\n",
        d.pitch_deg.to_radians(),
        d.pitch_deg
    ));
    o.push_str("b_arg: d_stop_when_hover_for(sec) 180\n");
    o.push_str("b_arg: d_stop_when_stalled_for(sec) 240\n");
    o.push_str("# arguments for climb_to\n");
    o.push_str(&format!("b_arg: c_target_depth(m) {CLIMB_TARGET_M:.0}\n"));
    o.push_str("b_arg: c_target_altitude(m) -1\n");
    o.push_str("b_arg: c_use_bpump(enum) 2\n");
    o.push_str(&format!("b_arg: c_bpump_value(X) {:.1}\n", a.oil_ml));
    o.push_str("b_arg: c_use_pitch(enum) 3\n");
    o.push_str(&format!(
        "b_arg: c_pitch_value(X) {:.4} # {:.1} deg\n",
        a.pitch_deg.to_radians(),
        a.pitch_deg
    ));
    o.push_str("b_arg: c_stop_when_hover_for(sec) 180\n");
    o.push_str("b_arg: c_stop_when_stalled_for(sec) 240\n");
    o.push_str("<end:b_arg>\n");
    o
}

/// A Slocum .ma file read back: its behaviour, b_args (`name(unit)` ->
/// value) and waypoints (lat, lon degrees).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MaFile {
    /// `behavior_name=`.
    pub behavior: String,
    /// The b_arg values by name with unit, e.g. `d_target_depth(m)`.
    pub args: BTreeMap<String, f64>,
    /// Waypoints (lat, lon), degrees.
    pub waypoints: Vec<(f64, f64)>,
}

/// Reads a .ma file (`#` starts a comment).
pub fn parse_ma(text: &str) -> Result<MaFile, ExportError> {
    let mut f = MaFile::default();
    let mut section = "";
    for (i, raw) in text.lines().enumerate() {
        let l = raw.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let line = i + 1;
        if let Some(b) = l.strip_prefix("behavior_name=") {
            f.behavior = b.trim().to_string();
        } else if l.starts_with("<start:") {
            section = if l.contains("b_arg") {
                "args"
            } else {
                "waypoints"
            };
        } else if l.starts_with("<end:") {
            section = "";
        } else if section == "args" {
            let rest = l
                .strip_prefix("b_arg:")
                .ok_or(ExportError::ExpectedArg { line })?;
            let mut it = rest.split_whitespace();
            let (Some(k), Some(v)) = (it.next(), it.next()) else {
                return Err(ExportError::ExpectedArgValue { line });
            };
            let v: f64 = v.parse().map_err(|_| ExportError::ArgNotANumber {
                line,
                value: v.to_string(),
            })?;
            f.args.insert(k.to_string(), v);
        } else if section == "waypoints" {
            let mut it = l.split_whitespace();
            let (Some(lon), Some(lat)) = (
                it.next().and_then(ddmm_to_deg),
                it.next().and_then(ddmm_to_deg),
            ) else {
                return Err(ExportError::ExpectedLonLat { line });
            };
            f.waypoints.push((lat, lon));
        } else {
            return Err(ExportError::OutsideSection {
                line,
                text: l.to_string(),
            });
        }
    }
    Ok(f)
}

fn in_file(file: String, e: ExportError) -> ExportError {
    ExportError::InFile {
        file,
        source: Box::new(e),
    }
}

/// Every file of a Slocum export, each read back and checked against the
/// plan; `Err` says what did not match.
pub fn files(plan: &ExportPlan) -> Result<Vec<ExportFile>, ExportError> {
    if plan.legs.iter().any(|l| l.number > 99) {
        return Err(ExportError::TooManyLegs);
    }
    let wps = route(plan);
    let mut out = Vec::new();
    for (k, leg) in plan.legs.iter().enumerate() {
        let goto = goto_text(plan, k);
        let g = parse_ma(&goto).map_err(|e| in_file(goto_name(leg.number), e))?;
        let tol = 0.6e-4 / 60.0 + 1e-12;
        let want = &wps[k + 1..];
        let ok = g.behavior == "goto_list"
            && g.waypoints.len() == want.len()
            && g.args.get("num_waypoints(nodim)") == Some(&(want.len() as f64))
            && g.waypoints
                .iter()
                .zip(want)
                .all(|(p, w)| (p.0 - w.1).abs() <= tol && (p.1 - w.2).abs() <= tol);
        if !ok {
            return Err(ExportError::NotReadBack {
                file: goto_name(leg.number),
            });
        }
        let yo = yo_text(plan, leg);
        let y = parse_ma(&yo).map_err(|e| in_file(yo_name(leg.number), e))?;
        let [d, a] = leg.phases;
        let close = |k: &str, v: f64, tol: f64| y.args.get(k).is_some_and(|x| (x - v).abs() <= tol);
        let ok = y.behavior == "yo"
            && close("d_target_depth(m)", leg.depth_m, 0.5)
            && close("d_bpump_value(X)", d.oil_ml, 0.05)
            && close("c_bpump_value(X)", a.oil_ml, 0.05)
            && close("d_pitch_value(X)", d.pitch_deg.to_radians(), 5e-5)
            && close("c_pitch_value(X)", a.pitch_deg.to_radians(), 5e-5);
        if !ok {
            return Err(ExportError::NotReadBack {
                file: yo_name(leg.number),
            });
        }
        out.push(ExportFile {
            name: goto_name(leg.number),
            text: goto,
        });
        out.push(ExportFile {
            name: yo_name(leg.number),
            text: yo,
        });
    }
    Ok(out)
}

//! `replan`: the mission re-planned at sea from the newest surfacing in a
//! folder of dive logs. The surfacing fix and time become the start, the
//! waypoints already reached are dropped, the battery used comes from the
//! dive's own counters (per pack, against its capacity less a reserve) and
//! becomes the budget of a battery objective; the rest is planned by
//! `optimize` (or `route` for a mission with a `route` key), and plan.json
//! says where it started (`replanned_from`) and how long the battery lasts
//! (`endurance`).

use std::path::{Path, PathBuf};

use super::optimize::{mission_model, plan_document};
use super::route::{RouteRequest, route};
use super::{AppError, LoadedMission};
use crate::io::logs::ReadOptions;
use crate::io::logs::surfacing::{Surfacing, read_surfacings};
use crate::io::mission::{MissionSpec, read_mission_spec};
use crate::logs::Fix;
use crate::logs::battery::{
    Pace, PackEndurance, PackLeft, endurance, measured_pace, packs_left, plan_pace,
};
use crate::logs::geo::displacement_m;
use crate::logs::slocum_vehicle::slocum_glider_in_name;
use crate::model::CycleModelKind;
use crate::plan::clock::format_rfc3339;
use crate::plan::doc::PlanDoc;
use crate::plan::doc::replan::{EnduranceDoc, FixDoc, PackDoc, PackEnduranceDoc, ReplannedFromDoc};
use crate::plan::route::RouteObjective;
use crate::plan::{Objective, Plan, Position, WaterUse, Waypoint};

/// The reserve `replan` keeps when none is given: 10 % of each pack.
pub const DEFAULT_RESERVE_FRACTION: f64 = 0.1;

/// Dives the measured rate is taken over when none is given.
pub const DEFAULT_DIVES_MEASURED: usize = 5;

/// Arrival radius of a waypoint that gives none, m: a Seaglider surfaces a
/// few km apart, so a waypoint without a radius counts as reached only by
/// a surfacing this close.
pub const DEFAULT_REACHED_RADIUS_M: f64 = 500.0;

/// What to re-plan.
#[derive(Debug, Clone)]
pub struct ReplanRequest {
    /// The mission file.
    pub mission: PathBuf,
    /// The folder of dive logs.
    pub logs: PathBuf,
    /// The share of each pack kept in reserve (0..1).
    pub reserve_fraction: f64,
    /// Dives the measured rate is taken over.
    pub dives_measured: usize,
    /// The cycle model.
    pub model: CycleModelKind,
    /// A plan.json an earlier re-plan wrote: a dive older than its start is
    /// refused.
    pub previous: Option<PathBuf>,
    /// Whether the forecast is corrected by the dives' measured currents
    /// (as the mission's `correct_with_logs` says; `false` keeps it raw).
    pub correct: bool,
}

/// A re-planned mission.
#[derive(Debug, Clone)]
pub struct Replanned {
    /// The mission as re-planned (start at the fix, reached waypoints dropped).
    pub loaded: LoadedMission,
    /// The plan.
    pub plan: Plan,
    /// plan.json, with `replanned_from` and `endurance`.
    pub doc: PlanDoc,
    /// The newest surfacing.
    pub newest: Surfacing,
    /// Per pack: what is left above the reserve.
    pub left: Vec<PackLeft>,
    /// Endurance at the plan's rate, per pack.
    pub at_plan: Option<Vec<PackEndurance>>,
    /// Endurance at the measured rate, per pack.
    pub at_measured: Option<Vec<PackEndurance>>,
    /// The names of the waypoints dropped as reached.
    pub reached: Vec<String>,
    /// What a pilot should know (also in plan.json's warnings).
    pub warnings: Vec<String>,
}

/// The serial number in a vehicle's name (`Seaglider SG561` is 561).
pub fn serial_in_name(name: &str) -> Option<u32> {
    let n = name.to_ascii_lowercase();
    let i = n.find("sg")?;
    let digits: String = n[i + 2..]
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect();
    digits.parse().ok()
}

fn bad(file: &Path, message: String) -> AppError {
    AppError::Mission {
        file: file.display().to_string(),
        message,
    }
}

/// The dives of the logs, checked against the mission: the same glider as
/// its vehicle, the newest dive not older than the mission's start or an
/// earlier re-plan's; with the reader's warnings (the files left out).
fn checked_surfacings(
    req: &ReplanRequest,
    spec: &MissionSpec,
) -> Result<(Vec<Surfacing>, Vec<String>), AppError> {
    let (all, read_warnings) = read_surfacings(&req.logs, &ReadOptions::default())?;
    check_glider(&all, &spec.vehicle.name)?;
    let want = serial_in_name(&spec.vehicle.name);
    for s in &all {
        if let (Some(w), Some(id)) = (want, s.glider_id)
            && w != id
        {
            return Err(bad(
                &s.file,
                format!(
                    "$ID {id}: these are the logs of SG{id:03}, not of the mission's vehicle `{}`",
                    spec.vehicle.name
                ),
            ));
        }
    }
    let newest = all.last().map(|s| (s.file.clone(), s.dive.end_fix.time_s));
    if let (Some((file, t)), Some(start)) = (&newest, spec.start_s)
        && *t < start
    {
        return Err(bad(
            file,
            format!(
                "the newest dive surfaced at {}, before the mission's start_time {}: a dive older than the plan",
                format_rfc3339(*t),
                format_rfc3339(start)
            ),
        ));
    }
    if let (Some((file, t)), Some(prev)) = (&newest, &req.previous)
        && let Some(p) = previous_start(prev)
        && *t < p
    {
        return Err(bad(
            file,
            format!(
                "the newest dive surfaced at {}, before {} was re-planned from {}: a dive older than the plan",
                format_rfc3339(*t),
                prev.display(),
                format_rfc3339(p)
            ),
        ));
    }
    Ok((all, read_warnings))
}

/// Refuses Slocum logs of another glider than the one `vehicle` names
/// (`Slocum comet, mission ...` from `vehicle from-slocum`), Slocum logs
/// for a Seaglider (`SG561`) and a Seaglider's logs for a named Slocum.
fn check_glider(all: &[Surfacing], vehicle: &str) -> Result<(), AppError> {
    let slocum = slocum_glider_in_name(vehicle);
    let serial = serial_in_name(vehicle);
    for s in all {
        let message = match (&s.slocum, &slocum, serial) {
            (Some((Some(g), _)), Some(w), _) if !g.eq_ignore_ascii_case(w) => format!(
                "a log of the Slocum `{g}`, not of the mission's vehicle `{vehicle}` (glider `{w}`)"
            ),
            (Some((g, _)), _, Some(n)) => format!(
                "a Slocum log{}, not of the mission's vehicle `{vehicle}` (the Seaglider SG{n:03})",
                g.as_ref().map(|g| format!(" of `{g}`")).unwrap_or_default()
            ),
            (None, Some(w), _) => format!(
                "a Seaglider log, not of the mission's vehicle `{vehicle}` (the Slocum `{w}`)"
            ),
            _ => continue,
        };
        return Err(bad(&s.file, message));
    }
    Ok(())
}

/// The start of an earlier re-plan's plan.json, when it is one.
fn previous_start(path: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let doc: PlanDoc = serde_json::from_str(&text).ok()?;
    crate::plan::clock::parse_rfc3339(&doc.replanned_from?.time).ok()
}

/// How many waypoints after the first the fixes reached, in order: a fix
/// within a waypoint's radius (its `radius_m`, else
/// [`DEFAULT_REACHED_RADIUS_M`]) reaches it, and only then is the next one
/// looked for.
pub fn reached_count(waypoints: &[Waypoint], fixes: &[Fix]) -> usize {
    let mut next = 1;
    for f in fixes {
        while let Some(w) = waypoints.get(next) {
            let Position::LatLon { lat_deg, lon_deg } = w.position else {
                return next - 1;
            };
            let at = Fix {
                time_s: f.time_s,
                lat_deg,
                lon_deg,
            };
            let (n, e) = displacement_m(f, &at);
            if n.hypot(e) <= w.radius_m.unwrap_or(DEFAULT_REACHED_RADIUS_M) {
                next += 1;
            } else {
                break;
            }
        }
    }
    next - 1
}

/// Re-plans a mission from the newest dive of its logs.
pub fn replan(req: &ReplanRequest, say: &dyn Fn(&str)) -> Result<Replanned, AppError> {
    let mut spec = read_mission_spec(&req.mission)?;
    if !spec.latlon() {
        return Err(bad(
            &req.mission,
            "replan needs lat/lon waypoints (the dives' fixes are lat/lon)".into(),
        ));
    }
    let routed = mission_has_route_key(&req.mission);
    let (all, read_warnings) = checked_surfacings(req, &spec)?;
    let Some(newest) = all.last().cloned() else {
        return Err(bad(&req.logs, "no dive".into()));
    };
    let fixes: Vec<Fix> = all
        .iter()
        .filter(|s| spec.start_s.is_none_or(|t| s.dive.end_fix.time_s >= t))
        .map(|s| s.dive.end_fix)
        .collect();
    let n_reached = reached_count(&spec.waypoints, &fixes);
    if n_reached + 1 >= spec.waypoints.len() {
        return Err(bad(
            &newest.file,
            format!(
                "dive {} has reached every waypoint of {}: nothing is left to plan",
                newest.dive.id,
                req.mission.display()
            ),
        ));
    }
    let reached: Vec<String> = spec.waypoints[1..=n_reached]
        .iter()
        .map(|w| w.name.clone())
        .collect();
    let fix = newest.dive.end_fix;
    let mut waypoints = vec![Waypoint {
        position: Position::LatLon {
            lat_deg: fix.lat_deg,
            lon_deg: fix.lon_deg,
        },
        name: "surfacing".to_string(),
        radius_m: None,
        max_depth_m: None,
    }];
    waypoints.extend(spec.waypoints[n_reached + 1..].iter().cloned());
    spec.waypoints = waypoints;
    spec.start_s = Some(fix.time_s);
    let left = packs_left(&newest.packs, req.reserve_fraction);
    let mut warnings = read_warnings;
    for p in newest.packs.iter().filter(|p| p.capacity_ah.is_none()) {
        if p.used_ah > 0.0 {
            let field = match newest.slocum {
                Some(_) => "f_coulomb_battery_capacity".to_string(),
                None => format!("$AH0_{}", p.pack),
            };
            warnings.push(format!(
                "{}: the {} pack used {} Ah but the log gives no capacity ({field}): it is left out of the battery left",
                newest.file.display(),
                p.pack,
                p.used_ah,
            ));
        }
    }
    if let Objective::TimeWithBattery(_) = spec.objective {
        if left.is_empty() {
            warnings.push(format!(
                "{}: no pack capacity in the log: the mission's battery_j is kept as the budget",
                newest.file.display()
            ));
        } else {
            let j: f64 = left.iter().map(|l| l.left_j).sum();
            spec.objective = Objective::TimeWithBattery(j.max(0.0));
        }
    }
    let use_ = if routed {
        WaterUse::Route
    } else {
        WaterUse::Track
    };
    let dives: Vec<&crate::logs::Dive> = all.iter().map(|s| &s.dive).collect();
    let (mut loaded, current_correction) = super::correct::build_corrected(
        spec,
        use_,
        &dives,
        req.correct,
        fix.time_s,
        &mut warnings,
    )?;
    loaded.warnings.extend(warnings.iter().cloned());
    let file = req.mission.display().to_string();
    let (plan, mut doc) = if routed {
        let r = route(
            &loaded,
            &RouteRequest {
                model: req.model,
                resolution_km: None,
                headings: 16,
                objective: RouteObjective::Energy,
                turn_penalty_m_per_deg: None,
                mission_file: file.clone(),
            },
            say,
        )?;
        (r.plan, r.doc)
    } else {
        let model = mission_model(&loaded, req.model, &file)?;
        plan_document(&loaded, &model, &|| {})?
    };
    let surf: Vec<(Fix, &[crate::logs::battery::PackCounter])> =
        all.iter().map(|s| (s.dive.end_fix, &s.packs[..])).collect();
    let measured = measured_pace(&surf, &left, req.dives_measured);
    let cycles: f64 = plan.legs.iter().map(|l| l.cycles()).sum();
    let planned = match (plan.energy_j, plan.time_s) {
        (Some(e), Some(t)) => plan_pace(e, t, cycles, plan.distance_m, &left, measured.as_ref()),
        _ => None,
    };
    let at = |p: &Pace| endurance(&left, p, fix.time_s);
    let at_measured = measured.as_ref().map(at);
    let at_plan = planned.as_ref().map(at);
    doc.replanned_from = Some(ReplannedFromDoc {
        current_correction,
        dive: newest.dive.id,
        file: newest.file.display().to_string(),
        fix: FixDoc {
            lat_deg: fix.lat_deg,
            lon_deg: fix.lon_deg,
        },
        packs: left.iter().map(pack_doc).collect(),
        reached: reached.clone(),
        reserve_fraction: req.reserve_fraction,
        segment: newest.slocum.as_ref().map(|s| s.1.clone()),
        time: format_rfc3339(fix.time_s),
    });
    doc.endurance = Some(EnduranceDoc {
        measured: at_measured.as_deref().map(endurance_docs),
        dives_measured: req.dives_measured.min(all.len().saturating_sub(1)),
        plan: at_plan.as_deref().map(endurance_docs),
        reserve_fraction: req.reserve_fraction,
    });
    Ok(Replanned {
        loaded,
        plan,
        doc,
        newest,
        left,
        at_plan,
        at_measured,
        reached,
        warnings,
    })
}

/// Whether the mission file has a top-level `route` key (a routed mission).
fn mission_has_route_key(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("route").is_some())
}

fn pack_doc(l: &PackLeft) -> PackDoc {
    PackDoc {
        capacity_ah: l.capacity_ah,
        left_ah: l.left_ah,
        left_j: l.left_j,
        pack: l.pack.clone(),
        used_ah: l.used_ah,
        volts: l.volts,
    }
}

/// plan.json's per-pack endurance.
pub fn endurance_docs(e: &[PackEndurance]) -> Vec<PackEnduranceDoc> {
    let finite = |x: f64| x.is_finite().then_some(x);
    e.iter()
        .map(|p| PackEnduranceDoc {
            ah_per_day: p.ah_per_day,
            days: finite(p.days),
            dives: finite(p.dives),
            end_time: p.end_time_s.map(format_rfc3339),
            km: finite(p.km),
            pack: p.pack.clone(),
        })
        .collect()
}

/// One line per pack: days, dives and km to the reserve and the end date.
pub fn endurance_line(label: &str, e: &[PackEndurance]) -> String {
    let parts: Vec<String> = e
        .iter()
        .map(|p| {
            if p.days.is_finite() {
                format!(
                    "{} {:.1} d, {:.0} dives, {:.0} km (to {})",
                    p.pack,
                    p.days,
                    p.dives,
                    p.km,
                    p.end_time_s.map(format_rfc3339).unwrap_or_default()
                )
            } else {
                format!("{} no drain", p.pack)
            }
        })
        .collect();
    format!("{label}: {}", parts.join("; "))
}

/// The summary line of a re-plan: the dive, its fix and time, what was
/// dropped, the battery left per pack and the endurance at both rates.
pub fn summary_line(r: &Replanned) -> String {
    let f = r.newest.dive.end_fix;
    let mut s = format!(
        "replan: dive {} ({}) at {:.5} N {:.5} E, {}; reached: {}",
        r.newest.dive.id,
        r.newest.file.display(),
        f.lat_deg,
        f.lon_deg,
        format_rfc3339(f.time_s),
        if r.reached.is_empty() {
            "none".to_string()
        } else {
            r.reached.join(", ")
        }
    );
    for l in &r.left {
        s += &format!(
            "; {} used {:.3} of {} Ah, {:.2} Ah ({:.2} MJ) left above the reserve",
            l.pack,
            l.used_ah,
            l.capacity_ah,
            l.left_ah,
            l.left_j / 1e6
        );
    }
    if let Some(c) = r.doc.replanned_from.as_ref().map(|f| &f.current_correction) {
        s += &match &c.not_applied {
            None => format!(
                "; current corrected by {} dives (L {} km, T {} d)",
                c.dives_used, c.length_km, c.time_days
            ),
            Some(why) => format!("; current not corrected: {why}"),
        };
    }
    s.push('\n');
    if let Some(e) = &r.at_plan {
        s += &(endurance_line("endurance at the plan's rate", e) + "\n");
    }
    if let Some(e) = &r.at_measured {
        s += &(endurance_line("endurance at the measured rate", e) + "\n");
    }
    s
}

/// A deployment's endurance with no mission (`glider-plan endurance`):
/// the newest surfacing, each pack's battery left and its endurance at the
/// rate of the last `dives_measured` dives.
#[derive(Debug, Clone)]
pub struct DeploymentEndurance {
    /// The newest surfacing.
    pub newest: Surfacing,
    /// Per pack: what is left above the reserve.
    pub left: Vec<PackLeft>,
    /// Endurance at the measured rate (`None` with fewer than two dives).
    pub at_measured: Option<Vec<PackEndurance>>,
    /// Dives the rate was taken over.
    pub dives_measured: usize,
    /// What the pilot should hear of the logs (a Slocum segment with no
    /// fix, left out), each naming its file.
    pub warnings: Vec<String>,
}

/// The endurance of the deployment in `logs` flown by `vehicle` (a
/// built-in name or a file; the logs' `$ID` must be its serial number when
/// its name gives one).
pub fn deployment_endurance(
    logs: &Path,
    vehicle: &str,
    reserve_fraction: f64,
    dives_measured: usize,
) -> Result<DeploymentEndurance, AppError> {
    let v = crate::io::load_vehicle(vehicle, None)?;
    let (all, warnings) = read_surfacings(logs, &ReadOptions::default())?;
    check_glider(&all, &v.name)?;
    if let Some(w) = serial_in_name(&v.name)
        && let Some(s) = all.iter().find(|s| s.glider_id.is_some_and(|id| id != w))
    {
        return Err(bad(
            &s.file,
            format!(
                "$ID {}: these are not the logs of `{}`",
                s.glider_id.unwrap_or_default(),
                v.name
            ),
        ));
    }
    let Some(newest) = all.last().cloned() else {
        return Err(bad(logs, "no dive".into()));
    };
    let left = packs_left(&newest.packs, reserve_fraction);
    let surf: Vec<(Fix, &[crate::logs::battery::PackCounter])> =
        all.iter().map(|s| (s.dive.end_fix, &s.packs[..])).collect();
    let at_measured = measured_pace(&surf, &left, dives_measured)
        .map(|p| endurance(&left, &p, newest.dive.end_fix.time_s));
    Ok(DeploymentEndurance {
        newest,
        left,
        at_measured,
        dives_measured: dives_measured.min(all.len().saturating_sub(1)),
        warnings,
    })
}

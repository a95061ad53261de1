//! An ensemble current (`{"ensemble": [SOURCE, ...], "weights": [...]}`)
//! read member by member, each over the same area and time window a single
//! source would be read over, every error naming the member
//! (`current.ensemble[k]`); the members' water then held as an
//! [`Ensemble`] beside their weighted mean (for the mean-field plan and
//! the maps only).

use super::spec::MissionSpec;
use super::water::MissionWater;
use super::{CurrentSpec, EnsembleSpec, MAX_MEMBERS};
use crate::current::ensemble::{MAX_MEMBER_FIELD_BYTES, field_bytes};
use crate::current::{CurrentField, Ensemble, EnsembleError, Ocean};
use crate::io::IoError;
use crate::plan::WaterArea;

/// A member as read: (name, weight as given, its ocean).
pub type MemberRead = (String, f64, Ocean);

impl MissionSpec {
    /// Reads every member of `e` over `area`: the water's `source` lists
    /// the members' sources and weights, its warnings and files are the
    /// members' (warnings prefixed with the member when there are several).
    pub(super) fn read_ensemble(
        &self,
        e: &EnsembleSpec,
        area: &WaterArea,
    ) -> Result<(MissionWater, Vec<MemberRead>), IoError> {
        let cx = self.cx();
        let n = e.ensemble.len();
        if n == 0 || n > MAX_MEMBERS {
            return Err(cx.bad(
                "current.ensemble",
                format!("an ensemble has 1 to {MAX_MEMBERS} members, got {n}"),
            ));
        }
        let weights = match &e.weights {
            None => vec![1.0; n],
            Some(w) if w.len() != n => {
                return Err(cx.bad(
                    "current.weights",
                    format!(
                        "{} weights for {n} members: give one weight per member",
                        w.len()
                    ),
                ));
            }
            Some(w) => w.clone(),
        };
        let mut members: Vec<MemberRead> = Vec::with_capacity(n);
        let mut sources = Vec::with_capacity(n);
        let mut water: Option<MissionWater> = None;
        let mut held = 0usize;
        for (k, spec) in e.ensemble.iter().enumerate() {
            let at = format!("current.ensemble[{k}]");
            let name = member_name(spec, k, &members);
            let w = weights[k];
            if !(w.is_finite() && w > 0.0) {
                return Err(cx.bad(
                    &format!("current.weights[{k}]"),
                    format!("{at} ({name}): weight must be a finite number > 0, got {w}"),
                ));
            }
            let read = self.read_current(Some(spec), area).map_err(|e| match e {
                IoError::Invalid { path, message, .. } => {
                    let rest = path.strip_prefix("current").unwrap_or("");
                    cx.bad(&format!("{at}{rest}"), format!("{at} ({name}): {message}"))
                }
                other => cx.bad(&at, format!("{at} ({name}): {other}")),
            })?;
            held = held.saturating_add(field_bytes(&read.ocean.field));
            if held > MAX_MEMBER_FIELD_BYTES {
                return Err(cx.bad(
                    &at,
                    format!(
                        "{at} ({name}): the {} members read so far hold {} MB of currents, more than the {} MB an ensemble may: fewer members, or a shorter route or time window (each member is read over the mission's box and window)",
                        k + 1,
                        held >> 20,
                        MAX_MEMBER_FIELD_BYTES >> 20
                    ),
                ));
            }
            sources.push(read.source.clone());
            let all = water.get_or_insert_with(|| MissionWater {
                warnings: Vec::new(),
                files: Vec::new(),
                ..read.clone()
            });
            all.warnings.extend(read.warnings.iter().map(|m| {
                if n > 1 {
                    format!("{at} ({name}): {m}")
                } else {
                    m.clone()
                }
            }));
            all.files.extend(read.files.iter().cloned());
            if let Some(inner) = &read.ensemble {
                // Its mean would stand for its members silently.
                return Err(cx.bad(
                    &at,
                    format!(
                        "{at} ({name}): a file with {} members; an ensemble's member is one field (give that file alone as the current, or list its members' files)",
                        inner.len()
                    ),
                ));
            }
            members.push((name, w, read.ocean));
        }
        self.check_times(&members, area)?;
        let mut water = water.ok_or_else(|| cx.bad("current.ensemble", "no members".into()))?;
        let total: f64 = weights.iter().sum();
        water.source = serde_json::json!({
            "kind": "ensemble",
            "members": sources,
            "names": members.iter().map(|m| m.0.clone()).collect::<Vec<_>>(),
            "weights": weights.iter().map(|w| w / total).collect::<Vec<_>>(),
        });
        Ok((water, members))
    }

    /// Refuses a member whose time steps end before another member's
    /// within the mission's window: a route flown there would hold its
    /// last step where the others still change (a single source only
    /// warns and holds it; an ensemble member that stops early is a
    /// broken member, not the forecast's horizon).
    fn check_times(&self, members: &[MemberRead], area: &WaterArea) -> Result<(), IoError> {
        let last = |o: &Ocean| match &o.field {
            CurrentField::Series(s) => s.times_s().last().copied(),
            _ => None,
        };
        let window_end = self.start_s.map_or(f64::INFINITY, |t| t + area.horizon_s);
        let need = members
            .iter()
            .filter_map(|m| last(&m.2))
            .fold(f64::NEG_INFINITY, f64::max)
            .min(window_end);
        for (k, m) in members.iter().enumerate() {
            if let Some(t) = last(&m.2)
                && t < need - 1.0
            {
                let (a, b) = (
                    crate::plan::clock::format_rfc3339(t),
                    crate::plan::clock::format_rfc3339(need),
                );
                return Err(self.cx().bad(
                    &format!("current.ensemble[{k}]"),
                    format!(
                        "current.ensemble[{k}] ({}): its time steps end at {a}, before the other members' ({b}): a member must cover the time the mission's window reads from the others",
                        m.0
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The members as an ensemble in `water`: its ocean the members'
    /// weighted mean (a lone member's own ocean, exactly).
    pub(super) fn set_ensemble(
        &self,
        water: &mut MissionWater,
        members: Vec<MemberRead>,
    ) -> Result<(), IoError> {
        let names: Vec<String> = members.iter().map(|m| m.0.clone()).collect();
        let index = |name: &str| names.iter().position(|n| n == name).unwrap_or(0);
        let ens = Ensemble::new(members).map_err(|e| {
            let k = match &e {
                EnsembleError::Weight { member, .. } | EnsembleError::Frame { member, .. } => {
                    index(member)
                }
                EnsembleError::DuplicateName { name } => index(name),
                EnsembleError::Empty => 0,
            };
            self.cx().bad(
                &format!("current.ensemble[{k}]"),
                format!("current.ensemble[{k}]: {e}"),
            )
        })?;
        water.ocean = if ens.len() == 1 {
            (*ens.members()[0].ocean).clone()
        } else {
            ens.mean_ocean()
        };
        water.ensemble = Some(ens);
        Ok(())
    }
}

/// A member's name: its file's name (the first file of several), else
/// `member <k>`; `<name> #<k>` when an earlier member has that name.
fn member_name(spec: &CurrentSpec, k: usize, before: &[MemberRead]) -> String {
    let file = match spec {
        CurrentSpec::Netcdf(n) => n
            .path
            .clone()
            .or_else(|| n.paths.as_ref().and_then(|p| p.first().cloned())),
        CurrentSpec::Grid { file } => Some(file.clone()),
        _ => None,
    };
    let name = file
        .map(|f| {
            std::path::Path::new(&f)
                .file_name()
                .map_or(f.clone(), |s| s.to_string_lossy().into_owned())
        })
        .unwrap_or_else(|| format!("member {k}"));
    if before.iter().any(|m| m.0 == name) {
        format!("{name} #{k}")
    } else {
        name
    }
}

/// The ensemble goal of a mission's objective (`robust`, `alpha`,
/// `p_arrive_min`, `p_reserve_min`): `None` without an ensemble current,
/// where giving any of them is an error naming it.
pub(super) fn read_goal(
    cx: &super::spec::Cx,
    m: &super::MissionFile,
) -> Result<Option<crate::plan::ensemble::RobustGoal>, IoError> {
    use crate::plan::ensemble::{DEFAULT_ALPHA, Robust, RobustGoal};
    let o = &m.objective;
    let given = [
        ("objective.robust", o.robust.is_some()),
        ("objective.alpha", o.alpha.is_some()),
        ("objective.p_arrive_min", o.p_arrive_min.is_some()),
        ("objective.p_reserve_min", o.p_reserve_min.is_some()),
    ];
    if !matches!(
        m.current,
        Some(super::CurrentEntry(CurrentSpec::Ensemble(_)))
    ) {
        return match given.iter().find(|g| g.1) {
            Some((p, _)) => Err(cx.bad(
                p,
                format!(
                    "{} plans across an ensemble: give the current as {{\"ensemble\": [SOURCE, ...]}}",
                    p.trim_start_matches("objective.")
                ),
            )),
            None => Ok(None),
        };
    }
    let robust = o.robust.unwrap_or_default();
    if o.alpha.is_some() && robust != Robust::Cvar {
        return Err(cx.bad("objective.alpha", "alpha goes with robust \"cvar\"".into()));
    }
    let share = |p: &str, v: Option<f64>| match v {
        Some(x) if !(x.is_finite() && (0.0..=1.0).contains(&x)) => Err(cx.bad(
            p,
            format!("must be a share of the members in [0, 1], got {x}"),
        )),
        v => Ok(v),
    };
    let alpha = match o.alpha {
        Some(a) if !(a.is_finite() && a > 0.0 && a < 1.0) => {
            return Err(cx.bad(
                "objective.alpha",
                format!("must be a level in (0, 1), got {a}"),
            ));
        }
        a => a.unwrap_or(DEFAULT_ALPHA),
    };
    let p_arrive_min = share("objective.p_arrive_min", o.p_arrive_min)?;
    let p_reserve_min = share("objective.p_reserve_min", o.p_reserve_min)?;
    if p_arrive_min.is_some() && o.deadline_h.is_none() {
        return Err(cx.bad(
            "objective.p_arrive_min",
            "p_arrive_min is the share of members arriving by the deadline: it needs objective.deadline_h".into(),
        ));
    }
    if p_reserve_min.is_some() && o.battery_j.is_none() {
        return Err(cx.bad(
            "objective.p_reserve_min",
            "p_reserve_min is the share of members keeping within the battery: it needs objective.battery_j".into(),
        ));
    }
    Ok(Some(RobustGoal {
        robust,
        alpha,
        p_arrive_min,
        p_reserve_min,
    }))
}

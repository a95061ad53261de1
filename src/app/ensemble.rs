//! Planning against an ensemble's members (issue 24): candidate plans —
//! the mean field's plan, the same with its deadline or battery
//! tightened, and each member's own plan (for `route`: the route searched
//! against every member by `plan::route::ensemble`, first choice, and the
//! straight legs; the members' own routes only when no variant of the
//! members' route meets the goal) — each flown in every member, and the
//! one chosen whose members' costs are least by the mission's robust
//! statistic among those meeting its chance constraints. docs/routing.md
//! ("Ensembles") says what is exact and what is not.

use super::{AppError, LoadedMission};
use crate::model::AnyCycleModel;
use crate::plan::doc::ensemble::{EnsembleDoc, ensemble_doc};
use crate::plan::ensemble::{Spread, TIGHTEN, choose, meets, spreads, tightened};
use crate::plan::route::ensemble::{Members, route_mission_members};
use crate::plan::route::{RouteProblem, RouteSettings, RoutedMission, route_mission};
use crate::plan::{Mission, Plan, PlanStatus, SearchSettings, plan_mission};

/// A candidate: what it is (for plan.json), its plan, and what the caller
/// keeps with it (a route keeps its routed mission).
pub struct Candidate<T> {
    /// What it is, e.g. "the mean field's plan, deadline tightened 5 %".
    pub label: String,
    /// Its plan.
    pub plan: Plan,
    /// The caller's.
    pub extra: T,
}

/// The plan of `mission` with its budget tightened by `f` and the
/// objective then set back, so it is judged against the real budget.
pub fn plan_tightened(
    model: &AnyCycleModel,
    mission: &Mission,
    f: f64,
) -> Result<Option<Plan>, AppError> {
    let Some(o) = tightened(mission.objective, f) else {
        return Ok(None);
    };
    let m = Mission {
        objective: o,
        ..mission.clone()
    };
    let mut p = plan_mission(model, &m, &SearchSettings::default(), &|| {})
        .map_err(|e| AppError::Allocation(e.to_string()))?;
    p.objective = mission.objective;
    Ok(Some(p))
}

/// What a tightened candidate is called.
pub fn tightened_label(what: &str, mission: &Mission, f: f64) -> String {
    let budget = match mission.objective {
        crate::plan::Objective::TimeWithBattery(_) => "battery",
        _ => "deadline",
    };
    format!("{what}, {budget} tightened {:.0} %", 100.0 * (1.0 - f))
}

/// Chooses among `cands` (the first: the mean field's own plan) by
/// flying each in every member: the chosen candidate (its plan with the
/// loader's warnings first and, when no candidate meets the chance
/// constraints, the status and reason that say so) and plan.json's
/// `ensemble` section.
pub fn choose_candidate<T>(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    mut cands: Vec<Candidate<T>>,
) -> Result<(Candidate<T>, EnsembleDoc), AppError> {
    let Some(ens) = &loaded.ensemble else {
        return Err(AppError::Allocation("no ensemble to plan against".into()));
    };
    let plans: Vec<&Plan> = cands.iter().map(|c| &c.plan).collect();
    let goal = &ens.goal;
    let s: Vec<Spread> = spreads(model, &plans, &loaded.mission.cond, &ens.members, goal);
    let (i, unmet) = choose(&s, goal);
    let doc = ensemble_doc(
        &s[i],
        &ens.names(),
        &s[0],
        goal.robust.name(),
        &cands[i].label,
        cands.len(),
    );
    let mut c = cands.swap_remove(i);
    if let Some(why) = unmet
        && c.plan.status == PlanStatus::Optimal
    {
        c.plan.status = if goal.p_arrive_min.is_some_and(|p| s[i].p_arrive < p) {
            PlanStatus::DeadlineMissed
        } else {
            PlanStatus::BatteryShort
        };
        c.plan.reason = Some(why);
    }
    Ok((c, doc))
}

/// `optimize` against an ensemble: the candidates are the mean field's
/// plan `mean` (first), it with the budget tightened by each of
/// [`TIGHTEN`], and each member's own plan.
pub fn optimize_candidates(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    mean: Plan,
) -> Result<Vec<Candidate<()>>, AppError> {
    let mut out = vec![Candidate {
        label: "the mean field's plan".into(),
        plan: mean,
        extra: (),
    }];
    for &f in TIGHTEN {
        if let Some(p) = plan_tightened(model, &loaded.mission, f)? {
            out.push(Candidate {
                label: tightened_label("the mean field's plan", &loaded.mission, f),
                plan: p,
                extra: (),
            });
        }
    }
    if let Some(ens) = &loaded.ensemble {
        for (m, name) in ens.missions.iter().zip(ens.names()) {
            let p = plan_mission(model, m, &SearchSettings::default(), &|| {})
                .map_err(|e| AppError::Allocation(e.to_string()))?;
            out.push(Candidate {
                label: own_label(&name, "plan"),
                plan: p,
                extra: (),
            });
        }
    }
    Ok(out)
}

/// "member jets-m5.nc's own plan", "member 3's own route": a member named
/// `member <k>` (one file's members) is not called "member member <k>".
fn own_label(name: &str, what: &str) -> String {
    if name.starts_with("member ") {
        format!("{name}'s own {what}")
    } else {
        format!("member {name}'s own {what}")
    }
}

/// The loader's warnings put first in a candidate's plan, as `optimize`
/// and `route` put them.
pub fn with_loader_warnings(loaded: &LoadedMission, plan: &mut Plan) {
    plan.warnings.splice(0..0, loaded.warnings.iter().cloned());
}

/// The route searched against every member (`plan::route::ensemble`: one
/// lattice, each member on its own clock, ordered by the mission's robust
/// statistic), its legs made and its plan allocated in the mean field as
/// a single-source route's are; `None` when the members cut the goal off.
pub fn members_route(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    st: &RouteSettings,
    free: bool,
) -> Result<Option<Candidate<RoutedMission>>, AppError> {
    let Some(ens) = &loaded.ensemble else {
        return Ok(None);
    };
    let ms = Members {
        fields: ens.missions.iter().map(|m| &*m.ocean).collect(),
        weights: ens.members.members().iter().map(|m| m.weight).collect(),
        robust: ens.goal.robust,
        alpha: ens.goal.alpha,
        p_arrive_min: ens.goal.p_arrive_min,
    };
    let problem = RouteProblem::of_mission(model, &loaded.mission);
    let Ok((r, _)) = route_mission_members(&problem, &ms, free, st) else {
        return Ok(None);
    };
    let plan = super::route::plan_of(model, loaded, &r, st)?;
    Ok(Some(Candidate {
        label: "the route searched against the members".into(),
        plan,
        extra: r,
    }))
}

/// `c` and, when the plan allocates a deadline or battery, it again with
/// the budget tightened by each of [`TIGHTEN`].
fn with_tightened(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    st: &RouteSettings,
    c: Candidate<RoutedMission>,
) -> Result<Vec<Candidate<RoutedMission>>, AppError> {
    let mut extra = Vec::new();
    if super::route::allocates(loaded, st) {
        for &f in TIGHTEN {
            if let Some(p) = plan_tightened(model, &c.extra.mission, f)? {
                extra.push(Candidate {
                    label: tightened_label(&c.label, &c.extra.mission, f),
                    plan: p,
                    extra: c.extra.clone(),
                });
            }
        }
    }
    let mut out = vec![c];
    out.extend(extra);
    Ok(out)
}

/// `route` against an ensemble: the mean field's route `mean` (first, the
/// comparison), the route searched against the members, the straight
/// legs, each also with its budget tightened by each of [`TIGHTEN`] when
/// the plan allocates a deadline or battery; and only when no variant of
/// the members' route meets the goal's chance constraints, each member's
/// own route (searched and planned in that member) and its variants. Every
/// plan but the mean route's gets the loader's and the routing's warnings.
pub fn route_candidates(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    st: &RouteSettings,
    free: bool,
    mean: Candidate<RoutedMission>,
    straight: Candidate<RoutedMission>,
) -> Result<Vec<Candidate<RoutedMission>>, AppError> {
    let mut out = with_tightened(model, loaded, st, mean)?;
    let mut met = false;
    if let Some(c) = members_route(model, loaded, st, free)? {
        let lattice = with_tightened(model, loaded, st, c)?;
        if let Some(ens) = &loaded.ensemble {
            let plans: Vec<&Plan> = lattice.iter().map(|c| &c.plan).collect();
            let s = spreads(model, &plans, &loaded.mission.cond, &ens.members, &ens.goal);
            met = s.iter().any(|s| meets(s, &ens.goal));
        }
        out.extend(lattice);
    }
    out.extend(with_tightened(model, loaded, st, straight)?);
    if let Some(ens) = loaded.ensemble.as_ref().filter(|_| !met) {
        for (m, name) in ens.missions.iter().zip(ens.names()) {
            // A member with no route offers no candidate.
            let Ok(r) = route_mission(&RouteProblem::of_mission(model, m), free, st) else {
                continue;
            };
            let plan = super::route::plan_of(model, loaded, &r, st)?;
            let c = Candidate {
                label: own_label(&name, "route"),
                plan,
                extra: r,
            };
            out.extend(with_tightened(model, loaded, st, c)?);
        }
    }
    for c in out.iter_mut().skip(1) {
        with_loader_warnings(loaded, &mut c.plan);
        c.plan.warnings.extend(c.extra.warnings.iter().cloned());
    }
    Ok(out)
}

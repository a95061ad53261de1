//! Planning against an ensemble's members (issue 24): candidate plans —
//! the mean field's plan, the same with its deadline or battery
//! tightened, and each member's own plan (for `route`: the straight legs
//! and each member's own route too) — each flown in every member, and the
//! one chosen whose members' costs are least by the mission's robust
//! statistic among those meeting its chance constraints. This is a choice
//! among candidates, not an optimum over all plans: docs/routing.md
//! ("Ensembles") says what it is and is not.

use super::{AppError, LoadedMission};
use crate::model::AnyCycleModel;
use crate::plan::doc::ensemble::{EnsembleDoc, ensemble_doc};
use crate::plan::ensemble::{Spread, TIGHTEN, choose, spreads, tightened};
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
/// plan `mean` (first), the per-leg allocation against the members
/// (second, when there is one), the mean field's plan with the budget
/// tightened by each of [`TIGHTEN`], and each member's own plan.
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
    if let Some(c) = scenario_candidate(model, loaded, &out)? {
        out.insert(1, c);
    }
    Ok(out)
}

/// The scenario allocation's plan (per-leg settings chosen against every
/// member, `plan::ensemble_alloc`) as a candidate, started from the mean
/// field's plan (the first of `cands`) with every candidate's settings
/// among its own; none when it has no allocation (the choice among the
/// other candidates then says why the constraints are unmet) or for one
/// member (whose mean field's plan is the single source's).
fn scenario_candidate(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    cands: &[Candidate<()>],
) -> Result<Option<Candidate<()>>, AppError> {
    use crate::plan::ensemble_alloc::{ScenarioError, scenario_plan};
    let Some(ens) = loaded.ensemble.as_ref().filter(|e| e.members.len() > 1) else {
        return Ok(None);
    };
    let (m, st) = (&loaded.mission, SearchSettings::default());
    let plans: Vec<&Plan> = cands.iter().map(|c| &c.plan).collect();
    match scenario_plan(
        model,
        m,
        &ens.missions,
        &ens.members,
        &ens.goal,
        &plans,
        &st,
    ) {
        Ok(s) => Ok(Some(Candidate {
            label: "the per-leg allocation against the members".into(),
            plan: s.plan,
            extra: (),
        })),
        Err(ScenarioError::Solver(e)) => Err(AppError::Allocation(e)),
        Err(_) => Ok(None),
    }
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

/// `route` against an ensemble: the mean field's route `mean` (first),
/// the straight legs, and each member's own route (searched and planned
/// in that member), each also with its budget tightened by each of
/// [`TIGHTEN`] when the plan allocates a deadline or battery. Every plan
/// but the mean route's gets the loader's and the routing's warnings.
pub fn route_candidates(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    st: &crate::plan::route::RouteSettings,
    free: bool,
    mean: Candidate<crate::plan::route::RoutedMission>,
    straight: Candidate<crate::plan::route::RoutedMission>,
) -> Result<Vec<Candidate<crate::plan::route::RoutedMission>>, AppError> {
    use crate::plan::route::{RouteProblem, route_mission};
    let mut paths = vec![mean, straight];
    if let Some(ens) = &loaded.ensemble {
        for (m, name) in ens.missions.iter().zip(ens.names()) {
            // A member with no route offers no candidate.
            let Ok(r) = route_mission(&RouteProblem::of_mission(model, m), free, st) else {
                continue;
            };
            let plan = super::route::plan_of(model, loaded, &r, st)?;
            paths.push(Candidate {
                label: own_label(&name, "route"),
                plan,
                extra: r,
            });
        }
    }
    let mut out = Vec::new();
    for c in paths {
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
        out.push(c);
        out.extend(extra);
    }
    for c in out.iter_mut().skip(1) {
        with_loader_warnings(loaded, &mut c.plan);
        c.plan.warnings.extend(c.extra.warnings.iter().cloned());
    }
    Ok(out)
}

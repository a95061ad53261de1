//! Planning against an ensemble's members (issue 24): candidate plans —
//! the mean field's plan, the same with its deadline or battery
//! tightened, and each member's own plan (for `route`: the straight legs
//! and each member's own route too) — each flown in every member, and the
//! one chosen whose members' costs are least by the mission's robust
//! statistic among those meeting its chance constraints. This is a choice
//! among candidates, not an optimum over all plans: docs/routing.md
//! ("Ensembles") says what it is and is not.
//!
//! One code path for one machine and for a cluster (`--members K/N`, then
//! `merge`): candidates come in *groups*, each made by a generator —
//! member-independent ones ([`Generators::shared`]: the mean field's plan,
//! the straight legs, anything that needs the whole ensemble) and one per
//! member ([`Generators::member`]: its own plan or route, the costly part).
//! [`generate`] makes the groups a run asks for ([`Which`]), [`judge`]
//! flies each candidate in every member, [`decide`] chooses among the
//! judged candidates. A share judges its groups and writes them; `merge`
//! reads every share's judged candidates, decides as one machine does,
//! and makes the chosen candidate's group again (the same function on the
//! same input: the same plan to the bit).

use serde::{Deserialize, Serialize};

use super::{AppError, LoadedMission};
use crate::model::AnyCycleModel;
use crate::plan::doc::ensemble::{EnsembleDoc, ensemble_doc};
use crate::plan::ensemble::{Spread, TIGHTEN, choose, spreads, tightened};
use crate::plan::route::{RouteSettings, RoutedMission};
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

/// Which generator made a candidate's group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The `generator`-th member-independent generator
    /// ([`Generators::shared`]; share 1 of N makes these).
    Shared {
        /// Its index in [`Generators::shared`].
        generator: usize,
    },
    /// The generator of `member`'s own candidates.
    Member {
        /// The member's index in the ensemble.
        member: usize,
    },
}

/// A group of candidates: a plan and its variants (the budget
/// tightened), in the order the run lists them.
pub type Group<'a, T> = Box<dyn Fn() -> Result<Vec<Candidate<T>>, AppError> + 'a>;

/// Member `k`'s group, made by one function of `k`.
pub type MemberGroup<'a, T> = Box<dyn Fn(usize) -> Result<Vec<Candidate<T>>, AppError> + 'a>;

/// The generators of a run's candidates. One machine lists the groups
/// `shared[0], shared[1], ..., member(0), member(1), ...`: that order is
/// the candidates' order (ties go to the earlier).
pub struct Generators<'a, T> {
    /// Member-independent groups (the mean field's plan, the straight
    /// legs, a search over all members), in order.
    pub shared: Vec<Group<'a, T>>,
    /// Member `k`'s own group (its own plan or route and their variants).
    pub member: MemberGroup<'a, T>,
}

/// Share `index` of `count` of an ensemble's members (`--members K/N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Share {
    /// Which share, 1..=count.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Share {
    /// Parses `K/N` for an ensemble of `members`: 1 <= K <= N <= members.
    pub fn parse(text: &str, members: usize) -> Result<Share, AppError> {
        let bad = |why: String| AppError::Argument {
            flag: "--members".into(),
            message: format!("`{text}`: {why}"),
        };
        let expected = || {
            bad(format!(
                "expected K/N with 1 <= K <= N <= {members} (the ensemble's members), K and N whole numbers"
            ))
        };
        // Digits past usize are a number too large (N = 2^64 is "too many
        // shares", not "not a number").
        let whole = |s: &str| {
            let s = s.trim();
            let digits = !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
            digits.then(|| s.parse::<usize>().unwrap_or(usize::MAX))
        };
        let (k, n_text) = text.split_once('/').ok_or_else(expected)?;
        let (Some(k), Some(n)) = (whole(k), whole(n_text)) else {
            return Err(expected());
        };
        if k == 0 || k > n {
            return Err(expected());
        }
        if n > members {
            return Err(bad(format!(
                "{} shares of an ensemble of {members} members (at most one share per member)",
                n_text.trim()
            )));
        }
        Ok(Share { index: k, count: n })
    }

    /// The members of this share, a contiguous range: shares 1..=N in
    /// order tile `0..members` exactly.
    pub fn members(&self, members: usize) -> std::ops::Range<usize> {
        let at = |k: usize| k * members / self.count;
        at(self.index - 1)..at(self.index)
    }

    /// Whether this share makes the member-independent groups.
    pub fn is_first(&self) -> bool {
        self.index == 1
    }
}

/// Which groups a run makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    /// Every group (one machine).
    All,
    /// A share's: its members' groups, and the shared ones for share 1.
    Share(Share),
    /// One group (`merge` making the chosen candidate again).
    One(Origin),
}

/// A candidate with where it comes from.
pub struct Tagged<T> {
    /// The generator of its group.
    pub origin: Origin,
    /// Its place in the group (0: the group's own plan).
    pub variant: usize,
    /// The candidate.
    pub candidate: Candidate<T>,
}

/// The groups `which` asks for, each tagged, in the one-machine order;
/// `members` is the ensemble's size.
pub fn generate<T>(
    g: &Generators<'_, T>,
    members: usize,
    which: Which,
) -> Result<Vec<Tagged<T>>, AppError> {
    let mut origins = Vec::new();
    let shared = (0..g.shared.len()).map(|generator| Origin::Shared { generator });
    let member = |r: std::ops::Range<usize>| r.map(|member| Origin::Member { member });
    match which {
        Which::All => origins.extend(shared.chain(member(0..members))),
        Which::Share(s) => {
            if s.is_first() {
                origins.extend(shared);
            }
            origins.extend(member(s.members(members)));
        }
        Which::One(o) => origins.push(o),
    }
    let mut out = Vec::new();
    for origin in origins {
        let group = match origin {
            Origin::Shared { generator } => match g.shared.get(generator) {
                Some(f) => f()?,
                None => Vec::new(),
            },
            Origin::Member { member } if member < members => (g.member)(member)?,
            Origin::Member { .. } => Vec::new(),
        };
        out.extend(
            group
                .into_iter()
                .enumerate()
                .map(|(variant, candidate)| Tagged {
                    origin,
                    variant,
                    candidate,
                }),
        );
    }
    Ok(out)
}

/// A candidate flown in every member: where it comes from, what it is
/// and its members' figures (all the choice needs; what a share writes).
#[derive(Debug, Clone, PartialEq)]
pub struct Judged {
    /// The generator of its group.
    pub origin: Origin,
    /// Its place in the group.
    pub variant: usize,
    /// What it is.
    pub label: String,
    /// Its flight in every member.
    pub spread: Spread,
}

/// Each candidate flown in every member of the loaded ensemble.
pub fn judge<T>(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    cands: &[Tagged<T>],
) -> Result<Vec<Judged>, AppError> {
    let ens = ensemble_of(loaded)?;
    let plans: Vec<&Plan> = cands.iter().map(|c| &c.candidate.plan).collect();
    let s = spreads(model, &plans, &loaded.mission.cond, &ens.members, &ens.goal);
    Ok(cands
        .iter()
        .zip(s)
        .map(|(c, spread)| Judged {
            origin: c.origin,
            variant: c.variant,
            label: c.candidate.label.clone(),
            spread,
        })
        .collect())
}

fn ensemble_of(loaded: &LoadedMission) -> Result<&super::mission::LoadedEnsemble, AppError> {
    loaded
        .ensemble
        .as_ref()
        .ok_or_else(|| AppError::Allocation("no ensemble to plan against".into()))
}

/// The choice among judged candidates (the first: the mean field's own
/// plan): which, plan.json's `ensemble` section, and when no candidate
/// meets the chance constraints the status and reason that say so.
#[derive(Debug, Clone)]
pub struct Decision {
    /// The chosen candidate's index among the judged.
    pub index: usize,
    /// Its origin and place in its group.
    pub origin: Origin,
    /// Its place in its group.
    pub variant: usize,
    /// What it is.
    pub label: String,
    /// plan.json's `ensemble` section.
    pub doc: EnsembleDoc,
    /// The status and reason when no candidate meets the constraints.
    pub unmet: Option<(PlanStatus, String)>,
}

/// Chooses among `judged` by the mission's robust goal.
pub fn decide(loaded: &LoadedMission, judged: &[Judged]) -> Result<Decision, AppError> {
    let ens = ensemble_of(loaded)?;
    let Some(first) = judged.first() else {
        return Err(AppError::Allocation(
            "no candidate plan to choose from".into(),
        ));
    };
    let goal = &ens.goal;
    let s: Vec<Spread> = judged.iter().map(|j| j.spread.clone()).collect();
    let (i, unmet) = choose(&s, goal);
    let doc = ensemble_doc(
        &s[i],
        &ens.names(),
        &first.spread,
        goal.robust.name(),
        &judged[i].label,
        judged.len(),
    );
    let unmet = unmet.map(|why| {
        let status = if goal.p_arrive_min.is_some_and(|p| s[i].p_arrive < p) {
            PlanStatus::DeadlineMissed
        } else {
            PlanStatus::BatteryShort
        };
        (status, why)
    });
    Ok(Decision {
        index: i,
        origin: judged[i].origin,
        variant: judged[i].variant,
        label: judged[i].label.clone(),
        doc,
        unmet,
    })
}

/// The chosen candidate's plan given the decision's status and reason
/// (when the plan itself was optimal).
pub fn settle<T>(mut c: Candidate<T>, d: &Decision) -> Candidate<T> {
    if let Some((status, why)) = &d.unmet
        && c.plan.status == PlanStatus::Optimal
    {
        c.plan.status = *status;
        c.plan.reason = Some(why.clone());
    }
    c
}

/// One machine: every group made, flown in every member, the chosen
/// candidate and plan.json's `ensemble` section.
pub fn choose_all<T>(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    g: &Generators<'_, T>,
) -> Result<(Candidate<T>, EnsembleDoc), AppError> {
    let n = ensemble_of(loaded)?.members.len();
    let mut cands = generate(g, n, Which::All)?;
    let judged = judge(model, loaded, &cands)?;
    let d = decide(loaded, &judged)?;
    let c = cands.swap_remove(d.index).candidate;
    Ok((settle(c, &d), d.doc))
}

/// A share: its groups made and flown in every member.
pub fn judge_share<T>(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    g: &Generators<'_, T>,
    share: Share,
) -> Result<Vec<Judged>, AppError> {
    let n = ensemble_of(loaded)?.members.len();
    judge(model, loaded, &generate(g, n, Which::Share(share))?)
}

/// `merge`: the choice among every share's judged candidates (in the
/// one-machine order), and the chosen candidate made again by its group's
/// generator; its label must be the one judged (else the shares came
/// from another build or mission).
pub fn choose_merged<T>(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    g: &Generators<'_, T>,
    judged: &[Judged],
) -> Result<(Candidate<T>, EnsembleDoc), AppError> {
    let n = ensemble_of(loaded)?.members.len();
    let d = decide(loaded, judged)?;
    let mut group = generate(g, n, Which::One(d.origin))?;
    let pos = group.iter().position(|t| t.variant == d.variant);
    let again = |why: String| AppError::Output {
        file: "merge".into(),
        message: format!("the chosen candidate `{}` {why}", d.label),
    };
    let Some(c) = pos.map(|p| group.swap_remove(p)) else {
        return Err(again("cannot be made again".into()));
    };
    // Made again and flown again in every member, it must be the
    // candidate the share judged, to the bit (else the shares came from
    // another build or another mission).
    let check = judge(model, loaded, std::slice::from_ref(&c))?;
    if check[0].label != d.label || check[0].spread != judged[d.index].spread {
        return Err(again(format!(
            "made again (`{}`) does not fly as the share judged it: shares of another build or mission?",
            check[0].label
        )));
    }
    Ok((settle(c.candidate, &d), d.doc))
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

/// `optimize`'s generators: shared, the mean field's plan (its progress
/// told to `progress`), the per-leg allocation against the members and
/// the mean field's plan with the budget tightened by each of
/// [`TIGHTEN`]; per member, its own plan. Every plan has the loader's
/// warnings first.
pub fn optimize_generators<'a>(
    model: &'a AnyCycleModel,
    loaded: &'a LoadedMission,
    progress: &'a (dyn Fn() + Sync),
) -> Generators<'a, ()> {
    let plan = move |m: &Mission, progress: &(dyn Fn() + Sync)| {
        let mut p = plan_mission(model, m, &SearchSettings::default(), progress)
            .map_err(|e| AppError::Allocation(e.to_string()))?;
        with_loader_warnings(loaded, &mut p);
        Ok::<Plan, AppError>(p)
    };
    let mean: Group<'a, ()> = Box::new(move || {
        let mission = &loaded.mission;
        let mut out = vec![Candidate {
            label: "the mean field's plan".into(),
            plan: plan(mission, progress)?,
            extra: (),
        }];
        for &f in TIGHTEN {
            if let Some(mut p) = plan_tightened(model, mission, f)? {
                with_loader_warnings(loaded, &mut p);
                out.push(Candidate {
                    label: tightened_label("the mean field's plan", mission, f),
                    plan: p,
                    extra: (),
                });
            }
        }
        // Second: the per-leg settings chosen against every member, seeded
        // with this group's plans (so a share and a merge see the same).
        if let Some(mut c) = scenario_candidate(model, loaded, &out)? {
            with_loader_warnings(loaded, &mut c.plan);
            out.insert(1, c);
        }
        Ok(out)
    });
    Generators {
        shared: vec![mean],
        member: Box::new(move |k| {
            let ens = ensemble_of(loaded)?;
            Ok(vec![Candidate {
                label: own_label(&ens.names()[k], "plan"),
                plan: plan(&ens.missions[k], &|| {})?,
                extra: (),
            }])
        }),
    }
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

/// A route candidate's group: it, then (when the plan allocates a
/// deadline or battery) it with the budget tightened by each of
/// [`TIGHTEN`]; every plan but the first given the loader's warnings
/// first and the routing's last, and the first too when `warn_first`
/// (the mean field's route has its own).
pub fn route_group(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    st: &RouteSettings,
    base: Candidate<RoutedMission>,
    warn_first: bool,
) -> Result<Vec<Candidate<RoutedMission>>, AppError> {
    let mut out = Vec::new();
    if super::route::allocates(loaded, st) {
        for &f in TIGHTEN {
            if let Some(p) = plan_tightened(model, &base.extra.mission, f)? {
                out.push(Candidate {
                    label: tightened_label(&base.label, &base.extra.mission, f),
                    plan: p,
                    extra: base.extra.clone(),
                });
            }
        }
    }
    out.insert(0, base);
    for c in out.iter_mut().skip(usize::from(!warn_first)) {
        with_loader_warnings(loaded, &mut c.plan);
        c.plan.warnings.extend(c.extra.warnings.iter().cloned());
    }
    Ok(out)
}

/// Member `k`'s own route (searched and planned in that member) and its
/// variants; none when the member has no route.
pub fn member_route_group(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    st: &RouteSettings,
    free: bool,
    k: usize,
) -> Result<Vec<Candidate<RoutedMission>>, AppError> {
    use crate::plan::route::{RouteProblem, route_mission};
    let ens = ensemble_of(loaded)?;
    // A member with no route offers no candidate.
    let Ok(r) = route_mission(&RouteProblem::of_mission(model, &ens.missions[k]), free, st) else {
        return Ok(Vec::new());
    };
    let plan = super::route::plan_of(model, loaded, &r, st)?;
    let base = Candidate {
        label: own_label(&ens.names()[k], "route"),
        plan,
        extra: r,
    };
    route_group(model, loaded, st, base, true)
}

/// The legs of `mission` (its own, in the mean field) built again in each
/// member's ocean, departing as they do there; `None` when some member
/// does not cover them.
fn member_missions_of(
    loaded: &LoadedMission,
    mission: &Mission,
) -> Result<Option<Vec<Mission>>, AppError> {
    use crate::plan::route::RouteField;
    let ens = ensemble_of(loaded)?;
    let mut out = Vec::with_capacity(ens.missions.len());
    for own in &ens.missions {
        let legs: Option<Vec<crate::plan::Leg>> = mission
            .legs
            .iter()
            .map(|l| {
                let mut g = own
                    .ocean
                    .leg(l.index, l.start, l.end, l.depth_cap_m, l.depart_s)?;
                (g.from, g.to) = (l.from.clone(), l.to.clone());
                Some(g)
            })
            .collect();
        let Some(legs) = legs else {
            return Ok(None);
        };
        out.push(Mission {
            legs,
            leg_caps_m: mission.leg_caps_m.clone(),
            ..own.clone()
        });
    }
    Ok(Some(out))
}

/// A route's legs with their settings chosen against every member
/// (`plan::ensemble_alloc`, the per-leg program `optimize` solves), seeded
/// with the plans of the route's group (`group`: the route as planned in
/// the mean field and its budget-tightened variants, the first the
/// reference); labelled `label`. `None` for one member, when a member does
/// not cover the legs, or when no allocation meets the constraints (the
/// choice among the other candidates then says why).
pub fn route_scenario_candidate(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    group: &[Candidate<RoutedMission>],
    label: &str,
) -> Result<Option<Candidate<RoutedMission>>, AppError> {
    use crate::plan::ensemble_alloc::{ScenarioError, scenario_plan};
    let Some(ens) = loaded.ensemble.as_ref().filter(|e| e.members.len() > 1) else {
        return Ok(None);
    };
    let Some(first) = group.first() else {
        return Ok(None);
    };
    let mean = &first.extra.mission;
    let Some(members) = member_missions_of(loaded, mean)? else {
        return Ok(None);
    };
    let plans: Vec<&Plan> = group.iter().map(|c| &c.plan).collect();
    let st = SearchSettings::default();
    match scenario_plan(model, mean, &members, &ens.members, &ens.goal, &plans, &st) {
        Ok(s) => {
            let mut plan = s.plan;
            with_loader_warnings(loaded, &mut plan);
            plan.warnings.extend(first.extra.warnings.iter().cloned());
            Ok(Some(Candidate {
                label: label.into(),
                plan,
                extra: first.extra.clone(),
            }))
        }
        Err(ScenarioError::Solver(e)) => Err(AppError::Allocation(e)),
        Err(_) => Ok(None),
    }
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
    use crate::plan::route::RouteProblem;
    use crate::plan::route::ensemble::{Members, route_mission_members};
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

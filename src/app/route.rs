//! `route`: the least-energy (or least-time) route of a loaded mission
//! through its water, as a plan; with the straight legs flown for
//! comparison, a fixed-depth least-time (GGS2-style) route flown by the
//! same leg cost, the plan.json document with its `route` section, and
//! the route map sampled from the same ocean.

use super::ensemble::{
    Candidate, Generators, Group, Judged, Origin, Share, choose_all, choose_merged, decide,
    judge_share, member_route_group, route_group,
};
use super::optimize::{PlanFile, PlanFiles, map_files, mission_model};
use super::{AppError, LoadedMission};
use crate::current::Ocean;
use crate::model::{AnyCycleModel, CycleModelKind};
use crate::plan::doc::{
    FixedDepthDoc, FixedDepthFlown, FixedDepthNone, NoneStatus, ObjectiveDoc, PlanDoc, RouteDoc,
    RouteWaypointDoc, SearchDoc, StraightDoc, plan_doc,
};
use crate::plan::route::{
    FixedDepthGlider, MARGIN_FRACTION, RouteError, RouteField, RouteObjective, RouteProblem,
    RouteSettings, RoutedMission, fixed_depth_time_route_avoiding, fly_straight, fly_waypoints,
    plan_routed, route_mission,
};
use crate::plan::{Objective, Plan, Position, RouteMode, SearchSettings, plan_mission};
use crate::render::map::{Overlays, PlanMap, Track, Walls};

/// Lattice spacings `route` accepts, km.
pub const RESOLUTION_KM: (f64, f64) = (0.01, 1000.0);

/// The largest turn penalty `--turn-penalty` accepts, metres per degree:
/// the mission's `route.turn_penalty_m_per_deg` range (its schema's
/// maximum) is the same.
pub const TURN_PENALTY_MAX_M_PER_DEG: f64 = 1000.0;

/// What to route, beside the mission.
#[derive(Debug, Clone)]
pub struct RouteRequest {
    /// The cycle model that costs the legs.
    pub model: CycleModelKind,
    /// Lattice spacing, km (`None`: the field's grid spacing).
    pub resolution_km: Option<f64>,
    /// Headings per lattice node: 16 or 32.
    pub headings: usize,
    /// What the route minimises.
    pub objective: RouteObjective,
    /// The turn penalty, metres of still-water track per degree of heading
    /// change, in [0, 1000] (`--turn-penalty`); `None`: the mission's
    /// `route.turn_penalty_m_per_deg`.
    pub turn_penalty_m_per_deg: Option<f64>,
    /// The mission's name in errors.
    pub mission_file: String,
}

/// A routed mission and what it is compared with.
#[derive(Debug, Clone)]
pub struct Routed {
    /// The route's plan (the loader's warnings first).
    pub plan: Plan,
    /// The straight legs' plan.
    pub straight: Plan,
    /// The route as the search and smoothing made it.
    pub routed: RoutedMission,
    /// The fixed-depth least-time (GGS2-style) route and the glider it
    /// assumed, or why there is none.
    pub fixed_route: Result<(RoutedMission, FixedDepthGlider), String>,
    /// That route's plan, or why there is none.
    pub fixed: Result<(Plan, FixedDepthGlider), String>,
    /// plan.json: the route's plan with its `route` section.
    pub doc: PlanDoc,
}

/// Routes a loaded mission (read with
/// [`WaterUse::Route`](crate::plan::WaterUse::Route), so its water covers
/// the lattice). `say` hears each step as it starts.
pub fn route(
    loaded: &LoadedMission,
    req: &RouteRequest,
    say: &dyn Fn(&str),
) -> Result<Routed, AppError> {
    route_picked(loaded, req, say, None)
}

/// `merge` of `route` shares: what [`route`] gives, from every share's
/// judged candidates.
pub fn route_merged(
    loaded: &LoadedMission,
    req: &RouteRequest,
    say: &dyn Fn(&str),
    judged: &[Judged],
) -> Result<Routed, AppError> {
    route_picked(loaded, req, say, Some(judged))
}

/// `route --members K/N`: the share's candidate routes flown in every
/// member (share 1 also the mean field's route and the straight legs).
pub fn route_share(
    loaded: &LoadedMission,
    req: &RouteRequest,
    say: &dyn Fn(&str),
    share: Share,
) -> Result<Vec<Judged>, AppError> {
    let model = mission_model(loaded, req.model, &req.mission_file)?;
    let st = settings(loaded, req)?;
    let free = loaded.mission.route == RouteMode::Free;
    let mean = if share.is_first() {
        say("route: searching the lattice");
        Some(mean_route(&model, loaded, free, &st, req)?)
    } else {
        None
    };
    let problem = RouteProblem::of_mission(&model, &loaded.mission);
    let straight = straight_of(&problem, &st, req)?;
    let straight_plan = straight_plan(&model, loaded, &straight, &st)?;
    say("route: the share's candidate routes, flown in every member of the ensemble");
    let g = generators(&model, loaded, &st, req, mean, &straight, &straight_plan);
    judge_share(&model, loaded, &g, share)
}

/// [`route`], or with `merged` its choice among the shares' judged
/// candidates (the mean field's route searched only when it is needed).
fn route_picked(
    loaded: &LoadedMission,
    req: &RouteRequest,
    say: &dyn Fn(&str),
    merged: Option<&[Judged]>,
) -> Result<Routed, AppError> {
    let model = mission_model(loaded, req.model, &req.mission_file)?;
    let st = settings(loaded, req)?;
    let problem = RouteProblem::of_mission(&model, &loaded.mission);
    let free = loaded.mission.route == RouteMode::Free;
    let need_mean = match merged {
        Some(j) => decide(loaded, j)?.origin == Origin::Shared { generator: 0 },
        None => true,
    };
    let mean = if need_mean {
        say("route: searching the lattice");
        Some(mean_route(&model, loaded, free, &st, req)?)
    } else {
        None
    };
    say("route: flying the straight legs for comparison");
    let straight = straight_of(&problem, &st, req)?;
    let straight_plan = straight_plan(&model, loaded, &straight, &st)?;
    let (plan, routed, ensemble_doc) = match (&loaded.ensemble, mean) {
        (None, Some((plan, routed))) => (plan, routed, None),
        (_, mean) => {
            say("route: flying candidate routes in every member of the ensemble");
            let g = generators(&model, loaded, &st, req, mean, &straight, &straight_plan);
            let (chosen, d) = match merged {
                None => choose_all(&model, loaded, &g)?,
                Some(j) => choose_merged(&model, loaded, &g, j)?,
            };
            (chosen.plan, chosen.extra, Some(d))
        }
    };
    say("route: a fixed-depth least-time (GGS2-style) route for comparison");
    let fixed_route = fixed_depth_route(&problem, loaded, &straight, &st);
    let fixed = match &fixed_route {
        Ok((r, glider)) => Ok((plan_of(&model, loaded, r, &st)?, *glider)),
        Err(e) => Err(e.clone()),
    };
    let mut doc = route_doc(&plan, &straight_plan, &fixed, &routed, loaded, &st, &model)?;
    doc.ensemble = ensemble_doc;
    Ok(Routed {
        plan,
        straight: straight_plan,
        routed,
        fixed_route,
        fixed,
        doc,
    })
}

/// The candidates of a route against an ensemble, in order: shared, the
/// mean field's route (`mean`, or searched when not given) and the
/// straight legs, each with its budget-tightened variants; per member,
/// its own route and variants.
fn generators<'a>(
    model: &'a AnyCycleModel,
    loaded: &'a LoadedMission,
    st: &'a RouteSettings,
    req: &'a RouteRequest,
    mean: Option<(Plan, RoutedMission)>,
    straight: &'a RoutedMission,
    straight_plan: &'a Plan,
) -> Generators<'a, RoutedMission> {
    let free = loaded.mission.route == RouteMode::Free;
    let mean: Group<'a, RoutedMission> = Box::new(move || {
        let (plan, extra) = match &mean {
            Some(m) => m.clone(),
            None => mean_route(model, loaded, free, st, req)?,
        };
        let label = "the mean field's route".into();
        route_group(model, loaded, st, Candidate { label, plan, extra }, false)
    });
    let straight: Group<'a, RoutedMission> = Box::new(move || {
        let c = Candidate {
            label: "the straight legs".into(),
            plan: straight_plan.clone(),
            extra: straight.clone(),
        };
        route_group(model, loaded, st, c, true)
    });
    // Searched against every member on one lattice (needs them all: a
    // shared group, made by share 1).
    // Second in the group: its legs' settings chosen against the members
    // (seeded with the group's plans, so a share and a merge see the same).
    let members: Group<'a, RoutedMission> = Box::new(move || {
        let Some(c) = super::ensemble::members_route(model, loaded, st, free)? else {
            return Ok(Vec::new());
        };
        let mut out = route_group(model, loaded, st, c, true)?;
        let label = "the route searched against the members, settings against the members";
        if let Some(s) = super::ensemble::route_scenario_candidate(model, loaded, &out, label)? {
            out.insert(1, s);
        }
        Ok(out)
    });
    Generators {
        shared: vec![mean, members, straight],
        member: Box::new(move |k| member_route_group(model, loaded, st, free, k)),
    }
}

/// The route searched and planned in the mission's own (or the
/// ensemble's mean) field, with the loader's warnings first, then the
/// routing's and, when the straight legs cross a no-go zone, that.
fn mean_route(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    free: bool,
    st: &RouteSettings,
    req: &RouteRequest,
) -> Result<(Plan, RoutedMission), AppError> {
    let problem = RouteProblem::of_mission(model, &loaded.mission);
    let routed = route_mission(&problem, free, st).map_err(|e| match e {
        RouteError::Lattice(message) => AppError::Mission {
            file: req.mission_file.clone(),
            message,
        },
        e @ RouteError::TooLarge { .. } => match req.resolution_km {
            Some(k) => AppError::Argument {
                flag: "--resolution-km".into(),
                message: format!("{k}: {e}"),
            },
            None => AppError::Mission {
                file: req.mission_file.clone(),
                message: format!("{e} (with --resolution-km)"),
            },
        },
        e @ RouteError::NoRoute { .. } => AppError::NoRoute(e.to_string()),
    })?;
    let mut plan = plan_of(model, loaded, &routed, st)?;
    // The loader's warnings (assumed units, a start past the forecast)
    // first, as `optimize` puts them.
    plan.warnings.splice(0..0, loaded.warnings.iter().cloned());
    plan.warnings.extend(routed.warnings.iter().cloned());
    if let Some(why) =
        crate::plan::zones::straight_leg_crossing(&loaded.mission.legs, &loaded.mission.zones)
    {
        plan.warnings.push(format!(
            "the straight legs are compared for reference only: {why}"
        ));
    }
    Ok((plan, routed))
}

/// The straight legs flown by the leg cost.
fn straight_of(
    problem: &RouteProblem<'_, AnyCycleModel, Ocean>,
    st: &RouteSettings,
    req: &RouteRequest,
) -> Result<RoutedMission, AppError> {
    fly_straight(problem, st).map_err(|e| AppError::Mission {
        file: req.mission_file.clone(),
        message: e.to_string(),
    })
}

/// The lattice settings of a request: its spacing and headings checked.
fn settings(loaded: &LoadedMission, req: &RouteRequest) -> Result<RouteSettings, AppError> {
    let resolution_m = match req.resolution_km {
        None => None,
        Some(k) if k.is_finite() && k >= RESOLUTION_KM.0 && k <= RESOLUTION_KM.1 => Some(k * 1e3),
        Some(k) => {
            return Err(AppError::Argument {
                flag: "--resolution-km".into(),
                message: format!(
                    "{k}: must be a finite number in [{}, {}]",
                    RESOLUTION_KM.0, RESOLUTION_KM.1
                ),
            });
        }
    };
    if req.headings != 16 && req.headings != 32 {
        return Err(AppError::Argument {
            flag: "--headings".into(),
            message: format!("{}: the lattice has 16 or 32 headings", req.headings),
        });
    }
    // The flag overrides the mission; its range is the mission field's.
    let turn_penalty_m_per_deg = match req.turn_penalty_m_per_deg {
        None => loaded.turn_penalty_m_per_deg,
        Some(p) if p.is_finite() && (0.0..=TURN_PENALTY_MAX_M_PER_DEG).contains(&p) => p,
        Some(p) => {
            return Err(AppError::Argument {
                flag: "--turn-penalty".into(),
                message: format!(
                    "{p}: must be metres per degree in [0, {TURN_PENALTY_MAX_M_PER_DEG}]"
                ),
            });
        }
    };
    Ok(RouteSettings {
        resolution_m,
        headings: req.headings,
        // The lattice's walls keep the clearance the legs keep.
        altitude_m: loaded.mission.ocean.altitude_m,
        objective: req.objective,
        turn_penalty_m_per_deg,
        ..RouteSettings::default()
    })
}

/// The straight legs' plan: flown at the settings the leg cost chose, or
/// (a deadline or battery with the energy objective) allocated by
/// `plan_mission` on the mission's own legs.
fn straight_plan(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    straight: &RoutedMission,
    st: &RouteSettings,
) -> Result<Plan, AppError> {
    if allocates(loaded, st) {
        plan_of_mission(model, &loaded.mission)
    } else {
        Ok(plan_routed(model, straight))
    }
}

/// Whether plans are allocated by `plan_mission` (a deadline or a battery
/// with the energy objective) rather than flown at the leg cost's settings.
pub(super) fn allocates(loaded: &LoadedMission, st: &RouteSettings) -> bool {
    !matches!(loaded.mission.objective, Objective::Energy) && st.objective == RouteObjective::Energy
}

/// One routed mission's plan, as [`plans`] makes it.
pub(super) fn plan_of(
    model: &AnyCycleModel,
    loaded: &LoadedMission,
    r: &RoutedMission,
    st: &RouteSettings,
) -> Result<Plan, AppError> {
    if allocates(loaded, st) {
        return plan_of_mission(model, &r.mission);
    }
    Ok(plan_routed(model, r))
}

/// A mission's plan allocated by `plan_mission` (a deadline or a battery).
fn plan_of_mission(model: &AnyCycleModel, m: &crate::plan::Mission) -> Result<Plan, AppError> {
    plan_mission(model, m, &SearchSettings::default(), &|| {})
        .map_err(|e| AppError::Allocation(e.to_string()))
}

/// The route a fixed-depth, least-time planner (GGS2-style) would give:
/// A* on travel time over the depth-averaged current to the mission's
/// baseline dive depth at the baseline's horizontal speed, on the lattice
/// glider-plan's route uses, for each pair it routes (leaving when the
/// straight legs do); its waypoints then flown by the same leg cost as the
/// straight legs. `Err` says why there is none.
fn fixed_depth_route(
    problem: &RouteProblem<'_, AnyCycleModel, Ocean>,
    loaded: &LoadedMission,
    straight: &RoutedMission,
    st: &RouteSettings,
) -> Result<(RoutedMission, FixedDepthGlider), String> {
    let m = &loaded.mission;
    let b = &m.baseline;
    let glider = FixedDepthGlider {
        least_depth_m: m.bounds.depth_m.0,
        depth_m: b.depth_m.min(m.bounds.depth_m.1),
        speed_mps: b.descent.speed_mps * b.descent.gamma_rad.cos(),
    };
    let (Some(first), Some(last)) = (m.legs.first(), m.legs.last()) else {
        return Err("the mission has no legs".into());
    };
    let t0 = m.start_s.unwrap_or(0.0);
    let pairs: Vec<(Position, Position, f64, f64)> = if loaded.mission.route == RouteMode::Free {
        let cap = loaded
            .mission
            .leg_caps_m
            .iter()
            .copied()
            .fold(0.0, f64::max);
        vec![(first.start, last.end, cap, t0)]
    } else {
        m.legs
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let cap = loaded
                    .mission
                    .leg_caps_m
                    .get(k)
                    .copied()
                    .unwrap_or(l.depth_cap_m);
                (
                    l.start,
                    l.end,
                    cap,
                    straight.depart_s.get(k).copied().unwrap_or(t0),
                )
            })
            .collect()
    };
    let mut waypoints = vec![first.start];
    let mut caps = Vec::new();
    for (from, to, cap, t) in pairs {
        let path =
            fixed_depth_time_route_avoiding(problem.field, from, to, &glider, t, st, &m.zones)
                .map_err(|e| e.to_string())?;
        // The lattice's end nodes stand for the exact waypoints.
        let inner = &path[1..path.len().saturating_sub(1).max(1)];
        waypoints.extend_from_slice(inner);
        waypoints.push(to);
        caps.extend(std::iter::repeat_n(cap, inner.len() + 1));
    }
    let flown = fly_waypoints(problem, &waypoints, &caps, st).map_err(|e| e.to_string())?;
    Ok((flown, glider))
}

/// What `route` saves against `straight`, percent (`None` where either is unknown).
pub fn saving(straight: Option<f64>, route: Option<f64>) -> Option<f64> {
    let (s, r) = (straight?, route?);
    (s > 0.0).then(|| 100.0 * (s - r) / s)
}

/// plan.json of a route: the route's plan with a `route` section (the
/// straight legs and the saving, the GGS2-style route, the routed
/// waypoints and what the search did).
fn route_doc(
    plan: &Plan,
    straight: &Plan,
    fixed: &Result<(Plan, FixedDepthGlider), String>,
    routed: &RoutedMission,
    loaded: &LoadedMission,
    st: &RouteSettings,
    model: &AnyCycleModel,
) -> Result<PlanDoc, AppError> {
    let mut doc = plan_doc(plan, &loaded.vehicle.name, model.kind().name());
    // Which forecast the route was searched in: the files, the box and
    // the time steps read, as `optimize` states it.
    doc.current_source = Some(loaded.current_source_doc()?);
    let (names, _) = routed_tags(routed);
    let waypoints: Vec<RouteWaypointDoc> = track(&routed.mission.legs)
        .into_iter()
        .zip(&routed.waypoint_of)
        .zip(names)
        .map(|((p, of), name)| {
            let (lat, lon, x_m, y_m) = match p {
                Position::LatLon { lat_deg, lon_deg } => (Some(lat_deg), Some(lon_deg), None, None),
                Position::Local { x_m, y_m } => (None, None, Some(x_m), Some(y_m)),
            };
            RouteWaypointDoc {
                lat,
                lon,
                mission_waypoint: *of,
                name: Some(name),
                x_m,
                y_m,
            }
        })
        .collect();
    let searches: Vec<SearchDoc> = routed
        .pairs
        .iter()
        .map(|r| {
            let s = &r.stats;
            SearchDoc {
                edges_costed: s.edges_costed,
                heuristic_per_m: s.lower_bound_per_m,
                lattice_cols: s.cols,
                lattice_cost: s.lattice_cost,
                lattice_edges: s.lattice_edges,
                lattice_rows: s.rows,
                legs: r.route.waypoints.len() - 1,
                nodes_expanded: s.expanded,
                route_cost: s.route_cost,
                smoothed: s.smoothed,
                spacing_m: [s.spacing_m.0, s.spacing_m.1],
                table_cost: s.table_cost,
                walls: s.walls,
            }
        })
        .collect();
    doc.route = Some(RouteDoc {
        energy_saving_percent: saving(straight.energy_j, plan.energy_j),
        fixed_depth: match fixed {
            Ok((f, g)) => FixedDepthDoc::Flown(FixedDepthFlown {
                depth_m: g.depth_m,
                distance_m: f.distance_m,
                energy_j: f.energy_j,
                energy_saving_percent: saving(f.energy_j, plan.energy_j),
                legs: f.legs.len(),
                planner: "least time at one dive depth and one speed (GGS2-style), flown by the same leg cost".into(),
                speed_mps: g.speed_mps,
                status: f.status.into(),
                time_s: f.time_s,
                time_saving_percent: saving(f.time_s, plan.time_s),
            }),
            Err(why) => FixedDepthDoc::None(FixedDepthNone {
                reason: why.clone(),
                status: NoneStatus::None,
            }),
        },
        free: loaded.mission.route == RouteMode::Free,
        headings: st.headings,
        objective: match st.objective {
            RouteObjective::Energy => ObjectiveDoc::Energy,
            RouteObjective::Time => ObjectiveDoc::Time,
        },
        searches,
        straight: StraightDoc {
            distance_m: straight.distance_m,
            energy_j: straight.energy_j,
            status: straight.status.into(),
            time_s: straight.time_s,
        },
        time_saving_percent: saving(straight.time_s, plan.time_s),
        turn_penalty_m_per_deg: st.turn_penalty_m_per_deg,
        waypoints,
    });
    Ok(doc)
}

/// The files of a route `want` asks for (GeoJSON, KML, GPX, map,
/// report), as `optimize` makes them of a plan, with the route's map (the
/// straight legs, the GGS2-style route, shoals) and its waypoint names
/// (the mission's; the turning points the route added numbered).
pub fn route_files(
    want: &PlanFiles,
    r: &Routed,
    loaded: &LoadedMission,
    json: &serde_json::Value,
) -> Result<Vec<(PlanFile, Vec<u8>)>, AppError> {
    let (names, radii) = routed_tags(&r.routed);
    let mut map = route_plan_map(r, loaded, &names, radii);
    if let Some(shade) = &want.agreement {
        map = map.with_agreement(shade.clone());
    }
    map_files(want, loaded, &map, json)
}

/// The box a route map shows, in the field's frame, and its sampling.
struct MapFrame {
    /// Lower corner (first axis, second axis).
    lo: (f64, f64),
    /// Upper corner.
    hi: (f64, f64),
    /// Metres per frame unit on each axis.
    unit: (f64, f64),
    /// The side of a wall cell, m (100 along the longer side).
    cell_m: f64,
    /// Where the field has data.
    extent: Option<((f64, f64), (f64, f64))>,
    /// Whether the positions are lat/lon.
    latlon: bool,
}

impl MapFrame {
    /// The box round the tracks: each side padded by a tenth and the
    /// narrow axis up to half the wide one, then widened as far as the
    /// route search's lattice reaches (its default margin beyond the
    /// tracks), so land and shoals the search went around are drawn whole;
    /// a field larger than that (a basin-wide grid) is not drawn whole.
    fn round(tracks: &[&[Position]], ocean: &Ocean) -> MapFrame {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for p in tracks.iter().flat_map(|t| t.iter()) {
            let (a, b) = p.coords();
            lo = (lo.0.min(a), lo.1.min(b));
            hi = (hi.0.max(a), hi.1.max(b));
        }
        let first = tracks[0][0];
        let unit = match first {
            Position::LatLon { lat_deg, .. } => {
                let m = crate::plan::route::lattice::metres_per_degree();
                (m, m * lat_deg.to_radians().cos().max(0.05))
            }
            Position::Local { .. } => (1.0, 1.0),
        };
        let (w0, w1) = ((hi.0 - lo.0) * unit.0, (hi.1 - lo.1) * unit.1);
        let side = 0.5 * w0.max(w1).max(1.0);
        let pad = |w: f64, u: f64| (0.1 * w).max(0.5 * (side - w)).max(0.0) / u;
        let (p0, p1) = (pad(w0, unit.0), pad(w1, unit.1));
        let track = (lo, hi);
        let (mut lo, mut hi) = ((lo.0 - p0, lo.1 - p1), (hi.0 + p0, hi.1 + p1));
        let extent = RouteField::extent(ocean);
        if let Some(((a0, a1), (b0, b1))) = extent {
            let reach = MARGIN_FRACTION * w0.max(w1);
            let (r0, r1) = (reach / unit.0, reach / unit.1);
            let (t_lo, t_hi) = track;
            let (c0, c1) = (a0.max(t_lo.0 - r0), a1.min(t_hi.0 + r0));
            let (d0, d1) = (b0.max(t_lo.1 - r1), b1.min(t_hi.1 + r1));
            (lo, hi) = ((c0.min(lo.0), d0.min(lo.1)), (c1.max(hi.0), d1.max(hi.1)));
        }
        let cell_m = ((hi.0 - lo.0) * unit.0).max((hi.1 - lo.1) * unit.1) / 100.0;
        MapFrame {
            lo,
            hi,
            unit,
            cell_m,
            extent,
            latlon: matches!(first, Position::LatLon { .. }),
        }
    }

    /// A wall cell's size in frame units.
    fn cell(&self) -> (f64, f64) {
        (self.cell_m / self.unit.0, self.cell_m / self.unit.1)
    }

    /// The position at frame coordinates (`a`, `b`).
    fn at(&self, a: f64, b: f64) -> Position {
        if self.latlon {
            Position::LatLon {
                lat_deg: a,
                lon_deg: b,
            }
        } else {
            Position::Local { x_m: a, y_m: b }
        }
    }

    /// Land, water shallower than `least_m` and water shallower than
    /// `deepest_m` (the floor limits the dive there) at the centre of every
    /// wall cell inside the field.
    fn walls(&self, ocean: &Ocean, least_m: f64, deepest_m: f64) -> Walls {
        let (lo, hi, cell) = (self.lo, self.hi, self.cell());
        let inside = |a: f64, b: f64| {
            self.extent
                .is_none_or(|((a0, a1), (b0, b1))| a >= a0 && a <= a1 && b >= b0 && b <= b1)
        };
        let (mut land, mut shallow, mut floor) = (Vec::new(), Vec::new(), Vec::new());
        let n = |w: f64, c: f64| ((w / c).ceil() as usize).max(1);
        for i in 0..n(hi.0 - lo.0, cell.0) {
            for j in 0..n(hi.1 - lo.1, cell.1) {
                let (a, b) = (
                    lo.0 + (i as f64 + 0.5) * cell.0,
                    lo.1 + (j as f64 + 0.5) * cell.1,
                );
                if !inside(a, b) {
                    continue;
                }
                let p = self.at(a, b);
                match (ocean.local(&p), ocean.water_depth_m(&p)) {
                    (None, _) => land.push(p),
                    (Some(_), Some(d)) if d < least_m => shallow.push(p),
                    (Some(_), Some(d)) if d < deepest_m => floor.push(p),
                    _ => {}
                }
            }
        }
        Walls {
            land,
            shallow,
            floor,
            cell,
            deepest_m,
        }
    }
}

/// The waypoints of a track of legs: each start, then the last end.
fn track(legs: &[crate::plan::Leg]) -> Vec<Position> {
    let mut pts: Vec<Position> = legs.iter().map(|l| l.start).collect();
    pts.extend(legs.last().map(|l| l.end));
    pts
}

/// The names of the route's waypoints and their arrival radii, m, as
/// routing tagged its legs: the mission's names and radii, the turning
/// points named from the waypoint before them (`West+1`), every radius at
/// most half of the leg after it.
fn routed_tags(r: &RoutedMission) -> (Vec<String>, Vec<Option<f64>>) {
    let legs = &r.mission.legs;
    legs.first()
        .map(|l| &l.from)
        .into_iter()
        .chain(legs.iter().map(|l| &l.to))
        .map(|t| (t.name.clone(), t.radius_m))
        .unzip()
}

/// The route's map (also the report's): the route's plan as `optimize`
/// draws it (lat/lon in true aspect, legs coloured by energy, named
/// waypoints, arrival circles, leg numbers, current arrows at the planned
/// depth, scale bar), with the straight legs dashed over it, the
/// GGS2-style route, and land and water too shallow to dive on a 100-cell
/// grid along the longer side of the routes' box.
pub fn route_plan_map<'a>(
    r: &'a Routed,
    loaded: &'a LoadedMission,
    names: &'a [String],
    radii: Vec<Option<f64>>,
) -> PlanMap<'a> {
    let m = &loaded.mission;
    let ocean = &*m.ocean;
    let straight = track(&m.legs);
    let route = track(&r.routed.mission.legs);
    let fixed = r.fixed_route.as_ref().ok();
    let fixed_track = fixed.map_or_else(Vec::new, |(f, _)| track(&f.mission.legs));
    let frame = MapFrame::round(&[&straight, &route, &fixed_track], ocean);
    let least_m = m.bounds.depth_m.0 + ocean.altitude_m;
    let deepest_m = m.bounds.depth_m.1 + ocean.altitude_m;
    let walls = frame.walls(ocean, least_m, deepest_m);
    let mut tracks = vec![Track {
        label: "straight legs".into(),
        points: straight,
        dashed: true,
    }];
    if let Some((_, g)) = fixed {
        tracks.push(Track {
            label: format!(
                "fixed-depth least-time route (GGS2-style, {:.0} m)",
                g.depth_m
            ),
            points: fixed_track,
            dashed: false,
        });
    }
    let mut map = PlanMap::new(&r.plan, names, &m.ocean.field).with_overlays(Overlays {
        tracks,
        walls,
        zones: super::optimize::map_zones(m),
    });
    map.title = format!(
        "{}: route (energy per km), straight legs, GGS2-style",
        m.name
    );
    map.radii_m = radii;
    map.label_unnamed = false;
    map.unlabelled = r.routed.waypoint_of.iter().map(Option::is_none).collect();
    map
}

//! `glider_plan.leg_cost` and `glider_plan.optimize_leg`: the leg cost and
//! the per-leg optimizer for a leg given by its length and its current
//! (uniform, or a profile against depth).

use glider::app::IoError;
use glider::app::columns::{FLIGHT_NUMBERS, flight_json, flight_numbers};
use glider::current::{Current, CurrentError, DepthProfile, LocalCurrent};
use glider::model::ranges;
use glider::model::{CycleConditions, CycleModel, Margins, MarginsKept};
use glider::plan::{
    Leg, LegProblem, SearchBounds, SearchSettings, fly_leg, optimize_leg as search,
};
use glider::sweep::AxisKind;
use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{
    Col, Converted, fill, point_error, put, real_array, to_numpy, with_cycle_args,
};
use crate::errors::{detached, value_error};
use crate::json;
use crate::vehicle::{Vehicle, model_kind};

/// A `margins=` argument as a mission's `margins` object, read by the
/// mission loader's own steps in its order (serde, the schema's ranges,
/// the check against the vehicle's limits), so a bad value gets the
/// loader's message under the loader's path (`margins.r_p1_m`). `None` is a
/// mission without `margins`: the defaults, checked against the vehicle
/// as the loader checks them.
fn margins(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
    vehicle: &glider::model::Vehicle,
) -> PyResult<Margins> {
    let bad = |path: &str, message: &str| {
        let sep = if path.is_empty() { "" } else { "." };
        value_error(format!("field `margins{sep}{path}`: {message}"))
    };
    let m = match obj {
        None => Margins::default(),
        Some(obj) => {
            let text = json::dumps(py, obj)?;
            let m: Margins =
                glider::app::read::parse_explained(&text, "margins").map_err(|e| match e {
                    IoError::Parse { path, message, .. } => bad(&path, &message),
                    other => value_error(other.to_string()),
                })?;
            let raw: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| bad("", &e.to_string()))?;
            ranges::check::<Margins>(&raw).map_err(|e| bad(e.path(), e.message()))?;
            m
        }
    };
    m.validate(&vehicle.limits)
        .map_err(|e| bad(e.path(), e.message()))?;
    Ok(m)
}

/// `margins_kept`'s numbers, by name (plan.json's names; NaN for null).
const KEPT_NUMBERS: [&str; 6] = [
    "ballast_kg",
    "ballast_fraction",
    "r_p1_m",
    "attack_deg",
    "depth_rating_m",
    "depth_rating_fraction",
];

/// The numbers of one phase's [`MarginsKept`] at [`KEPT_NUMBERS`], NaN
/// where plan.json has null (no stall limit, no rating, no steady glide).
fn kept_numbers(k: &Option<MarginsKept>) -> [f64; 6] {
    let nan = f64::NAN;
    k.as_ref().map_or([nan; 6], |k| {
        [
            k.ballast_kg,
            k.ballast_fraction,
            k.r_p1_m,
            k.attack_deg.unwrap_or(nan),
            k.depth_rating_m.unwrap_or(nan),
            k.depth_rating_fraction.unwrap_or(nan),
        ]
    })
}

/// The library's names for a profile's parts, and the arguments that hold them.
const PROFILE_NAMES: [(&str, &str); 3] = [
    ("current.depth_m", "current_depth_m"),
    ("current.north_mps", "current_along_mps"),
    ("current.east_mps", "current_across_mps"),
];

/// A profile current from 1-D depth, along-track and across-track arrays
/// (the leg runs north in the library's frame: along = north, across = east).
fn profile(
    py: Python<'_>,
    depth: &Bound<'_, PyAny>,
    along: &Bound<'_, PyAny>,
    across: &Bound<'_, PyAny>,
) -> PyResult<LocalCurrent> {
    let vec = |name: &str, v: &Bound<'_, PyAny>| -> PyResult<Vec<f64>> {
        let a = real_array(py, name, v)?;
        if a.ndim() != 1 {
            return Err(value_error(format!(
                "field `{name}`: a profile is 1-D, got {} dimensions",
                a.ndim()
            )));
        }
        Ok(a.readonly().as_array().iter().copied().collect())
    };
    let p = DepthProfile::new(
        vec("current_depth_m", depth)?,
        vec("current_along_mps", along)?,
        vec("current_across_mps", across)?,
        "current",
    )
    .map_err(|e| {
        let CurrentError::Invalid { path, message } = e;
        let path = PROFILE_NAMES
            .iter()
            .find_map(|(lib, arg)| path.strip_prefix(lib).map(|rest| format!("{arg}{rest}")))
            .unwrap_or(path);
        value_error(format!("field `{path}`: {message}"))
    })?;
    Ok(LocalCurrent::Blend(vec![(1.0, p)]))
}

/// Energy and time to fly straight legs at given cycle settings through a
/// current, for every point of the broadcast inputs (the leg cost the
/// planner minimises, for route planners and other tools to embed).
///
/// - ``length_m``: leg length, m;
/// - ``current_along_mps``, ``current_across_mps``: depth-averaged current
///   along the track and across it (positive to starboard), m/s; broadcast
///   with the rest, or, with ``current_depth_m`` (1-D, m, increasing), the
///   current at those depths as 1-D arrays of the same length (a profile
///   shared by every point, linear between depths: each dive feels its
///   average over 0..depth_m);
/// - ``speed_mps``, ``gamma_deg``, ``depth_m``, ``speed_ascent_mps``,
///   ``gamma_ascent_deg``, ``current_down_mps``, ``t_add_s``, ``t_com_s``,
///   ``model``: the cycle, as in ``evaluate``;
/// - ``margins``: the reserves kept on the vehicle's limits, a dict as a
///   mission's ``margins`` object (docs/margins.md): ``ballast_fraction``
///   (default 0.1), ``r_p1_m`` (m, default 0.002), ``depth_rating_fraction``
///   (default 0.05), ``altitude_m`` (m, default 20; no sea floor here, so
///   unused); a missing field takes its default, so ``None`` (a mission
///   without ``margins``) and ``{}`` both plan with the defaults, as
///   ``optimize`` does. ``{"ballast_fraction": 0, "r_p1_m": 0,
///   "depth_rating_fraction": 0}`` costs on the bare limits, as
///   ``evaluate`` does.
///
/// Returns a dict named as a plan file's leg: ``feasible`` (bool),
/// ``reason`` (None, or why the setting cannot fly the leg within the
/// margins), ``cycles``, ``time_s`` (s, with surface time), ``energy_j``
/// (J), ``energy_breakdown_j`` (by unit, J), ``cycle_time_s``,
/// ``cycle_energy_j``, ``ground_speed_mps`` (length over gliding time),
/// and ``descent``/``ascent`` with ``heading_deg`` (relative to the track,
/// clockwise, 0..360: the crab angle), ``ground_speed_mps`` and
/// ``margins_kept`` (what the phase keeps on the vehicle's true limits:
/// ``ballast_kg``, ``ballast_fraction``, ``r_p1_m`` in m, ``attack_deg``,
/// ``depth_rating_m``, ``depth_rating_fraction``; NaN where a plan file has
/// null: no stall limit, no rating). Where a setting cannot fly the leg,
/// ``energy_j``, ``time_s`` and ``cycles`` are +inf (an infinite cost) and
/// the other numbers NaN.
///
/// Raises ``ValueError`` naming the field and index of a bad value
/// (``field `margins.r_p1_m`: ...`` with the mission loader's message for
/// a bad margin).
#[pyfunction]
#[pyo3(signature = (vehicle, length_m, current_along_mps, current_across_mps, speed_mps,
    gamma_deg, depth_m, *, speed_ascent_mps=None, gamma_ascent_deg=None, current_depth_m=None,
    current_down_mps=None, t_add_s=None, t_com_s=None, model="paper", margins=None))]
#[allow(clippy::too_many_arguments)]
pub fn leg_cost<'py>(
    py: Python<'py>,
    vehicle: &Vehicle,
    length_m: &Bound<'py, PyAny>,
    current_along_mps: &Bound<'py, PyAny>,
    current_across_mps: &Bound<'py, PyAny>,
    speed_mps: &Bound<'py, PyAny>,
    gamma_deg: &Bound<'py, PyAny>,
    depth_m: &Bound<'py, PyAny>,
    speed_ascent_mps: Option<&Bound<'py, PyAny>>,
    gamma_ascent_deg: Option<&Bound<'py, PyAny>>,
    current_depth_m: Option<&Bound<'py, PyAny>>,
    current_down_mps: Option<&Bound<'py, PyAny>>,
    t_add_s: Option<&Bound<'py, PyAny>>,
    t_com_s: Option<&Bound<'py, PyAny>>,
    model: &str,
    margins: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = model_kind(model)?;
    let margins = self::margins(py, margins, &vehicle.inner)?;
    let planner = vehicle.planning_model(kind, margins)?;
    let m = &*planner;
    let shared = match current_depth_m {
        Some(d) => Some(profile(py, d, current_along_mps, current_across_mps)?),
        None => None,
    };
    let uniform = shared.is_none();
    let lead = [
        ("length_m", Some(length_m)),
        ("current_along_mps", uniform.then_some(current_along_mps)),
        ("current_across_mps", uniform.then_some(current_across_mps)),
    ];
    let cycle = [
        Some(speed_mps),
        Some(gamma_deg),
        Some(depth_m),
        speed_ascent_mps,
        gamma_ascent_deg,
        current_down_mps,
        t_add_s,
        t_com_s,
    ];
    let converted = Converted::new(py, &with_cycle_args(&lead, cycle))?;
    let b = converted.broadcast()?;
    let zero = Col::Const(0.0);
    let c = &b.cols;
    let get = |k: usize| c[k].as_ref().unwrap_or(&zero);
    let nf = FLIGHT_NUMBERS.len();
    let nk = KEPT_NUMBERS.len();
    // Costs that are infinite where the leg cannot be flown.
    let infinite = ["cycles", "time_s", "energy_j"].map(|p| {
        FLIGHT_NUMBERS
            .iter()
            .position(|q| *q == p)
            .unwrap_or_default()
    });
    let table = detached(py, "leg_cost", || {
        fill(b.n, (nf + 2 * nk, 1, 1), |i, j, cols| {
            let current = match &shared {
                Some(p) => p.clone(),
                None => LocalCurrent::Uniform(Current {
                    north_mps: get(1).at(i),
                    east_mps: get(2).at(i),
                }),
            };
            let leg = Leg::straight(get(0).at(i), current, f64::INFINITY)
                .map_err(|e| format!("field `{}`: {}", e.path(), e.message()))?;
            let case = b.cycle_case(3, i);
            let (s, cond) = case.setting_for(m)?;
            match fly_leg(m, &leg, &s, &cond) {
                Ok(f) => {
                    let kept = f.margins_kept.iter().flat_map(kept_numbers);
                    let numbers = flight_numbers(&f).map(|v| v.unwrap_or(f64::NAN));
                    for (col, v) in cols.numbers.iter_mut().zip(numbers.into_iter().chain(kept)) {
                        col[j] = v;
                    }
                    cols.flags[0][j] = true;
                }
                Err(why) => {
                    for (k, col) in cols.numbers.iter_mut().enumerate() {
                        col[j] = if infinite.contains(&k) {
                            f64::INFINITY
                        } else {
                            f64::NAN
                        };
                    }
                    cols.texts[0][j] = Some(why.to_string());
                }
            }
            Ok(())
        })
    })?
    .map_err(|e| point_error("leg_cost", &b.shape, e))?;

    let out = PyDict::new(py);
    let mut flags = table.flags;
    put(&out, "feasible", to_numpy(py, flags.remove(0), &b.shape)?)?;
    let reasons = table.texts.into_iter().next().unwrap_or_default();
    put(&out, "reason", object_array(py, reasons, &b.shape)?)?;
    let kept = ["descent", "ascent"]
        .into_iter()
        .flat_map(|p| KEPT_NUMBERS.map(|k| format!("{p}.margins_kept.{k}")));
    let paths = FLIGHT_NUMBERS.map(String::from).into_iter().chain(kept);
    for (path, col) in paths.zip(table.numbers) {
        put(&out, &path, to_numpy(py, col, &b.shape)?)?;
    }
    Ok(out)
}

/// Strings (or None) as a NumPy object array of `shape` (the object itself
/// for shape `()`).
fn object_array<'py>(
    py: Python<'py>,
    v: Vec<Option<String>>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    if shape.is_empty() {
        return Ok(v.into_iter().next().flatten().into_pyobject(py)?.into_any());
    }
    let np = py.import("numpy")?;
    let list = pyo3::types::PyList::new(py, v)?;
    let a = np.call_method1("empty", (list.len(), np.getattr("object_")?))?;
    a.call_method1("__setitem__", (pyo3::types::PySlice::full(py), list))?;
    a.call_method1("reshape", (pyo3::types::PyTuple::new(py, shape)?,))
}

/// The least-energy setting for a straight leg through a current: the
/// planner's per-leg search (a grid, then Nelder-Mead), for one leg.
///
/// - ``length_m``, ``current_along_mps``, ``current_across_mps``,
///   ``current_depth_m``: the leg and its current, as in ``leg_cost`` (one
///   leg: numbers, or 1-D profiles with ``current_depth_m``);
/// - ``speed_mps``, ``gamma_deg``, ``depth_m``: the search box, (min, max)
///   in m/s, degrees and m (a mission's ``bounds``; min = max fixes one);
/// - ``symmetric``: one speed and |gamma| for both phases;
/// - ``current_down_mps`` (m/s), ``t_add_s``, ``t_com_s`` (s): as in
///   ``evaluate``;
/// - ``time_weight_w``: price of time, W (J per s): minimises energy +
///   time_weight_w x time; 0 minimises energy alone;
/// - ``model``: ``"paper"`` or ``"depth-resolved"``;
/// - ``margins``: the reserves kept on the vehicle's limits, as in
///   ``leg_cost`` (a mission's ``margins`` object; ``None`` or ``{}``: the
///   mission defaults, 10% of the ballast range, 2 mm of battery travel at
///   each end, 5% of the rated depth). The search stops at the rated depth
///   less its margin, as ``optimize`` does.
///
/// Returns the leg as a plan file writes it, the same numbers as
/// ``glider-plan optimize`` of the one-leg mission: ``feasible`` True,
/// ``reason`` None, ``depth_m``, ``descent``/``ascent`` (``speed_mps``,
/// ``gamma_deg``, ``pitch_deg``, ``attack_deg``, ``ballast_kg``,
/// ``oil_ml``, ``r_p1_m``, ``heading_deg`` relative to the track,
/// ``vertical_speed_mps``, ``ground_speed_mps``, ``margins_kept``),
/// ``cycle_time_s``, ``cycle_energy_j``, ``cycles``, ``time_s``,
/// ``energy_j``, ``energy_breakdown_j``, ``ground_speed_mps``; or
/// ``{"feasible": False, "reason": ...}`` when no setting in the box can
/// fly the leg.
#[pyfunction]
#[pyo3(signature = (vehicle, length_m, current_along_mps=None, current_across_mps=None, *,
    current_depth_m=None, speed_mps=(0.1, 0.8), gamma_deg=(15.0, 45.0), depth_m=(50.0, 1000.0),
    symmetric=false, current_down_mps=0.0, t_add_s=0.0, t_com_s=0.0, time_weight_w=0.0,
    model="paper", margins=None))]
#[allow(clippy::too_many_arguments)]
pub fn optimize_leg<'py>(
    py: Python<'py>,
    vehicle: &Vehicle,
    length_m: f64,
    current_along_mps: Option<&Bound<'py, PyAny>>,
    current_across_mps: Option<&Bound<'py, PyAny>>,
    current_depth_m: Option<&Bound<'py, PyAny>>,
    speed_mps: (f64, f64),
    gamma_deg: (f64, f64),
    depth_m: (f64, f64),
    symmetric: bool,
    current_down_mps: f64,
    t_add_s: f64,
    t_com_s: f64,
    time_weight_w: f64,
    model: &str,
    margins: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = model_kind(model)?;
    let margins = self::margins(py, margins, &vehicle.inner)?;
    let planner = vehicle.planning_model(kind, margins)?;
    let m = &*planner;
    let mut bounds = SearchBounds::from_ranges(
        [speed_mps.0, speed_mps.1],
        [gamma_deg.0, gamma_deg.1],
        [depth_m.0, depth_m.1],
    )
    .map_err(|e| {
        let arg = e.path().trim_start_matches("bounds.");
        value_error(format!("field `{arg}`: {}", e.message()))
    })?;
    let zero = 0.0f64.into_pyobject(py)?.into_any();
    let along = current_along_mps.unwrap_or(&zero);
    let across = current_across_mps.unwrap_or(&zero);
    let current = match current_depth_m {
        Some(d) => profile(py, d, along, across)?,
        None => LocalCurrent::Uniform(Current {
            north_mps: along.extract()?,
            east_mps: across.extract()?,
        }),
    };
    let leg = Leg::straight(length_m, current, bounds.depth_m.1)
        .map_err(|e| value_error(format!("field `{}`: {}", e.path(), e.message())))?;
    // As the planner caps a mission's legs: the search spends no effort
    // past the rated depth less its margin, or the density model's range.
    bounds.depth_m.1 = bounds
        .depth_m
        .1
        .min(leg.depth_cap_m)
        .min(m.ecm().max_dive_depth_m());
    let check = |k: AxisKind, v: f64| k.check_field(v).map_err(value_error);
    let cond = CycleConditions {
        current_down_mps: check(AxisKind::CurrentDown, current_down_mps)?,
        t_add_s: check(AxisKind::TAdd, t_add_s)?,
        t_com_s: check(AxisKind::TCom, t_com_s)?,
    };
    if !(time_weight_w.is_finite() && time_weight_w >= 0.0) {
        return Err(value_error(format!(
            "field `time_weight_w`: must be a finite price of time >= 0 W, got {time_weight_w}"
        )));
    }
    let problem = LegProblem {
        model: m,
        leg: &leg,
        cond,
        bounds,
        symmetric,
        time_weight_w,
    };
    let best = detached(py, "optimize_leg", || {
        search(&problem, &SearchSettings::default()).best
    })?;
    let value = match best {
        Ok(f) => {
            let mut v = flight_json(&f);
            v["feasible"] = true.into();
            v["reason"] = serde_json::Value::Null;
            v
        }
        Err(why) => serde_json::json!({"feasible": false, "reason": why}),
    };
    json::to_python(py, &value)
}

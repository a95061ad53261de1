//! `glider_plan.evaluate`: the cycle model over NumPy arrays.

use glider::app::columns::{
    CYCLE_FLAGS, CYCLE_NUMBERS, cycle_flags, cycle_numbers, lanes_flag_column, lanes_number_column,
};
use glider::model::{AnyCycleModel, Column, CycleColumns, CycleModel, Limit};
use glider::sweep::AxisKind;
use numpy::ndarray::IxDyn;
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Col, Converted, fill_into, point_error, put, returned, with_cycle_args};
use crate::errors::{detached, value_error};
use crate::vehicle::{Vehicle, model_kind};

/// Energy, times and settings of work cycles (descent + ascent), for every
/// point of the broadcast inputs.
///
/// Inputs are numbers or arrays (any integer or floating dtype, converted
/// to float64) broadcast together as NumPy broadcasts:
///
/// - ``speed_mps``: speed through the water V_r, m/s (both phases unless
///   ``speed_ascent_mps``), in [1e-6, 10];
/// - ``gamma_deg``: glide angle |gamma|, degrees (both phases unless
///   ``gamma_ascent_deg``), in [1e-6, 89.999];
/// - ``depth_m``: dive depth z, m, in [0.001, 12000];
/// - ``current_down_mps``: vertical current V_f3, m/s, positive down;
/// - ``t_add_s``: surface time per cycle with the control unit on, s;
/// - ``t_com_s``: communication time per cycle, s;
/// - ``model``: ``"paper"`` (the paper's model) or ``"depth-resolved"``.
///
/// Returns a dict with the names of ``glider-plan evaluate --json``:
/// ``feasible``, ``depth_m``, ``descent``/``ascent`` (``speed_mps``,
/// ``gamma_deg``, ``alpha_deg``, ``pitch_deg``, ``ballast_kg``, ``oil_ml``,
/// ``r_p1_m``, ``vertical_speed_mps``, ``feasible``, and ``violations``: a
/// dict of one boolean array per limit), ``oil_volume_m3``, ``time_s``
/// (``descent``, ``ascent``, ``navigation``, ``cycle``, s), ``energy_j``
/// (``buoyancy``, ``pitch``, ``control``, ``sensors``, ``comms``,
/// ``total``, J) and ``model``. ``fields`` (a list of dotted names such as
/// ``"energy_j.total"``, ``"feasible"``, or groups such as ``"energy_j"``)
/// returns only those, which saves memory and time for a cost function
/// over millions of points. Numbers are float64 arrays of the broadcast
/// shape (NumPy scalars for scalar inputs), flags bool arrays; NaN stands
/// exactly where the JSON has null (no steady glide, or a phase that never
/// ends; ``feasible`` is False there).
///
/// Raises ``ValueError`` for a value out of range, naming the field and
/// the index (``evaluate: at index (3,): field `speed_mps`: value -1 must
/// be a finite number in [0.000001, 10]``), or for shapes that do not
/// broadcast; ``TypeError`` for non-real dtypes. Large inputs run on all
/// cores (rayon, ``RAYON_NUM_THREADS``) without the GIL; results do not
/// depend on the thread count.
#[pyfunction]
#[pyo3(signature = (vehicle, speed_mps, gamma_deg, depth_m, *, speed_ascent_mps=None,
    gamma_ascent_deg=None, current_down_mps=None, t_add_s=None, t_com_s=None, model="paper",
    fields=None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    vehicle: &Vehicle,
    speed_mps: &Bound<'py, PyAny>,
    gamma_deg: &Bound<'py, PyAny>,
    depth_m: &Bound<'py, PyAny>,
    speed_ascent_mps: Option<&Bound<'py, PyAny>>,
    gamma_ascent_deg: Option<&Bound<'py, PyAny>>,
    current_down_mps: Option<&Bound<'py, PyAny>>,
    t_add_s: Option<&Bound<'py, PyAny>>,
    t_com_s: Option<&Bound<'py, PyAny>>,
    model: &str,
    fields: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = model_kind(model)?;
    let names = output_names();
    let chosen = select(&names, fields.as_deref())?;
    let m = vehicle.model(kind)?;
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
    let converted = Converted::new(py, &with_cycle_args(&[], cycle))?;
    let b = converted.broadcast()?;
    let zero = Col::Const(0.0);
    let c = &b.cols;
    let get = |k: usize| c[k].as_ref().unwrap_or(&zero);
    let nl = Limit::ALL.len();
    let nn = CYCLE_NUMBERS.len();
    let nums: Vec<usize> = chosen.iter().copied().filter(|&j| j < nn).collect();
    let flag_idx: Vec<usize> = chosen
        .iter()
        .filter(|&&j| j >= nn)
        .map(|j| j - nn)
        .collect();
    let case = |i: usize| b.cycle_case(0, i);
    // The outputs are NumPy's own arrays, filled in place (no copy per
    // column, and NumPy's allocator for 250 MB of a million points).
    let dims = IxDyn(&b.shape);
    let num_arrays: Vec<Bound<'py, PyArrayDyn<f64>>> = (0..nums.len())
        .map(|_| PyArrayDyn::<f64>::zeros(py, dims.clone(), false))
        .collect();
    let flag_arrays: Vec<Bound<'py, PyArrayDyn<bool>>> = (0..flag_idx.len())
        .map(|_| PyArrayDyn::<bool>::zeros(py, dims.clone(), false))
        .collect();
    {
        let mut ng: Vec<_> = num_arrays.iter().map(|a| a.readwrite()).collect();
        let mut fg: Vec<_> = flag_arrays.iter().map(|a| a.readwrite()).collect();
        let ns = ng
            .iter_mut()
            .map(|g| g.as_slice_mut())
            .collect::<Result<Vec<_>, _>>()?;
        let fs = fg
            .iter_mut()
            .map(|g| g.as_slice_mut())
            .collect::<Result<Vec<_>, _>>()?;
        let max_depth = m.ecm().glide().density().max_depth_m();
        detached(py, "evaluate", || match m {
            // The paper's model through the block evaluator: the same
            // numbers as the per-point path below, bit for bit, several
            // times faster.
            AnyCycleModel::Paper(ecm) => fill_into(b.n, ns, fs, Vec::new(), |start, len, cols| {
                // The range checks a column at a time; a block with a bad
                // value goes point by point for the first one's message.
                let ok = KINDS.iter().enumerate().all(|(k, kind)| {
                    let (lo, hi) = kind.range();
                    let hi = if k == 2 { hi.min(max_depth) } else { hi };
                    c[k].as_ref()
                        .is_none_or(|col| in_range(col, start, len, lo, hi))
                });
                if !ok {
                    for i in start..start + len {
                        case(i).setting_for(m).map_err(|e| (i, e.to_string()))?;
                    }
                }
                let (mut g_d, mut g_a) = (Vec::new(), Vec::new());
                let descent_gamma = radians(get(1), start, len, &mut g_d);
                let columns = CycleColumns {
                    descent_speed_mps: block(get(0), start, len),
                    descent_gamma_rad: descent_gamma,
                    ascent_speed_mps: block(c[3].as_ref().unwrap_or(get(0)), start, len),
                    ascent_gamma_rad: match &c[4] {
                        Some(g) => radians(g, start, len, &mut g_a),
                        None => descent_gamma,
                    },
                    depth_m: block(get(2), start, len),
                    current_down_mps: block(get(5), start, len),
                    t_add_s: block(get(6), start, len),
                    t_com_s: block(get(7), start, len),
                };
                ecm.evaluate_lanes(&columns, 0..len, |off, l| {
                    for (col, &k) in cols.numbers.iter_mut().zip(&nums) {
                        lanes_number_column(l, k, &mut col[off..off + l.len]);
                    }
                    for (col, &k) in cols.flags.iter_mut().zip(&flag_idx) {
                        lanes_flag_column(l, k, &mut col[off..off + l.len]);
                    }
                });
                Ok(())
            }),
            _ => fill_into(b.n, ns, fs, Vec::new(), |start, len, cols| {
                for j in 0..len {
                    let i = start + j;
                    let (s, cond) = case(i).setting_for(m).map_err(|e| (i, e.to_string()))?;
                    let r = m.evaluate_cycle(&s, &cond);
                    let numbers = cycle_numbers(&r, s.depth_m);
                    for (col, &k) in cols.numbers.iter_mut().zip(&nums) {
                        col[j] = numbers[k].unwrap_or(f64::NAN);
                    }
                    if !flag_idx.is_empty() {
                        let mut flags = [false; CYCLE_FLAGS.len() + 2 * Limit::ALL.len()];
                        flags[..CYCLE_FLAGS.len()].copy_from_slice(&cycle_flags(&r));
                        for (k, phase) in [&r.descent, &r.ascent].into_iter().enumerate() {
                            for v in phase.violations.as_slice() {
                                flags[CYCLE_FLAGS.len() + k * nl + v.limit as usize] = true;
                            }
                        }
                        for (col, &k) in cols.flags.iter_mut().zip(&flag_idx) {
                            col[j] = flags[k];
                        }
                    }
                }
                Ok(())
            }),
        })?
        .map_err(|e| point_error("evaluate", &b.shape, e))?;
    }
    let out = PyDict::new(py);
    out.set_item("model", kind.name())?;
    let mut numbers = num_arrays.into_iter();
    let mut flags = flag_arrays.into_iter();
    let mut values: Vec<Bound<'py, PyAny>> = Vec::with_capacity(chosen.len());
    for &j in &chosen {
        values.push(if j < nn {
            returned(numbers.next().expect("one array per number"), &b.shape)?
        } else {
            returned(flags.next().expect("one array per flag"), &b.shape)?
        });
    }
    for (&j, v) in chosen.iter().zip(values) {
        put(&out, &names[j], v)?;
    }
    Ok(out)
}

/// The inputs' ranges, in argument order (as `BatchCase::setting` checks them).
const KINDS: [AxisKind; 8] = [
    AxisKind::Speed,
    AxisKind::Gamma,
    AxisKind::Depth,
    AxisKind::SpeedAscent,
    AxisKind::GammaAscent,
    AxisKind::CurrentDown,
    AxisKind::TAdd,
    AxisKind::TCom,
];

/// Whether points `start..start + len` of a column are all in `[lo, hi]`
/// (NaN is not).
fn in_range(c: &Col<'_>, start: usize, len: usize, lo: f64, hi: f64) -> bool {
    let ok = |v: &f64| *v >= lo && *v <= hi;
    match c.values() {
        None => ok(&c.at(0)),
        Some(d) => d[start..start + len].iter().all(ok),
    }
}

/// Points `start..start + len` of a column as a batch column.
fn block<'a>(c: &'a Col<'_>, start: usize, len: usize) -> Column<'a> {
    match c.values() {
        None => Column::Const(c.at(0)),
        Some(d) => Column::Values(&d[start..start + len]),
    }
}

/// As [`block`], degrees to radians (as `PhaseSetting::from_deg`), into `buf`.
fn radians<'a>(c: &Col<'_>, start: usize, len: usize, buf: &'a mut Vec<f64>) -> Column<'a> {
    match c.values() {
        None => Column::Const(c.at(0).to_radians()),
        Some(d) => {
            buf.extend(d[start..start + len].iter().map(|g| g.to_radians()));
            Column::Values(buf)
        }
    }
}

/// Every output by dotted path, in the JSON's key order: the cycle's flag,
/// the numbers, each phase's flag, then the violations by phase and limit.
/// Indices: numbers first (as [`CYCLE_NUMBERS`]), then [`CYCLE_FLAGS`],
/// then the violations.
fn output_names() -> Vec<String> {
    let mut v: Vec<String> = CYCLE_NUMBERS.iter().map(|s| s.to_string()).collect();
    v.extend(CYCLE_FLAGS.iter().map(|s| s.to_string()));
    for phase in ["descent", "ascent"] {
        for limit in Limit::ALL {
            v.push(format!("{phase}.violations.{}", limit.name()));
        }
    }
    v
}

/// The outputs `fields` asks for (dotted paths, or a group such as
/// `energy_j` for all below it), in the JSON's key order; all for `None`.
fn select(names: &[String], fields: Option<&[String]>) -> PyResult<Vec<usize>> {
    let nn = CYCLE_NUMBERS.len();
    // JSON key order: feasible, the numbers with each phase's flag after
    // its own numbers, then the violations.
    let phase_end = |p: &str| {
        nn - CYCLE_NUMBERS
            .iter()
            .rev()
            .position(|n| n.starts_with(p))
            .unwrap_or(0)
    };
    let mut order: Vec<usize> = vec![nn];
    for j in 0..nn {
        order.push(j);
        for (k, p) in ["descent.", "ascent."].into_iter().enumerate() {
            if j + 1 == phase_end(p) {
                order.push(nn + 1 + k);
            }
        }
    }
    order.extend(nn + CYCLE_FLAGS.len()..names.len());
    let Some(fields) = fields else {
        return Ok(order);
    };
    for f in fields {
        let hit = names
            .iter()
            .any(|n| n == f || n.starts_with(&format!("{f}.")));
        if !hit {
            return Err(value_error(format!(
                "fields: no output `{f}` (outputs are named as in `evaluate --json`, e.g. `energy_j.total`, `descent.pitch_deg`, `feasible`, or a group such as `energy_j`)"
            )));
        }
    }
    Ok(order
        .into_iter()
        .filter(|&j| {
            fields
                .iter()
                .any(|f| names[j] == *f || names[j].starts_with(&format!("{f}.")))
        })
        .collect())
}

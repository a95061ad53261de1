//! NumPy in and out: real-valued inputs broadcast against each other as
//! NumPy broadcasts, a column-wise fill over the points (rayon above a
//! size, each point written to its own slot, so the result is the same for
//! any thread count), and nested dicts of arrays out.

use numpy::ndarray::IxDyn;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use rayon::prelude::*;

use glider::sweep::BatchCase;

use crate::errors::value_error;

/// Points per block of work.
const BLOCK: usize = 2048;
/// Fewer points than this are filled on the calling thread alone.
const PARALLEL_MIN: usize = 8 * BLOCK;

/// One input, broadcast to the output's shape, in C order.
pub enum Col<'a> {
    /// One value for every point.
    Const(f64),
    /// A value per point.
    Data(Vec<f64>),
    /// A value per point, read in place from a C-contiguous float64 array
    /// of the output's shape (no copy).
    View(&'a [f64]),
}

impl Col<'_> {
    /// The value at flat index `i`.
    #[inline(always)]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Col::Const(v) => *v,
            Col::Data(d) => d[i],
            Col::View(d) => d[i],
        }
    }

    /// The values per point, `None` for a constant.
    #[inline]
    pub fn values(&self) -> Option<&[f64]> {
        match self {
            Col::Const(_) => None,
            Col::Data(d) => Some(d),
            Col::View(d) => Some(d),
        }
    }
}

/// An argument converted to a float64 array: NumPy's own conversion of
/// numbers, lists and arrays (any integer or floating dtype); booleans,
/// complex numbers, strings and objects are refused with `TypeError`.
pub fn real_array<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let np = py.import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    let dtype = a.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected real numbers (an integer or floating dtype), got dtype {}",
            dtype.str()?
        )));
    }
    let f = np.call_method1("asarray", (a, np.getattr("float64")?))?;
    Ok(f.cast_into::<PyArrayDyn<f64>>()?)
}

/// The common shape of arrays of these shapes under NumPy's broadcasting
/// rules; the error names the arguments that disagree.
pub fn broadcast_shape(shapes: &[(&str, Vec<usize>)]) -> PyResult<Vec<usize>> {
    let ndim = shapes.iter().map(|(_, s)| s.len()).max().unwrap_or(0);
    let mut out = vec![1usize; ndim];
    let mut from: Vec<Option<usize>> = vec![None; ndim];
    for (k, (_, s)) in shapes.iter().enumerate() {
        for (j, &d) in s.iter().enumerate() {
            let axis = ndim - s.len() + j;
            if d == out[axis] || d == 1 {
                continue;
            }
            if out[axis] == 1 {
                out[axis] = d;
                from[axis] = Some(k);
                continue;
            }
            let other = from[axis].map_or("", |o| shapes[o].0);
            return Err(value_error(format!(
                "operands could not be broadcast together: {} has shape {}, {other} has shape {}",
                shapes[k].0,
                tuple(&shapes[k].1),
                tuple(&shapes[from[axis].unwrap_or(0)].1)
            )));
        }
    }
    Ok(out)
}

/// An array's values broadcast to `shape`, in C order.
pub fn column(a: &Bound<'_, PyArrayDyn<f64>>, shape: &[usize]) -> PyResult<Col<'static>> {
    let r = a.readonly();
    let v = r.as_array();
    if v.len() == 1 {
        return Ok(Col::Const(v.iter().copied().next().unwrap_or(f64::NAN)));
    }
    let b = v
        .broadcast(IxDyn(shape))
        .ok_or_else(|| value_error("operands could not be broadcast together"))?;
    Ok(Col::Data(match b.as_slice() {
        Some(s) => s.to_vec(),
        None => b.iter().copied().collect(),
    }))
}

/// `(3, 4)` for a shape or an index.
pub fn tuple(s: &[usize]) -> String {
    match s {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The multi-index of flat index `i` in an array of `shape` (C order).
pub fn unravel(mut i: usize, shape: &[usize]) -> Vec<usize> {
    let mut idx = vec![0; shape.len()];
    for (k, &d) in shape.iter().enumerate().rev() {
        if d > 0 {
            idx[k] = i % d;
            i /= d;
        }
    }
    idx
}

/// The output columns: numbers, flags and optional strings, one value per
/// point each.
pub struct Table {
    pub numbers: Vec<Vec<f64>>,
    pub flags: Vec<Vec<bool>>,
    pub texts: Vec<Vec<Option<String>>>,
}

/// One block's slices of the output columns: the per-point function
/// writes point `j` of the block at `[k][j]` of each.
pub struct Cols<'a> {
    pub numbers: Vec<&'a mut [f64]>,
    pub flags: Vec<&'a mut [bool]>,
    pub texts: Vec<&'a mut [Option<String>]>,
}

/// Fills `n` points of `widths` = (numbers, flags, texts) columns with
/// `point(i, j, cols)` (flat index `i`, index `j` in the block), in
/// parallel for large `n`. `Err` is the first failing point in C order,
/// with its message: the same error for any thread count.
pub fn fill<F>(n: usize, widths: (usize, usize, usize), point: F) -> Result<Table, (usize, String)>
where
    F: Fn(usize, usize, &mut Cols) -> Result<(), String> + Sync,
{
    let (nf, nb, ns) = widths;
    let mut t = Table {
        numbers: (0..nf).map(|_| vec![0.0; n]).collect(),
        flags: (0..nb).map(|_| vec![false; n]).collect(),
        texts: (0..ns).map(|_| vec![None; n]).collect(),
    };
    fill_into(
        n,
        t.numbers.iter_mut().map(|c| &mut c[..]).collect(),
        t.flags.iter_mut().map(|c| &mut c[..]).collect(),
        t.texts.iter_mut().map(|c| &mut c[..]).collect(),
        |start, len, cols| {
            for j in 0..len {
                point(start + j, j, cols).map_err(|m| (start + j, m))?;
            }
            Ok(())
        },
    )?;
    Ok(t)
}

/// Fills `n` points of columns the caller holds (each `n` long, such as
/// NumPy arrays allocated beforehand) a block at a time:
/// `block(start, len, cols)` fills points `start..start + len` at
/// `[k][0..len]` of each column and returns the first failing point's flat
/// index and message. Blocks run in parallel for large `n`; the error is
/// the first in C order whatever the threads.
pub fn fill_into<F>(
    n: usize,
    mut numbers: Vec<&mut [f64]>,
    mut flags: Vec<&mut [bool]>,
    mut texts: Vec<&mut [Option<String>]>,
    block: F,
) -> Result<(), (usize, String)>
where
    F: Fn(usize, usize, &mut Cols) -> Result<(), (usize, String)> + Sync,
{
    let mut fc: Vec<_> = numbers.iter_mut().map(|c| c.chunks_mut(BLOCK)).collect();
    let mut bc: Vec<_> = flags.iter_mut().map(|c| c.chunks_mut(BLOCK)).collect();
    let mut sc: Vec<_> = texts.iter_mut().map(|c| c.chunks_mut(BLOCK)).collect();
    let blocks: Vec<(usize, Cols)> = (0..n.div_ceil(BLOCK))
        .map(|k| {
            let cols = Cols {
                numbers: fc.iter_mut().filter_map(Iterator::next).collect(),
                flags: bc.iter_mut().filter_map(Iterator::next).collect(),
                texts: sc.iter_mut().filter_map(Iterator::next).collect(),
            };
            (k * BLOCK, cols)
        })
        .collect();
    let run = |(start, mut cols): (usize, Cols)| -> Result<(), (usize, String)> {
        block(start, (n - start).min(BLOCK), &mut cols)
    };
    let results: Vec<Result<(), (usize, String)>> = if n >= PARALLEL_MIN {
        blocks.into_par_iter().map(run).collect()
    } else {
        blocks.into_iter().map(run).collect()
    };
    // Each block stops at its first failure, so the first failing block
    // holds the first failing point.
    match results.into_iter().find(Result::is_err) {
        Some(Err(e)) => Err(e),
        _ => Ok(()),
    }
}

/// An array of `shape` as it is returned (a NumPy scalar for shape `()`).
pub fn returned<'py, T: numpy::Element>(
    a: Bound<'py, PyArrayDyn<T>>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let a = a.into_any();
    if shape.is_empty() {
        a.get_item(PyTuple::empty(a.py()))
    } else {
        Ok(a)
    }
}

/// A column as a NumPy array of `shape` (a NumPy scalar for shape `()`).
pub fn to_numpy<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, v).reshape(IxDyn(shape))?.into_any();
    if shape.is_empty() {
        a.get_item(PyTuple::empty(py))
    } else {
        Ok(a)
    }
}

/// Puts `value` at a dotted path (`energy_j.total`) in nested dicts.
pub fn put<'py>(root: &Bound<'py, PyDict>, path: &str, value: Bound<'py, PyAny>) -> PyResult<()> {
    let mut d = root.clone();
    let mut parts = path.split('.').peekable();
    while let Some(k) = parts.next() {
        if parts.peek().is_none() {
            d.set_item(k, value)?;
            break;
        }
        let next = match d.get_item(k)? {
            Some(x) => x.cast_into::<PyDict>()?,
            None => {
                let x = PyDict::new(d.py());
                d.set_item(k, &x)?;
                x
            }
        };
        d = next;
    }
    Ok(())
}

/// The arguments of a vectorised call, converted and broadcast: each
/// present argument's column, `None` for an absent optional one.
pub struct Broadcast<'a> {
    pub shape: Vec<usize>,
    pub n: usize,
    pub cols: Vec<Option<Col<'a>>>,
}

/// The eight cycle arguments' names, in the order [`with_cycle_args`]
/// lists them and [`Broadcast::cycle_case`] reads them back.
pub const CYCLE_ARGS: [&str; 8] = [
    "speed_mps",
    "gamma_deg",
    "depth_m",
    "speed_ascent_mps",
    "gamma_ascent_deg",
    "current_down_mps",
    "t_add_s",
    "t_com_s",
];

/// `lead`, then the eight cycle arguments `cycle` named by [`CYCLE_ARGS`]
/// (values in that order): the list [`Converted::new`] takes.
pub fn with_cycle_args<'a, 'py>(
    lead: &[(&'static str, Option<&'a Bound<'py, PyAny>>)],
    cycle: [Option<&'a Bound<'py, PyAny>>; 8],
) -> Vec<(&'static str, Option<&'a Bound<'py, PyAny>>)> {
    lead.iter()
        .copied()
        .chain(CYCLE_ARGS.into_iter().zip(cycle))
        .collect()
}

impl Broadcast<'_> {
    /// The cycle at point `i` from the eight [`CYCLE_ARGS`] columns that
    /// start at column `first`: an absent current or time is 0, an absent
    /// ascent speed or angle `None` (the case then flies the descent's).
    pub fn cycle_case(&self, first: usize, i: usize) -> BatchCase<'static> {
        let c = &self.cols[first..first + CYCLE_ARGS.len()];
        let or_zero = |k: usize| c[k].as_ref().map_or(0.0, |c| c.at(i));
        let given = |k: usize| c[k].as_ref().map(|c| c.at(i));
        BatchCase::new(
            or_zero(0),
            or_zero(1),
            or_zero(2),
            given(3),
            given(4),
            or_zero(5),
            or_zero(6),
            or_zero(7),
        )
    }
}

/// The `ValueError` of a failing point: `what: at index (i, j): message`.
pub fn point_error(what: &str, shape: &[usize], (i, message): (usize, String)) -> PyErr {
    if shape.is_empty() {
        value_error(format!("{what}: {message}"))
    } else {
        value_error(format!(
            "{what}: at index {}: {message}",
            tuple(&unravel(i, shape))
        ))
    }
}

/// Arguments converted to float64 arrays and borrowed read-only, so that
/// [`Converted::broadcast`] can read those already of the output's shape
/// in place (a million-point call then copies none of its inputs).
pub struct Converted<'py> {
    names: Vec<String>,
    guards: Vec<Option<PyReadonlyArrayDyn<'py, f64>>>,
}

impl<'py> Converted<'py> {
    /// Converts `args` (name, value; `None` for absent).
    pub fn new(py: Python<'py>, args: &[(&str, Option<&Bound<'py, PyAny>>)]) -> PyResult<Self> {
        let mut guards = Vec::with_capacity(args.len());
        for (name, v) in args {
            guards.push(match v {
                Some(v) => Some(real_array(py, name, v)?.try_readonly()?),
                None => None,
            });
        }
        Ok(Self {
            names: args.iter().map(|(n, _)| n.to_string()).collect(),
            guards,
        })
    }

    /// The broadcast columns, borrowing the arrays that need no broadcast.
    pub fn broadcast(&self) -> PyResult<Broadcast<'_>> {
        let shapes: Vec<(&str, Vec<usize>)> = self
            .names
            .iter()
            .zip(&self.guards)
            .filter_map(|(name, g)| g.as_ref().map(|g| (name.as_str(), g.shape().to_vec())))
            .collect();
        let shape = broadcast_shape(&shapes)?;
        let n = shape.iter().product();
        let mut cols = Vec::with_capacity(self.guards.len());
        for g in &self.guards {
            cols.push(match g {
                None => None,
                Some(g) => Some(match g.as_slice() {
                    Ok(s) if g.shape() == shape.as_slice() && s.len() > 1 => Col::View(s),
                    _ => column(g, &shape)?,
                }),
            });
        }
        Ok(Broadcast { shape, n, cols })
    }
}

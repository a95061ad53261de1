//! `glider_plan.Vehicle`: a validated vehicle, with its cycle models built
//! once on first use.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

use glider::model::vehicle::BUILTIN_VEHICLES;
use glider::model::{AnyCycleModel, CycleModelKind, Margins};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{io_error, value_error};
use crate::json;

/// A glider described in the energy model's terms (the paper's Tables
/// A1-A4 and fitted power lines), validated on construction.
///
/// Build one with ``Vehicle.builtin("petrel-ii")``,
/// ``Vehicle.from_file(path)`` or ``Vehicle.from_dict(d)``; ``to_dict()``
/// gives the vehicle file's content back (units in the field names:
/// ``moving_mass_kg``, ``k_d0_kg_per_m``, ...).
#[pyclass(frozen, module = "glider_plan", name = "Vehicle")]
pub struct Vehicle {
    pub inner: glider::model::Vehicle,
    models: [OnceLock<AnyCycleModel>; 2],
    /// Models planning with margins, most recently used first.
    planners: Mutex<Vec<Planner>>,
}

/// A model built with margins, and what it was built for.
type Planner = (CycleModelKind, Margins, Arc<AnyCycleModel>);

/// How many planning models a vehicle keeps: building one costs about
/// 0.3 ms, six times a scalar `leg_cost`, and callers use one or two.
const PLANNERS_KEPT: usize = 4;

impl Vehicle {
    fn new(inner: glider::model::Vehicle) -> Self {
        Self {
            inner,
            models: [OnceLock::new(), OnceLock::new()],
            planners: Mutex::new(Vec::new()),
        }
    }

    /// The cycle model of this kind planning with `margins`, as `optimize`
    /// builds it (`AnyCycleModel::with_margins`); built once per margins
    /// while in use.
    pub fn planning_model(
        &self,
        kind: CycleModelKind,
        margins: Margins,
    ) -> PyResult<Arc<AnyCycleModel>> {
        let mut kept = self.planners.lock().unwrap_or_else(PoisonError::into_inner);
        let hit = kept
            .iter()
            .position(|(k, m, _)| *k == kind && *m == margins);
        let entry = match hit {
            Some(i) => kept.remove(i),
            None => {
                let m = AnyCycleModel::with_margins(kind, &self.inner, None, margins)
                    .map_err(|e| value_error(format!("vehicle: {e}")))?;
                (kind, margins, Arc::new(m))
            }
        };
        let model = Arc::clone(&entry.2);
        kept.insert(0, entry);
        kept.truncate(PLANNERS_KEPT);
        Ok(model)
    }

    /// The cycle model of this kind for this vehicle (built once).
    pub fn model(&self, kind: CycleModelKind) -> PyResult<&AnyCycleModel> {
        let slot = &self.models[kind as usize];
        if let Some(m) = slot.get() {
            return Ok(m);
        }
        let m = AnyCycleModel::new(kind, &self.inner, None)
            .map_err(|e| value_error(format!("vehicle: {e}")))?;
        Ok(slot.get_or_init(|| m))
    }
}

/// The model named `name` (`"paper"` or `"depth-resolved"`).
pub fn model_kind(name: &str) -> PyResult<CycleModelKind> {
    CycleModelKind::from_name(name).ok_or_else(|| {
        let all: Vec<String> = CycleModelKind::ALL
            .iter()
            .map(|k| format!("\"{}\"", k.name()))
            .collect();
        value_error(format!(
            "model `{name}`: no such model (possible values: {})",
            all.join(", ")
        ))
    })
}

#[pymethods]
impl Vehicle {
    /// A built-in vehicle by name (``"petrel-ii"``, the paper's glider).
    ///
    /// Raises ``ValueError`` for an unknown name.
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        glider::model::Vehicle::builtin(name)
            .map(Self::new)
            .ok_or_else(|| {
                value_error(format!(
                    "vehicle `{name}`: no such built-in vehicle ({})",
                    BUILTIN_VEHICLES.join(", ")
                ))
            })
    }

    /// Reads and validates a vehicle JSON file (the format of
    /// ``vehicles/petrel-ii.json``; ``glider-plan schema vehicle``).
    ///
    /// Raises ``ValueError`` naming the file, line and field of a bad value,
    /// ``FileNotFoundError`` for a missing file.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        glider::app::read::load_vehicle_file(&path)
            .map(Self::new)
            .map_err(io_error)
    }

    /// Validates a vehicle given as a dict of the vehicle file's content.
    ///
    /// Raises ``ValueError`` naming the field (``<dict>:1: field
    /// `mass.moving_mass_kg`: must be a positive number, got -1``).
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = json::dumps(py, d)?;
        glider::app::read::parse_vehicle(&text, "<dict>")
            .map(Self::new)
            .map_err(io_error)
    }

    /// The vehicle as a dict of the vehicle file's content (what
    /// ``from_dict`` takes back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_python(py, &self.inner)
    }

    /// The vehicle's name, as in its file.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    fn __repr__(&self) -> String {
        format!("Vehicle({:?})", self.inner.name)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Vehicle>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    /// Pickles as its dict (for multiprocessing and caches).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = py.get_type::<Vehicle>().getattr("from_dict")?;
        let args = PyTuple::new(py, [slf.get().to_dict(py)?])?;
        PyTuple::new(py, [ctor, args.into_any()])
    }
}

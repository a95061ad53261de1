//! `glider_plan.plan`: a whole mission, from a mission dict or file.

use std::path::{Path, PathBuf};

use glider::app::optimize::{mission_model, plan_document};
use glider::app::{load_mission, parse_mission};
use glider::plan::WaterUse;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{app_error, detached, io_error};
use crate::json;
use crate::vehicle::model_kind;

/// Plans a mission: the least-energy settings for every leg (or least
/// energy within a deadline, or least time on a battery), exactly as
/// ``glider-plan optimize MISSION --output plan.json``.
///
/// ``mission`` is a dict of a mission file's content
/// (docs/mission-format.md) or the path of a mission file. Relative paths
/// inside a dict (a vehicle file, a current grid) are taken from
/// ``base_dir`` (default: the working directory); inside a file, from the
/// file's folder. ``model`` is ``"paper"`` or ``"depth-resolved"``.
///
/// Returns the dict ``plan.json`` holds (``status``, ``legs`` with their
/// settings, times and energies, ``total``, ``baseline``, ...). A plan
/// that is infeasible or misses its budget is returned too, with its
/// ``status`` and ``reason`` (the CLI's exit code 3).
///
/// Raises ``ValueError`` naming the file (``<mission dict>`` for a dict),
/// line and field of a bad value; ``FileNotFoundError`` for a missing file.
#[pyfunction]
#[pyo3(signature = (mission, *, model="paper", base_dir=None))]
pub fn plan<'py>(
    py: Python<'py>,
    mission: &Bound<'py, PyAny>,
    model: &str,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = model_kind(model)?;
    let (loaded, file) = if mission.is_instance_of::<PyDict>() {
        let text = json::dumps(py, mission)?;
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let file = "<mission dict>";
        (
            parse_mission(&text, file, &base, WaterUse::Track).map_err(io_error)?,
            file.to_string(),
        )
    } else {
        let path: PathBuf = mission.extract()?;
        (
            load_mission(Path::new(&path), WaterUse::Track).map_err(io_error)?,
            path.display().to_string(),
        )
    };
    let m = mission_model(&loaded, kind, &file).map_err(app_error)?;
    let (_, doc) =
        detached(py, "plan", || plan_document(&loaded, &m, &|| {}))?.map_err(app_error)?;
    json::to_python(py, &doc)
}

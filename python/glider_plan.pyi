"""Type stubs of glider_plan: energy-optimal planning for underwater gliders.

Units live in the names: ``speed_mps`` (m/s), ``gamma_deg`` (degrees),
``depth_m`` (m), ``t_add_s`` (s), ``energy_j`` (J), ``time_weight_w`` (W).
Array arguments take numbers, lists or arrays of any integer or floating
dtype (converted to float64) and broadcast together as NumPy broadcasts.
"""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
BUILTIN_VEHICLES: List[str]
MODELS: List[str]

ArrayLike = npt.ArrayLike
Model = Literal["paper", "depth-resolved"]
PathLike = Union[str, "os.PathLike[str]"]
# Nested dicts of arrays (float64 numbers, bool flags), or NumPy scalars for scalar inputs.
Result = Dict[str, Any]
# A mission's `margins` object (docs/margins.md): ballast_fraction (0.1), r_p1_m (m, 0.002),
# depth_rating_fraction (0.05), altitude_m (m, 20); a missing field takes its default.
Margins = Mapping[str, float]

class Vehicle:
    """A glider in the energy model's terms (Tables A1-A4), validated on construction."""

    @staticmethod
    def builtin(name: str) -> "Vehicle":
        """A built-in vehicle ("petrel-ii"). ValueError for an unknown name."""
    @staticmethod
    def from_file(path: PathLike) -> "Vehicle":
        """A vehicle JSON file. ValueError naming file, line and field of a bad value;
        FileNotFoundError for a missing file."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Vehicle":
        """A vehicle file's content as a dict. ValueError naming the field."""
    def to_dict(self) -> Dict[str, Any]:
        """The vehicle file's content (what from_dict takes back)."""
    @property
    def name(self) -> str:
        """The vehicle's name."""
    def __eq__(self, other: object) -> bool: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

def evaluate(
    vehicle: Vehicle,
    speed_mps: ArrayLike,
    gamma_deg: ArrayLike,
    depth_m: ArrayLike,
    *,
    speed_ascent_mps: Optional[ArrayLike] = None,
    gamma_ascent_deg: Optional[ArrayLike] = None,
    current_down_mps: ArrayLike = 0.0,
    t_add_s: ArrayLike = 0.0,
    t_com_s: ArrayLike = 0.0,
    model: Model = "paper",
    fields: Optional[Sequence[str]] = None,
) -> Result:
    """Work cycles for every point of the broadcast inputs.

    speed_mps: V_r, m/s, in [1e-6, 10] (both phases unless speed_ascent_mps);
    gamma_deg: |gamma|, degrees, in [1e-6, 89.999] (both unless gamma_ascent_deg);
    depth_m: dive depth, m, in [0.001, 12000]; current_down_mps: vertical
    current, m/s, positive down; t_add_s: surface time per cycle, s; t_com_s:
    modem time per cycle, s.

    Returns the names of ``glider-plan evaluate --json``: model, feasible,
    depth_m, descent/ascent {speed_mps, gamma_deg, alpha_deg, pitch_deg,
    ballast_kg, oil_ml, r_p1_m, vertical_speed_mps, feasible, violations
    {limit: bool array}}, oil_volume_m3, time_s {descent, ascent, navigation,
    cycle} (s), energy_j {buoyancy, pitch, control, sensors, comms, total} (J).
    NaN exactly where the JSON has null. fields: only these outputs (dotted
    names such as "energy_j.total", "feasible", or groups such as "time_s"),
    for a lean cost function. ValueError names field and index.
    """

def leg_cost(
    vehicle: Vehicle,
    length_m: ArrayLike,
    current_along_mps: ArrayLike,
    current_across_mps: ArrayLike,
    speed_mps: ArrayLike,
    gamma_deg: ArrayLike,
    depth_m: ArrayLike,
    *,
    speed_ascent_mps: Optional[ArrayLike] = None,
    gamma_ascent_deg: Optional[ArrayLike] = None,
    current_depth_m: Optional[ArrayLike] = None,
    current_down_mps: ArrayLike = 0.0,
    t_add_s: ArrayLike = 0.0,
    t_com_s: ArrayLike = 0.0,
    model: Model = "paper",
    margins: Optional[Margins] = None,
) -> Result:
    """Energy (J) and time (s) to fly straight legs of length_m (m) at cycle
    settings through a depth-averaged current along/across the track (m/s,
    across positive to starboard); with current_depth_m (1-D, m) the currents
    are 1-D profiles at those depths shared by every point.

    margins: the reserves kept on the vehicle's limits, as a mission's
    ``margins`` (None or {}: the mission defaults, as ``optimize``; zero
    ballast_fraction, r_p1_m and depth_rating_fraction: the bare limits, as
    ``evaluate``). A setting inside a reserve is infeasible.

    Returns feasible, reason (None or why not), cycles, time_s, energy_j,
    energy_breakdown_j {...}, cycle_time_s, cycle_energy_j, ground_speed_mps,
    descent/ascent {heading_deg (relative to the track), ground_speed_mps,
    margins_kept {ballast_kg, ballast_fraction, r_p1_m (m), attack_deg,
    depth_rating_m, depth_rating_fraction}, on the true limits}.
    Infeasible points: energy_j, time_s, cycles = +inf, other numbers NaN.
    """

def optimize_leg(
    vehicle: Vehicle,
    length_m: float,
    current_along_mps: Union[float, Sequence[float], None] = None,
    current_across_mps: Union[float, Sequence[float], None] = None,
    *,
    current_depth_m: Optional[Sequence[float]] = None,
    speed_mps: Tuple[float, float] = (0.1, 0.8),
    gamma_deg: Tuple[float, float] = (15.0, 45.0),
    depth_m: Tuple[float, float] = (50.0, 1000.0),
    symmetric: bool = False,
    current_down_mps: float = 0.0,
    t_add_s: float = 0.0,
    t_com_s: float = 0.0,
    time_weight_w: float = 0.0,
    model: Model = "paper",
    margins: Optional[Margins] = None,
) -> Dict[str, Any]:
    """The least energy + time_weight_w x time setting for one straight leg,
    searched in the box (min, max) of speed (m/s), |gamma| (deg) and depth (m),
    within margins (as in leg_cost; None: the mission defaults) and no deeper
    than the rated depth less its reserve.
    Returns the leg as a plan file writes it (phases with margins_kept), the
    numbers of ``glider-plan optimize`` of the one-leg mission, or
    {"feasible": False, "reason": ...}."""

def plan(
    mission: Union[Mapping[str, Any], PathLike],
    *,
    model: Model = "paper",
    base_dir: Optional[PathLike] = None,
) -> Dict[str, Any]:
    """Plans a mission (a mission file's dict or path) and returns the dict
    plan.json holds, as ``glider-plan optimize MISSION --output plan.json``.
    ValueError names file, line and field of a bad value."""

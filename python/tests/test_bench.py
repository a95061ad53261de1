"""The printed bench: `evaluate` over 1e6 points on one core against a
plain NumPy implementation of the same equations, asserting that both
agree and that the compiled path is faster.

The issue's target is 5x. The paper's model runs through the block
evaluator (`Ecm::evaluate_lanes`: 8 points at a time in AVX2, bit for bit
the scalar model) and reads C-contiguous inputs in place. Measured on this
2-core AMD EPYC VM (see the README's performance table): 5.1-5.9x with
only the cost fields (`fields=["energy_j.total", "feasible"]`, 37-40 ms
against NumPy's 200-215 ms; 4.5-5.4x inside pytest), 1.3x with every
output, where writing the 49 arrays (250 MB) costs more than the model.
NumPy computes every equation either way: no output of its can be had
without the others. The assertions hold what is measured with a margin
for a loaded machine (the per-point path measured 1.4-1.8x): they fail if
the block path is lost, without making CI depend on the machine's load."""

import json
import os
import subprocess
import sys
from pathlib import Path


def test_evaluate_against_numpy_on_one_core(capsys):
    env = dict(os.environ, RAYON_NUM_THREADS="1", OMP_NUM_THREADS="1",
               OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    script = Path(__file__).with_name("bench_evaluate.py")
    p = subprocess.run([sys.executable, str(script)], env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    with capsys.disabled():
        print(
            f"\nbench: evaluate over {r['points']:,} points, one core: glider_plan "
            f"{r['glider_plan_s'] * 1e3:.0f} ms ({r['speedup']:.1f}x), cost fields only "
            f"{r['glider_plan_cost_fields_s'] * 1e3:.0f} ms ({r['speedup_cost_fields']:.1f}x), "
            f"NumPy {r['numpy_s'] * 1e3:.0f} ms; worst relative difference {r['worst_relative_difference']:.1e}, "
            f"{r['flag_mismatches']} flag mismatches"
        )
    assert r["points"] == 1_000_000
    assert 0.05 < r["feasible_fraction"] < 0.95
    assert r["worst_relative_difference"] < 1e-9
    assert r["flag_mismatches"] == 0
    assert r["speedup_cost_fields"] >= 3.0
    assert r["speedup"] >= 0.7

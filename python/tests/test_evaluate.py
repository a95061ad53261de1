"""`evaluate`: the CLI's numbers, NumPy's broadcasting and dtype rules,
errors that name the field and the index, no NaN where the CLI has a number."""

import math

import numpy as np
import pytest

import glider_plan as gp

# (speed, gamma, depth, extra evaluate flags): feasible, infeasible with
# numbers, no steady glide, asymmetric, currents and surface times.
CASES = [
    (0.4, 25.0, 500.0, {}),
    (0.35, 25.0, 1000.0, {"t_add_s": 600.0, "t_com_s": 300.0}),
    (0.8, 45.0, 1000.0, {}),
    (0.4, 10.0, 200.0, {}),
    (0.25, 35.0, 750.0, {"speed_ascent_mps": 0.45, "gamma_ascent_deg": 20.0}),
    (0.3, 30.0, 300.0, {"current_down_mps": -0.02, "t_add_s": 120.0}),
    (0.05, 20.0, 50.0, {"current_down_mps": 0.2}),
    (2.0, 60.0, 1000.0, {"t_add_s": 1e7, "t_com_s": 1e7}),
]

FLAG = {"speed_ascent_mps": "--speed-ascent", "gamma_ascent_deg": "--gamma-ascent",
        "current_down_mps": "--current-down", "t_add_s": "--t-add", "t_com_s": "--t-com"}


def cli_args(speed, gamma, depth, extra, model="paper", vehicle="petrel-ii"):
    args = ["evaluate", "--speed", speed, "--gamma", gamma, "--depth", depth, "--json",
            "--model", model, "--vehicle", vehicle]
    for k, v in extra.items():
        args += [f"{FLAG[k]}={v}"]
    return args


def assert_matches(ours, theirs, at=(), path=""):
    """Every value of the CLI's JSON object equals ours at index `at`
    (null = NaN); violation lists equal the True limits of ours."""
    for key, want in theirs.items():
        p = f"{path}.{key}" if path else key
        if key == "violations":
            broken = {k for k, v in ours[key].items() if v[at]}
            assert broken == {x["limit"] for x in want}, p
            assert set(ours[key]) >= broken
        elif isinstance(want, dict):
            assert_matches(ours[key], want, at, p)
        elif isinstance(want, bool):
            assert bool(ours[key][at]) == want, p
        elif isinstance(want, str):
            assert ours[key] == want, p
        elif want is None:
            assert math.isnan(ours[key][at]), p
        else:
            # Bit for bit: the same library, the same floating-point operations.
            assert ours[key][at] == want, (p, ours[key][at], want)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("model", ["paper", "depth-resolved"])
def test_equals_the_cli_json(case, model, cli_json, petrel):
    speed, gamma, depth, extra = case
    want = cli_json(*cli_args(speed, gamma, depth, extra, model))
    got = gp.evaluate(petrel, speed, gamma, depth, model=model, **extra)
    assert got["model"] == want["model"] == model
    assert_matches(got, want)
    # Scalar inputs give NumPy scalars, as ufuncs do.
    assert isinstance(got["energy_j"]["total"], np.float64)
    assert isinstance(got["feasible"], np.bool_)


def test_arrays_equal_the_cli_point_by_point(cli_json, petrel):
    keys = ["speed_ascent_mps", "gamma_ascent_deg", "current_down_mps", "t_add_s", "t_com_s"]
    cols = {k: [] for k in keys}
    for speed, gamma, depth, extra in CASES:
        for k in keys:
            default = {"speed_ascent_mps": speed, "gamma_ascent_deg": gamma}.get(k, 0.0)
            cols[k].append(extra.get(k, default))
    s, g, z = (np.array([c[i] for c in CASES]) for i in range(3))
    got = gp.evaluate(petrel, s, g, z, **{k: np.array(v) for k, v in cols.items()})
    for i, (speed, gamma, depth, extra) in enumerate(CASES):
        assert_matches(got, cli_json(*cli_args(speed, gamma, depth, extra)), (i,))


def test_seaglider_file_equals_the_cli(cli_json, root):
    v = gp.Vehicle.from_file(root / "vehicles" / "seaglider.json")
    want = cli_json(*cli_args(0.25, 20.0, 600.0, {}, vehicle="vehicles/seaglider.json"))
    assert_matches(gp.evaluate(v, 0.25, 20.0, 600.0), want)


def test_broadcasting_follows_numpy(petrel):
    s = np.linspace(0.2, 0.8, 4)
    z = np.array([[200.0], [500.0], [1000.0]])
    r = gp.evaluate(petrel, s, 30.0, z, t_add_s=[0.0, 10.0, 20.0, 30.0])
    assert r["energy_j"]["total"].shape == (3, 4)
    assert r["descent"]["violations"]["ballast"].shape == (3, 4)
    assert r["feasible"].dtype == np.bool_ and r["depth_m"].dtype == np.float64
    for i in range(3):
        for j in range(4):
            one = gp.evaluate(petrel, s[j], 30.0, z[i, 0], t_add_s=10.0 * j)
            assert r["time_s"]["cycle"][i, j] == one["time_s"]["cycle"]
            assert r["energy_j"]["total"][i, j] == one["energy_j"]["total"]
    # Strided, transposed and broadcast views read as NumPy reads them.
    big = np.linspace(0.2, 0.8, 24).reshape(4, 6)
    t = gp.evaluate(petrel, big.T[::2], 30.0, 500.0)
    assert t["descent"]["speed_mps"].shape == (3, 4)
    np.testing.assert_array_equal(t["descent"]["speed_mps"], big.T[::2])
    np.testing.assert_array_equal(t["energy_j"]["total"],
                                  gp.evaluate(petrel, np.ascontiguousarray(big.T[::2]), 30.0, 500.0)["energy_j"]["total"])
    # Empty inputs give empty outputs.
    assert gp.evaluate(petrel, np.zeros((0, 3)), 30.0, 500.0)["energy_j"]["total"].shape == (0, 3)
    with pytest.raises(ValueError, match=r"could not be broadcast.*gamma_deg has shape \(4,\).*speed_mps has shape \(3,\)"):
        gp.evaluate(petrel, np.ones(3) * 0.3, np.ones(4) * 30, 500.0)


def test_dtypes(petrel):
    ref = gp.evaluate(petrel, 0.5, 30.0, 500.0)["energy_j"]["total"]
    # Integers, lists and float32 are converted to float64.
    assert gp.evaluate(petrel, [0.5], np.array([30], dtype=np.int16), np.uint32(500))["energy_j"]["total"][0] == ref
    f32 = gp.evaluate(petrel, np.float32(0.3), 30.0, 500.0)["energy_j"]["total"]
    assert f32 == gp.evaluate(petrel, float(np.float32(0.3)), 30.0, 500.0)["energy_j"]["total"]
    assert gp.evaluate(petrel, np.float32([0.3]), 30.0, 500.0)["energy_j"]["total"].dtype == np.float64
    for bad in (True, np.array([1 + 2j]), "0.4", np.array(["a"]), [object()]):
        with pytest.raises(TypeError, match="speed_mps: expected real numbers"):
            gp.evaluate(petrel, bad, 30.0, 500.0)


def test_bad_values_name_the_field_and_the_index(petrel):
    with pytest.raises(ValueError, match=r"^evaluate: at index \(1,\): field `speed_mps`: value -1 must be a finite number in \[0.000001, 10\]$"):
        gp.evaluate(petrel, [0.4, -1.0, -2.0], 30.0, 500.0)
    with pytest.raises(ValueError, match=r"at index \(1, 0\): field `depth_m`: value NaN must be"):
        gp.evaluate(petrel, 0.4, 30.0, [[500.0], [np.nan]])
    with pytest.raises(ValueError, match=r"^evaluate: field `gamma_ascent_deg`: value 95 must be"):
        gp.evaluate(petrel, 0.4, 30.0, 500.0, gamma_ascent_deg=95.0)
    with pytest.raises(ValueError, match=r"field `t_add_s`: value inf must be"):
        gp.evaluate(petrel, 0.4, 30.0, 500.0, t_add_s=np.inf)
    with pytest.raises(ValueError, match=r"model `fast`: no such model"):
        gp.evaluate(petrel, 0.4, 30.0, 500.0, model="fast")
    # A density table's last row bounds the depth, as evaluate's does.
    d = petrel.to_dict()
    d["environment"]["density"] = {"table": {"depth_m": [0.0, 400.0], "density_kg_per_m3": [1022.7, 1025.0]}}
    with pytest.raises(ValueError, match=r"at index \(1,\): field `depth_m`: 500 is beyond the density table's last row \(400 m\)"):
        gp.evaluate(gp.Vehicle.from_dict(d), 0.4, 30.0, [300.0, 500.0])


def test_no_nan_where_the_cli_gives_a_number(petrel):
    rng = np.random.default_rng(7)
    n = 200_000
    # The whole accepted range, corners included (dives as deep as the
    # vehicle's density fit reaches).
    zmax = petrel.to_dict()["environment"]["density"]["polynomial"].get("max_depth_m", 12000.0)
    s = np.concatenate([rng.uniform(1e-6, 10, n), [1e-6, 10.0, 1e-6, 10.0]])
    g = np.concatenate([rng.uniform(1e-6, 89.999, n), [1e-6, 89.999, 89.999, 1e-6]])
    z = np.concatenate([rng.uniform(1e-3, zmax, n), [1e-3, zmax, zmax, 1e-3]])
    w = np.concatenate([rng.uniform(-10, 10, n), [-10.0, 10.0, 0.0, 0.0]])
    r = gp.evaluate(petrel, s, g, z, current_down_mps=w, t_add_s=rng.uniform(0, 1e7, n + 4))
    for phase in ("descent", "ascent"):
        p = r[phase]
        steady = ~p["violations"]["steady_glide"]
        for k in ("alpha_deg", "pitch_deg", "ballast_kg", "oil_ml", "r_p1_m"):
            # NaN exactly where there is no steady glide (the JSON's null).
            np.testing.assert_array_equal(np.isfinite(p[k]), steady, err_msg=f"{phase}.{k}")
        for k in ("speed_mps", "gamma_deg", "vertical_speed_mps"):
            assert np.isfinite(p[k]).all(), f"{phase}.{k}"
        # A phase has a time exactly when it reaches its end.
        np.testing.assert_array_equal(np.isfinite(r["time_s"][phase]), p["vertical_speed_mps"] > 0)
    f = r["feasible"]
    assert 0 < f.sum() < f.size
    for group in ("time_s", "energy_j"):
        for k, v in r[group].items():
            assert np.isfinite(v[f]).all(), f"{group}.{k}"
    assert np.isfinite(r["oil_volume_m3"][f]).all()


def test_results_do_not_depend_on_the_thread_count(root):
    import subprocess, sys
    code = (
        "import hashlib, numpy as np, glider_plan as gp\n"
        "rng = np.random.default_rng(3); n = 300_000\n"
        "r = gp.evaluate(gp.Vehicle.builtin('petrel-ii'), rng.uniform(0.1, 0.8, n), rng.uniform(15, 45, n),"
        " rng.uniform(50, 1000, n), t_add_s=600.0)\n"
        "print(hashlib.sha256(r['energy_j']['total'].tobytes() + r['descent']['r_p1_m'].tobytes()"
        " + r['feasible'].tobytes()).hexdigest())\n"
    )
    import os
    out = set()
    for threads in ("1", "2", "3"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        out.add(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                               text=True, check=True).stdout)
    assert len(out) == 1


def test_fields_select_outputs(petrel):
    s, g, z = np.array([0.3, 0.5]), 25.0, np.array([400.0, 900.0])
    full = gp.evaluate(petrel, s, g, z, t_add_s=600.0)
    lean = gp.evaluate(petrel, s, g, z, t_add_s=600.0, fields=["energy_j.total", "feasible", "time_s"])
    assert set(lean) == {"model", "feasible", "energy_j", "time_s"}
    assert set(lean["energy_j"]) == {"total"}
    assert set(lean["time_s"]) == {"descent", "ascent", "navigation", "cycle"}
    np.testing.assert_array_equal(lean["energy_j"]["total"], full["energy_j"]["total"])
    np.testing.assert_array_equal(lean["feasible"], full["feasible"])
    v = gp.evaluate(petrel, s, g, z, fields=["ascent.violations"])
    assert set(v["ascent"]["violations"]) == set(full["ascent"]["violations"])
    with pytest.raises(ValueError, match=r"fields: no output `energy_j.totl`"):
        gp.evaluate(petrel, s, g, z, fields=["energy_j.totl"])


def test_large_inputs_run_without_the_gil(petrel):
    import threading
    import time

    n = 2_000_000
    s = np.full(n, 0.4)
    span = {}

    def work():
        span["a"] = time.perf_counter()
        gp.evaluate(petrel, s, 25.0, 500.0, fields=["energy_j.total"])
        span["b"] = time.perf_counter()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
    t.join()
    a, b = span["a"], span["b"]
    middle = [x for x in ticks if a + 0.2 * (b - a) < x < b - 0.2 * (b - a)]
    # Python ran on this thread through the middle of the call: the GIL was free.
    assert len(middle) > 100, (len(middle), b - a)

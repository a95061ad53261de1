"""`leg_cost` and `optimize_leg`: hand-checked crab and ground-speed
arithmetic on top of `evaluate`, a plan of the same one-leg mission, and a
brute-force search the optimizer must match or beat."""

import json
import math

import numpy as np
import pytest

import glider_plan as gp

# NumPy 2 renamed trapz.
trapezoid = getattr(np, "trapezoid", None) or np.trapz


def hand_leg(petrel, length, along, across, speed, gamma, depth, t_add=0.0):
    """Cycles, energy and time of a leg from evaluate's cycle (paper model):
    crab to hold the track, s = sqrt(U^2 - c_x^2) + c_a per phase."""
    r = gp.evaluate(petrel, speed, gamma, depth, t_add_s=t_add)
    t1, t2 = r["time_s"]["descent"], r["time_s"]["ascent"]
    u = speed * math.cos(math.radians(gamma))
    s = math.sqrt(u * u - across * across) + along
    cycles = length / (s * t1 + s * t2)
    crab = math.degrees(math.asin(-across / u)) % 360.0
    return cycles, cycles * r["energy_j"]["total"], cycles * (t1 + t2 + t_add), crab, s


def test_leg_cost_is_the_hand_checked_crab_arithmetic(petrel):
    cases = [(20_000.0, 0.1, 0.05), (5_000.0, -0.12, -0.08), (80_000.0, 0.0, 0.0)]
    L, a, c = (np.array(x) for x in zip(*cases))
    r = gp.leg_cost(petrel, L, a, c, 0.35, 25.0, 500.0, t_add_s=600.0)
    assert r["feasible"].all() and all(x is None for x in r["reason"])
    for i, (length, along, across) in enumerate(cases):
        cycles, energy, time, crab, s = hand_leg(petrel, length, along, across, 0.35, 25.0, 500.0, 600.0)
        assert r["cycles"][i] == pytest.approx(cycles, rel=1e-14)
        assert r["energy_j"][i] == pytest.approx(energy, rel=1e-14)
        assert r["time_s"][i] == pytest.approx(time, rel=1e-14)
        assert r["descent"]["heading_deg"][i] == pytest.approx(crab, abs=1e-12)
        assert r["ascent"]["ground_speed_mps"][i] == pytest.approx(s, rel=1e-14)
        assert r["energy_breakdown_j"]["total"][i] == r["energy_j"][i]


NO_MARGINS = {"ballast_fraction": 0.0, "r_p1_m": 0.0, "depth_rating_fraction": 0.0}


def test_leg_cost_equals_the_plans_baseline(petrel):
    # A one-leg local mission flies its baseline setting through the same leg cost.
    mission = {
        "name": "one leg", "symmetric": True, "surface": {"t_add_s": 600.0, "t_com_s": 300.0},
        "margins": NO_MARGINS,
        "current": {"uniform": {"north_mps": 0.08, "east_mps": -0.05}},
        "baseline": {"speed_mps": 0.35, "gamma_deg": 25.0, "depth_m": 700.0},
        "waypoints": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": 30_000.0, "y_m": 0.0}],
    }
    plan = gp.plan(mission)
    r = gp.leg_cost(petrel, 30_000.0, 0.08, -0.05, 0.35, 25.0, 700.0, t_add_s=600.0, t_com_s=300.0,
                    margins=NO_MARGINS)
    assert r["energy_j"] == plan["legs"][0]["baseline_energy_j"]
    best = gp.optimize_leg(petrel, 30_000.0, 0.08, -0.05, symmetric=True, t_add_s=600.0, t_com_s=300.0,
                           margins=NO_MARGINS)
    leg = plan["legs"][0]
    assert best["feasible"] and best["reason"] is None
    assert {k: leg[k] for k in best} == best


def one_leg_mission(length, along, across, margins, depth=None, **kw):
    """The mission optimize_leg's arguments describe: a leg due north (x_m is
    north), so the current's north component runs along it."""
    if depth is None:
        current = {"uniform": {"north_mps": along, "east_mps": across}}
    else:
        current = {"profile": {"depth_m": depth, "north_mps": along, "east_mps": across}}
    m = {
        "name": "one leg",
        "symmetric": kw.get("symmetric", False),
        "surface": {"t_add_s": kw.get("t_add_s", 0.0), "t_com_s": kw.get("t_com_s", 0.0)},
        "bounds": {k: list(kw.get(k, d)) for k, d in
                   [("speed_mps", (0.1, 0.8)), ("gamma_deg", (15.0, 45.0)), ("depth_m", (50.0, 1000.0))]},
        "current_down_mps": kw.get("current_down_mps", 0.0),
        "current": current,
        "waypoints": [{"x_m": 0.0, "y_m": 0.0}, {"x_m": length, "y_m": 0.0}],
    }
    if margins is not None:
        m["margins"] = margins
    return m


# (length, along, across, current_depth_m, margins, keywords, model)
CLI_CASES = {
    "defaults": (30_000.0, 0.08, -0.05, None, None, {"t_add_s": 600.0, "t_com_s": 300.0}, "paper"),
    "profile, symmetric, wider ballast reserve": (
        45_000.0, [0.25, 0.05, -0.1], [0.0, 0.12, 0.08], [0.0, 150.0, 1000.0],
        {"ballast_fraction": 0.2, "r_p1_m": 0.004}, {"symmetric": True, "t_add_s": 900.0, "t_com_s": 300.0},
        "paper"),
    "rating reserve caps the depth": (
        60_000.0, -0.15, 0.1, None, {"depth_rating_fraction": 0.6},
        {"t_add_s": 600.0, "t_com_s": 300.0, "current_down_mps": 0.002, "gamma_deg": (18.0, 40.0)}, "paper"),
    "no margins": (20_000.0, 0.0, 0.2, None, NO_MARGINS, {"t_add_s": 600.0}, "paper"),
    "depth-resolved, defaults": (25_000.0, 0.1, 0.1, None, {}, {"t_add_s": 600.0, "t_com_s": 300.0},
                                 "depth-resolved"),
}


@pytest.mark.parametrize("case", list(CLI_CASES))
def test_optimize_leg_is_the_clis_one_leg_plan_bit_for_bit(petrel, cli_json, tmp_path, case):
    length, along, across, depth, margins, kw, model = CLI_CASES[case]
    path = tmp_path / "one-leg.json"
    path.write_text(json.dumps(one_leg_mission(length, along, across, margins, depth, **kw)))
    plan = cli_json("optimize", path, "--json", "-q", "--model", model)
    leg = plan["legs"][0]
    assert plan["status"] == "optimal" and leg["parts"][0]["fraction"] == 1.0
    best = gp.optimize_leg(petrel, length, along, across, current_depth_m=depth, margins=margins,
                           model=model, **kw)
    # Every field optimize_leg returns is the plan's, to the last bit (JSON
    # floats round-trip exactly), margins_kept included.
    assert {k: leg[k] for k in best} == best
    assert best["depth_m"] <= 1500.0 * (1.0 - plan["margins"]["depth_rating_fraction"])
    for phase in ("descent", "ascent"):
        kept = best[phase]["margins_kept"]
        asked = plan["margins"]
        assert kept["ballast_fraction"] >= asked["ballast_fraction"] - 1e-9
        assert kept["r_p1_m"] >= asked["r_p1_m"] - 1e-9
        assert kept["depth_rating_fraction"] >= asked["depth_rating_fraction"] - 1e-9
        # Against the true limits: 0.7 kg of ballast, a 1500 m rating.
        assert kept["ballast_kg"] == pytest.approx(0.7 - abs(best[phase]["ballast_kg"]), abs=1e-15)
        assert kept["depth_rating_m"] == pytest.approx(1500.0 - best["depth_m"], abs=1e-12)
    if model != "paper":
        return  # the depth-resolved phases report time-mean velocities, not the setting
    # The same setting through leg_cost (margins_kept as columns).
    d, a = best["descent"], best["ascent"]
    r = gp.leg_cost(petrel, length, along, across, d["speed_mps"], abs(d["gamma_deg"]), best["depth_m"],
                    speed_ascent_mps=a["speed_mps"], gamma_ascent_deg=a["gamma_deg"], current_depth_m=depth,
                    margins=margins, model=model,
                    **{k: v for k, v in kw.items() if k in ("current_down_mps", "t_add_s", "t_com_s")})
    assert r["energy_j"] == pytest.approx(best["energy_j"], rel=1e-12)
    for phase in ("descent", "ascent"):
        for k, v in best[phase]["margins_kept"].items():
            assert r[phase]["margins_kept"][k] == pytest.approx(v, rel=1e-9, abs=1e-12), (phase, k)


def test_margins_defaults_match_the_mission_format(petrel):
    # None (no `margins` key), {} (every field defaulted) and the documented
    # defaults written out are one and the same.
    written = {"ballast_fraction": 0.1, "r_p1_m": 0.002, "depth_rating_fraction": 0.05, "altitude_m": 20.0}
    args = (petrel, 30_000.0, 0.05, 0.05)
    ref = gp.optimize_leg(*args, t_add_s=600.0)
    assert gp.optimize_leg(*args, t_add_s=600.0, margins={}) == ref
    assert gp.optimize_leg(*args, t_add_s=600.0, margins=written) == ref
    # The default ballast reserve binds on Petrel-II: 10.0% kept, not more.
    assert min(ref[p]["margins_kept"]["ballast_fraction"] for p in ("descent", "ascent")) \
        == pytest.approx(0.1, abs=1e-6)
    bare = gp.optimize_leg(*args, t_add_s=600.0, margins=NO_MARGINS)
    assert bare["energy_j"] < ref["energy_j"]
    assert gp.optimize_leg(*args, t_add_s=600.0, margins={**NO_MARGINS, "altitude_m": 0.0}) == bare


def test_leg_cost_refuses_settings_inside_the_margins(petrel):
    # A setting whose ballast lies between 90% and 100% of Petrel-II's
    # 0.7 kg flies on the bare limits and not with the default reserve.
    speed, gamma, depth = np.array([0.35, 0.4]), 25.0, 600.0
    ev = gp.evaluate(petrel, speed, gamma, depth)
    ballast = np.maximum(abs(ev["descent"]["ballast_kg"]), abs(ev["ascent"]["ballast_kg"]))
    assert ballast[0] < 0.63 < ballast[1] < 0.7
    on = gp.leg_cost(petrel, 10_000.0, 0.0, 0.0, speed, gamma, depth)
    off = gp.leg_cost(petrel, 10_000.0, 0.0, 0.0, speed, gamma, depth, margins=NO_MARGINS)
    assert list(on["feasible"]) == [True, False] and list(off["feasible"]) == [True, True]
    assert "exceeds 0.630 kg" in on["reason"][1] and np.isinf(on["energy_j"][1])
    assert on["energy_j"][0] == off["energy_j"][0]
    # margins_kept is measured against the true limits, by hand.
    lim = petrel.to_dict()["limits"]
    for phase in ("descent", "ascent"):
        m_b, r_p1 = ev[phase]["ballast_kg"], ev[phase]["r_p1_m"]
        kept = off[phase]["margins_kept"]
        assert kept["ballast_kg"] == pytest.approx(0.7 - abs(m_b), abs=1e-15)
        assert kept["ballast_fraction"] == pytest.approx((0.7 - abs(m_b)) / 0.7, rel=1e-14)
        assert kept["r_p1_m"] == pytest.approx(
            np.minimum(r_p1 - lim["r_p1_min_m"], lim["r_p1_max_m"] - r_p1), abs=1e-15)
        assert kept["depth_rating_m"] == pytest.approx(1500.0 - depth)
        assert np.isnan(on[phase]["margins_kept"]["ballast_kg"][1])


BAD_MARGINS = [
    {"ballast_fraction": 1.0},
    {"r_p1_m": 0.05},
    {"ballast_fraction": "ten"},
    {"ballast": 0.1},
    {"altitude_m": -1.0},
    {"depth_rating_fraction": float("nan")},
    "on",
]


@pytest.mark.parametrize("bad", BAD_MARGINS, ids=[json.dumps(b) for b in BAD_MARGINS])
def test_bad_margins_raise_the_loaders_message(petrel, cli, tmp_path, bad):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(one_leg_mission(10_000.0, 0.0, 0.0, bad)))
    code, _, err = cli("optimize", path, "-q")
    assert code == 2
    for call in (lambda: gp.optimize_leg(petrel, 10_000.0, margins=bad),
                 lambda: gp.leg_cost(petrel, 10_000.0, 0.0, 0.0, 0.35, 25.0, 500.0, margins=bad)):
        with pytest.raises(ValueError) as e:
            call()
        msg = str(e.value)
        assert msg.startswith("field `margins")
        # The CLI's line is `error: FILE:LINE[:COLUMN]: field `margins...`: ...`.
        assert err.strip().endswith(msg), (msg, err)


def test_optimize_leg_beats_a_brute_force_grid(petrel):
    length, along, across = 25_000.0, -0.1, 0.12
    s = np.linspace(0.1, 0.8, 36)[:, None, None]
    g = np.linspace(15.0, 45.0, 31)[None, :, None]
    z = np.linspace(50.0, 1000.0, 39)[None, None, :]
    grid = gp.leg_cost(petrel, length, along, across, s, g, z, t_add_s=600.0)
    assert grid["energy_j"].shape == (36, 31, 39)
    assert np.isinf(grid["energy_j"][~grid["feasible"]]).all()
    brute = grid["energy_j"].min()
    best = gp.optimize_leg(petrel, length, along, across, symmetric=True, t_add_s=600.0)
    assert best["energy_j"] <= brute * (1 + 1e-9)
    assert best["energy_j"] > 0.9 * brute
    free = gp.optimize_leg(petrel, length, along, across, t_add_s=600.0)
    assert free["energy_j"] <= best["energy_j"] * (1 + 1e-12)
    # A price of time buys speed.
    fast = gp.optimize_leg(petrel, length, along, across, t_add_s=600.0, time_weight_w=20.0)
    assert fast["time_s"] < free["time_s"] and fast["energy_j"] >= free["energy_j"]


def test_profile_current_is_depth_averaged(petrel):
    depth = np.array([0.0, 200.0, 1000.0])
    along = np.array([0.3, 0.0, -0.1])
    across = np.array([0.0, 0.1, 0.1])
    zs = np.array([100.0, 400.0, 900.0])
    r = gp.leg_cost(petrel, 40_000.0, along, across, 0.35, 25.0, zs, current_depth_m=depth)
    for i, z in enumerate(zs):
        # The average over 0..z of the piecewise-linear profile, by hand.
        fine = np.linspace(0.0, z, 200_001)
        a = trapezoid(np.interp(fine, depth, along), fine) / z
        c = trapezoid(np.interp(fine, depth, across), fine) / z
        u = gp.leg_cost(petrel, 40_000.0, a, c, 0.35, 25.0, z)
        assert r["energy_j"][i] == pytest.approx(u["energy_j"], rel=1e-9)
    best = gp.optimize_leg(petrel, 40_000.0, along, across, current_depth_m=depth)
    assert best["feasible"]


def test_infeasible_legs_cost_infinity_with_a_reason(petrel):
    r = gp.leg_cost(petrel, 10_000.0, 0.0, [0.0, 0.5], 0.35, 25.0, 500.0)
    assert list(r["feasible"]) == [True, False]
    assert r["reason"][0] is None and "cross-current 0.500 m/s exceeds" in r["reason"][1]
    assert np.isinf(r["energy_j"][1]) and np.isinf(r["time_s"][1]) and np.isnan(r["ground_speed_mps"][1])
    scalar = gp.leg_cost(petrel, 10_000.0, -0.5, 0.0, 0.35, 25.0, 500.0)
    assert not scalar["feasible"] and "head current" in scalar["reason"]
    none = gp.optimize_leg(petrel, 10_000.0, -1.5, 0.0)
    assert none == {"feasible": False, "reason": none["reason"]} and none["reason"]


def test_bad_leg_inputs_name_the_field(petrel):
    with pytest.raises(ValueError, match=r"^leg_cost: at index \(1,\): field `length_m`: must be a positive length"):
        gp.leg_cost(petrel, [1000.0, -1.0], 0.0, 0.0, 0.35, 25.0, 500.0)
    with pytest.raises(ValueError, match=r"field `current_across_mps`: must be a finite number, got NaN"):
        gp.leg_cost(petrel, 1000.0, 0.0, np.nan, 0.35, 25.0, 500.0)
    with pytest.raises(ValueError, match=r"field `speed_mps`: value 20 must be"):
        gp.leg_cost(petrel, 1000.0, 0.0, 0.0, 20.0, 30.0, 500.0)
    with pytest.raises(ValueError, match=r"field `current_along_mps\[1\]`: must be a finite number"):
        gp.leg_cost(petrel, 1000.0, [0.1, np.nan], [0.0, 0.0], 0.3, 30.0, 500.0, current_depth_m=[0.0, 100.0])
    with pytest.raises(ValueError, match=r"field `current_depth_m\[1\]`: depths must increase strictly"):
        gp.optimize_leg(petrel, 1000.0, [0.1, 0.1], [0.0, 0.0], current_depth_m=[100.0, 50.0])
    with pytest.raises(ValueError, match=r"field `current_across_mps`: has 1 values but depth_m has 2"):
        gp.optimize_leg(petrel, 1000.0, [0.1, 0.1], [0.0], current_depth_m=[0.0, 50.0])
    with pytest.raises(ValueError, match=r"^field `gamma_deg`: inverted bounds \[40, 20\]"):
        gp.optimize_leg(petrel, 1000.0, gamma_deg=(40.0, 20.0))
    with pytest.raises(ValueError, match=r"^field `time_weight_w`"):
        gp.optimize_leg(petrel, 1000.0, time_weight_w=-1.0)
    with pytest.raises(ValueError, match=r"^field `t_com_s`: value -5 must be"):
        gp.optimize_leg(petrel, 1000.0, t_com_s=-5.0)

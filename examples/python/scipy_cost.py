"""glider_plan.evaluate as the cost inside scipy.optimize.

Finds the cycle (speed through the water, glide angle, dive depth) that
uses the least energy per metre over ground in still water, in two ways:
scipy's differential evolution, which hands the whole population to one
vectorised `evaluate` call per generation, polished by Nelder-Mead on
scalar calls; and glider_plan's own leg optimizer on a 100 km leg, which
minimises the same quantity. Run:

    python examples/python/scipy_cost.py
"""

import numpy as np
from scipy.optimize import differential_evolution, minimize

import glider_plan as gp

VEHICLE = gp.Vehicle.builtin("petrel-ii")
SURFACE = dict(t_add_s=600.0, t_com_s=300.0)  # s per cycle
BOUNDS = [(0.1, 0.8), (15.0, 45.0), (50.0, 1000.0)]  # V_r m/s, |gamma| deg, depth m
PENALTY_J_PER_M = 1e6


def energy_per_metre(x):
    """J per metre over ground of the cycle(s) x = (speed_mps, gamma_deg, depth_m),
    shape (3,) or (3, S); infeasible cycles cost a penalty."""
    speed, gamma, depth = np.asarray(x, dtype=float)
    r = gp.evaluate(VEHICLE, speed, gamma, depth, **SURFACE)
    # Horizontal distance per cycle: V_r cos(gamma) over the gliding time.
    metres = speed * np.cos(np.radians(gamma)) * r["time_s"]["navigation"]
    with np.errstate(invalid="ignore"):
        cost = r["energy_j"]["total"] / metres
    return np.where(r["feasible"], cost, PENALTY_J_PER_M)


def main():
    de = differential_evolution(energy_per_metre, BOUNDS, vectorized=True, updating="deferred",
                                seed=1, tol=1e-10, polish=False, popsize=40)
    nm = minimize(lambda x: float(energy_per_metre(x)), de.x, method="Nelder-Mead",
                  bounds=BOUNDS, options={"xatol": 1e-8, "fatol": 1e-10})
    speed, gamma, depth = nm.x
    r = gp.evaluate(VEHICLE, speed, gamma, depth, **SURFACE)
    print(f"scipy (differential evolution, {de.nfev} points in {de.nit} vectorised calls; "
          f"then Nelder-Mead, {nm.nfev} calls):")
    print(f"  V_r {speed:.4f} m/s, |gamma| {gamma:.3f} deg, depth {depth:.1f} m: "
          f"{nm.fun:.4f} J/m, cycle {r['energy_j']['total'] / 1e3:.2f} kJ in "
          f"{r['time_s']['cycle'] / 3600:.2f} h, pitch {r['descent']['pitch_deg']:.2f} deg")

    length = 100_000.0
    # evaluate reports on the vehicle's bare limits; optimize_leg keeps the
    # mission's margins unless told not to: the same problem for both here.
    bare = {"ballast_fraction": 0.0, "r_p1_m": 0.0, "depth_rating_fraction": 0.0}
    best = gp.optimize_leg(VEHICLE, length, 0.0, 0.0, symmetric=True, margins=bare, **SURFACE)
    d = best["descent"]
    print("glider_plan.optimize_leg (100 km, still water, symmetric):")
    print(f"  V_r {d['speed_mps']:.4f} m/s, |gamma| {abs(d['gamma_deg']):.3f} deg, "
          f"depth {best['depth_m']:.1f} m: {best['energy_j'] / length:.4f} J/m")
    gap = (nm.fun - best["energy_j"] / length) / (best["energy_j"] / length)
    print(f"  scipy's optimum differs by {100 * gap:+.4f}%")


if __name__ == "__main__":
    main()

"""Plan a glider transect through the depth-averaged current of an xarray
Dataset.

A synthetic CMEMS-like forecast is made here (eastward and northward
velocity on depth x latitude x longitude, with CF attributes): a westward
jet along 18 N that fades with depth, over a weak northward drift. The
coordinates and velocities are found by their CF attributes, not by their
names. Each leg of the route gets the current profile at its midpoint,
projected on the track, and glider_plan.optimize_leg picks the least-energy
cycle for the depth average each dive feels; then the whole mission is
planned by glider_plan.plan on the same field written as a current grid
(the planner follows the field every kilometre along each leg). Run:

    python examples/python/xarray_plan.py
"""

import json
import math
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

import glider_plan as gp

# NumPy 2 renamed trapz.
trapezoid = getattr(np, "trapezoid", None) or np.trapz

EARTH_RADIUS_M = 6_371_000.0
SURFACE = dict(t_add_s=600.0, t_com_s=300.0)
ROUTE = [(16.6, 112.4), (17.6, 113.6), (18.4, 114.8), (19.4, 116.2)]  # (lat, lon), degrees


def synthetic_forecast():
    lat = np.round(np.arange(16.0, 20.001, 0.1), 6)
    lon = np.round(np.arange(112.0, 117.001, 0.1), 6)
    depth = np.array([0.0, 25.0, 50.0, 100.0, 200.0, 300.0, 500.0, 700.0, 1000.0, 1500.0])
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    jet = 0.45 * np.exp(-(((la - 18.0) / 0.35) ** 2)) * (1.0 + 0.2 * np.sin(np.radians(lo * 40.0)))
    fade = np.exp(-depth / 250.0)[:, None, None]
    uo = -jet[None] * fade                                   # westward jet, m/s
    vo = 0.05 + 0.03 * np.cos(np.radians(la * 60.0))[None] * fade  # northward drift, m/s
    vel = {"units": "m s-1"}
    return xr.Dataset(
        {
            "uo": (("depth", "latitude", "longitude"), uo, {**vel, "standard_name": "eastward_sea_water_velocity"}),
            "vo": (("depth", "latitude", "longitude"), vo, {**vel, "standard_name": "northward_sea_water_velocity"}),
        },
        coords={
            "depth": ("depth", depth, {"standard_name": "depth", "units": "m", "positive": "down", "axis": "Z"}),
            "latitude": ("latitude", lat, {"standard_name": "latitude", "units": "degrees_north", "axis": "Y"}),
            "longitude": ("longitude", lon, {"standard_name": "longitude", "units": "degrees_east", "axis": "X"}),
        },
    )


def by_standard_name(ds, name):
    """The variable or coordinate whose CF standard_name is `name`."""
    for v in list(ds.coords.values()) + list(ds.data_vars.values()):
        if v.attrs.get("standard_name") == name:
            return v
    raise KeyError(f"no variable with standard_name {name}")


def length_and_bearing(a, b):
    """Great-circle length (m) and initial bearing (rad, clockwise from north)."""
    p1, p2 = math.radians(a[0]), math.radians(b[0])
    dl = math.radians(b[1] - a[1])
    h = math.sin((p2 - p1) / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    length = 2 * EARTH_RADIUS_M * math.asin(min(1.0, math.sqrt(h)))
    y = math.sin(dl) * math.cos(p2)
    x = math.cos(p1) * math.sin(p2) - math.sin(p1) * math.cos(p2) * math.cos(dl)
    return length, math.atan2(y, x) % (2 * math.pi)


def per_leg(ds, vehicle):
    u, v = by_standard_name(ds, "eastward_sea_water_velocity"), by_standard_name(ds, "northward_sea_water_velocity")
    lat, lon, z = (by_standard_name(ds, n) for n in ("latitude", "longitude", "depth"))
    total_j = total_s = 0.0
    print("per leg, profile at the midpoint, glider_plan.optimize_leg:")
    print(" leg   km  track   depth  V_r down/up  |gamma| down/up  DAC along/across  energy kJ  time h")
    for k, (a, b) in enumerate(zip(ROUTE, ROUTE[1:]), start=1):
        length, bearing = length_and_bearing(a, b)
        mid = {lat.name: (a[0] + b[0]) / 2, lon.name: (a[1] + b[1]) / 2}
        east, north = u.interp(mid).values, v.interp(mid).values
        along = north * math.cos(bearing) + east * math.sin(bearing)
        across = -north * math.sin(bearing) + east * math.cos(bearing)
        best = gp.optimize_leg(vehicle, length, along, across, current_depth_m=z.values, **SURFACE)
        if not best["feasible"]:
            print(f" {k:>3}  infeasible: {best['reason']}")
            continue
        d, up = best["descent"], best["ascent"]
        # The depth-averaged current the chosen dives feel, by hand.
        zz = np.linspace(0.0, best["depth_m"], 2001)
        dac_a = trapezoid(np.interp(zz, z.values, along), zz) / best["depth_m"]
        dac_c = trapezoid(np.interp(zz, z.values, across), zz) / best["depth_m"]
        print(f" {k:>3} {length / 1e3:5.1f} {math.degrees(bearing):5.1f}° {best['depth_m']:6.0f}"
              f"  {d['speed_mps']:.3f}/{up['speed_mps']:.3f}    {abs(d['gamma_deg']):5.2f}/{up['gamma_deg']:5.2f}"
              f"      {dac_a:+.3f}/{dac_c:+.3f}    {best['energy_j'] / 1e3:8.1f}  {best['time_s'] / 3600:6.1f}")
        total_j += best["energy_j"]
        total_s += best["time_s"]
    print(f" total {total_j / 1e3:.1f} kJ, {total_s / 3600:.1f} h")
    return total_j


def whole_mission(ds, folder):
    """The same field as a mission's current grid, planned by glider_plan.plan."""
    u, v = by_standard_name(ds, "eastward_sea_water_velocity"), by_standard_name(ds, "northward_sea_water_velocity")
    lat, lon, z = (by_standard_name(ds, n) for n in ("latitude", "longitude", "depth"))
    dims = (z.name, lat.name, lon.name)
    grid = {
        "description": "synthetic forecast from examples/python/xarray_plan.py",
        "lat": lat.values.tolist(), "lon": lon.values.tolist(), "depth_m": z.values.tolist(),
        "north_mps": v.transpose(*dims).values.tolist(), "east_mps": u.transpose(*dims).values.tolist(),
    }
    (folder / "forecast-grid.json").write_text(json.dumps(grid))
    mission = {
        "name": "xarray transect",
        "surface": SURFACE,
        "current": {"grid": {"file": "forecast-grid.json"}},
        "waypoints": [{"name": f"WP{i}", "lat": a, "lon": b} for i, (a, b) in enumerate(ROUTE)],
    }
    plan = gp.plan(mission, base_dir=folder)
    print(f"whole mission, glider_plan.plan on the grid: status {plan['status']}, "
          f"{plan['total']['energy_j'] / 1e3:.1f} kJ, {plan['total']['time_s'] / 3600:.1f} h, "
          f"{plan['total']['distance_m'] / 1e3:.1f} km; baseline saving {plan['baseline']['saving_percent']:.1f}%")
    for leg in plan["legs"]:
        print(f"  leg {leg['leg']}: depth {leg['depth_m']:.0f} m, {leg['energy_j'] / 1e3:.1f} kJ, "
              f"headings {leg['descent']['heading_deg']:.1f}/{leg['ascent']['heading_deg']:.1f}° "
              f"on track {leg['track_deg']:.1f}°")
    return plan["total"]["energy_j"]


def main():
    ds = synthetic_forecast()
    vehicle = gp.Vehicle.builtin("petrel-ii")
    legs_j = per_leg(ds, vehicle)
    with tempfile.TemporaryDirectory() as tmp:
        plan_j = whole_mission(ds, Path(tmp))
    print(f"midpoint profiles vs the field followed along the legs: {100 * (legs_j - plan_j) / plan_j:+.2f}% energy")


if __name__ == "__main__":
    main()

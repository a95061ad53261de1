#!/usr/bin/env python3
"""Writes the ensemble fixture: eight members of a CMEMS-like 6-day forecast (daily steps from 2025-12-23T00Z)
in which an eastward jet lies NORTH of a west-to-east route in members 0-3
and SOUTH of it in members 4-7, the same members as one file with a member
dimension and as eight separate files, plus two bad members.

    python3 -m venv /tmp/ncvenv && /tmp/ncvenv/bin/pip install netCDF4 numpy
    /tmp/ncvenv/bin/python tests/data/ensemble/make_ensemble.py

The route of the fixture runs due east along 36.0 N from 14.2 E to 15.3 E
(99 km). The jet is a Gaussian band of eastward current centred
JET_OFFSET_DEG of latitude off the route, half-width JET_SIGMA_M, its core
speed JET_SPEED_MPS[k] per member (a little different in each, so that no
two members are equal), decaying as exp(-z / JET_DECAY_M), over a weak
background (BACKGROUND_EAST_MPS). On the route itself the jet is below
1e-3 m/s in every member: the straight leg costs the same in all of them.
The mean of the members has a half-strength jet both north and south, a
current no member has (the reason to plan against the members, not the
mean).

Files (next to this script):
- jets-members.nc: dims (member, time, depth, latitude, longitude); the
  coordinate variable `member` (int) has standard_name "realization";
  uo/vo packed shorts (scale_factor 0.001, _FillValue -32767), zlib.
- jets-m0.nc ... jets-m7.nc: each member alone, the same layout without
  the member dimension (the same packed values, so a reader gets the same
  numbers from either form).
- jets-short.nc: member 0 with only the first 2 of the 6 time steps (a
  member missing the steps a 3-day route needs).
- jets-salinity.nc: member 0's grid with sea-water salinity `so` and no
  velocities (a member of other variables).
- members.json: per member, the jet's side (+1 north, -1 south) and core
  speed, and the unpacked (uo, vo) at a few nodes read back with netCDF4,
  for the Rust reader to match.
"""

import json
import os

import numpy as np
from netCDF4 import Dataset

HERE = os.path.dirname(os.path.abspath(__file__))

MEMBERS = 8
ROUTE_LAT = 36.0
JET_OFFSET_DEG = 0.12  # jet centre 13.3 km north or south of the route
JET_SIGMA_M = 4_000.0
JET_SPEED_MPS = [0.50, 0.46, 0.54, 0.48, 0.52, 0.47, 0.53, 0.49]
JET_SIDE = [1, 1, 1, 1, -1, -1, -1, -1]
JET_DECAY_M = 800.0
BACKGROUND_EAST_MPS = 0.01
DEPTHS = [0.0, 50.0, 100.0, 200.0, 500.0, 1000.0]
BASE_H = 666_000.0  # 2025-12-23T00:00:00Z in hours since 1950-01-01
STEPS_H = 24.0 * np.arange(6)


def jet_field(member, t_h, z, lat, lon):
    """(u east, v north), m/s, of one member: the jet meanders slowly north
    and south by 1 km with a 4-day period, so the field depends on time."""
    m_lat = 111_195.0
    centre = ROUTE_LAT + JET_SIDE[member] * JET_OFFSET_DEG
    meander_m = 1_000.0 * np.sin(2 * np.pi * t_h / 96.0)
    dy = (lat - centre) * m_lat - meander_m
    core = JET_SPEED_MPS[member] * np.exp(-0.5 * (dy / JET_SIGMA_M) ** 2)
    u = BACKGROUND_EAST_MPS + core * np.exp(-z / JET_DECAY_M)
    v = np.zeros_like(u) + 0.0 * lon
    return u, v


def axes():
    lat = np.round(35.7 + np.arange(29) / 48.0, 6)  # 35.7 .. 36.283 N, 2.3 km
    lon = np.round(14.1 + np.arange(32) / 24.0, 6)  # 14.1 .. 15.39 E
    return lat, lon, np.array(DEPTHS)


def define_axes(ds, lat, lon, depth, times, member=False):
    dims = [("time", len(times)), ("depth", len(depth)), ("latitude", len(lat)), ("longitude", len(lon))]
    if member:
        dims = [("member", MEMBERS)] + dims
    for name, n in dims:
        ds.createDimension(name, n)
    coords = [
        ("time", times, {"units": "hours since 1950-01-01", "calendar": "gregorian",
                         "standard_name": "time", "axis": "T"}, "f8"),
        ("depth", depth, {"units": "m", "positive": "down", "standard_name": "depth", "axis": "Z"}, "f4"),
        ("latitude", lat, {"units": "degrees_north", "standard_name": "latitude", "axis": "Y"}, "f4"),
        ("longitude", lon, {"units": "degrees_east", "standard_name": "longitude", "axis": "X"}, "f4"),
    ]
    if member:
        coords = [("member", np.arange(MEMBERS), {"standard_name": "realization",
                                                  "long_name": "ensemble member"}, "i4")] + coords
    for name, vals, attrs, typ in coords:
        var = ds.createVariable(name, typ, (name,))
        for k, v in attrs.items():
            setattr(var, k, v)
        var[:] = vals


def velocity(ds, name, std, dims, vals):
    chunks = tuple(1 if d in ("member", "time") else ds.dimensions[d].size for d in dims)
    var = ds.createVariable(name, "i2", dims, zlib=True, complevel=4, shuffle=True,
                            chunksizes=chunks, fill_value=-32767)
    var.standard_name = std
    var.units = "m s-1"
    var.scale_factor = 0.001
    var.add_offset = 0.0
    var[:] = vals


def member_values(k, steps_h):
    lat, lon, depth = axes()
    T, Z, Y, X = np.meshgrid(steps_h, depth, lat, lon, indexing="ij")
    return jet_field(k, T, Z, Y, X)


def make_members_file(path):
    lat, lon, depth = axes()
    with Dataset(path, "w", format="NETCDF4") as ds:
        ds.Conventions = "CF-1.6"
        ds.title = "Eight-member jet ensemble (glider-plan test fixture)"
        define_axes(ds, lat, lon, depth, BASE_H + STEPS_H, member=True)
        us, vs = zip(*(member_values(k, STEPS_H) for k in range(MEMBERS)))
        dims = ("member", "time", "depth", "latitude", "longitude")
        velocity(ds, "uo", "eastward_sea_water_velocity", dims, np.stack(us))
        velocity(ds, "vo", "northward_sea_water_velocity", dims, np.stack(vs))


def make_member_file(path, k, steps_h=STEPS_H, salinity=False):
    lat, lon, depth = axes()
    with Dataset(path, "w", format="NETCDF4") as ds:
        ds.Conventions = "CF-1.6"
        ds.title = f"Jet ensemble member {k} (glider-plan test fixture)"
        define_axes(ds, lat, lon, depth, BASE_H + steps_h)
        dims = ("time", "depth", "latitude", "longitude")
        if salinity:
            so = ds.createVariable("so", "f4", dims, zlib=True)
            so.standard_name = "sea_water_salinity"
            so.units = "1e-3"
            so[:] = 35.0
            return
        u, v = member_values(k, steps_h)
        velocity(ds, "uo", "eastward_sea_water_velocity", dims, u)
        velocity(ds, "vo", "northward_sea_water_velocity", dims, v)


def read_back(path, nodes):
    out = []
    with Dataset(path) as ds:
        ds.set_auto_maskandscale(True)
        lat = ds["latitude"][:].astype(float)
        lon = ds["longitude"][:].astype(float)
        depth = ds["depth"][:].astype(float)
        for (m, t, z, i, j) in nodes:
            out.append({"member": m, "time_index": t, "depth_m": float(depth[z]),
                        "lat": float(lat[i]), "lon": float(lon[j]),
                        "east_mps": float(ds["uo"][m, t, z, i, j]),
                        "north_mps": float(ds["vo"][m, t, z, i, j])})
    return out


def main():
    make_members_file(os.path.join(HERE, "jets-members.nc"))
    for k in range(MEMBERS):
        make_member_file(os.path.join(HERE, f"jets-m{k}.nc"), k)
    make_member_file(os.path.join(HERE, "jets-short.nc"), 0, steps_h=STEPS_H[:2])
    make_member_file(os.path.join(HERE, "jets-salinity.nc"), 0, salinity=True)
    # Nodes on each jet's core (lat index 6 = 35.825 N, 22 = 36.158 N; the
    # cores sit at 35.88 / 36.12 N) and on the route (index 14 = 36.0 N).
    nodes = [(m, t, z, i, j) for m in (0, 3, 4, 7) for (t, z, i, j) in
             [(0, 0, 14, 5), (1, 0, 22, 10), (2, 3, 6, 20), (4, 5, 22, 31), (3, 1, 6, 0)]]
    meta = {
        "members": [{"member": k, "jet_side": JET_SIDE[k], "jet_speed_mps": JET_SPEED_MPS[k]}
                    for k in range(MEMBERS)],
        "route": {"lat": ROUTE_LAT, "lon_from": 14.2, "lon_to": 15.3},
        "jet_offset_deg": JET_OFFSET_DEG, "jet_sigma_m": JET_SIGMA_M, "jet_decay_m": JET_DECAY_M,
        "nodes": read_back(os.path.join(HERE, "jets-members.nc"), nodes),
    }
    with open(os.path.join(HERE, "members.json"), "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Writes the small NetCDF-4 current fixtures the tests read, and the values
an independent reader (netCDF4-python, which unpacks and masks as CF says)
gets back from them.

    python3 -m venv /tmp/ncvenv && /tmp/ncvenv/bin/pip install netCDF4 numpy
    /tmp/ncvenv/bin/python tests/data/netcdf/make_fixtures.py

Files (next to this script):
- cmems-like.nc: CMEMS layout (uo/vo, depth, latitude, longitude, time in
  "hours since 1950-01-01"), velocities packed as shorts (scale_factor 0.001,
  _FillValue -32767), zlib level 4 with shuffle, chunked (1, 5, 7, 7). Land in
  the north-east corner, a sea floor shoaling eastward (fill values below it).
- hycom-like.nc: HYCOM / GOFS layout (water_u/water_v, lon 0..360 east,
  lat, depth, time in "hours since 2000-01-01 00:00:00"), shorts with
  scale_factor 0.001, _FillValue and missing_value -30000, zlib.
- routing-eddy.nc: a CMEMS-like 5-day forecast for routing (uo/vo packed
  shorts, zlib): a surface-intensified cyclonic eddy drifting north-west
  across a west-to-east route at 36 N, an island north of the route, a
  coast with a shelf along the north edge and a bank (floor 130 m) south of
  the route, land and the floor given by fill values. See routing_field.
- expected.json: per file, unpacked values at a few nodes read back with
  netCDF4 (NaN written as null), for the Rust reader to match.
"""

import json
import os

import numpy as np
from netCDF4 import Dataset

HERE = os.path.dirname(os.path.abspath(__file__))

CMEMS_DEPTHS = [0.494, 1.541, 2.646, 5.078, 10.536, 21.599, 47.374, 97.041, 200.32, 541.09]


def cmems_field(t_h, z, lat, lon):
    """Velocities, m/s: a rotation of period 4 days decaying with depth, over a drift."""
    w = 2 * np.pi * t_h / 96.0
    decay = np.exp(-z / 150.0)
    u = 0.25 * np.cos(w) * decay + 0.05 * (lon - 4.75) + 0.02
    v = 0.15 * np.sin(w) * decay - 0.04 * (lat - 60.5)
    return u, v


def cmems_floor(lat, lon):
    """Sea floor depth, m: 600 m in the west shoaling to 60 m in the east."""
    return 600.0 - 540.0 * (lon - 4.0) / 1.5


def make_cmems(path):
    lat = np.round(60.0 + np.arange(13) / 12.0, 6)
    lon = np.round(4.0 + np.arange(19) / 12.0, 6)
    depth = np.array(CMEMS_DEPTHS)
    base_h = 666_000.0  # 2025-12-23T00:00:00Z in hours since 1950-01-01
    times = base_h + 24.0 * np.arange(4)
    with Dataset(path, "w", format="NETCDF4") as ds:
        ds.Conventions = "CF-1.6"
        ds.title = "CMEMS-like synthetic forecast (glider-plan test fixture)"
        for name, n in [("time", len(times)), ("depth", len(depth)), ("latitude", len(lat)), ("longitude", len(lon))]:
            ds.createDimension(name, n)
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "hours since 1950-01-01"
        t.calendar = "gregorian"
        t.standard_name = "time"
        t.axis = "T"
        t[:] = times
        d = ds.createVariable("depth", "f4", ("depth",))
        d.units = "m"
        d.positive = "down"
        d.standard_name = "depth"
        d.axis = "Z"
        d[:] = depth
        la = ds.createVariable("latitude", "f4", ("latitude",))
        la.units = "degrees_north"
        la.standard_name = "latitude"
        la[:] = lat
        lo = ds.createVariable("longitude", "f4", ("longitude",))
        lo.units = "degrees_east"
        lo.standard_name = "longitude"
        lo[:] = lon
        T, Z, Y, X = np.meshgrid(times - base_h, depth, lat, lon, indexing="ij")
        u, v = cmems_field(T, Z, Y, X)
        floor = cmems_floor(Y, X)
        land = (Y > 60.75) & (X > 5.25)
        mask = (Z > floor) | land
        for name, std, vals in [
            ("uo", "eastward_sea_water_velocity", u),
            ("vo", "northward_sea_water_velocity", v),
        ]:
            var = ds.createVariable(
                name, "i2", ("time", "depth", "latitude", "longitude"),
                zlib=True, complevel=4, shuffle=True, chunksizes=(1, 5, 7, 7), fill_value=-32767,
            )
            var.standard_name = std
            var.units = "m s-1"
            var.scale_factor = 0.001
            var.add_offset = 0.0
            var[:] = np.ma.masked_array(vals, mask=mask)


def make_hycom(path):
    lat = 18.0 + 0.25 * np.arange(17)
    lon = 200.0 + 0.25 * np.arange(25)
    depth = np.array([0.0, 10.0, 50.0, 200.0])
    times = 227_904.0 + 3.0 * np.arange(3)  # 2025-12-31T00:00:00Z in hours since 2000-01-01
    with Dataset(path, "w", format="NETCDF4") as ds:
        ds.Conventions = "CF-1.0"
        ds.title = "HYCOM-like synthetic subset (glider-plan test fixture)"
        for name, n in [("time", len(times)), ("depth", len(depth)), ("lat", len(lat)), ("lon", len(lon))]:
            ds.createDimension(name, n)
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "hours since 2000-01-01 00:00:00"
        t.calendar = "gregorian"
        t.axis = "T"
        t[:] = times
        d = ds.createVariable("depth", "f8", ("depth",))
        d.units = "m"
        d.positive = "down"
        d.axis = "Z"
        d[:] = depth
        la = ds.createVariable("lat", "f8", ("lat",))
        la.units = "degrees_north"
        la.axis = "Y"
        la[:] = lat
        lo = ds.createVariable("lon", "f8", ("lon",))
        lo.units = "degrees_east"
        lo.axis = "X"
        lo[:] = lon
        T, Z, Y, X = np.meshgrid(times - times[0], depth, lat, lon, indexing="ij")
        u = -0.3 * np.exp(-Z / 100.0) + 0.01 * (X - 203.0) + 0.02 * T / 6.0
        v = 0.1 * np.exp(-Z / 100.0) + 0.01 * (Y - 20.0)
        for name, vals in [("water_u", u), ("water_v", v)]:
            var = ds.createVariable(
                name, "i2", ("time", "depth", "lat", "lon"), zlib=True, complevel=4, fill_value=-30000,
            )
            var.long_name = "Eastward Water Velocity" if name == "water_u" else "Northward Water Velocity"
            var.units = "m/s"
            var.scale_factor = 0.001
            var.add_offset = 0.0
            var.missing_value = np.int16(-30000)
            var[:] = vals


ROUTING_DEPTHS = [0.494, 10.536, 29.444, 65.807, 130.666, 266.04, 541.089, 1062.44]

# The routing fixture's features (degrees, m, m/s, hours); the Rust tests
# name the island and the bank by these boxes.
EDDY_LAT0, EDDY_LON0 = 35.93, 14.70  # centre at the first step
EDDY_DRIFT_MPS = (-0.03, 0.03)  # east, north
EDDY_RADIUS_M = 15_000.0  # radius of the fastest swirl
EDDY_SPEED_MPS = 0.35
EDDY_DECAY_M = 300.0
BACKGROUND_EAST_MPS = 0.04
ISLAND = ((36.08, 36.17), (14.79, 14.92))  # (lat range, lon range), land
BANK = ((35.75, 35.85), (14.75, 14.96))  # floor at the 130.666 m level
COAST_LAT = 36.4  # land north of this; the shelf shoals toward it from 36.25


def routing_field(t_h, z, lat, lon):
    """Velocities, m/s: a cyclonic (anticlockwise) eddy, its swirl
    v(r) = V (r/R) exp((1 - (r/R)^2) / 2) decaying as exp(-z/D), its centre
    drifting at EDDY_DRIFT_MPS, over a weak eastward background."""
    m_lat = 111_195.0
    m_lon = m_lat * np.cos(np.radians(36.0))
    dx = (lon - EDDY_LON0) * m_lon - EDDY_DRIFT_MPS[0] * t_h * 3600.0
    dy = (lat - EDDY_LAT0) * m_lat - EDDY_DRIFT_MPS[1] * t_h * 3600.0
    r = np.hypot(dx, dy)
    q = r / EDDY_RADIUS_M
    swirl = EDDY_SPEED_MPS * q * np.exp(0.5 * (1.0 - q * q)) * np.exp(-z / EDDY_DECAY_M)
    with np.errstate(invalid="ignore", divide="ignore"):
        ux = np.where(r > 0, -dy / r, 0.0)
        uy = np.where(r > 0, dx / r, 0.0)
    return BACKGROUND_EAST_MPS + swirl * ux, swirl * uy


def routing_floor(lat, lon):
    """Sea floor depth, m (NaN on land): 2000 m, the shelf shoaling from
    2000 m at 36.25 N to 40 m at the coast, the bank's 130.666 m."""
    shelf = 2000.0 - (2000.0 - 40.0) * np.clip((lat - 36.25) / (COAST_LAT - 36.25), 0.0, 1.0)
    inside = lambda box: (lat >= box[0][0]) & (lat <= box[0][1]) & (lon >= box[1][0]) & (lon <= box[1][1])
    floor = np.where(inside(BANK), 130.666, shelf)
    return np.where(inside(ISLAND) | (lat > COAST_LAT), np.nan, floor)


def make_routing(path):
    lat = np.round(35.5 + np.arange(25) / 24.0, 6)
    lon = np.round(14.0 + np.arange(37) / 24.0, 6)
    depth = np.array(ROUTING_DEPTHS)
    base_h = 666_000.0  # 2025-12-23T00:00:00Z in hours since 1950-01-01
    times = base_h + 24.0 * np.arange(6)
    with Dataset(path, "w", format="NETCDF4") as ds:
        ds.Conventions = "CF-1.6"
        ds.title = "CMEMS-like synthetic forecast with a drifting eddy (glider-plan routing fixture)"
        for name, n in [("time", len(times)), ("depth", len(depth)), ("latitude", len(lat)), ("longitude", len(lon))]:
            ds.createDimension(name, n)
        for name, vals, attrs, typ in [
            ("time", times, {"units": "hours since 1950-01-01", "calendar": "gregorian",
                             "standard_name": "time", "axis": "T"}, "f8"),
            ("depth", depth, {"units": "m", "positive": "down", "standard_name": "depth", "axis": "Z"}, "f4"),
            ("latitude", lat, {"units": "degrees_north", "standard_name": "latitude", "axis": "Y"}, "f4"),
            ("longitude", lon, {"units": "degrees_east", "standard_name": "longitude", "axis": "X"}, "f4"),
        ]:
            var = ds.createVariable(name, typ, (name,))
            for k, v in attrs.items():
                setattr(var, k, v)
            var[:] = vals
        T, Z, Y, X = np.meshgrid(times - base_h, depth, lat, lon, indexing="ij")
        u, v = routing_field(T, Z, Y, X)
        floor = routing_floor(Y, X)
        # Land (NaN floor) and every level below the floor are fill values.
        mask = np.isnan(floor) | (Z > np.nan_to_num(floor, nan=-1.0) + 1e-3)
        for name, std, vals in [
            ("uo", "eastward_sea_water_velocity", u),
            ("vo", "northward_sea_water_velocity", v),
        ]:
            var = ds.createVariable(
                name, "i2", ("time", "depth", "latitude", "longitude"),
                zlib=True, complevel=4, shuffle=True, chunksizes=(1, 8, 25, 37), fill_value=-32767,
            )
            var.standard_name = std
            var.units = "m s-1"
            var.scale_factor = 0.001
            var.add_offset = 0.0
            var[:] = np.ma.masked_array(vals, mask=mask)


def read_back(path, u_name, v_name, lat_name, lon_name, nodes):
    """Unpacked values at (t, z, i, j) nodes read with netCDF4, and the axes."""
    out = {"nodes": []}
    with Dataset(path) as ds:
        ds.set_auto_maskandscale(True)
        lat = ds[lat_name][:].astype(float)
        lon = ds[lon_name][:].astype(float)
        depth = ds["depth"][:].astype(float)
        for (t, z, i, j) in nodes:
            u = ds[u_name][t, z, i, j]
            v = ds[v_name][t, z, i, j]
            val = lambda x: None if np.ma.is_masked(x) else float(x)
            out["nodes"].append({
                "time_index": t, "lat": float(lat[i]), "lon": float(lon[j]), "depth_m": float(depth[z]),
                "east_mps": val(u), "north_mps": val(v),
            })
    return out


def main():
    cm = os.path.join(HERE, "cmems-like.nc")
    hy = os.path.join(HERE, "hycom-like.nc")
    make_cmems(cm)
    make_hycom(hy)
    make_routing(os.path.join(HERE, "routing-eddy.nc"))
    expected = {
        "cmems-like.nc": read_back(cm, "uo", "vo", "latitude", "longitude",
                                   [(0, 0, 0, 0), (1, 3, 6, 9), (2, 7, 2, 4), (3, 9, 0, 0), (0, 9, 6, 15), (0, 0, 12, 18)]),
        "hycom-like.nc": read_back(hy, "water_u", "water_v", "lat", "lon",
                                   [(0, 0, 0, 0), (1, 2, 8, 12), (2, 3, 16, 24)]),
    }
    with open(os.path.join(HERE, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()

"""Writes fuzz/seeds/currents-classic.nc: a small CF current file in
NetCDF-3 classic format (the fuzz corpus otherwise holds only NetCDF-4/HDF5
files), so the netcdf_currents target starts inside the classic reader.
CMEMS-like layout: time, depth, latitude, longitude axes found by their
attributes; uo/vo short-packed with scale_factor/add_offset and a fill value.
Run from the repository root: python3 fuzz/seeds/make_classic.py (scipy)."""
import numpy as np
from scipy.io import netcdf_file

f = netcdf_file("fuzz/seeds/currents-classic.nc", "w", version=1)
nt, nz, ny, nx = 3, 4, 6, 7
f.createDimension("time", nt)
f.createDimension("depth", nz)
f.createDimension("latitude", ny)
f.createDimension("longitude", nx)
t = f.createVariable("time", "d", ("time",))
t.units = b"hours since 2025-12-23 00:00:00"
t.standard_name = b"time"
t.axis = b"T"
t[:] = [0.0, 24.0, 48.0]
z = f.createVariable("depth", "f", ("depth",))
z.units = b"m"
z.positive = b"down"
z.standard_name = b"depth"
z.axis = b"Z"
z[:] = [0.5, 50.0, 300.0, 1000.0]
lat = f.createVariable("latitude", "f", ("latitude",))
lat.units = b"degrees_north"
lat.standard_name = b"latitude"
lat[:] = np.linspace(60.0, 60.75, ny)
lon = f.createVariable("longitude", "f", ("longitude",))
lon.units = b"degrees_east"
lon.standard_name = b"longitude"
lon[:] = np.linspace(4.0, 5.25, nx)
k = np.arange(nt * nz * ny * nx).reshape(nt, nz, ny, nx)
for name, std, phase in [("uo", b"eastward_sea_water_velocity", 0.0),
                         ("vo", b"northward_sea_water_velocity", 1.0)]:
    v = f.createVariable(name, "h", ("time", "depth", "latitude", "longitude"))
    v.units = b"m s-1"
    v.standard_name = std
    v.scale_factor = np.float32(0.001)
    v.add_offset = np.float32(0.0)
    v._FillValue = np.int16(-32767)
    data = (300 * np.sin(0.37 * k + phase)).astype(np.int16)
    data[0, 3, 0, 0] = -32767  # one masked value
    v[:] = data
f.close()

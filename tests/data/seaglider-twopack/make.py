"""Makes p9990001.nc and p9990002.nc: two small synthetic Seaglider
basestation dives (NetCDF-3 classic) of a glider with TWO battery packs in
use ($AH0_24V 150, $AH0_10V 95), for the issue-20 two-pack test. The
motors (pitch, roll, VBD pump) draw from the 24 V pack, the electronics,
sensors and radio from the 10 V pack; each pack's counter advances over
dive 2 by exactly its devices' charge (secs x mA), so energy per pack can
be checked against the Ah counters. Run: python3 make.py (scipy)."""
import datetime

import numpy as np
from scipy.io import netcdf_file

V24, V10 = 23.8, 10.4
MOTORS = [("Pitch_motor", 40.0, 450.0), ("Roll_motor", 60.0, 200.0),
          ("VBD_pump_during_apogee", 180.0, 1600.0)]
ELECTRONICS = [("Iridium_during_xfer", 120.0, 420.0), ("TT8", 1800.0, 10.6),
               ("Compass", 900.0, 17.2)]
SENSORS = [("SBE_CT", 1700.0, 24.0)]


def charge_ah(rows):
    return sum(s * ma for _, s, ma in rows) * 1e-3 / 3600.0


def text(f, name, s):
    d = "string_%d" % len(s)
    if d not in f.dimensions:
        f.createDimension(d, len(s))
    v = f.createVariable(name, "c", (d,))
    v[:] = np.array(list(s), dtype="S1")


def dive(n, ah24, ah10):
    t0 = 1.7e9 + (n - 1) * 2400.0
    f = netcdf_file("p999%04d.nc" % n, "w", version=1)
    m = 41
    f.createDimension("sg_data_point", m)
    t = t0 + 60.0 + np.arange(m) * 45.0
    z = np.concatenate([np.linspace(0.5, 100.0, 21), np.linspace(95.0, 0.5, 20)])
    for name, vals, units in [("time", t, "seconds since 1970-1-1 00:00:00"),
                              ("depth", z, "meters"),
                              ("eng_pitchAng", np.where(np.arange(m) < 21, -20.0, 20.0), "degrees"),
                              ("eng_head", np.full(m, 90.0), "degrees")]:
        v = f.createVariable(name, "d", ("sg_data_point",))
        v[:] = vals
        v.units = units
    f.createDimension("gps_info", 3)
    for name, vals in [("log_gps_time", [t0 - 300.0, t0, t0 + 60.0 + m * 45.0 + 120.0]),
                       ("log_gps_lat", [47.0, 47.0, 47.001]),
                       ("log_gps_lon", [-125.0, -125.0, -124.999])]:
        v = f.createVariable(name, "d", ("gps_info",))
        v[:] = vals
    for name, x in [("log_DIVE", float(n)), ("magnetic_variation", 15.0)]:
        v = f.createVariable(name, "d", ())
        v[()] = x
    def gps(ts, lat, lon):
        d = datetime.datetime.fromtimestamp(ts, datetime.timezone.utc)
        dm = lambda x: "%d%07.4f" % (int(abs(x)), (abs(x) % 1) * 60) if x >= 0 else "-%d%07.4f" % (int(abs(x)), (abs(x) % 1) * 60)
        return "%s,%s,%s,%s,10,1.0,10,1.0" % (d.strftime("%d%m%y"), d.strftime("%H%M%S"), dm(lat), dm(lon))
    text(f, "log_GPS2", gps(t0, 47.0, -125.0))
    text(f, "log_GPS", gps(t0 + 60.0 + m * 45.0 + 120.0, 47.001, -124.999))
    text(f, "log_ID", "999")
    text(f, "log_AH0_24V", "150")
    text(f, "log_AH0_10V", "95")
    text(f, "log_24V_AH", "%.1f,%.6f" % (V24, ah24))
    text(f, "log_10V_AH", "%.1f,%.6f" % (V10, ah10))
    dev = MOTORS + ELECTRONICS
    text(f, "log_DEVICES", ",".join(d[0] for d in dev))
    text(f, "log_DEVICE_SECS", ",".join("%.3f" % d[1] for d in dev))
    text(f, "log_DEVICE_MAMPS", ",".join("%.3f" % d[2] for d in dev))
    text(f, "log_SENSORS", ",".join(d[0] for d in SENSORS))
    text(f, "log_SENSOR_SECS", ",".join("%.3f" % d[1] for d in SENSORS))
    text(f, "log_SENSOR_MAMPS", ",".join("%.3f" % d[2] for d in SENSORS))
    f.close()


# Dive 1: the counters' starting reading. Dive 2: each pack advanced by
# exactly its own devices' charge.
dive(1, 1.0, 0.5)
dive(2, 1.0 + charge_ah(MOTORS), 0.5 + charge_ah(ELECTRONICS + SENSORS))
print("24 V pack %.6f Ah = %.1f J, 10 V pack %.6f Ah = %.1f J" % (
    charge_ah(MOTORS), charge_ah(MOTORS) * 3600 * V24,
    charge_ah(ELECTRONICS + SENSORS), charge_ah(ELECTRONICS + SENSORS) * 3600 * V10))

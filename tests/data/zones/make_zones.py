#!/usr/bin/env python3
"""Writes shipping-lane.geojson: no-go zones for missions/netcdf-route.json's
line (36.0 N, 14.2 E to 15.3 E), for tests/glider/zones.rs.

* "Lane": a traffic lane 3 km wide (a slanted band) from 35.80 N, 14.92 E
  to 36.25 N, 15.04 E, across the straight leg and the no-zone route; the
  route must go round its south end (the island lies north of the line).
* "Wind farm": a MultiPolygon of two squares north-west of the line, the
  larger with a square hole (a gap left for a cable), well off any route.

Positions are [lon, lat] as GeoJSON has them; rings closed, outer rings
anticlockwise, holes clockwise (RFC 7946). Run from this folder:
    python3 make_zones.py
"""
import json
import math

M_PER_DEG = 6_371_000.0 * math.pi / 180.0


def lane(a, b, half_width_m):
    """The band of half-width half_width_m round the segment a-b ((lat, lon))."""
    lat0 = 0.5 * (a[0] + b[0])
    kx = M_PER_DEG * math.cos(math.radians(lat0))
    dn, de = (b[0] - a[0]) * M_PER_DEG, (b[1] - a[1]) * kx
    n = math.hypot(dn, de)
    # Unit normal (north, east) to the right of a->b.
    un, ue = -de / n, dn / n
    off = lambda p, s: (p[0] + s * un * half_width_m / M_PER_DEG, p[1] + s * ue * half_width_m / kx)
    ring = [off(a, 1), off(b, 1), off(b, -1), off(a, -1)]
    ring.append(ring[0])
    return [[round(lon, 6), round(lat, 6)] for lat, lon in ring]


def square(lat, lon, half_deg, clockwise=False):
    r = [(lat - half_deg, lon - half_deg), (lat - half_deg, lon + half_deg),
         (lat + half_deg, lon + half_deg), (lat + half_deg, lon - half_deg)]
    if clockwise:
        r.reverse()
    r.append(r[0])
    return [[round(lo, 6), round(la, 6)] for la, lo in r]


LANE_A, LANE_B, LANE_HALF_M = (35.80, 14.92), (36.25, 15.04), 1500.0
fc = {
    "type": "FeatureCollection",
    "features": [
        {
            "type": "Feature",
            "properties": {"name": "Lane"},
            "geometry": {"type": "Polygon", "coordinates": [lane(LANE_A, LANE_B, LANE_HALF_M)]},
        },
        {
            "type": "Feature",
            "properties": {"name": "Wind farm"},
            "geometry": {
                "type": "MultiPolygon",
                "coordinates": [
                    [square(36.30, 14.40, 0.03), square(36.30, 14.40, 0.01, clockwise=True)],
                    [square(36.30, 14.50, 0.01)],
                ],
            },
        },
    ],
}
with open("shipping-lane.geojson", "w") as f:
    json.dump(fc, f, indent=1)
    f.write("\n")

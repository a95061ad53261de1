#!/usr/bin/env bash
# Golden outputs for the bit-for-bit test (tests/glider/golden.rs): every
# example mission's plan (optimize and route), its GeoJSON and KML, a sweep
# and the command-file exports, made with the binary given as $1 (default:
# target/debug/glider-plan) into the folder $2 (default: this folder's out/).
# Run from the repository root. Made on 2026-12-18 with fe8f7f4's binary,
# the code before issue 19's restructuring.
set -euo pipefail
bin=$(realpath "${1:-target/debug/glider-plan}")
out=$(realpath -m "${2:-tests/data/golden/out}")
mkdir -p "$out"
for m in missions/*.json; do
  n=$(basename "$m" .json)
  "$bin" optimize "$m" -o "$out/$n.optimize.json" --geojson "$out/$n.optimize.geojson" \
    --kml "$out/$n.optimize.kml" > "$out/$n.optimize.txt" || echo "exit $?" >> "$out/$n.optimize.txt"
done
"$bin" optimize missions/scs-transect.json -q --model depth-resolved -o "$out/scs-transect.depth-resolved.json" > /dev/null
for n in netcdf-route counter-current-grid; do
  "$bin" route "missions/$n.json" -o "$out/$n.route.json" --geojson "$out/$n.route.geojson" \
    > "$out/$n.route.txt" || echo "exit $?" >> "$out/$n.route.txt"
done
# The maps and the report, as SVG and HTML (bytes, not pixels).
"$bin" optimize missions/scs-transect.json -q --plot "$out/scs-transect.map.svg" --report "$out/scs-transect.report.html" > /dev/null
"$bin" route missions/netcdf-route.json -q --plot "$out/netcdf-route.route-map.svg" > /dev/null
"$bin" sweep --depth 200:1000:400 --gamma 15:45:10 --speed 0.2:0.6:0.1 -o "$out/sweep.csv"
# Each format from a plan of its own glider (a Seaglider plan is refused as
# Slocum files, issue 22): the Slocum one from tests/data/export's mission.
"$bin" optimize tests/data/export/bornholm-slocum.json -q -o "$out/bornholm-slocum.optimize.json" > /dev/null
for f in seaglider:norwegian-sea-seaglider slocum:bornholm-slocum; do
  rm -rf "$out/export-${f%%:*}"
  "$bin" export "$out/${f#*:}.optimize.json" --format "${f%%:*}" --output "$out/export-${f%%:*}" > /dev/null
done

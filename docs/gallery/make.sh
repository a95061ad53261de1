#!/usr/bin/env bash
# The gallery (docs/gallery.md): every figure the commands draw, as PNG,
# made with the binary given as $1 (default: target/debug/glider-plan)
# into this folder. Run from the repository root:
#   bash docs/gallery/make.sh target/debug/glider-plan
# With chromium on PATH the HTML reports are screenshot too (1280 px wide,
# the width the report is made to fit).
set -euo pipefail
bin=$(realpath "${1:-target/debug/glider-plan}")
out=docs/gallery
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
g() { "$bin" "$@" -q; }
g optimize missions/norwegian-sea-seaglider.json --plot "$out/optimize-map.png" --report "$tmp/optimize.html"
g optimize missions/netcdf-forecast.json --plot "$out/optimize-forecast-map.png" --report "$tmp/forecast.html" || true
g route missions/netcdf-route.json --plot "$out/route-map.png" --report "$tmp/route.html"
g reach missions/netcdf-route.json --hours 12,24,36 --plot "$out/reach.png"
g reach missions/netcdf-route.json --to East --hours 12,24,36 --plot "$out/reach-back.png"
g currents missions/netcdf-route.json --plot "$out/currents.png"
g currents missions/norwegian-sea-seaglider.json --logs tests/data/seaglider-sg561 --plot "$out/currents-logs.png"
g currents missions/ensemble-members.json --agreement --plot "$out/agreement.png"
g dac tests/data/seaglider-sg561 --vehicle vehicles/seaglider.json --plot "$out/dac.png"
g validate tests/data/seaglider-sg561 --vehicle vehicles/seaglider.json --plot "$out/validate.png"
g replay tests/data/slocum-comet/raw --vehicle slocum-g2 --plot "$out/replay.png" --report "$tmp/replay.html"
g sweep --depth 200:1000:200 --gamma 15:45:5 --speed 0.198:0.766:0.008 -o "$tmp/fig8.csv" --plot "$out/sweep-figure8.png"
g sweep --ground-speed 0.2 --current-north -0.5:0.1:0.01 --gamma 15:45:5 --depth 200:1000:200 -o "$tmp/fig9.csv" --plot "$out/sweep-figure9.png"
g simulate --speed 0.35 --gamma 25 --depth 500 --cycles 2 --output "$tmp/run.csv" --plot "$out/simulate.png"
if command -v chromium > /dev/null; then
  for r in optimize route replay; do
    chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
      --no-first-run --user-data-dir="$tmp/profile" --hide-scrollbars \
      --window-size=1280,1500 --screenshot="$out/report-$r.png" "file://$tmp/$r.html" 2> /dev/null
  done
fi
ls -l "$out"/*.png

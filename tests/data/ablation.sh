#!/usr/bin/env bash
# Issue 20's per-cause table (docs/validation.md, "What each cause was
# worth"): every number of it, re-made with the binary given as $1 (default
# target/debug/glider-plan). Run from the repository root; needs jq. Each
# row is a vehicle made by `vehicle from-seaglider` with one fix turned off
# (`--without FIX`), validated uncalibrated on the glider's basestation
# .nc files; "all off" is every switch at once (the code before issues 20
# and 21, as far as these switches restore it). Prints one line per row:
#   glider | row | MAPE with DAC | without DAC | dives used/read | exit
# then the calibrated chronological hold-outs (with and without the bands).
set -uo pipefail
bin=$(realpath "${1:-target/debug/glider-plan}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sg561=tests/data/seaglider-sg561
sg249=tests/data/seaglider-sg249/nc
fixes="sensor-duty two-packs own-density own-stall own-depth pilot-hd assignments pump-gc pump-span sheet-order hd-s nc-flight-model neutral-cap pump-table nc-compress"

# row GLIDER NAME VEHICLE-ARGS... -- VALIDATE-ARGS...
row() {
  local glider=$1 name=$2
  shift 2
  local vargs=() largs=()
  while [ "$1" != "--" ]; do vargs+=("$1"); shift; done
  shift
  largs=("$@")
  local v="$tmp/v.json"
  if ! "$bin" vehicle from-seaglider "${vargs[@]}" -o "$v" > "$tmp/made.txt" 2>&1; then
    echo "$glider | $name | vehicle refused: $(tail -1 "$tmp/made.txt")"
    return
  fi
  "$bin" validate "${largs[@]}" --vehicle "$v" --json > "$tmp/j.json" 2> "$tmp/err.txt"
  local code=$?
  jq -r --arg g "$glider" --arg n "$name" --arg c "$code" \
    '"\($g) | \($n) | \(.mape_dac_pct // "-" | if type == "number" then (. * 100 | round / 100) else . end) % | \(.mape_no_dac_pct // "-" | if type == "number" then (. * 100 | round / 100) else . end) % | \(.dives_used)/\(.dives_read) | exit \($c)"' \
    "$tmp/j.json" 2> /dev/null || echo "$glider | $name | validate: $(tail -1 "$tmp/err.txt")"
}

# SG561 from its .m and every dive's .nc (the newest first: its devices
# and envelope; the others add their CTD, $GC moves and $D_ABORT), so
# that its pump table spans the 93-903 m it pumped at.
m561=("$sg561/sg_calib_constants.m" --log "$sg561/nc/p5610009.nc" "$sg561"/nc/p561000[2-8].nc)
m249=(--log "$sg249/p2490015.nc")
for g in SG561 SG249; do
  if [ $g = SG561 ]; then mk=("${m561[@]}"); logs="$sg561/nc"; else mk=("${m249[@]}"); logs="$sg249"; fi
  row $g "all fixes" "${mk[@]}" -- "$logs"
  for f in $fixes; do
    row $g "without $f" "${mk[@]}" --without "$f" -- "$logs"
  done
  row $g "without accounting" "${mk[@]}" -- "$logs" --without accounting
  row $g "without calls" "${mk[@]}" -- "$logs" --without calls
  row $g "without call-gap" "${mk[@]}" -- "$logs" --without call-gap
  row $g "without pump-table,nc-compress" "${mk[@]}" --without pump-table,nc-compress -- "$logs"
  row $g "without pump-table,calls" "${mk[@]}" --without pump-table -- "$logs" --without calls
  row $g "without nc-compress,calls" "${mk[@]}" --without nc-compress -- "$logs" --without calls
  row $g "without pump-table,nc-compress,calls" "${mk[@]}" --without pump-table,nc-compress -- "$logs" --without calls
  [ $g = SG561 ] && row $g "without pilot-hd,assignments" "${mk[@]}" --without pilot-hd,assignments -- "$logs"
  if [ $g = SG249 ]; then
    # Cause 5 (.nc alone): before, SG249 had to borrow SG561's .m.
    row $g "without nc-alone (SG561's .m + SG249's .nc)" "$sg561/sg_calib_constants.m" "${mk[@]}" -- "$logs"
    row $g "all off (SG561's .m + SG249's .nc)" "$sg561/sg_calib_constants.m" "${mk[@]}" --without all -- "$logs" --without accounting,calls
  fi
  row $g "all off" "${mk[@]}" --without all -- "$logs" --without accounting,calls
done
# SG561 from its newest dive's file alone (the protocol before round 5):
# its $GC moves are all at 903 m, so no pump table.
row SG561 "all fixes, --log p5610009.nc alone" "$sg561/sg_calib_constants.m" --log "$sg561/nc/p5610009.nc" -- "$sg561/nc"
row SG561 "without pump-table,nc-compress,calls, --log p5610009.nc alone" "$sg561/sg_calib_constants.m" --log "$sg561/nc/p5610009.nc" --without pump-table,nc-compress -- "$sg561/nc" --without calls
# "All off" with the dive files the old table's "before" was measured on
# (19.39 % / 245.95 % and 34.00 % / 36.60 % with the code at 1bc3e03).
row SG561 "all off, --log p5610005.nc" "$sg561/sg_calib_constants.m" --log "$sg561/nc/p5610005.nc" --without all -- "$sg561/nc" --without accounting,calls
for d in 12 15; do
  row SG249 "all off, SG561's .m + p24900$d.nc" "$sg561/sg_calib_constants.m" --log "$sg249/p24900$d.nc" --without all -- "$sg249" --without accounting,calls
done

# Cause 4 on SG249 with its density table cut at 974.6 m (dives 12-15 fly
# to 987-989 m): with the accounting and without.
"$bin" vehicle from-seaglider "${m249[@]}" -o "$tmp/full.json" > /dev/null
jq '.environment.density.table as $t
  | [range(0; $t.depth_m | length) | select($t.depth_m[.] <= 975)] as $k
  | .environment.density.table = {depth_m: [$k[] | $t.depth_m[.]], density_kg_per_m3: [$k[] | $t.density_kg_per_m3[.]]}' \
  "$tmp/full.json" > "$tmp/cut.json"
for w in "" accounting; do
  "$bin" validate "$sg249" --vehicle "$tmp/cut.json" --json ${w:+--without $w} > "$tmp/j.json" 2> /dev/null
  code=$?
  jq -r --arg w "${w:-none}" --arg c "$code" \
    '"SG249 cut at 974.6 m | without \($w) | \(.mape_dac_pct * 100 | round / 100) % | \(.mape_no_dac_pct * 100 | round / 100) % | \(.dives_used)/\(.dives_read) | exit \($c)"' "$tmp/j.json"
done

# Cause 2 changes nothing on SG561 and SG249 (one pack in use: $AH0_10V 0,
# its counter 0); the two-pack fixture's per-pack energy against its Ah
# counters is asserted by tests/glider/own_energy.rs
# (two_packs_energy_per_pack_matches_the_ah_counters).

# Cause 7: the calibrated chronological hold-out, within the bands of the
# device records and without them (SG561 fit on dives 3-6, predicting 7-9;
# SG249 fit on 11-13, predicting 14-15); and without round 6's two rules
# (the calls from each dive's own surface gap, the fitted pump table
# continued with the pump's hydraulic work), each alone and both.
for g in SG561 SG249; do
  if [ $g = SG561 ]; then mk=("${m561[@]}"); logs="$sg561/nc"; n=4; else mk=("${m249[@]}"); logs="$sg249"; n=3; fi
  "$bin" vehicle from-seaglider "${mk[@]}" -o "$tmp/v.json" > /dev/null
  for w in "" bands calls call-gap pump-deep call-gap,pump-deep; do
    "$bin" calibrate "$logs" --vehicle "$tmp/v.json" --train-dives $n -o "$tmp/c.json" --json ${w:+--without $w} > "$tmp/j.json" 2> /dev/null
    code=$?
    jq -r --arg g $g --arg w "${w:-none}" --arg c "$code" \
      '"\($g) calibrated | without \($w) | held-out \(.mape_held_out_pct * 100 | round / 100) % (\([.held_out[] | "\(.dive) \((.fitted_j - .measured_j) / .measured_j * 1000 | round / 10)"] | join(", "))) | control \(.params[] | select(.path == "power.control_power_w") | .fitted * 1000 | round / 1000) W | exit \($c)"' "$tmp/j.json" 2> /dev/null || echo "$g calibrated | without ${w:-none} | exit $code"
  done
done

# Cause 8: the comet, built-in slocum-g2 against vehicle from-slocum.
"$bin" vehicle from-slocum tests/data/slocum-comet/raw -o "$tmp/comet.json" > /dev/null 2>&1
for v in slocum-g2 "$tmp/comet.json"; do
  "$bin" validate tests/data/slocum-comet/raw --vehicle "$v" --json > "$tmp/j.json" 2> /dev/null
  code=$?
  jq -r --arg v "$(basename "$v")" --arg c "$code" \
    '"comet | \($v) | \(.mape_dac_pct * 100 | round / 100) % | \(.mape_no_dac_pct * 100 | round / 100) % | \(.dives_used)/\(.dives_read) | exit \($c)"' "$tmp/j.json"
done

# Cause 3's hull thermal expansion, measured rather than modelled: the
# hull's therm_expan 7.05e-5 /degC x volmax (SG249 71828 cc: 5.06 cc/degC;
# SG561 53164 cc: 3.75 cc/degC) over the dives' surface-to-bottom
# temperature drop (SG249 10.7 -> 3.5 degC over 990 m; SG561 dive 9
# 7.0 -> 0.0 degC over 900 m, the .nc's `temperature`), taken as a
# compressibility added to the hull's (the volume lost per metre:
# 3.73e-8 and 2.94e-8 m^3/m), validated as above.
"$bin" vehicle from-seaglider "${m249[@]}" -o "$tmp/249.json" > /dev/null
"$bin" vehicle from-seaglider "${m561[@]}" -o "$tmp/561.json" > /dev/null
for g in 249:$sg249:3.73e-8 561:$sg561/nc:2.94e-8; do
  IFS=: read -r n d k <<< "$g"
  jq ".mass.hull_compressibility_m3_per_m += $k" "$tmp/$n.json" > "$tmp/$n-t.json"
  for v in "$n.json" "$n-t.json"; do
    "$bin" validate "$d" --vehicle "$tmp/$v" --json > "$tmp/j.json" 2> /dev/null
    jq -r --arg v "SG$v" '"thermal | \($v) | \(.mape_dac_pct * 100 | round / 100) % | \(.mape_no_dac_pct * 100 | round / 100) % | model \([.dives[].model_dac_j] | add / 10 | round / 100) kJ, buoyancy engine \([.dives[].model_dac_terms_j.buoyancy] | add / 10 | round / 100) kJ"' "$tmp/j.json"
  done
done

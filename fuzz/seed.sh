#!/bin/sh
# Seeds fuzz/corpus/<target>/ from the repository's real inputs (missions/,
# vehicles/, tests/data and the crashes kept in fuzz/regressions/). Run from
# the repository root: sh fuzz/seed.sh
set -e
c=fuzz/corpus
mkdir -p $c/mission $c/vehicle $c/grid $c/canonical_logs $c/seaglider_logs $c/batch_line
cp missions/*.json $c/mission/
cp missions/grids/*.json $c/grid/
cp vehicles/*.json $c/vehicle/
# Canonical pairs: samples, a NUL byte, dives (the target splits there).
i=0
for d in $(find tests/data -name samples.csv -exec dirname {} \;); do
  i=$((i+1))
  { head -c 20000 "$d/samples.csv"; printf '\0'; cat "$d/dives.csv"; } > $c/canonical_logs/seed$i
done
# A small synthetic pair: one dive to 100 m and back, with energy and a DAC.
{
  echo "dive,time_s,depth_m,pitch_deg,heading_deg,glide_angle_deg"
  for k in 0 1 2 3 4 5 6 7 8 9 10; do
    t=$((k*60)); if [ $k -le 5 ]; then z=$((k*20)); p=-20; else z=$(((10-k)*20)); p=20; fi
    echo "1,$t,$z,$p,90,$((p+3))"
  done
  printf '\0'
  echo "dive,start_time_s,start_lat,start_lon,end_time_s,end_lat,end_lon,energy_j,energy_span_s,comms_time_s,dac_north_mps,dac_east_mps"
  echo "1,0,18.0,112.0,600,18.001,112.002,9000,600,120,0.01,-0.02"
} > $c/canonical_logs/synthetic
# Seaglider pairs: .eng, a NUL byte, .log of the same dive.
i=0
for e in $(find tests/data -name '*.eng' | head -8); do
  l="${e%.eng}.log"
  [ -f "$l" ] || continue
  i=$((i+1))
  { head -c 20000 "$e"; printf '\0'; cat "$l"; } > $c/seaglider_logs/seed$i
done
printf '%s\n' '{"speed_mps":0.4,"gamma_deg":25,"depth_m":200}' > $c/batch_line/plain
printf '%s\n' '{"speed_mps":0.3,"gamma_deg":30,"depth_m":500,"speed_ascent_mps":0.5,"gamma_ascent_deg":20,"current_down_mps":0.01,"t_add_s":600,"t_com_s":300,"vehicle":"petrel-ii","id":[1,"a",null]}' > $c/batch_line/full
# NetCDF: the repository's files are NetCDF-4/HDF5; a NetCDF-3 classic
# bathymetry comes from examples/nc_to_classic.rs.
mkdir -p $c/netcdf_currents $c/netcdf_bathymetry $c/basestation_nc $c/slocum_dbd
cp tests/data/netcdf/*.nc $c/netcdf_currents/
# A small NetCDF-3 classic current file (fuzz/seeds/make_classic.py made it).
cp fuzz/seeds/currents-classic.nc $c/netcdf_currents/
rm -f $c/netcdf_bathymetry/gebco.nc3
cargo run -q --example nc_to_classic -- --gebco $c/netcdf_bathymetry/gebco.nc3
# The current files too: their `depth` and fill values, and HDF5 to parse.
cp tests/data/netcdf/*.nc $c/netcdf_bathymetry/
# Basestation dives: two of SG561's and one of SG249's.
for f in tests/data/seaglider-sg561/nc/p5610002.nc tests/data/seaglider-sg561/nc/p5610003.nc \
         tests/data/seaglider-sg249/nc/p2490011.nc; do
  cp "$f" $c/basestation_nc/
done
# Slocum: each small .dbd/.ebd with the cache its header names, joined by
# the target's @@CAC@@ marker (every comet file is factored).
r=tests/data/slocum-comet/raw
for f in $r/*-003.dbd $r/*-005.dbd $r/*-003.ebd $r/*-005.ebd $r/*-008.ebd; do
  crc=$(head -c 2000 "$f" | tr -d '\r' | sed -n 's/^sensor_list_crc:[[:space:]]*//p' | head -1)
  { cat "$f"; if [ -f "$r/$crc.cac" ]; then printf '@@CAC@@'; cat "$r/$crc.cac"; fi; } \
    > $c/slocum_dbd/$(basename "$f")
done
if [ -d fuzz/regressions ]; then
  for t in mission vehicle grid canonical_logs seaglider_logs batch_line \
           netcdf_currents netcdf_bathymetry basestation_nc slocum_dbd; do
    [ -d fuzz/regressions/$t ] && cp fuzz/regressions/$t/* $c/$t/ 2>/dev/null || true
  done
fi
echo "seeded $(find $c -type f | wc -l) files"

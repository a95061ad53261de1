//! Seaglider basestation per-dive NetCDF files (NetCDF-3 or -4):
//! `io::logs::basestation::read_dive_from_bytes` and the vehicle constants
//! (`calib_constants_from_bytes`).
#![no_main]

use glider_plan::io::logs::ReadOptions;
use glider_plan::io::logs::basestation::{calib_constants_from_bytes, read_dive_from_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions {
        basestation_glide_angle: true,
        ..Default::default()
    };
    let _ = read_dive_from_bytes(data, "p5610002.nc", &opts);
    let _ = calib_constants_from_bytes(data, "p5610002.nc");
});

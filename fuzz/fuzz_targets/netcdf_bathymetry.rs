//! NetCDF bathymetry files: `io::netcdf::read_bathymetry_from_bytes` over a
//! route inside the file's box, the variable found by its usual names.
#![no_main]

mod common;

use glider_plan::io::netcdf::{BathymetryRequest, read_bathymetry_from_bytes};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let route = common::route_inside(data);
    let req = BathymetryRequest {
        path: Path::new("fuzz.nc"),
        variable: None,
        route: &route,
        around: &[],
    };
    let _ = read_bathymetry_from_bytes(data, &req);
});

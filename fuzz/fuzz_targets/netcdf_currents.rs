//! NetCDF current files (NetCDF-3 classic / 64-bit offset and NetCDF-4/HDF5):
//! `io::netcdf::read_field_from_bytes` over a route inside the file's box,
//! without a start time and with one after the file's last time (the last
//! step held), and a deepest dive of 1000 m.
#![no_main]

mod common;

use glider_plan::io::netcdf::{FieldRequest, read_field_from_bytes};
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;

fuzz_target!(|data: &[u8]| {
    let route = common::route_inside(data);
    let paths = [PathBuf::from("fuzz.nc")];
    for window_s in [None, Some((4.0e9, 4.1e9))] {
        let req = FieldRequest {
            paths: &paths,
            u: None,
            v: None,
            route: &route,
            around: &[],
            window_s,
            max_depth_m: 1000.0,
        };
        let _ = read_field_from_bytes(data, &req);
    }
});

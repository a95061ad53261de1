//! NetCDF forecast and bathymetry readers (CF conventions), through the
//! pure-Rust `netcdf-reader` (NetCDF-3 classic / 64-bit offset and
//! NetCDF-4/HDF5 with chunks, zlib and shuffle).
//!
//! A current file is read as the conventions say: velocity variables by
//! `standard_name` (then the usual names), coordinates by `axis`,
//! `standard_name`, `units` and `positive`, times by their CF units and
//! calendar, values unpacked (`scale_factor`, `add_offset`) with
//! `_FillValue` / `missing_value` masked. Only the route's box (plus two
//! cells) and the time steps the mission needs are read. Fill values below
//! the surface are the sea floor; a column with no valid value is land.

mod axes;
mod field;
mod slab;
mod time;

pub use field::{
    BathymetryRequest, FieldRead, FieldRequest, read_bathymetry, read_bathymetry_from_bytes,
    read_field, read_field_from_bytes,
};
pub use time::{format_rfc3339, parse_rfc3339};

/// An error reading a NetCDF file: the file and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct NetcdfError {
    /// The file.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

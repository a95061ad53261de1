//! Writes NetCDF-3 classic seeds for the fuzz corpora (`fuzz/seed.sh`):
//! the repository's NetCDF files are all NetCDF-4/HDF5, and the classic
//! reader deserves seeds of its own.
//!
//!     cargo run --example nc_to_classic -- --gebco DST
//!
//! writes a small GEBCO-style bathymetry: `elevation` (m, negative below
//! sea level) on 21 latitudes x 31 longitudes off Hainan, a shelf rising to
//! an island. (Copying the NetCDF-4 current and basestation files to
//! NetCDF-3 with `netcdf3` is still to do: its writer refused their
//! variables with `Unexpected`.)
use netcdf3::{DataSet, FileWriter, Version};

/// The GEBCO-style seed: 17.5..18.5 N, 111.5..113 E every 0.05 degrees.
fn gebco(dst: &str) {
    let lat: Vec<f64> = (0..21).map(|i| 17.5 + 0.05 * i as f64).collect();
    let lon: Vec<f64> = (0..31).map(|j| 111.5 + 0.05 * j as f64).collect();
    let mut z = Vec::new();
    for &a in &lat {
        for &o in &lon {
            let r = ((a - 18.3).powi(2) + (o - 112.8).powi(2)).sqrt();
            z.push(-1500.0 * (r / 0.8).min(1.0) + 40.0 * (0.1 - r).max(0.0) * 10.0);
        }
    }
    let mut ds = DataSet::new();
    ds.add_fixed_dim("lat", lat.len()).unwrap();
    ds.add_fixed_dim("lon", lon.len()).unwrap();
    ds.add_var_f64("lat", &["lat"]).unwrap();
    ds.add_var_attr_string("lat", "units", "degrees_north")
        .unwrap();
    ds.add_var_f64("lon", &["lon"]).unwrap();
    ds.add_var_attr_string("lon", "units", "degrees_east")
        .unwrap();
    ds.add_var_f64("elevation", &["lat", "lon"]).unwrap();
    ds.add_var_attr_string("elevation", "units", "m").unwrap();
    let mut w = FileWriter::create_new(dst).expect("a new file");
    w.set_def(&ds, Version::Classic, 0).unwrap();
    w.write_var_f64("lat", &lat).unwrap();
    w.write_var_f64("lon", &lon).unwrap();
    w.write_var_f64("elevation", &z).unwrap();
    w.close().unwrap();
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("--gebco") if args.len() == 3 => gebco(&args[2]),
        _ => {
            eprintln!("usage: nc_to_classic --gebco DST");
            std::process::exit(2);
        }
    }
}

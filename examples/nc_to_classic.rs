//! Writes a NetCDF-3 copy of a NetCDF-4 file, for the fuzz corpora
//! (`fuzz/seed.sh`): the repository's NetCDF files are all NetCDF-4/HDF5,
//! and the classic reader deserves seeds of its own.
//!
//!     cargo run --example nc_to_classic -- SRC DST [64]
//!
//! Every dimension (fixed), every numeric variable (raw values as doubles,
//! so packed values stay packed beside their `scale_factor`), every text
//! variable (flattened), and every attribute (text, or numbers as
//! doubles). `64` writes the 64-bit offset variant.
//!
//!     cargo run --example nc_to_classic -- --gebco DST
//!
//! writes a small GEBCO-style bathymetry instead: `elevation` (m, negative
//! below sea level) on 21 latitudes x 31 longitudes off Hainan, a shelf
//! rising to an island.
use netcdf_reader::{NcAttribute, NcFile, NcType};
use netcdf3::{DataSet, FileWriter, Version};

fn attrs(ds: &mut DataSet, var: Option<&str>, list: &[NcAttribute]) {
    for a in list {
        let r = if let netcdf_reader::NcAttrValue::Chars(s) = &a.value {
            match var {
                Some(v) => ds.add_var_attr_string(v, &a.name, s),
                None => ds.add_global_attr_string(&a.name, s),
            }
        } else if let Some(x) = a.value.as_f64_vec() {
            match var {
                Some(v) => ds.add_var_attr_f64(v, &a.name, x),
                None => ds.add_global_attr_f64(&a.name, x),
            }
        } else if let Some(s) = a.value.as_string() {
            match var {
                Some(v) => ds.add_var_attr_string(v, &a.name, s),
                None => ds.add_global_attr_string(&a.name, s),
            }
        } else {
            continue;
        };
        if let Err(e) = r {
            eprintln!("attribute {:?} {}: {e:?}", var, a.name);
        }
    }
}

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
    if args[1] == "--gebco" {
        return gebco(&args[2]);
    }
    let (src, dst) = (&args[1], &args[2]);
    let version = if args.get(3).map(String::as_str) == Some("64") {
        Version::Offset64Bit
    } else {
        Version::Classic
    };
    let f = NcFile::open(src).expect("a NetCDF file");
    let mut ds = DataSet::new();
    for d in f.dimensions().unwrap() {
        ds.add_fixed_dim(d.name.as_str(), d.size as usize).unwrap();
    }
    attrs(&mut ds, None, f.global_attributes().unwrap());
    let (mut numeric, mut text) = (Vec::new(), Vec::new());
    for v in f.variables().unwrap() {
        let dims: Vec<String> = v.dimensions().iter().map(|d| d.name.clone()).collect();
        if *v.dtype() == NcType::Char {
            let Ok(s) = f.read_variable_as_string(v.name()) else {
                continue;
            };
            if s.is_empty() {
                continue;
            }
            let dim = format!("text_{}", v.name());
            ds.add_fixed_dim(dim.as_str(), s.len()).unwrap();
            ds.add_var_u8(v.name(), &[dim.as_str()]).unwrap();
            text.push((v.name().to_string(), s));
        } else if let Ok(x) = f.read_variable_as_f64(v.name()) {
            ds.add_var_f64(v.name(), &dims).unwrap();
            numeric.push((
                v.name().to_string(),
                x.iter().copied().collect::<Vec<f64>>(),
            ));
        } else {
            continue;
        }
        attrs(&mut ds, Some(v.name()), v.attributes());
    }
    let mut w = FileWriter::create_new(dst).expect("a new file");
    w.set_def(&ds, version, 0).unwrap();
    for (n, x) in &numeric {
        w.write_var_f64(n, x).unwrap();
    }
    for (n, s) in &text {
        w.write_var_u8(n, s.as_bytes()).unwrap();
    }
    w.close().unwrap();
}

//! What the NetCDF targets share: a route inside the file's own box, so a
//! well-formed input reaches the reading of values, not just the box check.

/// The first and last value of the first variable named in `names` (a
/// coordinate axis), if the file has one with two finite ends.
fn ends(f: &netcdf_reader::NcFile, names: &[&str]) -> Option<(f64, f64)> {
    let vars = f.variables().ok()?;
    let v = vars
        .iter()
        .find(|v| names.contains(&v.name()) && v.ndim() == 1)?;
    if v.shape().first().copied().unwrap_or(0) > 100_000 {
        return None;
    }
    let x = f.read_variable_as_f64(v.name()).ok()?;
    let (a, b) = (*x.iter().next()?, *x.iter().last()?);
    (a.is_finite() && b.is_finite()).then_some((a, b))
}

/// Two points (lat, lon in degrees) a third and two thirds across the
/// file's latitude and longitude axes; a fixed route where it has none.
pub fn route_inside(data: &[u8]) -> Vec<(f64, f64)> {
    let fallback = vec![(36.0, -20.0), (36.1, -19.9)];
    let Ok(f) = netcdf_reader::NcFile::from_bytes(data) else {
        return fallback;
    };
    let lat = ends(&f, &["lat", "latitude", "y", "nav_lat"]);
    let lon = ends(&f, &["lon", "longitude", "x", "nav_lon"]);
    let (Some((a0, a1)), Some((o0, o1))) = (lat, lon) else {
        return fallback;
    };
    let at = |a: f64, b: f64, t: f64| a + (b - a) * t;
    vec![
        (at(a0, a1, 1.0 / 3.0), at(o0, o1, 1.0 / 3.0)),
        (at(a0, a1, 2.0 / 3.0), at(o0, o1, 2.0 / 3.0)),
    ]
}

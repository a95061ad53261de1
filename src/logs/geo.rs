//! Local flat-earth geometry between GPS fixes: a dive covers a few km, where
//! the error of an equirectangular projection is far below GPS noise.

use super::Fix;

/// Mean Earth radius, m.
pub const EARTH_RADIUS_M: f64 = 6_371_000.0;

/// Displacement from fix `a` to fix `b`, (north, east), m, on a sphere of
/// radius [`EARTH_RADIUS_M`] projected at the mean latitude.
pub fn displacement_m(a: &Fix, b: &Fix) -> (f64, f64) {
    let mean_lat = (0.5 * (a.lat_deg + b.lat_deg)).to_radians();
    let north = (b.lat_deg - a.lat_deg).to_radians() * EARTH_RADIUS_M;
    let east = (b.lon_deg - a.lon_deg).to_radians() * EARTH_RADIUS_M * mean_lat.cos();
    (north, east)
}

/// The fix `north_m`, `east_m` metres from `a` (inverse of [`displacement_m`]
/// at `a`'s latitude), for drawing tracks.
pub fn offset(a: &Fix, north_m: f64, east_m: f64) -> (f64, f64) {
    let lat = a.lat_deg + (north_m / EARTH_RADIUS_M).to_degrees();
    let lon = a.lon_deg + (east_m / (EARTH_RADIUS_M * a.lat_deg.to_radians().cos())).to_degrees();
    (lat, lon)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_minute_of_latitude_is_a_nautical_mile() {
        let a = Fix {
            time_s: 0.0,
            lat_deg: 70.0,
            lon_deg: 8.0,
        };
        let b = Fix {
            lat_deg: 70.0 + 1.0 / 60.0,
            ..a
        };
        let (n, e) = displacement_m(&a, &b);
        // 1' of arc on a 6371 km sphere = 1853.2 m.
        assert!((n - 1853.25).abs() < 0.1, "{n}");
        assert_eq!(e, 0.0);
        let c = Fix {
            lon_deg: 8.0 + 1.0 / 60.0,
            ..a
        };
        let (_, e) = displacement_m(&a, &c);
        assert!((e - 1853.25 * 70f64.to_radians().cos()).abs() < 0.1, "{e}");
        let (lat, lon) = offset(&a, n, 0.0);
        assert!((lat - b.lat_deg).abs() < 1e-12 && lon == 8.0);
    }
}

//! Sweep axes: which quantity an axis varies, its valid range, and the
//! parsing of `start:stop:step` ranges and `a,b,c` lists.

use super::{CaseError, SweepError};

/// Most values one axis may hold (checked from start, stop and step before
/// any value is built: a step of 1e-12 cannot exhaust memory).
pub const MAX_AXIS_LEN: usize = 1_000_000;

/// A quantity a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AxisKind {
    /// Speed through the water V_r of the descent (and of the ascent unless
    /// [`AxisKind::SpeedAscent`] is given), m/s.
    Speed,
    /// |gamma| of the descent (and of the ascent unless
    /// [`AxisKind::GammaAscent`] is given), degrees.
    Gamma,
    /// Dive depth z, m.
    Depth,
    /// Ascent speed V_r2, m/s.
    SpeedAscent,
    /// Ascent |gamma_2|, degrees.
    GammaAscent,
    /// North current V_f1, m/s (ground-speed mode only).
    CurrentNorth,
    /// Vertical current V_f3, m/s, positive down.
    CurrentDown,
    /// Surface time t_add per cycle, s.
    TAdd,
    /// Communication time t_com per cycle, s.
    TCom,
    /// The vehicle: values are indices into the grid's vehicle list.
    Vehicle,
}

impl AxisKind {
    /// Every kind, in the order the columns of a sweep's rows follow.
    pub const ALL: [AxisKind; 10] = [
        AxisKind::Vehicle,
        AxisKind::Speed,
        AxisKind::Gamma,
        AxisKind::Depth,
        AxisKind::SpeedAscent,
        AxisKind::GammaAscent,
        AxisKind::CurrentNorth,
        AxisKind::CurrentDown,
        AxisKind::TAdd,
        AxisKind::TCom,
    ];

    /// The command-line flag that sets this axis.
    pub fn flag(self) -> &'static str {
        match self {
            AxisKind::Speed => "--speed",
            AxisKind::Gamma => "--gamma",
            AxisKind::Depth => "--depth",
            AxisKind::SpeedAscent => "--speed-ascent",
            AxisKind::GammaAscent => "--gamma-ascent",
            AxisKind::CurrentNorth => "--current-north",
            AxisKind::CurrentDown => "--current-down",
            AxisKind::TAdd => "--t-add",
            AxisKind::TCom => "--t-com",
            AxisKind::Vehicle => "--vehicle",
        }
    }

    /// The field name (with unit) in batch cases and sweep rows.
    pub fn field(self) -> &'static str {
        match self {
            AxisKind::Speed => "speed_mps",
            AxisKind::Gamma => "gamma_deg",
            AxisKind::Depth => "depth_m",
            AxisKind::SpeedAscent => "speed_ascent_mps",
            AxisKind::GammaAscent => "gamma_ascent_deg",
            AxisKind::CurrentNorth => "current_north_mps",
            AxisKind::CurrentDown => "current_down_mps",
            AxisKind::TAdd => "t_add_s",
            AxisKind::TCom => "t_com_s",
            AxisKind::Vehicle => "vehicle",
        }
    }

    /// The closed range of valid input values, in the axis's unit (the same
    /// bounds `evaluate` applies to its flags).
    #[inline]
    pub fn range(self) -> (f64, f64) {
        match self {
            AxisKind::Speed | AxisKind::SpeedAscent => (1e-6, 10.0),
            AxisKind::Gamma | AxisKind::GammaAscent => (1e-6, 89.999),
            AxisKind::Depth => (1e-3, 12_000.0),
            AxisKind::CurrentNorth | AxisKind::CurrentDown => (-10.0, 10.0),
            AxisKind::TAdd | AxisKind::TCom => (0.0, 1e7),
            AxisKind::Vehicle => (0.0, f64::MAX),
        }
    }

    /// Checks one value against [`AxisKind::range`]; the error says why,
    /// for the caller to prefix with the flag or field.
    #[inline]
    pub fn check(self, v: f64) -> Result<f64, CaseError> {
        let (lo, hi) = self.range();
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(CaseError::OutOfRange { value: v, lo, hi })
        }
    }

    /// [`AxisKind::check`] with the error naming the field, as batch cases
    /// and the Python bindings report it (``field `speed_mps`: value ...``).
    #[inline]
    pub fn check_field(self, v: f64) -> Result<f64, CaseError> {
        self.check(v).map_err(|_| {
            let (lo, hi) = self.range();
            CaseError::FieldOutOfRange {
                field: self.field(),
                value: v,
                lo,
                hi,
            }
        })
    }
}

/// One axis of a grid: the kind and its values, in sweep order.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// What the axis varies.
    pub kind: AxisKind,
    /// The values (unit of the kind; vehicle indices for [`AxisKind::Vehicle`]).
    pub values: Vec<f64>,
}

impl Axis {
    /// Parses `text` for the axis `kind` (see [`parse_values`]) and checks
    /// every value against the kind's range.
    pub fn parse(kind: AxisKind, text: &str) -> Result<Self, SweepError> {
        let flag = kind.flag();
        let values = parse_values(flag, text)?;
        for &v in &values {
            kind.check(v)
                .map_err(|m| SweepError::bad(flag, m.to_string()))?;
        }
        Ok(Self { kind, values })
    }

    /// The vehicle axis over `n` vehicles.
    pub fn vehicles(n: usize) -> Self {
        Self {
            kind: AxisKind::Vehicle,
            values: (0..n).map(|i| i as f64).collect(),
        }
    }
}

/// Parses an axis: a range `start:stop:step` (stop included when the steps
/// reach it within rounding), a list `a,b,c`, or one number. Range values
/// are `start + i * step` (no accumulated error), rounded to the decimals
/// the three numbers are written with, so `0.198:0.3:0.01` yields 0.228,
/// not 0.22799999999999998.
pub fn parse_values(flag: &str, text: &str) -> Result<Vec<f64>, SweepError> {
    let text = text.trim();
    if text.is_empty() {
        return Err(SweepError::bad(flag, "empty value"));
    }
    if text.contains(':') {
        let parts: Vec<&str> = text.split(':').map(str::trim).collect();
        let [a, b, s] = parts[..] else {
            return Err(SweepError::bad(
                flag,
                format!("`{text}`: a range is start:stop:step"),
            ));
        };
        let (start, stop, step) = (number(flag, a)?, number(flag, b)?, number(flag, s)?);
        if step == 0.0 {
            return Err(SweepError::bad(
                flag,
                format!("`{text}`: step must not be 0"),
            ));
        }
        let q = (stop - start) / step;
        // 1e308 - -1e308 overflows: no count of values follows from it.
        if !q.is_finite() {
            return Err(SweepError::bad(
                flag,
                format!(
                    "`{text}`: (stop - start) / step overflows; give a range of at most {MAX_AXIS_LEN} values within +-1e300"
                ),
            ));
        }
        // Within rounding: 0.198:0.766:0.004 must include 0.766.
        let tol = 1e-9 * q.abs().max(1.0);
        if q < -tol {
            return Err(SweepError::bad(
                flag,
                format!("`{text}`: the step moves away from stop"),
            ));
        }
        let n = (q + tol).floor() as usize + 1;
        if n > MAX_AXIS_LEN {
            return Err(SweepError::bad(
                flag,
                format!("`{text}`: {n} values, more than {MAX_AXIS_LEN}"),
            ));
        }
        let scale = [a, b, s]
            .iter()
            .map(|t| decimals(t))
            .try_fold(0u32, |m, d| d.map(|d| m.max(d)))
            .map(|d| 10f64.powi(d as i32));
        Ok((0..n)
            .map(|i| {
                let v = start + i as f64 * step;
                match scale {
                    Some(k) => (v * k).round() / k,
                    None => v,
                }
            })
            .collect())
    } else {
        text.split(',')
            .map(|t| number(flag, t.trim()))
            .collect::<Result<Vec<_>, _>>()
    }
}

fn number(flag: &str, t: &str) -> Result<f64, SweepError> {
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(SweepError::bad(
            flag,
            format!("`{t}` is not a finite number"),
        )),
    }
}

/// Digits after the point in a plain decimal (`None` with an exponent or
/// too many digits to round to).
fn decimals(t: &str) -> Option<u32> {
    if t.contains(['e', 'E']) {
        return None;
    }
    let d = t.split_once('.').map_or(0, |(_, f)| f.len()) as u32;
    (d <= 12).then_some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_lists_and_errors() {
        assert_eq!(parse_values("--x", "1:3:1").unwrap(), vec![1.0, 2.0, 3.0]);
        assert_eq!(parse_values("--x", "1:3.5:1").unwrap(), vec![1.0, 2.0, 3.0]);
        assert_eq!(parse_values("--x", "3:1:-1").unwrap(), vec![3.0, 2.0, 1.0]);
        assert_eq!(parse_values("--x", "2:2:1").unwrap(), vec![2.0]);
        let v = parse_values("--x", "0.198:0.766:0.004").unwrap();
        assert_eq!(v.len(), 143);
        assert_eq!(v[7], 0.226);
        assert_eq!(*v.last().unwrap(), 0.766);
        let v = parse_values("--x", "-0.5:0.1:0.01").unwrap();
        assert_eq!(v.len(), 61);
        assert_eq!(v[30], -0.2);
        assert_eq!(v[60], 0.1);
        assert_eq!(
            parse_values("--x", " 5 ,10,2").unwrap(),
            vec![5.0, 10.0, 2.0]
        );
        assert_eq!(parse_values("--x", "7").unwrap(), vec![7.0]);
        for bad in [
            "",
            "1:2",
            "1:2:0",
            "3:1:1",
            "a,b",
            "1:2:x",
            "nan",
            "1,,2",
            "1:1e9:1e-3",
        ] {
            let e = parse_values("--x", bad).unwrap_err().to_string();
            assert!(e.starts_with("--x"), "{bad}: {e}");
        }
    }

    proptest::proptest! {
        /// `a:b:s` written with 3 decimals holds every step from a to b,
        /// b included, each equal to the decimal it stands for.
        #[test]
        fn ranges_hit_their_decimals(a in -5000i64..5000, s in 1i64..500, n in 0usize..300) {
            let (start, step) = (a as f64 / 1000.0, s as f64 / 1000.0);
            let stop = (a + s * n as i64) as f64 / 1000.0;
            let text = format!("{start:.3}:{stop:.3}:{step:.3}");
            let v = parse_values("--x", &text).unwrap();
            proptest::prop_assert_eq!(v.len(), n + 1);
            for (i, x) in v.iter().enumerate() {
                let want: f64 = format!("{:.3}", (a + s * i as i64) as f64 / 1000.0).parse().unwrap();
                proptest::prop_assert_eq!(*x, want);
            }
        }
    }

    #[test]
    fn axis_checks_the_range() {
        assert!(Axis::parse(AxisKind::Gamma, "15:45:5").is_ok());
        let e = Axis::parse(AxisKind::Gamma, "80:95:5")
            .unwrap_err()
            .to_string();
        assert!(e.contains("--gamma: value 90 must be"), "{e}");
        assert!(Axis::parse(AxisKind::Depth, "0,100").is_err());
        assert!(Axis::parse(AxisKind::CurrentNorth, "-0.5:0.1:0.05").is_ok());
    }
}

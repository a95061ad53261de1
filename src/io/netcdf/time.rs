//! Times: CF time coordinates ("hours since 2000-01-01", calendars
//! standard / gregorian / proleptic_gregorian) as Unix seconds (s since
//! 1970-01-01T00:00:00 UTC, no leap seconds); RFC 3339 mission times are
//! the planner's (`plan::clock`), re-exported here.

use chrono::NaiveDate;
use netcdf_reader::NcVariable;
use netcdf_reader::cf::{CfCalendar, CfDateTime, decode_time_exact, parse_time_units};

/// A CF time coordinate that cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimeError {
    /// A time coordinate without `units`.
    #[error("time coordinate `{variable}` has no units")]
    NoUnits {
        /// The variable.
        variable: String,
    },
    /// A calendar that does not match UTC mission times.
    #[error(
        "time coordinate `{variable}` uses calendar {calendar:?}; only standard, gregorian and proleptic_gregorian match a UTC mission time"
    )]
    Calendar {
        /// The variable.
        variable: String,
        /// Its calendar (lower case, trimmed).
        calendar: String,
    },
    /// Units that are not "<unit> since <date>".
    #[error(
        "time coordinate `{variable}`: units {units:?} are not \"<seconds|hours|days> since <date>\" ({reason})"
    )]
    Units {
        /// The variable.
        variable: String,
        /// Its units.
        units: String,
        /// The parser's reason.
        reason: String,
    },
    /// A value that decodes to no valid time.
    #[error("time `{variable}`[{index}] = {value} is not a valid time")]
    Value {
        /// The variable.
        variable: String,
        /// Index of the value.
        index: usize,
        /// The value, in the coordinate's units.
        value: f64,
    },
}

pub use crate::plan::clock::{format_rfc3339, parse_rfc3339};

/// A CF date-time (standard or proleptic Gregorian after 1582) as Unix seconds.
fn cf_to_unix(t: &CfDateTime) -> Option<f64> {
    let d = NaiveDate::from_ymd_opt(t.year, u32::from(t.month), u32::from(t.day))?;
    let dt = d.and_hms_nano_opt(
        u32::from(t.hour),
        u32::from(t.minute),
        u32::from(t.second),
        t.nanosecond,
    )?;
    let u = dt.and_utc();
    Some(u.timestamp() as f64 + f64::from(u.timestamp_subsec_nanos()) * 1e-9)
}

/// The `units` of a time coordinate without a UTC marker the CF parser does
/// not take ("...T00:00:00Z", "... 00:00:00 UTC", "+00:00").
fn strip_utc(units: &str) -> String {
    let mut u = units.trim().to_string();
    for suffix in [
        " UTC", " utc", " GMT", "Z", "+00:00", " +00:00", "+0000", " 00:00",
    ] {
        if let Some(s) = u.strip_suffix(suffix)
            && s.contains(':')
        {
            u = s.trim_end().to_string();
            break;
        }
    }
    u
}

/// Converts the values of a CF time coordinate to Unix seconds. `Err` says
/// what is wrong (no units, not "<unit> since <date>", a calendar other
/// than standard / gregorian / proleptic_gregorian).
pub fn cf_times_to_unix(var: &NcVariable, values: &[f64]) -> Result<Vec<f64>, TimeError> {
    let units = var
        .attribute("units")
        .and_then(|a| a.value.as_string())
        .ok_or_else(|| TimeError::NoUnits {
            variable: var.name().to_string(),
        })?;
    let cal_name = var
        .attribute("calendar")
        .and_then(|a| a.value.as_string())
        .unwrap_or_else(|| "standard".into());
    let calendar = match cal_name.trim().to_lowercase().as_str() {
        "standard" | "gregorian" | "" => CfCalendar::Standard,
        "proleptic_gregorian" => CfCalendar::ProlepticGregorian,
        other => {
            return Err(TimeError::Calendar {
                variable: var.name().to_string(),
                calendar: other.to_string(),
            });
        }
    };
    let tref = parse_time_units(&strip_utc(&units), calendar).map_err(|e| TimeError::Units {
        variable: var.name().to_string(),
        units: units.clone(),
        reason: e.to_string(),
    })?;
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            decode_time_exact(v, &tref)
                .ok()
                .and_then(|t| cf_to_unix(&t))
                .ok_or_else(|| TimeError::Value {
                    variable: var.name().to_string(),
                    index: i,
                    value: v,
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use netcdf_reader::{NcAttrValue, NcAttribute, NcType};

    fn time_var(units: &str, calendar: Option<&str>) -> NcVariable {
        let mut attributes = vec![NcAttribute {
            name: "units".into(),
            value: NcAttrValue::Chars(units.into()),
        }];
        if let Some(c) = calendar {
            attributes.push(NcAttribute {
                name: "calendar".into(),
                value: NcAttrValue::Chars(c.into()),
            });
        }
        NcVariable {
            name: "time".into(),
            dimensions: vec![],
            dtype: NcType::Double,
            attributes,
            data_offset: 0,
            _data_size: 0,
            is_record_var: false,
            record_size: 0,
        }
    }

    #[test]
    fn cf_units_and_calendars() {
        // 2000-01-01T00:00:00Z is 946684800 s.
        let h = time_var("hours since 2000-01-01 00:00:00", None);
        assert_eq!(
            cf_times_to_unix(&h, &[0.0, 1.5]).unwrap(),
            [946684800.0, 946690200.0]
        );
        let d = time_var("days since 1950-01-01T00:00:00Z", Some("gregorian"));
        // 1950-01-01 is 7305 days before 1970-01-01.
        assert_eq!(cf_times_to_unix(&d, &[7305.0]).unwrap(), [0.0]);
        let s = time_var(
            "seconds since 1970-01-01 00:00:00 UTC",
            Some("proleptic_gregorian"),
        );
        assert_eq!(cf_times_to_unix(&s, &[86400.0]).unwrap(), [86400.0]);
        // A standard-calendar epoch before the Gregorian reform is a Julian
        // date: Julian 0001-01-01 is proleptic Gregorian 0000-12-30.
        let old = time_var("days since 0001-01-01 00:00:00", Some("standard"));
        let prol = time_var(
            "days since 0001-01-01 00:00:00",
            Some("proleptic_gregorian"),
        );
        let a = cf_times_to_unix(&old, &[730000.0]).unwrap()[0];
        let b = cf_times_to_unix(&prol, &[730000.0]).unwrap()[0];
        assert_eq!(a - b, -2.0 * 86400.0);
        assert!(
            cf_times_to_unix(&time_var("hours since 2000-01-01", Some("360_day")), &[0.0]).is_err()
        );
        assert!(cf_times_to_unix(&time_var("fortnights", None), &[0.0]).is_err());
    }

    #[test]
    fn rfc3339_round_trip() {
        assert_eq!(parse_rfc3339("2000-01-01T00:00:00Z").unwrap(), 946684800.0);
        assert_eq!(
            parse_rfc3339("2000-01-01T02:00:00+02:00").unwrap(),
            946684800.0
        );
        assert_eq!(format_rfc3339(946690200.4), "2000-01-01T01:30:00Z");
        assert!(parse_rfc3339("2000-01-01").is_err());
    }
}

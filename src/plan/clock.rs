//! Clock times as people read them: Unix seconds (s since
//! 1970-01-01T00:00:00 UTC, no leap seconds) written as RFC 3339 UTC.

use chrono::{DateTime, SecondsFormat, Utc};

/// Formats seconds since 1970 UTC as RFC 3339 UTC to the second
/// ("2026-03-01T06:00:00Z"); "invalid time" outside chrono's range.
pub fn format_rfc3339(time_s: f64) -> String {
    let secs = time_s.round();
    if !secs.is_finite() || secs.abs() > 1e13 {
        return "invalid time".into();
    }
    DateTime::<Utc>::from_timestamp(secs as i64, 0).map_or_else(
        || "invalid time".into(),
        |t| t.to_rfc3339_opts(SecondsFormat::Secs, true),
    )
}

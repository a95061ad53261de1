//! Clock times as people read them: Unix seconds (s since
//! 1970-01-01T00:00:00 UTC, no leap seconds) written as RFC 3339 UTC.

use chrono::{DateTime, SecondsFormat, Utc};

/// A clock time that cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClockError {
    /// Not an RFC 3339 time.
    #[error("{text:?} is not an RFC 3339 time such as 2026-03-01T06:00:00Z ({reason})")]
    NotRfc3339 {
        /// The text given.
        text: String,
        /// chrono's reason.
        reason: String,
    },
}

/// Parses an RFC 3339 time ("2026-03-01T06:00:00Z", any offset) into
/// seconds since 1970-01-01T00:00:00 UTC.
pub fn parse_rfc3339(s: &str) -> Result<f64, ClockError> {
    let t = DateTime::parse_from_rfc3339(s.trim()).map_err(|e| ClockError::NotRfc3339 {
        text: s.to_string(),
        reason: e.to_string(),
    })?;
    Ok(t.timestamp() as f64 + f64::from(t.timestamp_subsec_nanos()) * 1e-9)
}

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

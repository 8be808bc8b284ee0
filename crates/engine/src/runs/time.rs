//! Dates as run files write them: UTC, whole seconds.

use std::time::SystemTime;

/// `time` as UTC in RFC 3339 with whole seconds, e.g. `2025-06-01T12:34:56Z`.
pub fn utc_timestamp(time: SystemTime) -> String {
    utc_format(time, "%Y-%m-%dT%H:%M:%SZ")
}

/// `time` as a directory name, UTC, e.g. `2025-06-01_12-34-56`.
pub fn utc_dir_name(time: SystemTime) -> String {
    utc_format(time, "%Y-%m-%d_%H-%M-%S")
}

/// `time` in UTC, truncated to whole seconds, formatted by `strftime`-style `format`.
/// Times before 1970 or beyond jiff's range (which no clock reports) print as 1970.
fn utc_format(time: SystemTime, format: &str) -> String {
    let seconds = time
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |since| since.as_secs());
    let timestamp = i64::try_from(seconds)
        .ok()
        .and_then(|seconds| jiff::Timestamp::from_second(seconds).ok())
        .unwrap_or(jiff::Timestamp::UNIX_EPOCH);
    timestamp.strftime(format).to_string()
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, UNIX_EPOCH};

    use super::*;

    #[test]
    fn timestamps_are_utc_calendar_dates() {
        assert_eq!(utc_timestamp(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day) 12:34:56 UTC.
        let leap_day = UNIX_EPOCH + Duration::from_secs(951_827_696);
        assert_eq!(utc_timestamp(leap_day), "2000-02-29T12:34:56Z");
        assert_eq!(utc_dir_name(leap_day), "2000-02-29_12-34-56");
        // 2024-12-31T23:59:59Z.
        let new_year_eve = UNIX_EPOCH + Duration::from_secs(1_735_689_599);
        assert_eq!(utc_timestamp(new_year_eve), "2024-12-31T23:59:59Z");
    }
}

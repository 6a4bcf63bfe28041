//! Numbers and names as the report writes them.

/// A curve's short name in a table (the labels start with the standard's name or "riveted").
pub(crate) fn curve_short(label: &str) -> &'static str {
    if label.starts_with("EN") {
        "EN 1993-1-9"
    } else {
        "riveted"
    }
}

/// A damage to three significant digits.
pub(crate) fn sig3(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if (0.01..1000.0).contains(&x.abs()) {
        let d = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.2e}")
    }
}

/// Years as whole numbers; ∞ where nothing damages.
pub(crate) fn years(y: f64) -> String {
    if y.is_infinite() {
        "∞".into()
    } else if y >= 10_000.0 {
        "> 10 000".into()
    } else {
        format!("{y:.0}")
    }
}

/// A UTC date and time `YYYY-MM-DD HH:MM UTC` of seconds since the Unix epoch (the proleptic
/// Gregorian calendar, days to civil date by Howard Hinnant's algorithm).
pub(crate) fn utc(secs: i64) -> String {
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, rem % 3600 / 60)
}

/// The report's date: `SOURCE_DATE_EPOCH` when set (reproducible reports), else now.
pub(crate) fn report_date() -> String {
    let now = || std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs() as i64);
    utc(std::env::var("SOURCE_DATE_EPOCH").ok().and_then(|s| s.trim().parse().ok()).unwrap_or_else(now))
}

#[cfg(test)]
mod tests {
    #[test]
    fn dates_are_civil_utc() {
        assert_eq!(super::utc(0), "1970-01-01 00:00 UTC");
        assert_eq!(super::utc(951_782_400), "2000-02-29 00:00 UTC");
        assert_eq!(super::utc(1_798_761_600 + 3_661), "2027-01-01 01:01 UTC");
        assert_eq!(super::utc(-1), "1969-12-31 23:59 UTC");
    }
}

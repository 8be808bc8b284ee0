//! Floating-point helpers that reproduce the exact rounding of the Python code we compare
//! against (numpy), so that derived numbers such as the fitness match to the bit (the
//! physics crate's, re-exported), numpy's linear quantile ([`quantile_sorted`]); and numbers
//! as messages and tables show them ([`Readable`], [`bytes`]).

use std::fmt;

pub use spikewalk_physics::numeric::{numpy_mean, pairwise_sum};

/// A float as a person reads it: Rust's shortest round-trip form, in scientific notation
/// when it is very large or very small, so that 1e300 is not printed as 301 digits.
///
/// A precision (`{:.4}`) gives fixed decimals below 1e9 in magnitude and a mantissa with
/// that many decimals above; width, alignment and `+` apply as for `f64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl fmt::Display for Readable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let value = self.0;
        let magnitude = value.abs();
        let plain = !value.is_finite() || value == 0.0;
        let text = match f.precision() {
            Some(decimals) if plain || magnitude < 1e9 => format!("{value:.decimals$}"),
            Some(decimals) => format!("{value:.decimals$e}"),
            None if plain || (1e-5..1e16).contains(&magnitude) => format!("{value}"),
            None => format!("{value:e}"),
        };
        let text = if f.sign_plus() && !text.starts_with('-') {
            format!("+{text}")
        } else {
            text
        };
        let fill = f.width().unwrap_or(0).saturating_sub(text.chars().count());
        let (before, after) = match f.align() {
            Some(fmt::Alignment::Left) => (0, fill),
            Some(fmt::Alignment::Center) => (fill / 2, fill - fill / 2),
            _ => (fill, 0),
        };
        write!(f, "{}{text}{}", " ".repeat(before), " ".repeat(after))
    }
}

/// A byte count in binary units with three significant digits: `512 B`, `1.50 KiB`,
/// `59.6 GiB`.
pub fn bytes(count: u64) -> String {
    const UNITS: [&str; 6] = ["KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    if count < 1024 {
        return format!("{count} B");
    }
    let mut value = count as f64;
    let mut unit = 0;
    value /= 1024.0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    let decimals = if value < 10.0 {
        2
    } else if value < 100.0 {
        1
    } else {
        0
    };
    format!("{value:.decimals$} {}", UNITS[unit])
}

/// The `q` quantile (0 ≤ q ≤ 1) of ascending `sorted` values, interpolating linearly
/// between order statistics (NumPy's default `linear` method).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    assert!(!sorted.is_empty(), "quantile of no values");
    let position = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let lower = position.floor() as usize;
    let upper = position.ceil() as usize;
    let weight = position - lower as f64;
    if lower == upper || sorted[lower] == sorted[upper] {
        sorted[lower]
    } else {
        sorted[lower] + (sorted[upper] - sorted[lower]) * weight
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readable_numbers_switch_to_scientific_notation_when_very_large_or_small() {
        assert_eq!(Readable(68.14).to_string(), "68.14");
        assert_eq!(Readable(-1e300).to_string(), "-1e300");
        assert_eq!(Readable(1.5e-9).to_string(), "1.5e-9");
        assert_eq!(Readable(0.0).to_string(), "0");
        assert_eq!(Readable(f64::INFINITY).to_string(), "inf");
        assert_eq!(format!("{:.4}", Readable(2.5)), "2.5000");
        assert_eq!(format!("{:.4}", Readable(1e300)), "1.0000e300");
        assert_eq!(format!("{:>+10.2}", Readable(1.0)), "     +1.00");
        assert_eq!(format!("{:<6}", Readable(1.0)), "1     ");
        let value = -1439614566615198.5e284;
        assert_eq!(Readable(value).to_string().parse::<f64>().unwrap(), value);
    }

    #[test]
    fn byte_counts_read_in_binary_units() {
        assert_eq!(bytes(512), "512 B");
        assert_eq!(bytes(1536), "1.50 KiB");
        assert_eq!(bytes(4 << 30), "4.00 GiB");
        assert_eq!(bytes(64_000_000_000), "59.6 GiB");
        assert_eq!(bytes(u64::MAX), "16.0 EiB");
    }
}

//! The number format of messages for people (errors, warnings, estimates, terminal tables):
//! six significant digits, trailing zeros trimmed, so that `L1 + L2 = 1.7`, not
//! `1.7000000000000002`. Files keep the shortest round-trip form of [`crate::io::float`].
//!
//! Plain notation for `1e-4 <= |v| < 1e6` (`0.0025`, `43.6`, `8906.46`), scientific
//! otherwise (`1e-6`, `2.5e9`, `1.23457e8`); `0` for both zeros; `NaN`, `inf`, `-inf` as
//! Rust writes them. The digits are those of `{:.5e}` (correctly rounded), so a value that
//! rounds up to the next decade is written in it (`999999.7` -> `1e6`).

use std::fmt;

/// Significant digits of [`human`].
pub const DIGITS: usize = 6;

/// `v` for a message: `format!("got {}", human(v))`.
///
/// # Examples
/// ```
/// use dss_nn::config::human;
///
/// assert_eq!(human(0.8 + 0.9).to_string(), "1.7"); // 1.7000000000000002
/// assert_eq!(human(0.1 + 0.2).to_string(), "0.3");
/// assert_eq!(human(1.0 / 1.1228e-4).to_string(), "8906.31");
/// assert_eq!(human(2.5e-7).to_string(), "2.5e-7");
/// assert_eq!(human(-3.0).to_string(), "-3");
/// ```
pub fn human(v: f64) -> Human {
    Human(v)
}

/// A number displayed by [`human`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Human(pub f64);

/// `s` without trailing zeros after a decimal point (and without the point then).
fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

impl fmt::Display for Human {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() {
            return write!(f, "{v}");
        }
        if v == 0.0 {
            return f.write_str("0");
        }
        let sci = format!("{:.*e}", DIGITS - 1, v);
        let (mantissa, exp) = sci.split_once('e').expect("`{:e}` has an exponent");
        let exp: i32 = exp.parse().expect("`{:e}`'s exponent is an integer");
        if (-4..6).contains(&exp) {
            let decimals = (DIGITS as i32 - 1 - exp).max(0) as usize;
            f.write_str(trim(&format!("{v:.decimals$}")))
        } else {
            write!(f, "{}e{exp}", trim(mantissa))
        }
    }
}

/// A size or count of a resource estimate's message: `{:.2e}` at or beyond `1e5` and below
/// `1e-2` (except 0), else rounded to two decimals (`4.5`, `20001`).
pub(crate) fn rounded(v: f64) -> String {
    if v.abs() >= 1e5 || (v != 0.0 && v.abs() < 1e-2) {
        format!("{v:.2e}")
    } else {
        format!("{}", (v * 100.0).round() / 100.0)
    }
}

/// A number with at most 4 significant digits, without trailing zeros, for one-line
/// descriptions (`2.5`, `0.85`, `1.234e-5` as `0.00001234`).
pub(crate) fn sig4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A per-channel pair scaled by `scale` in [`sig4`] digits: `a` when both are equal, else
/// `a/b`.
pub(crate) fn pair4(v: [f64; 2], scale: f64) -> String {
    if v[0] == v[1] {
        sig4(v[0] * scale)
    } else {
        format!("{}/{}", sig4(v[0] * scale), sig4(v[1] * scale))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn h(v: f64) -> String {
        human(v).to_string()
    }

    #[test]
    fn six_significant_digits_trailing_zeros_trimmed() {
        let cases = [
            (1.7000000000000002, "1.7"),
            (0.30000000000000004, "0.3"),
            (0.0, "0"),
            (-0.0, "0"),
            (1.0, "1"),
            (-1.0, "-1"),
            (43.6, "43.6"),
            (400.0, "400"),
            (8906.463761, "8906.46"),
            (123456.4, "123456"),
            (999999.4, "999999"),
            (999999.7, "1e6"),
            (1e6, "1e6"),
            (2.5e9, "2.5e9"),
            (123456789.0, "1.23457e8"),
            (1e-4, "0.0001"),
            (2.5e-3, "0.0025"),
            (0.00012345678, "0.000123457"),
            (9.99e-5, "9.99e-5"),
            (1e-6, "1e-6"),
            (-2.5e-7, "-2.5e-7"),
            (1e300, "1e300"),
            (f64::MIN_POSITIVE, "2.22507e-308"),
            (5e-324, "4.94066e-324"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (v, s) in cases {
            assert_eq!(h(v), s, "{v:e}");
        }
    }

    #[test]
    fn the_shown_value_is_within_half_a_unit_of_the_sixth_digit() {
        // random values over many decades: parsing the text back gives v to 5e-6 relative
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let m = (x >> 11) as f64 / (1u64 << 53) as f64 + 0.5;
            let e = ((x % 41) as i32) - 20;
            let v = m * 10f64.powi(e) * if x & 1 == 0 { 1.0 } else { -1.0 };
            let s = h(v);
            let back: f64 = s.parse().unwrap();
            assert!(
                (back - v).abs() <= 5e-6 * v.abs() * (1.0 + 1e-9),
                "{v:e} -> {s}"
            );
            let digits = s
                .split('e')
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            assert!(
                digits.trim_start_matches('0').len() <= DIGITS,
                "{v:e} -> {s}"
            );
        }
    }
}

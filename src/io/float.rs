//! The one number format of every CSV file the crate writes.
//!
//! A number is written as the shortest decimal string that parses back to the identical
//! `f64` (Rust's `Display` / `LowerExp`), so reading a file back gives the exact values and
//! rewriting it gives the same bytes.

use std::fmt::Write as _;

/// Appends the shortest decimal form of `x` that parses back to exactly `x`.
///
/// Plain notation (`Display`) for `x = 0` and `1e-5 <= |x| < 1e16`, scientific (`LowerExp`,
/// e.g. `1.5e-300`) otherwise, which keeps very small and very large numbers short. Both
/// forms are shortest round-trip and are read by Rust, numpy, pandas and spreadsheets.
/// Non-finite values are written as `NaN`/`inf`; the CSV writer ([`super::table`]) refuses
/// them first.
pub fn format_f64(x: f64, out: &mut String) {
    let a = x.abs();
    // writing into a String cannot fail
    let _ = if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

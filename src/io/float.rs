//! The one number format of every CSV file the crate writes (numbers in messages for people
//! are [`crate::config::human()`]).
//!
//! A number is written as the shortest decimal string that parses back to the identical
//! `f64`, so reading a file back gives the exact values and rewriting it gives the same bytes.
//! The digits come from `ryu` (Adams 2018, shortest round-trip), several times faster than
//! `Display`; the layout is that of Rust's `Display` / `LowerExp`, which the files had
//! before (`tests` below compare the two on random and edge-case values). The two differ
//! only when `x` lies exactly halfway between two shortest candidates (possible only with
//! few fractional bits, e.g. `1690060720831323.25`): ryu rounds the last digit to even, as
//! Python's `repr`, `Display` up; both parse back to `x`.

use std::fmt::Write as _;

/// Appends the shortest decimal form of `x` that parses back to exactly `x`.
///
/// Plain notation (as `Display`) for `x = 0` and `1e-5 <= |x| < 1e16`, scientific (as
/// `LowerExp`, e.g. `1.5e-300`) otherwise, which keeps very small and very large numbers
/// short. Both forms are shortest round-trip and are read by Rust, numpy, pandas and
/// spreadsheets. Non-finite values are written as `NaN`/`inf`; the CSV writer
/// ([`super::table`]) refuses them first.
///
/// # Examples
/// ```
/// use dss_nn::io::float::format_f64;
///
/// let mut s = String::new();
/// format_f64(0.1 + 0.2, &mut s);
/// assert_eq!(s, "0.30000000000000004"); // every digit: parses back to the same f64
/// assert_eq!(s.parse::<f64>().unwrap(), 0.1 + 0.2);
/// ```
pub fn format_f64(x: f64, out: &mut String) {
    if !x.is_finite() {
        let _ = write!(out, "{x}");
        return;
    }
    // ryu switches to scientific notation exactly where this format does (decimal exponent
    // below -5 or at least 16) and writes integers as `1.0`, `Display` as `1`
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(x);
    out.push_str(s.strip_suffix(".0").unwrap_or(s));
}

/// The `Display` / `LowerExp` form that [`format_f64`] reproduces (the reference of the tests).
#[cfg(test)]
fn format_f64_display(x: f64, out: &mut String) {
    let a = x.abs();
    let _ = if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn both(x: f64) -> (String, String) {
        let (mut a, mut b) = (String::new(), String::new());
        format_f64(x, &mut a);
        format_f64_display(x, &mut b);
        (a, b)
    }

    #[test]
    fn ryu_layout_equals_display_layout() {
        let edges = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            100.0,
            1e-5,
            9.999999999999999e-6,
            1e16,
            9999999999999998.0,
            1e15,
            1.5e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            0.1,
            2.5e-3,
            123456.789,
            1e21,
            1e-7,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in edges {
            let (a, b) = both(x);
            assert_eq!(a, b, "x = {x:e}");
        }
        // an exact tie: ryu rounds to even, Display up; both are shortest and round-trip
        let tie = f64::from_bits(0x4318_0467_b3a7_ed6d);
        assert_eq!(
            both(tie),
            ("1690060720831323.2".into(), "1690060720831323.3".into())
        );
        // random bit patterns (every exponent) and random values of the ranges the files hold
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut ties = 0;
        let n = 200_000;
        for _ in 0..n {
            let x = f64::from_bits(next());
            let (a, b) = both(x);
            if a != b {
                // only a tie: same length, same digits but the last, both parse back to x
                let same_prefix = a[..a.len() - 1] == b[..b.len() - 1];
                assert!(
                    a.len() == b.len()
                        && same_prefix
                        && a.parse::<f64>().unwrap().to_bits() == x.to_bits()
                        && b.parse::<f64>().unwrap().to_bits() == x.to_bits(),
                    "bits {:#x}: {a} vs {b}",
                    x.to_bits()
                );
                ties += 1;
            }
            // values of the size the files hold (displacements, errors) never tie
            let y = (next() >> 11) as f64 / (1u64 << 53) as f64 * 1e-2 - 5e-3;
            let (a, b) = both(y);
            assert_eq!(a, b, "x = {y:e}");
            assert_eq!(a.parse::<f64>().unwrap().to_bits(), y.to_bits());
        }
        assert!(ties * 1000 < n, "{ties} ties in {n} random bit patterns");
    }
}

//! Axis ticks and labels of the charts, computed here rather than by plotters.
//!
//! Linear axes get "nice" steps `{1, 2, 2.5, 5} x 10^k` (about 6 labels, minor ticks half
//! way), logarithmic axes (drawn as `log10` values) a label per decade and minor ticks at
//! `2..9 x 10^k` (labels at 2 and 5 too when the range spans at most one decade). Labels use
//! the fewest decimals that show the step exactly.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};

use super::chart::Axis;

/// Ticks of an axis in drawing coordinates with their labels.
pub(super) struct Ticks {
    pub(super) major: Vec<f64>,
    pub(super) minor: Vec<f64>,
    pub(super) step: f64,
}

fn nice_step(span: f64, target: f64) -> f64 {
    let raw = span / target;
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let n = if m < 1.5 {
        1.0
    } else if m < 2.25 {
        2.0
    } else if m < 3.5 {
        2.5
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    n * p
}

/// Major and minor ticks of `axis` (see the module documentation).
pub(super) fn ticks(axis: &Axis) -> Ticks {
    let (a, b) = axis.ends();
    let eps = 1e-9 * (b - a);
    if axis.log {
        let mut major = Vec::new();
        let mut minor = Vec::new();
        let (d0, d1) = (a.floor() as i32, b.ceil() as i32);
        let decades = d1 - d0;
        for d in d0..=d1 {
            let v = d as f64;
            if v >= a - eps && v <= b + eps {
                major.push(v);
            }
            for m in 2..10 {
                let w = v + (m as f64).log10();
                if w > a + eps && w < b - eps {
                    // short ranges get labels at 2 and 5 too
                    if decades <= 1 && (m == 2 || m == 5) {
                        major.push(w);
                    } else {
                        minor.push(w);
                    }
                }
            }
        }
        major.sort_by(f64::total_cmp);
        return Ticks {
            major,
            minor,
            step: 1.0,
        };
    }
    let step = nice_step(b - a, 6.0);
    let first = (a / step - 1e-9).ceil();
    let mut major = Vec::new();
    let mut k = first;
    while k * step <= b + eps {
        let v = k * step;
        major.push(if v.abs() < 1e-12 * step { 0.0 } else { v });
        k += 1.0;
    }
    let minor = major
        .iter()
        .map(|v| v + step / 2.0)
        .chain(std::iter::once(
            major.first().copied().unwrap_or(a) - step / 2.0,
        ))
        .filter(|v| *v > a + eps && *v < b - eps)
        .collect();
    Ticks { major, minor, step }
}

/// Label of a tick at drawing coordinate `v`.
pub(super) fn tick_label(axis: &Axis, step: f64, v: f64) -> String {
    if axis.log {
        let x = 10f64.powf(v);
        let e = v.round();
        if (v - e).abs() < 1e-9 && !(-3.0..=4.0).contains(&e) {
            return format!("1e{}", e as i32);
        }
        // up to 3 significant digits, no trailing zeros
        let digits = (2.0 - x.log10().floor()).max(0.0) as usize;
        let s = format!("{x:.digits$}");
        return trim_zeros(s);
    }
    let mag = v.abs().max(step);
    if !(1e-4..1e5).contains(&mag) {
        return format!("{v:.1e}");
    }
    // the fewest decimals that show the step exactly (0.25 -> 2, 25 -> 0, 0.005 -> 3)
    let digits = (0..12)
        .find(|&d| {
            let s = step * 10f64.powi(d);
            (s - s.round()).abs() < 1e-6 * s.max(1.0)
        })
        .unwrap_or(12) as usize;
    format!("{:.digits$}", if v == 0.0 { 0.0 } else { v })
}

fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A linear coordinate over `[lo, hi]` with the ticks computed here (plotters' own
/// key-point combinators lose the value formatter).
pub(super) struct Ticked {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) major: Vec<f64>,
    pub(super) minor: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let frac = (v - self.lo) / (self.hi - self.lo);
        let len = (limit.1 - limit.0) as f64;
        if !frac.is_finite() {
            return limit.0;
        }
        limit.0 + (len * frac).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice_and_inside() {
        let t = ticks(&Axis::linear(-0.0123, 0.0123));
        assert_eq!(t.step, 0.005);
        assert_eq!(t.major, vec![-0.01, -0.005, 0.0, 0.005, 0.01]);
        let labels: Vec<String> = t
            .major
            .iter()
            .map(|v| tick_label(&Axis::linear(-0.0123, 0.0123), t.step, *v))
            .collect();
        assert_eq!(labels, ["-0.010", "-0.005", "0.000", "0.005", "0.010"]);
    }

    #[test]
    fn log_ticks_per_decade() {
        let ax = Axis::log(0.1, 100.0);
        let t = ticks(&ax);
        assert_eq!(t.major.len(), 4);
        let labels: Vec<String> = t.major.iter().map(|v| tick_label(&ax, 1.0, *v)).collect();
        assert_eq!(labels, ["0.1", "1", "10", "100"]);
        assert_eq!(t.minor.len(), 3 * 8);
    }
}

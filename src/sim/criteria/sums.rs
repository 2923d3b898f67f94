//! Compensated summation for the criteria: Knuth's branch-free TwoSum (Knuth, TAOCP vol. 2,
//! Sec. 4.2.2, Thm. B) carries the exact rounding error of every addition in a second word,
//! so a sum of `n` terms is accurate to about one rounding of the result plus
//! `O(n ε²) Σ|terms|` (the Neumaier/Kahan-Babuška bound), independent of the order of the terms.

/// A sum `s + c` with `c` the accumulated rounding errors of `s`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    /// Adds `x`: `t = s + x` and the exact error `(s - (t - z)) + (x - z)`, `z = t - s`.
    #[inline]
    pub(crate) fn add(&mut self, x: f64) {
        let (s, c) = two_sum_step(self.s, self.c, x);
        self.s = s;
        self.c = c;
    }

    /// The compensated value `s + c`.
    #[inline]
    pub(crate) fn value(&self) -> f64 {
        self.s + self.c
    }
}

/// One TwoSum step on a split sum `(s, c)`: returns the new `(s, c)` after adding `x`.
#[inline]
pub(crate) fn two_sum_step(s: f64, c: f64, x: f64) -> (f64, f64) {
    let t = s + x;
    let z = t - s;
    let err = (s - (t - z)) + (x - z);
    (t, c + err)
}

/// Shifted first and second moments of a series `x_i`: `S1 = Σ (x_i - K)`,
/// `S2 = Σ (x_i - K)²` with the pivot `K` the first sample, so that the variance
/// `(S2 - S1²/n) / (n - 1)` loses no digits to a large mean (Chan, Golub, LeVeque 1983,
/// "Algorithms for computing the sample variance", the shifted-data algorithm).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Moments {
    pub(crate) pivot: f64,
    pub(crate) s1: Sum,
    pub(crate) s2: Sum,
}

impl Moments {
    /// Adds sample `x`; `first` sets the pivot to it.
    #[inline]
    pub(crate) fn push(&mut self, x: f64, first: bool) {
        if first {
            self.pivot = x;
        }
        let d = x - self.pivot;
        self.s1.add(d);
        self.s2.add(d * d);
    }

    /// `(n - 1)` times the sample variance of the `n` samples pushed, a negative rounding
    /// result clamped to 0 (NaN, from an overflow, is kept).
    pub(crate) fn centered_sq(&self, n: usize) -> f64 {
        let s1 = self.s1.value();
        clamp_negative(self.s2.value() - s1 * s1 / n as f64)
    }
}

/// The corrected two-pass sums of `x_i`, `i < n` (`x` gives the samples):
/// `Σ (x_i - m)² - (Σ (x_i - m))² / n` with `m` the compensated mean of `x_i - x_0`, all
/// sums compensated (Chan, Golub, LeVeque 1983, eq. 1.7). Returns `(mean, (n-1) var)`.
pub(crate) fn two_pass(n: usize, x: impl Fn(usize) -> f64) -> (f64, f64) {
    let pivot = x(0);
    let mut s = Sum::default();
    for i in 0..n {
        s.add(x(i) - pivot);
    }
    let m = s.value() / n as f64;
    let (mut d1, mut d2) = (Sum::default(), Sum::default());
    for i in 0..n {
        let d = (x(i) - pivot) - m;
        d1.add(d);
        d2.add(d * d);
    }
    let d1 = d1.value();
    (m + pivot, clamp_negative(d2.value() - d1 * d1 / n as f64))
}

/// `v` with a negative value replaced by 0; NaN stays NaN.
#[inline]
pub(crate) fn clamp_negative(v: f64) -> f64 {
    if v < 0.0 { 0.0 } else { v }
}

//! The streaming form of the criteria: one [`push`](CriteriaAccumulator::push) per sample,
//! O(50 + floors) memory, no allocation.
//!
//! J1: with `a_i = x_m[i] - x_m[0]`, `b_k = y_n1[k] - y_n1[0]` (pivots for the shifted-data
//! sums), shift `j` needs over its overlap `k = 0..N-j`: `Σ a_{k+j} b_k`, accumulated per
//! shift as the samples arrive (sample `n` adds `a_n b_{n-j}` to shift `j`, from a window of
//! the last 50 `b`), and `Σ a`, `Σ a²` over `i = j..N`, `Σ b`, `Σ b²` over `k = 0..N-j`: the
//! totals minus the first `j` terms of `a` (the first 50 `a` are kept) or the last `j` terms
//! of `b` (the window). Then `ρ_j = (S_ab - S_a S_b/m) / sqrt((S_aa - S_a²/m)(S_bb - S_b²/m))`,
//! `m = N - j`. J2-J9: shifted first and second moments and running peaks of each error and
//! reference. All sums are compensated (TwoSum), so the result agrees with
//! [`Criteria::from_series`] to rounding.

use super::sums::{Moments, two_sum_step};
use super::{
    Criteria, CriteriaError, J1_MAX_SHIFT, MAX_FLOORS, MIN_SAMPLES, PEAK_J, SIGMA_J, X_R,
    best_shift, check_floors, check_ts, correlation, max_shift, peak_percent, sigma_percent,
};

/// Window of J1: shifts `0..W`.
const W: usize = J1_MAX_SHIFT + 1;

/// One error-over-reference ratio: J2/J3 (`x_m - y_n1` over `y_n1`), J4/J5 (`x_m - x_r1`
/// over `x_r1`), J6/J8, J7/J9.
#[derive(Debug, Clone, Copy, Default)]
struct Ratio {
    err: Moments,
    reference: Moments,
    /// Some reference sample differs from the first.
    reference_varies: bool,
    max_err: f64,
    max_reference: f64,
}

impl Ratio {
    #[inline]
    fn push(&mut self, e: f64, r: f64, first: bool) {
        self.err.push(e, first);
        self.reference.push(r, first);
        self.reference_varies |= r != self.reference.pivot;
        self.max_err = self.max_err.max(e.abs());
        self.max_reference = self.max_reference.max(r.abs());
    }

    fn sigma(
        &self,
        n: usize,
        criterion: &'static str,
        series: &'static str,
    ) -> Result<f64, CriteriaError> {
        sigma_percent(
            criterion,
            series,
            !self.reference_varies,
            self.err.centered_sq(n),
            self.reference.centered_sq(n),
        )
    }

    fn peak(&self, criterion: &'static str) -> Result<f64, CriteriaError> {
        peak_percent(criterion, self.max_err, self.max_reference)
    }
}

/// The criteria J1-J9 accumulated sample by sample (see the module documentation).
///
/// [`push`](Self::push) does not allocate and cannot fail: the first problem (a floor slice
/// of the wrong length, a non-finite sample) is kept, later samples are ignored, and
/// [`finish`](Self::finish) reports it.
#[derive(Debug, Clone)]
pub struct CriteriaAccumulator {
    ts: f64,
    floors: usize,
    n: usize,
    error: Option<CriteriaError>,
    // J1
    x_m: Moments,
    head_a: [f64; W],
    /// `b` of the last `W` samples, twice: sample `n` at `n % W` and `n % W + W`, so the
    /// window `b_n, b_{n-1}, ..` is the contiguous `window[p + 1..=p + W]` reversed.
    window: [f64; 2 * W],
    ab_s: [f64; W],
    ab_c: [f64; W],
    x_m_prev: f64,
    /// The last index `i >= 1` with `x_m[i] != x_m[i-1]` (0: none).
    x_m_last_change: usize,
    y1_prev: f64,
    /// The first index `i >= 1` with `y_n1[i] != y_n1[i-1]` (`usize::MAX`: none).
    y1_first_change: usize,
    // J2-J9
    tracking: Ratio,
    floor: [Ratio; MAX_FLOORS],
}

impl CriteriaAccumulator {
    /// An empty accumulator for `floors` floors (1 to 3) sampled at `ts` (s).
    ///
    /// # Errors
    /// [`CriteriaError::BadSamplePeriod`], [`CriteriaError::FloorCount`].
    pub fn new(ts: f64, floors: usize) -> Result<Self, CriteriaError> {
        check_ts(ts)?;
        check_floors(floors, floors)?;
        Ok(Self {
            ts,
            floors,
            n: 0,
            error: None,
            x_m: Moments::default(),
            head_a: [0.0; W],
            window: [0.0; 2 * W],
            ab_s: [0.0; W],
            ab_c: [0.0; W],
            x_m_prev: 0.0,
            x_m_last_change: 0,
            y1_prev: 0.0,
            y1_first_change: usize::MAX,
            tracking: Ratio::default(),
            floor: [Ratio::default(); MAX_FLOORS],
        })
    }

    /// Samples pushed so far.
    pub fn len(&self) -> usize {
        self.n
    }

    /// `true` before the first sample.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds sample `k = len()`: the measured displacement `x_m[k]`, the floors `y_n[k]` and
    /// `x_r[k]` (`floors` entries each, floor 1 first).
    pub fn push(&mut self, x_m: f64, y_n: &[f64], x_r: &[f64]) {
        if self.error.is_some() {
            return;
        }
        for (series, got) in [("y_n", y_n.len()), ("x_r", x_r.len())] {
            if got != self.floors {
                self.error = Some(CriteriaError::LengthMismatch {
                    series,
                    expected: self.floors,
                    got,
                });
                return;
            }
        }
        let bad = std::iter::once(("x_m", x_m))
            .chain(super::Y_N.iter().copied().zip(y_n.iter().copied()))
            .chain(X_R.iter().copied().zip(x_r.iter().copied()))
            .find(|(_, v)| !v.is_finite());
        if let Some((series, _)) = bad {
            self.error = Some(CriteriaError::NonFinite {
                series,
                index: self.n,
            });
            return;
        }
        let (n, first) = (self.n, self.n == 0);
        let y1 = y_n[0];
        // J1: constancy, moments, the products of every shift
        if !first {
            if x_m != self.x_m_prev {
                self.x_m_last_change = n;
            }
            if y1 != self.y1_prev && self.y1_first_change == usize::MAX {
                self.y1_first_change = n;
            }
        }
        self.x_m_prev = x_m;
        self.y1_prev = y1;
        self.x_m.push(x_m, first);
        self.tracking.push(x_m - y1, y1, first);
        let a = x_m - self.x_m.pivot;
        let b = y1 - self.tracking.reference.pivot;
        if n < W {
            self.head_a[n] = a;
        }
        let p = n % W;
        self.window[p] = b;
        self.window[p + W] = b;
        // shift j takes a_n b_{n-j} = a * window[p + W - j]; b before sample 0 is 0
        let win = &self.window[p + 1..=p + W];
        for ((s, c), &bj) in self
            .ab_s
            .iter_mut()
            .zip(self.ab_c.iter_mut())
            .zip(win.iter().rev())
        {
            (*s, *c) = two_sum_step(*s, *c, a * bj);
        }
        // J4-J9
        for i in 0..self.floors {
            let y = if i == 0 { x_m } else { y_n[i] };
            self.floor[i].push(y - x_r[i], x_r[i], first);
        }
        self.n += 1;
    }

    /// The criteria of the samples pushed, rounded as published.
    ///
    /// # Errors
    /// The first problem of a push, then as [`Criteria::from_series`].
    pub fn finish(&self) -> Result<Criteria, CriteriaError> {
        Ok(self.finish_exact()?.rounded())
    }

    /// [`finish`](Self::finish) without the rounding.
    ///
    /// # Errors
    /// As [`finish`](Self::finish).
    pub fn finish_exact(&self) -> Result<Criteria, CriteriaError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        let n = self.n;
        if n < MIN_SAMPLES {
            return Err(CriteriaError::TooFewSamples {
                got: n,
                needed: MIN_SAMPLES,
            });
        }
        let constant = (
            self.x_m_last_change == 0,
            self.y1_first_change == usize::MAX,
        );
        let j1_shift = best_shift(n, constant, |j| self.rho(j))?;
        let j2 = self.tracking.sigma(n, "J2", "y_n1")?;
        let j3 = self.tracking.peak("J3")?;
        let mut sigma = [None; MAX_FLOORS];
        let mut peak = [None; MAX_FLOORS];
        for i in 0..self.floors {
            sigma[i] = Some(self.floor[i].sigma(n, SIGMA_J[i], X_R[i])?);
            peak[i] = Some(self.floor[i].peak(PEAK_J[i])?);
        }
        let [j4, j6, j7] = sigma;
        let [j5, j8, j9] = peak;
        Ok(Criteria {
            j1_shift,
            j1_ms: j1_shift as f64 * self.ts * 1e3,
            j2,
            j3,
            j4: j4.expect("floor 1 exists"),
            j5: j5.expect("floor 1 exists"),
            j6,
            j7,
            j8,
            j9,
        })
    }

    /// `ρ_j` of J1 (`None` if the overlap of `x_m` or `y_n1` is constant).
    fn rho(&self, j: usize) -> Option<f64> {
        let n = self.n;
        debug_assert!(j <= max_shift(n));
        let m = n - j;
        // a_j.. constant iff no change after index j; b_..m constant iff none before m
        if self.x_m_last_change <= j || self.y1_first_change >= m {
            return None;
        }
        let (mut sa, mut saa) = (self.x_m.s1, self.x_m.s2);
        for &a in &self.head_a[..j] {
            sa.add(-a);
            saa.add(-(a * a));
        }
        let (mut sb, mut sbb) = (self.tracking.reference.s1, self.tracking.reference.s2);
        let p = (n - 1) % W;
        for &b in self.window[p + W + 1 - j..=p + W].iter() {
            sb.add(-b);
            sbb.add(-(b * b));
        }
        let sab = self.ab_s[j] + self.ab_c[j];
        let (sa, sb, mf) = (sa.value(), sb.value(), m as f64);
        correlation(
            sab - sa * sb / mf,
            saa.value() - sa * sa / mf,
            sbb.value() - sb * sb / mf,
        )
    }
}

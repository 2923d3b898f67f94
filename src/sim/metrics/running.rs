//! The synchronization metrics of the parent module accumulated sample by sample, in memory
//! that does not grow with the length of the run.
//!
//! A run of any length is summarized while it runs ([`SyncAccumulator`], fed by the run's
//! recorder), and the slice functions of the parent module ([`super::sync_metrics`],
//! [`super::rms`], [`super::sync_delay`]) are these accumulators fed with a slice: the two
//! give the same numbers bit for bit.
//!
//! | quantity | state | cost per sample |
//! |---|---|---|
//! | ISE (trapezoid) | first and previous `y²`, the sum of the inner ones | 1 multiply-add |
//! | RMS | LAPACK's scaled sum of squares (`dlassq`): `Σ y² = scale² · ssq` with `scale = max|y|` so far, which neither overflows nor underflows | 1 division, 1 multiply-add |
//! | peak | `max|y|` | 1 compare |
//! | delay | the cross-correlation sums of every lag `|l| <= m` and the last `m + 1` samples | `2m + 1` multiply-adds |
//!
//! The delay's correlation sums are the exact sums of [`super::sync_delay`], added in the
//! same order: for lag `l >= 0`, `Σ_k z1[k] z2[k+l]` gains its term `k = j - l` when sample
//! `j` arrives; for `l < 0` the term `k = j`. The overlap energies are differences of the
//! prefix sums of squares at the first and the last `m + 1` indices, which are all the
//! normalisation needs. So a run keeps `O(m)` numbers for the delay (`m = 0.1 s / ts`,
//! [`super::DEFAULT_SYNC_MAX_LAG_S`]: 100 lags at 1 kHz), not the run.

use super::{DEFAULT_SYNC_MAX_LAG_S, MetricsError, SyncMetrics};

/// Largest number of lags a streaming [`SyncAccumulator`] searches on each side
/// (`0.1 s` at 655 kHz); a smaller sample period searches a shorter window.
pub const MAX_STREAMING_LAGS: usize = 1 << 16;

/// Root mean square accumulated sample by sample (LAPACK `dlassq`): `Σ y² = scale² ssq`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RmsAccumulator {
    scale: f64,
    ssq: f64,
    n: usize,
}

impl RmsAccumulator {
    /// Adds one sample. A NaN makes the result NaN; an infinity makes it infinite.
    pub fn push(&mut self, v: f64) {
        self.n += 1;
        let a = v.abs();
        if a == 0.0 {
            return;
        }
        if self.scale < a {
            let r = self.scale / a;
            self.ssq = 1.0 + self.ssq * (r * r);
            self.scale = a;
        } else {
            let r = a / self.scale;
            self.ssq += r * r;
        }
    }

    /// `sqrt(Σ y² / n)`; 0 without samples.
    pub fn rms(&self) -> f64 {
        if self.n == 0 || self.scale == 0.0 {
            // a NaN sample leaves scale at 0 (the comparisons are false) but ssq NaN
            return if self.ssq.is_nan() { f64::NAN } else { 0.0 };
        }
        if self.scale.is_infinite() {
            return self.scale;
        }
        self.scale * (self.ssq / self.n as f64).sqrt()
    }
}

/// Integral squared error by the trapezoid rule, accumulated sample by sample: the same
/// sums, in the same order, as [`super::ise`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct IseAccumulator {
    first_sq: f64,
    prev_sq: f64,
    inner: f64,
    n: usize,
}

impl IseAccumulator {
    /// Adds one sample.
    pub fn push(&mut self, v: f64) {
        let sq = v * v;
        match self.n {
            0 => self.first_sq = sq,
            1 => {}
            _ => self.inner += self.prev_sq,
        }
        self.prev_sq = sq;
        self.n += 1;
    }

    /// `ts (y_0²/2 + y_1² + … + y_{N-1}² + y_N²/2)`; 0 for fewer than two samples.
    pub fn ise(&self, ts: f64) -> f64 {
        if self.n < 2 {
            return 0.0;
        }
        ts * (0.5 * (self.first_sq + self.prev_sq) + self.inner)
    }
}

/// The normalised cross-correlation of `z1` and `z2` at every lag `|l| <= m`, accumulated
/// sample by sample (module documentation), and the delay at its maximum.
#[derive(Debug, Clone)]
pub struct DelayCorrelator {
    m: usize,
    n: usize,
    finite: bool,
    /// `Σ_k z1[k] z2[k+l]` at index `l + m`.
    num: Vec<f64>,
    /// The last `m + 1` samples, twice: sample `j` at `j % (m + 1)` and `j % (m + 1) + m + 1`,
    /// so that they are the contiguous `z[p + 1..=p + m + 1]` (oldest first), `p = j % (m + 1)`.
    z1: Vec<f64>,
    z2: Vec<f64>,
    /// Prefix sums of squares `p[i] = Σ_{k<i} z[k]²`: `p[0..=m]` ...
    head1: Vec<f64>,
    head2: Vec<f64>,
    /// ... and the last `m + 1` of them, `p[i]` at `i % (m + 1)`.
    tail1: Vec<f64>,
    tail2: Vec<f64>,
    p1: f64,
    p2: f64,
}

impl DelayCorrelator {
    /// A correlator of the lags `-m..=m` (`2m + 1` sums, `6 (m + 1)` more numbers).
    pub fn new(m: usize) -> Self {
        let w = m + 1;
        Self {
            m,
            n: 0,
            finite: true,
            num: vec![0.0; 2 * m + 1],
            z1: vec![0.0; 2 * w],
            z2: vec![0.0; 2 * w],
            head1: vec![0.0; w],
            head2: vec![0.0; w],
            tail1: vec![0.0; w],
            tail2: vec![0.0; w],
            p1: 0.0,
            p2: 0.0,
        }
    }

    /// Adds sample `j = n`. Allocation-free; a non-finite sample ends the accumulation (the
    /// delay is then `None`).
    pub fn push(&mut self, a: f64, b: f64) {
        if !self.finite {
            return;
        }
        if !(a.is_finite() && b.is_finite()) {
            self.finite = false;
            return;
        }
        let (m, j) = (self.m, self.n);
        let w = m + 1;
        let p = j % w;
        for (buf, v) in [(&mut self.z1, a), (&mut self.z2, b)] {
            buf[p] = v;
            buf[p + w] = v;
        }
        // the window, oldest first: win[w - 1 - l] = z[j - l]
        let (win1, win2) = (&self.z1[p + 1..=p + w], &self.z2[p + 1..=p + w]);
        let mj = m.min(j);
        // lag l >= 0: the term k = j - l, z1[j - l] z2[j]
        for (acc, &x) in self.num[m..=m + mj].iter_mut().zip(win1.iter().rev()) {
            *acc += x * b;
        }
        // lag -q < 0: the term k = j, z1[j] z2[j - q]
        for (acc, &x) in self.num[m - mj..m]
            .iter_mut()
            .rev()
            .zip(win2.iter().rev().skip(1))
        {
            *acc += a * x;
        }
        self.p1 += a * a;
        self.p2 += b * b;
        let i = j + 1; // p[i] now known
        if i <= m {
            self.head1[i] = self.p1;
            self.head2[i] = self.p2;
        }
        self.tail1[i % w] = self.p1;
        self.tail2[i % w] = self.p2;
        self.n += 1;
    }

    /// Delay (s) of `z2` behind `z1` at sample period `ts`, as [`super::sync_delay`] with
    /// `max_lag = m ts`: `None` for fewer than 3 samples, a non-finite sample, no energy on
    /// some overlap, or the maximum on the edge of the window.
    pub fn delay(&self, ts: f64) -> Option<f64> {
        let n = self.n;
        if !self.finite || n < 3 {
            return None;
        }
        let max_l = self.m.min(n - 1);
        if max_l == 0 {
            return None;
        }
        let w = self.m + 1;
        let head = |h: &[f64], i: usize| h[i];
        let tail = |t: &[f64], i: usize| t[i % w];
        let rho = |lag: isize| -> Option<f64> {
            let (e1, e2) = if lag >= 0 {
                let l = lag as usize;
                (
                    tail(&self.tail1, n - l) - head(&self.head1, 0),
                    tail(&self.tail2, n) - head(&self.head2, l),
                )
            } else {
                let q = lag.unsigned_abs();
                (
                    tail(&self.tail1, n) - head(&self.head1, q),
                    tail(&self.tail2, n - q) - head(&self.head2, 0),
                )
            };
            let den = (e1 * e2).sqrt();
            let num = self.num[(self.m as isize + lag) as usize];
            (den > 0.0).then(|| num / den)
        };
        let values: Vec<Option<f64>> = (-(max_l as isize)..=max_l as isize).map(rho).collect();
        peak_delay(&values, max_l, ts)
    }
}

/// The delay at the largest of the correlations `values` (lags `-max_l..=max_l`), refined
/// by the parabola through its neighbours (see [`super::sync_delay`]).
fn peak_delay(values: &[Option<f64>], max_l: usize, ts: f64) -> Option<f64> {
    let (best, best_val) = values
        .iter()
        .enumerate()
        .filter_map(|(i, v)| v.map(|v| (i, v)))
        .fold(None, |acc: Option<(usize, f64)>, (i, v)| match acc {
            Some((_, bv)) if bv >= v => acc,
            _ => Some((i, v)),
        })?;
    if best == 0 || best + 1 == values.len() {
        return None;
    }
    let (ym, yp) = (values[best - 1]?, values[best + 1]?);
    let curv = ym - 2.0 * best_val + yp;
    let delta = if curv < 0.0 {
        (0.5 * (ym - yp) / curv).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let lag = (best as isize - max_l as isize) as f64 + delta;
    Some(lag * ts)
}

/// The metrics of one channel, accumulated.
#[derive(Debug, Clone)]
struct Channel {
    ise: IseAccumulator,
    rms_y: RmsAccumulator,
    rms_z1: RmsAccumulator,
    peak_y: f64,
    peak_z1: f64,
    z1_finite: bool,
    z2_finite: bool,
    delay: DelayCorrelator,
}

/// [`SyncMetrics`] of every channel of a run, accumulated sample by sample with `y = z1 -
/// z2` and `z1` as the reference (the parent module's [`super::sync_metrics`] in bounded
/// memory: `O(m)` per channel, `m` the lags of the delay window).
#[derive(Debug, Clone)]
pub struct SyncAccumulator {
    ts: f64,
    n: usize,
    channels: Vec<Channel>,
}

impl SyncAccumulator {
    /// An accumulator of `ny` channels sampled at `ts` (s), searching the delay over
    /// [`DEFAULT_SYNC_MAX_LAG_S`] (at most `MAX_STREAMING_LAGS` lags).
    pub fn new(ts: f64, ny: usize) -> Self {
        Self::with_lags(ts, ny, default_lags(ts).min(MAX_STREAMING_LAGS))
    }

    fn with_lags(ts: f64, ny: usize, m: usize) -> Self {
        let channel = Channel {
            ise: IseAccumulator::default(),
            rms_y: RmsAccumulator::default(),
            rms_z1: RmsAccumulator::default(),
            peak_y: 0.0,
            peak_z1: 0.0,
            z1_finite: true,
            z2_finite: true,
            delay: DelayCorrelator::new(m),
        };
        Self {
            ts,
            n: 0,
            channels: vec![channel; ny],
        }
    }

    /// Samples pushed so far.
    pub fn len(&self) -> usize {
        self.n
    }

    /// `true` before the first sample.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds one sample of every channel (`z1.len()` and `z2.len()` channels; extra entries
    /// are ignored). Allocation-free.
    pub fn push(&mut self, z1: &[f64], z2: &[f64]) {
        for ((c, &a), &b) in self.channels.iter_mut().zip(z1).zip(z2) {
            let y = a - b;
            c.ise.push(y);
            c.rms_y.push(y);
            c.rms_z1.push(a);
            c.peak_y = c.peak_y.max(y.abs());
            c.peak_z1 = c.peak_z1.max(a.abs());
            c.z1_finite &= a.is_finite();
            c.z2_finite &= b.is_finite();
            c.delay.push(a, b);
        }
        self.n += 1;
    }

    /// The metrics of every channel over the samples pushed.
    ///
    /// # Errors
    /// [`MetricsError::BadSamplePeriod`], [`MetricsError::Empty`] without samples,
    /// [`MetricsError::NonFinite`] naming `z1` or `z2`.
    pub fn finish(&self) -> Result<Vec<SyncMetrics>, MetricsError> {
        if !(self.ts.is_finite() && self.ts > 0.0) {
            return Err(MetricsError::BadSamplePeriod(self.ts));
        }
        if self.n == 0 {
            return Err(MetricsError::Empty { what: "z1" });
        }
        self.channels.iter().map(|c| c.finish(self.ts)).collect()
    }
}

impl Channel {
    fn finish(&self, ts: f64) -> Result<SyncMetrics, MetricsError> {
        if !self.z1_finite {
            return Err(MetricsError::NonFinite { what: "z1" });
        }
        if !self.z2_finite {
            return Err(MetricsError::NonFinite { what: "z2" });
        }
        let r = self.rms_z1.rms();
        Ok(SyncMetrics {
            ise: self.ise.ise(ts),
            rms: self.rms_y.rms(),
            nrms_percent: (r != 0.0).then(|| 100.0 * self.rms_y.rms() / r),
            peak_percent: (self.peak_z1 != 0.0).then(|| 100.0 * self.peak_y / self.peak_z1),
            delay_s: self.delay.delay(ts),
        })
    }
}

/// The lags of [`DEFAULT_SYNC_MAX_LAG_S`] at `ts` (0 for a bad `ts`).
fn default_lags(ts: f64) -> usize {
    lags_of(DEFAULT_SYNC_MAX_LAG_S, ts).unwrap_or(0)
}

/// `floor(max_lag / ts)` with a little slack, so that `max_lag = m ts` admits lag `m`
/// despite rounding; `None` for `ts` or `max_lag` not finite and positive.
pub(super) fn lags_of(max_lag: f64, ts: f64) -> Option<usize> {
    if !(ts.is_finite() && ts > 0.0 && max_lag.is_finite() && max_lag > 0.0) {
        return None;
    }
    let l = ((max_lag / ts) * (1.0 + 1e-12)).floor();
    Some(if l >= usize::MAX as f64 {
        usize::MAX
    } else {
        l as usize
    })
}

/// [`SyncMetrics`] of one channel from slices (the accumulator fed with them), searching
/// `m` lags at most; `m` capped at `len - 1` so that the window is that of the slice.
pub(super) fn channel_of_slices(
    z1: &[f64],
    z2: &[f64],
    ts: f64,
) -> Result<SyncMetrics, MetricsError> {
    let m = default_lags(ts).min(z1.len().saturating_sub(1));
    let mut acc = SyncAccumulator::with_lags(ts, 1, m);
    for (a, b) in z1.iter().zip(z2) {
        acc.push(std::slice::from_ref(a), std::slice::from_ref(b));
    }
    Ok(acc.finish()?.remove(0))
}

//! Synchronization metrics of a DSS test (Sec. IV-B of the paper).
//!
//! All series are uniformly sampled with period `ts` (s): sample `k` is taken at
//! `t_k = k ts`, `k = 0..N` (a slice of `N + 1` samples spans `N ts` seconds).
//!
//! | quantity | definition |
//! |---|---|
//! | [`ise`] | `∫_0^{N ts} y(t)^2 dt` by the trapezoid rule: `ts (y_0^2/2 + y_1^2 + … + y_{N-1}^2 + y_N^2/2)` (units of `y`² · s) |
//! | [`running_ise`] | the same integral up to every `t_k` (cumulative, `out[0] = 0`) |
//! | [`running_ise_channels`] | [`running_ise`] of every channel of a trace (the `ise_y*` columns, Fig. 11) |
//! | [`rms`] | `sqrt(Σ y_k^2 / (N + 1))`, the discrete mean over all samples |
//! | [`nrms_percent`] | `100 rms(err) / rms(reference)` |
//! | [`normalised_peak_percent`] | `100 max_k |err_k| / max_k |reference_k|` |
//! | [`sync_delay`] | lag of `z2` behind `z1` (s) at the maximum of the normalised cross-correlation, refined to sub-sample accuracy |
//! | [`learning_time`] | first `t_k` from which the RMS of `‖e‖` (running from 0, or over a trailing window) stays below a fraction of that of a reference run `‖r‖` |
//!
//! The trapezoid rule on `f = y^2` has error `-(T ts^2 / 12) f''(ξ)` for some `ξ` in
//! `[0, T]`; it is exact up to rounding for `y` a sine sampled over whole periods with more
//! than two samples per period (the sampled `cos(2ωt)` sums to zero).
//!
//! Sign convention of the substructuring error (eq. 1): `y = z1 - z2`, with `z1` the
//! numerical substructure output and `z2` the physical one; `z1` is the reference of the
//! normalised metrics in [`sync_metrics`]. A positive delay means `z2` lags `z1`.

mod running;

pub use running::{DelayCorrelator, IseAccumulator, RmsAccumulator, SyncAccumulator};

/// Default half-width (s) of the lag window searched by [`sync_metrics`].
pub const DEFAULT_SYNC_MAX_LAG_S: f64 = 0.1;

/// Failure of a metric. Messages name the quantity and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A series that must have samples has none.
    #[error("{what} is empty")]
    Empty {
        /// The series.
        what: &'static str,
    },
    /// Two series (or a series and an output buffer) differ in length.
    #[error("{what}: lengths differ ({a} vs {b})")]
    LengthMismatch {
        /// The pair of quantities.
        what: &'static str,
        /// First length.
        a: usize,
        /// Second length.
        b: usize,
    },
    /// The normalising reference has zero RMS or zero peak, so the ratio is undefined.
    #[error("{what} of the reference is zero: normalised metric undefined")]
    ZeroReference {
        /// "RMS" or "peak".
        what: &'static str,
    },
    /// A series or the sample period is not finite.
    #[error("{what} is not finite")]
    NonFinite {
        /// The quantity.
        what: &'static str,
    },
    /// The sample period is not finite and positive.
    #[error("sample period must be finite and > 0, got {0}")]
    BadSamplePeriod(f64),
}

/// Integral squared error `∫ y^2 dt` over `[0, (len - 1) ts]` by the trapezoid rule.
///
/// Returns 0 for fewer than two samples (an empty interval). Non-finite samples or `ts`
/// propagate into the result.
pub fn ise(y: &[f64], ts: f64) -> f64 {
    match y {
        [] | [_] => 0.0,
        [first, inner @ .., last] => {
            let ends = 0.5 * (first * first + last * last);
            let mid: f64 = inner.iter().map(|v| v * v).sum();
            ts * (ends + mid)
        }
    }
}

/// Cumulative [`ise`]: `out[k] = ∫_0^{t_k} y^2 dt` (trapezoid rule), `out[0] = 0`.
///
/// Allocation-free; `out[len - 1]` equals `ise(y, ts)` up to summation order.
///
/// # Errors
/// [`MetricsError::LengthMismatch`] if `out.len() != y.len()`.
pub fn running_ise(y: &[f64], ts: f64, out: &mut [f64]) -> Result<(), MetricsError> {
    if out.len() != y.len() {
        return Err(MetricsError::LengthMismatch {
            what: "running_ise: y and out",
            a: y.len(),
            b: out.len(),
        });
    }
    fill_running_ise(y, ts, out);
    Ok(())
}

/// The trapezoid sums of [`running_ise`] into `out` (`out.len() == y.len()`).
fn fill_running_ise(y: &[f64], ts: f64, out: &mut [f64]) {
    let mut acc = 0.0;
    let mut prev_sq = 0.0;
    for (k, (o, v)) in out.iter_mut().zip(y).enumerate() {
        let sq = v * v;
        if k > 0 {
            acc += 0.5 * ts * (prev_sq + sq);
        }
        *o = acc;
        prev_sq = sq;
    }
}

/// [`running_ise`] of every channel: `out[i][k] = ∫_0^{t_k} y_i^2 dt`.
///
/// The one place the running ISE of a run is computed: the `ise_y*` columns of
/// `timeseries-<controller>.csv` and the running-ISE figure (Fig. 11) both use it.
/// Allocates one vector per channel (an offline metric, not for the per-sample loop).
pub fn running_ise_channels(channels: &[Vec<f64>], ts: f64) -> Vec<Vec<f64>> {
    channels
        .iter()
        .map(|y| {
            let mut out = vec![0.0; y.len()];
            fill_running_ise(y, ts, &mut out);
            out
        })
        .collect()
}

/// Learning time of a run `e` against a reference run `r` (both one vector per channel,
/// sampled at `ts`): with the mean squares of `‖e‖` and `‖r‖` up to sample `k`, either over
/// the trailing window of `w = round(window / ts)` samples (`Some(window)`,
/// `m[k] = Σ_{j=k-w+1..=k} ‖e_j‖² / w`, defined from the first full window `k ≥ w - 1`) or
/// running from the start (`None`, `m[k] = Σ_{j=0..=k} ‖e_j‖² / (k + 1)`), the first
/// `t_k = k ts` such that `m_e[j] < fraction² m_r[j]` for every `j ≥ k`: the RMS of `‖e‖` is
/// below `fraction` times that of `‖r‖` from `t_k` to the end. `None` when the last sample
/// fails.
///
/// # Errors
/// [`MetricsError::LengthMismatch`] for channel counts or lengths that differ,
/// [`MetricsError::Empty`] for fewer samples than one window (or none),
/// [`MetricsError::NonFinite`] for non-finite samples, `window` or `fraction`,
/// [`MetricsError::BadSamplePeriod`].
pub fn learning_time(
    e: &[Vec<f64>],
    r: &[Vec<f64>],
    ts: f64,
    window: Option<f64>,
    fraction: f64,
) -> Result<Option<f64>, MetricsError> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(MetricsError::BadSamplePeriod(ts));
    }
    if !(window.is_none_or(|w| w.is_finite() && w > 0.0) && fraction.is_finite()) {
        return Err(MetricsError::NonFinite {
            what: "learning-time window or fraction",
        });
    }
    if e.len() != r.len() {
        return Err(MetricsError::LengthMismatch {
            what: "learning time: channels of the run and the reference",
            a: e.len(),
            b: r.len(),
        });
    }
    let n = r.first().map_or(0, Vec::len);
    for c in e.iter().chain(r) {
        if c.len() != n {
            return Err(MetricsError::LengthMismatch {
                what: "learning time: samples of the run and the reference",
                a: c.len(),
                b: n,
            });
        }
        if c.iter().any(|v| !v.is_finite()) {
            return Err(MetricsError::NonFinite {
                what: "learning-time series",
            });
        }
    }
    // w = n: the running mean square (nothing leaves the sum)
    let w = window.map_or(n, |w| ((w / ts).round() as usize).max(1));
    let first = if window.is_some() { w - 1 } else { 0 };
    if n == 0 || n <= first {
        return Err(MetricsError::Empty {
            what: "learning time: a full window",
        });
    }
    let sq = |ch: &[Vec<f64>], k: usize| ch.iter().map(|c| c[k] * c[k]).sum::<f64>();
    let (mut se, mut sr) = (0.0, 0.0);
    let mut ok_from = None;
    let f2 = fraction * fraction;
    for k in 0..n {
        if k >= w && k % w == 0 {
            // re-sum the window (k - w, k - 1] now and then to drop accumulated rounding
            se = (k - w + 1..k).map(|j| sq(e, j)).sum();
            sr = (k - w + 1..k).map(|j| sq(r, j)).sum();
        } else if k >= w {
            se -= sq(e, k - w);
            sr -= sq(r, k - w);
        }
        se += sq(e, k);
        sr += sq(r, k);
        if k >= first {
            if se < f2 * sr {
                ok_from.get_or_insert(k);
            } else {
                ok_from = None;
            }
        }
    }
    Ok(ok_from.map(|k| k as f64 * ts))
}

/// Root mean square over all samples, `sqrt(Σ y_k^2 / len)`; 0 for an empty slice.
///
/// Computed as `scale sqrt(ssq / len)` with LAPACK's scaled sum of squares
/// ([`RmsAccumulator`], `scale` the largest `|y_k|` so far), so it neither overflows nor
/// underflows for finite data. NaN samples propagate.
pub fn rms(y: &[f64]) -> f64 {
    let mut acc = RmsAccumulator::default();
    for &v in y {
        acc.push(v);
    }
    acc.rms()
}

fn check_pair(err: &[f64], reference: &[f64], what: &'static str) -> Result<(), MetricsError> {
    if reference.is_empty() {
        return Err(MetricsError::Empty { what: "reference" });
    }
    if err.len() != reference.len() {
        return Err(MetricsError::LengthMismatch {
            what,
            a: err.len(),
            b: reference.len(),
        });
    }
    if err.iter().any(|v| !v.is_finite()) {
        return Err(MetricsError::NonFinite {
            what: "error series",
        });
    }
    if reference.iter().any(|v| !v.is_finite()) {
        return Err(MetricsError::NonFinite {
            what: "reference series",
        });
    }
    Ok(())
}

/// Normalised RMS error in percent, `100 rms(err) / rms(reference)`.
///
/// # Errors
/// Empty or differently sized series, non-finite samples, or a reference with zero RMS
/// ([`MetricsError::ZeroReference`]; never returns NaN or infinity).
pub fn nrms_percent(err: &[f64], reference: &[f64]) -> Result<f64, MetricsError> {
    check_pair(err, reference, "nrms_percent: err and reference")?;
    let r = rms(reference);
    if r == 0.0 {
        return Err(MetricsError::ZeroReference { what: "RMS" });
    }
    Ok(100.0 * rms(err) / r)
}

/// Normalised peak error in percent, `100 max|err| / max|reference|`.
///
/// # Errors
/// As [`nrms_percent`], with [`MetricsError::ZeroReference`] for an all-zero reference.
pub fn normalised_peak_percent(err: &[f64], reference: &[f64]) -> Result<f64, MetricsError> {
    check_pair(err, reference, "normalised_peak_percent: err and reference")?;
    let peak = |s: &[f64]| s.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let r = peak(reference);
    if r == 0.0 {
        return Err(MetricsError::ZeroReference { what: "peak" });
    }
    Ok(100.0 * peak(err) / r)
}

/// Delay (s) of `z2` behind `z1`, positive when `z2` lags (`z2(t) ≈ z1(t - delay)`).
///
/// For every integer lag `l` with `|l| ts <= max_lag` (and `|l| < len`) the normalised
/// cross-correlation over the overlap
/// `ρ(l) = Σ_k z1[k] z2[k+l] / sqrt(Σ_k z1[k]^2 · Σ_k z2[k+l]^2)` is formed (normalising by
/// the overlap energies removes the bias of the shrinking overlap). The largest `ρ` (signed:
/// the outputs are meant to be in phase) is refined by the parabola through the three
/// neighbouring lags, `δ = (ρ_- - ρ_+) / (2 (ρ_- - 2 ρ_0 + ρ_+))`, and
/// `delay = (l_max + δ) ts`. Cost `O(len · max_lag / ts)`; allocates `O(max_lag / ts)`
/// workspace: it is the [`DelayCorrelator`] fed with the slices.
///
/// Returns `None` when the delay cannot be located: lengths differ, fewer than 3 samples,
/// `ts` or `max_lag` not finite and positive, non-finite samples, a series without energy
/// on every overlap, fewer than three lags in the window, or the maximum on the edge of the
/// window (the true delay may lie outside). For periodic signals choose `max_lag` below
/// half the period, or the nearest correlation peak is ambiguous.
pub fn sync_delay(z1: &[f64], z2: &[f64], ts: f64, max_lag: f64) -> Option<f64> {
    let n = z1.len();
    if n != z2.len() || n < 3 || !(ts.is_finite() && ts > 0.0) {
        return None;
    }
    if !(max_lag.is_finite() && max_lag > 0.0) {
        return None;
    }
    if z1.iter().chain(z2).any(|v| !v.is_finite()) {
        return None;
    }
    let max_l = running::lags_of(max_lag, ts)?.min(n - 1);
    if max_l == 0 {
        return None;
    }
    let mut corr = DelayCorrelator::new(max_l);
    for (&a, &b) in z1.iter().zip(z2) {
        corr.push(a, b);
    }
    corr.delay(ts)
}

/// Synchronization metrics of one channel, `y = z1 - z2` (eq. 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyncMetrics {
    /// Integral squared error `∫ y^2 dt` (trapezoid), units of `y`² · s.
    pub ise: f64,
    /// RMS of `y` (units of `y`).
    pub rms: f64,
    /// `100 rms(y) / rms(z1)`; `None` when `z1` has zero RMS.
    pub nrms_percent: Option<f64>,
    /// `100 max|y| / max|z1|`; `None` when `z1` is identically zero.
    pub peak_percent: Option<f64>,
    /// Delay of `z2` behind `z1` (s) from [`sync_delay`] with window
    /// [`DEFAULT_SYNC_MAX_LAG_S`]; `None` when it cannot be located.
    pub delay_s: Option<f64>,
}

/// Computes [`SyncMetrics`] of one channel with `y = z1 - z2` and `z1` as the reference.
///
/// # Errors
/// [`MetricsError::BadSamplePeriod`] for `ts` not finite and positive,
/// [`MetricsError::Empty`], [`MetricsError::LengthMismatch`] or
/// [`MetricsError::NonFinite`] for unusable series. A zero reference is not an error:
/// the normalised fields are then `None`.
pub fn sync_metrics(z1: &[f64], z2: &[f64], ts: f64) -> Result<SyncMetrics, MetricsError> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(MetricsError::BadSamplePeriod(ts));
    }
    if z1.is_empty() {
        return Err(MetricsError::Empty { what: "z1" });
    }
    if z1.len() != z2.len() {
        return Err(MetricsError::LengthMismatch {
            what: "sync_metrics: z1 and z2",
            a: z1.len(),
            b: z2.len(),
        });
    }
    if z1.iter().any(|v| !v.is_finite()) {
        return Err(MetricsError::NonFinite { what: "z1" });
    }
    if z2.iter().any(|v| !v.is_finite()) {
        return Err(MetricsError::NonFinite { what: "z2" });
    }
    running::channel_of_slices(z1, z2, ts)
}

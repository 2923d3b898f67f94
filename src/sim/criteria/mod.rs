//! The evaluation criteria J1-J9 of the virtual RTHS benchmark (Silva, Gomez, Maghareh,
//! Dyke, Spencer, "Benchmark control problem for real-time hybrid simulation", MSSP 135
//! (2020) 106381; restated in `data/vrths/README.md`).
//!
//! Series, all sampled at `t_k = k ts`, `k = 0..N` (`N` samples, every sample counts):
//! `x_m` the measured displacement of the transfer system (m), `y_n1..y_n3` the numerical
//! substructure's floor displacements (`y_n1` the interface floor, the transfer system's
//! target), `x_r1..x_r3` the reference structure's response to the same ground motion.
//! `σ(v)` is the sample standard deviation, mean removed, with `N - 1`:
//! `σ(v)² = Σ (v_k - v̄)² / (N - 1)`.
//!
//! | criterion | definition | unit |
//! |---|---|---|
//! | J1 | `j* ts`, `j*` the shift `j = 0..=49` that maximizes the correlation coefficient `ρ_j` of `x_m[k + j]` with `y_n1[k]` over the overlap `k = 0..N-j` | ms |
//! | J2 | `100 σ(x_m - y_n1) / σ(y_n1)` (tracking) | % |
//! | J3 | `100 max|x_m - y_n1| / max|y_n1|` (tracking peak) | % |
//! | J4 | `100 σ(x_m - x_r1) / σ(x_r1)` (floor 1 against the reference) | % |
//! | J5 | `100 max|x_m - x_r1| / max|x_r1|` | % |
//! | J6, J7 | the J4 measure of floors 2, 3: `100 σ(y_n2 - x_r2) / σ(x_r2)`, ... | % |
//! | J8, J9 | the J5 measure of floors 2, 3: `100 max|y_n2 - x_r2| / max|x_r2|`, ... | % |
//!
//! `ρ_j = Σ (a_k - ā)(b_k - b̄) / sqrt(Σ (a_k - ā)² Σ (b_k - b̄)²)` with `a_k = x_m[k + j]`,
//! `b_k = y_n1[k]`, `k = 0..N-j` (the means over the overlap). On ties the smallest shift
//! wins; a shift whose overlap has a constant `a` or `b` has no `ρ_j` and is skipped. Series
//! shorter than 51 samples search the shifts `0..=N-2` (at least two overlapping samples);
//! from 51 samples on this is the benchmark's range. The published values are rounded, J1 to
//! 0.1 ms and J2-J9 to 0.01 ([`Criteria::rounded`]; half away from zero).
//!
//! Structures with one or two floors have no J6-J9 or no J7, J9 (`None`); more than three
//! floors are refused (the benchmark defines nine criteria).
//!
//! Two implementations that agree to about 1e-15 relative (tested to 1e-12):
//! [`Criteria::from_series`] on slices (corrected two-pass sums, per shift for J1; O(50 N)
//! time) and the streaming [`CriteriaAccumulator`] (one pass, O(50 + floors) memory, no
//! allocation per sample). Both use compensated (TwoSum) sums. A standard deviation is zero
//! exactly when the series is constant (all samples equal): J1 with a constant `x_m` or
//! `y_n1`, and a ratio with a constant reference (an all-zero one included), are refused with
//! the criterion named.

mod accumulator;
mod sums;

pub use accumulator::CriteriaAccumulator;

use sums::{Sum, two_pass};

/// The largest shift (samples) J1 searches.
pub const J1_MAX_SHIFT: usize = 49;

/// Floors with criteria (J4/J5 floor 1, J6/J8 floor 2, J7/J9 floor 3).
pub const MAX_FLOORS: usize = 3;

/// The fewest samples the criteria accept (a sample standard deviation needs two).
pub const MIN_SAMPLES: usize = 2;

/// The criteria's column names, in the order of [`Criteria::values`].
pub const COLUMNS: [&str; 9] = ["j1_ms", "j2", "j3", "j4", "j5", "j6", "j7", "j8", "j9"];

pub(crate) const Y_N: [&str; MAX_FLOORS] = ["y_n1", "y_n2", "y_n3"];
pub(crate) const X_R: [&str; MAX_FLOORS] = ["x_r1", "x_r2", "x_r3"];
/// The σ criterion of floor `i`: J4, J6, J7; the peak criterion: J5, J8, J9.
pub(crate) const SIGMA_J: [&str; MAX_FLOORS] = ["J4", "J6", "J7"];
pub(crate) const PEAK_J: [&str; MAX_FLOORS] = ["J5", "J8", "J9"];

/// The benchmark's criteria of one run (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// The shift `j*` of J1 (samples).
    pub j1_shift: usize,
    /// J1 = `j* ts` (ms).
    pub j1_ms: f64,
    /// J2: σ of the tracking error, % of σ(y_n1).
    pub j2: f64,
    /// J3: peak tracking error, % of max|y_n1|.
    pub j3: f64,
    /// J4: σ of `x_m - x_r1`, % of σ(x_r1).
    pub j4: f64,
    /// J5: peak of `x_m - x_r1`, % of max|x_r1|.
    pub j5: f64,
    /// J6: σ of `y_n2 - x_r2`, % of σ(x_r2) (`None` with one floor).
    pub j6: Option<f64>,
    /// J7: σ of `y_n3 - x_r3`, % of σ(x_r3) (`None` with fewer than three floors).
    pub j7: Option<f64>,
    /// J8: peak of `y_n2 - x_r2`, % of max|x_r2| (`None` with one floor).
    pub j8: Option<f64>,
    /// J9: peak of `y_n3 - x_r3`, % of max|x_r3| (`None` with fewer than three floors).
    pub j9: Option<f64>,
}

/// Why the criteria cannot be computed. Messages name the criterion or series.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CriteriaError {
    /// The sample period is not finite and positive.
    #[error("criteria: sample period must be finite and > 0, got {0}")]
    BadSamplePeriod(f64),
    /// No floors, or more than [`MAX_FLOORS`].
    #[error("criteria: need 1 to 3 floors, got {got}")]
    FloorCount {
        /// The number of floors given.
        got: usize,
    },
    /// `y_n` and `x_r` have different numbers of floors.
    #[error("criteria: y_n has {y_n} floors, x_r has {x_r}")]
    FloorMismatch {
        /// Floors of `y_n`.
        y_n: usize,
        /// Floors of `x_r`.
        x_r: usize,
    },
    /// A series (or, for the accumulator, a sample's floor slice) has the wrong length.
    #[error("criteria: {series} has length {got}, expected {expected}")]
    LengthMismatch {
        /// The series (`y_n2`, `x_r1`, ...; `y_n` or `x_r` for a sample's floor slice).
        series: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// Fewer than [`MIN_SAMPLES`] samples.
    #[error("criteria: need at least {needed} samples, got {got}")]
    TooFewSamples {
        /// Samples given.
        got: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A sample is NaN or infinite.
    #[error("criteria: {series}[{index}] is not finite")]
    NonFinite {
        /// The series.
        series: &'static str,
        /// Index of the first offending sample.
        index: usize,
    },
    /// The series a criterion divides by (or J1 correlates) is constant, so the criterion
    /// is undefined. A constant reference also fails the peak criterion after it (an
    /// all-zero reference is constant), which is therefore never reported.
    #[error(
        "{criterion}: {series} has zero standard deviation (constant), the criterion is undefined"
    )]
    ZeroVariance {
        /// `J1`, `J2`, `J4`, `J6` or `J7`.
        criterion: &'static str,
        /// The constant series.
        series: &'static str,
    },
    /// The criterion overflowed (the series are too large to square).
    #[error("{criterion}: the value is not finite (overflow)")]
    NonFiniteResult {
        /// The criterion.
        criterion: &'static str,
    },
}

/// Rounds half away from zero to a multiple of `1 / per_unit`.
fn round_to(x: f64, per_unit: f64) -> f64 {
    (x * per_unit).round() / per_unit
}

impl Criteria {
    /// The criteria of a run, rounded as published ([`rounded`](Self::rounded)).
    ///
    /// `ts` (s); `x_m` measured displacement; `y_n[i]`, `x_r[i]` floor `i + 1` of the
    /// numerical substructure and the reference (`y_n[0]` is the interface floor). All
    /// series have the same length.
    ///
    /// # Errors
    /// [`CriteriaError`]: a bad `ts`, 0 or more than 3 floors, floors or lengths that do
    /// not match, fewer than 2 samples, a non-finite sample, a constant `x_m` or reference
    /// (J1, J2, J4, J6, J7), an overflow; checked in that order, the criteria in order
    /// J1..J9.
    pub fn from_series(
        ts: f64,
        x_m: &[f64],
        y_n: &[&[f64]],
        x_r: &[&[f64]],
    ) -> Result<Self, CriteriaError> {
        Ok(Self::from_series_exact(ts, x_m, y_n, x_r)?.rounded())
    }

    /// [`from_series`](Self::from_series) without the rounding.
    ///
    /// # Errors
    /// As [`from_series`](Self::from_series).
    pub fn from_series_exact(
        ts: f64,
        x_m: &[f64],
        y_n: &[&[f64]],
        x_r: &[&[f64]],
    ) -> Result<Self, CriteriaError> {
        check_ts(ts)?;
        let floors = check_floors(y_n.len(), x_r.len())?;
        let n = x_m.len();
        for (names, series) in [(&Y_N, y_n), (&X_R, x_r)] {
            for (name, s) in names.iter().zip(series) {
                if s.len() != n {
                    return Err(CriteriaError::LengthMismatch {
                        series: name,
                        expected: n,
                        got: s.len(),
                    });
                }
            }
        }
        if n < MIN_SAMPLES {
            return Err(CriteriaError::TooFewSamples {
                got: n,
                needed: MIN_SAMPLES,
            });
        }
        let all = std::iter::once(("x_m", x_m))
            .chain(Y_N.iter().copied().zip(y_n.iter().copied()))
            .chain(X_R.iter().copied().zip(x_r.iter().copied()));
        for (name, s) in all {
            if let Some(index) = s.iter().position(|v| !v.is_finite()) {
                return Err(CriteriaError::NonFinite {
                    series: name,
                    index,
                });
            }
        }
        let y1 = y_n[0];
        let j1_shift = j1_shift_of(x_m, y1)?;
        let j2 = sigma_ratio("J2", "y_n1", |k| x_m[k] - y1[k], y1)?;
        let j3 = peak_ratio("J3", |k| x_m[k] - y1[k], y1)?;
        let mut sigma = [None; MAX_FLOORS];
        let mut peak = [None; MAX_FLOORS];
        for i in 0..floors {
            let (y, r) = (if i == 0 { x_m } else { y_n[i] }, x_r[i]);
            sigma[i] = Some(sigma_ratio(SIGMA_J[i], X_R[i], |k| y[k] - r[k], r)?);
            peak[i] = Some(peak_ratio(PEAK_J[i], |k| y[k] - r[k], r)?);
        }
        let [j4, j6, j7] = sigma;
        let [j5, j8, j9] = peak;
        Ok(Self {
            j1_shift,
            j1_ms: j1_shift as f64 * ts * 1e3,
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

    /// Rounded as published: J1 to 0.1 ms, J2-J9 to 0.01 (half away from zero).
    pub fn rounded(&self) -> Self {
        let r = |x: f64| round_to(x, 100.0);
        Self {
            j1_shift: self.j1_shift,
            j1_ms: round_to(self.j1_ms, 10.0),
            j2: r(self.j2),
            j3: r(self.j3),
            j4: r(self.j4),
            j5: r(self.j5),
            j6: self.j6.map(r),
            j7: self.j7.map(r),
            j8: self.j8.map(r),
            j9: self.j9.map(r),
        }
    }

    /// `[J1 (ms), J2, ..., J9]` in the order of [`COLUMNS`] (`None`: no such floor).
    pub fn values(&self) -> [Option<f64>; 9] {
        [
            Some(self.j1_ms),
            Some(self.j2),
            Some(self.j3),
            Some(self.j4),
            Some(self.j5),
            self.j6,
            self.j7,
            self.j8,
            self.j9,
        ]
    }
}

pub(crate) fn check_ts(ts: f64) -> Result<(), CriteriaError> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(CriteriaError::BadSamplePeriod(ts))
    }
}

pub(crate) fn check_floors(y_n: usize, x_r: usize) -> Result<usize, CriteriaError> {
    if y_n != x_r {
        return Err(CriteriaError::FloorMismatch { y_n, x_r });
    }
    if y_n == 0 || y_n > MAX_FLOORS {
        return Err(CriteriaError::FloorCount { got: y_n });
    }
    Ok(y_n)
}

/// The largest shift J1 searches for `n` samples: `min(49, n - 2)` (`n >= 2`).
pub(crate) fn max_shift(n: usize) -> usize {
    J1_MAX_SHIFT.min(n - 2)
}

/// J1's shift from per-shift correlation coefficients `rho(j)` (`None`: a constant
/// overlap): the first maximum. Every shift is undefined only when `x_m` or `y_n1` is
/// constant on the whole run (`constant` says which: `(x_m, y_n1)`); a non-finite `ρ_j`
/// (overflow) is an error.
pub(crate) fn best_shift(
    n: usize,
    constant: (bool, bool),
    mut rho: impl FnMut(usize) -> Option<f64>,
) -> Result<usize, CriteriaError> {
    let mut best: Option<(usize, f64)> = None;
    for j in 0..=max_shift(n) {
        match (rho(j), best) {
            (None, _) => {}
            (Some(r), _) if !r.is_finite() => {
                return Err(CriteriaError::NonFiniteResult { criterion: "J1" });
            }
            (Some(r), Some((_, b))) if r <= b => {}
            (Some(r), _) => best = Some((j, r)),
        }
    }
    match (best, constant) {
        (Some((j, _)), _) => Ok(j),
        (None, (true, _)) => Err(CriteriaError::ZeroVariance {
            criterion: "J1",
            series: "x_m",
        }),
        (None, (false, true)) => Err(CriteriaError::ZeroVariance {
            criterion: "J1",
            series: "y_n1",
        }),
        // both vary, yet no overlap has a positive variance: underflow of the squares
        (None, (false, false)) => Err(CriteriaError::NonFiniteResult { criterion: "J1" }),
    }
}

/// J1 on slices: `ρ_j` by corrected two-pass sums over each overlap.
fn j1_shift_of(x_m: &[f64], y1: &[f64]) -> Result<usize, CriteriaError> {
    let n = x_m.len();
    let constant = |s: &[f64]| s.iter().all(|&v| v == s[0]);
    best_shift(n, (constant(x_m), constant(y1)), |j| {
        let (a, b) = (&x_m[j..], &y1[..n - j]);
        if constant(a) || constant(b) {
            return None;
        }
        let m = a.len();
        let (ma, _) = two_pass(m, |k| a[k]);
        let (mb, _) = two_pass(m, |k| b[k]);
        let (mut sa, mut sb, mut saa, mut sbb, mut sab) = (
            Sum::default(),
            Sum::default(),
            Sum::default(),
            Sum::default(),
            Sum::default(),
        );
        for (&ak, &bk) in a.iter().zip(b) {
            let (da, db) = (ak - ma, bk - mb);
            sa.add(da);
            sb.add(db);
            saa.add(da * da);
            sbb.add(db * db);
            sab.add(da * db);
        }
        let (sa, sb, mf) = (sa.value(), sb.value(), m as f64);
        correlation(
            sab.value() - sa * sb / mf,
            saa.value() - sa * sa / mf,
            sbb.value() - sb * sb / mf,
        )
    })
}

/// `cov / sqrt(va vb)` from centered sums: `None` if a variance is zero (or below, by
/// rounding), NaN if one is not finite (overflow).
pub(crate) fn correlation(cov: f64, va: f64, vb: f64) -> Option<f64> {
    if va <= 0.0 || vb <= 0.0 {
        None
    } else {
        Some(cov / (va.sqrt() * vb.sqrt()))
    }
}

/// `100 sqrt(ce / cr)` from `(N - 1)` times the variances of the error and the reference.
pub(crate) fn sigma_percent(
    criterion: &'static str,
    series: &'static str,
    reference_constant: bool,
    ce: f64,
    cr: f64,
) -> Result<f64, CriteriaError> {
    if reference_constant || cr <= 0.0 {
        return Err(CriteriaError::ZeroVariance { criterion, series });
    }
    finite_result(criterion, 100.0 * (ce / cr).sqrt())
}

/// `100 pe / pr` from the peaks of the error and the reference (`pr > 0`: the reference
/// is not constant, [`sigma_percent`] has checked it).
pub(crate) fn peak_percent(
    criterion: &'static str,
    pe: f64,
    pr: f64,
) -> Result<f64, CriteriaError> {
    finite_result(criterion, 100.0 * pe / pr)
}

fn finite_result(criterion: &'static str, v: f64) -> Result<f64, CriteriaError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CriteriaError::NonFiniteResult { criterion })
    }
}

fn sigma_ratio(
    criterion: &'static str,
    series: &'static str,
    err: impl Fn(usize) -> f64,
    reference: &[f64],
) -> Result<f64, CriteriaError> {
    let n = reference.len();
    let constant = reference.iter().all(|&v| v == reference[0]);
    let (_, ce) = two_pass(n, err);
    let (_, cr) = two_pass(n, |k| reference[k]);
    sigma_percent(criterion, series, constant, ce, cr)
}

fn peak_ratio(
    criterion: &'static str,
    err: impl Fn(usize) -> f64,
    reference: &[f64],
) -> Result<f64, CriteriaError> {
    let pe = (0..reference.len()).fold(0.0_f64, |m, k| m.max(err(k).abs()));
    let pr = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    peak_percent(criterion, pe, pr)
}

//! Sampled-data equivalents of continuous quadratic costs and white-noise covariances, by
//! Van Loan's block-exponential method (C. F. Van Loan, "Computing integrals involving the
//! matrix exponential", IEEE TAC 23(3), 1978; also Franklin, Powell, Workman, *Digital
//! Control of Dynamic Systems*, 3rd ed., Sec. 9.4.4).
//!
//! - [`sampled_cost`]: for `x' = A x + B u` with `u` held over each sample (ZOH), the
//!   continuous cost `∫ (xᵀ Q x + uᵀ R u) dt` over one sample `[0, ts]` equals exactly
//!   `[x_k; u_k]ᵀ [[Q_d, N], [Nᵀ, R_d]] [x_k; u_k]` with
//!   `W = ∫_0^ts e^(Âᵀ t) blockdiag(Q, R) e^(Â t) dt`, `Â = [[A, B], [0, 0]]`.
//! - [`sampled_noise`]: white noise `w` of intensity `Qn` through `G` (`x' = A x + G w`)
//!   gives the discrete process-noise covariance `Q_w = ∫_0^ts e^(A t) G Qn Gᵀ e^(Aᵀ t) dt`.
//!
//! Both come from one exponential of a block-triangular matrix: with
//! `M = [[-Fᵀ, S], [0, F]] ts`, `e^M = [[·, E12], [0, E22]]`, `E22 = e^(F ts)` and
//! `E22ᵀ E12 = ∫_0^ts e^(Fᵀ t) S e^(F t) dt`. The results are symmetrized (their
//! antisymmetric part is rounding). As `ts -> 0`: `Q_d ≈ ts Q`, `N ≈ (ts²/2) Q B`,
//! `R_d ≈ ts R`, `Q_w ≈ ts G Qn Gᵀ`.

use nalgebra::DMatrix;

use super::LtiError;
use super::error::{check_finite, check_square};

/// The sampled cost weights `(Q_d, N, R_d)` of [`sampled_cost`].
pub type SampledCost = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// The sampled cost weights `(Q_d, N, R_d)` of `∫ (xᵀ Q x + uᵀ R u) dt` over one ZOH sample
/// of `x' = A x + B u` (module docs).
///
/// # Errors
/// [`LtiError::BadSamplePeriod`], [`LtiError::NotSquare`], [`LtiError::Dimension`] or
/// [`LtiError::NonFinite`] for bad arguments or an overflowing exponential.
pub fn sampled_cost(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    ts: f64,
) -> Result<SampledCost, LtiError> {
    check_square("A", a)?;
    let (n, m) = (a.nrows(), b.ncols());
    check_shape("B", b, n, m)?;
    check_shape("Q", q, n, n)?;
    check_shape("R", r, m, m)?;
    let mut f = DMatrix::zeros(n + m, n + m);
    f.view_mut((0, 0), (n, n)).copy_from(a);
    f.view_mut((0, n), (n, m)).copy_from(b);
    let mut s = DMatrix::zeros(n + m, n + m);
    s.view_mut((0, 0), (n, n)).copy_from(q);
    s.view_mut((n, n), (m, m)).copy_from(r);
    let w = gramian_integral(&f, &s, ts)?;
    Ok((
        w.view((0, 0), (n, n)).into_owned(),
        w.view((0, n), (n, m)).into_owned(),
        w.view((n, n), (m, m)).into_owned(),
    ))
}

/// The discrete covariance `Q_w = ∫_0^ts e^(A t) G Qn Gᵀ e^(Aᵀ t) dt` of white noise of
/// intensity `Qn` entering `x' = A x + G w` (module docs).
///
/// # Errors
/// As [`sampled_cost`].
pub fn sampled_noise(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    ts: f64,
) -> Result<DMatrix<f64>, LtiError> {
    check_square("A", a)?;
    let (n, m) = (a.nrows(), g.ncols());
    check_shape("G", g, n, m)?;
    check_shape("Qn", qn, m, m)?;
    // ∫ e^(A t) S e^(Aᵀ t) dt is the integral of the form above with F = Aᵀ
    gramian_integral(&a.transpose(), &(g * qn * g.transpose()), ts)
}

/// `∫_0^ts e^(Fᵀ t) S e^(F t) dt` by one block exponential (module docs), symmetrized.
fn gramian_integral(f: &DMatrix<f64>, s: &DMatrix<f64>, ts: f64) -> Result<DMatrix<f64>, LtiError> {
    if !(ts.is_finite() && ts > 0.0) {
        return Err(LtiError::BadSamplePeriod(ts));
    }
    check_finite("F", f)?;
    check_finite("S", s)?;
    let k = f.nrows();
    let mut m = DMatrix::zeros(2 * k, 2 * k);
    m.view_mut((0, 0), (k, k)).copy_from(&(-f.transpose()));
    m.view_mut((0, k), (k, k)).copy_from(s);
    m.view_mut((k, k), (k, k)).copy_from(f);
    let e = (m * ts).exp();
    check_finite("Van Loan exponential", &e)?;
    let e12 = e.view((0, k), (k, k));
    let e22 = e.view((k, k), (k, k));
    let w = e22.transpose() * e12;
    Ok((&w + w.transpose()) * 0.5)
}

fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LtiError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LtiError::Dimension {
            what,
            expected: format!("{rows} x {cols}"),
            got: format!("{} x {}", m.nrows(), m.ncols()),
        });
    }
    check_finite(what, m)
}

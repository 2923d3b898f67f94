//! Real Schur forms and eigenvalues: nalgebra's real Schur with an iteration limit (and a
//! retry with a looser deflation threshold), the diagonal blocks of a quasi-triangular
//! matrix and the eigenvalues read from them. They serve the Bartels-Stewart solvers
//! (`lyapunov.rs`), the dense helpers (`dense.rs`), the Riccati solvers' checks and the
//! composite law's regressor filter (`nn/composite/filter.rs`).

use nalgebra::{Complex, DMatrix, Schur};

use super::LtiError;
use super::error::{check_finite, check_square};

/// Real Schur decomposition `m = U T Uᵀ` with `U` orthogonal and `T` upper
/// quasi-triangular (1x1 blocks for real eigenvalues, 2x2 blocks for complex pairs).
///
/// The order of the eigenvalues along the diagonal is whatever the QR iteration produced
/// (no reordering). Entries of `T` below the first subdiagonal are exactly zero.
///
/// # Errors
/// [`LtiError::NotSquare`], [`LtiError::NonFinite`], and [`LtiError::NoConvergence`] when
/// the implicit double-shift QR iteration exceeds its iteration limit or does not return a
/// quasi-triangular matrix.
pub fn real_schur(m: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), LtiError> {
    check_square("matrix to reduce to Schur form", m)?;
    check_finite("matrix to reduce to Schur form", m)?;
    let n = m.nrows();
    if n == 0 {
        return Ok((DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)));
    }
    let max_niter = 100 * n.max(10);
    // nalgebra's deflation test with eps = machine epsilon can stall on matrices whose
    // entries span many decades (the 32-state closed loop (12) of the QM rig does); retry
    // with a slightly looser deflation threshold. Callers check the residual of what they
    // solve, so the accuracy of the result is still verified.
    let schur = schur_with_fallback(m, max_niter).ok_or(LtiError::NoConvergence {
        what: "real Schur (implicit double-shift QR)",
        iterations: max_niter,
    })?;
    let (u, mut t) = schur.unpack();
    for j in 0..n {
        for i in (j + 2)..n {
            t[(i, j)] = 0.0;
        }
    }
    // Quasi-triangular: no two consecutive nonzero subdiagonal entries.
    for i in 0..n.saturating_sub(2) {
        if t[(i + 1, i)] != 0.0 && t[(i + 2, i + 1)] != 0.0 {
            return Err(LtiError::NoConvergence {
                what: "real Schur (result not quasi-triangular)",
                iterations: max_niter,
            });
        }
    }
    if !t.iter().all(|v| v.is_finite()) || !u.iter().all(|v| v.is_finite()) {
        return Err(LtiError::NoConvergence {
            what: "real Schur (non-finite result)",
            iterations: max_niter,
        });
    }
    Ok((u, t))
}

/// nalgebra's real Schur with an iteration limit, retried with a looser deflation
/// threshold (8 and 64 machine epsilons) when the strict one stalls.
pub(crate) fn schur_with_fallback(
    m: &DMatrix<f64>,
    max_niter: usize,
) -> Option<Schur<f64, nalgebra::Dyn>> {
    [f64::EPSILON, 8.0 * f64::EPSILON, 64.0 * f64::EPSILON]
        .iter()
        .find_map(|&eps| Schur::try_new(m.clone(), eps, max_niter))
}

/// Diagonal blocks `(start, size)` of an upper quasi-triangular matrix: any nonzero
/// subdiagonal entry makes a 2x2 block.
pub(super) fn schur_blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut blocks = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            blocks.push((i, 2));
            i += 2;
        } else {
            blocks.push((i, 1));
            i += 1;
        }
    }
    blocks
}

/// Eigenvalues of an upper quasi-triangular matrix, read from its diagonal blocks.
pub(crate) fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut out = Vec::with_capacity(t.nrows());
    for (s, p) in schur_blocks(t) {
        if p == 1 {
            out.push(Complex::new(t[(s, s)], 0.0));
        } else {
            let (a, b, c, d) = (t[(s, s)], t[(s, s + 1)], t[(s + 1, s)], t[(s + 1, s + 1)]);
            let half_tr = 0.5 * (a + d);
            let half_diff = 0.5 * (a - d);
            let disc = half_diff * half_diff + b * c;
            if disc >= 0.0 {
                let r = disc.sqrt();
                out.push(Complex::new(half_tr + r, 0.0));
                out.push(Complex::new(half_tr - r, 0.0));
            } else {
                let r = (-disc).sqrt();
                out.push(Complex::new(half_tr, r));
                out.push(Complex::new(half_tr, -r));
            }
        }
    }
    out
}

/// Eigenvalues of a general real square matrix, unordered: Parlett-Reinsch balancing
/// (a diagonal similarity by powers of 2, as LAPACK `dgeev` does by default), then
/// [`real_schur`].
pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LtiError> {
    check_square("matrix whose eigenvalues are wanted", m)?;
    check_finite("matrix whose eigenvalues are wanted", m)?;
    let mut mb = m.clone();
    crate::lti::dense::balance_in_place(&mut mb);
    let (_, t) = real_schur(&mb)?;
    Ok(quasi_triangular_eigenvalues(&t))
}

//! The matrix sign function (Newton iteration with determinant scaling; Roberts 1971/1980,
//! Byers 1987) and the stable invariant subspace it yields, shared by [`super::care`]
//! (Hamiltonian) and [`super::dare`] (Cayley transform of the symplectic pencil).

use nalgebra::DMatrix;

use super::super::LtiError;
use super::common::symmetrized;

/// Iteration limit of the matrix sign function.
pub(super) const SIGN_MAX_ITER: usize = 100;
/// Relative change `‖Z⁺ - Z‖_F / ‖Z⁺‖_F` at which the sign iteration has converged.
const SIGN_TOL: f64 = 1e-13;

/// Why the sign iteration gave no result; the caller diagnoses the cause from the spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum SignFailure {
    /// An iterate was singular or non-finite (an eigenvalue on, or extremely close to, the
    /// imaginary axis, or overflow).
    Breakdown,
    /// The relative change did not fall below the tolerance within [`SIGN_MAX_ITER`]
    /// iterations; `change` is the last relative change.
    NotConverged {
        /// The last relative change `‖Z⁺ - Z‖_F / ‖Z⁺‖_F`.
        change: f64,
    },
}

/// Matrix sign function of `h` with determinant scaling `c = |det Z|^(1/N)`, the Newton
/// iteration `Z ← (Z/c + c Z⁻¹)/2`, `det` from the LU factors in log form. Scaling is
/// dropped once the iteration is in its quadratic phase.
pub(super) fn matrix_sign(h: &DMatrix<f64>) -> Result<DMatrix<f64>, SignFailure> {
    let nn = h.nrows();
    let mut z = h.clone();
    let mut scaling = true;
    let mut prev_change = f64::INFINITY;
    for _ in 0..SIGN_MAX_ITER {
        let lu = z.clone().lu();
        let u = lu.u();
        let mut logdet = 0.0;
        for i in 0..nn {
            let d = u[(i, i)].abs();
            if d == 0.0 || !d.is_finite() {
                return Err(SignFailure::Breakdown);
            }
            logdet += d.ln();
        }
        let zinv = lu.try_inverse().ok_or(SignFailure::Breakdown)?;
        let c = if scaling {
            (logdet / nn as f64).exp()
        } else {
            1.0
        };
        let znew = (&z / c + zinv * c) * 0.5;
        if !znew.iter().all(|v| v.is_finite()) {
            return Err(SignFailure::Breakdown);
        }
        let change = (&znew - &z).norm() / znew.norm();
        z = znew;
        if change <= SIGN_TOL {
            return Ok(z);
        }
        // Quadratic phase reached but rounding keeps the change from dropping further.
        if change <= 1e-9 && change >= 0.5 * prev_change {
            return Ok(z);
        }
        if change < 1e-2 {
            scaling = false;
        }
        prev_change = change;
    }
    Err(SignFailure::NotConverged {
        change: prev_change,
    })
}

/// The stable invariant subspace `null(W + I)` of a `2n x 2n` matrix with `W` its sign,
/// assumed spanned by `[I; X]`: `X` is the least-squares solution of
/// `[W₁₂; W₂₂ + I] X = -[W₁₁ + I; W₂₁]` (QR), symmetrized.
///
/// # Errors
/// [`LtiError::Singular`] when `[W₁₂; W₂₂ + I]` is numerically rank deficient (the stable
/// subspace is not the graph of a matrix).
pub(super) fn stable_graph(w: &DMatrix<f64>, what: &'static str) -> Result<DMatrix<f64>, LtiError> {
    let n = w.nrows() / 2;
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&w.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(w.view((n, n), (n, n)) + DMatrix::<f64>::identity(n, n)));
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(w.view((0, 0), (n, n)) + DMatrix::<f64>::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-w.view((n, 0), (n, n))));
    let qr = lhs.qr();
    let rr = qr.r();
    let dmax = (0..n).map(|i| rr[(i, i)].abs()).fold(0.0, f64::max);
    let dmin = (0..n)
        .map(|i| rr[(i, i)].abs())
        .fold(f64::INFINITY, f64::min);
    let rcond = if dmax > 0.0 { dmin / dmax } else { 0.0 };
    if rcond <= 1e3 * f64::EPSILON {
        return Err(LtiError::Singular { what, rcond });
    }
    let qtb = qr.q().transpose() * rhs;
    let x0 = rr
        .solve_upper_triangular(&qtb)
        .ok_or(LtiError::Singular { what, rcond })?;
    Ok(symmetrized(&x0))
}

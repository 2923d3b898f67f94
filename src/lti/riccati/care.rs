//! The continuous algebraic Riccati equation: [`care`] and [`care_residual`] (method in the
//! parent module's docs).

use nalgebra::DMatrix;

use super::super::LtiError;
use super::super::error::{check_shape, check_square};
use super::super::lyapunov::{eigenvalues, lyap_correction};
use super::common::{
    ArgNames, balanced, checked_problem, format_mode, input_factor, pbh_failing_mode, symmetrized,
    unbalance,
};
use super::sign::{SIGN_MAX_ITER, SignFailure, matrix_sign, stable_graph};

/// Tolerance on the relative CARE residual (see the module docs).
pub const RESIDUAL_TOL: f64 = 1e-10;

/// A mode counts as "on or right of the imaginary axis" when `Re λ ≥ -AXIS_TOL · ‖A‖_F`.
const AXIS_TOL: f64 = 1e-10;
/// Maximum number of Newton-Kleinman refinement steps.
const NEWTON_MAX_STEPS: usize = 10;

/// CARE residual matrix `Aᵀ X + X A - X G X + Q` and its relative size
/// `‖·‖_F / (‖Q‖_F + 2‖A‖_F‖X‖_F + ‖X G X‖_F)`, with `G = B̃ B̃ᵀ` in factored form:
/// `X G X = (X B̃)(X B̃)ᵀ` is then accurate to `ε ‖X B̃‖²` rather than `ε ‖G‖ ‖X‖²`, which
/// matters when `X` is large in directions `B` barely reaches.
fn care_residual_factored(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (DMatrix<f64>, f64) {
    let y = x * bt;
    let xgx = &y * y.transpose();
    let res = symmetrized(&(a.transpose() * x + x * a - &xgx + q));
    let den = q.norm() + 2.0 * a.norm() * x.norm() + xgx.norm();
    let rel = if den == 0.0 { 0.0 } else { res.norm() / den };
    (res, rel)
}

/// Relative residual of the CARE `Aᵀ X + X A - X B R⁻¹ Bᵀ X + Q = 0`:
/// `‖Aᵀ X + X A - X G X + Q‖_F / (‖Q‖_F + 2 ‖A‖_F ‖X‖_F + ‖X G X‖_F)`, `G = B R⁻¹ Bᵀ`.
///
/// # Errors
/// Shape errors as [`care`], and [`LtiError::NotDefinite`] if `R` has no Cholesky factor.
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<f64, LtiError> {
    let n = a.nrows();
    check_square("care: A", a)?;
    check_shape("care: B", b, n, b.ncols())?;
    check_shape("care: Q", q, n, n)?;
    check_shape("care: R", r, b.ncols(), b.ncols())?;
    check_shape("care: X", x, n, n)?;
    let bt = input_factor(b, r, "care: R")?;
    Ok(care_residual_factored(a, &bt, q, x).1)
}

/// Newton-Kleinman refinement of an approximate CARE solution `x` (with `G = B̃ B̃ᵀ`) while
/// the relative residual decreases; returns the final relative residual.
fn newton_refine(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &mut DMatrix<f64>,
) -> f64 {
    let (mut resid, mut res) = care_residual_factored(a, bt, q, x);
    for _ in 0..NEWTON_MAX_STEPS {
        if res.is_nan() || res <= 4.0 * f64::EPSILON {
            break;
        }
        // Defect-correction form of the Newton step: A_kᵀ E + E A_k = -Res(X), X⁺ = X + E.
        // Equivalent to A_kᵀ X⁺ + X⁺ A_k = -(Q + X G X), but E is computed relative to the
        // (small) residual, so rounding is not amplified by ‖G‖ ‖X‖².
        let ak = a - bt * (bt.transpose() * &*x);
        let Ok(e) = lyap_correction(&ak.transpose(), &resid) else {
            break;
        };
        let xn = symmetrized(&(&*x + e));
        let (resid_n, rn) = care_residual_factored(a, bt, q, &xn);
        if rn < res {
            let big_gain = rn < 0.5 * res;
            *x = xn;
            res = rn;
            resid = resid_n;
            if !big_gain {
                break;
            }
        } else {
            break;
        }
    }
    res
}

/// Sign-function solution of the CARE with `G = B̃ B̃ᵀ`, then Newton-Kleinman refinement.
fn care_sign_newton(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let n = a.nrows();
    let g = symmetrized(&(bt * bt.transpose()));
    // Hamiltonian H = [[A, -G], [-Q, -Aᵀ]].
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    // A breakdown or a wrong inertia is blamed on the imaginary axis only when the
    // Hamiltonian has eigenvalues near it relative to its norm (where a perturbation of
    // rounding size can put them on the axis); otherwise the solver failed.
    let axis_or_failure = |what: &'static str| -> LtiError {
        let hn = h.norm();
        match eigenvalues(&h) {
            Ok(eig) => {
                let min_abs_real = eig.iter().map(|l| l.re.abs()).fold(f64::INFINITY, f64::min);
                if min_abs_real <= 1e-8 * hn {
                    LtiError::ImaginaryAxisEigenvalues
                } else {
                    LtiError::SignFunctionFailed {
                        what,
                        min_abs_real,
                        h_norm: hn,
                    }
                }
            }
            Err(e) => e,
        }
    };
    let w = match matrix_sign(&h) {
        Ok(w) => w,
        Err(SignFailure::Breakdown) => return Err(axis_or_failure("broke down")),
        Err(SignFailure::NotConverged { .. }) => {
            // Distinguish a Hamiltonian with (near-)imaginary eigenvalues from plain
            // non-convergence.
            let eig = eigenvalues(&h)?;
            let hn = h.norm();
            if eig.iter().any(|l| l.re.abs() <= 1e-8 * hn) {
                return Err(LtiError::ImaginaryAxisEigenvalues);
            }
            return Err(LtiError::NoConvergence {
                what: "matrix sign function of the Hamiltonian",
                iterations: SIGN_MAX_ITER,
            });
        }
    };
    // sign(H) has trace 0 iff H has n eigenvalues on each side of the axis.
    if w.trace().abs() > 0.5 {
        return Err(axis_or_failure("gave an inconsistent inertia"));
    }
    let mut x = stable_graph(
        &w,
        "basis [W12; W22 + I] of the Hamiltonian's stable subspace",
    )?;

    newton_refine(a, bt, q, &mut x);
    Ok(x)
}

/// Stabilizing solution `X` of the continuous algebraic Riccati equation
/// **`Aᵀ X + X A - X B R⁻¹ Bᵀ X + Q = 0`** (scipy `solve_continuous_are` convention), i.e.
/// the symmetric solution for which `A - B R⁻¹ Bᵀ X` is Hurwitz.
///
/// `A` is n x n, `B` n x m, `Q` n x n symmetric, `R` m x m symmetric positive definite.
/// `(A, B)` needs to be stabilizable only (uncontrollable stable modes are fine). With
/// `Q ≥ 0` the result is `X ≥ 0`. Method: Hamiltonian matrix sign function with Newton-
/// Kleinman refinement (see the module docs).
///
/// # Errors
/// - [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`] for bad input;
/// - [`LtiError::NotSymmetric`] (`Q`, `R`), [`LtiError::NotDefinite`] (`R` not positive
///   definite);
/// - [`LtiError::NotStabilizable`]: an uncontrollable mode with `Re λ ≥ 0`;
/// - [`LtiError::NotDetectable`]: an unobservable mode of `(Q, A)` on the imaginary axis;
/// - [`LtiError::ImaginaryAxisEigenvalues`]: the Hamiltonian has eigenvalues on the axis;
/// - [`LtiError::NoConvergence`], [`LtiError::Singular`]: the sign iteration failed or the
///   stable subspace is not the graph of a matrix;
/// - [`LtiError::Residual`]: relative residual above [`RESIDUAL_TOL`];
/// - [`LtiError::Unstable`]: `A - B R⁻¹ Bᵀ X` is not Hurwitz.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::riccati::care;
/// // Scalar integrator: -x²/r + q = 0  =>  X = sqrt(q r).
/// let one = |v: f64| DMatrix::from_element(1, 1, v);
/// let x = care(&one(0.0), &one(1.0), &one(4.0), &one(9.0)).unwrap();
/// assert!((x[(0, 0)] - 6.0).abs() < 1e-13);
/// ```
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let names = ArgNames {
        a: "care: A",
        b: "care: B",
        q: "care: Q",
        r: "care: R",
    };
    let (bt, q) = checked_problem(&names, a, b, q, r)?;
    if a.nrows() == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }

    // PBH tests in balanced coordinates x = D x̃ (D diagonal, powers of 2): the pairs
    // (D⁻¹ A D, D⁻¹ B) and (D Q D, D⁻¹ A D) have the same uncontrollable / unobservable
    // modes, and norm-relative rank tolerances stay meaningful for badly scaled models.
    let (ab, bb, qb, d) = balanced(a, b, &q);
    let eig_a = eigenvalues(&ab)?;
    let axis = AXIS_TOL * ab.norm();
    if let Some(l) = pbh_failing_mode(&ab, &bb, &eig_a, |l| l.re >= -axis)? {
        return Err(LtiError::NotStabilizable {
            mode: format_mode(l),
        });
    }
    // An unobservable mode of (Q, A) on the imaginary axis (A v = iω v, Q v = 0) gives the
    // Hamiltonian eigenvector [v; 0] with eigenvalue iω: no stabilizing solution.
    if let Some(l) = pbh_failing_mode(&ab.transpose(), &qb, &eig_a, |l| l.re.abs() <= axis)? {
        return Err(LtiError::NotDetectable {
            mode: format_mode(l),
        });
    }

    // Solve in the balanced coordinates, X = D⁻¹ X̃ D⁻¹ (exact: D holds powers of 2), then
    // refine and check in the original coordinates.
    let btb = input_factor(&bb, r, "care: R")?;
    let xb = care_sign_newton(&ab, &btb, &qb)?;
    let mut x = unbalance(xb, &d);
    let res = newton_refine(a, &bt, &q, &mut x);

    if res.is_nan() || res > RESIDUAL_TOL {
        return Err(LtiError::Residual {
            what: "continuous algebraic Riccati equation",
            residual: res,
            tol: RESIDUAL_TOL,
        });
    }
    let acl = a - &bt * (bt.transpose() * &x);
    let max_re = eigenvalues(&acl)?
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    if max_re.is_nan() || max_re >= 0.0 {
        return Err(LtiError::Unstable {
            what: "CARE closed loop A - B R^-1 B^T X",
            real_part: max_re,
        });
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn unstable_scalar_with_zero_weight() {
        // A = 1, B = 1, Q = 0, R = 1: 2X - X² = 0, stabilizing X = 2 (closed loop -1),
        // although (Q, A) is not detectable.
        let x = care(
            &m(1, 1, &[1.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[0.0]),
            &m(1, 1, &[1.0]),
        )
        .unwrap();
        assert!((x[(0, 0)] - 2.0).abs() <= 1e-14);
    }

    #[test]
    fn indefinite_q_imaginary_axis_hamiltonian() {
        // A = 0, B = 1, R = 1, Q = -1: -X² - 1 = 0 has no real solution, H has eigenvalues ±i.
        let r = care(
            &m(1, 1, &[0.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[-1.0]),
            &m(1, 1, &[1.0]),
        );
        assert_eq!(r, Err(LtiError::ImaginaryAxisEigenvalues));
    }
}

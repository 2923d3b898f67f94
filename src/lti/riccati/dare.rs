//! The discrete algebraic Riccati equation: [`dare`] and [`dare_residual`] (method in the
//! parent module's docs).

use nalgebra::{Complex, DMatrix};

use super::super::LtiError;
use super::super::error::{check_shape, check_square};
use super::super::lyapunov::{dlyap_correction, eigenvalues};
use super::RESIDUAL_TOL;
use super::common::{
    ArgNames, balanced, checked_problem, format_mode, input_factor, pbh_failing_mode, symmetrized,
    unbalance,
};
use super::sign::{SIGN_MAX_ITER, SignFailure, matrix_sign, stable_graph};

/// A mode counts as "on or outside the unit circle" when
/// `|λ| ≥ 1 - UNIT_CIRCLE_TOL · max(1, ‖A‖_F)`.
const UNIT_CIRCLE_TOL: f64 = 1e-10;
/// Maximum number of Newton-Hewer refinement steps.
const NEWTON_MAX_STEPS: usize = 10;

/// `(I + B̃ᵀ X B̃)⁻¹ M` for the factored input `B̃` (`R = I`): Cholesky when the matrix is
/// positive definite (always for `X ≥ 0`), LU otherwise; `None` if it is singular.
fn solve_gram(s: &DMatrix<f64>, m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if let Some(ch) = s.clone().cholesky() {
        return Some(ch.solve(m));
    }
    s.clone().lu().solve(m)
}

/// DARE residual `Aᵀ X A - X - Aᵀ X B̃ (I + B̃ᵀ X B̃)⁻¹ B̃ᵀ X A + Q` with the factored input
/// `B̃ = B L⁻ᵀ` (`R = L Lᵀ`, which turns the equation into one with `R = I`), its relative
/// size `‖·‖_F / (‖Q‖_F + ‖X‖_F + ‖Aᵀ X A‖_F + ‖Aᵀ X B̃ (I + B̃ᵀ X B̃)⁻¹ B̃ᵀ X A‖_F)` and the
/// closed loop `A - B̃ (I + B̃ᵀ X B̃)⁻¹ B̃ᵀ X A` (`= A - B K`). `None` if `I + B̃ᵀ X B̃` is
/// singular.
fn dare_residual_factored(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<(DMatrix<f64>, f64, DMatrix<f64>)> {
    let m = bt.ncols();
    let xa = x * a;
    let ata = a.transpose() * &xa;
    let bxa = bt.transpose() * &xa;
    let s = symmetrized(&(DMatrix::identity(m, m) + bt.transpose() * x * bt));
    let k = solve_gram(&s, &bxa)?;
    let term = symmetrized(&(bxa.transpose() * &k));
    let res = symmetrized(&(&ata - x + q - &term));
    let den = q.norm() + x.norm() + ata.norm() + term.norm();
    let rel = if den == 0.0 { 0.0 } else { res.norm() / den };
    let acl = a - bt * k;
    Some((res, rel, acl))
}

/// Relative residual of the DARE `Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q = 0`:
/// `‖Res‖_F / (‖Q‖_F + ‖X‖_F + ‖Aᵀ X A‖_F + ‖Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A‖_F)`.
///
/// # Errors
/// Shape errors as [`dare`], [`LtiError::NotDefinite`] if `R` has no Cholesky factor and
/// [`LtiError::Singular`] if `R + Bᵀ X B` is singular.
pub fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<f64, LtiError> {
    let n = a.nrows();
    check_square("dare: A", a)?;
    check_shape("dare: B", b, n, b.ncols())?;
    check_shape("dare: Q", q, n, n)?;
    check_shape("dare: R", r, b.ncols(), b.ncols())?;
    check_shape("dare: X", x, n, n)?;
    let bt = input_factor(b, r, "dare: R")?;
    dare_residual_factored(a, &bt, q, x)
        .map(|(_, rel, _)| rel)
        .ok_or(LtiError::Singular {
            what: "dare: R + B^T X B",
            rcond: 0.0,
        })
}

/// Newton-Hewer refinement (Hewer 1971) of an approximate DARE solution in defect-correction
/// form: with `A_c = A - B K(X)`, solve `A_cᵀ E A_c - E + Res(X) = 0` ([`dlyap`](super::super::lyapunov::dlyap)) and take
/// `X⁺ = X + E` while the relative residual decreases. Returns the final relative residual
/// (`NaN` if `I + B̃ᵀ X B̃` is singular).
fn newton_hewer(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &mut DMatrix<f64>,
) -> f64 {
    let Some((mut resid, mut res, mut acl)) = dare_residual_factored(a, bt, q, x) else {
        return f64::NAN;
    };
    for _ in 0..NEWTON_MAX_STEPS {
        if res.is_nan() || res <= 4.0 * f64::EPSILON {
            break;
        }
        let Ok(e) = dlyap_correction(&acl.transpose(), &resid) else {
            break;
        };
        let xn = symmetrized(&(&*x + e));
        let Some((resid_n, rn, acl_n)) = dare_residual_factored(a, bt, q, &xn) else {
            break;
        };
        if rn < res {
            let big_gain = rn < 0.5 * res;
            *x = xn;
            res = rn;
            resid = resid_n;
            acl = acl_n;
            if !big_gain {
                break;
            }
        } else {
            break;
        }
    }
    res
}

/// Reciprocal condition estimate `min |Uᵢᵢ| / max |Uᵢᵢ|` of an LU factorization.
fn lu_rcond(u: &DMatrix<f64>) -> f64 {
    let d = u.diagonal();
    let dmax = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dmin = d.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    if dmax > 0.0 && dmax.is_finite() {
        dmin / dmax
    } else {
        0.0
    }
}

/// Modulus of the pencil eigenvalue `λ` that corresponds to the eigenvalue `μ` of the Cayley
/// transform: `λ = (μ + 1)/(μ - 1)` for `T = (L - M)⁻¹ (L + M)` (`plus = false`),
/// `λ = (1 + μ)/(1 - μ)` for `T = (L + M)⁻¹ (L - M)` (`plus = true`); both have the same
/// modulus `|μ + 1| / |μ - 1|`.
fn pencil_modulus(mu: Complex<f64>) -> f64 {
    (mu + 1.0).norm() / (mu - 1.0).norm()
}

/// Sign-function solution of the DARE (with `R = I` and input `B̃`) from the Cayley transform
/// of the symplectic pencil, then Newton-Hewer refinement.
fn dare_cayley_sign(
    a: &DMatrix<f64>,
    bt: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let n = a.nrows();
    let g = symmetrized(&(bt * bt.transpose()));
    // Pencil L - λ M, L = [[A, 0], [-Q, I]], M = [[I, G], [0, Aᵀ]].
    let mut l = DMatrix::<f64>::zeros(2 * n, 2 * n);
    l.view_mut((0, 0), (n, n)).copy_from(a);
    l.view_mut((n, 0), (n, n)).copy_from(&(-q));
    l.view_mut((n, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    m.view_mut((0, n), (n, n)).copy_from(&g);
    m.view_mut((n, n), (n, n)).copy_from(&a.transpose());
    let lm = &l - &m;
    let lp = &l + &m;
    let lu_m = lm.clone().lu();
    let lu_p = lp.clone().lu();
    let (rc_m, rc_p) = (lu_rcond(&lu_m.u()), lu_rcond(&lu_p.u()));
    // The better conditioned of the two Cayley transforms; both map |λ| < 1 to Re μ < 0.
    let t = if rc_m >= rc_p {
        lu_m.solve(&lp)
    } else {
        lu_p.solve(&lm)
    };
    let rcond = rc_m.max(rc_p);
    let t = match t {
        Some(t) if rcond > f64::EPSILON && t.iter().all(|v| v.is_finite()) => t,
        // Both L - M and L + M singular: λ = 1 and λ = -1 are eigenvalues of the pencil.
        _ => return Err(LtiError::UnitCircleEigenvalues { modulus: 1.0 }),
    };
    let w = match matrix_sign(&t) {
        Ok(w) => w,
        Err(failure) => {
            let eig = eigenvalues(&t)?;
            let tn = t.norm();
            let closest = eig
                .iter()
                .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
                .copied();
            if let Some(mu) = closest
                && (failure == SignFailure::Breakdown || mu.re.abs() <= 1e-8 * tn)
            {
                return Err(LtiError::UnitCircleEigenvalues {
                    modulus: pencil_modulus(mu),
                });
            }
            return Err(LtiError::NoConvergence {
                what: "matrix sign function of the Cayley-transformed symplectic pencil",
                iterations: SIGN_MAX_ITER,
            });
        }
    };
    if w.trace().abs() > 0.5 {
        let eig = eigenvalues(&t)?;
        let modulus = eig
            .iter()
            .map(|&mu| pencil_modulus(mu))
            .min_by(|x, y| (x - 1.0).abs().total_cmp(&(y - 1.0).abs()))
            .unwrap_or(1.0);
        return Err(LtiError::UnitCircleEigenvalues { modulus });
    }
    let mut x = stable_graph(
        &w,
        "basis of the symplectic pencil's stable deflating subspace",
    )?;
    newton_hewer(a, bt, q, &mut x);
    Ok(x)
}

/// Stabilizing solution `X` of the discrete algebraic Riccati equation
/// **`Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q = 0`** (scipy `solve_discrete_are`
/// convention), i.e. the symmetric solution for which `A - B (R + Bᵀ X B)⁻¹ Bᵀ X A` is Schur
/// stable (all eigenvalues inside the unit circle).
///
/// `A` is n x n (may be singular), `B` n x m, `Q` n x n symmetric (normally `≥ 0`), `R` m x m
/// symmetric positive definite. `(A, B)` needs to be stabilizable only. Method: matrix sign
/// function of the Cayley transform of the symplectic pencil, Newton-Hewer refinement (see
/// the module docs).
///
/// # Errors
/// - [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`] for bad input;
/// - [`LtiError::NotSymmetric`] (`Q`, `R`), [`LtiError::NotDefinite`] (`R` not positive
///   definite);
/// - [`LtiError::NotStabilizable`]: an uncontrollable mode with `|λ| ≥ 1`;
/// - [`LtiError::NotDetectable`]: an unobservable mode of `(Q, A)` on the unit circle;
/// - [`LtiError::UnitCircleEigenvalues`]: the symplectic pencil has eigenvalues on the unit
///   circle (e.g. an indefinite `Q`);
/// - [`LtiError::NoConvergence`], [`LtiError::Singular`]: the sign iteration failed or the
///   stable subspace is not the graph of a matrix;
/// - [`LtiError::Residual`]: relative residual ([`dare_residual`]) above [`RESIDUAL_TOL`];
/// - [`LtiError::NotSchurStable`]: the closed loop has an eigenvalue with `|λ| ≥ 1`.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::riccati::dare;
/// // Scalar a = 2, b = 1, q = 1, r = 1: x² - 4x - 1 = 0  =>  x = 2 + sqrt(5).
/// let one = |v: f64| DMatrix::from_element(1, 1, v);
/// let x = dare(&one(2.0), &one(1.0), &one(1.0), &one(1.0)).unwrap();
/// assert!((x[(0, 0)] - (2.0 + 5f64.sqrt())).abs() < 1e-13);
/// ```
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let names = ArgNames {
        a: "dare: A",
        b: "dare: B",
        q: "dare: Q",
        r: "dare: R",
    };
    let (bt, q) = checked_problem(&names, a, b, q, r)?;
    if a.nrows() == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }

    // PBH tests in balanced coordinates (same modes as the original pair).
    let (ab, bb, qb, d) = balanced(a, b, &q);
    let eig_a = eigenvalues(&ab)?;
    let tol = UNIT_CIRCLE_TOL * ab.norm().max(1.0);
    if let Some(l) = pbh_failing_mode(&ab, &bb, &eig_a, |l| l.norm() >= 1.0 - tol)? {
        return Err(LtiError::NotStabilizable {
            mode: format_mode(l),
        });
    }
    // An unobservable mode of (Q, A) on the unit circle (A v = λ v, Q v = 0, |λ| = 1) is an
    // eigenvalue of the symplectic pencil: no stabilizing solution.
    if let Some(l) = pbh_failing_mode(&ab.transpose(), &qb, &eig_a, |l| {
        (l.norm() - 1.0).abs() <= tol
    })? {
        return Err(LtiError::NotDetectable {
            mode: format_mode(l),
        });
    }

    let btb = input_factor(&bb, r, "dare: R")?;
    let xb = dare_cayley_sign(&ab, &btb, &qb)?;
    let mut x = unbalance(xb, &d);
    let res = newton_hewer(a, &bt, &q, &mut x);
    if res.is_nan() || res > RESIDUAL_TOL {
        return Err(LtiError::Residual {
            what: "discrete algebraic Riccati equation",
            residual: res,
            tol: RESIDUAL_TOL,
        });
    }
    let (_, _, acl) = dare_residual_factored(a, &bt, &q, &x).ok_or(LtiError::Singular {
        what: "dare: R + B^T X B",
        rcond: 0.0,
    })?;
    let rho = eigenvalues(&acl)?
        .iter()
        .map(|l| l.norm())
        .fold(f64::NEG_INFINITY, f64::max);
    if rho.is_nan() || rho >= 1.0 {
        return Err(LtiError::NotSchurStable {
            what: "DARE closed loop A - B K",
            modulus: rho,
        });
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(v: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, v)
    }

    #[test]
    fn scalar_closed_form() {
        // x = a² x - a² b² x² / (r + b² x) + q  <=>  b² x² + (r - a² r - q b²) x - q r = 0.
        for &(a, b, q, r) in &[
            (2.0, 1.0, 1.0, 1.0),
            (0.5, 2.0, 3.0, 0.1),
            (0.0, 1.0, 1.0, 1.0),
        ] {
            let x = dare(&one(a), &one(b), &one(q), &one(r)).unwrap()[(0, 0)];
            let bb = b * b;
            let p = r - a * a * r - q * bb;
            let want = (-p + (p * p + 4.0 * bb * q * r).sqrt()) / (2.0 * bb);
            assert!(
                (x - want).abs() <= 1e-13 * want,
                "{a} {b} {q} {r}: {x} vs {want}"
            );
        }
    }

    #[test]
    fn undetectable_unstable_mode_still_stabilized() {
        // a = 2, b = 1, q = 0, r = 1: x² = 3x, the stabilizing root is x = 3 (closed loop 0.5).
        let x = dare(&one(2.0), &one(1.0), &one(0.0), &one(1.0)).unwrap();
        assert!((x[(0, 0)] - 3.0).abs() <= 1e-13);
    }
}

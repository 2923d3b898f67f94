//! Continuous algebraic Riccati equation (CARE), linear-quadratic regulator and Kalman-Bucy
//! filter design.
//!
//! # Equations and conventions (python-control / scipy)
//!
//! - [`care`]`(a, b, q, r)`: the stabilizing solution `X = Xᵀ` of
//!   `Aᵀ X + X A - X B R⁻¹ Bᵀ X + Q = 0`, i.e. `A - B R⁻¹ Bᵀ X` Hurwitz
//!   (scipy `solve_continuous_are(a, b, q, r)`).
//! - [`lqr`]`(a, b, q, r)`: the state feedback `u = -K x` minimizing
//!   `J = ∫₀^∞ (xᵀ Q x + uᵀ R u) dt` for `x' = A x + B u`: `K = R⁻¹ Bᵀ S` with `S` from
//!   [`care`], closed-loop poles `eig(A - B K)` (python-control `lqr`). Used for the paper's
//!   LQR design of the augmented system, eqs. (36)-(38), whose pair `(A, B)` is stabilizable
//!   but not controllable (16 states, the 6 states of `x1` are not reachable from `u`).
//! - [`lqe`]`(a, g, c, qn, rn)`: the steady-state Kalman-Bucy gain for
//!   `x' = A x + B u + G w`, `y = C x + v`, `E[w wᵀ] = Qn`, `E[v vᵀ] = Rn`:
//!   `A P + P Aᵀ - P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0`, `L = P Cᵀ Rn⁻¹`, observer poles
//!   `eig(A - L C)` (python-control `lqe`; the paper's eq. (39) observer with `Qn = I`,
//!   `Rn = 0.25 I`). It is the dual problem `care(Aᵀ, Cᵀ, G Qn Gᵀ, Rn)`.
//!
//! Units are whatever the model's are (SI, seconds): `K` maps state to input units, `L`
//! output to state-derivative units; poles are in rad/s.
//!
//! # Method of [`care`]
//!
//! 1. Checks: shapes, finite entries, `Q` symmetric, `R` symmetric positive definite
//!    (Cholesky), `(A, B)` stabilizable (PBH test: `rank [A - λI, B] = n` for every
//!    eigenvalue with `Re λ ≥ 0`, by complex SVD) and no unobservable mode of `(Q, A)` on the
//!    imaginary axis (such a mode is also an imaginary-axis eigenvalue of the Hamiltonian).
//!    The solve runs in balanced coordinates `x = D x̃` (`D` from Parlett-Reinsch balancing of
//!    `A`, powers of 2, so exact): `Ã = D⁻¹ A D`, `B̃ = D⁻¹ B`, `Q̃ = D Q D`,
//!    `X = D⁻¹ X̃ D⁻¹`. This keeps controller-canonical realizations (entries ~1e12) solvable.
//! 2. Matrix sign function of the Hamiltonian `H = [[A, -G], [-Q, -Aᵀ]]`, `G = B R⁻¹ Bᵀ`,
//!    by the Newton iteration `Z ← (Z/c + c Z⁻¹)/2` with determinant scaling
//!    `c = |det Z|^(1/2n)` (Roberts 1971/1980; Byers 1987), `det` taken from the LU factors
//!    in log form. Scaling is dropped once the iteration is in its quadratic phase.
//! 3. The stable invariant subspace `null(W + I)`, `W = sign(H)`, is spanned by `[I; X]`:
//!    `X` is the least-squares solution of `[W₁₂; W₂₂ + I] X = -[W₁₁ + I; W₂₁]` (QR).
//! 4. Newton-Kleinman refinement (Kleinman 1968): with `A_k = A - G X`, the Newton step
//!    `A_kᵀ X⁺ + X⁺ A_k = -(Q + X G X)` is solved in defect-correction form
//!    `A_kᵀ E + E A_k = -(Aᵀ X + X A - X G X + Q)`, `X⁺ = X + E`, by
//!    [`lyap`] (Bartels-Stewart); `X⁺` is accepted while the residual
//!    decreases (at most 10 steps).
//!    After mapping back, the same refinement runs once more in the original coordinates.
//! 5. Final checks: relative residual
//!    `‖Aᵀ X + X A - X G X + Q‖_F / (‖Q‖_F + 2 ‖A‖_F ‖X‖_F + ‖X G X‖_F)` at most
//!    [`RESIDUAL_TOL`], and `A - G X` Hurwitz.
//!
//! `X G X` is always formed as `(X B̃)(X B̃)ᵀ` with `B̃ = B L⁻ᵀ`, `R = L Lᵀ`: forming `G`
//! explicitly limits the attainable residual to about `ε ‖G‖ ‖X‖²`.
//!
//! Observed (tests): relative residuals `1e-16…1e-14` for well-conditioned random systems,
//! up to `~4e-12` for random `n ≤ 50` systems with `‖X‖ ~ 1e8`, and agreement with scipy's
//! `solve_continuous_are` to `≤ 6e-11` relative on the committed golden cases.

use nalgebra::{Complex, DMatrix, SVD};

use super::LtiError;
use super::error::{check_finite, check_shape, check_square};
use super::lyapunov::{eigenvalues, lyap};

/// Tolerance on the relative CARE residual (see the module docs).
pub const RESIDUAL_TOL: f64 = 1e-10;

/// Relative asymmetry `‖M - Mᵀ‖_F / ‖M‖_F` tolerated for weights and covariances.
const SYMMETRY_TOL: f64 = 1e-12;
/// A mode counts as "on or right of the imaginary axis" when `Re λ ≥ -AXIS_TOL · ‖A‖_F`.
const AXIS_TOL: f64 = 1e-10;
/// PBH rank test: rank deficient when `σ_min ≤ PBH_TOL · (‖A‖_F + ‖B‖_F)`.
const PBH_TOL: f64 = 1e-8;
/// Iteration limit of the matrix sign function.
const SIGN_MAX_ITER: usize = 100;
/// Relative change `‖Z⁺ - Z‖_F / ‖Z⁺‖_F` at which the sign iteration has converged.
const SIGN_TOL: f64 = 1e-13;
/// Maximum number of Newton-Kleinman refinement steps.
const NEWTON_MAX_STEPS: usize = 10;

/// Result of [`lqr`]: gain, Riccati solution and closed-loop poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr {
    /// State-feedback gain `K = R⁻¹ Bᵀ S` (m x n); the control law is `u = -K x`.
    pub k: DMatrix<f64>,
    /// Stabilizing solution `S` of `Aᵀ S + S A - S B R⁻¹ Bᵀ S + Q = 0` (n x n, symmetric).
    pub s: DMatrix<f64>,
    /// Closed-loop poles `eig(A - B K)` in rad/s, sorted by real part, then imaginary part.
    pub poles: Vec<Complex<f64>>,
}

/// Result of [`lqe`]: Kalman gain, error covariance and observer poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Lqe {
    /// Kalman gain `L = P Cᵀ Rn⁻¹` (n x p); the observer is `x̂' = A x̂ + B u + L (y - C x̂)`.
    pub l: DMatrix<f64>,
    /// Steady-state estimation error covariance `P` (n x n, symmetric), the stabilizing
    /// solution of `A P + P Aᵀ - P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0`.
    pub p: DMatrix<f64>,
    /// Observer poles `eig(A - L C)` in rad/s, sorted by real part, then imaginary part.
    pub poles: Vec<Complex<f64>>,
}

/// Checks `‖M - Mᵀ‖_F ≤ SYMMETRY_TOL ‖M‖_F`.
fn check_symmetric(what: &'static str, m: &DMatrix<f64>) -> Result<(), LtiError> {
    let asym = (m - m.transpose()).norm();
    let nrm = m.norm();
    if asym > SYMMETRY_TOL * nrm {
        return Err(LtiError::NotSymmetric {
            what,
            asymmetry: asym / nrm,
        });
    }
    Ok(())
}

fn symmetrized(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Smallest singular value of a complex matrix (`None` if the SVD does not converge).
fn min_singular_value(m: DMatrix<Complex<f64>>) -> Option<f64> {
    let svd = SVD::try_new(m, false, false, f64::EPSILON, 10_000)?;
    Some(
        svd.singular_values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
    )
}

fn format_mode(l: Complex<f64>) -> String {
    if l.im == 0.0 {
        format!("{:e}", l.re)
    } else {
        format!(
            "{:e} {} {:e}i",
            l.re,
            if l.im < 0.0 { '-' } else { '+' },
            l.im.abs()
        )
    }
}

/// PBH test: every eigenvalue `λ` of `A` with `Re λ ≥ -AXIS_TOL ‖A‖` (only `|Re λ| ≤ ...`
/// when `imaginary_axis_only`) must have `rank [A - λI, B] = n`. Returns the first
/// offending mode.
fn pbh_uncontrollable_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    eig: &[Complex<f64>],
    imaginary_axis_only: bool,
) -> Result<Option<Complex<f64>>, LtiError> {
    let n = a.nrows();
    let m = b.ncols();
    let axis = AXIS_TOL * a.norm();
    let rank_tol = PBH_TOL * (a.norm() + b.norm());
    for &l in eig {
        let at_risk = if imaginary_axis_only {
            l.re.abs() <= axis
        } else {
            l.re >= -axis
        };
        // Conjugate pairs give the same singular values: test Im ≥ 0 only.
        if !at_risk || l.im < 0.0 {
            continue;
        }
        let mut mat = DMatrix::<Complex<f64>>::zeros(n, n + m);
        for j in 0..n {
            for i in 0..n {
                mat[(i, j)] = Complex::new(a[(i, j)], 0.0);
            }
            mat[(j, j)] -= l;
        }
        for j in 0..m {
            for i in 0..n {
                mat[(i, n + j)] = Complex::new(b[(i, j)], 0.0);
            }
        }
        let smin = min_singular_value(mat).ok_or(LtiError::NoConvergence {
            what: "complex SVD of the PBH test",
            iterations: 10_000,
        })?;
        if smin <= rank_tol {
            return Ok(Some(l));
        }
    }
    Ok(None)
}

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

/// `B̃ = B L⁻ᵀ` with `R = L Lᵀ` (Cholesky of the symmetrized `R`), so that
/// `G = B R⁻¹ Bᵀ = B̃ B̃ᵀ`.
fn input_factor(
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    what: &'static str,
) -> Result<DMatrix<f64>, LtiError> {
    if b.ncols() == 0 {
        return Ok(b.clone());
    }
    let chol = symmetrized(r)
        .cholesky()
        .ok_or(LtiError::NotDefinite { what, kind: "" })?;
    let lb = chol
        .l()
        .solve_lower_triangular(&b.transpose())
        .ok_or(LtiError::NotDefinite { what, kind: "" })?;
    Ok(lb.transpose())
}

/// Matrix sign function of `h` with determinant scaling. Returns `sign(h)`.
fn matrix_sign(h: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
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
                return Err(LtiError::ImaginaryAxisEigenvalues);
            }
            logdet += d.ln();
        }
        let zinv = lu.try_inverse().ok_or(LtiError::ImaginaryAxisEigenvalues)?;
        let c = if scaling {
            (logdet / nn as f64).exp()
        } else {
            1.0
        };
        let znew = (&z / c + zinv * c) * 0.5;
        if !znew.iter().all(|v| v.is_finite()) {
            return Err(LtiError::ImaginaryAxisEigenvalues);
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
    // Distinguish a Hamiltonian with (near-)imaginary eigenvalues from plain
    // non-convergence.
    let eig = eigenvalues(h)?;
    let hn = h.norm();
    if eig.iter().any(|l| l.re.abs() <= 1e-8 * hn) {
        return Err(LtiError::ImaginaryAxisEigenvalues);
    }
    Err(LtiError::NoConvergence {
        what: "matrix sign function of the Hamiltonian",
        iterations: SIGN_MAX_ITER,
    })
}

fn sorted_poles(mut p: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    p.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    p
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
        let Ok(e) = lyap(&ak.transpose(), &resid) else {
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
    let w = matrix_sign(&h)?;
    // sign(H) has trace 0 iff H has n eigenvalues on each side of the axis.
    if w.trace().abs() > 0.5 {
        return Err(LtiError::ImaginaryAxisEigenvalues);
    }

    // [W12; W22 + I] X = -[W11 + I; W21] (least squares, QR).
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
        return Err(LtiError::Singular {
            what: "basis [W12; W22 + I] of the Hamiltonian's stable subspace",
            rcond,
        });
    }
    let qtb = qr.q().transpose() * rhs;
    let x0 = rr.solve_upper_triangular(&qtb).ok_or(LtiError::Singular {
        what: "basis [W12; W22 + I] of the Hamiltonian's stable subspace",
        rcond,
    })?;
    let mut x = symmetrized(&x0);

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
    check_square("care: A", a)?;
    let n = a.nrows();
    check_shape("care: B", b, n, b.ncols())?;
    let m = b.ncols();
    check_shape("care: Q", q, n, n)?;
    check_shape("care: R", r, m, m)?;
    check_finite("care: A", a)?;
    check_finite("care: B", b)?;
    check_finite("care: Q", q)?;
    check_finite("care: R", r)?;
    check_symmetric("care: Q", q)?;
    check_symmetric("care: R", r)?;
    let bt = input_factor(b, r, "care: R")?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let q = symmetrized(q);

    // PBH tests in balanced coordinates x = D x̃ (D diagonal, powers of 2): the pairs
    // (D⁻¹ A D, D⁻¹ B) and (D Q D, D⁻¹ A D) have the same uncontrollable / unobservable
    // modes, and norm-relative rank tolerances stay meaningful for badly scaled models.
    let mut ab = a.clone();
    let d = nalgebra::linalg::balancing::balance_parlett_reinsch(&mut ab);
    let mut bb = b.clone();
    let mut qb = q.clone();
    for i in 0..n {
        bb.row_mut(i).scale_mut(1.0 / d[i]);
        qb.row_mut(i).scale_mut(d[i]);
        qb.column_mut(i).scale_mut(d[i]);
    }
    let eig_a = eigenvalues(&ab)?;
    if let Some(l) = pbh_uncontrollable_mode(&ab, &bb, &eig_a, false)? {
        return Err(LtiError::NotStabilizable {
            mode: format_mode(l),
        });
    }
    // An unobservable mode of (Q, A) on the imaginary axis (A v = iω v, Q v = 0) gives the
    // Hamiltonian eigenvector [v; 0] with eigenvalue iω: no stabilizing solution.
    if let Some(l) = pbh_uncontrollable_mode(&ab.transpose(), &qb, &eig_a, true)? {
        return Err(LtiError::NotDetectable {
            mode: format_mode(l),
        });
    }

    // Solve in the balanced coordinates, X = D⁻¹ X̃ D⁻¹ (exact: D holds powers of 2), then
    // refine and check in the original coordinates.
    let btb = input_factor(&bb, r, "care: R")?;
    let xb = care_sign_newton(&ab, &btb, &qb)?;
    let mut x = xb;
    for i in 0..n {
        x.row_mut(i).scale_mut(1.0 / d[i]);
        x.column_mut(i).scale_mut(1.0 / d[i]);
    }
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

/// Linear-quadratic regulator (python-control `lqr(A, B, Q, R)` convention).
///
/// Minimizes `J = ∫₀^∞ (xᵀ Q x + uᵀ R u) dt` subject to `x' = A x + B u` with the state
/// feedback **`u = -K x`**, `K = R⁻¹ Bᵀ S`, where `S` is the stabilizing solution of
/// `Aᵀ S + S A - S B R⁻¹ Bᵀ S + Q = 0` ([`care`]). Poles are `eig(A - B K)`.
///
/// `Q` must be symmetric (normally `≥ 0`), `R` symmetric positive definite; `(A, B)` only
/// needs to be stabilizable.
///
/// # Errors
/// Those of [`care`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::riccati::lqr;
/// let one = |v: f64| DMatrix::from_element(1, 1, v);
/// let d = lqr(&one(0.0), &one(1.0), &one(4.0), &one(1.0)).unwrap();
/// assert!((d.k[(0, 0)] - 2.0).abs() < 1e-13); // K = sqrt(Q/R)
/// assert!((d.poles[0].re + 2.0).abs() < 1e-13);
/// ```
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Lqr, LtiError> {
    let s = care(a, b, q, r)?;
    let k = if b.ncols() == 0 {
        DMatrix::zeros(0, a.nrows())
    } else {
        let chol = symmetrized(r).cholesky().ok_or(LtiError::NotDefinite {
            what: "care: R",
            kind: "",
        })?;
        chol.solve(&(b.transpose() * &s))
    };
    let poles = sorted_poles(eigenvalues(&(a - b * &k))?);
    Ok(Lqr { k, s, poles })
}

/// Steady-state Kalman-Bucy filter (python-control `lqe(A, G, C, QN, RN)` convention).
///
/// For `x' = A x + B u + G w`, `y = C x + v` with white noises `E[w wᵀ] = Qn`,
/// `E[v vᵀ] = Rn`, returns `P` solving
/// **`A P + P Aᵀ - P Cᵀ Rn⁻¹ C P + G Qn Gᵀ = 0`** (stabilizing), the gain
/// **`L = P Cᵀ Rn⁻¹`** and the observer poles `eig(A - L C)`. Computed as the dual
/// `care(Aᵀ, Cᵀ, G Qn Gᵀ, Rn)`.
///
/// `A` n x n, `G` n x w, `C` p x n, `Qn` w x w symmetric, `Rn` p x p symmetric positive
/// definite. `(C, A)` must be detectable.
///
/// # Errors
/// As [`care`], with the duality applied: an undetectable `(C, A)` gives
/// [`LtiError::NotDetectable`], an imaginary-axis mode of `A` not excited by `G Qn Gᵀ`
/// gives [`LtiError::NotStabilizable`].
pub fn lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
) -> Result<Lqe, LtiError> {
    check_square("lqe: A", a)?;
    let n = a.nrows();
    check_shape("lqe: G", g, n, g.ncols())?;
    check_shape("lqe: C", c, c.nrows(), n)?;
    check_shape("lqe: Qn", qn, g.ncols(), g.ncols())?;
    check_shape("lqe: Rn", rn, c.nrows(), c.nrows())?;
    check_finite("lqe: A", a)?;
    check_finite("lqe: G", g)?;
    check_finite("lqe: C", c)?;
    check_finite("lqe: Qn", qn)?;
    check_finite("lqe: Rn", rn)?;
    check_symmetric("lqe: Qn", qn)?;
    check_symmetric("lqe: Rn", rn)?;
    if c.nrows() > 0 && symmetrized(rn).cholesky().is_none() {
        return Err(LtiError::NotDefinite {
            what: "lqe: Rn",
            kind: "",
        });
    }
    let w = symmetrized(&(g * symmetrized(qn) * g.transpose()));
    let p = care(&a.transpose(), &c.transpose(), &w, rn).map_err(|e| match e {
        LtiError::NotStabilizable { mode } => LtiError::NotDetectable { mode },
        LtiError::NotDetectable { mode } => LtiError::NotStabilizable { mode },
        other => other,
    })?;
    let l = if c.nrows() == 0 {
        DMatrix::zeros(n, 0)
    } else {
        let chol = symmetrized(rn).cholesky().ok_or(LtiError::NotDefinite {
            what: "lqe: Rn",
            kind: "",
        })?;
        // L = P Cᵀ Rn⁻¹  <=>  Lᵀ = Rn⁻¹ C P.
        chol.solve(&(c * &p)).transpose()
    };
    let poles = sorted_poles(eigenvalues(&(a - &l * c))?);
    Ok(Lqe { l, p, poles })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    #[test]
    fn scalar_integrator_lqr() {
        for &(qv, rv) in &[(1.0, 1.0), (4.0, 0.25), (1e-3, 10.0)] {
            let d = lqr(
                &m(1, 1, &[0.0]),
                &m(1, 1, &[1.0]),
                &m(1, 1, &[qv]),
                &m(1, 1, &[rv]),
            )
            .unwrap();
            let s = (qv * rv).sqrt();
            let k = (qv / rv).sqrt();
            assert!((d.s[(0, 0)] - s).abs() <= 1e-13 * s);
            assert!((d.k[(0, 0)] - k).abs() <= 1e-13 * k);
            assert!((d.poles[0].re + k).abs() <= 1e-13 * k && d.poles[0].im == 0.0);
        }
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

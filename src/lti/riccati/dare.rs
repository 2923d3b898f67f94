//! The discrete algebraic Riccati equation: [`dare`] and [`dare_residual`] (method in the
//! parent module's docs).

use nalgebra::{Complex, DMatrix, SVD};

use super::super::LtiError;
use super::super::error::{check_shape, check_square};
use super::super::lyapunov::{dlyap_correction, eigenvalues};
use super::RESIDUAL_TOL;
use super::common::{
    ArgNames, balanced, checked_weights, format_mode, input_factor, pbh_failing_mode, symmetrized,
    unbalance,
};
use super::sign::{SIGN_MAX_ITER, SignFailure, matrix_sign, stable_graph};

/// A mode counts as "on or outside the unit circle" when
/// `|λ| ≥ 1 - UNIT_CIRCLE_TOL · max(1, ‖A‖_F)`.
const UNIT_CIRCLE_TOL: f64 = 1e-10;
/// Maximum number of Newton-Hewer refinement steps.
const NEWTON_MAX_STEPS: usize = 10;
/// `[B; R]` counts as rank deficient when `σ_min ≤ INPUT_RANK_TOL · (2n + m) · σ_max`.
const INPUT_RANK_TOL: f64 = f64::EPSILON;
/// The compressed pencil `F - λ E` counts as singular when
/// `σ_min(F - λ E) ≤ PENCIL_SINGULAR_TOL · ‖F - λ E‖_F` at both [`PENCIL_PROBES`].
const PENCIL_SINGULAR_TOL: f64 = 1e-13;
/// Points at which the regularity of the compressed pencil is probed: `(√5 - 1)/2` and `-√2`
/// (irrational, so not eigenvalues of problems with simple data by construction; a regular
/// pencil is singular only at its at most `2n` eigenvalues, and would need one at both).
const PENCIL_PROBES: [f64; 2] = [0.618_033_988_749_894_9, -std::f64::consts::SQRT_2];

/// `S⁻¹ M` for the symmetric `S = I + B̃ᵀ X B̃` (factored input `B̃`, `R = I`) or
/// `S = R + Bᵀ X B`: Cholesky when `S` is positive definite (always for `R > 0`, `X ≥ 0`),
/// LU otherwise; `None` if it is singular.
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

/// [`dare_residual_factored`] for an unfactored, possibly singular or indefinite `R`: the
/// residual `Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q`, its relative size (same
/// denominator) and the closed loop `A - B (R + Bᵀ X B)⁻¹ Bᵀ X A`. `None` if `R + Bᵀ X B` is
/// singular.
fn dare_residual_general(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Option<(DMatrix<f64>, f64, DMatrix<f64>)> {
    let xa = x * a;
    let ata = a.transpose() * &xa;
    let bxa = b.transpose() * &xa;
    let s = symmetrized(&(r + b.transpose() * x * b));
    let k = solve_gram(&s, &bxa)?;
    let term = symmetrized(&(bxa.transpose() * &k));
    let res = symmetrized(&(&ata - x + q - &term));
    let den = q.norm() + x.norm() + ata.norm() + term.norm();
    let rel = if den == 0.0 { 0.0 } else { res.norm() / den };
    let acl = a - b * k;
    Some((res, rel, acl))
}

/// Relative residual of the DARE `Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q = 0`:
/// `‖Res‖_F / (‖Q‖_F + ‖X‖_F + ‖Aᵀ X A‖_F + ‖Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A‖_F)`.
///
/// `R` may be singular or indefinite: for `R > 0` the subtracted term is formed with the
/// factored input `B L⁻ᵀ` (`R = L Lᵀ`), otherwise with `R + Bᵀ X B` itself (Cholesky, LU if
/// it is indefinite).
///
/// # Errors
/// Shape errors as [`dare`] and [`LtiError::Singular`] if `R + Bᵀ X B` is singular.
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
    let found = match input_factor(b, r, "dare: R") {
        Ok(bt) => dare_residual_factored(a, &bt, q, x),
        Err(_) => dare_residual_general(a, b, r, q, x),
    };
    found.map(|(_, rel, _)| rel).ok_or(LtiError::Singular {
        what: "dare: R + B^T X B",
        rcond: 0.0,
    })
}

/// Newton-Hewer refinement (Hewer 1971) of an approximate DARE solution in defect-correction
/// form: with `A_c = A - B K(X)`, solve `A_cᵀ E A_c - E + Res(X) = 0` ([`dlyap`](super::super::lyapunov::dlyap)) and take
/// `X⁺ = X + E` while the relative residual decreases. `residual` is
/// [`dare_residual_factored`] or [`dare_residual_general`] with the problem's data. Returns
/// the final relative residual (`NaN` if `R + Bᵀ X B` is singular).
fn newton_hewer<F>(x: &mut DMatrix<f64>, residual: F) -> f64
where
    F: Fn(&DMatrix<f64>) -> Option<(DMatrix<f64>, f64, DMatrix<f64>)>,
{
    let Some((mut resid, mut res, mut acl)) = residual(x) else {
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
        let Some((resid_n, rn, acl_n)) = residual(&xn) else {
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
    let mut x = pencil_stable_graph(&l, &m)?;
    newton_hewer(&mut x, |x| dare_residual_factored(a, bt, q, x));
    Ok(x)
}

/// `X` with `[I; X]` spanning the stable deflating subspace of the `2n x 2n` pencil
/// `L - λ M` (the eigenvalues with `|λ| < 1`): the matrix sign function of the better
/// conditioned Cayley transform, `(L - M)⁻¹ (L + M)` or `(L + M)⁻¹ (L - M)`, and the graph of
/// `null(sign + I)`. The pencil must have `n` eigenvalues inside and `n` outside the unit
/// circle (eigenvalues at infinity count as outside: both transforms map them to `μ = 1`).
fn pencil_stable_graph(l: &DMatrix<f64>, m: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
    let lm = l - m;
    let lp = l + m;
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
    stable_graph(
        &w,
        "basis of the symplectic pencil's stable deflating subspace",
    )
}

/// `σ_min(M) / ‖M‖_F` (0 for a zero matrix or when the SVD does not converge).
fn relative_smin(mat: DMatrix<f64>) -> f64 {
    let nrm = mat.norm();
    if nrm == 0.0 {
        return 0.0;
    }
    SVD::try_new(mat, false, false, f64::EPSILON, 10_000).map_or(0.0, |svd| {
        svd.singular_values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            / nrm
    })
}

/// The extended symplectic pencil of the DARE compressed to `2n x 2n` (Van Dooren 1981;
/// SLICOT SB02OD; scipy `solve_discrete_are`): with
/// `M = [[A, 0, B], [-Q, I, 0], [0, 0, R]]`, `N = [[I, 0, 0], [0, Aᵀ, 0], [0, -Bᵀ, 0]]`
/// (`(2n + m) x (2n + m)`) and `Z` an orthonormal basis of the orthogonal complement of the
/// range of `[B; 0; R]` (Householder QR), returns `F = Zᵀ M[:, :2n]`, `E = Zᵀ N[:, :2n]`.
///
/// # Errors
/// [`LtiError::Singular`] when `[B; R]` is rank deficient (then `R + Bᵀ X B` is singular for
/// every `X`).
fn compressed_pencil(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LtiError> {
    let n = a.nrows();
    let mi = b.ncols();
    let ne = 2 * n + mi;
    let mut col = DMatrix::<f64>::zeros(ne, mi);
    col.view_mut((0, 0), (n, mi)).copy_from(b);
    col.view_mut((2 * n, 0), (mi, mi)).copy_from(r);
    let sv = SVD::try_new(col.clone(), false, false, f64::EPSILON, 10_000)
        .ok_or(LtiError::NoConvergence {
            what: "SVD of [B; R]",
            iterations: 10_000,
        })?
        .singular_values;
    let smax = sv.iter().copied().fold(0.0, f64::max);
    let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
    let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
    if rcond <= INPUT_RANK_TOL * ne as f64 {
        return Err(LtiError::Singular {
            what: "dare: [B; R] (so R + B^T X B is singular for every X)",
            rcond,
        });
    }
    // Householder QR of [col, I]: the first m columns of the square Q span range(col), the
    // other 2n its orthogonal complement.
    let mut aug = DMatrix::<f64>::zeros(ne, ne + mi);
    aug.view_mut((0, 0), (ne, mi)).copy_from(&col);
    aug.view_mut((0, mi), (ne, ne))
        .copy_from(&DMatrix::identity(ne, ne));
    let qf = aug.qr().q();
    let z = qf.columns(mi, 2 * n);
    let mut mx = DMatrix::<f64>::zeros(ne, 2 * n);
    mx.view_mut((0, 0), (n, n)).copy_from(a);
    mx.view_mut((n, 0), (n, n)).copy_from(&(-q));
    mx.view_mut((n, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    let mut nx = DMatrix::<f64>::zeros(ne, 2 * n);
    nx.view_mut((0, 0), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    nx.view_mut((n, n), (n, n)).copy_from(&a.transpose());
    nx.view_mut((2 * n, n), (mi, n))
        .copy_from(&(-b.transpose()));
    Ok((z.transpose() * mx, z.transpose() * nx))
}

/// Solution for an `R` without Cholesky factor (singular or indefinite): the sign function of
/// the Cayley transform of the compressed extended pencil ([`compressed_pencil`]), then
/// Newton-Hewer refinement with `R + Bᵀ X B` formed explicitly.
fn dare_extended_sign(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let (f, e) = compressed_pencil(a, b, q, r)?;
    // det(M - λ N) = ± det(R + Bᵀ X B) det(A_c - λ I) det(I - λ A_cᵀ) for a stabilizing X
    // (module docs): a singular pencil has no stabilizing X with R + Bᵀ X B invertible.
    let rc = PENCIL_PROBES
        .iter()
        .map(|&lam| relative_smin(&f - &e * lam))
        .fold(0.0, f64::max);
    if rc <= PENCIL_SINGULAR_TOL {
        return Err(LtiError::Singular {
            what: "dare: the extended symplectic pencil (no stabilizing X with R + B^T X B \
                   invertible)",
            rcond: rc,
        });
    }
    let mut x = pencil_stable_graph(&f, &e)?;
    newton_hewer(&mut x, |x| dare_residual_general(a, b, r, q, x));
    Ok(x)
}

/// Stabilizing solution `X` of the discrete algebraic Riccati equation
/// **`Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q = 0`** (scipy `solve_discrete_are`
/// convention), i.e. the symmetric solution for which `A - B (R + Bᵀ X B)⁻¹ Bᵀ X A` is Schur
/// stable (all eigenvalues inside the unit circle).
///
/// `A` is n x n (may be singular), `B` n x m, `Q` n x n symmetric (normally `≥ 0`), `R` m x m
/// symmetric: positive definite, or singular / indefinite provided `R + Bᵀ X B` is positive
/// definite at the solution (e.g. `R = 0` with `B` of full column rank and `X > 0`; DAREX 3
/// and 4). `(A, B)` needs to be stabilizable only. Method (module docs): for `R > 0` the
/// matrix sign function of the Cayley transform of the symplectic pencil with the factored
/// input `B R^(-1/2)`; otherwise the same on the extended pencil compressed by a QR
/// factorization; then Newton-Hewer refinement.
///
/// # Errors
/// - [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`] for bad input;
/// - [`LtiError::NotSymmetric`] (`Q`, `R`);
/// - [`LtiError::NotStabilizable`]: an uncontrollable mode with `|λ| ≥ 1`;
/// - [`LtiError::NotDetectable`]: an unobservable mode of `(Q, A)` on the unit circle;
/// - [`LtiError::UnitCircleEigenvalues`]: the symplectic pencil has eigenvalues on the unit
///   circle (e.g. an indefinite `Q`, or an indefinite `R`);
/// - [`LtiError::NoConvergence`], [`LtiError::Singular`]: the sign iteration failed or the
///   stable subspace is not the graph of a matrix; for an `R` that is not positive definite
///   also [`LtiError::Singular`] when `[B; R]` is rank deficient or the extended pencil is
///   singular (no stabilizing solution with `R + Bᵀ X B` invertible, e.g. an input that does
///   not change the cost);
/// - [`LtiError::Residual`]: relative residual ([`dare_residual`]) above [`RESIDUAL_TOL`];
/// - [`LtiError::NotDefinite`] (`dare: R + B^T X B`): `R` is not positive definite and
///   `R + Bᵀ X B` is not positive definite at the solution (an `n = 0` problem has `X` empty,
///   so `R` itself must be positive definite);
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
/// // r = 0 (a free input): x = a² x - a² x + q, so x = q, and the closed loop is a - b k = 0.
/// let x = dare(&one(2.0), &one(1.0), &one(1.0), &one(0.0)).unwrap();
/// assert!((x[(0, 0)] - 1.0).abs() < 1e-14);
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
    let q = checked_weights(&names, a, b, q, r)?;
    let factored = input_factor(b, r, names.r).ok();
    if a.nrows() == 0 {
        return match factored {
            Some(_) => Ok(DMatrix::zeros(0, 0)),
            None => Err(NOT_DEFINITE_GRAM),
        };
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

    let (x, acl) = match factored {
        Some(bt) => {
            let btb = input_factor(&bb, r, "dare: R")?;
            let xb = dare_cayley_sign(&ab, &btb, &qb)?;
            let mut x = unbalance(xb, &d);
            let res = newton_hewer(&mut x, |x| dare_residual_factored(a, &bt, &q, x));
            check_residual(res)?;
            let (_, _, acl) = dare_residual_factored(a, &bt, &q, &x).ok_or(SINGULAR_GRAM)?;
            (x, acl)
        }
        None => {
            let xb = dare_extended_sign(&ab, &bb, &qb, r)?;
            let mut x = unbalance(xb, &d);
            let res = newton_hewer(&mut x, |x| dare_residual_general(a, b, r, &q, x));
            check_residual(res)?;
            let (_, _, acl) = dare_residual_general(a, b, r, &q, &x).ok_or(SINGULAR_GRAM)?;
            if symmetrized(&(r + b.transpose() * &x * b))
                .cholesky()
                .is_none()
            {
                return Err(NOT_DEFINITE_GRAM);
            }
            (x, acl)
        }
    };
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

/// `R + Bᵀ X B` singular at the computed solution.
const SINGULAR_GRAM: LtiError = LtiError::Singular {
    what: "dare: R + B^T X B",
    rcond: 0.0,
};
/// `R + Bᵀ X B` not positive definite at the computed solution.
const NOT_DEFINITE_GRAM: LtiError = LtiError::NotDefinite {
    what: "dare: R + B^T X B",
    kind: "",
};

/// The final relative residual check: at most [`RESIDUAL_TOL`] (`NaN` fails).
fn check_residual(res: f64) -> Result<(), LtiError> {
    if res.is_nan() || res > RESIDUAL_TOL {
        return Err(LtiError::Residual {
            what: "discrete algebraic Riccati equation",
            residual: res,
            tol: RESIDUAL_TOL,
        });
    }
    Ok(())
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
    fn compressed_pencil_deflates_the_solution() {
        // DAREX 4: exact X = Q, K = (R + Bᵀ X B)⁻¹ Bᵀ X A, F [I; X] = E [I; X] (A - B K).
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 2.0, 1.0]);
        let q = DMatrix::from_row_slice(2, 2, &[-4.0, -4.0, -4.0, 7.0]) / 11.0;
        let r = DMatrix::from_row_slice(2, 2, &[9.0, 3.0, 3.0, 1.0]);
        let (f, e) = compressed_pencil(&a, &b, &q, &r).unwrap();
        let k = (&r + b.transpose() * &q * &b)
            .lu()
            .solve(&(b.transpose() * &q * &a))
            .unwrap();
        let acl = &a - &b * k;
        let mut v = DMatrix::zeros(4, 2);
        v.view_mut((0, 0), (2, 2))
            .copy_from(&DMatrix::identity(2, 2));
        v.view_mut((2, 0), (2, 2)).copy_from(&q);
        let defect = (&f * &v - &e * &v * &acl).norm();
        assert!(defect <= 1e-14, "{defect:e}");
        // The pencil has n = 2 eigenvalues at infinity: E is singular (rank 2n - 2).
        let sv = e.svd(false, false).singular_values;
        let zero = sv.iter().filter(|&&s| s <= 1e-15 * sv.max()).count();
        assert_eq!(zero, 2, "{sv}");
    }

    #[test]
    fn undetectable_unstable_mode_still_stabilized() {
        // a = 2, b = 1, q = 0, r = 1: x² = 3x, the stabilizing root is x = 3 (closed loop 0.5).
        let x = dare(&one(2.0), &one(1.0), &one(0.0), &one(1.0)).unwrap();
        assert!((x[(0, 0)] - 3.0).abs() <= 1e-13);
    }
}

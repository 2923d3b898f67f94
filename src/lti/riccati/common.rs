//! Helpers shared by the continuous and discrete Riccati solvers: input checks, the factored
//! input weight `B̃ = B L⁻ᵀ`, balancing, the PBH rank test and pole sorting.

use nalgebra::{Complex, DMatrix, SVD};

use super::super::LtiError;
use super::super::error::{check_finite, check_shape, check_square};

/// Relative asymmetry `‖M - Mᵀ‖_F / ‖M‖_F` tolerated for weights and covariances.
pub(super) const SYMMETRY_TOL: f64 = 1e-12;
/// PBH rank test: rank deficient when `σ_min ≤ PBH_TOL · ‖[A - λI, B]‖_F` (after
/// equilibration, see [`pbh_failing_mode`]).
const PBH_TOL: f64 = 1e-8;

/// Checks `‖M - Mᵀ‖_F ≤ SYMMETRY_TOL ‖M‖_F`.
pub(super) fn check_symmetric(what: &'static str, m: &DMatrix<f64>) -> Result<(), LtiError> {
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

/// The names a Riccati solver gives its arguments in errors (`care: A`, `dare: R`, ...).
pub(super) struct ArgNames {
    pub(super) a: &'static str,
    pub(super) b: &'static str,
    pub(super) q: &'static str,
    pub(super) r: &'static str,
}

/// The argument checks shared by `care` and `dare`: shapes (`A` n x n, `B` n x m, `Q` n x n,
/// `R` m x m), finite entries, symmetric `Q` and `R`, `R` positive definite. Returns the
/// input factor `B̃ = B L⁻ᵀ` ([`input_factor`]) and the symmetrized `Q`.
pub(super) fn checked_problem(
    names: &ArgNames,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LtiError> {
    let q = checked_weights(names, a, b, q, r)?;
    let bt = input_factor(b, r, names.r)?;
    Ok((bt, q))
}

/// [`checked_problem`] without the definiteness of `R`: shapes, finite entries, symmetric `Q`
/// and `R`. Returns the symmetrized `Q`.
pub(super) fn checked_weights(
    names: &ArgNames,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    check_square(names.a, a)?;
    let n = a.nrows();
    check_shape(names.b, b, n, b.ncols())?;
    let m = b.ncols();
    check_shape(names.q, q, n, n)?;
    check_shape(names.r, r, m, m)?;
    check_finite(names.a, a)?;
    check_finite(names.b, b)?;
    check_finite(names.q, q)?;
    check_finite(names.r, r)?;
    check_symmetric(names.q, q)?;
    check_symmetric(names.r, r)?;
    Ok(symmetrized(q))
}

/// `(M + Mᵀ) / 2`.
pub(super) fn symmetrized(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// `B̃ = B L⁻ᵀ` with `R = L Lᵀ` (Cholesky of the symmetrized `R`), so that
/// `G = B R⁻¹ Bᵀ = B̃ B̃ᵀ`.
pub(super) fn input_factor(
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

/// Balanced coordinates `x = D x̃` of a Riccati problem (`D` from Parlett-Reinsch balancing
/// of `A`, powers of 2, so the change of variables is exact): returns
/// `(Ã, B̃, Q̃, d) = (D⁻¹ A D, D⁻¹ B, D Q D, diag(D))`. The solution maps back as
/// `X = D⁻¹ X̃ D⁻¹` ([`unbalance`]).
pub(super) fn balanced(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut ab = a.clone();
    let d = crate::lti::dense::balance_in_place(&mut ab);
    let mut bb = b.clone();
    let mut qb = q.clone();
    for i in 0..n {
        bb.row_mut(i).scale_mut(1.0 / d[i]);
        qb.row_mut(i).scale_mut(d[i]);
        qb.column_mut(i).scale_mut(d[i]);
    }
    (ab, bb, qb, d.iter().copied().collect())
}

/// `X = D⁻¹ X̃ D⁻¹` (exact: `D` holds powers of 2).
pub(super) fn unbalance(mut x: DMatrix<f64>, d: &[f64]) -> DMatrix<f64> {
    for (i, di) in d.iter().enumerate() {
        x.row_mut(i).scale_mut(1.0 / di);
        x.column_mut(i).scale_mut(1.0 / di);
    }
    x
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

/// An eigenvalue formatted as `re` or `re ± im i`.
pub(super) fn format_mode(l: Complex<f64>) -> String {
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

/// Equilibrates a complex matrix by exact row and column scalings (powers of 2) so that
/// every nonzero row and column has an infinity norm in `[1/2, 2)` or close to it. Row and
/// column scalings do not change the rank, so the PBH decision on the result is invariant
/// under diagonal changes of state and input coordinates.
fn equilibrate(m: &mut DMatrix<Complex<f64>>) {
    let pow2 = |v: f64| 2f64.powi(-(v.log2().round() as i32));
    for _ in 0..8 {
        let mut changed = false;
        for i in 0..m.nrows() {
            let s = m.row(i).iter().map(|z| z.norm()).fold(0.0, f64::max);
            if s > 0.0 && s.is_finite() {
                let f = pow2(s);
                if f != 1.0 {
                    m.row_mut(i).scale_mut(f);
                    changed = true;
                }
            }
        }
        for j in 0..m.ncols() {
            let s = m.column(j).iter().map(|z| z.norm()).fold(0.0, f64::max);
            if s > 0.0 && s.is_finite() {
                let f = pow2(s);
                if f != 1.0 {
                    m.column_mut(j).scale_mut(f);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// PBH test: every eigenvalue `λ` of `A` selected by `at_risk` must have
/// `rank [A - λI, B] = n`. The rank is decided on the row- and column-equilibrated matrix
/// (σ_min ≤ `PBH_TOL` times its Frobenius norm), so a controllable but badly scaled pair is
/// not mistaken for an uncontrollable one. Returns the first offending mode.
pub(super) fn pbh_failing_mode(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    eig: &[Complex<f64>],
    at_risk: impl Fn(Complex<f64>) -> bool,
) -> Result<Option<Complex<f64>>, LtiError> {
    let n = a.nrows();
    let m = b.ncols();
    for &l in eig {
        // Conjugate pairs give the same singular values: test Im ≥ 0 only.
        if !at_risk(l) || l.im < 0.0 {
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
        equilibrate(&mut mat);
        let nrm = mat.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let smin = min_singular_value(mat).ok_or(LtiError::NoConvergence {
            what: "complex SVD of the PBH test",
            iterations: 10_000,
        })?;
        if smin <= PBH_TOL * nrm {
            return Ok(Some(l));
        }
    }
    Ok(None)
}

/// Poles sorted by real part, then imaginary part.
pub(super) fn sorted_poles(mut p: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    p.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    p
}

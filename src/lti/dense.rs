//! Small dense-matrix routines used by the LTI code: block assembly (`[x; y]`, `[x, y]`,
//! `diag(x, y)`), the matrix 1-norm, an inverse refused below reciprocal condition
//! `1 / (‖M‖_1 ‖M^-1‖_1) < n * eps`, eigenvalues through the real Schur form of the balanced
//! matrix, and the powers-of-two diagonal balancing of `[A B; C 0]` (LAPACK `gebal`, job `'S'`).

use nalgebra::{Complex, DMatrix};

use super::LtiError;

/// Iteration cap of the Schur (QR) iteration, per state.
const SCHUR_ITER_PER_STATE: usize = 100;
/// Cap on the sweeps of the balancing iteration.
const BALANCE_MAX_SWEEPS: usize = 100;

/// `[x; y]` (same column count).
pub(crate) fn stack_rows(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    debug_assert_eq!(x.ncols(), y.ncols());
    let mut out = DMatrix::zeros(x.nrows() + y.nrows(), x.ncols());
    out.view_mut((0, 0), x.shape()).copy_from(x);
    out.view_mut((x.nrows(), 0), y.shape()).copy_from(y);
    out
}

/// `[x, y]` (same row count).
pub(crate) fn stack_cols(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    debug_assert_eq!(x.nrows(), y.nrows());
    let mut out = DMatrix::zeros(x.nrows(), x.ncols() + y.ncols());
    out.view_mut((0, 0), x.shape()).copy_from(x);
    out.view_mut((0, x.ncols()), y.shape()).copy_from(y);
    out
}

/// `diag(x, y)`.
pub(crate) fn block_diag(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(x.nrows() + y.nrows(), x.ncols() + y.ncols());
    out.view_mut((0, 0), x.shape()).copy_from(x);
    out.view_mut(x.shape(), y.shape()).copy_from(y);
    out
}

/// Matrix 1-norm (largest absolute column sum).
pub(crate) fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Inverse of a square matrix with a reciprocal-condition check
/// (`rcond = 1 / (||M||_1 ||M^-1||_1)`; singular if below `n * eps` or not finite).
pub(crate) fn inverse_checked(
    what: &'static str,
    m: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    let n = m.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let inv = m
        .clone()
        .lu()
        .try_inverse()
        .ok_or(LtiError::Singular { what, rcond: 0.0 })?;
    let rcond = 1.0 / (norm1(m) * norm1(&inv));
    if !(rcond.is_finite() && rcond >= (n as f64) * f64::EPSILON)
        || inv.iter().any(|x| !x.is_finite())
    {
        return Err(LtiError::Singular {
            what,
            rcond: if rcond.is_finite() { rcond } else { 0.0 },
        });
    }
    Ok(inv)
}

/// Eigenvalues of a square matrix through the real Schur form of its balanced version.
pub(crate) fn eigenvalues(
    what: &'static str,
    a: &DMatrix<f64>,
) -> Result<Vec<Complex<f64>>, LtiError> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut ab = a.clone();
    let t = balance_scaling(a, &DMatrix::zeros(n, 0), &DMatrix::zeros(0, n));
    apply_diag_scaling(
        &mut ab,
        &mut DMatrix::zeros(n, 0),
        &mut DMatrix::zeros(0, n),
        &t,
    );
    let max_iter = SCHUR_ITER_PER_STATE * n.max(1);
    let schur =
        super::schur::schur_with_fallback(&ab, max_iter).ok_or(LtiError::NoConvergence {
            what,
            iterations: max_iter,
        })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// Powers-of-two state scaling `t` (x = diag(t) z) balancing `[A B; C 0]` state by state.
pub(crate) fn balance_scaling(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> Vec<f64> {
    const RADIX: f64 = 2.0;
    const FACTOR: f64 = 0.95;
    let n = a.nrows();
    let mut t = vec![1.0; n];
    let mut a = a.clone();
    let mut b = b.clone();
    let mut c = c.clone();
    let sfmin = f64::MIN_POSITIVE / f64::EPSILON;
    let sfmin2 = sfmin * RADIX;
    let sfmax2 = 1.0 / sfmin2;
    for _sweep in 0..BALANCE_MAX_SWEEPS {
        let mut converged = true;
        for i in 0..n {
            // Off-diagonal 2-norms of column i of [A; C] and row i of [A B].
            let mut csq = 0.0;
            let mut ca: f64 = 0.0;
            for k in 0..n {
                if k != i {
                    csq += a[(k, i)] * a[(k, i)];
                }
                ca = ca.max(a[(k, i)].abs());
            }
            for k in 0..c.nrows() {
                csq += c[(k, i)] * c[(k, i)];
                ca = ca.max(c[(k, i)].abs());
            }
            let mut rsq = 0.0;
            let mut ra: f64 = 0.0;
            for k in 0..n {
                if k != i {
                    rsq += a[(i, k)] * a[(i, k)];
                }
                ra = ra.max(a[(i, k)].abs());
            }
            for k in 0..b.ncols() {
                rsq += b[(i, k)] * b[(i, k)];
                ra = ra.max(b[(i, k)].abs());
            }
            let (mut cn, mut rn) = (csq.sqrt(), rsq.sqrt());
            if cn == 0.0 || rn == 0.0 || !cn.is_finite() || !rn.is_finite() {
                continue;
            }
            let s = cn + rn;
            let mut f: f64 = 1.0;
            let mut g = rn / RADIX;
            while cn < g && f.max(cn).max(ca) < sfmax2 && rn.min(g).min(ra) > sfmin2 {
                f *= RADIX;
                cn *= RADIX;
                ca *= RADIX;
                rn /= RADIX;
                g /= RADIX;
                ra /= RADIX;
            }
            g = cn / RADIX;
            while g >= rn && rn.max(ra) < sfmax2 && f.min(cn).min(g).min(ca) > sfmin2 {
                f /= RADIX;
                cn /= RADIX;
                g /= RADIX;
                ca /= RADIX;
                rn *= RADIX;
                ra *= RADIX;
            }
            if cn + rn >= FACTOR * s {
                continue;
            }
            t[i] *= f;
            converged = false;
            // Column i times f, row i divided by f.
            for k in 0..n {
                a[(k, i)] *= f;
            }
            for k in 0..c.nrows() {
                c[(k, i)] *= f;
            }
            for k in 0..n {
                a[(i, k)] /= f;
            }
            for k in 0..b.ncols() {
                b[(i, k)] /= f;
            }
        }
        if converged {
            break;
        }
    }
    t
}

/// Applies `x = diag(t) z`: `A <- T^-1 A T`, `B <- T^-1 B`, `C <- C T`.
pub(crate) fn apply_diag_scaling(
    a: &mut DMatrix<f64>,
    b: &mut DMatrix<f64>,
    c: &mut DMatrix<f64>,
    t: &[f64],
) {
    let n = a.nrows();
    for j in 0..n {
        for i in 0..n {
            a[(i, j)] *= t[j] / t[i];
        }
    }
    for i in 0..n {
        for k in 0..b.ncols() {
            b[(i, k)] /= t[i];
        }
        for k in 0..c.nrows() {
            c[(k, i)] *= t[i];
        }
    }
}

/// Largest entry magnitude for which Parlett-Reinsch balancing is run: nalgebra's
/// `balance_parlett_reinsch` sums squares of entries, and beyond `sqrt(f64::MAX) ≈ 1.3e154`
/// those overflow and its loop never ends (found with `care(-1, 1e150, 1, 1)`, whose
/// Hamiltonian has an entry of `1e300`).
pub(crate) const BALANCE_ENTRY_LIMIT: f64 = 1e150;

/// Parlett-Reinsch balancing in place (nalgebra's), returning the diagonal scaling `D` with
/// `m_balanced = D⁻¹ m D`; a matrix with an entry beyond [`BALANCE_ENTRY_LIMIT`] is left as
/// it is (`D = I`), so that the balancing always terminates.
pub(crate) fn balance_in_place(m: &mut DMatrix<f64>) -> nalgebra::DVector<f64> {
    if m.iter()
        .any(|v| v.is_nan() || v.abs() > BALANCE_ENTRY_LIMIT)
    {
        return nalgebra::DVector::from_element(m.nrows(), 1.0);
    }
    nalgebra::linalg::balancing::balance_parlett_reinsch(m)
}

//! Sylvester and Lyapunov equations by the Bartels-Stewart method.
//!
//! # Equations and sign conventions
//!
//! | function | equation solved | convention of |
//! |---|---|---|
//! | [`sylvester`]`(a, b, c)` | `A X + X B = C` | scipy `solve_sylvester`, MATLAB `sylvester` |
//! | [`lyap`]`(a, q)` | **`A X + X Aᵀ + Q = 0`** | MATLAB `lyap` (note the `+ Q`) |
//! | [`dlyap`]`(a, q)` | **`A X Aᵀ - X + Q = 0`** | MATLAB `dlyap`, scipy `solve_discrete_lyapunov` |
//!
//! **Beware the sign and the transpose of [`lyap`].** It solves `A X + X Aᵀ = -Q` (the
//! controllability-Gramian form). scipy's `solve_continuous_lyapunov(a, q)` solves
//! `A X + X Aᴴ = Q` instead, i.e. `lyap(a, q) == solve_continuous_lyapunov(a, -q)`.
//! The observability form `Aᵀ P + P A = -Q` (the paper's Remark 1, whose `P` enters the
//! matching condition `P B_u = Cᵀ Fᵀ` of the adaptive law) is `lyap(&a.transpose(), &q)`.
//!
//! # Method
//!
//! Coefficients are first balanced (Parlett-Reinsch diagonal similarity by powers of 2, so
//! the change of variables is exact), which keeps badly scaled realizations (controller-
//! canonical forms with entries ~1e12) solvable; residuals are checked in the original
//! coordinates. Then Bartels and Stewart (1972): reduce the coefficients to real Schur form `A = U Tₐ Uᵀ`
//! (upper quasi-triangular `Tₐ`, orthogonal `U`), transform the right-hand side, solve the
//! quasi-triangular equation block by block (1x1 and 2x2 diagonal blocks, each block
//! equation a Kronecker system of at most 4 unknowns), and transform back. The Schur form
//! comes from nalgebra's `Schur::try_new` (unordered, iteration-limited). Cost `O(n³)`.
//!
//! Every solution is checked: equations whose operator is (numerically) singular
//! (eigenvalues `λᵢ(A) + μⱼ(B) ≈ 0`, or `λᵢ μⱼ ≈ 1` for [`dlyap`]) return
//! [`LtiError::NoUniqueSolution`], and a relative residual above [`RESIDUAL_TOL`] returns
//! [`LtiError::Residual`].

use nalgebra::{Complex, DMatrix};

use super::LtiError;
use super::error::{check_finite, check_shape, check_square};
pub(crate) use super::schur::eigenvalues;
use super::schur::{quasi_triangular_eigenvalues, real_schur, schur_blocks};

/// Tolerance on the relative residuals checked by [`sylvester`], [`lyap`] and [`dlyap`].
///
/// For `lyap` the relative residual is `‖A X + X Aᵀ + Q‖_F / (2 ‖A‖_F ‖X‖_F + ‖Q‖_F)`;
/// Bartels-Stewart is backward stable in this sense, so values near `n · 1e-16` are usual.
pub const RESIDUAL_TOL: f64 = 1e-10;

/// Eigenvalue sums `|λ + μ|` at or below `SEPARATION_TOL · (‖A‖_F + ‖B‖_F)` are treated
/// as zero (singular Sylvester operator).
const SEPARATION_TOL: f64 = 1e3 * f64::EPSILON;

/// Parlett-Reinsch balancing `m = D m̃ D⁻¹` (`D` diagonal, powers of 2, so exact).
/// Returns `(m̃, d)`.
fn balanced(m: &DMatrix<f64>) -> (DMatrix<f64>, Vec<f64>) {
    let mut mb = m.clone();
    let d = crate::lti::dense::balance_in_place(&mut mb);
    (mb, d.iter().copied().collect())
}

/// `diag(l) m diag(r)` (for powers of 2 exact).
fn scale_rows_cols(m: &DMatrix<f64>, l: &[f64], r: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * l[i] * r[j])
}

fn recip(d: &[f64]) -> Vec<f64> {
    d.iter().map(|v| 1.0 / v).collect()
}

/// Solves the small dense system `k x = r` (at most 4x4) by full-pivot LU.
fn solve_small(k: DMatrix<f64>, r: &mut DMatrix<f64>, what: &'static str) -> Result<(), LtiError> {
    let lu = k.full_piv_lu();
    if !lu.solve_mut(r) || !r.iter().all(|v| v.is_finite()) {
        return Err(LtiError::NoUniqueSolution { what });
    }
    Ok(())
}

/// Solves `Ta Y + Y Tbᵀ = F` for upper quasi-triangular `Ta` (n x n) and `Tb` (m x m).
/// Blocks are processed from the bottom-right corner upwards and leftwards.
fn solve_quasi_triangular_sylvester(
    ta: &DMatrix<f64>,
    tb: &DMatrix<f64>,
    f: &DMatrix<f64>,
    what: &'static str,
) -> Result<DMatrix<f64>, LtiError> {
    let n = ta.nrows();
    let m = tb.nrows();
    let mut y = DMatrix::<f64>::zeros(n, m);
    let ba = schur_blocks(ta);
    let bb = schur_blocks(tb);
    for &(k, p) in ba.iter().rev() {
        for &(l, q) in bb.iter().rev() {
            // rhs = F_kl - Ta[k, k+p..] Y[k+p.., l] - Y[k, l+q..] Tb[l, l+q..]ᵀ
            let mut rhs = f.view((k, l), (p, q)).clone_owned();
            let ka = k + p;
            if ka < n {
                rhs -= ta.view((k, ka), (p, n - ka)) * y.view((ka, l), (n - ka, q));
            }
            let lb = l + q;
            if lb < m {
                rhs -= y.view((k, lb), (p, m - lb)) * tb.view((l, lb), (q, m - lb)).transpose();
            }
            let blk = if p == 1 && q == 1 {
                let d = ta[(k, k)] + tb[(l, l)];
                if d == 0.0 {
                    return Err(LtiError::NoUniqueSolution { what });
                }
                DMatrix::from_element(1, 1, rhs[(0, 0)] / d)
            } else {
                // vec(Taa Y + Y Tbbᵀ) = (I_q ⊗ Taa + Tbb ⊗ I_p) vec(Y), column-major vec.
                let taa = ta.view((k, k), (p, p));
                let tbb = tb.view((l, l), (q, q));
                let mut kron = DMatrix::<f64>::zeros(p * q, p * q);
                for jb in 0..q {
                    for ia in 0..p {
                        for ja in 0..p {
                            kron[(jb * p + ia, jb * p + ja)] += taa[(ia, ja)];
                        }
                        for jb2 in 0..q {
                            kron[(jb * p + ia, jb2 * p + ia)] += tbb[(jb, jb2)];
                        }
                    }
                }
                let mut r = DMatrix::from_column_slice(p * q, 1, rhs.as_slice());
                solve_small(kron, &mut r, what)?;
                DMatrix::from_column_slice(p, q, r.as_slice())
            };
            y.view_mut((k, l), (p, q)).copy_from(&blk);
        }
    }
    Ok(y)
}

/// Checks that no eigenvalue sum `λᵢ + μⱼ` vanishes (relative to `scale`).
fn check_separation(
    la: &[Complex<f64>],
    lb: &[Complex<f64>],
    scale: f64,
    what: &'static str,
) -> Result<(), LtiError> {
    let tol = SEPARATION_TOL * scale.max(f64::MIN_POSITIVE);
    for a in la {
        for b in lb {
            if (a + b).norm() <= tol {
                return Err(LtiError::NoUniqueSolution { what });
            }
        }
    }
    Ok(())
}

fn residual_check(what: &'static str, residual: f64) -> Result<(), LtiError> {
    if residual.is_finite() && residual <= RESIDUAL_TOL {
        Ok(())
    } else {
        Err(LtiError::Residual {
            what,
            residual,
            tol: RESIDUAL_TOL,
        })
    }
}

/// Relative residual of `A X + X B = C`:
/// `‖A X + X B - C‖_F / ((‖A‖_F + ‖B‖_F) ‖X‖_F + ‖C‖_F)` (0 for an all-zero problem).
pub fn sylvester_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let res = a * x + x * b - c;
    let den = (a.norm() + b.norm()) * x.norm() + c.norm();
    if den == 0.0 { 0.0 } else { res.norm() / den }
}

/// Relative residual of `A X + X Aᵀ + Q = 0`:
/// `‖A X + X Aᵀ + Q‖_F / (2 ‖A‖_F ‖X‖_F + ‖Q‖_F)` (0 for an all-zero problem).
pub fn lyap_residual(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let res = a * x + x * a.transpose() + q;
    let den = 2.0 * a.norm() * x.norm() + q.norm();
    if den == 0.0 { 0.0 } else { res.norm() / den }
}

/// Relative residual of `A X Aᵀ - X + Q = 0`:
/// `‖A X Aᵀ - X + Q‖_F / ((‖A‖_F² + 1) ‖X‖_F + ‖Q‖_F)` (0 for an all-zero problem).
pub fn dlyap_residual(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let res = a * x * a.transpose() - x + q;
    let an = a.norm();
    let den = (an * an + 1.0) * x.norm() + q.norm();
    if den == 0.0 { 0.0 } else { res.norm() / den }
}

fn is_symmetric(q: &DMatrix<f64>) -> bool {
    let n = q.nrows();
    (0..n).all(|j| (0..j).all(|i| q[(i, j)] == q[(j, i)]))
}

fn symmetrize(x: &mut DMatrix<f64>) {
    let n = x.nrows();
    for j in 0..n {
        for i in 0..j {
            let v = 0.5 * (x[(i, j)] + x[(j, i)]);
            x[(i, j)] = v;
            x[(j, i)] = v;
        }
    }
}

/// Solves the Sylvester equation **`A X + X B = C`** (scipy `solve_sylvester` convention)
/// for `A` (n x n), `B` (m x m), `C` (n x m), by Bartels-Stewart on the real Schur forms of
/// `A` and `Bᵀ`.
///
/// A unique solution exists iff no eigenvalue of `A` equals an eigenvalue of `-B`.
///
/// # Errors
/// [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`];
/// [`LtiError::NoUniqueSolution`] when `λᵢ(A) + μⱼ(B) ≈ 0`; [`LtiError::NoConvergence`]
/// from the Schur iteration; [`LtiError::Residual`] when [`sylvester_residual`] exceeds
/// [`RESIDUAL_TOL`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::sylvester;
/// let a = DMatrix::from_row_slice(1, 1, &[2.0]);
/// let b = DMatrix::from_row_slice(1, 1, &[3.0]);
/// let c = DMatrix::from_row_slice(1, 1, &[10.0]);
/// let x = sylvester(&a, &b, &c).unwrap();
/// assert!((x[(0, 0)] - 2.0).abs() < 1e-15); // (2 + 3) x = 10
/// ```
pub fn sylvester(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    const WHAT: &str = "Sylvester equation A X + X B = C";
    check_square("sylvester: A", a)?;
    check_square("sylvester: B", b)?;
    check_shape("sylvester: C", c, a.nrows(), b.nrows())?;
    check_finite("sylvester: A", a)?;
    check_finite("sylvester: B", b)?;
    check_finite("sylvester: C", c)?;
    if a.nrows() == 0 || b.nrows() == 0 {
        return Ok(DMatrix::zeros(a.nrows(), b.nrows()));
    }
    // Balanced: A = Da Ã Da⁻¹, Bᵀ = Db B̃ᵀ Db⁻¹ (balancing Bᵀ), so with X̃ = Da⁻¹ X Db⁻¹:
    // Ã X̃ + X̃ B̃ = Da⁻¹ C Db⁻¹.
    let (ab, da) = balanced(a);
    let (btb, db) = balanced(&b.transpose());
    let (u, ta) = real_schur(&ab)?;
    // B̃ᵀ = V Tb Vᵀ  =>  B̃ = V Tbᵀ Vᵀ, and with Y = Uᵀ X̃ V: Ta Y + Y Tbᵀ = Uᵀ C̃ V.
    let (v, tb) = real_schur(&btb)?;
    check_separation(
        &quasi_triangular_eigenvalues(&ta),
        &quasi_triangular_eigenvalues(&tb),
        ab.norm() + btb.norm(),
        WHAT,
    )?;
    let f = u.transpose() * scale_rows_cols(c, &recip(&da), &recip(&db)) * &v;
    let y = solve_quasi_triangular_sylvester(&ta, &tb, &f, WHAT)?;
    let x = scale_rows_cols(&(&u * y * v.transpose()), &da, &db);
    residual_check(WHAT, sylvester_residual(a, b, c, &x))?;
    Ok(x)
}

/// Solves the continuous Lyapunov equation **`A X + X Aᵀ + Q = 0`** (MATLAB `lyap`
/// convention: note the `+ Q` and that `A` multiplies from the left).
///
/// - For the other form **`Aᵀ P + P A = -Q`** call `lyap(&a.transpose(), &q)`.
/// - scipy's `solve_continuous_lyapunov(a, q)` solves `A X + X Aᵀ = Q`: it equals
///   `lyap(a, -q)`.
///
/// For Hurwitz `A` and `Q ≥ 0` the solution is `X = ∫₀^∞ e^{At} Q e^{Aᵀt} dt ≥ 0`. A unique
/// solution exists iff `λᵢ(A) + λⱼ(A) ≠ 0` for all `i, j`. If `Q` is exactly symmetric the
/// returned `X` is exactly symmetric.
///
/// # Errors
/// [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`];
/// [`LtiError::NoUniqueSolution`] when `λᵢ(A) + λⱼ(A) ≈ 0` (e.g. an eigenvalue on the
/// imaginary axis); [`LtiError::NoConvergence`] from the Schur iteration;
/// [`LtiError::Residual`] when [`lyap_residual`] exceeds [`RESIDUAL_TOL`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::lyap;
/// // x' = -2 x + w, E[w w'] = 4: steady-state variance X = 4 / (2 * 2) = 1.
/// let a = DMatrix::from_row_slice(1, 1, &[-2.0]);
/// let q = DMatrix::from_row_slice(1, 1, &[4.0]);
/// let x = lyap(&a, &q).unwrap();
/// assert!((x[(0, 0)] - 1.0).abs() < 1e-15);
/// ```
pub fn lyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
    lyap_impl(a, q, true)
}

/// [`lyap`] without the separation and residual checks, for the defect corrections of the
/// Riccati Newton steps: near-imaginary-axis closed loops make the operator nearly singular,
/// the correction is then ill-conditioned but still useful, and the caller accepts it only
/// if the Riccati residual decreases. Exactly singular pivots are still errors.
pub(crate) fn lyap_correction(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    lyap_impl(a, q, false)
}

fn lyap_impl(a: &DMatrix<f64>, q: &DMatrix<f64>, checked: bool) -> Result<DMatrix<f64>, LtiError> {
    const WHAT: &str = "Lyapunov equation A X + X A^T + Q = 0";
    check_square("lyap: A", a)?;
    let n = a.nrows();
    check_shape("lyap: Q", q, n, n)?;
    check_finite("lyap: A", a)?;
    check_finite("lyap: Q", q)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    // Balanced: A = D Ã D⁻¹, X̃ = D⁻¹ X D⁻¹:  Ã X̃ + X̃ Ãᵀ + D⁻¹ Q D⁻¹ = 0.
    let (ab, d) = balanced(a);
    let di = recip(&d);
    let (u, t) = real_schur(&ab)?;
    if checked {
        let eig = quasi_triangular_eigenvalues(&t);
        check_separation(&eig, &eig, 2.0 * ab.norm(), WHAT)?;
    }
    // Ã = U T Uᵀ, Y = Uᵀ X̃ U:  T Y + Y Tᵀ = -Uᵀ Q̃ U.
    let f = -(u.transpose() * scale_rows_cols(q, &di, &di) * &u);
    let y = solve_quasi_triangular_sylvester(&t, &t, &f, WHAT)?;
    let mut x = scale_rows_cols(&(&u * y * u.transpose()), &d, &d);
    if is_symmetric(q) {
        symmetrize(&mut x);
    }
    if checked {
        residual_check(WHAT, lyap_residual(a, q, &x))?;
    }
    Ok(x)
}

/// Solves the discrete Lyapunov (Stein) equation **`A X Aᵀ - X + Q = 0`** (MATLAB `dlyap`,
/// scipy `solve_discrete_lyapunov` convention).
///
/// For Schur-stable `A` (all `|λ| < 1`) the solution is `X = Σₖ Aᵏ Q (Aᵀ)ᵏ`. A unique
/// solution exists iff `λᵢ(A) λⱼ(A) ≠ 1` for all `i, j`. Method: Bartels-Stewart on the real
/// Schur form of `A`. If `Q` is exactly symmetric the returned `X` is exactly symmetric.
///
/// # Errors
/// [`LtiError::NotSquare`], [`LtiError::Dimension`], [`LtiError::NonFinite`];
/// [`LtiError::NoUniqueSolution`] when `λᵢ λⱼ ≈ 1` (e.g. an eigenvalue on the unit
/// circle); [`LtiError::NoConvergence`]; [`LtiError::Residual`] when [`dlyap_residual`]
/// exceeds [`RESIDUAL_TOL`].
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use dss_nn::lti::dlyap;
/// // x[k+1] = 0.5 x[k] + w[k], E[w²] = 3: variance X = 3 / (1 - 0.25) = 4.
/// let a = DMatrix::from_row_slice(1, 1, &[0.5]);
/// let q = DMatrix::from_row_slice(1, 1, &[3.0]);
/// let x = dlyap(&a, &q).unwrap();
/// assert!((x[(0, 0)] - 4.0).abs() < 1e-14);
/// ```
pub fn dlyap(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, LtiError> {
    dlyap_impl(a, q, true)
}

/// [`dlyap`] without the separation and residual checks, for the defect corrections of the
/// Newton-Hewer steps of the discrete Riccati solver (see [`lyap_correction`]).
pub(crate) fn dlyap_correction(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, LtiError> {
    dlyap_impl(a, q, false)
}

fn dlyap_impl(a: &DMatrix<f64>, q: &DMatrix<f64>, checked: bool) -> Result<DMatrix<f64>, LtiError> {
    const WHAT: &str = "discrete Lyapunov equation A X A^T - X + Q = 0";
    check_square("dlyap: A", a)?;
    let n = a.nrows();
    check_shape("dlyap: Q", q, n, n)?;
    check_finite("dlyap: A", a)?;
    check_finite("dlyap: Q", q)?;
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    // Balanced: A = D Ã D⁻¹, X̃ = D⁻¹ X D⁻¹:  Ã X̃ Ãᵀ - X̃ + D⁻¹ Q D⁻¹ = 0.
    let (ab, d) = balanced(a);
    let di = recip(&d);
    let (u, t) = real_schur(&ab)?;
    let eig = if checked {
        quasi_triangular_eigenvalues(&t)
    } else {
        Vec::new()
    };
    let tol = SEPARATION_TOL * (1.0 + ab.norm() * ab.norm());
    for li in &eig {
        for lj in &eig {
            if (li * lj - 1.0).norm() <= tol {
                return Err(LtiError::NoUniqueSolution { what: WHAT });
            }
        }
    }
    // T Y Tᵀ - Y = -F with F = Uᵀ Q U. Block (k, l), k and l descending:
    // Tkk Ykl Tllᵀ - Ykl = -Fkl - Σ_{(j,i) ≥ (k,l), ≠} Tkj Yji Tliᵀ.
    let f = u.transpose() * scale_rows_cols(q, &di, &di) * &u;
    let blocks = schur_blocks(&t);
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(k, p) in blocks.iter().rev() {
        let ka = k + p;
        // G = T[k, k+p..] Y[k+p.., :] uses only finished block rows.
        let g = if ka < n {
            t.view((k, ka), (p, n - ka)) * y.view((ka, 0), (n - ka, n))
        } else {
            DMatrix::zeros(p, n)
        };
        let tkk = t.view((k, k), (p, p)).clone_owned();
        for &(l, q_) in blocks.iter().rev() {
            // Σ_{j>k} Σ_{i≥l} Tkj Yji Tliᵀ = G[:, l..] T[l, l..]ᵀ (T[l, i<l] = 0).
            let mut rhs = -f.view((k, l), (p, q_)).clone_owned();
            rhs -= g.view((0, l), (p, n - l)) * t.view((l, l), (q_, n - l)).transpose();
            let lb = l + q_;
            if lb < n {
                rhs -= &tkk
                    * (y.view((k, lb), (p, n - lb)) * t.view((l, lb), (q_, n - lb)).transpose());
            }
            // vec(Tkk Y Tllᵀ - Y) = (Tll ⊗ Tkk - I) vec(Y).
            let tll = t.view((l, l), (q_, q_));
            let mut kron = DMatrix::<f64>::zeros(p * q_, p * q_);
            for jb in 0..q_ {
                for jb2 in 0..q_ {
                    for ia in 0..p {
                        for ja in 0..p {
                            kron[(jb * p + ia, jb2 * p + ja)] = tll[(jb, jb2)] * tkk[(ia, ja)];
                        }
                    }
                }
            }
            for d in 0..p * q_ {
                kron[(d, d)] -= 1.0;
            }
            let mut r = DMatrix::from_column_slice(p * q_, 1, rhs.as_slice());
            solve_small(kron, &mut r, WHAT)?;
            y.view_mut((k, l), (p, q_))
                .copy_from(&DMatrix::from_column_slice(p, q_, r.as_slice()));
        }
    }
    let mut x = scale_rows_cols(&(&u * y * u.transpose()), &d, &d);
    if is_symmetric(q) {
        symmetrize(&mut x);
    }
    if checked {
        residual_check(WHAT, dlyap_residual(a, q, &x))?;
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
    fn schur_reconstructs() {
        let a = m(
            4,
            4,
            &[
                1.0, 2.0, 0.0, -1.0, -3.0, 0.5, 1.0, 0.0, 0.0, 1.0, -2.0, 4.0, 1.0, 0.0, -1.0, 0.3,
            ],
        );
        let (u, t) = real_schur(&a).unwrap();
        assert!((&u * &t * u.transpose() - &a).norm() <= 1e-13 * a.norm());
        assert!((u.transpose() * &u - DMatrix::identity(4, 4)).norm() <= 1e-14);
        for j in 0..4 {
            for i in j + 2..4 {
                assert_eq!(t[(i, j)], 0.0);
            }
        }
    }

    #[test]
    fn scalar_lyap_closed_form() {
        // a x + x a + q = 0  =>  x = -q / (2a); for a = -3, q = 2: x = 1/3.
        let x = lyap(&m(1, 1, &[-3.0]), &m(1, 1, &[2.0])).unwrap();
        assert!((x[(0, 0)] - 1.0 / 3.0).abs() <= 1e-15);
    }

    #[test]
    fn two_by_two_lyap_by_hand() {
        // A = [[0, 1], [-2, -3]], Q = diag(0, 1). Solving A X + X Aᵀ + Q = 0 by hand with
        // X = [[x1, x2], [x2, x3]]: (1,1): 2 x2 = 0; (1,2): x3 - 2 x1 - 3 x2 = 0;
        // (2,2): -4 x2 - 6 x3 + 1 = 0  =>  x2 = 0, x3 = 1/6, x1 = 1/12.
        let a = m(2, 2, &[0.0, 1.0, -2.0, -3.0]);
        let q = m(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let x = lyap(&a, &q).unwrap();
        let want = m(2, 2, &[1.0 / 12.0, 0.0, 0.0, 1.0 / 6.0]);
        assert!((&x - &want).norm() <= 1e-15, "{x}");
        assert_eq!(x, x.transpose());
    }

    #[test]
    fn complex_pair_blocks() {
        // Eigenvalues -1 ± 2i (a 2x2 Schur block) and -0.5.
        let a = m(3, 3, &[-1.0, 2.0, 0.3, -2.0, -1.0, 0.1, 0.0, 0.4, -0.5]);
        let q = m(3, 3, &[2.0, 0.5, 0.0, 0.5, 1.0, 0.2, 0.0, 0.2, 3.0]);
        let x = lyap(&a, &q).unwrap();
        assert!(lyap_residual(&a, &q, &x) <= 1e-14);
        let x = dlyap(&(&a * 0.3), &q).unwrap();
        let rd = dlyap_residual(&(&a * 0.3), &q, &x);
        assert!(rd <= 1e-14, "{rd}");
        let b = m(2, 2, &[0.0, 3.0, -3.0, 1.0]);
        let c = m(3, 2, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let x = sylvester(&a, &b, &c).unwrap();
        assert!(sylvester_residual(&a, &b, &c, &x) <= 1e-14);
    }

    #[test]
    fn imaginary_axis_has_no_unique_solution() {
        let a = m(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let q = DMatrix::identity(2, 2);
        assert!(matches!(
            lyap(&a, &q),
            Err(LtiError::NoUniqueSolution { .. })
        ));
        assert!(matches!(
            dlyap(&m(1, 1, &[1.0]), &m(1, 1, &[1.0])),
            Err(LtiError::NoUniqueSolution { .. })
        ));
        assert!(matches!(
            sylvester(&m(1, 1, &[2.0]), &m(1, 1, &[-2.0]), &m(1, 1, &[1.0])),
            Err(LtiError::NoUniqueSolution { .. })
        ));
    }
}

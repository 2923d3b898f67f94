//! Cholesky kernels of the per-sample Newton and semi-implicit steps: `A = F Fᵀ` for a
//! symmetric positive definite `A` (only its lower triangle read), `F` lower triangular,
//! computed left-looking column by column (column `j` of `F` needs columns `0..j` only, so
//! a factorization can be spread over several samples in column slices of equal work), and
//! the two triangular solves `F z = b`, `Fᵀ x = z`.

use std::ops::Range;

/// A Cholesky pivot `a_jj - Σ_{k<j} f_jk²` that is not positive (or NaN): the matrix is not
/// (numerically) positive definite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("Cholesky pivot {index} is not positive: the matrix is not positive definite")]
pub(crate) struct NonPositivePivot {
    /// The column (and row) of the offending pivot.
    pub(crate) index: usize,
}

/// Left-looking Cholesky factorization of the columns `cols` of the symmetric positive
/// definite `A` (`n x n`, column-major in `a`, lower triangle used), in place: column `j`
/// becomes column `j` of the factor once columns `0..j` are, and `inv_diag[j]` the reciprocal
/// of its diagonal entry. Allocation-free.
///
/// # Errors
/// [`NonPositivePivot`] at the first column whose pivot is not positive (or NaN); the
/// columns before it are factored, the rest untouched.
#[inline(always)]
pub(crate) fn cholesky_in_place(
    a: &mut [f64],
    n: usize,
    inv_diag: &mut [f64],
    cols: Range<usize>,
) -> Result<(), NonPositivePivot> {
    debug_assert!(a.len() == n * n && inv_diag.len() == n && cols.end <= n);
    let s = a;
    for j in cols {
        // a[j.., j] -= sum_{k<j} a[j, k] a[j.., k], four columns k per pass over a[j.., j]
        let (head, tail) = s.split_at_mut(j * n);
        let dst = &mut tail[j..n];
        let mut k = 0;
        while k + 4 <= j {
            let c = [
                head[j + k * n],
                head[j + (k + 1) * n],
                head[j + (k + 2) * n],
                head[j + (k + 3) * n],
            ];
            let s0 = &head[k * n + j..k * n + n];
            let s1 = &head[(k + 1) * n + j..(k + 1) * n + n];
            let s2 = &head[(k + 2) * n + j..(k + 2) * n + n];
            let s3 = &head[(k + 3) * n + j..(k + 3) * n + n];
            for ((((d, a0), a1), a2), a3) in dst.iter_mut().zip(s0).zip(s1).zip(s2).zip(s3) {
                *d -= c[0] * a0 + c[1] * a1 + c[2] * a2 + c[3] * a3;
            }
            k += 4;
        }
        while k < j {
            let c = head[j + k * n];
            for (d, a) in dst.iter_mut().zip(&head[k * n + j..k * n + n]) {
                *d -= c * a;
            }
            k += 1;
        }
        let d = s[j + j * n];
        if d.is_nan() || d <= 0.0 {
            return Err(NonPositivePivot { index: j });
        }
        let d = d.sqrt();
        s[j + j * n] = d;
        let inv = 1.0 / d;
        inv_diag[j] = inv;
        for v in &mut s[j * n + j + 1..j * n + n] {
            *v *= inv;
        }
    }
    Ok(())
}

/// Solves `F Fᵀ x = b` in place (`b` becomes `x`, `n = b.len()`) for the lower-triangular
/// Cholesky factor `F` (column-major in `f`) with the reciprocals of its diagonal in
/// `inv_diag`, as [`cholesky_in_place`] leaves them. Column oriented, allocation-free.
#[inline(always)]
pub(crate) fn solve_in_place(f: &[f64], inv_diag: &[f64], b: &mut [f64]) {
    let n = b.len();
    debug_assert!(f.len() == n * n && inv_diag.len() == n);
    let s = f;
    let x = b;
    // forward: F z = b
    for j in 0..n {
        let xj = x[j] * inv_diag[j];
        x[j] = xj;
        for (xi, f) in x[j + 1..n].iter_mut().zip(&s[j * n + j + 1..j * n + n]) {
            *xi -= f * xj;
        }
    }
    // backward: F^T x = z; the dot product of column j with x in four partial sums (a
    // single running sum would be one long dependency chain)
    for j in (0..n).rev() {
        let col = &s[j * n + j + 1..j * n + n];
        let xs = &x[j + 1..n];
        let mut acc = [0.0f64; 4];
        let mut ci = col.chunks_exact(4);
        let mut xi = xs.chunks_exact(4);
        for (c, v) in (&mut ci).zip(&mut xi) {
            for l in 0..4 {
                acc[l] += c[l] * v[l];
            }
        }
        let mut tail = 0.0;
        for (c, v) in ci.remainder().iter().zip(xi.remainder()) {
            tail += c * v;
        }
        let dot = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
        x[j] = (x[j] - dot) * inv_diag[j];
    }
}

/// Solves `A_s x_s = b_s`, `s = 0..m`, for symmetric positive definite `A_s` (`n x n`,
/// column-major, stored one after the other in `a`; `b` holds the `m` right-hand sides of
/// length `n`) in place: the lower triangle of each `A_s` is overwritten by its Cholesky
/// factor (only the lower triangle is read), `b_s` by `x_s`. The `m` systems are worked on
/// column by column together, so that their (latency-bound) recurrences overlap; each
/// system sees exactly the arithmetic of a lone Cholesky solve. Allocation-free.
///
/// # Errors
/// [`NonPositivePivot`] at the first pivot (in the order columns, then systems) that is not
/// positive; `a` and `b` are then partly overwritten.
pub(crate) fn cholesky_solve_batch_in_place(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
) -> Result<(), NonPositivePivot> {
    if n == 0 {
        return Ok(());
    }
    let m = b.len() / n;
    debug_assert_eq!(b.len(), m * n);
    debug_assert_eq!(a.len(), m * n * n);
    // The paper's N = 8, nu = 2 (and other small sizes) with the sizes known at compile
    // time: the loops unroll and the bounds checks go; the arithmetic is the same.
    match (n, m) {
        (8, 1) => cholesky_solve_sized(a, b, 8, 1),
        (8, 2) => cholesky_solve_sized(a, b, 8, 2),
        (4, 2) => cholesky_solve_sized(a, b, 4, 2),
        (16, 2) => cholesky_solve_sized(a, b, 16, 2),
        (n, m) => cholesky_solve_sized(a, b, n, m),
    }
}

/// The body of [`cholesky_solve_batch_in_place`], inlined per size.
#[inline(always)]
fn cholesky_solve_sized(
    a: &mut [f64],
    b: &mut [f64],
    n: usize,
    m: usize,
) -> Result<(), NonPositivePivot> {
    let nn = n * n;
    let (a, b) = (&mut a[..m * nn], &mut b[..m * n]);
    for j in 0..n {
        for s in 0..m {
            let a = &mut a[s * nn..(s + 1) * nn];
            let mut d = a[j * n + j];
            for k in 0..j {
                d -= a[k * n + j] * a[k * n + j];
            }
            if d.is_nan() || d <= 0.0 {
                return Err(NonPositivePivot { index: j });
            }
            let d = d.sqrt();
            a[j * n + j] = d;
            for i in (j + 1)..n {
                let mut v = a[j * n + i];
                for k in 0..j {
                    v -= a[k * n + i] * a[k * n + j];
                }
                a[j * n + i] = v / d;
            }
        }
    }
    for i in 0..n {
        for s in 0..m {
            let (a, b) = (&a[s * nn..(s + 1) * nn], &mut b[s * n..(s + 1) * n]);
            let mut v = b[i];
            for k in 0..i {
                v -= a[k * n + i] * b[k];
            }
            b[i] = v / a[i * n + i];
        }
    }
    for i in (0..n).rev() {
        for s in 0..m {
            let (a, b) = (&a[s * nn..(s + 1) * nn], &mut b[s * n..(s + 1) * n]);
            let mut v = b[i];
            for k in (i + 1)..n {
                v -= a[i * n + k] * b[k];
            }
            b[i] = v / a[i * n + i];
        }
    }
    Ok(())
}

/// Boundaries `0 = b_0 < ... < b_K = n` splitting the columns of an `n x n` left-looking
/// Cholesky factorization into `K` slices of about equal work (column `j` costs about
/// `(j + 1) (n - j)` multiply-adds). Allocates: for construction, not the per-sample path.
pub(crate) fn cholesky_column_slices(n: usize, k: usize) -> Vec<usize> {
    let work = |j: usize| ((j + 1) * (n - j)) as f64;
    let total: f64 = (0..n).map(work).sum();
    let mut bounds = vec![0];
    let mut acc = 0.0;
    for j in 0..n {
        acc += work(j);
        let slice = bounds.len();
        if slice < k && acc >= total * slice as f64 / k as f64 {
            bounds.push(j + 1);
        }
    }
    while bounds.len() < k {
        bounds.push(n);
    }
    bounds.push(n);
    bounds
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};
    use rand::SeedableRng;
    use rand::distr::{Distribution, StandardUniform};
    use rand::rngs::StdRng;

    use super::*;

    /// A seeded SPD matrix `X Xᵀ + n I` (condition number ~10) and a right-hand side.
    fn spd(n: usize, seed: u64) -> (DMatrix<f64>, DVector<f64>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut u = || -> f64 {
            let v: f64 = StandardUniform.sample(&mut rng);
            2.0 * v - 1.0
        };
        let x = DMatrix::from_fn(n, n, |_, _| u());
        let b = DVector::from_fn(n, |_, _| u());
        (&x * x.transpose() + DMatrix::identity(n, n) * n as f64, b)
    }

    /// Tolerance of the comparisons with nalgebra: 1e-12 relative to the largest entry (the
    /// two factorizations differ only in rounding; the matrices are well conditioned).
    fn close(got: &[f64], want: &[f64]) {
        let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1e-12 * scale, "{g} vs {w}");
        }
    }

    /// Upper triangle set to NaN: the kernels must read the lower triangle only.
    fn lower_only(a: &DMatrix<f64>) -> DMatrix<f64> {
        let mut s = a.clone();
        for j in 1..s.ncols() {
            for i in 0..j {
                s[(i, j)] = f64::NAN;
            }
        }
        s
    }

    #[test]
    fn factor_in_slices_and_solve_match_nalgebra() {
        for (n, seed) in [(1, 1), (5, 2), (13, 3), (34, 4)] {
            let (a, b) = spd(n, seed);
            let chol = a.clone().cholesky().unwrap();
            let want_x = chol.solve(&b);
            for k in [1, 2, 3] {
                let mut f = lower_only(&a);
                let mut inv = vec![0.0; n];
                let bounds = cholesky_column_slices(n, k.min(n));
                for w in bounds.windows(2) {
                    cholesky_in_place(f.as_mut_slice(), n, &mut inv, w[0]..w[1]).unwrap();
                }
                let l = chol.l();
                for j in 0..n {
                    close(
                        &f.as_slice()[j * n + j..(j + 1) * n],
                        &l.as_slice()[j * n + j..(j + 1) * n],
                    );
                    assert_eq!(inv[j], 1.0 / f[(j, j)]);
                }
                let mut x = b.clone();
                solve_in_place(f.as_slice(), &inv, x.as_mut_slice());
                close(x.as_slice(), want_x.as_slice());
            }
        }
    }

    #[test]
    fn batched_solve_matches_nalgebra() {
        for (n, m) in [(8, 1), (8, 2), (4, 2), (16, 2), (7, 3)] {
            let mut a = Vec::new();
            let mut b = Vec::new();
            let mut want = Vec::new();
            for s in 0..m {
                let (a_s, b_s) = spd(n, 100 + s as u64);
                want.extend_from_slice(a_s.clone().cholesky().unwrap().solve(&b_s).as_slice());
                a.extend_from_slice(lower_only(&a_s).as_slice());
                b.extend_from_slice(b_s.as_slice());
            }
            cholesky_solve_batch_in_place(&mut a, &mut b, n).unwrap();
            close(&b, &want);
        }
    }

    #[test]
    fn column_slices_cover_every_column_in_order() {
        assert_eq!(cholesky_column_slices(5, 1), vec![0, 5]);
        for (n, k) in [(34, 2), (34, 3), (26, 5), (3, 3)] {
            let b = cholesky_column_slices(n, k);
            assert_eq!(b.len(), k + 1);
            assert_eq!((b[0], b[k]), (0, n));
            assert!(b.windows(2).all(|w| w[0] <= w[1]), "{b:?}");
        }
    }

    /// An indefinite matrix fails at the first pivot that is not positive: here the
    /// leading 2x2 block is positive definite and the leading 3x3 one is not (pivot 2 is
    /// `1 - 1.2² - 0.6² / 0.75 = -0.92` after the first two columns).
    #[test]
    fn non_spd_gives_the_offending_pivot() {
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            1.0, 0.5, 1.2, 0.0,
            0.5, 1.0, 0.0, 0.0,
            1.2, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
        ]);
        assert!(a.clone().cholesky().is_none());
        let mut f = a.clone();
        let mut inv = vec![0.0; 4];
        assert_eq!(
            cholesky_in_place(f.as_mut_slice(), 4, &mut inv, 0..4),
            Err(NonPositivePivot { index: 2 })
        );
        let mut f = a.clone();
        let mut b = vec![1.0; 4];
        assert_eq!(
            cholesky_solve_batch_in_place(f.as_mut_slice(), &mut b, 4),
            Err(NonPositivePivot { index: 2 })
        );
        let mut nan = DMatrix::<f64>::identity(3, 3);
        nan[(0, 0)] = f64::NAN;
        assert_eq!(
            cholesky_in_place(nan.as_mut_slice(), 3, &mut [0.0; 3], 0..3),
            Err(NonPositivePivot { index: 0 })
        );
    }
}

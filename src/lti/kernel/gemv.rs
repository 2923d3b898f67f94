//! `y += Σ alpha_t A_t x_t` over column-major slices, allocation-free, in nalgebra's
//! summation order (so results equal successive `gemv` calls bit for bit), and the
//! column-by-column matrix product built on nalgebra's `gemv`.

use nalgebra::DMatrix;

/// One term `alpha A x` of [`gemv_acc`]: `alpha`, column-major `A` (`y.len() x x.len()`, as
/// `DMatrix::as_slice`) and `x`.
pub(crate) type GemvTerm<'a> = (f64, &'a [f64], &'a [f64]);

/// `y += Σ_t alpha_t A_t x_t`, for every entry of `y` accumulated term by term and column by
/// column (the order of successive nalgebra `gemv` calls with `beta = 1`, so the sums are
/// the same bit for bit when `alpha = ±1`). Rows are processed in register blocks of 16, 8
/// and 4 over plain slices: `y` is loaded and stored once per block, not once per column.
/// On x86-64 CPUs with AVX the same code is run compiled for AVX (4 lanes instead of
/// SSE2's 2; no FMA, so the roundings are the same).
#[inline]
pub(crate) fn gemv_acc(y: &mut [f64], terms: &[GemvTerm<'_>]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX, the only feature `gemv_acc_avx` is compiled for.
        unsafe { gemv_acc_avx(y, terms) };
        return;
    }
    gemv_acc_portable(y, terms);
}

/// [`gemv_acc_portable`] compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn gemv_acc_avx(y: &mut [f64], terms: &[GemvTerm<'_>]) {
    gemv_acc_portable(y, terms);
}

/// The body of [`gemv_acc`], for the baseline target.
#[inline(always)]
fn gemv_acc_portable(y: &mut [f64], terms: &[GemvTerm<'_>]) {
    let n = y.len();
    for &(_, a, x) in terms {
        debug_assert_eq!(a.len(), n * x.len());
    }
    let mut i0 = 0;
    while n - i0 >= 16 {
        gemv_block::<16>(y, i0, terms);
        i0 += 16;
    }
    if n - i0 >= 8 {
        gemv_block::<8>(y, i0, terms);
        i0 += 8;
    }
    if n - i0 >= 4 {
        gemv_block::<4>(y, i0, terms);
        i0 += 4;
    }
    for i in i0..n {
        let mut s = y[i];
        for &(alpha, a, x) in terms {
            for (j, &xj) in x.iter().enumerate() {
                s += a[j * n + i] * (alpha * xj);
            }
        }
        y[i] = s;
    }
}

/// Rows `i0..i0 + B` of [`gemv_acc`].
#[inline(always)]
fn gemv_block<const B: usize>(y: &mut [f64], i0: usize, terms: &[GemvTerm<'_>]) {
    let n = y.len();
    let yb = &mut y[i0..i0 + B];
    let mut acc = [0.0; B];
    acc.copy_from_slice(yb);
    for &(alpha, a, x) in terms {
        for (col, &xj) in a.chunks_exact(n).zip(x) {
            let v = alpha * xj;
            let c = &col[i0..i0 + B];
            for k in 0..B {
                acc[k] += c[k] * v;
            }
        }
    }
    yb.copy_from_slice(&acc);
}

/// `out = alpha * a * b + beta * out`, column by column through nalgebra's `gemv`, so that it
/// never reaches nalgebra's `matrixmultiply` path (which allocates packing buffers).
pub(crate) fn gemm_by_columns(
    out: &mut DMatrix<f64>,
    alpha: f64,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    beta: f64,
) {
    for j in 0..out.ncols() {
        out.column_mut(j).gemv(alpha, a, &b.column(j), beta);
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::*;

    /// A deterministic value stream with mixed magnitudes and signs, subnormals, negative
    /// zero and large values: where a fused multiply-add or a reordered sum would round
    /// differently.
    fn values(seed: u64, n: usize) -> Vec<f64> {
        let mut s = seed ^ 0x9E37_79B9_7F4A_7C15;
        (0..n)
            .map(|k| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                match k % 11 {
                    0 => u * 1e150,
                    1 => u * 1e-310,
                    2 => -0.0,
                    3 => u * 3.0e7,
                    _ => u,
                }
            })
            .collect()
    }

    /// The AVX build and the portable build of `gemv_acc` give the same bits (no FMA: the
    /// same roundings), and both equal successive nalgebra `gemv` calls with `beta = 1`, for
    /// every row-block remainder (n = 1..40) and one to three terms of 0..9 columns.
    #[test]
    fn avx_and_portable_kernels_give_the_same_bits_as_nalgebra() {
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        if !avx {
            eprintln!("no AVX on this CPU: only the portable kernel is compared");
        }
        let mut cases = 0;
        for n in 1..=40 {
            for (t, cols) in [
                (1, vec![3]),
                (2, vec![0, 5]),
                (3, vec![1, 9, 4]),
                (1, vec![7]),
            ] {
                let seed = (n * 131 + t * 7 + cols.iter().sum::<usize>()) as u64;
                let mats: Vec<Vec<f64>> = cols
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| values(seed + 10 * i as u64, n * c))
                    .collect();
                let xs: Vec<Vec<f64>> = cols
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| values(seed + 100 + i as u64, c))
                    .collect();
                let alphas = [1.0, -1.0, 1.0];
                let terms: Vec<GemvTerm<'_>> = (0..t)
                    .map(|i| (alphas[i], mats[i].as_slice(), xs[i].as_slice()))
                    .collect();
                let y0 = values(seed + 1000, n);
                let mut portable = y0.clone();
                gemv_acc_portable(&mut portable, &terms);
                let mut reference = DVector::from_vec(y0.clone());
                for &(alpha, a, x) in &terms {
                    let a = DMatrix::from_column_slice(n, x.len(), a);
                    reference.gemv(alpha, &a, &DVector::from_column_slice(x), 1.0);
                }
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&portable),
                    bits(reference.as_slice()),
                    "n = {n}, cols {cols:?}"
                );
                #[cfg(target_arch = "x86_64")]
                if avx {
                    let mut fast = y0.clone();
                    // SAFETY: AVX was detected above.
                    unsafe { gemv_acc_avx(&mut fast, &terms) };
                    assert_eq!(bits(&fast), bits(&portable), "AVX, n = {n}, cols {cols:?}");
                }
                cases += 1;
            }
        }
        assert_eq!(cases, 160);
    }
}

//! `m = L w - q` for a symmetric `L` of which only the lower triangle is stored.

/// `m = L w - q` for the symmetric `L` (`n x n` column-major, `n = w.len()`) of which only the
/// lower triangle is read: one pass over the columns, a dot product (four partial sums) and
/// an axpy per column (allocation-free).
#[inline(always)]
pub(crate) fn symmetric_lower_mul_sub(l: &[f64], w: &[f64], q: &[f64], m: &mut [f64]) {
    let n = w.len();
    debug_assert!(l.len() == n * n && q.len() == n && m.len() == n);
    let s = l;
    for (mi, qi) in m.iter_mut().zip(q.iter()) {
        *mi = -qi;
    }
    for c in 0..n {
        let col = &s[c * n + c + 1..c * n + n];
        let wc = w[c];
        // below-diagonal part of column c: contributes to m[c] (row c of the upper
        // triangle) and to m[c+1..] (the column itself)
        let mut acc = [0.0f64; 4];
        let mut tail = 0.0;
        {
            let ws = &w[c + 1..n];
            let mut ci = col.chunks_exact(4);
            let mut wi = ws.chunks_exact(4);
            for (a, b) in (&mut ci).zip(&mut wi) {
                for k in 0..4 {
                    acc[k] += a[k] * b[k];
                }
            }
            for (a, b) in ci.remainder().iter().zip(wi.remainder()) {
                tail += a * b;
            }
        }
        for (mi, a) in m[c + 1..n].iter_mut().zip(col) {
            *mi += a * wc;
        }
        m[c] += s[c * n + c] * wc + ((acc[0] + acc[1]) + (acc[2] + acc[3]) + tail);
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::*;

    /// Against the full product on a seeded symmetric matrix whose upper triangle is garbage
    /// (it must not be read); relative tolerance 1e-13 (sums of 13 terms of order 1).
    #[test]
    fn matches_the_full_symmetric_product() {
        let n = 13;
        let a = DMatrix::from_fn(n, n, |i, j| ((3 * i + 5 * j) as f64 * 0.37).sin());
        let sym = &a + a.transpose();
        let mut stored = sym.clone();
        for j in 1..n {
            for i in 0..j {
                stored[(i, j)] = f64::NAN;
            }
        }
        let w = DVector::from_fn(n, |i, _| (i as f64 * 0.9).cos());
        let q = DVector::from_fn(n, |i, _| (i as f64 * 0.4).sin());
        let want = &sym * &w - &q;
        let mut m = vec![0.0; n];
        symmetric_lower_mul_sub(stored.as_slice(), w.as_slice(), q.as_slice(), &mut m);
        for (got, want) in m.iter().zip(want.iter()) {
            assert!(
                (got - want).abs() <= 1e-13 * (1.0 + want.abs()),
                "{got} vs {want}"
            );
        }
    }
}

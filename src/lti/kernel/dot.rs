//! The dot product `aᵀ b` in nalgebra's summation order (8 accumulators, then the tail), and
//! the row count that lets a caller skip trailing zero rows without changing any sum.

use nalgebra::DMatrix;

/// The dot product `aᵀ b` (equal lengths) with the 8-accumulator blocking of nalgebra's
/// `dot`, so that it is bit-identical to it.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (xa, xb) in (&mut ca).zip(&mut cb) {
        for k in 0..8 {
            acc[k] += xa[k] * xb[k];
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        res += x * y;
    }
    res
}

/// Number of leading rows of `m` that contain a nonzero entry (rows below are all zero),
/// rounded up to a multiple of 8 (the block of [`dot`], so that a dot product over the
/// leading rows only is bit-identical to the full one) and capped at `m.nrows()`.
pub(crate) fn nonzero_rows(m: &DMatrix<f64>) -> usize {
    let last = (0..m.nrows())
        .rev()
        .find(|&i| m.row(i).iter().any(|&v| v != 0.0))
        .map_or(0, |i| i + 1);
    last.div_ceil(8).saturating_mul(8).min(m.nrows())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bit-identical to nalgebra's `dot` for every length around the 8-block.
    #[test]
    fn dot_matches_nalgebra_bit_for_bit() {
        for n in 0..20 {
            let a: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) as f64).sin() * 1e3).collect();
            let b: Vec<f64> = (0..n).map(|i| ((i * 5 + 1) as f64).cos() / 3.0).collect();
            let want = nalgebra::DVector::from_column_slice(&a)
                .dot(&nalgebra::DVector::from_column_slice(&b));
            assert_eq!(dot(&a, &b).to_bits(), want.to_bits(), "n = {n}");
        }
    }

    #[test]
    fn nonzero_rows_rounds_up_to_the_block() {
        let mut m = DMatrix::zeros(20, 2);
        assert_eq!(nonzero_rows(&m), 0);
        m[(2, 1)] = 1.0;
        assert_eq!(nonzero_rows(&m), 8);
        m[(9, 0)] = 1.0;
        assert_eq!(nonzero_rows(&m), 16);
        m[(17, 0)] = 1.0;
        assert_eq!(nonzero_rows(&m), 20);
    }
}

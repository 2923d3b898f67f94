//! Named regression tests for defects of `care` found with the CAREX collection
//! (issue 16). Each failed before its fix.

use dss_nn::lti::riccati::{care, care_residual};
use nalgebra::DMatrix;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn max_re(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// scipy's check `max |X A + Aᵀ X + Q - X B R⁻¹ Bᵀ X|` (entrywise).
fn abs_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let f = x * b;
    let res = x * a + a.transpose() * x + q - &f * r.clone().lu().solve(&f.transpose()).unwrap();
    res.iter().fold(0.0, |s, v| s.max(v.abs()))
}

/// Defect: the PBH test ran on balanced `A` with a norm-relative rank tolerance, so a
/// controllable pair whose `B` (or coupling) is tiny against `‖A‖` was rejected as
/// "not stabilizable". CAREX example 13 (entries 0.345 … 1e6; the mode at 0 is reached through
/// the chain x4 → x3 → x2 → x1). scipy solves it to 1.5e-9 (absolute).
#[test]
fn care_regression_badly_scaled_controllable_pair_is_stabilizable() {
    let a = m(
        4,
        4,
        &[
            0.0, 0.4, 0.0, 0.0, 0.0, 0.0, 0.345, 0.0, 0.0, -0.524e6, -0.465e6, 0.262e6, 0.0, 0.0,
            0.0, -1e6,
        ],
    );
    let b = m(4, 1, &[0.0, 0.0, 0.0, 1e6]);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0, 1.0, 0.0]));
    let r = m(1, 1, &[1.0]);
    let x = care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("CAREX 13 refused: {e}"));
    let res = abs_residual(&a, &b, &q, &r, &x);
    assert!(res <= 1.5e-9, "CAREX 13 residual {res:e}");
    assert!(max_re(&(&a - &b * (b.transpose() * &x))) < 0.0);
    // The same decision in every diagonal scaling of the state: x = D x̃ with D spanning 1e±8.
    let a2 = m(2, 2, &[1.0, 1.0, 0.0, -1.0]);
    let b2 = m(2, 1, &[0.0, 1.0]);
    for s in [1e-8, 1e-4, 1.0, 1e4, 1e8] {
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, s]));
        let di = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1.0 / s]));
        let (at, bt) = (&di * &a2 * &d, &di * &b2);
        let qt = &d * &d;
        let x = care(&at, &bt, &qt, &r).unwrap_or_else(|e| panic!("scaling {s:e}: {e}"));
        assert!(care_residual(&at, &bt, &qt, &r, &x).unwrap() <= 1e-13);
    }
}

/// Defect: with Hamiltonian eigenvalues very close to the imaginary axis the Newton
/// refinement's Lyapunov solve refused the (nearly singular but solvable) correction
/// equation, so the unrefined sign-function solution was rejected on its residual (6e-6).
/// CAREX example 14 (ε = 1e-6: Hamiltonian eigenvalues ±5e-13 ± i); scipy solves it to 1.5e-14.
#[test]
fn care_regression_near_imaginary_axis_hamiltonian_is_refined() {
    let e = 1e-6;
    let a = m(
        4,
        4,
        &[
            -e, 1.0, 0.0, 0.0, -1.0, -e, 0.0, 0.0, 0.0, 0.0, e, 1.0, 0.0, 0.0, -1.0, e,
        ],
    );
    let b = DMatrix::from_element(4, 1, 1.0);
    let q = DMatrix::from_element(4, 4, 1.0);
    let r = m(1, 1, &[1.0]);
    let x = care(&a, &b, &q, &r).unwrap_or_else(|e| panic!("CAREX 14 refused: {e}"));
    let res = abs_residual(&a, &b, &q, &r, &x);
    assert!(res <= 1.5e-14, "CAREX 14 residual {res:e}");
    assert!(max_re(&(&a - &b * (b.transpose() * &x))) < 0.0);
}

/// Regression: `care(-1, 1e150, 1, 1)` (Hamiltonian entry `G = 1e300`) never returned:
/// nalgebra's Parlett-Reinsch balancing, run on the Hamiltonian for the diagnosis of a failed
/// sign iteration, loops for ever once squares of entries overflow (beyond ~1.3e154). Now the
/// balancing is skipped for such matrices (`lti::dense::BALANCE_ENTRY_LIMIT`) and `care`
/// returns: the right solution `X = (a + sqrt(a² + g q)) / g ≈ 1e-150` or an error. (Relative
/// to `‖H‖ = 1e300` its eigenvalues `±1e150` are at `1e-150 ‖H‖` from the axis, where rounding
/// can move them onto it, so the imaginary-axis verdict is not wrong here.)
#[test]
fn care_regression_huge_input_weight_returns() {
    let m1 = |v: f64| DMatrix::from_element(1, 1, v);
    if let Ok(x) = care(&m1(-1.0), &m1(1e150), &m1(1.0), &m1(1.0)) {
        let want = (-1.0 + (1.0f64 + 1e300).sqrt()) / 1e300;
        assert!((x[0] - want).abs() <= 1e-10 * want, "X = {:e}", x[0]);
    }
}

/// The balancing guard on another path: `lyap` balances its coefficient first; with an entry
/// of 1e200 that balancing never returned. Now it returns, and a solution it gives solves the
/// equation (`A = [[-1, 1e200], [0, -2]]`, `Q = I`).
#[test]
fn lyap_beyond_the_balancing_limit_returns() {
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 1e200, 0.0, -2.0]);
    let q = DMatrix::identity(2, 2);
    if let Ok(x) = dss_nn::lti::lyap(&a, &q) {
        let r = dss_nn::lti::lyap_residual(&a, &q, &x);
        assert!(r < 1e-10, "relative residual {r:e}");
    }
}

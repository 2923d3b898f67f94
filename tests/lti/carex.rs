//! The CAREX / DAREX benchmark collections (Abels & Benner 1999) as scipy 1.14.1's
//! `solve_continuous_are` / `solve_discrete_are` tests run them, from
//! `tests/golden/lti_carex.json` (`tools/golden/lti_carex_golden.py`): 19 CARE cases
//! (CAREX 1-19; 20, n = 421, is not stored) and 16 real DARE cases (DAREX 1-15 and gh-2251;
//! scipy's three complex cases do not fit the real API). Accuracy: scipy's own entrywise
//! residual bound per case (`max_abs_residual`, from scipy's `min_decimal` / `max_tol`).

use dss_nn::lti::LtiError;
use dss_nn::lti::riccati::{RESIDUAL_TOL, care, care_residual, dare, dare_residual};
use nalgebra::DMatrix;
use serde_json::Value;

fn golden() -> Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/lti_carex.json"
    ))
    .expect("read tests/golden/lti_carex.json");
    serde_json::from_str(&text).expect("parse golden JSON")
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("matrix is a list of rows");
    let nr = rows.len();
    let nc = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    let mut m = DMatrix::zeros(nr, nc);
    for (i, r) in rows.iter().enumerate() {
        for (j, x) in r.as_array().unwrap().iter().enumerate() {
            m[(i, j)] = x.as_f64().unwrap();
        }
    }
    m
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, v| a.max(v.abs()))
}

/// scipy's CARE check: `X A + Aᵀ X + Q - X B R⁻¹ Bᵀ X`, entrywise.
fn care_abs_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let f = x * b;
    let res = x * a + a.transpose() * x + q - &f * r.clone().lu().solve(&f.transpose()).unwrap();
    max_abs(&res)
}

/// scipy's DARE check: `Aᵀ X A - X + Q - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A`, entrywise.
fn dare_abs_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let xa = x * a;
    let xb = x * b;
    let s = r + b.transpose() * &xb;
    let res = a.transpose() * &xa - x + q
        - a.transpose() * &xb * s.lu().solve(&(b.transpose() * &xa)).unwrap();
    max_abs(&res)
}

/// Cases refused on purpose, with the error each must give and why that is right.
///
/// - `carex11`: the exact Hamiltonian has the defective eigenvalues `±i` (numerically
///   `±5.6e-9 ± i`, the `√ε` splitting of a Jordan block): no stabilizing solution exists.
///   scipy returns the symmetric solution `[[2, 1], [1, 1]]` whose closed loop has its
///   eigenvalues at `-3.8e-8 ± i`, i.e. on the axis to rounding; `care` promises a
///   stabilizing solution and refuses.
///
/// DAREX 3 (`R = 0`) and 4 (`R = [[9, 3], [3, 1]]`, singular) are solved (the compressed
/// extended pencil; compared with scipy's `X` in `lti_dare_singular_r.rs`).
fn expected_refusal(name: &str, e: &LtiError) -> bool {
    match name {
        "carex11" => *e == LtiError::ImaginaryAxisEigenvalues,
        _ => false,
    }
}

/// Every case through `care` / `dare`: solved to the accuracy scipy's test asks (entrywise
/// residual in scipy's own form), with a stabilizing closed loop; cases scipy marks as known
/// failures have no accuracy to meet but must still pass the library's own relative
/// residual check (they do, or `care` would have refused them); or refused as listed in
/// [`expected_refusal`].
#[test]
fn carex_darex_collection() {
    let g = golden();
    let mut refused = Vec::new();
    let mut solved = 0;
    for (kind, cases) in [("care", &g["care"]), ("dare", &g["dare"])] {
        for c in cases.as_array().unwrap() {
            let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
            let name = c["name"].as_str().unwrap();
            let res = if kind == "care" {
                care(&a, &b, &q, &r)
            } else {
                dare(&a, &b, &q, &r)
            };
            match res {
                Ok(x) => {
                    solved += 1;
                    let (abs, rel) = if kind == "care" {
                        (
                            care_abs_residual(&a, &b, &q, &r, &x),
                            care_residual(&a, &b, &q, &r, &x).unwrap(),
                        )
                    } else {
                        (
                            dare_abs_residual(&a, &b, &q, &r, &x),
                            dare_residual(&a, &b, &q, &r, &x).unwrap(),
                        )
                    };
                    assert!(rel <= RESIDUAL_TOL, "{name}: relative residual {rel:e}");
                    if let Some(tol) = c["max_abs_residual"].as_f64() {
                        assert!(abs <= tol, "{name}: residual {abs:e} > scipy's {tol:e}");
                    }
                    let (max_re, rho) = closed_loop(kind, &a, &b, &r, &x);
                    if kind == "care" {
                        assert!(max_re < 0.0, "{name}: closed loop max Re {max_re:e}");
                    } else {
                        assert!(rho < 1.0, "{name}: closed loop spectral radius {rho}");
                    }
                    println!("{name}: solved, max |residual| {abs:e} (relative {rel:e})");
                }
                Err(e) => {
                    assert!(
                        expected_refusal(name, &e),
                        "{name}: unexpected refusal: {e}"
                    );
                    println!("{name}: refused: {e}");
                    refused.push(name.to_string());
                }
            }
        }
    }
    assert_eq!(refused, ["carex11"]);
    assert_eq!(solved, 19 + 16 - 1);
}

/// Closed loop `A - B K` of a CARE (`K = R⁻¹ Bᵀ X`) or DARE (`K = (R + Bᵀ X B)⁻¹ Bᵀ X A`)
/// solution: (largest real part, spectral radius).
fn closed_loop(
    kind: &str,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> (f64, f64) {
    let k = if kind == "care" {
        r.clone().lu().solve(&(b.transpose() * x)).unwrap()
    } else {
        (r + b.transpose() * x * b)
            .lu()
            .solve(&(b.transpose() * x * a))
            .unwrap()
    };
    let eig = (a - b * k).complex_eigenvalues();
    (
        eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max),
        eig.iter().map(|l| l.norm()).fold(0.0, f64::max),
    )
}

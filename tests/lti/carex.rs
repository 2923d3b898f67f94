//! The CAREX / DAREX benchmark collections (Abels & Benner 1999) as scipy 1.14.1's
//! `solve_continuous_are` / `solve_discrete_are` tests run them, from
//! `tests/golden/lti_carex.json` (`tools/golden/lti_carex_golden.py`): 19 CARE cases
//! (CAREX 1-19; 20, n = 421, is not stored) and 16 real DARE cases (DAREX 1-15 and gh-2251;
//! scipy's three complex cases do not fit the real API). Accuracy: scipy's own entrywise
//! residual bound per case (`max_abs_residual`, from scipy's `min_decimal` / `max_tol`), and
//! the solution itself against scipy's `X` within the problem's condition
//! ([`solutions_match_scipy_within_the_condition_number`]).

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

/// `‖X - X_ref‖_F / ‖X_ref‖_F`.
fn rel_err(x: &DMatrix<f64>, x_ref: &DMatrix<f64>) -> f64 {
    (x - x_ref).norm() / x_ref.norm()
}

/// Every solved case against scipy's `X`, relative Frobenius error within a multiple of the
/// problem's condition, with the condition estimates the golden file stores
/// (`tools/golden/riccati_conditioning.py`, first-order perturbation theory):
///
/// - `kappa`: `‖J‖₂ ‖(A, B, Q, R)‖_F / ‖X‖_F`, `J = -L⁻¹ D` the derivative of `X` in the
///   data, `L` the Lyapunov (CARE) or Stein (DARE) operator of the closed loop, `D` the
///   derivative of the residual in the data;
/// - `kappa_residual`: `‖L⁻¹‖₂ T / ‖X‖_F`, `T` the sum of the norms of the residual's terms:
///   the error from rounding the equation itself, which `kappa` misses when `L` is nearly
///   singular (CAREX 17: `kappa` 73, `‖L⁻¹‖` 1.9e9, `kappa_residual` 7.4e9).
///
/// A solver stable in that sense is within a few `(kappa + kappa_residual) ε` of the exact
/// solution. scipy's `X` is not always (CAREX 12 has `‖X‖_F` 7.5e12 and scipy's entrywise
/// residual 1.3e16: its error is 6.3e-4 relative; CAREX 17: 2.1e-7), so the file also holds
/// `scipy_error`, scipy's first-order error `‖L⁻¹ F(X)‖ / ‖X‖` with the residual `F` in
/// extended precision, and `x_newton`, scipy's `X` after Newton steps with such residuals
/// (remaining error `newton_error`: at most 3.2e-13, CAREX 14 2.9e-8 at `kappa` 5.6e12).
/// Asserted, with `c = (kappa + kappa_residual) ε`:
///
/// - against `x_newton`: `≤ 10 c + 2 newton_error` (measured: at most 2.0 c, CAREX 16);
/// - against scipy's `X`: `≤ 10 c + 2 scipy_error` (the difference is scipy's own error
///   where that dominates: 6.30e-4 for CAREX 12, estimated 6.30e-4).
///
/// CAREX 11, refused (see [`expected_refusal`]), has no solution to compare.
#[test]
fn solutions_match_scipy_within_the_condition_number() {
    let g = golden();
    let mut compared = 0;
    let mut worst: (f64, String) = (0.0, String::new());
    for (kind, cases) in [("care", &g["care"]), ("dare", &g["dare"])] {
        for c in cases.as_array().unwrap() {
            let name = c["name"].as_str().unwrap();
            if name == "carex11" {
                continue;
            }
            let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
            let x = if kind == "care" {
                care(&a, &b, &q, &r)
            } else {
                dare(&a, &b, &q, &r)
            }
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            let num = |key: &str| c[key].as_f64().unwrap_or_else(|| panic!("{name}: {key}"));
            let cond = (num("kappa") + num("kappa_residual")) * f64::EPSILON;
            let e_newton = rel_err(&x, &mat(&c["x_newton"]));
            let e_scipy = rel_err(&x, &mat(&c["x"]));
            let tol_newton = 10.0 * cond + 2.0 * num("newton_error");
            let tol_scipy = 10.0 * cond + 2.0 * num("scipy_error");
            println!(
                "{name}: vs Newton-refined {e_newton:.2e} ({:.2} c), vs scipy {e_scipy:.2e} \
                 (scipy's error {:.2e}), c = {cond:.2e}",
                e_newton / cond,
                num("scipy_error")
            );
            assert!(
                e_newton <= tol_newton,
                "{name}: {e_newton:e} from the refined solution > {tol_newton:e}"
            );
            assert!(
                e_scipy <= tol_scipy,
                "{name}: {e_scipy:e} from scipy's X > {tol_scipy:e}"
            );
            if e_newton / cond > worst.0 {
                worst = (e_newton / cond, name.to_string());
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 19 + 16 - 1);
    println!(
        "worst: {:.2} (kappa + kappa_residual) eps, {}",
        worst.0, worst.1
    );
}

/// The README's CAREX 11, 12 and 17 numbers: scipy's `X` of CAREX 11 puts the closed loop at
/// `-3.8e-8 ± i` (on the axis to rounding, hence refused here); CAREX 12's entrywise residual
/// is at most 1e4 with `care` (measured 4.1e3) at `‖X‖_F` 7.5e12, and 1.3e16 with scipy's `X`;
/// scipy's `X` is 6.3e-4 (CAREX 12) and 2.1e-7 (CAREX 17) off by its first-order error, and
/// `care`'s `X` differs from scipy's by that error to 5 % (measured 0.1 % and 3 %): the
/// difference is scipy's error, not ours.
#[test]
fn carex_11_and_12_as_the_readme_quotes_them() {
    let g = golden();
    let case = |name: &str| {
        g["care"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()
            .clone()
    };
    let c = case("carex11");
    let (a, b, r, xs) = (mat(&c["a"]), mat(&c["b"]), mat(&c["r"]), mat(&c["x"]));
    let k = r.clone().lu().solve(&(b.transpose() * &xs)).unwrap();
    for l in (&a - &b * k).complex_eigenvalues().iter() {
        assert!(
            (-3.85e-8..-3.75e-8).contains(&l.re),
            "carex11 scipy pole {l}"
        );
        assert!((l.im.abs() - 1.0).abs() < 0.05, "carex11 scipy pole {l}");
    }
    let c = case("carex12");
    let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
    let x = care(&a, &b, &q, &r).unwrap();
    let res = care_abs_residual(&a, &b, &q, &r, &x);
    println!("carex12: entrywise residual {res:e}, ‖X‖_F {:e}", x.norm());
    assert!(res <= 1e4, "carex12 residual {res:e}");
    assert!(
        (7.45e12..7.55e12).contains(&x.norm()),
        "‖X‖_F {:e}",
        x.norm()
    );
    let scipy = c["scipy_max_abs_residual"].as_f64().unwrap();
    assert!(
        (1.25e16..1.35e16).contains(&scipy),
        "scipy's residual {scipy:e}"
    );
    for (name, quoted, half) in [("carex12", 6.3e-4, 0.05e-4), ("carex17", 2.1e-7, 0.05e-7)] {
        let c = case(name);
        let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
        let x = care(&a, &b, &q, &r).unwrap();
        let scipy_error = c["scipy_error"].as_f64().unwrap();
        let diff = rel_err(&x, &mat(&c["x"]));
        println!("{name}: scipy's error {scipy_error:e}, care vs scipy {diff:e}");
        assert!(
            (scipy_error - quoted).abs() <= half,
            "{name}: scipy's error {scipy_error:e}"
        );
        assert!(
            (diff - scipy_error).abs() <= 0.05 * scipy_error,
            "{name}: care vs scipy {diff:e}, scipy's error {scipy_error:e}"
        );
    }
}

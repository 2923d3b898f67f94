//! `dare` with an `R` that is not positive definite: the DAREX examples 3
//! (`R = 0`) and 4 (`R` of rank 1) and seeded random systems with `R = 0`, `R ≥ 0` singular
//! and `R` indefinite, against scipy 1.14.1's `solve_discrete_are`
//! (`tools/golden/lti_darex_golden.py` -> `tests/golden/lti_darex.json`), the exact solutions
//! of DAREX 3 (`X = I`) and 4 (`X = Q`), continuity in `R` towards the positive definite
//! path, and the refusals (`R + Bᵀ X B` singular or not positive definite, `[B; R]` rank
//! deficient, pencil eigenvalues on the unit circle).
//!
//! Tolerance against scipy and against the exact solutions: relative Frobenius error
//! `≤ 10 κ ε`, with `κ` the normwise relative condition number of `X` with respect to
//! `(A, B, Q, R)` stored in the golden file (15 for DAREX 3, 117 for DAREX 4, 12…42 for the
//! others). The data are rounded to double precision (DAREX 4's `Q = [[-4, -4], [-4, 7]]/11`
//! is not representable), so even the exact solution of the stored problem is only known to
//! about `κ ε / 2`; both solvers return residuals of a few `ε` (first-order error
//! `‖L⁻¹‖ ‖Res‖`, `‖L⁻¹‖ ≤ 28` here), hence their difference is a small multiple of `κ ε`.

use dss_nn::lti::LtiError;
use dss_nn::lti::riccati::{dare, dare_residual, dlqr};
use nalgebra::{Complex, DMatrix};
use serde_json::Value;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn one(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

fn mat(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().expect("matrix is a list of rows");
    let nc = rows.first().map_or(0, |r| r.as_array().unwrap().len());
    DMatrix::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().unwrap())
}

fn golden() -> Vec<Value> {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/lti_darex.json"
    ))
    .expect("read tests/golden/lti_darex.json");
    let g: Value = serde_json::from_str(&text).expect("parse golden JSON");
    g["cases"].as_array().unwrap().clone()
}

/// Independent DARE residual with an LU solve of `R + Bᵀ X B`, relative as in the library:
/// `‖Res‖_F / (‖Q‖_F + ‖X‖_F + ‖Aᵀ X A‖_F + ‖T‖_F)`, `T` the subtracted term.
fn dare_rel_res(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> f64 {
    let atxa = a.transpose() * x * a;
    let bxa = b.transpose() * x * a;
    let s = r + b.transpose() * x * b;
    let t = bxa.transpose() * s.lu().solve(&bxa).unwrap();
    let res = &atxa - x - &t + q;
    res.norm() / (q.norm() + x.norm() + atxa.norm() + t.norm())
}

/// Closed loop `A - B (R + Bᵀ X B)⁻¹ Bᵀ X A`.
fn closed_loop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> DMatrix<f64> {
    let k = (r + b.transpose() * x * b)
        .lu()
        .solve(&(b.transpose() * x * a))
        .unwrap();
    a - b * k
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l: &Complex<f64>| l.norm())
        .fold(0.0, f64::max)
}

fn data_norm(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
    (a.norm_squared() + b.norm_squared() + q.norm_squared() + r.norm_squared()).sqrt()
}

#[test]
fn lti_dare_singular_r_scipy_golden() {
    let cases = golden();
    assert_eq!(cases.len(), 8);
    let mut seen_exact = 0;
    for c in &cases {
        let name = c["name"].as_str().unwrap();
        let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
        assert!(
            r.clone().cholesky().is_none(),
            "{name}: R must not be positive definite"
        );
        let n = a.nrows();
        let x = dare(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{name}: {e}"));
        let kappa = c["kappa"].as_f64().unwrap();
        let tol = 10.0 * kappa * f64::EPSILON;
        let want = mat(&c["x"]);
        let err = (&x - &want).norm() / want.norm();
        println!("{name}: relative error vs scipy {err:e} (tolerance {tol:e}, kappa {kappa:.1})");
        assert!(
            err <= tol,
            "{name}: relative error vs scipy {err:e} > {tol:e}"
        );
        if let Some(xe) = c.get("x_exact") {
            let xe = mat(xe);
            let e = (&x - &xe).norm() / xe.norm();
            println!("{name}: relative error vs exact {e:e}");
            assert!(e <= tol, "{name}: relative error vs exact {e:e} > {tol:e}");
            seen_exact += 1;
        }
        assert_eq!(x, x.transpose(), "{name}: X exactly symmetric");
        let res_tol = 1e-14 * n as f64;
        let res = dare_rel_res(&a, &b, &q, &r, &x);
        assert!(res <= res_tol, "{name}: residual {res:e} > {res_tol:e}");
        let lib = dare_residual(&a, &b, &q, &r, &x).unwrap();
        assert!(lib <= res_tol, "{name}: library residual {lib:e}");
        // R + Bᵀ X B > 0 and a Schur stable closed loop.
        let gram = &r + b.transpose() * &x * &b;
        let gmin = gram.clone().symmetric_eigen().eigenvalues.min();
        let gmin_scipy = c["gram_eigs"][0].as_f64().unwrap();
        // |Δλ| ≤ ‖Bᵀ (X - X_scipy) B‖ + rounding ≤ (tol + 8 ε) (‖R‖ + ‖B‖² ‖X‖).
        let gtol = (tol + 8.0 * f64::EPSILON) * (r.norm() + b.norm_squared() * want.norm());
        assert!(
            gmin > 0.0 && (gmin - gmin_scipy).abs() <= gtol,
            "{name}: min eig(R + B^T X B) {gmin:e} vs scipy's {gmin_scipy:e}"
        );
        let rho = spectral_radius(&closed_loop(&a, &b, &r, &x));
        assert!(rho < 1.0, "{name}: closed-loop spectral radius {rho}");
        // dlqr over the same path: its K gives the same closed loop.
        let d = dlqr(&a, &b, &q, &r).unwrap_or_else(|e| panic!("{name}: dlqr {e}"));
        assert_eq!(d.s, x, "{name}: dlqr's S is dare's X");
        assert!(d.poles.iter().all(|p| p.norm() < 1.0), "{name}: dlqr poles");
    }
    assert_eq!(
        seen_exact, 3,
        "darex3, darex4 and the scalar have exact solutions"
    );
}

/// DAREX 3 and 4 to the entrywise accuracy scipy's own test asks
/// (`scipy/linalg/tests/test_solvers.py`: `min_decimal` 18 and 14, i.e. every entry of the
/// residual at most `1.5e-18` and `1.5e-14`), and their closed loops: both nilpotent
/// (`A - B K` has the double eigenvalue 0).
#[test]
fn lti_dare_singular_r_darex3_darex4() {
    // DAREX 3: R = 0, exact X = I, K = [2, -1], A - B K = [[0, 0], [1, 0]].
    let (a, b, q, r) = (
        m(2, 2, &[2.0, -1.0, 1.0, 0.0]),
        m(2, 1, &[1.0, 0.0]),
        m(2, 2, &[0.0, 0.0, 0.0, 1.0]),
        one(0.0),
    );
    let x = dare(&a, &b, &q, &r).unwrap();
    let xa = &x * &a;
    let xb = &x * &b;
    let s = &r + b.transpose() * &xb;
    let res = a.transpose() * &xa - &x + &q
        - a.transpose() * &xb * s.lu().solve(&(b.transpose() * &xa)).unwrap();
    assert!(res.amax() <= 1.5e-18, "DAREX 3 residual {:e}", res.amax());
    let d = dlqr(&a, &b, &q, &r).unwrap();
    assert!((&d.k - m(1, 2, &[2.0, -1.0])).amax() <= 1e-14, "{}", d.k);
    let acl = &a - &b * &d.k;
    // Nilpotent: (A - B K)² = 0 (its eigenvalues are only determined to ~√ε).
    assert!((&acl * &acl).amax() <= 1e-14, "{acl}");

    // DAREX 4: R = [[9, 3], [3, 1]] (rank 1), indefinite Q, exact X = Q.
    let (a, b, q, r) = (
        m(2, 2, &[0.0, 1.0, 0.0, -1.0]),
        m(2, 2, &[1.0, 0.0, 2.0, 1.0]),
        m(2, 2, &[-4.0, -4.0, -4.0, 7.0]) * (1.0 / 11.0),
        m(2, 2, &[9.0, 3.0, 3.0, 1.0]),
    );
    let x = dare(&a, &b, &q, &r).unwrap();
    let xa = &x * &a;
    let xb = &x * &b;
    let s = &r + b.transpose() * &xb;
    let res = a.transpose() * &xa - &x + &q
        - a.transpose() * &xb * s.lu().solve(&(b.transpose() * &xa)).unwrap();
    assert!(res.amax() <= 1.5e-14, "DAREX 4 residual {:e}", res.amax());
    assert!(
        x.clone().symmetric_eigen().eigenvalues.min() < 0.0,
        "X indefinite"
    );
    let acl = closed_loop(&a, &b, &r, &x);
    assert!((&acl * &acl).amax() <= 1e-14, "{acl}");
}

/// As `R → 0` the solution of the positive definite problem tends to that of `R = 0`, to
/// first order `‖X(δ I) - X(0)‖ ≤ ‖J‖ ‖δ I‖_F` with `‖J‖ = κ ‖X‖ / ‖(A, B, Q, R)‖`: the two
/// paths of `dare` (Cholesky of `R`, compressed extended pencil) agree.
#[test]
fn lti_dare_singular_r_continuity_from_spd_path() {
    for c in golden() {
        let name = c["name"].as_str().unwrap();
        let (a, b, q, r) = (mat(&c["a"]), mat(&c["b"]), mat(&c["q"]), mat(&c["r"]));
        if r.clone().symmetric_eigen().eigenvalues.min() < -1e-12 * r.norm() {
            continue; // indefinite R: R + δ I is not positive definite for small δ.
        }
        let x0 = dare(&a, &b, &q, &r).unwrap();
        let kappa = c["kappa"].as_f64().unwrap();
        let mi = r.nrows();
        for delta in [1e-4, 1e-6] {
            let rd = &r + DMatrix::identity(mi, mi) * delta;
            assert!(rd.clone().cholesky().is_some());
            let xd = dare(&a, &b, &q, &rd).unwrap();
            let diff = (&xd - &x0).norm() / x0.norm();
            let bound = 2.0 * kappa * delta * (mi as f64).sqrt() / data_norm(&a, &b, &q, &r);
            assert!(
                diff > 0.0 && diff <= bound,
                "{name}, delta {delta:e}: relative change {diff:e}, first-order bound {bound:e}"
            );
        }
    }
}

#[test]
fn lti_dare_singular_r_closed_forms() {
    // Scalar r = 0: x = a² x - a² x + q, i.e. x = q for any a, b ≠ 0; closed loop a - b k = 0.
    for &(a, b, q) in &[(2.0, 1.0, 1.0), (0.5, 3.0, 2.0), (-1.5, 0.1, 10.0)] {
        let x = dare(&one(a), &one(b), &one(q), &one(0.0)).unwrap()[(0, 0)];
        assert!((x - q).abs() <= 1e-14 * q, "a={a} b={b} q={q}: {x}");
        let d = dlqr(&one(a), &one(b), &one(q), &one(0.0)).unwrap();
        assert!((d.k[(0, 0)] - a / b).abs() <= 1e-13 * (a / b).abs());
        assert!(d.poles[0].norm() <= 1e-13, "{:?}", d.poles);
    }
    // Negative r: a = 2, b = 1, q = 1, r = -0.1: x² - 0.7 x + 0.1 = 0, roots 0.5 (closed loop
    // -0.5, r + x = 0.4 > 0) and 0.2 (closed loop -2).
    let x = dare(&one(2.0), &one(1.0), &one(1.0), &one(-0.1)).unwrap()[(0, 0)];
    assert!((x - 0.5).abs() <= 1e-14, "{x}");
    // The R = 0 problem of the old `NotDefinite` test: diag(1.5, 0.5), B = [1; 1], Q = I.
    let (a, b) = (m(2, 2, &[1.5, 0.0, 0.0, 0.5]), m(2, 1, &[1.0, 1.0]));
    let x = dare(&a, &b, &DMatrix::identity(2, 2), &one(0.0)).unwrap();
    assert!(dare_rel_res(&a, &b, &DMatrix::identity(2, 2), &one(0.0), &x) <= 1e-15);
    assert!(x.clone().symmetric_eigen().eigenvalues.min() > 0.0);
}

#[test]
fn lti_dare_singular_r_refusals() {
    // R = 0 and an input that does not change the cost: x1[k+1] = 0.5 x1 + x2 + u is not
    // weighted (Q = diag(0, 1)) and x2 does not depend on u. The optimal cost is
    // X = diag(0, 1/0.96) for every u, so R + Bᵀ X B = X11 = 0: the extended pencil is
    // singular (det(M - λN) = ± det(R + Bᵀ X B) det(A_c - λI) det(I - λ A_cᵀ) would vanish).
    let a = m(2, 2, &[0.5, 1.0, 0.0, 0.2]);
    let b = m(2, 1, &[1.0, 0.0]);
    let q = m(2, 2, &[0.0, 0.0, 0.0, 1.0]);
    match dare(&a, &b, &q, &one(0.0)) {
        Err(LtiError::Singular { what, .. }) => {
            assert!(what.contains("extended symplectic pencil"), "{what}")
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    // The scalar version (a = 0.5, b = 1, q = 0, r = 0: x = 0, r + b² x = 0).
    assert!(matches!(
        dare(&one(0.5), &one(1.0), &one(0.0), &one(0.0)),
        Err(LtiError::Singular { .. })
    ));
    // dare_residual at that X: R + Bᵀ X B = 0 is singular.
    let x = m(2, 2, &[0.0, 0.0, 0.0, 1.0 / 0.96]);
    assert!(matches!(
        dare_residual(&a, &b, &q, &one(0.0), &x),
        Err(LtiError::Singular {
            what: "dare: R + B^T X B",
            ..
        })
    ));
    // [B; R] rank deficient: the second input has no effect and no weight.
    let b2 = m(2, 2, &[1.0, 0.0, 1.0, 0.0]);
    match dare(
        &a,
        &b2,
        &DMatrix::identity(2, 2),
        &m(2, 2, &[1.0, 0.0, 0.0, 0.0]),
    ) {
        Err(LtiError::Singular { what, rcond }) => {
            assert!(what.starts_with("dare: [B; R]"), "{what}");
            assert_eq!(rcond, 0.0);
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    // A stabilizing solution with R + Bᵀ X B < 0: a = 0.5, b = 1, q = -1, r = 0 gives x = q
    // = -1 (closed loop 0) and r + b² x = -1.
    assert_eq!(
        dare(&one(0.5), &one(1.0), &one(-1.0), &one(0.0)),
        Err(LtiError::NotDefinite {
            what: "dare: R + B^T X B",
            kind: ""
        })
    );
    // Indefinite R whose pencil has eigenvalues on the unit circle (scipy refuses it too).
    let (a, b) = (m(2, 2, &[1.5, 0.0, 0.0, 0.5]), m(2, 1, &[1.0, 1.0]));
    match dare(&a, &b, &DMatrix::identity(2, 2), &one(-1.0)) {
        Err(LtiError::UnitCircleEigenvalues { modulus }) => {
            assert!((modulus - 1.0).abs() < 1e-6, "{modulus}")
        }
        other => panic!("expected UnitCircleEigenvalues, got {other:?}"),
    }
    // n = 0: X is empty, so R + Bᵀ X B = R itself must be positive definite.
    let empty = DMatrix::zeros(0, 0);
    assert_eq!(
        dare(&empty, &DMatrix::zeros(0, 1), &empty, &one(0.0)),
        Err(LtiError::NotDefinite {
            what: "dare: R + B^T X B",
            kind: ""
        })
    );
    // An asymmetric R is still refused as such.
    assert!(matches!(
        dare(
            &a,
            &m(2, 2, &[1.0, 0.0, 0.0, 1.0]),
            &DMatrix::identity(2, 2),
            &m(2, 2, &[0.0, 1.0, 0.0, 0.0])
        ),
        Err(LtiError::NotSymmetric {
            what: "dare: R",
            ..
        })
    ));
}

/// `dare_residual` with a singular `R` agrees with the independent formula at a point that is
/// not a solution.
#[test]
fn lti_dare_singular_r_residual_function() {
    let (a, b, q, r) = (
        m(2, 2, &[0.0, 1.0, 0.0, -1.0]),
        m(2, 2, &[1.0, 0.0, 2.0, 1.0]),
        m(2, 2, &[-4.0, -4.0, -4.0, 7.0]) * (1.0 / 11.0),
        m(2, 2, &[9.0, 3.0, 3.0, 1.0]),
    );
    let x = m(2, 2, &[1.0, 0.2, 0.2, 2.0]);
    let lib = dare_residual(&a, &b, &q, &r, &x).unwrap();
    let own = dare_rel_res(&a, &b, &q, &r, &x);
    assert!(own > 0.1, "not a solution: {own}");
    assert!((lib - own).abs() <= 1e-14 * own, "{lib} vs {own}");
}

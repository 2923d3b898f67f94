//! `dare`, `dlqr` and `dlqe`: scalar closed forms, residual identities on seeded random
//! systems (n = 1..50, also with singular `A`), the Joseph / Lyapunov form of the optimal cost,
//! the Kalman predictor-corrector fixed point, and typed errors (an `R` that is not positive
//! definite: `lti_dare_singular_r.rs`).
//!
//! Residuals are computed here from their own formula (not the library's):
//! `‖Aᵀ X A - X - Aᵀ X B (R + Bᵀ X B)⁻¹ Bᵀ X A + Q‖_F / (‖Q‖_F + ‖X‖_F + ‖Aᵀ X A‖_F + ‖T‖_F)`
//! with `T` the subtracted term. Tolerance for random systems: `n · 1e-14` (the solver is
//! backward stable up to a modest growth in `n`; values of 1e-16…1e-14 are seen).

use dss_nn::lti::LtiError;
use dss_nn::lti::riccati::{dare, dare_residual, dlqe, dlqr};
use nalgebra::{Complex, DMatrix};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn one(v: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, v)
}

fn eye(n: usize) -> DMatrix<f64> {
    DMatrix::identity(n, n)
}

fn randn(rng: &mut StdRng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| StandardNormal.sample(rng))
}

fn random_spd(rng: &mut StdRng, n: usize, floor: f64) -> DMatrix<f64> {
    let g = randn(rng, n, n);
    &g * g.transpose() / n as f64 + eye(n) * floor
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l: &Complex<f64>| l.norm())
        .fold(0.0, f64::max)
}

/// Independent DARE residual (see the module docs), with an LU solve of `R + Bᵀ X B`.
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

fn min_sym_eig(x: &DMatrix<f64>) -> f64 {
    x.clone().symmetric_eigen().eigenvalues.min()
}

#[test]
fn lti_dare_scalar_closed_forms() {
    // x = a² x - a² b² x² / (r + b² x) + q  <=>  b² x² + (r - a² r - q b²) x - q r = 0,
    // the stabilizing root is the positive one.
    for &(a, b, q, r) in &[
        (2.0, 1.0, 1.0, 1.0),
        (0.5, 2.0, 3.0, 0.1),
        (0.0, 1.0, 1.0, 1.0),
        (-1.5, 0.1, 10.0, 2.0),
        (1.0, 1e-3, 1.0, 1.0),
        (0.99, 5.0, 1e-6, 1e3),
    ] {
        let x = dare(&one(a), &one(b), &one(q), &one(r)).unwrap()[(0, 0)];
        let bb = b * b;
        let p = r - a * a * r - q * bb;
        // Cancellation-free root of b² x² + p x - q r = 0.
        let want = if p < 0.0 {
            (-p + (p * p + 4.0 * bb * q * r).sqrt()) / (2.0 * bb)
        } else {
            2.0 * q * r / (p + (p * p + 4.0 * bb * q * r).sqrt())
        };
        assert!(
            (x - want).abs() <= 1e-13 * want,
            "a={a} b={b} q={q} r={r}: {x} vs {want}"
        );
        let d = dlqr(&one(a), &one(b), &one(q), &one(r)).unwrap();
        let k = b * want * a / (r + bb * want);
        assert!((d.k[(0, 0)] - k).abs() <= 1e-12 * k.abs().max(1e-300));
        assert!((d.poles[0].re - (a - b * k)).abs() <= 1e-13 * a.abs().max(1.0));
        assert!(d.poles[0].norm() < 1.0);
    }
}

#[test]
fn lti_dare_scalar_dlqe_closed_form() {
    // x[k+1] = a x + g w, y = c x + v: p solves c² p² + (rn - a² rn - g² qn c²) p - g² qn rn = 0.
    let (a, g, c, qn, rn) = (1.2, 0.7, 2.0, 3.0, 0.5);
    let e = dlqe(&one(a), &one(g), &one(c), &one(qn), &one(rn)).unwrap();
    let w = g * g * qn;
    let p2 = rn - a * a * rn - w * c * c;
    let p = (-p2 + (p2 * p2 + 4.0 * c * c * w * rn).sqrt()) / (2.0 * c * c);
    let mg = p * c / (c * c * p + rn);
    assert!((e.p[(0, 0)] - p).abs() <= 1e-13 * p);
    assert!((e.m[(0, 0)] - mg).abs() <= 1e-13 * mg);
    assert!((e.l[(0, 0)] - a * mg).abs() <= 1e-13 * a * mg);
    assert!((e.poles[0].re - (a - a * mg * c)).abs() <= 1e-13);
}

#[test]
fn lti_dare_golden_ratio() {
    // a = b = q = r = 1: s² - s - 1 = 0.
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let x = dare(&one(1.0), &one(1.0), &one(1.0), &one(1.0)).unwrap();
    assert!((x[(0, 0)] - phi).abs() <= 2.0 * f64::EPSILON * phi);
}

/// Random `(A, B, Q, R)` with `A` of spectral radius about 1.3 (unstable modes),
/// `m = max(1, n / 4)` inputs.
fn random_problem(
    rng: &mut StdRng,
    n: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let a0 = randn(rng, n, n);
    let a = &a0 * (1.3 / spectral_radius(&a0));
    let mi = (n / 4).max(1);
    let b = randn(rng, n, mi);
    let q = random_spd(rng, n, 0.1);
    let r = random_spd(rng, mi, 0.5);
    (a, b, q, r)
}

#[test]
fn lti_dare_random_residuals() {
    let mut rng = StdRng::seed_from_u64(20260516);
    for &n in &[1usize, 2, 3, 5, 8, 12, 20, 30, 40, 50] {
        for _ in 0..2 {
            let (a, b, q, r) = random_problem(&mut rng, n);
            let x = dare(&a, &b, &q, &r).unwrap_or_else(|e| panic!("n = {n}: {e}"));
            let tol = 1e-14 * n as f64;
            let res = dare_rel_res(&a, &b, &q, &r, &x);
            assert!(res <= tol, "n = {n}: residual {res:e} > {tol:e}");
            let lib = dare_residual(&a, &b, &q, &r, &x).unwrap();
            assert!(lib <= tol, "n = {n}: library residual {lib:e}");
            assert_eq!(x, x.transpose(), "n = {n}: X exactly symmetric");
            assert!(min_sym_eig(&x) >= 0.0, "n = {n}: X > 0 for Q > 0");
            let d = dlqr(&a, &b, &q, &r).unwrap();
            assert!(d.poles.iter().all(|p| p.norm() < 1.0), "n = {n}");
            // Optimal cost-to-go (Joseph form): S = A_cᵀ S A_c + Q + Kᵀ R K.
            let ac = &a - &b * &d.k;
            let joseph = ac.transpose() * &d.s * &ac + &q + d.k.transpose() * &r * &d.k;
            let e = (&joseph - &d.s).norm() / d.s.norm();
            assert!(e <= 1e-13 * n as f64, "n = {n}: Joseph form {e:e}");
        }
    }
}

#[test]
fn lti_dare_singular_a() {
    // A pure input delay chain (nilpotent shift) and a random system with a zero column.
    let n = 6;
    let a = DMatrix::from_fn(n, n, |i, j| if i == j + 1 { 1.0 } else { 0.0 });
    let mut b = DMatrix::zeros(n, 1);
    b[(0, 0)] = 1.0;
    let q = eye(n);
    let r = one(1.0);
    let x = dare(&a, &b, &q, &r).unwrap();
    assert!(dare_rel_res(&a, &b, &q, &r, &x) <= 1e-15);
    // Closed form: a unit at position i ≥ 1 of the chain moves down one place per sample
    // and leaves after n - i samples; u only reaches position 0, so doing nothing is optimal
    // for it: X_ii = n - i (i ≥ 1).
    for i in 1..n {
        assert!((x[(i, i)] - (n - i) as f64).abs() <= 1e-13 * n as f64);
    }
    let mut rng = StdRng::seed_from_u64(77);
    let (mut a, b, q, r) = random_problem(&mut rng, 10);
    a.column_mut(3).fill(0.0);
    let x = dare(&a, &b, &q, &r).unwrap();
    assert!(dare_rel_res(&a, &b, &q, &r, &x) <= 1e-13);
}

#[test]
fn lti_dare_dlqe_identities() {
    let mut rng = StdRng::seed_from_u64(4242);
    for &n in &[2usize, 6, 16, 32] {
        let a0 = randn(&mut rng, n, n);
        let a = &a0 * (1.1 / spectral_radius(&a0));
        let p_out = (n / 3).max(1);
        let c = randn(&mut rng, p_out, n);
        let g = randn(&mut rng, n, 2);
        let qn = random_spd(&mut rng, 2, 0.2);
        let rn = random_spd(&mut rng, p_out, 0.3);
        let e = dlqe(&a, &g, &c, &qn, &rn).unwrap();
        let w = &g * &qn * g.transpose();
        // The dual DARE.
        let p = dare(&a.transpose(), &c.transpose(), &w, &rn).unwrap();
        assert_eq!(e.p, p);
        // L = A M, M = P Cᵀ (C P Cᵀ + Rn)⁻¹.
        let s = &c * &e.p * c.transpose() + &rn;
        let mm = &e.p * c.transpose() * s.clone().try_inverse().unwrap();
        assert!((&e.m - &mm).norm() <= 1e-12 * mm.norm(), "n = {n}");
        assert!((&e.l - &a * &e.m).norm() <= 1e-13 * e.l.norm(), "n = {n}");
        // Fixed point of the predictor-corrector recursion: Z = (I - M C) P (a posteriori),
        // P = A Z Aᵀ + G Qn Gᵀ.
        let z = (eye(n) - &e.m * &c) * &e.p;
        let pn = &a * &z * a.transpose() + &w;
        let err = (&pn - &e.p).norm() / e.p.norm();
        assert!(
            err <= 1e-13 * n as f64,
            "n = {n}: recursion fixed point {err:e}"
        );
        assert!(e.poles.iter().all(|p| p.norm() < 1.0));
        assert_eq!(e.poles.len(), n);
    }
}

#[test]
fn lti_dare_undetectable_unstable_mode_is_stabilized() {
    // Mode 1.5 invisible to Q: the stabilizing solution still exists (X ≥ 0, not > 0).
    let a = m(2, 2, &[1.5, 0.0, 0.0, 0.5]);
    let b = m(2, 1, &[1.0, 1.0]);
    let q = m(2, 2, &[0.0, 0.0, 0.0, 1.0]);
    let d = dlqr(&a, &b, &q, &one(1.0)).unwrap();
    assert!(dare_rel_res(&a, &b, &q, &one(1.0), &d.s) <= 1e-15);
    assert!(d.poles.iter().all(|p| p.norm() < 1.0));
}

#[test]
fn lti_dare_errors() {
    // Uncontrollable unstable mode 1.5.
    let a = m(2, 2, &[1.5, 0.0, 0.0, 0.5]);
    let b = m(2, 1, &[0.0, 1.0]);
    match dare(&a, &b, &eye(2), &one(1.0)) {
        Err(LtiError::NotStabilizable { mode }) => assert!(mode.starts_with("1.5e0"), "{mode}"),
        other => panic!("expected NotStabilizable, got {other:?}"),
    }
    // Uncontrollable mode on the unit circle (-1) is not stabilizable either.
    let a1 = m(2, 2, &[-1.0, 0.0, 0.0, 0.5]);
    assert!(matches!(
        dare(&a1, &b, &eye(2), &one(1.0)),
        Err(LtiError::NotStabilizable { .. })
    ));
    // Rotation by 0.3 rad (modes on the unit circle) with Q = 0: unobservable unit-circle
    // modes, the pencil has eigenvalues on the circle.
    let (cs, sn) = (0.3f64.cos(), 0.3f64.sin());
    let rot = m(2, 2, &[cs, -sn, sn, cs]);
    let b2 = m(2, 1, &[0.0, 1.0]);
    let e = dare(&rot, &b2, &DMatrix::zeros(2, 2), &one(1.0)).unwrap_err();
    assert!(matches!(e, LtiError::NotDetectable { .. }), "{e:?}");
    assert!(e.to_string().contains("not detectable"));
    // Indefinite Q: a = 1, b = 1, r = 1, q = -1 has x² + x + 1 = 0 (no real root): the
    // pencil's eigenvalues are on the unit circle.
    let e = dare(&one(1.0), &one(1.0), &one(-1.0), &one(1.0)).unwrap_err();
    match e {
        LtiError::UnitCircleEigenvalues { modulus } => {
            assert!((modulus - 1.0).abs() < 1e-6, "{modulus}")
        }
        other => panic!("expected UnitCircleEigenvalues, got {other:?}"),
    }
    // Bad input. (An R that is not positive definite is not bad input by itself: R = 0 and
    // R = -1 for this pair are solved / refused in lti_dare_singular_r.rs.)
    assert!(matches!(
        dare(&m(2, 3, &[0.0; 6]), &b, &eye(2), &one(1.0)),
        Err(LtiError::NotSquare { .. })
    ));
    assert!(matches!(
        dare(&a, &b, &eye(3), &one(1.0)),
        Err(LtiError::Dimension {
            what: "dare: Q",
            ..
        })
    ));
    let mut qnan = eye(2);
    qnan[(1, 0)] = f64::NAN;
    assert!(matches!(
        dare(&a, &m(2, 1, &[1.0, 1.0]), &qnan, &one(1.0)),
        Err(LtiError::NonFinite {
            what: "dare: Q",
            row: 1,
            col: 0
        })
    ));
    assert!(matches!(
        dare(
            &a,
            &m(2, 1, &[1.0, 1.0]),
            &m(2, 2, &[1.0, 0.5, 0.0, 1.0]),
            &one(1.0)
        ),
        Err(LtiError::NotSymmetric {
            what: "dare: Q",
            ..
        })
    ));
    // dlqe: (C, A) not detectable (mode 1.5 invisible), and Rn not definite.
    let c = m(1, 2, &[0.0, 1.0]);
    assert!(matches!(
        dlqe(&a, &eye(2), &c, &eye(2), &one(1.0)),
        Err(LtiError::NotDetectable { .. })
    ));
    assert!(matches!(
        dlqe(&a, &eye(2), &m(1, 2, &[1.0, 1.0]), &eye(2), &one(0.0)),
        Err(LtiError::NotDefinite {
            what: "dlqe: Rn",
            ..
        })
    ));
    // Empty system.
    assert_eq!(
        dare(
            &DMatrix::zeros(0, 0),
            &DMatrix::zeros(0, 1),
            &DMatrix::zeros(0, 0),
            &one(1.0)
        )
        .unwrap()
        .shape(),
        (0, 0)
    );
}

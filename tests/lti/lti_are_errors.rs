//! Bad input and unsolvable problems: typed errors, never panics, never a wrong answer.

use dss_nn::lti::LtiError;
use dss_nn::lti::real_schur;
use dss_nn::lti::riccati::{care, lqe, lqr};
use dss_nn::lti::{dlyap, lyap, sylvester};
use nalgebra::DMatrix;

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn eye(n: usize) -> DMatrix<f64> {
    DMatrix::identity(n, n)
}

#[test]
fn lti_are_not_stabilizable() {
    // Unreachable block with eigenvalue +0.5 (B zero there).
    let a = m(3, 3, &[0.0, 1.0, 1.0, -1.0, -1.0, 0.0, 0.0, 0.0, 0.5]);
    let b = m(3, 1, &[0.0, 1.0, 0.0]);
    let e = care(&a, &b, &eye(3), &eye(1)).unwrap_err();
    match &e {
        LtiError::NotStabilizable { mode } => assert!(mode.starts_with("5e-1"), "{mode}"),
        other => panic!("expected NotStabilizable, got {other:?}"),
    }
    assert!(e.to_string().contains("not stabilizable"));
    assert!(matches!(
        lqr(&a, &b, &eye(3), &eye(1)),
        Err(LtiError::NotStabilizable { .. })
    ));
}

#[test]
fn lti_are_imaginary_axis_cases() {
    // Undamped oscillator, no input: uncontrollable modes ±i.
    let a = m(2, 2, &[0.0, 1.0, -1.0, 0.0]);
    let b0 = DMatrix::zeros(2, 1);
    assert!(matches!(
        care(&a, &b0, &eye(2), &eye(1)),
        Err(LtiError::NotStabilizable { .. })
    ));
    // Same oscillator with an input but Q = 0: modes ±i unobservable -> Hamiltonian
    // eigenvalues ±i, no stabilizing solution.
    let b = m(2, 1, &[0.0, 1.0]);
    assert!(matches!(
        care(&a, &b, &DMatrix::zeros(2, 2), &eye(1)),
        Err(LtiError::NotDetectable { .. })
    ));
    // Indefinite Q: -X² - 1 = 0 has no real solution (H eigenvalues ±i).
    assert_eq!(
        care(
            &m(1, 1, &[0.0]),
            &m(1, 1, &[1.0]),
            &m(1, 1, &[-1.0]),
            &eye(1)
        ),
        Err(LtiError::ImaginaryAxisEigenvalues)
    );
    // 2x2 indefinite: oscillator with Q = -I (H has eigenvalues on the axis).
    assert_eq!(
        care(&a, &b, &(-eye(2)), &eye(1)).unwrap_err(),
        LtiError::ImaginaryAxisEigenvalues
    );
}

#[test]
fn lti_are_lqe_duality_errors() {
    // (C, A) not detectable: unstable mode 1 invisible to C.
    let a = m(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let c = m(1, 2, &[0.0, 1.0]);
    assert!(matches!(
        lqe(&a, &eye(2), &c, &eye(2), &eye(1)),
        Err(LtiError::NotDetectable { .. })
    ));
    // Rn not positive definite.
    assert!(matches!(
        lqe(
            &a,
            &eye(2),
            &m(1, 2, &[1.0, 1.0]),
            &eye(2),
            &m(1, 1, &[0.0])
        ),
        Err(LtiError::NotDefinite {
            what: "lqe: Rn",
            ..
        })
    ));
    // Shapes.
    assert!(matches!(
        lqe(&a, &eye(3), &c, &eye(3), &eye(1)),
        Err(LtiError::Dimension { what: "lqe: G", .. })
    ));
    assert!(matches!(
        lqe(&a, &eye(2), &m(1, 3, &[1.0, 0.0, 0.0]), &eye(2), &eye(1)),
        Err(LtiError::Dimension { what: "lqe: C", .. })
    ));
    assert!(matches!(
        lqe(&a, &eye(2), &c, &eye(3), &eye(1)),
        Err(LtiError::Dimension {
            what: "lqe: Qn",
            ..
        })
    ));
    assert!(matches!(
        lqe(&a, &eye(2), &c, &eye(2), &eye(2)),
        Err(LtiError::Dimension {
            what: "lqe: Rn",
            ..
        })
    ));
    assert!(matches!(
        lqe(&a, &eye(2), &c, &m(2, 2, &[1.0, 0.5, 0.0, 1.0]), &eye(1)),
        Err(LtiError::NotSymmetric {
            what: "lqe: Qn",
            ..
        })
    ));
}

#[test]
fn lti_are_care_bad_input() {
    let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let q = eye(2);
    let r = eye(1);
    assert!(matches!(
        care(&DMatrix::zeros(2, 3), &b, &q, &r),
        Err(LtiError::NotSquare {
            what: "care: A",
            rows: 2,
            cols: 3
        })
    ));
    assert!(matches!(
        care(&a, &DMatrix::zeros(3, 1), &q, &r),
        Err(LtiError::Dimension {
            what: "care: B",
            ..
        })
    ));
    assert!(matches!(
        care(&a, &b, &eye(3), &r),
        Err(LtiError::Dimension {
            what: "care: Q",
            ..
        })
    ));
    assert!(matches!(
        care(&a, &b, &q, &eye(2)),
        Err(LtiError::Dimension {
            what: "care: R",
            ..
        })
    ));
    let mut an = a.clone();
    an[(1, 0)] = f64::NAN;
    assert_eq!(
        care(&an, &b, &q, &r),
        Err(LtiError::NonFinite {
            what: "care: A",
            row: 1,
            col: 0
        })
    );
    let mut bi = b.clone();
    bi[(0, 0)] = f64::INFINITY;
    assert!(matches!(
        care(&a, &bi, &q, &r),
        Err(LtiError::NonFinite {
            what: "care: B",
            ..
        })
    ));
    assert!(matches!(
        care(&a, &b, &m(2, 2, &[1.0, f64::NAN, f64::NAN, 1.0]), &r),
        Err(LtiError::NonFinite {
            what: "care: Q",
            ..
        })
    ));
    assert!(matches!(
        care(&a, &b, &q, &m(1, 1, &[f64::NAN])),
        Err(LtiError::NonFinite {
            what: "care: R",
            ..
        })
    ));
    // R not positive definite: negative, zero, indefinite 2x2.
    for rr in [m(1, 1, &[-1.0]), m(1, 1, &[0.0])] {
        let e = care(&a, &b, &q, &rr).unwrap_err();
        assert_eq!(
            e,
            LtiError::NotDefinite {
                what: "care: R",
                kind: ""
            }
        );
        assert!(e.to_string().contains("positive definite"));
    }
    let b2 = m(2, 2, &[1.0, 0.0, 0.0, 1.0]);
    assert!(matches!(
        care(&a, &b2, &q, &m(2, 2, &[1.0, 2.0, 2.0, 1.0])),
        Err(LtiError::NotDefinite {
            what: "care: R",
            ..
        })
    ));
    // Asymmetric weights.
    assert!(matches!(
        care(&a, &b, &m(2, 2, &[1.0, 0.1, 0.0, 1.0]), &r),
        Err(LtiError::NotSymmetric {
            what: "care: Q",
            ..
        })
    ));
    assert!(matches!(
        lqr(&a, &b2, &q, &m(2, 2, &[1.0, 0.1, 0.0, 1.0])),
        Err(LtiError::NotSymmetric {
            what: "care: R",
            ..
        })
    ));
    // Empty system is fine.
    assert_eq!(
        care(
            &DMatrix::zeros(0, 0),
            &DMatrix::zeros(0, 0),
            &DMatrix::zeros(0, 0),
            &DMatrix::zeros(0, 0)
        )
        .unwrap()
        .shape(),
        (0, 0)
    );
}

#[test]
fn lti_are_lyap_bad_input() {
    let a = m(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
    assert!(matches!(
        lyap(&DMatrix::zeros(2, 3), &eye(2)),
        Err(LtiError::NotSquare { .. })
    ));
    assert!(matches!(
        lyap(&a, &eye(3)),
        Err(LtiError::Dimension {
            what: "lyap: Q",
            ..
        })
    ));
    assert!(matches!(
        lyap(&a, &m(2, 2, &[1.0, f64::NAN, 0.0, 1.0])),
        Err(LtiError::NonFinite {
            what: "lyap: Q",
            row: 0,
            col: 1
        })
    ));
    assert!(matches!(
        dlyap(&a, &eye(3)),
        Err(LtiError::Dimension {
            what: "dlyap: Q",
            ..
        })
    ));
    assert!(matches!(
        dlyap(&m(1, 1, &[f64::INFINITY]), &eye(1)),
        Err(LtiError::NonFinite { .. })
    ));
    assert!(matches!(
        sylvester(&a, &eye(3), &DMatrix::zeros(3, 3)),
        Err(LtiError::Dimension {
            what: "sylvester: C",
            ..
        })
    ));
    assert!(matches!(
        sylvester(&a, &DMatrix::zeros(1, 2), &DMatrix::zeros(2, 1)),
        Err(LtiError::NotSquare {
            what: "sylvester: B",
            ..
        })
    ));
    assert!(matches!(
        real_schur(&m(1, 1, &[f64::NAN])),
        Err(LtiError::NonFinite { .. })
    ));
    // Singular operators: eigenvalues 1 and -1 in lyap (λᵢ + λⱼ = 0), a unit-circle
    // eigenvalue in dlyap.
    assert!(matches!(
        lyap(&m(2, 2, &[1.0, 0.0, 0.0, -1.0]), &eye(2)),
        Err(LtiError::NoUniqueSolution { .. })
    ));
    assert!(matches!(
        dlyap(&m(2, 2, &[0.0, 1.0, -1.0, 0.0]), &eye(2)),
        Err(LtiError::NoUniqueSolution { .. })
    ));
}

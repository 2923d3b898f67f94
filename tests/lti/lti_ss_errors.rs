//! Bad input gives typed errors, never panics.

use dss_nn::lti::FeedbackSign;
use dss_nn::lti::{Discretization, zoh_matrices};
use dss_nn::lti::{LtiError, StateSpace, TimeBase};
use dss_nn::lti::{Poly, TransferFunction};
use nalgebra::{Complex, DMatrix};
use proptest::prelude::*;

const C: TimeBase = TimeBase::Continuous;
const D: TimeBase = TimeBase::Discrete { ts: 0.1 };

fn z(r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::zeros(r, c)
}

fn first_order(time: TimeBase) -> StateSpace {
    StateSpace::new(
        DMatrix::from_element(1, 1, -1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        z(1, 1),
        time,
    )
    .unwrap()
}

#[test]
fn lti_ss_bad_shapes_and_values() {
    assert!(matches!(
        StateSpace::new(z(2, 3), z(2, 1), z(1, 2), z(1, 1), C),
        Err(LtiError::NotSquare {
            what: "A",
            rows: 2,
            cols: 3
        })
    ));
    assert!(matches!(
        StateSpace::new(z(2, 2), z(3, 1), z(1, 2), z(1, 1), C),
        Err(LtiError::Dimension { what: "B rows", .. })
    ));
    assert!(matches!(
        StateSpace::new(z(2, 2), z(2, 1), z(1, 3), z(1, 1), C),
        Err(LtiError::Dimension {
            what: "C columns",
            ..
        })
    ));
    assert!(matches!(
        StateSpace::new(z(2, 2), z(2, 1), z(1, 2), z(2, 1), C),
        Err(LtiError::Dimension { what: "D", .. })
    ));
    let mut a = z(2, 2);
    a[(1, 0)] = f64::NAN;
    assert!(matches!(
        StateSpace::new(a, z(2, 1), z(1, 2), z(1, 1), C),
        Err(LtiError::NonFinite {
            what: "A",
            row: 1,
            col: 0
        })
    ));
    for ts in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            first_order(C).c2d(ts, Discretization::Zoh),
            Err(LtiError::BadSamplePeriod(_))
        ));
        assert!(matches!(
            first_order(C).c2d(ts, Discretization::Tustin),
            Err(LtiError::BadSamplePeriod(_))
        ));
        assert!(matches!(
            zoh_matrices(&z(1, 1), &z(1, 1), ts),
            Err(LtiError::BadSamplePeriod(_))
        ));
        assert!(matches!(
            TransferFunction::new(&[1.0], &[1.0, 1.0], TimeBase::Discrete { ts }),
            Err(LtiError::BadSamplePeriod(_))
        ));
    }
    assert!(matches!(
        first_order(D).c2d(0.1, Discretization::Zoh),
        Err(LtiError::WrongTimeBase {
            what: "c2d",
            needed: "continuous"
        })
    ));
    assert!(matches!(
        zoh_matrices(&z(2, 2), &z(3, 1), 0.1),
        Err(LtiError::Dimension { .. })
    ));
    // Tustin with a pole at s = 2/ts.
    let p = StateSpace::new(
        DMatrix::from_element(1, 1, 20.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        z(1, 1),
        C,
    )
    .unwrap();
    assert!(matches!(
        p.c2d(0.1, Discretization::Tustin),
        Err(LtiError::Singular { .. })
    ));
}

#[test]
fn lti_ss_bad_transfer_functions() {
    assert!(matches!(
        TransferFunction::new(&[1.0, 0.0, 0.0], &[1.0, 1.0], C),
        Err(LtiError::Improper { num: 2, den: 1 })
    ));
    assert!(matches!(
        TransferFunction::new(&[1.0], &[0.0, 1.0, 1.0], C),
        Err(LtiError::ZeroLeading {
            what: "denominator"
        })
    ));
    assert!(matches!(
        TransferFunction::new(&[1.0], &[], C),
        Err(LtiError::ZeroLeading {
            what: "denominator"
        })
    ));
    assert!(matches!(
        TransferFunction::new(&[], &[1.0], C),
        Err(LtiError::ZeroLeading { what: "numerator" })
    ));
    assert!(matches!(
        TransferFunction::new(&[1.0, f64::NAN], &[1.0, 1.0], C),
        Err(LtiError::NonFinite {
            what: "numerator",
            row: 1,
            ..
        })
    ));
    assert!(matches!(
        TransferFunction::new(&[1.0], &[1.0, f64::INFINITY], C),
        Err(LtiError::NonFinite {
            what: "denominator",
            row: 1,
            ..
        })
    ));
    // Leading zeros of the numerator are stripped, so this is proper.
    let tf = TransferFunction::new(&[0.0, 0.0, 3.0], &[1.0, 1.0], C).unwrap();
    assert_eq!(tf.num().coeffs(), &[3.0]);
    // The zero transfer function is allowed and realizes with no states.
    let zero = TransferFunction::new(&[0.0], &[1.0, 2.0], C).unwrap();
    assert!(zero.num().is_zero());
    let ss = zero.to_ss().unwrap();
    assert_eq!(ss.n_states(), 0);
    assert_eq!(ss.d()[(0, 0)], 0.0);
    assert!(matches!(Poly::new(&[]), Err(LtiError::ZeroLeading { .. })));
    assert!(matches!(
        Poly::new(&[0.0, 0.0]),
        Err(LtiError::ZeroLeading { .. })
    ));
    assert!(Poly::zero().is_zero());
    let a = TransferFunction::new(&[1.0], &[1.0, 1.0], C).unwrap();
    let b = TransferFunction::new(&[1.0], &[1.0, 1.0], D).unwrap();
    assert!(matches!(a.series(&b), Err(LtiError::TimeBaseMismatch(..))));
    assert!(matches!(
        a.parallel(&b),
        Err(LtiError::TimeBaseMismatch(..))
    ));
    assert!(matches!(
        StateSpace::from_tf_matrix(&[vec![a.clone(), b]]),
        Err(LtiError::TimeBaseMismatch(..))
    ));
    assert!(matches!(
        StateSpace::from_tf_matrix(&[vec![a.clone(), a.clone()], vec![a]]),
        Err(LtiError::Dimension { .. })
    ));
    assert!(matches!(
        StateSpace::from_tf_matrix(&[]),
        Err(LtiError::Dimension { .. })
    ));
}

#[test]
fn lti_ss_bad_interconnections() {
    let g = first_order(C);
    let two = StateSpace::gain(DMatrix::from_element(2, 2, 1.0), C).unwrap();
    assert!(matches!(g.series(&two), Err(LtiError::Dimension { .. })));
    assert!(matches!(g.parallel(&two), Err(LtiError::Dimension { .. })));
    assert!(matches!(
        g.feedback(&two, FeedbackSign::Negative),
        Err(LtiError::Dimension { .. })
    ));
    assert!(matches!(
        g.stack_outputs(&two),
        Err(LtiError::Dimension { .. })
    ));
    assert!(matches!(
        g.concat_inputs(&two),
        Err(LtiError::Dimension { .. })
    ));
    assert!(matches!(
        g.series(&first_order(D)),
        Err(LtiError::TimeBaseMismatch(..))
    ));
    assert!(matches!(
        g.append(&first_order(D)),
        Err(LtiError::TimeBaseMismatch(..))
    ));
    // Algebraic loop 1 + D_g D_k = 0.
    let dg = StateSpace::gain(DMatrix::from_element(1, 1, 1.0), C).unwrap();
    let dk = StateSpace::gain(DMatrix::from_element(1, 1, -1.0), C).unwrap();
    assert!(matches!(
        dg.feedback(&dk, FeedbackSign::Negative),
        Err(LtiError::Singular { .. })
    ));
    assert!(dg.feedback(&dk, FeedbackSign::Positive).is_ok());
    assert!(matches!(
        g.select_inputs(&[0, 1]),
        Err(LtiError::IndexOutOfRange {
            what: "select_inputs",
            index: 1,
            size: 1
        })
    ));
    assert!(matches!(
        g.select_outputs(&[3]),
        Err(LtiError::IndexOutOfRange {
            what: "select_outputs",
            index: 3,
            size: 1
        })
    ));
    assert!(matches!(
        g.similarity(&z(1, 1)),
        Err(LtiError::Singular { .. })
    ));
    assert!(matches!(
        g.similarity(&z(2, 2)),
        Err(LtiError::Dimension { .. })
    ));
    // Evaluation at a pole, DC gain of an integrator.
    assert!(matches!(
        g.eval(Complex::new(-1.0, 0.0)),
        Err(LtiError::Singular { .. })
    ));
    let integ = StateSpace::new(
        z(1, 1),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        z(1, 1),
        C,
    )
    .unwrap();
    assert!(matches!(integ.dc_gain(), Err(LtiError::Singular { .. })));
    assert!(matches!(
        integ.freq_response(&[0.0]),
        Err(LtiError::Singular { .. })
    ));
    assert!(matches!(
        integ.freq_response(&[f64::NAN]),
        Err(LtiError::NonFinite { .. })
    ));
    let dint = StateSpace::new(
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        z(1, 1),
        D,
    )
    .unwrap();
    assert!(matches!(dint.dc_gain(), Err(LtiError::Singular { .. })));
    assert!(matches!(
        g.minreal(Some(-1.0)),
        Err(LtiError::BadTolerance { .. })
    ));
    assert!(matches!(
        g.minreal(Some(f64::NAN)),
        Err(LtiError::BadTolerance { .. })
    ));
}

fn entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3..1e3f64,
        1 => Just(0.0),
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(1e300), Just(-1e-300)],
    ]
}

fn matrix(max: usize) -> impl Strategy<Value = DMatrix<f64>> {
    (0..=max, 0..=max).prop_flat_map(|(r, c)| {
        proptest::collection::vec(entry(), r * c).prop_map(move |v| DMatrix::from_vec(r, c, v))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn lti_ss_garbage_never_panics(
        a in matrix(4), b in matrix(4), c in matrix(4), d in matrix(4),
        ts in prop_oneof![Just(0.1), Just(-1.0), Just(0.0), 1e-6..10.0f64],
        w in prop_oneof![Just(0.0), -1e3..1e3f64, Just(f64::NAN)],
    ) {
        let _ = zoh_matrices(&a, &b, ts);
        if let Ok(sys) = StateSpace::new(a, b, c, d, C) {
            let _ = sys.poles();
            let _ = sys.is_stable();
            let _ = sys.dc_gain();
            let _ = sys.eval(Complex::new(0.0, w));
            let _ = sys.freq_response(&[w, 1.0]);
            let _ = sys.balance();
            let _ = sys.minreal(None);
            let _ = sys.c2d(ts, Discretization::Zoh);
            let _ = sys.c2d(ts, Discretization::Tustin);
            let _ = sys.feedback(&sys, FeedbackSign::Negative);
            let _ = sys.series(&sys);
            let _ = sys.select_inputs(&[0, 2]);
        }
    }

    #[test]
    fn lti_ss_garbage_tf_never_panics(
        num in proptest::collection::vec(entry(), 0..5),
        den in proptest::collection::vec(entry(), 0..5),
    ) {
        if let Ok(tf) = TransferFunction::new(&num, &den, C) {
            let _ = tf.poles();
            let _ = tf.zeros();
            let _ = tf.eval(Complex::new(0.3, 1.0));
            let _ = tf.to_ss();
            let _ = StateSpace::from_tf_matrix(&[vec![tf.clone(), tf]]);
        }
    }
}

fn finite_entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -1e3..1e3f64,
        1 => Just(0.0),
        1 => prop_oneof![Just(1e300), Just(-1e-300), Just(1e30), Just(-1e160)],
    ]
}

fn consistent_system()
-> impl Strategy<Value = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    (0..=5usize, 0..=3usize, 0..=3usize).prop_flat_map(|(n, m, p)| {
        (
            proptest::collection::vec(finite_entry(), n * n),
            proptest::collection::vec(finite_entry(), n * m),
            proptest::collection::vec(finite_entry(), p * n),
            proptest::collection::vec(finite_entry(), p * m),
        )
            .prop_map(move |(a, b, c, d)| {
                (
                    DMatrix::from_vec(n, n, a),
                    DMatrix::from_vec(n, m, b),
                    DMatrix::from_vec(p, n, c),
                    DMatrix::from_vec(p, m, d),
                )
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn lti_ss_consistent_garbage_never_panics(
        (a, b, c, d) in consistent_system(),
        ts in prop_oneof![Just(0.1), Just(-1.0), 1e-6..10.0f64],
        w in prop_oneof![Just(0.0), -1e3..1e3f64],
    ) {
        let ok = StateSpace::new(a, b, c, d, C);
        prop_assume!(ok.is_ok());
        let sys = ok.unwrap();
        let _ = sys.poles();
        let _ = sys.is_stable();
        let _ = sys.dc_gain();
        let _ = sys.eval(Complex::new(0.0, w));
        let _ = sys.freq_response(&[w, 1.0]);
        let _ = sys.balance();
        let _ = sys.minreal(None);
        let _ = sys.controllable_dim(Some(1e-8));
        let _ = sys.c2d(ts, Discretization::Zoh);
        let _ = sys.c2d(ts, Discretization::Tustin);
        let _ = sys.feedback(&sys.negate(), FeedbackSign::Negative);
        let _ = sys.feedback(&sys.negate(), FeedbackSign::Positive);
        let _ = sys.series(&sys);
        let _ = sys.similarity(&DMatrix::identity(sys.n_states(), sys.n_states()));
        let _ = sys.select_inputs(&[0, 2]);
        let _ = sys.select_outputs(&[1]);
    }
}

/// Regression: an overflowing `[A B] ts` made nalgebra's expm square 2^64 times (a hang).
#[test]
fn lti_ss_zoh_huge_norm_is_refused_not_hung() {
    let a = DMatrix::from_element(2, 2, 1e300);
    let b = DMatrix::from_element(2, 1, 1.0);
    assert!(matches!(
        zoh_matrices(&a, &b, 10.0),
        Err(LtiError::NonFinite { .. } | LtiError::TooLarge { .. })
    ));
    let a = DMatrix::from_element(2, 2, -1e30);
    assert!(matches!(
        zoh_matrices(&a, &b, 1.0),
        Err(LtiError::TooLarge { .. })
    ));
}

#[test]
fn lti_ss_overflowing_tf_product_is_rejected_downstream() {
    let big = TransferFunction::new(&[1e200], &[1e-200, 1.0], C).unwrap();
    let prod = big.series(&big).unwrap();
    assert!(prod.num().coeffs()[0].is_infinite());
    assert!(matches!(prod.zeros(), Err(LtiError::NonFinite { .. })));
    assert!(matches!(prod.to_ss(), Err(LtiError::NonFinite { .. })));
}

//! `NnCompensator::step` never panics and never outputs a non-finite `u_f` for finite
//! inputs, whatever the (valid) configuration and however large the inputs.

use dss_nn::nn::{BasisConfig, EModLaw, LawConfig, NnCompensator, ParamErrorLaw, SigmoidBasis};
use nalgebra::DMatrix;
use proptest::prelude::*;

fn finite_big() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0..10.0_f64,
        -1e150..1e150_f64,
        Just(0.0),
        Just(f64::MAX),
        Just(-f64::MAX)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn step_is_total_and_finite(
        param_error in any::<bool>(),
        gamma in prop_oneof![Just(0.0), 0.0..100.0_f64, Just(1e12)],
        sigma in 0.0..10.0_f64,
        k in 1e-4..1.0_f64,
        l in 1e-2..1e3_f64,
        taps in 1usize..4,
        spacing in 1usize..5,
        bias in any::<bool>(),
        bound in prop_oneof![Just(f64::INFINITY), 1e-3..1e6_f64],
        entries in proptest::collection::vec(-3.0..3.0_f64, 3 * 3 + 3 * 2 + 2 * 2),
        samples in proptest::collection::vec(finite_big(), 20 * (2 + 2 + 3)),
    ) {
        let cfg = BasisConfig { taps, tap_spacing: spacing, bias, b: 0.5, ..BasisConfig::default() };
        let basis = SigmoidBasis::new(&cfg, 2).unwrap();
        let law = if param_error {
            LawConfig::ParamError(ParamErrorLaw { gamma, sigma, k, l, ..ParamErrorLaw::default() })
        } else {
            LawConfig::EMod(EModLaw { gamma, sigma })
        };
        let a = DMatrix::from_column_slice(3, 3, &entries[..9]);
        let bu = DMatrix::from_column_slice(3, 2, &entries[9..15]);
        let f = DMatrix::from_column_slice(2, 2, &entries[15..19]);
        let mut nn = NnCompensator::new(&basis, &law, f, &a, &bu, 1e-3, bound).unwrap();
        let mut uf = [0.0; 2];
        for s in samples.chunks(7) {
            let _ = nn.step(&s[0..2], &s[2..4], &s[4..7], &mut uf);
            prop_assert!(uf.iter().all(|v| v.is_finite()), "uf = {:?}", uf);
            prop_assert!(nn.weights().iter().all(|v| v.is_finite()));
            prop_assert!(nn.monitor().weight_norm <= bound);
        }
    }
}

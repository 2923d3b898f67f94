//! `NnCompensator::step` performs no heap allocation (counting global allocator), at the
//! rig's sizes (nx = 32, nu = ny = nd = 2, N = 8) and at sizes above nalgebra's
//! `matrixmultiply` threshold (nu = 6, N = 12).

use dss_nn::nn::{BasisConfig, EModLaw, LawConfig, NnCompensator, ParamErrorLaw, SigmoidBasis};
use nalgebra::DMatrix;

use crate::counting_alloc::allocations;

fn check(nx: usize, nu: usize, nd: usize, taps: usize, law: LawConfig) {
    let cfg = BasisConfig {
        taps,
        b: 1.0,
        ..BasisConfig::default()
    };
    let basis = SigmoidBasis::new(&cfg, nd).unwrap();
    let a = DMatrix::from_fn(nx, nx, |i, j| if i == j { -2.0 } else { 0.01 });
    let bu = DMatrix::from_fn(nx, nu, |i, j| ((i + j) % 3) as f64 * 0.1);
    let f = DMatrix::identity(nu, nu);
    let mut nn = NnCompensator::new(&basis, &law, f, &a, &bu, 1e-3, 1e9).unwrap();
    let d = vec![0.3; nd];
    let y = vec![0.1; nu];
    let x = vec![0.2; nx];
    let y_nan = vec![f64::NAN; nu];
    let mut uf = vec![0.0; nu];
    let before = allocations();
    for _ in 0..100 {
        assert!(nn.step(&d, &y, &x, &mut uf).is_ok());
    }
    // a rejected sample must not allocate either
    assert!(!nn.step(&d, &y_nan, &x, &mut uf).is_ok());
    let after = allocations();
    assert_eq!(after - before, 0, "step allocated");
}

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn step_does_not_allocate() {
    // the counter does see allocations
    let c0 = allocations();
    let v = std::hint::black_box(vec![1.0_f64; 3]);
    assert!(allocations() > c0 && v.len() == 3);
    for law in [
        LawConfig::EMod(EModLaw::default()),
        LawConfig::ParamError(ParamErrorLaw::default()),
    ] {
        check(32, 2, 2, 4, law.clone());
        check(40, 6, 3, 4, law);
    }
}

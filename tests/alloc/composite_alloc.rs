//! `CompositeCompensator::step` allocates nothing (counting global allocator), at the
//! default size (12-state truncated G_yu of the paper closed loop, 6 displacement and 2
//! velocity taps per channel plus the bias: N = 17, 34 weights), exact and sliced Newton step.

use std::path::Path;

use dss_nn::nn::{CompositeCompensator, NnStatus};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

use crate::counting_alloc::allocations;

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn composite_step_does_not_allocate() {
    let sc =
        Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let cl = &setup.closed_loop();
    // the default law: velocity channels (strut-velocity model), low-passed learning signals;
    // and with the Newton factorization sliced over 3 samples
    let velocity = sc.rig.strut_velocity_model().unwrap();
    let sliced = dss_nn::nn::CompositeLaw {
        newton_slices: 3,
        ..sc.nn.composite.clone()
    };
    for law in [&sc.nn.composite, &sliced] {
        let mut comp = CompositeCompensator::with_velocity_model(
            law,
            2,
            &cl.a,
            &cl.b_u,
            &cl.c,
            1e-3,
            1e3,
            Some(&velocity),
        )
        .unwrap();
        let mut uf = [0.0; 2];
        let before = allocations();
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            let d = [2e-3 * (30.0 * t).sin(), 2e-3 * (30.0 * t + 1.0).sin()];
            let y = [1e-5 * (30.0 * t).cos(), 1e-5 * (30.0 * t).sin()];
            assert_eq!(comp.step(&d, &y, &[], &mut uf), NnStatus::Ok);
        }
        assert_eq!(allocations() - before, 0);
        assert!(comp.weight_vector().norm() > 0.0, "the law did not learn");
    }
}

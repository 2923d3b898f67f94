//! `DssController::step` / `step_measured` perform no heap allocation (counting global
//! allocator), for all three controller kinds and the three law-(32) state sources (the
//! `true-state` one with the simulated rig's `plant_state`), law (32) in balanced
//! coordinates, over many steps including rejected (non-finite) inputs and a weight-bound
//! fault.

use std::path::Path;

use dss_nn::controller::DssController;
use dss_nn::controller::{ControllerKind, StateEstimate};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

use crate::counting_alloc::allocations;

fn count_step_allocs(c: &mut DssController) -> (usize, usize) {
    let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
    let mut not_ok = 0;
    let before = allocations();
    for k in 0..5000 {
        let t = k as f64 * 1e-3;
        let d = [2e-3 * (30.0 * t).sin(), 2e-3 * (20.0 * t).cos()];
        let mut y = [1e-4 * (50.0 * t).sin(), -1e-4 * (40.0 * t).cos()];
        if k % 997 == 0 {
            y[1] = f64::NAN;
        }
        let st = if k % 2 == 0 {
            c.step(&d, &y, &mut u, &mut uf)
        } else {
            let z2 = [0.5 * y[0], 0.5 * y[1]];
            c.step_measured(&d, &[1.5 * y[0], 1.5 * y[1]], &z2, &mut u, &mut uf)
        };
        not_ok += usize::from(!st.is_ok());
        std::hint::black_box(&u);
    }
    (allocations() - before, not_ok)
}

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn step_does_not_allocate() {
    // the counter does see allocations
    let c0 = allocations();
    let v = std::hint::black_box(vec![1.0_f64; 3]);
    assert!(allocations() > c0 && v.len() == 3);

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml");
    let base = Scenario::load(&path).unwrap();
    for (estimate, bound) in [
        (StateEstimate::Observer, 1e3),
        (StateEstimate::ModelState, 1e3),
        (StateEstimate::Observer, 1e-9), // every NN update rejected: the fault path
    ] {
        let mut sc = base.clone();
        sc.nn.state_estimate = estimate;
        sc.nn.weight_bound = bound;
        let setup = Setup::new(&sc).unwrap();
        for kind in [
            ControllerKind::Lqr,
            ControllerKind::LqrNnEmod,
            ControllerKind::LqrNnParamError,
        ] {
            let mut c = setup.controller(kind).unwrap();
            let (allocs, not_ok) = count_step_allocs(&mut c);
            assert_eq!(
                allocs,
                0,
                "{} ({estimate:?}, bound {bound}) allocated",
                kind.id()
            );
            // 6 NaN samples rejected (k = 0, 997, ..., 4985); all others Ok unless the bound bites
            if bound > 1.0 || kind == ControllerKind::Lqr {
                assert_eq!(not_ok, 6, "{}", kind.id());
            } else {
                assert_eq!(not_ok, 5000, "{}", kind.id());
            }
            c.reset();
            assert_eq!(count_step_allocs(&mut c).0, 0, "{} after reset", kind.id());
        }
    }
}

/// The `true-state` source on the simulated rig (`configs/matched.toml`): reading the rig's
/// plant state and the step that takes it allocate nothing; law (32) in balanced
/// coordinates (the map `T` applied in the step) neither.
pub fn true_state_and_balanced_steps_do_not_allocate() {
    use dss_nn::realtime::RigIo;
    use dss_nn::sim::SimRig;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sc = Scenario::load(&root.join("configs/matched.toml")).unwrap();
    sc.nn.state_estimate = StateEstimate::TrueState;
    let setup = Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let mut rig = SimRig::new(&setup, truth.as_mut(), signal.as_ref());
    let mut c = setup.controller(ControllerKind::LqrNnParamError).unwrap();
    let mut x_p = vec![0.0; c.n_plant_state()];
    let (mut d, mut z1, mut z2, mut u, mut uf) = ([0.0], [0.0], [0.0], [0.0], [0.0]);
    let before = allocations();
    for k in 0..3000u64 {
        rig.read(k, &mut d, &mut z1, &mut z2).unwrap();
        rig.plant_state(&mut x_p).unwrap();
        let y = [z1[0] - z2[0]];
        assert!(
            c.step_with_plant_state(&d, &y, &x_p, &mut u, &mut uf)
                .is_ok()
        );
        rig.write(k, &u).unwrap();
    }
    assert_eq!(allocations() - before, 0, "true-state");
    assert!(c.weights().unwrap().norm() > 0.0);

    let mut sc = Scenario::load(&root.join("configs/paper.toml")).unwrap();
    sc.nn.realization = dss_nn::design::Realization::Balanced;
    let setup = Setup::new(&sc).unwrap();
    let mut c = setup.controller(ControllerKind::LqrNnParamError).unwrap();
    let (allocs, not_ok) = count_step_allocs(&mut c);
    assert_eq!(allocs, 0, "balanced coordinates");
    assert_eq!(not_ok, 6);
}

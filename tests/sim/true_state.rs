//! The state sources of law (32) on the simulated rig: `true-state` is the rig's state in the
//! coordinates of the design model (36) where that state exists (a `plant = "tf"` DSS with the
//! `dss-linear` truth), and is refused everywhere else.
//!
//! Independent routes for the expected values: the design model (36) ZOH-discretized as one
//! 7-state block and driven by `[u; d]` (the `model-state` route: on this truth the same
//! linear system, computed with other matrix exponentials), and the DSS error measured by the
//! rig, `y = z1 - z2 = Cbar x_p` (noise-free sensors). Tolerance: `1e-10` relative to the
//! largest state entry (3000 samples of rounding in two different ZOH factorizations; measured
//! `5e-16` and `2e-15`).

use std::path::Path;

use dss_nn::controller::{ControllerKind, StateEstimate, StepStatus};
use dss_nn::export::write_export;
use dss_nn::realtime::RigIo;
use dss_nn::scenario::Scenario;
use dss_nn::signal::SignalConfig;
use dss_nn::sim::Setup;
use dss_nn::sim::SimRig;
use nalgebra::DVector;

fn repo(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn matched(seconds: f64) -> Scenario {
    let mut sc = Scenario::load(&repo("configs/matched.toml")).unwrap();
    if let SignalConfig::Chirp(c) = &mut sc.signal {
        c.duration = seconds;
    }
    sc.sensors.lvdt_noise_std = 0.0;
    sc.nn.state_estimate = StateEstimate::TrueState;
    // a learning gain that makes u_f matter within the run
    sc.nn.param_error.gamma = 300.0;
    sc.validate().unwrap();
    sc
}

#[test]
fn true_state_is_the_rigs_state_in_the_coordinates_of_36() {
    let sc = matched(3.0);
    let setup = Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let mut rig = SimRig::new(&setup, truth.as_mut(), signal.as_ref());
    let mut ctrl = setup.controller(ControllerKind::LqrNnParamError).unwrap();
    let n_p = setup.design_model().n_states();
    assert_eq!(ctrl.n_plant_state(), n_p);
    assert_eq!(n_p, 7, "x0 (3) + x1 (3) + x2 (1)");
    // the independent route: (36) on [u; d]
    let mut model = setup.design_model().clone();
    model.reset();
    let cbar = setup.plant().augmented().c;
    let (mut d, mut z1, mut z2) = ([0.0], [0.0], [0.0]);
    let (mut u, mut uf) = ([0.0], [0.0]);
    let mut x_p = vec![0.0; n_p];
    let (mut worst_model, mut worst_y, mut scale, mut max_uf) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..3000u64 {
        rig.read(k, &mut d, &mut z1, &mut z2).unwrap();
        let y = [z1[0] - z2[0]];
        rig.plant_state(&mut x_p).unwrap();
        let xv = DVector::from_column_slice(&x_p);
        scale = scale.max(xv.amax());
        worst_model = worst_model.max((&xv - model.state()).amax());
        worst_y = worst_y.max(((&cbar * &xv)[0] - y[0]).abs());
        let xh = ctrl.controller_state().clone();
        assert_eq!(
            ctrl.step_with_plant_state(&d, &y, &x_p, &mut u, &mut uf),
            StepStatus::Ok
        );
        // law (32) was given x = [x_p; x̂[k]] exactly
        let law = ctrl.law_state();
        assert_eq!(law.rows(0, n_p).as_slice(), &x_p[..], "k = {k}");
        assert_eq!(law.rows(n_p, xh.len()).as_slice(), xh.as_slice(), "k = {k}");
        max_uf = max_uf.max(uf[0].abs());
        model.advance(&[u[0], d[0]]);
        rig.write(k, &u).unwrap();
    }
    println!(
        "true-state vs design model: {:.2e}, Cbar x_p - y: {:.2e}, max |x_p| {scale:.2e}, max |u_f| {max_uf:.2e}",
        worst_model / scale,
        worst_y / scale
    );
    assert!(scale > 1e-4 && max_uf > 1e-4, "the run is not vacuous");
    assert!(worst_model < 1e-10 * scale, "model route {worst_model:e}");
    assert!(worst_y < 1e-10 * scale, "y route {worst_y:e}");
}

#[test]
fn true_state_is_refused_where_the_rig_does_not_determine_it() {
    // QM: the rigid-body truth (paper.toml, the option the README used before) and the
    // paper-linear truth (nominal.toml)
    for name in ["paper", "nominal"] {
        let mut sc = Scenario::load(&repo(&format!("configs/{name}.toml"))).unwrap();
        sc.nn.state_estimate = StateEstimate::TrueState;
        let e = sc.validate().unwrap_err();
        assert_eq!(e.field, "nn.state_estimate", "{name}");
        assert!(e.problem.contains("model-state"), "{name}: {e}");
        // a library user who skips validation is stopped when the controller is built
        let setup = Setup::new(&sc).unwrap();
        let err = setup
            .controller_parts(ControllerKind::LqrNnParamError)
            .unwrap_err()
            .to_string();
        assert!(err.contains("nn.state_estimate"), "{err}");
        // the other controllers do not use a state source
        assert!(setup.controller(ControllerKind::LqrNnEmod).is_ok());
        // the QM rig has no plant state of (36)
        let signal = setup.signal().unwrap();
        let mut truth = setup.truth().unwrap();
        let rig = SimRig::new(&setup, truth.as_mut(), signal.as_ref());
        let mut x_p = vec![0.0; setup.design_model().n_states()];
        assert!(rig.plant_state(&mut x_p).is_err());
    }
    // a design that models a delay the truth does not have
    let mut sc = matched(1.0);
    sc.design.method = dss_nn::design::DesignMethod::Discrete;
    sc.design.delay_samples = 1;
    let e = sc.validate().unwrap_err();
    assert_eq!(e.field, "nn.state_estimate");
    assert!(e.problem.contains("delay_samples"), "{e}");
    // where it exists, it needs the plant state every sample and cannot be exported
    let sc = matched(1.0);
    let setup = Setup::new(&sc).unwrap();
    let mut ctrl = setup.controller(ControllerKind::LqrNnParamError).unwrap();
    let (mut u, mut uf) = ([0.0], [0.0]);
    assert_eq!(
        ctrl.step(&[0.0], &[0.0], &mut u, &mut uf),
        StepStatus::LengthMismatch {
            what: "x_p",
            expected: 7,
            got: 0
        }
    );
    let mut lqr = setup.controller(ControllerKind::Lqr).unwrap();
    assert!(matches!(
        lqr.step_with_plant_state(&[0.0], &[0.0], &[0.0; 7], &mut u, &mut uf),
        StepStatus::LengthMismatch { what: "x_p", .. }
    ));
    let dir = std::env::temp_dir().join(format!("dss-nn-true-state-{}", std::process::id()));
    let err = write_export(&setup, &[ControllerKind::LqrNnParamError], &dir)
        .unwrap_err()
        .to_string();
    assert!(err.contains("true-state"), "{err}");
    assert!(!dir.join("export.json").exists());
}

#[test]
fn model_state_equals_true_state_on_the_dss_linear_truth() {
    // the same run with both sources: on this truth the design model is the rig, so the ISE
    // agrees to rounding (1e-9 relative: 30 s of learning amplify rounding differences)
    let mut sc = matched(30.0);
    let mut ise = Vec::new();
    for est in [StateEstimate::TrueState, StateEstimate::ModelState] {
        sc.nn.state_estimate = est;
        let setup = Setup::new(&sc).unwrap();
        let signal = setup.signal().unwrap();
        let mut truth = setup.truth().unwrap();
        let r = dss_nn::sim::run_controller(
            &setup,
            ControllerKind::LqrNnParamError,
            truth.as_mut(),
            signal.as_ref(),
            &mut dss_nn::sim::Quiet,
        )
        .unwrap();
        assert_eq!(r.status, dss_nn::sim::RunStatus::Completed);
        ise.push(dss_nn::sim::metrics::ise(&r.trace.y[0], r.trace.ts));
    }
    println!(
        "ISE true-state {:.10e}, model-state {:.10e}",
        ise[0], ise[1]
    );
    assert!((ise[0] - ise[1]).abs() < 1e-9 * ise[0]);
}

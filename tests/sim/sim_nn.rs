//! NN compensators inside the simulated DSS test (Sec. III, IV-B).

use std::path::Path;

use dss_nn::controller::ControllerKind;
use dss_nn::design::DssPlant;
use dss_nn::scenario::Scenario;
use dss_nn::sim::files::{summarize, summary_csv};
use dss_nn::sim::{Quiet, RunResult, RunStatus, run_controller};
use dss_nn::sim::{Setup, dss_plant};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng, rngs::StdRng};

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name);
    Scenario::load(&path).unwrap()
}

fn short(mut sc: Scenario, seconds: f64) -> Scenario {
    if let dss_nn::signal::SignalConfig::Chirp(c) = &mut sc.signal {
        c.duration = seconds;
        c.ramp_time = seconds;
    }
    sc
}

fn run(setup: &Setup, kind: ControllerKind) -> RunResult {
    let sc = &setup.scenario();
    let signal = dss_nn::signal::build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut truth = setup.truth().unwrap();
    run_controller(setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap()
}

#[test]
fn zero_learning_gain_equals_lqr_exactly() {
    let mut sc = short(scenario("paper.toml"), 5.0);
    sc.nn.emod.gamma = 0.0;
    sc.nn.param_error.gamma = 0.0;
    let setup = Setup::new(&sc).unwrap();
    let lqr = run(&setup, ControllerKind::Lqr);
    for kind in [ControllerKind::LqrNnEmod, ControllerKind::LqrNnParamError] {
        let r = run(&setup, kind);
        assert_eq!(r.status, RunStatus::Completed);
        assert!(
            r.trace.uf.iter().flatten().all(|v| *v == 0.0),
            "{kind:?}: u_f != 0"
        );
        assert_eq!(r.trace.y, lqr.trace.y, "{kind:?}: y differs from lqr");
        assert_eq!(r.trace.u, lqr.trace.u, "{kind:?}: u differs from lqr");
        assert_eq!(r.nn.unwrap().final_weight_norm, 0.0);
    }
}

fn transformed(plant: &DssPlant, seed: u64) -> DssPlant {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut t = |g: &dss_nn::lti::StateSpace| {
        let n = g.n_states();
        let m = DMatrix::identity(n, n)
            + DMatrix::from_fn(n, n, |_, _| 0.3 * (rng.random::<f64>() - 0.5));
        g.similarity(&m).unwrap()
    };
    DssPlant::new(t(plant.g0()), t(plant.g1()), t(plant.g2())).unwrap()
}

/// Law (18) with a fixed F does not use the realization of (12); the linear controller's
/// transfer functions do not depend on it either. So the whole run is invariant (to rounding)
/// under a similarity transform of the design blocks, while K and L change.
#[test]
fn emod_run_is_invariant_to_the_design_realization() {
    let sc = short(scenario("paper.toml"), 5.0);
    let a = Setup::new(&sc).unwrap();
    let b = Setup::with_plant(&sc, transformed(&dss_plant(&sc).unwrap(), 11)).unwrap();
    assert!((a.design().k() - b.design().k()).norm() > 1e-3 * a.design().k().norm());
    let ra = run(&a, ControllerKind::LqrNnEmod);
    let rb = run(&b, ControllerKind::LqrNnEmod);
    let scale = ra
        .trace
        .y
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    for (ya, yb) in ra.trace.y.iter().zip(&rb.trace.y) {
        for (p, q) in ya.iter().zip(yb) {
            assert!((p - q).abs() <= 1e-7 * scale, "y differs: {p} vs {q}");
        }
    }
}

#[test]
fn absurd_gain_is_reported_as_divergence_and_other_results_survive() {
    let mut sc = short(scenario("paper.toml"), 2.0);
    sc.nn.emod.gamma = 1e12;
    let setup = Setup::new(&sc).unwrap();
    let rows: Vec<_> = [ControllerKind::Lqr, ControllerKind::LqrNnEmod]
        .into_iter()
        .map(|k| {
            let r = run(&setup, k);
            (r.status.clone(), summarize(&r).unwrap())
        })
        .collect();
    assert_eq!(rows[0].0, RunStatus::Completed);
    match &rows[1].0 {
        RunStatus::Diverged { t, reason } => {
            assert!(*t < 2.0, "stopped at {t}");
            assert!(reason.contains("NN"), "{reason}");
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    let csv = summary_csv(&rows.iter().map(|r| r.1.clone()).collect::<Vec<_>>()).unwrap();
    assert!(csv.contains("lqr-nn-emod,\"diverged at t = "), "{csv}");
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
}

/// The paper scenario: both NN runs finish without divergence and law (18) lowers the ISE
/// below LQR alone (issue #5). Law (32)'s ordering is reported, not asserted.
#[test]
fn paper_scenario_nn_runs_finish_and_emod_beats_lqr() {
    let sc = scenario("paper.toml");
    let setup = Setup::new(&sc).unwrap();
    let ise = |k| {
        let r = run(&setup, k);
        assert_eq!(r.status, RunStatus::Completed, "{k:?}");
        summarize(&r).unwrap().ise_total
    };
    let lqr = ise(ControllerKind::Lqr);
    let emod = ise(ControllerKind::LqrNnEmod);
    let pe = ise(ControllerKind::LqrNnParamError);
    eprintln!("paper ISE total: lqr {lqr:e}, emod {emod:e}, param-error {pe:e}");
    assert!(emod < lqr, "emod {emod:e} vs lqr {lqr:e}");
    assert!(pe.is_finite() && pe > 0.0);
}

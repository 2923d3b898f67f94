//! `DssController` against the simulation: the controller fed the recorded `d`, `y` of a
//! `run_controller` run reproduces its recorded `u`, `u_f` bit for bit; the simulated rig
//! driven through `RigIo` (with and without the fixed-rate runner) reproduces the recorded
//! `y`; reset, determinism and the bad-data statuses.

use std::path::Path;
use std::time::Duration;

use dss_nn::controller::{ControllerKind, StateEstimate};
use dss_nn::controller::{DssController, Fault, StepStatus};
use dss_nn::nn::Divergence;
use dss_nn::realtime::{FixedRateRunner, RigIo, RunnerConfig};
use dss_nn::scenario::Scenario;
use dss_nn::signal::{SignalConfig, build_signal};
use dss_nn::sim::Setup;
use dss_nn::sim::SimRig;
use dss_nn::sim::{Quiet, RunResult, RunStatus, run_controller};

const KINDS: [ControllerKind; 4] = [
    ControllerKind::Lqr,
    ControllerKind::LqrNnEmod,
    ControllerKind::LqrNnParamError,
    ControllerKind::LqrNnComposite,
];

/// configs/nominal.toml (paper-linear truth, ideal sensors), shortened to `duration` s.
fn nominal(duration: f64) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/nominal.toml");
    let mut sc = Scenario::load(&path).unwrap();
    if let SignalConfig::Chirp(c) = &mut sc.signal {
        c.duration = duration;
        c.ramp_time = duration;
    } else {
        panic!("nominal.toml uses a chirp");
    }
    sc
}

fn simulate(sc: &Scenario, setup: &Setup, kind: ControllerKind) -> RunResult {
    let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
    let mut truth = setup.truth().unwrap();
    let r = run_controller(setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{}", kind.id());
    r
}

#[test]
fn replay_of_recorded_d_y_gives_recorded_u_uf_exactly() {
    for estimate in [StateEstimate::Observer, StateEstimate::ModelState] {
        let mut sc = nominal(3.0);
        sc.nn.state_estimate = estimate;
        // law (32) with the paper's gains learns a u_f of only 2.4e-6 in 3 s (exact (28): the
        // stiff parameter-error term pins W); a weaker sigma lets the gradient term act, so
        // that the bit-for-bit comparison below bites on a u_f > 1e-5
        sc.nn.param_error.sigma = 1e-3;
        sc.nn.param_error.gamma = 50.0;
        let setup = Setup::new(&sc).unwrap();
        for kind in KINDS {
            let r = simulate(&sc, &setup, kind);
            let tr = &r.trace;
            assert_eq!(tr.len(), 3001);
            let mut c = setup.controller(kind).unwrap();
            let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
            let mut max_uf: f64 = 0.0;
            for k in 0..tr.len() {
                let d = [tr.d[0][k], tr.d[1][k]];
                let y = [tr.y[0][k], tr.y[1][k]];
                assert_eq!(c.step(&d, &y, &mut u, &mut uf), StepStatus::Ok);
                for i in 0..2 {
                    assert_eq!(
                        u[i].to_bits(),
                        tr.u[i][k].to_bits(),
                        "{} u k={k}",
                        kind.id()
                    );
                    assert_eq!(uf[i].to_bits(), tr.uf[i][k].to_bits(), "{} uf", kind.id());
                    max_uf = max_uf.max(uf[i].abs());
                }
            }
            // the comparison is not vacuous: the NN acts, lqr has none
            if kind == ControllerKind::Lqr {
                assert_eq!(max_uf, 0.0);
            } else {
                assert!(max_uf > 1e-5, "{}: max |u_f| = {max_uf:e}", kind.id());
            }
            assert!(tr.u[0].iter().any(|v| v.abs() > 1e-4));
        }
    }
}

#[test]
fn rig_io_loop_and_fixed_rate_runner_reproduce_the_simulation() {
    let sc = nominal(0.5);
    let setup = Setup::new(&sc).unwrap();
    for kind in KINDS {
        let r = simulate(&sc, &setup, kind);
        let n = r.trace.len();
        // plain loop through RigIo + step_measured
        let signal = build_signal(&sc.signal, Path::new(".")).unwrap();
        let mut truth = setup.truth().unwrap();
        let mut rg = SimRig::with_record(&setup, truth.as_mut(), signal.as_ref(), n);
        let mut c = setup.controller(kind).unwrap();
        let (mut d, mut z1, mut z2, mut u, mut uf) =
            ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        for k in 0..n as u64 {
            rg.read(k, &mut d, &mut z1, &mut z2).unwrap();
            assert!(c.step_measured(&d, &z1, &z2, &mut u, &mut uf).is_ok());
            rg.write(k, &u).unwrap();
        }
        for i in 0..2 {
            assert_eq!(rg.y()[i], r.trace.y[i], "{} y", kind.id());
            assert_eq!(rg.u()[i], r.trace.u[i], "{} u", kind.id());
        }
        // the same through the fixed-rate runner at 1 kHz (timing does not enter the numbers)
        let mut rg = SimRig::with_record(&setup, truth.as_mut(), signal.as_ref(), n);
        c.reset();
        let mut runner =
            FixedRateRunner::new(RunnerConfig::new(Duration::from_millis(1), n), 2, 2, 2);
        let rep = runner.run(&mut c, &mut rg).unwrap();
        assert_eq!(rep.cycles, n);
        assert_eq!(rep.first_fault, None);
        assert!(rep.step.p50 > 0.0 && rep.step.p50 <= rep.step.p99 && rep.step.p99 <= rep.step.max);
        assert!(rep.cycle.p50 >= rep.step.p50);
        for i in 0..2 {
            assert_eq!(rg.y()[i], r.trace.y[i], "{} runner y", kind.id());
        }
    }
}

fn drive(c: &mut DssController, n: usize) -> Vec<[u64; 4]> {
    let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
    (0..n)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let d = [2e-3 * (30.0 * t).sin(), 2e-3 * (20.0 * t).cos()];
            let y = [1e-4 * (50.0 * t).sin(), -1e-4 * (40.0 * t).cos()];
            assert!(c.step(&d, &y, &mut u, &mut uf).is_ok());
            [
                u[0].to_bits(),
                u[1].to_bits(),
                uf[0].to_bits(),
                uf[1].to_bits(),
            ]
        })
        .collect()
}

#[test]
fn reset_reproduces_and_runs_are_deterministic() {
    let sc = nominal(1.0);
    let setup = Setup::new(&sc).unwrap();
    for kind in KINDS {
        let mut a = setup.controller(kind).unwrap();
        let mut b = setup.controller(kind).unwrap();
        let first = drive(&mut a, 2000);
        assert_eq!(first, drive(&mut b, 2000), "{}: two controllers", kind.id());
        assert_eq!(a.steps(), 2000);
        a.reset();
        assert_eq!(a.steps(), 0);
        assert!(a.controller_state().iter().all(|&v| v == 0.0));
        assert_eq!(first, drive(&mut a, 2000), "{}: after reset", kind.id());
        // the NN weights moved
        if let Some(w) = a.weights() {
            assert!(w.norm() > 0.0);
        }
    }
}

#[test]
fn non_finite_input_keeps_state_and_holds_the_last_output() {
    let sc = nominal(1.0);
    let setup = Setup::new(&sc).unwrap();
    for kind in KINDS {
        let mut c = setup.controller(kind).unwrap();
        let mut reference = setup.controller(kind).unwrap();
        drive(&mut c, 500);
        drive(&mut reference, 500);
        let xh = c.controller_state().clone();
        let w = c.weights().cloned();
        let src = c.source_state().cloned();
        let (last_u, last_uf) = (c.last_u().clone(), c.last_uf().clone());
        let (mut u, mut uf) = ([7.0; 2], [7.0; 2]);
        let cases: [(&[f64], &[f64], &str, usize); 3] = [
            (&[f64::NAN, 0.0], &[0.0, 0.0], "d", 0),
            (&[0.0, 0.0], &[0.0, f64::INFINITY], "y", 1),
            (&[0.0, f64::NEG_INFINITY], &[f64::NAN, 0.0], "d", 1),
        ];
        for (d, y, signal, index) in cases {
            assert_eq!(
                c.step(d, y, &mut u, &mut uf),
                StepStatus::NonFiniteInput { signal, index }
            );
            assert_eq!(u.as_slice(), last_u.as_slice());
            assert_eq!(uf.as_slice(), last_uf.as_slice());
        }
        let z = [0.0; 2];
        assert_eq!(
            c.step_measured(&z, &[0.0, f64::NAN], &z, &mut u, &mut uf),
            StepStatus::NonFiniteInput {
                signal: "z1",
                index: 1
            }
        );
        assert_eq!(c.controller_state(), &xh);
        assert_eq!(c.weights().cloned(), w);
        assert_eq!(c.source_state().cloned(), src);
        assert_eq!(c.steps(), 500);
        // after the rejected samples the controller continues as if they never happened
        let (mut u2, mut uf2) = ([0.0; 2], [0.0; 2]);
        let (d, y) = ([1e-3, -1e-3], [2e-5, 1e-5]);
        assert!(c.step(&d, &y, &mut u, &mut uf).is_ok());
        assert!(reference.step(&d, &y, &mut u2, &mut uf2).is_ok());
        assert_eq!(u, u2);
        assert_eq!(uf, uf2);
        // wrong lengths are reported, outputs untouched
        let mut u3 = [5.0; 2];
        assert_eq!(
            c.step(&[0.0; 3], &y, &mut u3, &mut uf),
            StepStatus::LengthMismatch {
                what: "d",
                expected: 2,
                got: 3
            }
        );
        assert_eq!(u3, [5.0; 2]);
    }
}

#[test]
fn weight_bound_fault_freezes_weights_and_linear_part_continues() {
    let mut sc = nominal(1.0);
    sc.nn.weight_bound = 1e-9;
    let setup = Setup::new(&sc).unwrap();
    for kind in [ControllerKind::LqrNnEmod, ControllerKind::LqrNnParamError] {
        let mut c = setup.controller(kind).unwrap();
        let mut lqr = setup.controller(ControllerKind::Lqr).unwrap();
        let (mut u, mut uf, mut ul, mut ufl) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
        let (d, y) = ([1e-3, 1e-3], [1e-3, 1e-3]);
        for _ in 0..3 {
            let st = c.step(&d, &y, &mut u, &mut uf);
            assert!(
                matches!(
                    st,
                    StepStatus::Diverged { fault: Fault::Nn(Divergence::WeightBound { bound, .. }) } if bound == 1e-9
                ),
                "{}: {st:?}",
                kind.id()
            );
            assert!(lqr.step(&d, &y, &mut ul, &mut ufl).is_ok());
            // W stays 0, so u_f = 0 and u equals the LQR output
            assert_eq!(uf, [0.0; 2]);
            assert_eq!(u, ul);
            assert_eq!(c.weights().unwrap().norm(), 0.0);
        }
        assert_eq!(c.controller_state(), lqr.controller_state());
    }
}

#[test]
fn controller_parts_are_checked_once_at_build() {
    use dss_nn::controller::{ControllerError, SourceParts, StateSource};
    let sc = nominal(0.5);
    let setup = Setup::new(&sc).unwrap();
    let parts = |e: ControllerError| match e {
        ControllerError::Parts { kind, problem } => (kind, problem),
        other => panic!("expected a parts error, got {other}"),
    };
    // the compensator of law (32), taken from a built controller
    let pe = setup.controller(ControllerKind::LqrNnParamError).unwrap();
    let nn = pe.nn().cloned().unwrap();
    let emod = setup
        .controller(ControllerKind::LqrNnEmod)
        .unwrap()
        .nn()
        .cloned()
        .unwrap();
    let lin = &setup.discrete_controller();
    let (kind, problem) =
        parts(DssController::new(ControllerKind::Lqr, lin, Some(emod.clone()), None).unwrap_err());
    assert_eq!(kind, "lqr");
    assert!(problem.contains("no NN compensator"), "{problem}");
    let (kind, problem) =
        parts(DssController::new(ControllerKind::LqrNnEmod, lin, None, None).unwrap_err());
    assert_eq!(kind, "lqr-nn-emod");
    assert!(problem.contains("needs its compensator"), "{problem}");
    let (_, problem) = parts(
        DssController::new(ControllerKind::LqrNnParamError, lin, Some(nn.clone()), None)
            .unwrap_err(),
    );
    assert!(problem.contains("needs a state source"), "{problem}");
    let observer = StateSource::new(&SourceParts::Observer(setup.observer().clone()));
    let (_, problem) = parts(
        DssController::new(
            ControllerKind::LqrNnEmod,
            lin,
            Some(emod),
            Some(observer.clone()),
        )
        .unwrap_err(),
    );
    assert!(problem.contains("only used by law (32)"), "{problem}");
    // the design model takes [u; d] (4 inputs), the observer [d; -u_f; y] (6)
    let wrong = StateSource::new(&SourceParts::Observer(setup.design_model().clone()));
    let (_, problem) = parts(
        DssController::new(
            ControllerKind::LqrNnParamError,
            lin,
            Some(nn.clone()),
            Some(wrong),
        )
        .unwrap_err(),
    );
    assert!(problem.contains("has 4 inputs, expected 6"), "{problem}");
    // the right parts give the controller Setup builds, step for step
    let mut a = DssController::new(
        ControllerKind::LqrNnParamError,
        lin,
        Some(nn),
        Some(observer),
    )
    .unwrap();
    let mut b = setup.controller(ControllerKind::LqrNnParamError).unwrap();
    assert_eq!(drive(&mut a, 300), drive(&mut b, 300));
    assert!(a.weights().is_some_and(|w| w.norm() > 0.0));
}

//! The adaptive inverse compensator `lqr-nn-inverse` and the guard on the vRTHS benchmark:
//! nominal case 1 against `lqr` and `ideal`, and law (18) with the paper's gains kept within
//! the stroke in case 4 by the guard.

use dss_nn::controller::ControllerKind;
use dss_nn::sim::criteria::Criteria;
use dss_nn::sim::run::{Quiet, RunResult, RunStatus, run_controller};
use dss_nn::sim::setup::Setup;

use super::common::scenario;

fn run(sc: &dss_nn::scenario::Scenario, kind: ControllerKind) -> (RunResult, Setup) {
    let setup = Setup::new(sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let r = run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
    (r, setup)
}

fn j(r: &RunResult) -> [f64; 9] {
    let refs: Vec<&[f64]> = r.trace.reference.iter().map(Vec::as_slice).collect();
    let c = Criteria::from_series(r.trace.ts, &r.trace.z2[0], &r.trace.floors(), &refs).unwrap();
    c.values().map(|v| v.unwrap())
}

#[test]
fn inverse_compensator_tracks_case_1_near_the_floor() {
    let sc = scenario("vrths-case1.toml");
    let (inv, _) = run(&sc, ControllerKind::LqrNnInverse);
    let (lqr, _) = run(&sc, ControllerKind::Lqr);
    assert_eq!(inv.status, RunStatus::Completed);
    let (ji, jl) = (j(&inv), j(&lqr));
    // measured: J2 2.62, J4 2.69, J6 1.16 (lqr 2.76, 2.89, 2.08; ideal 2.53, 3.12, 1.80)
    for (k, want) in [(1, 2.62), (3, 2.69), (5, 1.16)] {
        assert!(
            (ji[k] - want).abs() <= 0.05,
            "J{}: {} (measured {want})",
            k + 1,
            ji[k]
        );
        assert!(
            ji[k] < jl[k],
            "J{}: {} not below lqr's {}",
            k + 1,
            ji[k],
            jl[k]
        );
    }
    // the target state reached the law: its weights moved
    let nn = inv.nn.as_ref().unwrap();
    assert!(nn.final_weight_norm > 0.0 && nn.max_abs_uf > 1e-5, "{nn:?}");
    assert_eq!(nn.fallbacks, Some(0));
}

#[test]
fn guarded_law_18_stays_within_the_stroke_in_case_4() {
    let mut sc = scenario("vrths-case4.toml");
    sc.nn.guard.enabled = false;
    let (free, _) = run(&sc, ControllerKind::LqrNnEmod);
    assert!(
        matches!(&free.status, RunStatus::Diverged { reason, .. } if reason.contains("stroke")),
        "unguarded: {:?}",
        free.status
    );
    sc.nn.guard.enabled = true;
    let (guarded, setup) = run(&sc, ControllerKind::LqrNnEmod);
    assert_eq!(guarded.status, RunStatus::Completed);
    let g = setup.guard_parts().unwrap().unwrap();
    // u_max = 0.5 x 7 mm / l1(u_f -> x), the velocity share not binding
    assert!(
        g.l1_gains.0 > 1.0 && g.uf_max < 3.5e-3,
        "{:?} {}",
        g.l1_gains,
        g.uf_max
    );
    let max_uf = guarded.nn.as_ref().unwrap().max_abs_uf;
    assert!(
        max_uf <= g.uf_max * (1.0 + 1e-12),
        "{max_uf} > {}",
        g.uf_max
    );
    // the fade factor is in [0, 1]; the supervisor counted its fallbacks
    let a = &guarded.trace.uf_active;
    assert!(!a.is_empty() && a.iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(guarded.nn.as_ref().unwrap().fallbacks.is_some());
}

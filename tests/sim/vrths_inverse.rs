//! The adaptive inverse compensator `lqr-nn-inverse` and the guard on the vRTHS benchmark:
//! nominal case 1 against `lqr` and `ideal`, and law (18) with the paper's gains kept within
//! the stroke in case 4 by the guard.

use dss_nn::controller::ControllerKind;
use dss_nn::sim::Setup;
use dss_nn::sim::criteria::Criteria;
use dss_nn::sim::{Quiet, RunResult, RunStatus, run_controller};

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
        matches!(&free.status, RunStatus::LimitExceeded { quantity, .. } if *quantity == "stroke"),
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

#[test]
fn guarded_inverse_export_steps_bit_identically() {
    use dss_nn::export::{from_export, write_export};
    let sc = scenario("vrths-case1.toml");
    assert!(sc.nn.guard.enabled);
    let setup = Setup::new(&sc).unwrap();
    let dir = std::env::temp_dir().join(format!("dss-nn-inverse-export-{}", std::process::id()));
    let kinds = [ControllerKind::LqrNnInverse, ControllerKind::LqrNnEmod];
    write_export(&setup, &kinds, &dir).unwrap();
    for kind in kinds {
        let mut designed = setup.controller(kind).unwrap();
        let mut loaded = from_export(&dir, kind.id()).unwrap();
        assert!(
            loaded.guard().is_some(),
            "{}: the guard was exported",
            kind.id()
        );
        assert_eq!(loaded.n_target(), designed.n_target());
        let nt = designed.n_target();
        let ts = sc.sample_time;
        let (mut u1, mut f1, mut u2, mut f2) = ([0.0], [0.0], [0.0], [0.0]);
        let mut max_uf = 0.0_f64;
        for k in 0..8000 {
            let t = k as f64 * ts;
            let w = 2.0 * std::f64::consts::PI * 3.0;
            let d = [2.0 * (w * t).sin()];
            let y = [3e-5 * (w * t + 0.5).sin() + 1e-5 * (7.0 * w * t).cos()];
            let r = [1e-3 * (w * t).sin(), 1e-3 * w * (w * t).cos()];
            let s1 = designed.step_with_target(&d, &y, &r[..nt], &mut u1, &mut f1);
            let s2 = loaded.step_with_target(&d, &y, &r[..nt], &mut u2, &mut f2);
            assert_eq!(s1, s2);
            assert_eq!(
                (u1[0].to_bits(), f1[0].to_bits()),
                (u2[0].to_bits(), f2[0].to_bits()),
                "{} at {k}",
                kind.id()
            );
            max_uf = max_uf.max(f1[0].abs());
        }
        assert!(max_uf > 1e-7, "{}: the compensator did not act", kind.id());
        assert_eq!(designed.uf_active().to_bits(), loaded.uf_active().to_bits());
    }
    // the inverse controller refuses a step without its target
    let mut ctrl = from_export(&dir, "lqr-nn-inverse").unwrap();
    let st = ctrl.step(&[0.0], &[0.0], &mut [0.0], &mut [0.0]);
    assert!(
        matches!(
            st,
            dss_nn::controller::StepStatus::LengthMismatch { what: "target", .. }
        ),
        "{st:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

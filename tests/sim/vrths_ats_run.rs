//! The adaptive time series compensator `ats` in the vRTHS loop: the simulated rig's target
//! state is the numerical substructure's interface motion (the displacement is `z1`, the
//! velocity and acceleration agree with central differences of it), and case 1 gives the
//! row and the coefficients reported in docs/ats.md.

use dss_nn::controller::{Ats, ControllerKind};
use dss_nn::realtime::RigIo;
use dss_nn::sim::criteria::Criteria;
use dss_nn::sim::{Executor, Quiet, Recorder, RunStatus, Setup, SimRig, run_controller};

use super::common::scenario;

#[test]
fn rig_target_state_is_the_interface_motion_of_the_numerical_substructure() {
    let sc = scenario("vrths-case1.toml");
    let setup = Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let mut rig = SimRig::with_parts(&setup, setup.components(), truth.as_mut(), signal.as_ref());
    let ts = sc.sample_time;
    // 4 s of the record from 5 s on (the motion starts at 5 s), the command = the target
    let n = (9.0 / ts) as usize;
    let (mut d, mut z1, mut z2) = ([0.0], [0.0], [0.0]);
    let (mut x, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..n {
        rig.read(k as u64, &mut d, &mut z1, &mut z2).unwrap();
        let (mut xk, mut vk, mut ak) = ([0.0], [0.0], [0.0]);
        rig.target_state(k as u64, &mut xk, &mut vk, &mut ak)
            .unwrap();
        assert_eq!(xk[0], z1[0], "k = {k}");
        (x[k], v[k], a[k]) = (xk[0], vk[0], ak[0]);
        rig.write(k as u64, &z1).unwrap();
    }
    let start = (5.0 / ts) as usize;
    let peak = |s: &[f64]| s[start..].iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let (pv, pa) = (peak(&v), peak(&a));
    assert!(peak(&x) > 1e-3 && pv > 1e-2, "{} {pv}", peak(&x));
    let (mut ev, mut ea) = (0.0f64, 0.0f64);
    for k in start..n - 1 {
        ev = ev.max((v[k] - (x[k + 1] - x[k - 1]) / (2.0 * ts)).abs());
        ea = ea.max((a[k] - (v[k + 1] - v[k - 1]) / (2.0 * ts)).abs());
    }
    // central differences agree to O(ts²); the acceleration carries the load-cell noise of
    // the delayed force, which the velocity integrates: 2 % of its peak
    assert!(ev < 1e-4 * pv, "velocity: {ev:e} of {pv:e}");
    assert!(ea < 2e-2 * pa, "acceleration: {ea:e} of {pa:e}");
    // a rig of a plant without interface kinematics has no target state
    let qm = Setup::new(&scenario("paper.toml")).unwrap();
    let qs = qm.signal().unwrap();
    let mut qt = qm.truth().unwrap();
    let mut qrig = SimRig::new(&qm, qt.as_mut(), qs.as_ref());
    let e = qrig
        .target_state(0, &mut [0.0; 2], &mut [0.0; 2], &mut [0.0; 2])
        .unwrap_err();
    assert!(e.to_string().contains("component plant"), "{e}");
}

#[test]
fn ats_case_1_row_and_coefficients() {
    let mut sc = scenario("vrths-case1.toml");
    sc.controllers = vec![ControllerKind::Ats];
    let setup = Setup::new(&sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let r = run_controller(
        &setup,
        ControllerKind::Ats,
        truth.as_mut(),
        signal.as_ref(),
        &mut Quiet,
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{:?}", r.status);
    let refs: Vec<&[f64]> = r.trace.reference.iter().map(Vec::as_slice).collect();
    let got = Criteria::from_series(r.trace.ts, &r.trace.z2[0], &r.trace.floors(), &refs)
        .unwrap()
        .values();
    // docs/ats.md's nominal row (J1 ms, J2-J9 %), to the printed digits
    let want = [0.0, 2.79, 4.97, 3.59, 4.6, 2.41, 2.42, 2.82, 2.78];
    for j in 0..9 {
        let g = got[j].unwrap();
        assert!(
            (g - want[j]).abs() < 0.005 + 1e-9,
            "J{}: {g} vs {}",
            j + 1,
            want[j]
        );
    }
    // the same loop driven here, to read the coefficients it ends with
    let ts = sc.sample_time;
    let n = (signal.duration() / ts).round() as usize;
    let mut ats = Ats::new(&sc.ats, 1, ts).unwrap();
    let mut rig = SimRig::with_parts(&setup, setup.components(), truth.as_mut(), signal.as_ref());
    let mut rec = Recorder::bounded(ts, (1, 1, 1), n, sc.limits.trace_rows);
    let out = Executor::ats(&mut rig, &mut ats, n)
        .observe(&mut rec)
        .run()
        .unwrap();
    assert_eq!(out.status, RunStatus::Completed);
    let t = rec.into_trace();
    assert_eq!(t.z2[0], r.trace.z2[0], "the same run");
    let c = ats.coefficients(0);
    let (updates, skipped) = ats.updates(0);
    eprintln!("case 1 ats: a = {c:?}, updates {updates}, skipped {skipped}");
    assert!(ats.adapting(0));
}

//! `PiLead::step` and `CriteriaAccumulator::push` perform no heap allocation (counting
//! global allocator), including rejected (non-finite) inputs and pushes after an error.

use dss_nn::controller::{PiLead, PiLeadConfig};
use dss_nn::sim::criteria::CriteriaAccumulator;

use crate::counting_alloc::allocations;

/// Run by the binary's single test, one check after another (see `main.rs`).
pub fn vrths_steps_do_not_allocate() {
    let ts = 1.0 / 4096.0;
    let mut pl = PiLead::new(&PiLeadConfig::default(), 2, ts).unwrap();
    let mut acc = CriteriaAccumulator::new(ts, 3).unwrap();
    let mut u = [0.0; 2];
    let mut not_ok = 0;
    let before = allocations();
    for k in 0..20_000 {
        let t = k as f64 * ts;
        let mut r = [2e-3 * (30.0 * t).sin(), 1e-3 * (20.0 * t).cos()];
        if k % 997 == 0 {
            r[1] = f64::NAN;
        }
        let xm = [0.9 * r[0], 0.0];
        not_ok += usize::from(!pl.step(&r, &xm, &mut u).is_ok());
        acc.push(
            u[0],
            &[r[0], 2.0 * r[0], 3.0 * r[0]],
            &[r[0], 2.1 * r[0], 2.9 * r[0]],
        );
        std::hint::black_box(&u);
    }
    assert_eq!(
        allocations() - before,
        0,
        "PiLead::step / CriteriaAccumulator::push allocated"
    );
    assert_eq!(not_ok, 21);
    // the NaN targets (channel 2) never reached the accumulator; a NaN pushed stops it
    assert!(acc.finish().is_ok());
    let before = allocations();
    acc.push(f64::NAN, &[0.0; 3], &[0.0; 3]);
    acc.push(0.0, &[0.0; 3], &[0.0; 3]);
    assert_eq!(allocations() - before, 0);
    assert!(acc.finish().is_err());
}

/// `Ats::step` (filters, window, least-squares updates, converters, a rejected input).
pub fn ats_step_does_not_allocate() {
    use dss_nn::controller::{Ats, AtsConfig, TargetState};
    let ts = 1.0 / 4096.0;
    let mut c = Ats::new(&AtsConfig::default(), 1, ts).unwrap();
    let (mut u, mut xm, mut not_ok) = ([0.0], 0.0, 0);
    let before = allocations();
    for k in 0..20_000 {
        let t = k as f64 * ts;
        let w = 2.0 * std::f64::consts::PI * 1.7;
        let mut x = [2e-3 * (w * t).sin() + 5e-4 * (7.0 * w * t).sin()];
        if k % 4999 == 0 {
            x[0] = f64::NAN;
        }
        let v = [2e-3 * w * (w * t).cos()];
        let a = [-2e-3 * w * w * (w * t).sin()];
        let st = c.step(
            TargetState {
                x: &x,
                v: &v,
                a: &a,
            },
            &[xm],
            &mut u,
        );
        not_ok += usize::from(!st.is_ok());
        xm = 0.9 * u[0];
        std::hint::black_box(&u);
    }
    assert_eq!(allocations() - before, 0, "Ats::step allocated");
    assert_eq!(not_ok, 5);
    assert!(c.adapting(0) && c.updates(0).0 > 0, "{:?}", c.updates(0));
}

/// `lqr-nn-inverse` behind the guard (`[nn.guard] enabled`) on vRTHS case 1, and the
/// guarded law (18): `DssController::step_with_target` / `step` allocate nothing, including
/// a rejected (non-finite) target; nor do reading the learned parameters
/// (`DssController::parameters`) and recording them (`AdaptationRecorder`, made before).
pub fn guarded_inverse_steps_do_not_allocate() {
    use dss_nn::controller::ControllerKind;
    use dss_nn::scenario::Scenario;
    use dss_nn::sim::{AdaptationRecorder, AdaptedParameters, RunObserver, Sample, Setup};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/vrths-case1.toml");
    let mut sc = Scenario::load(&path).unwrap();
    sc.nn.guard.enabled = true;
    let setup = Setup::new(&sc).unwrap();
    let mut inv = setup.controller(ControllerKind::LqrNnInverse).unwrap();
    let mut emod = setup.controller(ControllerKind::LqrNnEmod).unwrap();
    assert_eq!(inv.n_target(), 2);
    let ts = 1.0 / 4096.0;
    let (mut u, mut uf) = ([0.0; 1], [0.0; 1]);
    let mut not_ok = 0;
    let kind = AdaptedParameters::Weights {
        n_basis: inv.parameters().len(),
        n_outputs: 1,
    };
    let mut history = AdaptationRecorder::new(kind, 19_999);
    let before = allocations();
    for k in 0..20_000 {
        let t = k as f64 * ts;
        let w = 2.0 * std::f64::consts::PI * 2.0;
        history.sample(&Sample {
            k,
            t,
            d: &[],
            z1: &[],
            z2: &[],
            y: &[],
            u: &u,
            uf: &uf,
            uf_active: inv.uf_active(),
            parameters: inv.parameters(),
            outputs: &[],
            reference: &[],
            f_m: &[],
            u_da: &[],
        });
        let mut r = [1e-3 * (w * t).sin(), 1e-3 * w * (w * t).cos()];
        if k % 997 == 0 {
            r[1] = f64::NAN;
        }
        let d = [(w * t).sin()];
        let y = [2e-5 * (w * t + 0.4).sin()];
        not_ok += usize::from(!inv.step_with_target(&d, &y, &r, &mut u, &mut uf).is_ok());
        not_ok += usize::from(!emod.step(&d, &y, &mut u, &mut uf).is_ok());
        std::hint::black_box(&u);
    }
    assert_eq!(
        allocations() - before,
        0,
        "the guarded lqr-nn-inverse / lqr-nn-emod step or the adaptation record allocated"
    );
    assert_eq!(not_ok, 21);
    let h = history.finish();
    // every 10th sample and the last one (k = 19 999)
    assert_eq!(h.len(), 2001);
    assert!(h.row(0).iter().all(|&w| w == 0.0));
    assert!(h.row(2000).iter().any(|&w| w != 0.0));
}

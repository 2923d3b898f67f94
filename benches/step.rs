//! Per-sample cost of the real-time controller.
//!
//! - `step/<kind>`: the whole [`DssController::step`] (linear controller (39), compensator,
//!   state source) at the paper size (configs/paper.toml: 16-state controller (39), 32-state
//!   observer of (12) for law (32), N = 8; the composite law with its default basis and
//!   12-state regressor filter), fed a recorded-like input sequence (chirp `d` of 2.5 mm, `y`
//!   of 0.1 mm) cycling over 4096 samples. The composite compensator alone is
//!   `compensator/lqr-nn-composite` in `benches/composite.rs`.
//! - `scaling/nn-emod/N=..`, `scaling/nn-param-error/N=..`: the same with `taps = N / 2`.
//! - `scaling/param-error-law/nx=..`: [`NnCompensator::step`] of law (32) alone for synthetic
//!   closed loops of `nx` states (`nu = ny = nd = 2`, N = 8): cost against the state dimension.
//! - `scaling/controller-gemv/n=..`: the linear part of (39) (`u = C x̂`,
//!   `x̂+ = A x̂ + B_d d + B_y y`) for `n` states, DMatrix gemv.
//! - `kernel/ctrl16/{dmatrix,smatrix}`, `kernel/obs32/{dmatrix,smatrix}`: preallocated
//!   DMatrix + gemv against fixed-size SMatrix for the paper's controller and observer sizes.
//!
//! - `step/vrths-case1/ats`: [`Ats::step`] with the published settings at 4096 Hz on a 1.7 Hz
//!   target of 2 mm (a window update every 64 samples, in the average).
//!
//! - `step/vrths-case1/<id>`: the whole step of `lqr` and `lqr-nn-inverse` (with its target
//!   state, behind the guard of `[nn.guard]`) on vRTHS case 1 (`configs/vrths-case1.toml`,
//!   4096 Hz), fed a 2 Hz target of 1 mm with a 20 µm error.
//!
//! Run: `cargo bench --bench step -- step/` (the paper-size ids and the vRTHS ones).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::controller::ControllerKind;
use dss_nn::controller::{Ats, AtsConfig, DssController, TargetState};
use dss_nn::nn::{BasisConfig, LawConfig, NnCompensator, ParamErrorLaw, SigmoidBasis};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

const KINDS: [ControllerKind; 4] = [
    ControllerKind::Lqr,
    ControllerKind::LqrNnEmod,
    ControllerKind::LqrNnParamError,
    ControllerKind::LqrNnComposite,
];

/// 4096 samples of (d, y) at 1 kHz resembling the paper test.
fn inputs() -> Vec<([f64; 2], [f64; 2])> {
    (0..4096)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let ph = 2.0 * std::f64::consts::PI * 6.0 * t;
            (
                [2.5e-3 * ph.sin(), 2.5e-3 * (ph - 1.0).sin()],
                [1e-4 * (ph + 0.3).sin(), 1e-4 * (ph - 0.7).sin()],
            )
        })
        .collect()
}

fn bench_controller(c: &mut Criterion, id: &str, ctrl: &mut DssController) {
    let inp = inputs();
    let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
    let mut k = 0;
    let mut faults = 0u64;
    c.bench_function(id, |b| {
        b.iter(|| {
            let (d, y) = &inp[k & 4095];
            k += 1;
            let st = ctrl.step(black_box(d), black_box(y), &mut u, &mut uf);
            faults += u64::from(!st.is_ok());
            black_box(&u);
        })
    });
    if faults > 0 {
        eprintln!("warning: {id}: {faults} steps were not Ok (the timing includes fault paths)");
    }
}

fn paper() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml");
    Scenario::load(&path).expect("configs/paper.toml loads")
}

fn step(c: &mut Criterion) {
    let sc = paper();
    let setup = Setup::new(&sc).expect("paper design");
    for kind in KINDS {
        let mut ctrl = setup.controller(kind).expect("controller");
        bench_controller(c, &format!("step/{}", kind.id()), &mut ctrl);
    }
}

/// The ATS row's step on the vRTHS sample rate: a target of 2 mm at 1.7 Hz (with its exact
/// derivatives) and a measurement that follows it at 0.9 of the command, cycling over 1 s.
fn step_ats(c: &mut Criterion) {
    let ts = 1.0 / 4096.0;
    let w = 2.0 * std::f64::consts::PI * 1.7;
    let target: Vec<[f64; 3]> = (0..4096)
        .map(|k| {
            let ph = w * k as f64 * ts;
            [
                2e-3 * ph.sin(),
                2e-3 * w * ph.cos(),
                -2e-3 * w * w * ph.sin(),
            ]
        })
        .collect();
    let mut ats = Ats::new(&AtsConfig::default(), 1, ts).expect("ats");
    let (mut u, mut xm, mut k) = ([0.0], 0.0, 0usize);
    c.bench_function("step/vrths-case1/ats", |b| {
        b.iter(|| {
            let [x, v, a] = &target[k & 4095];
            k += 1;
            let st = ats.step(
                TargetState {
                    x: std::slice::from_ref(x),
                    v: std::slice::from_ref(v),
                    a: std::slice::from_ref(a),
                },
                black_box(&[xm]),
                &mut u,
            );
            debug_assert!(st.is_ok());
            xm = 0.9 * u[0];
            black_box(&u);
        })
    });
}

fn vrths(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/vrths-case1.toml");
    let mut sc = Scenario::load(&path).expect("configs/vrths-case1.toml loads");
    sc.nn.guard.enabled = true;
    let setup = Setup::new(&sc).expect("vRTHS case 1 design");
    let ts = sc.sample_time;
    let inp: Vec<([f64; 1], [f64; 1], [f64; 2])> = (0..4096)
        .map(|k| {
            let t = k as f64 * ts;
            let w = 2.0 * std::f64::consts::PI * 2.0;
            (
                [(w * t).sin()],
                [2e-5 * (w * t + 0.4).sin()],
                [1e-3 * (w * t).sin(), 1e-3 * w * (w * t).cos()],
            )
        })
        .collect();
    for kind in [ControllerKind::Lqr, ControllerKind::LqrNnInverse] {
        let mut ctrl = setup.controller(kind).expect("controller");
        let nt = ctrl.n_target();
        let (mut u, mut uf) = ([0.0; 1], [0.0; 1]);
        let mut k = 0;
        c.bench_function(&format!("step/vrths-case1/{}", kind.id()), |b| {
            b.iter(|| {
                let (d, y, r) = &inp[k & 4095];
                k += 1;
                let st =
                    ctrl.step_with_target(black_box(d), black_box(y), &r[..nt], &mut u, &mut uf);
                black_box((&u, st.is_ok()));
            })
        });
    }
}

fn scaling(c: &mut Criterion) {
    let base = paper();
    for n in [4, 8, 16, 32] {
        let mut sc = base.clone();
        sc.nn.basis.taps = n / 2;
        let setup = Setup::new(&sc).expect("paper design");
        for (kind, name) in [
            (ControllerKind::LqrNnEmod, "nn-emod"),
            (ControllerKind::LqrNnParamError, "nn-param-error"),
        ] {
            let mut ctrl = setup.controller(kind).expect("controller");
            bench_controller(c, &format!("scaling/{name}/N={n}"), &mut ctrl);
        }
    }
    // law (32) alone against the closed-loop state dimension
    let basis = SigmoidBasis::new(&BasisConfig::default(), 2).expect("basis");
    let law = LawConfig::ParamError(ParamErrorLaw::default());
    let inp = inputs();
    for nx in [16, 32, 64, 128] {
        let a = DMatrix::from_fn(nx, nx, |i, j| if i == j { -50.0 } else { 0.01 });
        let bu = DMatrix::from_fn(nx, 2, |i, j| ((i + j) % 3) as f64 * 0.1);
        let mut nn = NnCompensator::new(&basis, &law, DMatrix::identity(2, 2), &a, &bu, 1e-3, 1e9)
            .expect("compensator");
        let x: Vec<f64> = (0..nx).map(|i| 1e-4 * (i as f64).sin()).collect();
        let mut uf = [0.0; 2];
        let mut k = 0;
        c.bench_function(&format!("scaling/param-error-law/nx={nx}"), |b| {
            b.iter(|| {
                let (d, y) = &inp[k & 4095];
                k += 1;
                let _ = nn.step(black_box(d), black_box(y), black_box(&x), &mut uf);
            })
        });
    }
    for n in [16, 32, 64, 128] {
        let f = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 * 0.001 - 0.005;
        let (a, bd, by, cc) = (
            DMatrix::from_fn(n, n, f),
            DMatrix::from_fn(n, 2, f),
            DMatrix::from_fn(n, 2, f),
            DMatrix::from_fn(2, n, f),
        );
        let mut x = DVector::from_fn(n, |i, _| i as f64 * 0.1);
        let mut xn = DVector::zeros(n);
        let mut u = DVector::zeros(2);
        let (d, y) = (DVector::from_element(2, 0.1), DVector::from_element(2, 0.2));
        c.bench_function(&format!("scaling/controller-gemv/n={n}"), |b| {
            b.iter(|| {
                u.gemv(1.0, &cc, &x, 0.0);
                xn.gemv(1.0, &a, &x, 0.0);
                xn.gemv(1.0, &bd, black_box(&d), 1.0);
                xn.gemv(1.0, &by, black_box(&y), 1.0);
                std::mem::swap(&mut x, &mut xn);
                black_box(&u);
            })
        });
    }
}

fn kernel(c: &mut Criterion) {
    let f = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 * 0.01 - 0.05;
    let a = DMatrix::from_fn(16, 16, f);
    let bd = DMatrix::from_fn(16, 2, f);
    let by = DMatrix::from_fn(16, 2, f);
    let cc = DMatrix::from_fn(2, 16, f);
    let mut x = DVector::from_fn(16, |i, _| i as f64 * 0.1);
    let mut xn = DVector::zeros(16);
    let mut u = DVector::zeros(2);
    let d = DVector::from_element(2, 0.1);
    let y = DVector::from_element(2, 0.2);
    c.bench_function("kernel/ctrl16/dmatrix", |b| {
        b.iter(|| {
            u.gemv(1.0, &cc, &x, 0.0);
            xn.gemv(1.0, &a, &x, 0.0);
            xn.gemv(1.0, &bd, black_box(&d), 1.0);
            xn.gemv(1.0, &by, black_box(&y), 1.0);
            std::mem::swap(&mut x, &mut xn);
            black_box(&u);
        })
    });
    let sa = SMatrix::<f64, 16, 16>::from_fn(f);
    let sbd = SMatrix::<f64, 16, 2>::from_fn(f);
    let sby = SMatrix::<f64, 16, 2>::from_fn(f);
    let scc = SMatrix::<f64, 2, 16>::from_fn(f);
    let mut sx = SVector::<f64, 16>::from_fn(|i, _| i as f64 * 0.1);
    let mut sxn = SVector::<f64, 16>::zeros();
    let mut su = SVector::<f64, 2>::zeros();
    let sd = SVector::<f64, 2>::from_element(0.1);
    let sy = SVector::<f64, 2>::from_element(0.2);
    c.bench_function("kernel/ctrl16/smatrix", |b| {
        b.iter(|| {
            su.gemv(1.0, &scc, &sx, 0.0);
            sxn.gemv(1.0, &sa, &sx, 0.0);
            sxn.gemv(1.0, &sbd, black_box(&sd), 1.0);
            sxn.gemv(1.0, &sby, black_box(&sy), 1.0);
            std::mem::swap(&mut sx, &mut sxn);
            black_box(&su);
        })
    });
    let oa = DMatrix::from_fn(32, 32, f);
    let ob = DMatrix::from_fn(32, 6, f);
    let mut ox = DVector::from_fn(32, |i, _| i as f64 * 0.1);
    let mut oxn = DVector::zeros(32);
    let oi = DVector::from_element(6, 0.1);
    c.bench_function("kernel/obs32/dmatrix", |b| {
        b.iter(|| {
            oxn.gemv(1.0, &oa, &ox, 0.0);
            oxn.gemv(1.0, &ob, black_box(&oi), 1.0);
            std::mem::swap(&mut ox, &mut oxn);
        })
    });
    let soa = SMatrix::<f64, 32, 32>::from_fn(f);
    let sob = SMatrix::<f64, 32, 6>::from_fn(f);
    let mut sox = SVector::<f64, 32>::from_fn(|i, _| i as f64 * 0.1);
    let mut soxn = SVector::<f64, 32>::zeros();
    let soi = SVector::<f64, 6>::from_element(0.1);
    c.bench_function("kernel/obs32/smatrix", |b| {
        b.iter(|| {
            soxn.gemv(1.0, &soa, &sox, 0.0);
            soxn.gemv(1.0, &sob, black_box(&soi), 1.0);
            std::mem::swap(&mut sox, &mut soxn);
        })
    });
}

criterion_group! {
    name = benches;
    // no plots: criterion's plotters backend needs system fonts this machine does not have
    config = Criterion::default().without_plots();
    targets = step, step_ats, vrths, scaling, kernel
}
criterion_main!(benches);

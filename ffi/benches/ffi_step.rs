//! The step through the C ABI against the Rust step, same session, same inputs.
//!
//! - `ffi/step/<controller>`: `dss_nn_controller_step` (the exported `extern "C"` symbol:
//!   argument checks, panic guard, the step into preallocated outputs, copy-out) on a
//!   controller from `dss_nn_controller_from_export` of `configs/paper.toml`;
//! - `rust/step/<controller>`: `DssController::step` of `Setup::controller` of the same
//!   scenario, as `benches/step.rs` of the main crate measures it.
//!
//! Both are fed the input sequence of `benches/step.rs` (chirp-like `d` of 2.5 mm, `y` of
//! 0.1 mm at 6 Hz, cycling over 4096 samples). Run:
//! `cargo bench -p dss-nn-ffi --bench ffi_step`.

use std::ffi::CString;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use dss_nn::controller::ControllerKind;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn_ffi::{dss_nn_controller_free, dss_nn_controller_from_export, dss_nn_controller_step};

/// The DSS controllers of `configs/paper.toml` (the QM rig: `lqr-nn-inverse` reads a
/// component plant's target state).
const PAPER_KINDS: [ControllerKind; 4] = [
    ControllerKind::Lqr,
    ControllerKind::LqrNnEmod,
    ControllerKind::LqrNnParamError,
    ControllerKind::LqrNnComposite,
];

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

fn benches(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let sc = Scenario::load(&root.join("configs/paper.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let export = std::env::temp_dir().join(format!("dss-nn-ffi-bench-{}", std::process::id()));
    dss_nn::export::write_export(&setup, &PAPER_KINDS, &export).unwrap();
    let dir = CString::new(export.to_str().unwrap()).unwrap();
    let inp = inputs();
    for kind in PAPER_KINDS {
        let id = CString::new(kind.id()).unwrap();
        // SAFETY: NUL-terminated strings.
        let ctrl = unsafe { dss_nn_controller_from_export(dir.as_ptr(), id.as_ptr()) };
        assert!(!ctrl.is_null());
        let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
        let mut k = 0;
        let mut faults = 0u64;
        c.bench_function(&format!("ffi/step/{}", kind.id()), |b| {
            b.iter(|| {
                let (d, y) = &inp[k & 4095];
                k += 1;
                let (d, y) = (black_box(d), black_box(y));
                // SAFETY: a live controller and arrays of the controller's lengths.
                let st = unsafe {
                    dss_nn_controller_step(
                        ctrl,
                        d.as_ptr(),
                        2,
                        y.as_ptr(),
                        2,
                        u.as_mut_ptr(),
                        2,
                        uf.as_mut_ptr(),
                        2,
                    )
                };
                faults += u64::from(st != 0);
                black_box(&u);
            })
        });
        assert_eq!(faults, 0, "ffi/step/{}: a step failed", kind.id());
        // SAFETY: made above, not used afterwards.
        unsafe { dss_nn_controller_free(ctrl) };

        let mut ctrl = setup.controller(kind).unwrap();
        let mut k = 0;
        c.bench_function(&format!("rust/step/{}", kind.id()), |b| {
            b.iter(|| {
                let (d, y) = &inp[k & 4095];
                k += 1;
                let st = ctrl.step(black_box(d), black_box(y), &mut u, &mut uf);
                faults += u64::from(!st.is_ok());
                black_box(&u);
            })
        });
        assert_eq!(faults, 0, "rust/step/{}: a step failed", kind.id());
    }
    let _ = std::fs::remove_dir_all(&export);
}

criterion_group! {
    name = group;
    // no plots: criterion's plotters backend needs system fonts this machine does not have
    config = Criterion::default().without_plots().warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(group);

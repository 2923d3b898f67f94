//! The C API from C: `ffi/examples/replay.c` and `ffi/tests/c/misuse.c`, compiled with the
//! system C compiler (`$CC`, else `cc`, the linker the Rust toolchain already needs) against
//! `libdss_nn_ffi.a` and `ffi/include/dss_nn.h`.
//!
//! - The replay of the `d, y` sequence a `run` recorded (`timeseries-<id>.csv`, written by
//!   the code `dss-nn run` uses) gives, for every DSS controller id and through both
//!   `dss_nn_controller_new` (scenario) and `dss_nn_controller_from_export`, a `u` and `u_f`
//!   bit-identical to the Rust controller stepped on the same parsed inputs, and to the `u`
//!   the run recorded.
//! - Every misuse (NULL pointers, wrong lengths, missing or malformed scenario or export,
//!   non-finite inputs, diverging weights) returns its code and message (`misuse.c`).
#![cfg(target_os = "linux")]

mod common;

use std::process::Command;

use common::{columns, compile, repo, tmp};

use dss_nn::controller::ControllerKind;
use dss_nn::export::write_export;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Quiet;
use dss_nn::sim::Setup;
use dss_nn::sim::files::timeseries_csv;
use dss_nn::sim::run_controller;

/// The DSS controllers of `configs/paper.toml` (the QM rig: `lqr-nn-inverse` reads a
/// component plant's target state).
const PAPER_KINDS: [ControllerKind; 4] = [
    ControllerKind::Lqr,
    ControllerKind::LqrNnEmod,
    ControllerKind::LqrNnParamError,
    ControllerKind::LqrNnComposite,
];

#[test]
fn c_replay_is_bit_identical_to_the_rust_controller_for_every_dss_controller() {
    let dir = tmp("replay");
    let scenario = repo("configs/paper.toml");
    let sc = Scenario::load(&scenario).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let export = dir.join("export");
    write_export(&setup, &PAPER_KINDS, &export).unwrap();
    let replay = dir.join("replay");
    compile(&repo("ffi/examples/replay.c"), &replay);

    let mut truth = setup.truth().unwrap();
    let signal = setup.signal().unwrap();
    for kind in PAPER_KINDS {
        let id = kind.id();
        // the recorded run, as `dss-nn run` writes it
        let r = run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
        let input = dir.join(format!("timeseries-{id}.csv"));
        std::fs::write(&input, timeseries_csv(&r).unwrap()).unwrap();
        let recorded = columns(
            &std::fs::read_to_string(&input).unwrap(),
            &["d1", "d2", "y1", "y2", "u1", "u2"],
        );
        assert!(recorded.len() >= 20_000, "{id}: {} samples", recorded.len());

        // the Rust controller on the same parsed inputs
        let mut ctrl = setup.controller(kind).unwrap();
        let mut expected = Vec::with_capacity(recorded.len());
        let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
        for row in &recorded {
            let st = ctrl.step(&row[0..2], &row[2..4], &mut u, &mut uf);
            assert!(st.is_ok(), "{id}: {st}");
            expected.push([u[0], u[1], uf[0], uf[1]]);
        }
        let max_uf = expected
            .iter()
            .map(|e| e[2].abs().max(e[3].abs()))
            .fold(0.0, f64::max);
        assert_eq!(
            max_uf > 0.0,
            kind != ControllerKind::Lqr,
            "{id}: max |u_f| = {max_uf}"
        );

        for (mode, source) in [("--scenario", &scenario), ("--export", &export)] {
            let out = dir.join(format!("u-{id}{mode}.csv"));
            let o = Command::new(&replay)
                .args([mode, source.to_str().unwrap(), id])
                .arg(&input)
                .arg(&out)
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{id} {mode}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let got = columns(
                &std::fs::read_to_string(&out).unwrap(),
                &["u1", "u2", "uf1", "uf2", "status"],
            );
            assert_eq!(got.len(), expected.len(), "{id} {mode}: samples");
            for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
                assert_eq!(g[4], 0.0, "{id} {mode}: status at sample {k}");
                for i in 0..4 {
                    assert_eq!(
                        g[i].to_bits(),
                        e[i].to_bits(),
                        "{id} {mode}: column {i}, sample {k}"
                    );
                }
                // and the u the run recorded (the replay sees exactly the run's inputs)
                for i in 0..2 {
                    assert_eq!(
                        g[i].to_bits(),
                        recorded[k][4 + i].to_bits(),
                        "{id} {mode}: recorded u{} at sample {k}",
                        i + 1
                    );
                }
            }
        }
    }
}

#[test]
fn c_misuse_returns_codes_and_messages() {
    let dir = tmp("misuse");
    let scenario = repo("configs/paper.toml");
    let mut sc = Scenario::load(&scenario).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let export = dir.join("export");
    write_export(
        &setup,
        &[ControllerKind::Lqr, ControllerKind::LqrNnEmod],
        &export,
    )
    .unwrap();
    // an export whose `lqr` controller.json is cut in the middle
    let bad_export = dir.join("bad-export");
    write_export(&setup, &[ControllerKind::Lqr], &bad_export).unwrap();
    let json = bad_export.join("lqr/controller.json");
    let text = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, &text[..text.len() / 2]).unwrap();
    // a weight bound the first update exceeds
    sc.nn.weight_bound = 1e-9;
    let tiny = dir.join("tiny-bound");
    write_export(
        &Setup::new(&sc).unwrap(),
        &[ControllerKind::LqrNnEmod],
        &tiny,
    )
    .unwrap();
    let bad_scenario = dir.join("bad.toml");
    std::fs::write(&bad_scenario, "controllers = [\n").unwrap();

    let misuse = dir.join("misuse");
    compile(&repo("ffi/tests/c/misuse.c"), &misuse);
    let o = Command::new(&misuse)
        .args([&scenario, &export, &bad_scenario, &bad_export, &tiny])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && !stdout.contains("FAIL"),
        "misuse.c: {stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("0 failure(s)"), "{stdout}");
    assert!(stdout.matches("ok  ").count() >= 30, "{stdout}");
}

/// `lqr-nn-inverse` through the C API: `dss_nn_controller_n_target` is 2, the plain step is
/// refused with `DSS_NN_ERR_LENGTH` (nothing written), and `dss_nn_controller_step_target`
/// steps bit-identically to the Rust controller.
#[test]
fn the_target_step_of_the_inverse_compensator() {
    use dss_nn_ffi::{
        DssNnStatus, dss_nn_controller_free, dss_nn_controller_from_export,
        dss_nn_controller_n_target, dss_nn_controller_step, dss_nn_controller_step_target,
    };
    use std::ffi::CString;
    let sc = Scenario::load(&repo("configs/vrths-case1.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let export = tmp("inverse-export");
    let kind = ControllerKind::LqrNnInverse;
    write_export(&setup, &[kind], &export).unwrap();
    let dir = CString::new(export.to_str().unwrap()).unwrap();
    let id = CString::new(kind.id()).unwrap();
    // SAFETY: NUL-terminated strings.
    let c = unsafe { dss_nn_controller_from_export(dir.as_ptr(), id.as_ptr()) };
    assert!(!c.is_null());
    // SAFETY: a live controller.
    assert_eq!(unsafe { dss_nn_controller_n_target(c) }, 2);
    let (mut u, mut uf) = ([7.0], [7.0]);
    // SAFETY: a live controller and arrays of its lengths.
    let code = unsafe {
        dss_nn_controller_step(
            c,
            [0.0].as_ptr(),
            1,
            [0.0].as_ptr(),
            1,
            u.as_mut_ptr(),
            1,
            uf.as_mut_ptr(),
            1,
        )
    };
    assert_eq!(code, DssNnStatus::DSS_NN_ERR_LENGTH as i32);
    assert_eq!((u, uf), ([7.0], [7.0]));
    let mut rust = setup.controller(kind).unwrap();
    let (mut ur, mut ufr) = ([0.0], [0.0]);
    let ts = sc.sample_time;
    for k in 0..5000 {
        let t = k as f64 * ts;
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let d = [2.0 * (w * t).sin()];
        let y = [3e-5 * (w * t + 0.5).sin()];
        let r = [1e-3 * (w * t).sin(), 1e-3 * w * (w * t).cos()];
        // SAFETY: a live controller and arrays of its lengths.
        let code = unsafe {
            dss_nn_controller_step_target(
                c,
                d.as_ptr(),
                1,
                y.as_ptr(),
                1,
                r.as_ptr(),
                2,
                u.as_mut_ptr(),
                1,
                uf.as_mut_ptr(),
                1,
            )
        };
        assert_eq!(code, 0, "at {k}");
        assert!(rust.step_with_target(&d, &y, &r, &mut ur, &mut ufr).is_ok());
        assert_eq!(
            (u[0].to_bits(), uf[0].to_bits()),
            (ur[0].to_bits(), ufr[0].to_bits())
        );
    }
    assert!(uf[0] != 0.0);
    // SAFETY: the controller is not used afterwards.
    unsafe { dss_nn_controller_free(c) };
    std::fs::remove_dir_all(&export).ok();
}

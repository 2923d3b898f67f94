//! The computational side of an RTHS test through the C API: `ffi/examples/rths_loop.c`
//! (compiled with the system C compiler as `c_api.rs` does) loads a controller and the
//! numerical substructure from the export of `configs/vrths-case1.toml` (written by the
//! function `dss-nn design --export` calls) and runs them against the simulated transfer
//! system (`dss_nn_truth_*`, the same seeded sensor noise). Its time series equals the one
//! `dss-nn run` writes for the same controller (the same code: `run_controller` and
//! `timeseries_csv`), column by column, bit for bit: `lqr`, `pi-lead` (the Tustin export
//! through `dss_nn_controller_step_tracking`) and `lqr-nn-inverse` (the target state of
//! `dss_nn_substructure_step`) with the RK4 integration and the force delay of the benchmark,
//! and `lqr` on a copy with the ZOH integration and no force delay.
//!
//! And the error cases of the new objects, called from Rust through the C ABI: a bad folder,
//! wrong sizes, NULL pointers, the wrong step for a controller, none of which panics across
//! the boundary.
#![cfg(target_os = "linux")]

mod common;

use std::ffi::{CStr, CString};
use std::process::Command;

use dss_nn::controller::ControllerKind;
use dss_nn::export::{substructure_from_export, write_export, write_export_rows};
use dss_nn::scenario::Scenario;
use dss_nn::sim::files::timeseries_csv;
use dss_nn::sim::{Quiet, RunStatus, Setup, run_controller};
use dss_nn_ffi::*;

use common::{columns, compile, repo, tmp};

/// The columns both files have: everything the loop computes.
const COLUMNS: [&str; 12] = [
    "t", "d1", "z1_1", "z2_1", "y1", "u1", "uf1", "yn_2", "yn_3", "xr_1", "xr_2", "xr_3",
];

#[test]
fn rths_loop_reproduces_the_run_bit_for_bit() {
    let dir = tmp("rths-loop");
    let exe = dir.join("rths_loop");
    compile(&repo("ffi/examples/rths_loop.c"), &exe);
    let case1 = repo("configs/vrths-case1.toml");
    loop_equals_run(
        &dir.join("rk4"),
        &exe,
        &case1,
        &[
            ControllerKind::Lqr,
            ControllerKind::PiLead,
            ControllerKind::LqrNnInverse,
        ],
    );
    // the ZOH integration without a force delay: the same scenario otherwise (the record's
    // path made absolute for the copy)
    let text = std::fs::read_to_string(&case1).unwrap();
    let record = repo("data/vrths/el-centro-1940-ns.csv");
    let zoh = text
        .replace("integration = \"rk4\"", "integration = \"zoh\"")
        .replace("force_delay_samples = 1", "force_delay_samples = 0")
        .replace(
            "\"../data/vrths/el-centro-1940-ns.csv\"",
            &format!("\"{}\"", record.display()),
        );
    assert_ne!(zoh, text);
    std::fs::create_dir_all(dir.join("zoh")).unwrap();
    let zoh_path = dir.join("zoh/vrths-case1-zoh.toml");
    std::fs::write(&zoh_path, zoh).unwrap();
    loop_equals_run(&dir.join("zoh"), &exe, &zoh_path, &[ControllerKind::Lqr]);
    for (case, staged, delay) in [("rk4", true, 1), ("zoh", false, 0)] {
        let s = substructure_from_export(&dir.join(case).join("export")).unwrap();
        assert_eq!(
            (s.uses_stage_inputs(), s.force_delay()),
            (staged, delay),
            "{case}"
        );
    }
}

/// Exports `scenario` into `dir`, runs `kinds` through the compiled loop `exe` and through
/// `run_controller`, and compares the time series bit for bit.
fn loop_equals_run(
    dir: &std::path::Path,
    exe: &std::path::Path,
    scenario: &std::path::Path,
    kinds: &[ControllerKind],
) {
    let sc = Scenario::load(scenario).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let export = dir.join("export");
    let report = write_export_rows(&setup, &sc.controllers, &export).unwrap();
    assert!(report.substructure);
    let mut truth = setup.truth().unwrap();
    let signal = setup.signal().unwrap();
    for &kind in kinds {
        let id = kind.id();
        assert!(report.exported.contains(&kind), "{id} exported");
        let r = run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
        assert_eq!(r.status, RunStatus::Completed, "{id}");
        let run = columns(&timeseries_csv(&r).unwrap(), &COLUMNS);
        let out = dir.join(format!("loop-{id}.csv"));
        let o = Command::new(exe)
            .arg(&export)
            .arg(id)
            .arg(scenario)
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{id}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let got = columns(&std::fs::read_to_string(&out).unwrap(), &COLUMNS);
        // the whole El Centro record (41.18 s) at 4096 Hz
        let n = (signal.duration() / sc.sample_time).round() as usize + 1;
        assert!(n > 160_000);
        assert_eq!(run.len(), n, "{id}: samples of the run");
        assert_eq!(got.len(), run.len(), "{id}: samples");
        for (k, (g, e)) in got.iter().zip(&run).enumerate() {
            for (c, name) in COLUMNS.iter().enumerate() {
                assert_eq!(
                    g[c].to_bits(),
                    e[c].to_bits(),
                    "{id}: {name} at sample {k}: {} vs {}",
                    g[c],
                    e[c]
                );
            }
        }
        // the loop did something: the target moves, the noise is on z2, u acts
        let peak = |c: usize| run.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
        assert!(peak(2) > 1e-3, "{id}: peak z1 = {}", peak(2));
        assert!(peak(5) > 1e-3, "{id}: peak u = {}", peak(5));
        assert!(peak(11) > 1e-3, "{id}: peak reference = {}", peak(11));
        // before the record starts (a_g = 0 for 0.06 s) z2 is noise only
        assert!(run[..200].iter().any(|r| r[3] != 0.0), "{id}: noise on z2");
        assert_eq!(
            peak(6) > 0.0,
            kind == ControllerKind::LqrNnInverse,
            "{id}: u_f"
        );
    }
}

fn last_error() -> String {
    // SAFETY: a NUL-terminated thread-local buffer.
    unsafe { CStr::from_ptr(dss_nn_last_error()) }
        .to_string_lossy()
        .into_owned()
}

fn cstr(s: &str) -> CString {
    CString::new(s).unwrap()
}

#[test]
fn the_new_objects_refuse_misuse_with_codes_and_messages() {
    const ERR_LENGTH: i32 = DssNnStatus::DSS_NN_ERR_LENGTH as i32;
    let dir = tmp("rths-misuse");
    let sc = Scenario::load(&repo("configs/vrths-case1.toml")).unwrap();
    let setup = Setup::new(&sc).unwrap();
    let export = dir.join("export");
    write_export(
        &setup,
        &[ControllerKind::Lqr, ControllerKind::PiLead],
        &export,
    )
    .unwrap();
    // a paper export has no substructure
    let paper = dir.join("paper");
    let psc = Scenario::load(&repo("configs/paper.toml")).unwrap();
    write_export(&Setup::new(&psc).unwrap(), &[ControllerKind::Lqr], &paper).unwrap();
    let exp = cstr(export.to_str().unwrap());

    // SAFETY (the whole test): NUL-terminated strings, live objects and arrays of the
    // lengths passed, or the NULL and wrong lengths under test.
    unsafe {
        // bad folders
        for bad in [dir.join("missing"), paper.clone()] {
            let p = cstr(bad.to_str().unwrap());
            assert!(dss_nn_substructure_load(p.as_ptr()).is_null());
            let e = last_error();
            assert!(
                e.starts_with("dss_nn_substructure_load: ") && e.contains("substructure.json"),
                "{e}"
            );
        }
        assert!(dss_nn_substructure_load(std::ptr::null()).is_null());
        assert!(last_error().contains("export_dir is NULL"));
        // a damaged matrix: the file and line named
        let damaged = dir.join("damaged");
        write_export(&setup, &[ControllerKind::Lqr], &damaged).unwrap();
        let csv = damaged.join("substructure/numerical_A.csv");
        let text = std::fs::read_to_string(&csv).unwrap();
        std::fs::write(&csv, text.replacen(',', ",x", 1)).unwrap();
        let p = cstr(damaged.to_str().unwrap());
        assert!(dss_nn_substructure_load(p.as_ptr()).is_null());
        let e = last_error();
        assert!(
            e.contains("numerical_A.csv") && e.contains("not a number"),
            "{e}"
        );

        let s = dss_nn_substructure_load(exp.as_ptr());
        assert!(!s.is_null(), "{}", last_error());
        assert_eq!(dss_nn_substructure_n_excitations(s), 1);
        assert_eq!(dss_nn_substructure_n_interface(s), 1);
        assert_eq!(dss_nn_substructure_n_outputs(s), 3);
        assert_eq!(dss_nn_substructure_n_target(s), 3);
        assert_eq!(dss_nn_substructure_n_reference(s), 3);
        assert_eq!(dss_nn_substructure_force_delay_samples(s), 1);
        assert_eq!(dss_nn_substructure_sample_time(s), sc.sample_time);
        let (d, f) = ([0.5], [10.0]);
        let (mut out, mut tg, mut rf) = ([7.0; 3], [7.0; 3], [7.0; 3]);
        let step =
            |s, nd, nf, nout, nt, nr, out: &mut [f64; 3], tg: &mut [f64; 3], rf: &mut [f64; 3]| {
                dss_nn_substructure_step(
                    s,
                    d.as_ptr(),
                    d.as_ptr(),
                    d.as_ptr(),
                    nd,
                    f.as_ptr(),
                    nf,
                    out.as_mut_ptr(),
                    nout,
                    tg.as_mut_ptr(),
                    nt,
                    rf.as_mut_ptr(),
                    nr,
                )
            };
        for (lens, what) in [
            ((2, 1, 3, 3, 3), "nd = 2, the substructure has 1"),
            ((1, 0, 3, 3, 3), "nf = 0, the substructure has 1"),
            ((1, 1, 1, 3, 3), "nout = 1, the substructure has 3"),
            ((1, 1, 3, 2, 3), "nt = 2, the substructure has 3"),
            ((1, 1, 3, 3, 0), "nr = 0, the substructure has 3"),
        ] {
            let (nd, nf, nout, nt, nr) = lens;
            let code = step(s, nd, nf, nout, nt, nr, &mut out, &mut tg, &mut rf);
            assert_eq!(code, ERR_LENGTH, "{what}");
            assert!(last_error().contains(what), "{}", last_error());
            assert_eq!((out, tg, rf), ([7.0; 3], [7.0; 3], [7.0; 3]), "untouched");
        }
        let code = dss_nn_substructure_step(
            s,
            d.as_ptr(),
            std::ptr::null(),
            d.as_ptr(),
            1,
            f.as_ptr(),
            1,
            out.as_mut_ptr(),
            3,
            tg.as_mut_ptr(),
            3,
            rf.as_mut_ptr(),
            3,
        );
        assert_eq!(code, DssNnStatus::DSS_NN_ERR_NULL_POINTER as i32);
        assert!(last_error().contains("dm is NULL"));
        let nan = [f64::NAN];
        let code = dss_nn_substructure_step(
            s,
            d.as_ptr(),
            d.as_ptr(),
            d.as_ptr(),
            1,
            nan.as_ptr(),
            1,
            out.as_mut_ptr(),
            3,
            tg.as_mut_ptr(),
            3,
            rf.as_mut_ptr(),
            3,
        );
        assert_eq!(code, DssNnStatus::DSS_NN_NON_FINITE_INPUT as i32);
        assert!(last_error().contains("force[0] is not finite"));
        // two good steps: zero outputs at t_0, then the excitation has moved the structure
        assert_eq!(step(s, 1, 1, 3, 3, 3, &mut out, &mut tg, &mut rf), 0);
        assert_eq!(out, [0.0; 3]);
        assert!(tg[2] != 0.0, "the acceleration sees a_g at t_0: {tg:?}");
        assert_eq!(step(s, 1, 1, 3, 3, 3, &mut out, &mut tg, &mut rf), 0);
        assert!(out[0] != 0.0 && rf[0] != 0.0, "{out:?} {rf:?}");
        // reset: zero again
        assert_eq!(dss_nn_substructure_reset(s), 0);
        assert_eq!(step(s, 1, 1, 3, 3, 3, &mut out, &mut tg, &mut rf), 0);
        assert_eq!(out, [0.0; 3]);
        dss_nn_substructure_free(s);
        let null = std::ptr::null_mut();
        assert_eq!(
            step(null, 1, 1, 3, 3, 3, &mut out, &mut tg, &mut rf),
            DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as i32
        );
        assert_eq!(dss_nn_substructure_n_outputs(null), 0);
        assert!(dss_nn_substructure_sample_time(null).is_nan());
        dss_nn_substructure_free(null);

        // the wrong step for each kind of controller
        let pi = dss_nn_controller_from_export(exp.as_ptr(), c"pi-lead".as_ptr());
        assert!(!pi.is_null(), "{}", last_error());
        assert_eq!(CStr::from_ptr(dss_nn_controller_id(pi)), c"pi-lead");
        assert_eq!(dss_nn_controller_n_excitations(pi), 0);
        assert_eq!(dss_nn_controller_n_outputs(pi), 1);
        let (mut u, mut uf) = ([7.0], [7.0]);
        let code = dss_nn_controller_step(
            pi,
            d.as_ptr(),
            1,
            d.as_ptr(),
            1,
            u.as_mut_ptr(),
            1,
            uf.as_mut_ptr(),
            1,
        );
        assert_eq!(code, DssNnStatus::DSS_NN_ERR_WRONG_STEP as i32);
        assert!(
            last_error().contains("dss_nn_controller_step_tracking"),
            "{}",
            last_error()
        );
        let code =
            dss_nn_controller_step_tracking(pi, d.as_ptr(), 1, d.as_ptr(), 2, u.as_mut_ptr(), 1);
        assert_eq!(code, ERR_LENGTH);
        assert!(last_error().contains("nm = 2, the controller has 1"));
        assert_eq!(u, [7.0]);
        let lqr = dss_nn_controller_from_export(exp.as_ptr(), c"lqr".as_ptr());
        assert!(!lqr.is_null());
        let code =
            dss_nn_controller_step_tracking(lqr, d.as_ptr(), 1, d.as_ptr(), 1, u.as_mut_ptr(), 1);
        assert_eq!(code, DssNnStatus::DSS_NN_ERR_WRONG_STEP as i32);
        dss_nn_controller_free(lqr);
        dss_nn_controller_free(pi);
        // simulation-only rows have no export, and are named
        for id in [c"ideal", c"ats"] {
            assert!(dss_nn_controller_from_export(exp.as_ptr(), id.as_ptr()).is_null());
            let e = last_error();
            assert!(
                e.contains("unknown controller id") && e.contains("pi-lead"),
                "{e}"
            );
        }

        // the truth
        assert!(dss_nn_truth_new(cstr("/nonexistent.toml").as_ptr()).is_null());
        assert!(
            last_error().starts_with("dss_nn_truth_new: "),
            "{}",
            last_error()
        );
        let t = dss_nn_truth_new(cstr(repo("configs/vrths-case1.toml").to_str().unwrap()).as_ptr());
        assert!(!t.is_null(), "{}", last_error());
        assert_eq!(dss_nn_truth_n_channels(t), 1);
        assert_eq!(dss_nn_truth_n_excitations(t), 1);
        assert_eq!(dss_nn_truth_duration(t), setup.signal().unwrap().duration());
        let (mut z2, mut fm) = ([7.0; 2], [7.0; 2]);
        assert_eq!(
            dss_nn_truth_measure(t, z2.as_mut_ptr(), 2, fm.as_mut_ptr(), 1),
            ERR_LENGTH
        );
        assert_eq!(z2, [7.0; 2]);
        assert_eq!(
            dss_nn_truth_measure(t, z2.as_mut_ptr(), 1, fm.as_mut_ptr(), 1),
            0
        );
        assert!(
            z2[0] != 0.0 && z2[0].abs() < 1e-4,
            "LVDT noise only: {}",
            z2[0]
        );
        let big = [1.0];
        assert_eq!(dss_nn_truth_advance(t, big.as_ptr(), 1), 0);
        // a 1 m command exceeds the stroke within a few samples
        let mut code = 0;
        for _ in 0..4096 {
            code = dss_nn_truth_advance(t, big.as_ptr(), 1);
            if code != 0 {
                break;
            }
        }
        assert_eq!(code, DssNnStatus::DSS_NN_TRUTH_FAILED as i32);
        assert!(last_error().contains("limit"), "{}", last_error());
        assert_eq!(
            dss_nn_truth_excitation(t, 0.0, z2.as_mut_ptr(), 2),
            ERR_LENGTH
        );
        assert_eq!(dss_nn_truth_excitation(t, 5.0, z2.as_mut_ptr(), 1), 0);
        assert!(z2[0] != 0.0);
        assert_eq!(
            dss_nn_truth_advance(t, std::ptr::null(), 1),
            DssNnStatus::DSS_NN_ERR_NULL_POINTER as i32
        );
        assert_eq!(dss_nn_truth_reset(t), 0);
        dss_nn_truth_free(t);
        dss_nn_truth_free(std::ptr::null_mut());
        assert_eq!(dss_nn_truth_n_channels(std::ptr::null()), 0);
    }
}

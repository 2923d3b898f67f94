//! The simulated physical side of the C API, for testing a loop off-target: the scenario's
//! truth model (the transfer system and specimen) with its seeded sensors, and its
//! excitation. On a rig these are the real actuator, specimen, sensors and record.

use std::ffi::{c_char, c_int};
use std::path::Path;

use dss_nn::scenario::Scenario;
use dss_nn::signal::Excitation;
use dss_nn::sim::Setup;
use dss_nn::truth::PhysicalSubstructure;

use crate::{DssNnStatus, guard, input, lengths, non_null, output, set_error, str_arg};
#[cfg(doc)]
use crate::{dss_nn_last_error, dss_nn_substructure_step};

/// The simulated physical substructure and excitation of a scenario, made by
/// [`dss_nn_truth_new`]; opaque to C. For testing the loop off-target only.
pub struct DssNnTruth {
    truth: Box<dyn PhysicalSubstructure>,
    signal: Box<dyn Excitation>,
    z2: Vec<f64>,
    f: Vec<f64>,
    d: Vec<f64>,
}

/// The truth model of the scenario file `scenario_path` (its `[truth]` with `[sensors]`: the
/// noise drawn from the generator seeded with `sensors.seed`, the same sequence as a
/// `dss-nn run`) and its excitation (`[signal]`), at the zero state. Runs the scenario's
/// design (the truth of a `tf` plant is its `G2`): not for the real-time loop. Returns NULL
/// on error (message in [`dss_nn_last_error`]).
///
/// # Safety
/// `scenario_path` is NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_new(scenario_path: *const c_char) -> *mut DssNnTruth {
    const NAME: &str = "dss_nn_truth_new";
    guard(NAME, std::ptr::null_mut(), || {
        // SAFETY: forwarded contract.
        let Some(path) = (unsafe { str_arg(NAME, "scenario_path", scenario_path) }) else {
            return std::ptr::null_mut();
        };
        let built = Scenario::load(Path::new(&path))
            .map_err(|e| e.to_string())
            .and_then(|sc| Setup::new(&sc).map_err(|e| format!("{path}: designing: {e}")))
            .and_then(|setup| {
                let truth = setup.truth().map_err(|e| format!("{path}: {e}"))?;
                let signal = setup.signal().map_err(|e| format!("{path}: {e}"))?;
                Ok((truth, signal))
            });
        match built {
            Ok((mut truth, signal)) => {
                truth.reset();
                let n = truth.n_channels();
                let nd = signal.n_channels();
                Box::into_raw(Box::new(DssNnTruth {
                    truth,
                    signal,
                    z2: vec![0.0; n],
                    f: vec![0.0; n],
                    d: vec![0.0; nd],
                }))
            }
            Err(e) => {
                set_error(format_args!("{NAME}: {e}"));
                std::ptr::null_mut()
            }
        }
    })
}

/// The truth behind `t`, or the status of a NULL pointer.
///
/// # Safety
/// `t` is NULL or a live truth, exclusively ours during the call.
unsafe fn live<'a>(name: &str, t: *mut DssNnTruth) -> Result<&'a mut DssNnTruth, c_int> {
    // SAFETY: contract.
    unsafe { t.as_mut() }.ok_or_else(|| {
        set_error(format_args!("{name}: truth is NULL"));
        DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as c_int
    })
}

/// The sensors at the current sample `t_k`: writes the measured specimen displacements
/// `z2[0..nz]` (m, the LVDTs) and interface forces `f[0..nf]` (N, the load cells), computed
/// with the command held over the previous interval, with the scenario's noise (drawn
/// here: call it exactly once per sample, before the advance) and converters. `nz` and `nf`
/// must equal [`dss_nn_truth_n_channels`]. `f` is what [`dss_nn_substructure_step`] reads.
/// Returns 0, or < 0 for an argument error (nothing drawn, outputs untouched).
///
/// # Safety
/// `t` is NULL or a live truth used by no other thread; `z2`, `f` are NULL or valid for
/// their lengths.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_measure(
    t: *mut DssNnTruth,
    z2: *mut f64,
    nz: usize,
    f: *mut f64,
    nf: usize,
) -> c_int {
    const NAME: &str = "dss_nn_truth_measure";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: forwarded contract.
        let t = match unsafe { live(NAME, t) } {
            Ok(t) => t,
            Err(code) => return code,
        };
        if let Err(code) = non_null(NAME, &[("z2", z2.is_null()), ("f", f.is_null())]) {
            return code as c_int;
        }
        let n = t.truth.n_channels();
        if let Err(code) = lengths(NAME, "truth", &[("nz", nz, n), ("nf", nf, n)]) {
            return code as c_int;
        }
        t.truth.measure(&mut t.z2, &mut t.f);
        // SAFETY: valid for n writes each (contract).
        unsafe {
            output(&t.z2, z2);
            output(&t.f, f);
        }
        DssNnStatus::DSS_NN_OK as c_int
    })
}

/// Holds the command `u[0..nu]` (m for the servo-hydraulic actuator, through its D/A) over
/// `[t_k, t_{k+1})` and advances the truth to `t_{k+1}`. Returns 0; `DSS_NN_TRUTH_FAILED`
/// (a limit exceeded, a non-finite command or state: message in [`dss_nn_last_error`], the
/// test stops there); < 0 an argument error (nothing done).
///
/// # Safety
/// `t` is NULL or a live truth used by no other thread; `u` is NULL or valid for `nu` reads.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_advance(
    t: *mut DssNnTruth,
    u: *const f64,
    nu: usize,
) -> c_int {
    const NAME: &str = "dss_nn_truth_advance";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: forwarded contract.
        let t = match unsafe { live(NAME, t) } {
            Ok(t) => t,
            Err(code) => return code,
        };
        if let Err(code) = non_null(NAME, &[("u", u.is_null())]) {
            return code as c_int;
        }
        if let Err(code) = lengths(NAME, "truth", &[("nu", nu, t.truth.n_channels())]) {
            return code as c_int;
        }
        // SAFETY: non-NULL and valid for nu reads (contract).
        match t.truth.advance(unsafe { input(u, nu) }) {
            Ok(()) => DssNnStatus::DSS_NN_OK as c_int,
            Err(e) => {
                set_error(format_args!("{NAME}: {e}"));
                DssNnStatus::DSS_NN_TRUTH_FAILED as c_int
            }
        }
    })
}

/// The scenario's excitation at the time `time` (s) into `d[0..nd]` (its unit: m/s² for a
/// ground-motion record, m for a road; 0 outside the record), `nd` =
/// [`dss_nn_truth_n_excitations`]. A loop at the sample period `ts` evaluates it at
/// `k ts`, `k ts + 0.5 ts` and `k ts + ts` for [`dss_nn_substructure_step`] (computed in
/// that way, the times are those of the simulation). Returns 0, or < 0 for an argument
/// error.
///
/// # Safety
/// `t` is NULL or a live truth used by no other thread; `d` is NULL or valid for `nd` writes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_excitation(
    t: *mut DssNnTruth,
    time: f64,
    d: *mut f64,
    nd: usize,
) -> c_int {
    const NAME: &str = "dss_nn_truth_excitation";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: forwarded contract.
        let t = match unsafe { live(NAME, t) } {
            Ok(t) => t,
            Err(code) => return code,
        };
        if let Err(code) = non_null(NAME, &[("d", d.is_null())]) {
            return code as c_int;
        }
        if let Err(code) = lengths(NAME, "truth", &[("nd", nd, t.signal.n_channels())]) {
            return code as c_int;
        }
        t.signal.eval(time, &mut t.d);
        // SAFETY: valid for nd writes (contract).
        unsafe { output(&t.d, d) };
        DssNnStatus::DSS_NN_OK as c_int
    })
}

/// Back to the zero state with the noise sequence started again. Returns 0, or
/// `DSS_NN_ERR_NULL_CONTROLLER` for NULL.
///
/// # Safety
/// `t` is NULL or a live truth used by no other thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_reset(t: *mut DssNnTruth) -> c_int {
    const NAME: &str = "dss_nn_truth_reset";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: forwarded contract.
        match unsafe { live(NAME, t) } {
            Ok(t) => {
                t.truth.reset();
                DssNnStatus::DSS_NN_OK as c_int
            }
            Err(code) => code,
        }
    })
}

/// Channels of the truth (length of `z2`, `f` and `u`); 0 for NULL.
///
/// # Safety
/// `t` is NULL or a live truth.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_n_channels(t: *const DssNnTruth) -> usize {
    // SAFETY: contract.
    unsafe { t.as_ref() }.map_or(0, |t| t.truth.n_channels())
}

/// Channels of the excitation (length of `d`); 0 for NULL.
///
/// # Safety
/// `t` is NULL or a live truth.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_n_excitations(t: *const DssNnTruth) -> usize {
    // SAFETY: contract.
    unsafe { t.as_ref() }.map_or(0, |t| t.signal.n_channels())
}

/// How long the excitation lasts, s (NaN for NULL): a run has the samples
/// `k = 0 ..= round(duration / ts)`.
///
/// # Safety
/// `t` is NULL or a live truth.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_duration(t: *const DssNnTruth) -> f64 {
    // SAFETY: contract.
    unsafe { t.as_ref() }.map_or(f64::NAN, |t| t.signal.duration())
}

/// Frees a truth; NULL is a no-op. Using or freeing it again afterwards is the caller's bug
/// (undefined behaviour).
///
/// # Safety
/// `t` is NULL or a live truth of this library, not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_truth_free(t: *mut DssNnTruth) {
    guard("dss_nn_truth_free", (), || {
        if !t.is_null() {
            // SAFETY: made by Box::into_raw in this library and live (contract).
            drop(unsafe { Box::from_raw(t) });
        }
    })
}

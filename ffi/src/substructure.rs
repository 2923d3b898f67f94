//! The numerical substructure of the C API ([`Substructure`]): loaded from an export,
//! stepped once per sample on the target.

use std::ffi::{c_char, c_int};
use std::path::Path;

use dss_nn::export::{Substructure, SubstructureError, substructure_from_export};

use crate::{DssNnStatus, guard, input, lengths, non_null, output, set_error, str_arg};
#[cfg(doc)]
use crate::{dss_nn_controller_step, dss_nn_controller_step_target, dss_nn_last_error};

/// The numerical substructure of a component plant with its force delay line and its
/// reference structure, loaded by [`dss_nn_substructure_load`]; opaque to C.
pub struct DssNnSubstructure {
    inner: Substructure,
    outputs: Vec<f64>,
    target: Vec<f64>,
    reference: Vec<f64>,
}

/// Loads the numerical substructure from the export directory `export_dir` (folder
/// `DIR/substructure/`, written by `dss-nn design <scenario> --export DIR` for a component
/// plant, `plant = "components"`). No design step: the matrices are read as exported and the
/// substructure steps bit-identically to the simulation's. Reads files and allocates: not
/// for the real-time loop. Returns NULL on error (message in [`dss_nn_last_error`]: a
/// missing folder, a malformed file, a shape that does not fit, the file named).
///
/// # Safety
/// `export_dir` is NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_load(
    export_dir: *const c_char,
) -> *mut DssNnSubstructure {
    const NAME: &str = "dss_nn_substructure_load";
    guard(NAME, std::ptr::null_mut(), || {
        // SAFETY: forwarded contract.
        let Some(dir) = (unsafe { str_arg(NAME, "export_dir", export_dir) }) else {
            return std::ptr::null_mut();
        };
        match substructure_from_export(Path::new(&dir)) {
            Ok(inner) => Box::into_raw(Box::new(DssNnSubstructure {
                outputs: vec![0.0; inner.n_outputs()],
                target: vec![0.0; inner.n_target()],
                reference: vec![0.0; inner.n_reference()],
                inner,
            })),
            Err(e) => {
                set_error(format_args!("{NAME}: {e}"));
                std::ptr::null_mut()
            }
        }
    })
}

/// One sample `k` (`t_k = k ts`) of the numerical substructure. SI units throughout.
///
/// In:
/// - `d0`, `dm`, `d1` (`nd` values each, [`dss_nn_substructure_n_excitations`]): the
///   excitation at `t_k`, `t_k + ts/2` and `t_k + ts` (m/s² for a ground acceleration); the
///   ZOH integration reads only `d0` (pass it three times), the RK4 integration all three;
/// - `f` (`nf` = [`dss_nn_substructure_n_interface`] values): the load-cell reading at `t_k`,
///   N, the measured interface force; it enters the integration
///   [`dss_nn_substructure_force_delay_samples`] samples later (0 before).
///
/// Out, all at `t_k`, before the step:
/// - `outputs` (`nout` = [`dss_nn_substructure_n_outputs`]): the numerical substructure's
///   outputs, m; the first `nf` are the interface displacements `z1[k]`, the target the
///   transfer system must impose (the DSS error is `y = z1 - z2` with `z2` the measured
///   specimen displacement), then the other floors;
/// - `target` (`nt` = [`dss_nn_substructure_n_target`]: `3 nf`, or 0 with NULL allowed when
///   the interface outputs are not displacements): the interface displacements (m),
///   velocities (m/s) and accelerations (m/s²), `nf` values each in this order; the first
///   `2 nf` are the target state of [`dss_nn_controller_step_target`];
/// - `reference` (`nr` = [`dss_nn_substructure_n_reference`]; 0 with NULL allowed without a
///   reference structure): the reference structure's outputs (m), the response of the whole
///   structure the test is judged against.
///
/// Then the state advances to `t_{k+1}`. In a loop, per sample: measure `z2[k]`, `f[k]`;
/// this step; the controller's step on `d0` and `y = outputs[0..nf] - z2`; command `u[k]`.
///
/// Returns 0 ok; `DSS_NN_NON_FINITE_INPUT` (nothing done, outputs untouched);
/// `DSS_NN_NON_FINITE_STATE` (the outputs written, the state diverged: reset); < 0 an
/// argument error (nothing done, outputs untouched). The outputs may alias the inputs.
/// Never allocates, never panics.
///
/// # Safety
/// `s` is NULL or a live substructure, used by no other thread during the call; each data
/// pointer is NULL or valid for its length (reads of `d0`, `dm`, `d1`, `f`, writes of the
/// others).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dss_nn_substructure_step(
    s: *mut DssNnSubstructure,
    d0: *const f64,
    dm: *const f64,
    d1: *const f64,
    nd: usize,
    f: *const f64,
    nf: usize,
    outputs: *mut f64,
    nout: usize,
    target: *mut f64,
    nt: usize,
    reference: *mut f64,
    nr: usize,
) -> c_int {
    const NAME: &str = "dss_nn_substructure_step";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: NULL or a live substructure, exclusively ours during the call (contract).
        let Some(s) = (unsafe { s.as_mut() }) else {
            set_error(format_args!("{NAME}: substructure is NULL"));
            return DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as c_int;
        };
        if let Err(code) = non_null(
            NAME,
            &[
                ("d0", d0.is_null()),
                ("dm", dm.is_null()),
                ("d1", d1.is_null()),
                ("f", f.is_null()),
                ("outputs", outputs.is_null()),
                ("target", target.is_null() && nt > 0),
                ("reference", reference.is_null() && nr > 0),
            ],
        ) {
            return code as c_int;
        }
        let sub = &mut s.inner;
        if let Err(code) = lengths(
            NAME,
            "substructure",
            &[
                ("nd", nd, sub.n_excitations()),
                ("nf", nf, sub.n_interface()),
                ("nout", nout, sub.n_outputs()),
                ("nt", nt, sub.n_target()),
                ("nr", nr, sub.n_reference()),
            ],
        ) {
            return code as c_int;
        }
        // SAFETY: non-NULL and valid for these reads (contract); only read here.
        let (d0, dm, d1, f) =
            unsafe { (input(d0, nd), input(dm, nd), input(d1, nd), input(f, nf)) };
        let result = sub.step(
            d0,
            dm,
            d1,
            f,
            &mut s.outputs,
            &mut s.target,
            &mut s.reference,
        );
        let code = match result {
            Ok(()) => DssNnStatus::DSS_NN_OK,
            Err(SubstructureError::Length { .. }) => DssNnStatus::DSS_NN_ERR_LENGTH,
            Err(SubstructureError::NonFiniteInput { .. }) => DssNnStatus::DSS_NN_NON_FINITE_INPUT,
            Err(SubstructureError::NonFiniteState { .. }) => DssNnStatus::DSS_NN_NON_FINITE_STATE,
        };
        if let Err(e) = result {
            set_error(format_args!("{NAME}: {e}"));
        }
        if matches!(
            code,
            DssNnStatus::DSS_NN_OK | DssNnStatus::DSS_NN_NON_FINITE_STATE
        ) {
            // SAFETY: valid for these writes (contract); copy handles overlap with the inputs.
            unsafe {
                output(&s.outputs, outputs);
                output(&s.target, target);
                output(&s.reference, reference);
            }
        }
        code as c_int
    })
}

/// Back to the state before the first step (every state, the force delay line zero).
/// Allocation-free. Returns 0, or `DSS_NN_ERR_NULL_CONTROLLER` for NULL.
///
/// # Safety
/// `s` is NULL or a live substructure, used by no other thread during the call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_reset(s: *mut DssNnSubstructure) -> c_int {
    const NAME: &str = "dss_nn_substructure_reset";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: contract.
        match unsafe { s.as_mut() } {
            None => {
                set_error(format_args!("{NAME}: substructure is NULL"));
                DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as c_int
            }
            Some(s) => {
                s.inner.reset();
                DssNnStatus::DSS_NN_OK as c_int
            }
        }
    })
}

/// A count of a substructure (0 for NULL).
///
/// # Safety
/// `s` is NULL or a live substructure.
unsafe fn count(s: *const DssNnSubstructure, f: impl Fn(&Substructure) -> usize) -> usize {
    // SAFETY: contract.
    unsafe { s.as_ref() }.map_or(0, |s| f(&s.inner))
}

/// Excitation channels `nd` (length of `d0`, `dm`, `d1`); 0 for NULL.
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_n_excitations(s: *const DssNnSubstructure) -> usize {
    // SAFETY: contract.
    unsafe { count(s, Substructure::n_excitations) }
}

/// Interface DOFs `nf` (length of `f`; the first `nf` outputs are their displacements); 0 for
/// NULL.
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_n_interface(s: *const DssNnSubstructure) -> usize {
    // SAFETY: contract.
    unsafe { count(s, Substructure::n_interface) }
}

/// Outputs of the numerical substructure `nout` (interface displacements first); 0 for NULL.
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_n_outputs(s: *const DssNnSubstructure) -> usize {
    // SAFETY: contract.
    unsafe { count(s, Substructure::n_outputs) }
}

/// Length of `target`: `3 nf` when the interface outputs are displacements, else 0 (also for
/// NULL).
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_n_target(s: *const DssNnSubstructure) -> usize {
    // SAFETY: contract.
    unsafe { count(s, Substructure::n_target) }
}

/// Outputs of the reference structure `nr` (0 without one, and for NULL).
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_n_reference(s: *const DssNnSubstructure) -> usize {
    // SAFETY: contract.
    unsafe { count(s, Substructure::n_reference) }
}

/// Samples between a load-cell reading and its use by the integration; 0 for NULL.
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_force_delay_samples(
    s: *const DssNnSubstructure,
) -> usize {
    // SAFETY: contract.
    unsafe { count(s, Substructure::force_delay) }
}

/// The sample period, s (NaN for NULL): step it at exactly this period.
///
/// # Safety
/// `s` is NULL or a live substructure.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_sample_time(s: *const DssNnSubstructure) -> f64 {
    // SAFETY: contract.
    unsafe { s.as_ref() }.map_or(f64::NAN, |s| s.inner.ts())
}

/// Frees a substructure; NULL is a no-op. Using or freeing it again afterwards is the
/// caller's bug (undefined behaviour).
///
/// # Safety
/// `s` is NULL or a live substructure of this library, not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_substructure_free(s: *mut DssNnSubstructure) {
    guard("dss_nn_substructure_free", (), || {
        if !s.is_null() {
            // SAFETY: made by Box::into_raw in this library and live (contract).
            drop(unsafe { Box::from_raw(s) });
        }
    })
}

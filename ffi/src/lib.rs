//! C ABI of dss-nn: build a DSS controller (the discretized LQR/Kalman controller (39) with
//! the NN compensator of law (18), (32) or the composite law) from a scenario file or from an
//! export written by `dss-nn design --export DIR`, and step it once per sample from C.
//!
//! The header `ffi/include/dss_nn.h` is generated from this file by cbindgen
//! (`ffi/cbindgen.toml`); `tests/header.rs` fails when the committed header and these
//! signatures disagree. Every function catches panics (none is expected) and reports them as
//! [`DssNnStatus::DSS_NN_ERR_INTERNAL`] or `NULL`; nothing unwinds into the host.
//!
//! [`dss_nn_controller_step`] wraps [`DssController::step`] ([`dss_nn_controller_step_target`]
//! [`DssController::step_with_target`], for `lqr-nn-inverse`, which reads the numerical
//! substructure's interface state): it checks the pointers and
//! lengths, forms slices of the inputs, steps into preallocated outputs and copies them out,
//! so it allocates nothing and the outputs may alias the inputs. Error messages are written
//! into a fixed thread-local buffer (no allocation on the step's error path either).

use std::cell::RefCell;
use std::ffi::{CStr, c_char, c_int};
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use dss_nn::controller::{ControllerKind, DssController, Fault, StepStatus};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

/// Return codes of [`dss_nn_controller_step`] and [`dss_nn_controller_reset`]: 0 success,
/// positive: the controller's own status (the state is kept consistent), negative: an
/// argument error (nothing was done, the outputs are untouched).
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DssNnStatus {
    /// `u[k]` computed, the controller advanced to `k + 1`.
    DSS_NN_OK = 0,
    /// A `d` or `y` entry is NaN or infinite: nothing advanced; `u`, `uf` hold the last
    /// good output (0 before the first good step).
    DSS_NN_NON_FINITE_INPUT = 1,
    /// The NN update was rejected (weights non-finite or beyond the weight bound, output
    /// overflow): `u = -K x̂ + u_f` from the last good weights, which are kept; the linear
    /// controller advanced.
    DSS_NN_NN_DIVERGED = 2,
    /// `u` would be non-finite: the last good `u`, `uf` are output, the linear controller
    /// did not advance.
    DSS_NN_NON_FINITE_CONTROL = 3,
    /// The next controller or observer state would be non-finite: `u[k]` is output, the
    /// state stays at sample `k`.
    DSS_NN_NON_FINITE_STATE = 4,
    /// The controller pointer is NULL.
    DSS_NN_ERR_NULL_CONTROLLER = -1,
    /// A data pointer (`d`, `y`, `u`, `uf`) is NULL.
    DSS_NN_ERR_NULL_POINTER = -2,
    /// A length does not match the controller (`nd`, `ny`, `nu`, `nuf`).
    DSS_NN_ERR_LENGTH = -3,
    /// An internal error (a caught panic: a bug of dss-nn); the controller should be freed.
    DSS_NN_ERR_INTERNAL = -4,
}

/// A controller built by [`dss_nn_controller_new`] or [`dss_nn_controller_from_export`];
/// opaque to C.
pub struct DssNnController {
    inner: DssController,
    u: Vec<f64>,
    uf: Vec<f64>,
}

const ERROR_CAPACITY: usize = 2048;

thread_local! {
    /// The last error message of this thread, NUL-terminated (no destructor: no allocation).
    static LAST_ERROR: RefCell<[u8; ERROR_CAPACITY]> = const { RefCell::new([0; ERROR_CAPACITY]) };
}

/// Writes into a byte buffer, keeping one byte for the NUL and cutting at a char boundary.
struct Truncating<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl std::fmt::Write for Truncating<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let room = self.buf.len() - 1 - self.len;
        let mut n = s.len().min(room);
        while !s.is_char_boundary(n) {
            n -= 1;
        }
        self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}

fn set_error(args: std::fmt::Arguments<'_>) {
    LAST_ERROR.with(|b| {
        if let Ok(mut b) = b.try_borrow_mut() {
            let mut w = Truncating {
                buf: &mut b[..],
                len: 0,
            };
            let _ = w.write_fmt(args);
            let n = w.len;
            b[n] = 0;
        }
    });
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> &str {
    p.downcast_ref::<&str>()
        .copied()
        .or_else(|| p.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

/// Runs `f`, turning a panic into `on_panic` with the message recorded.
fn guard<T>(name: &str, on_panic: T, f: impl FnOnce() -> T) -> T {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => v,
        Err(p) => {
            set_error(format_args!(
                "{name}: internal error (panic): {}",
                panic_message(&*p)
            ));
            on_panic
        }
    }
}

/// A C string argument, copied. The copy matters: a caller may pass
/// [`dss_nn_last_error`]'s buffer itself (e.g. as `controller_id`), and an error message
/// formatted from a borrowed argument would then be written into the memory it is read
/// from. Nothing borrowed from the caller outlives this function.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn str_arg(name: &str, what: &str, p: *const c_char) -> Option<String> {
    if p.is_null() {
        set_error(format_args!("{name}: {what} is NULL"));
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    match unsafe { CStr::from_ptr(p) }.to_str() {
        Ok(s) => Some(s.to_owned()),
        Err(e) => {
            set_error(format_args!("{name}: {what} is not valid UTF-8: {e}"));
            None
        }
    }
}

fn kind_arg(name: &str, id: &str) -> Option<ControllerKind> {
    ControllerKind::dss_from_id(id)
        .map_err(|problem| set_error(format_args!("{name}: {problem}")))
        .ok()
}

fn boxed(inner: DssController) -> *mut DssNnController {
    let nu = inner.n_control();
    Box::into_raw(Box::new(DssNnController {
        inner,
        u: vec![0.0; nu],
        uf: vec![0.0; nu],
    }))
}

/// Builds the design of the scenario file `scenario_path` (TOML) and the controller
/// `controller_id` (`lqr`, `lqr-nn-emod`, `lqr-nn-param-error`, `lqr-nn-composite`).
/// Runs the whole design (Riccati equations, discretization): not for the real-time loop.
/// Returns NULL on error (message in [`dss_nn_last_error`]).
///
/// # Safety
/// Both arguments are NULL or NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_new(
    scenario_path: *const c_char,
    controller_id: *const c_char,
) -> *mut DssNnController {
    const NAME: &str = "dss_nn_controller_new";
    guard(NAME, std::ptr::null_mut(), || {
        // SAFETY: forwarded contract.
        let (Some(path), Some(id)) = (
            unsafe { str_arg(NAME, "scenario_path", scenario_path) },
            unsafe { str_arg(NAME, "controller_id", controller_id) },
        ) else {
            return std::ptr::null_mut();
        };
        let Some(kind) = kind_arg(NAME, &id) else {
            return std::ptr::null_mut();
        };
        let path = path.as_str();
        let built = Scenario::load(Path::new(path))
            .map_err(|e| e.to_string())
            .and_then(|sc| {
                Setup::new(&sc)
                    .map_err(|e| format!("{path}: designing: {e}"))
                    .and_then(|s| s.controller(kind).map_err(|e| format!("{path}: {e}")))
            })
            .and_then(|c| {
                // the simulation-only source reads the simulated rig's state every sample
                if c.n_plant_state() > 0 {
                    Err(format!(
                        "{path}: `nn.state_estimate = \"true-state\"` is simulation only; \
                         use \"observer\" or \"model-state\" on a target"
                    ))
                } else {
                    Ok(c)
                }
            });
        match built {
            Ok(c) => boxed(c),
            Err(e) => {
                set_error(format_args!("{NAME}: {e}"));
                std::ptr::null_mut()
            }
        }
    })
}

/// Loads the controller `controller_id` from the export directory `export_dir` (written by
/// `dss-nn design <scenario> --export DIR`; folder `DIR/<controller_id>/`). No design step:
/// the matrices are read as exported and the controller steps bit-identically to the one
/// [`dss_nn_controller_new`] builds from the same scenario. Reads files and allocates: not
/// for the real-time loop. Returns NULL on error (message in [`dss_nn_last_error`]).
///
/// # Safety
/// Both arguments are NULL or NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_from_export(
    export_dir: *const c_char,
    controller_id: *const c_char,
) -> *mut DssNnController {
    const NAME: &str = "dss_nn_controller_from_export";
    guard(NAME, std::ptr::null_mut(), || {
        // SAFETY: forwarded contract.
        let (Some(dir), Some(id)) = (unsafe { str_arg(NAME, "export_dir", export_dir) }, unsafe {
            str_arg(NAME, "controller_id", controller_id)
        }) else {
            return std::ptr::null_mut();
        };
        if kind_arg(NAME, &id).is_none() {
            return std::ptr::null_mut();
        }
        match dss_nn::export::from_export(Path::new(&dir), &id) {
            Ok(c) => boxed(c),
            Err(e) => {
                set_error(format_args!("{NAME}: {e}"));
                std::ptr::null_mut()
            }
        }
    })
}

fn status_code(st: StepStatus) -> DssNnStatus {
    match st {
        StepStatus::Ok => DssNnStatus::DSS_NN_OK,
        StepStatus::NonFiniteInput { .. } => DssNnStatus::DSS_NN_NON_FINITE_INPUT,
        StepStatus::Diverged { fault } => match fault {
            Fault::Nn(_) => DssNnStatus::DSS_NN_NN_DIVERGED,
            Fault::NonFiniteControl => DssNnStatus::DSS_NN_NON_FINITE_CONTROL,
            Fault::NonFiniteState => DssNnStatus::DSS_NN_NON_FINITE_STATE,
        },
        StepStatus::LengthMismatch { .. } => DssNnStatus::DSS_NN_ERR_LENGTH,
    }
}

/// One sample: reads `d[0..nd]` (excitation, m) and `y[0..ny]` (DSS error `z1 - z2`, m),
/// writes `u[0..nu]` (control `-K x̂ + u_f`) and `uf[0..nuf]` (the NN part `u_f`, 0 for
/// `lqr`), and advances the controller to the next sample. `nd`, `ny`, `nu` and `nuf` must
/// equal [`dss_nn_controller_n_excitations`], [`dss_nn_controller_n_outputs`] and
/// [`dss_nn_controller_n_inputs`] (twice). The outputs may alias the inputs or each other
/// (they are written after the inputs are read).
///
/// Returns a [`DssNnStatus`]: 0 ok; > 0 the controller's status (the outputs are written as
/// the status describes, the state stays consistent, message in [`dss_nn_last_error`]); < 0
/// an argument error (nothing done, outputs untouched). Never allocates, never panics.
///
/// # Safety
/// `c` is NULL or a live controller of this library, used by no other thread during the
/// call; each data pointer is NULL or valid for its length (reads of `d`, `y`, writes of
/// `u`, `uf`).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dss_nn_controller_step(
    c: *mut DssNnController,
    d: *const f64,
    nd: usize,
    y: *const f64,
    ny: usize,
    u: *mut f64,
    nu: usize,
    uf: *mut f64,
    nuf: usize,
) -> c_int {
    // SAFETY: forwarded contract; no target.
    unsafe {
        step_impl(
            "dss_nn_controller_step",
            c,
            d,
            nd,
            y,
            ny,
            std::ptr::null(),
            0,
            u,
            nu,
            uf,
            nuf,
        )
    }
}

/// One sample with the target state: as [`dss_nn_controller_step`], and reads
/// `target[0..nt]`, the numerical substructure's interface displacements then velocities at
/// this sample (m, m/s; `nt` must equal [`dss_nn_controller_n_target`]: `2 ny` for
/// `lqr-nn-inverse`, 0 for the other controllers, which may pass NULL). An RTHS target
/// computes the numerical substructure itself, so it has this state exactly.
///
/// # Safety
/// As [`dss_nn_controller_step`]; `target` is NULL (only with `nt = 0`) or valid for `nt`
/// reads.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dss_nn_controller_step_target(
    c: *mut DssNnController,
    d: *const f64,
    nd: usize,
    y: *const f64,
    ny: usize,
    target: *const f64,
    nt: usize,
    u: *mut f64,
    nu: usize,
    uf: *mut f64,
    nuf: usize,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        step_impl(
            "dss_nn_controller_step_target",
            c,
            d,
            nd,
            y,
            ny,
            target,
            nt,
            u,
            nu,
            uf,
            nuf,
        )
    }
}

/// The body of the step functions.
///
/// # Safety
/// As [`dss_nn_controller_step_target`].
#[allow(clippy::too_many_arguments)]
unsafe fn step_impl(
    name: &'static str,
    c: *mut DssNnController,
    d: *const f64,
    nd: usize,
    y: *const f64,
    ny: usize,
    target: *const f64,
    nt: usize,
    u: *mut f64,
    nu: usize,
    uf: *mut f64,
    nuf: usize,
) -> c_int {
    guard(name, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: NULL or a live controller, exclusively ours during the call (contract).
        let Some(c) = (unsafe { c.as_mut() }) else {
            set_error(format_args!("{name}: controller is NULL"));
            return DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as c_int;
        };
        for (what, null) in [
            ("d", d.is_null()),
            ("y", y.is_null()),
            ("u", u.is_null()),
            ("uf", uf.is_null()),
            ("target", target.is_null() && nt > 0),
        ] {
            if null {
                set_error(format_args!("{name}: {what} is NULL"));
                return DssNnStatus::DSS_NN_ERR_NULL_POINTER as c_int;
            }
        }
        let ctrl = &mut c.inner;
        for (what, got, expected) in [
            ("nd", nd, ctrl.n_excitation()),
            ("ny", ny, ctrl.n_error()),
            ("nu", nu, ctrl.n_control()),
            ("nuf", nuf, ctrl.n_control()),
            ("nt", nt, ctrl.n_target()),
        ] {
            if got != expected {
                set_error(format_args!(
                    "{name}: {what} = {got}, the controller has {expected}"
                ));
                return DssNnStatus::DSS_NN_ERR_LENGTH as c_int;
            }
        }
        // SAFETY: non-NULL and valid for nd / ny reads (contract); only read here.
        let (d, y) = unsafe {
            (
                std::slice::from_raw_parts(d, nd),
                std::slice::from_raw_parts(y, ny),
            )
        };
        let target: &[f64] = if nt == 0 {
            &[]
        } else {
            // SAFETY: non-NULL and valid for nt reads (contract).
            unsafe { std::slice::from_raw_parts(target, nt) }
        };
        let st = ctrl.step_with_target(d, y, target, &mut c.u, &mut c.uf);
        let code = status_code(st);
        if (code as c_int) < 0 {
            set_error(format_args!("{name}: {st}"));
            return code as c_int;
        }
        // SAFETY: valid for nu / nuf writes (contract); copy handles overlap with d, y.
        unsafe {
            std::ptr::copy(c.u.as_ptr(), u, nu);
            std::ptr::copy(c.uf.as_ptr(), uf, nuf);
        }
        if code != DssNnStatus::DSS_NN_OK {
            set_error(format_args!("{name}: {st}"));
        }
        code as c_int
    })
}

/// Back to the state after construction (controller state, observer, NN weights and
/// filters zero; an exported `W0` is not restored). Allocates for `lqr-nn-composite`: call
/// it between runs, not in the real-time loop. Returns 0, or
/// `DSS_NN_ERR_NULL_CONTROLLER` for NULL.
///
/// # Safety
/// `c` is NULL or a live controller, used by no other thread during the call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_reset(c: *mut DssNnController) -> c_int {
    const NAME: &str = "dss_nn_controller_reset";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: contract.
        match unsafe { c.as_mut() } {
            None => {
                set_error(format_args!("{NAME}: controller is NULL"));
                DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as c_int
            }
            Some(c) => {
                c.inner.reset();
                c.u.fill(0.0);
                c.uf.fill(0.0);
                DssNnStatus::DSS_NN_OK as c_int
            }
        }
    })
}

/// A count of a controller (0 for NULL).
///
/// # Safety
/// `c` is NULL or a live controller.
unsafe fn count(c: *const DssNnController, f: impl Fn(&DssController) -> usize) -> usize {
    // SAFETY: contract.
    unsafe { c.as_ref() }.map_or(0, |c| f(&c.inner))
}

/// Number of excitation channels `nd` (length of `d`); 0 for NULL.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_excitations(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_excitation) }
}

/// Length of the target state [`dss_nn_controller_step_target`] reads: `2 ny` for
/// `lqr-nn-inverse`, else 0 (also for NULL).
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_target(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_target) }
}

/// Number of DSS error channels `ny` (length of `y`); 0 for NULL.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_outputs(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_error) }
}

/// Number of control channels `nu` (length of `u` and of `uf`); 0 for NULL.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_inputs(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_control) }
}

/// The sample period the controller was designed for, s (NaN for NULL). Step it at exactly
/// this period.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_sample_time(c: *const DssNnController) -> f64 {
    // SAFETY: contract.
    unsafe { c.as_ref() }.map_or(f64::NAN, |c| c.inner.ts())
}

/// Frees a controller; NULL is a no-op. Using or freeing it again afterwards is the
/// caller's bug (undefined behaviour).
///
/// # Safety
/// `c` is NULL or a live controller of this library, not used by another thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_free(c: *mut DssNnController) {
    guard("dss_nn_controller_free", (), || {
        if !c.is_null() {
            // SAFETY: made by Box::into_raw in this library and live (contract).
            drop(unsafe { Box::from_raw(c) });
        }
    })
}

/// The message of the last failed call on this thread ("" before any failure), UTF-8,
/// NUL-terminated, at most 2047 bytes (longer messages are cut). The pointer stays valid
/// for the thread's lifetime; the text is replaced by the next failing call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn dss_nn_last_error() -> *const c_char {
    LAST_ERROR.with(|b| b.as_ptr().cast::<c_char>())
}

/// The library version, e.g. "0.1.0" (static string).
#[unsafe(no_mangle)]
pub extern "C" fn dss_nn_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

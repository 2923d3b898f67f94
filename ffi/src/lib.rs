//! C ABI of dss-nn: the computational side of a DSS or RTHS test on a real-time target.
//!
//! - Controllers ([`DssNnController`], `dss_nn_controller_*`): the DSS controller (the
//!   discretized LQR/Kalman controller (39) with the NN compensator of law (18), (32), the
//!   composite law or the adaptive inverse compensator) or the vRTHS benchmark's `pi-lead`
//!   baseline, built from a scenario file or loaded from an export written by
//!   `dss-nn design --export DIR`, stepped once per sample.
//! - The numerical substructure of a component plant ([`DssNnSubstructure`],
//!   `dss_nn_substructure_*`): its integration step (RK4 or ZOH, as the simulation steps it),
//!   the force delay and the reference structure, loaded from an export.
//! - The simulated physical side ([`DssNnTruth`], `dss_nn_truth_*`): the scenario's truth
//!   model with its seeded sensors and its excitation, for testing the loop off-target (on a
//!   rig, the transfer system and the sensors are real).
//!
//! The header `ffi/include/dss_nn.h` is generated from these files by cbindgen
//! (`ffi/cbindgen.toml`); `tests/header.rs` fails when the committed header and these
//! signatures disagree. Every function catches panics (none is expected) and reports them as
//! [`DssNnStatus::DSS_NN_ERR_INTERNAL`] or `NULL`; nothing unwinds into the host.
//!
//! The step functions check the pointers and lengths, form slices of the inputs, step into
//! preallocated buffers and copy them out, so they allocate nothing and the outputs may
//! alias the inputs. Error messages are written into a fixed thread-local buffer (no
//! allocation on a step's error path either).

use std::cell::RefCell;
use std::ffi::{CStr, c_char};
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};

mod controller;
mod substructure;
mod truth;

pub use controller::*;
pub use substructure::*;
pub use truth::*;

/// Return codes of the step, reset and advance functions: 0 success, positive: the object's
/// own status (the state is kept consistent unless stated), negative: an argument error
/// (nothing was done, the outputs are untouched).
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DssNnStatus {
    /// Done: the object advanced to the next sample.
    DSS_NN_OK = 0,
    /// An input entry is NaN or infinite: nothing advanced; a controller's `u`, `uf` hold
    /// the last good output (0 before the first good step), a substructure's outputs are
    /// untouched.
    DSS_NN_NON_FINITE_INPUT = 1,
    /// The NN update was rejected (weights non-finite or beyond the weight bound, output
    /// overflow): `u = -K x̂ + u_f` from the last good weights, which are kept; the linear
    /// controller advanced.
    DSS_NN_NN_DIVERGED = 2,
    /// `u` would be non-finite: the last good `u`, `uf` are output, the linear controller
    /// did not advance.
    DSS_NN_NON_FINITE_CONTROL = 3,
    /// A controller: the next controller or observer state would be non-finite, `u[k]` is
    /// output, the state stays at sample `k`. A substructure: the outputs of `t_k` are
    /// written, the state of `t_{k+1}` is not finite (reset it).
    DSS_NN_NON_FINITE_STATE = 4,
    /// The simulated physical substructure failed (a limit exceeded, a non-finite state):
    /// the test stops there.
    DSS_NN_TRUTH_FAILED = 5,
    /// The object pointer (controller, substructure, truth) is NULL.
    DSS_NN_ERR_NULL_CONTROLLER = -1,
    /// A data pointer is NULL.
    DSS_NN_ERR_NULL_POINTER = -2,
    /// A length does not match the object (`nd`, `ny`, `nu`, `nuf`, ...).
    DSS_NN_ERR_LENGTH = -3,
    /// An internal error (a caught panic: a bug of dss-nn); the object should be freed.
    DSS_NN_ERR_INTERNAL = -4,
    /// The controller is stepped by another function: a DSS controller by
    /// `dss_nn_controller_step` (or `_step_target`), `pi-lead` by
    /// `dss_nn_controller_step_tracking`.
    DSS_NN_ERR_WRONG_STEP = -5,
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

pub(crate) fn set_error(args: std::fmt::Arguments<'_>) {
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
pub(crate) fn guard<T>(name: &str, on_panic: T, f: impl FnOnce() -> T) -> T {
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
pub(crate) unsafe fn str_arg(name: &str, what: &str, p: *const c_char) -> Option<String> {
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

/// Checks that no pointer of `ptrs` (`(name, is NULL)`) is NULL.
pub(crate) fn non_null(name: &str, ptrs: &[(&str, bool)]) -> Result<(), DssNnStatus> {
    for (what, null) in ptrs {
        if *null {
            set_error(format_args!("{name}: {what} is NULL"));
            return Err(DssNnStatus::DSS_NN_ERR_NULL_POINTER);
        }
    }
    Ok(())
}

/// Checks the lengths `(name, got, expected)` against those of the `owner` (`controller`,
/// `substructure`, `truth`).
pub(crate) fn lengths(
    name: &str,
    owner: &str,
    lens: &[(&str, usize, usize)],
) -> Result<(), DssNnStatus> {
    for (what, got, expected) in lens {
        if got != expected {
            set_error(format_args!(
                "{name}: {what} = {got}, the {owner} has {expected}"
            ));
            return Err(DssNnStatus::DSS_NN_ERR_LENGTH);
        }
    }
    Ok(())
}

/// A slice of `n` values at `p` (empty for `n = 0`, whatever `p`).
///
/// # Safety
/// `p` is valid for `n` reads when `n > 0`.
pub(crate) unsafe fn input<'a>(p: *const f64, n: usize) -> &'a [f64] {
    if n == 0 {
        &[]
    } else {
        // SAFETY: non-NULL (checked by the caller) and valid for n reads (contract).
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// Copies `src` to `dst` (nothing for an empty `src`; `dst` may overlap the inputs).
///
/// # Safety
/// `dst` is valid for `src.len()` writes when `src` is not empty.
pub(crate) unsafe fn output(src: &[f64], dst: *mut f64) {
    if !src.is_empty() {
        // SAFETY: contract.
        unsafe { std::ptr::copy(src.as_ptr(), dst, src.len()) };
    }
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

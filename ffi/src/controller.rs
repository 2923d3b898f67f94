//! The controllers of the C API: a DSS controller or the `pi-lead` baseline.

use std::ffi::{CString, c_char, c_int};
use std::path::Path;

use dss_nn::controller::{ControllerKind, DssController, Fault, PiLead, StepStatus};
use dss_nn::export::{ExportedController, load_controller, not_exportable};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

use crate::{DssNnStatus, guard, input, lengths, non_null, output, set_error, str_arg};
#[cfg(doc)]
use crate::{dss_nn_last_error, dss_nn_substructure_step};

/// The controller inside a [`DssNnController`] (itself boxed once at creation: the size of
/// the variants is immaterial).
#[allow(clippy::large_enum_variant)]
enum Inner {
    Dss(DssController),
    PiLead(PiLead),
}

/// A controller built by [`dss_nn_controller_new`] or [`dss_nn_controller_from_export`];
/// opaque to C.
pub struct DssNnController {
    inner: Inner,
    id: CString,
    u: Vec<f64>,
    uf: Vec<f64>,
}

/// The exportable kind `id` (the DSS controllers and `pi-lead`).
fn kind_arg(name: &str, id: &str) -> Option<ControllerKind> {
    match ControllerKind::from_id(id) {
        Some(k) if not_exportable(k).is_none() => Some(k),
        _ => {
            let ids: Vec<&str> = ControllerKind::ALL
                .iter()
                .filter(|k| not_exportable(**k).is_none())
                .map(|k| k.id())
                .collect();
            set_error(format_args!(
                "{name}: unknown controller id `{id}`, expected one of {}",
                ids.join(", ")
            ));
            None
        }
    }
}

fn boxed(inner: Inner) -> *mut DssNnController {
    let (id, nu) = match &inner {
        Inner::Dss(c) => (c.kind().id(), c.n_control()),
        Inner::PiLead(c) => (ControllerKind::PiLead.id(), c.n_channels()),
    };
    Box::into_raw(Box::new(DssNnController {
        inner,
        id: CString::new(id).expect("ids have no NUL"),
        u: vec![0.0; nu],
        uf: vec![0.0; nu],
    }))
}

/// Builds the design of the scenario file `scenario_path` (TOML) and the controller
/// `controller_id` (`lqr`, `lqr-nn-emod`, `lqr-nn-param-error`, `lqr-nn-composite`,
/// `lqr-nn-inverse`, `pi-lead`).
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
                let setup = Setup::new(&sc).map_err(|e| format!("{path}: designing: {e}"))?;
                if kind == ControllerKind::PiLead {
                    let (_, ny, _) = setup.closed_loop().channels();
                    return PiLead::new(&sc.pi_lead, ny, sc.sample_time)
                        .map(Inner::PiLead)
                        .map_err(|e| format!("{path}: {e}"));
                }
                setup
                    .controller(kind)
                    .map(Inner::Dss)
                    .map_err(|e| format!("{path}: {e}"))
            })
            .and_then(|c| {
                // the simulation-only source reads the simulated rig's state every sample
                if matches!(&c, Inner::Dss(c) if c.n_plant_state() > 0) {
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
        match load_controller(Path::new(&dir), &id) {
            Ok(ExportedController::Dss(c)) => boxed(Inner::Dss(c)),
            Ok(ExportedController::PiLead(c)) => boxed(Inner::PiLead(c)),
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

/// One sample of a DSS controller: reads `d[0..nd]` (excitation, in its unit: m of road
/// displacement on the QM rig, m/s² of ground acceleration on a component plant) and
/// `y[0..ny]` (DSS error `z1 - z2`, m), writes `u[0..nu]` (control `-K x̂ + u_f`: m of
/// actuator command) and `uf[0..nuf]` (the NN part `u_f`, 0 for `lqr`), and advances the
/// controller to the next sample. `nd`, `ny`, `nu` and `nuf` must equal
/// [`dss_nn_controller_n_excitations`], [`dss_nn_controller_n_outputs`] and
/// [`dss_nn_controller_n_inputs`] (twice). The outputs may alias the inputs or each other
/// (they are written after the inputs are read). `pi-lead` is refused with
/// `DSS_NN_ERR_WRONG_STEP` ([`dss_nn_controller_step_tracking`]).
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
/// computes the numerical substructure itself, so it has this state exactly: the first
/// `2 ny` values of [`dss_nn_substructure_step`]'s `target`.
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

/// The controller behind `c`, or the status of a NULL pointer.
///
/// # Safety
/// `c` is NULL or a live controller, exclusively ours during the call.
unsafe fn live<'a>(name: &str, c: *mut DssNnController) -> Result<&'a mut DssNnController, c_int> {
    // SAFETY: contract.
    unsafe { c.as_mut() }.ok_or_else(|| {
        set_error(format_args!("{name}: controller is NULL"));
        DssNnStatus::DSS_NN_ERR_NULL_CONTROLLER as c_int
    })
}

fn wrong_step(name: &str, c: &DssNnController, instead: &str) -> c_int {
    set_error(format_args!(
        "{name}: `{}` is stepped by {instead}",
        c.id.to_string_lossy()
    ));
    DssNnStatus::DSS_NN_ERR_WRONG_STEP as c_int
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
        // SAFETY: forwarded contract.
        let c = match unsafe { live(name, c) } {
            Ok(c) => c,
            Err(code) => return code,
        };
        if let Err(code) = non_null(
            name,
            &[
                ("d", d.is_null()),
                ("y", y.is_null()),
                ("u", u.is_null()),
                ("uf", uf.is_null()),
                ("target", target.is_null() && nt > 0),
            ],
        ) {
            return code as c_int;
        }
        let Inner::Dss(ctrl) = &mut c.inner else {
            return wrong_step(name, c, "dss_nn_controller_step_tracking");
        };
        if let Err(code) = lengths(
            name,
            "controller",
            &[
                ("nd", nd, ctrl.n_excitation()),
                ("ny", ny, ctrl.n_error()),
                ("nu", nu, ctrl.n_control()),
                ("nuf", nuf, ctrl.n_control()),
                ("nt", nt, ctrl.n_target()),
            ],
        ) {
            return code as c_int;
        }
        // SAFETY: non-NULL and valid for nd / ny / nt reads (contract); only read here.
        let (d, y, target) = unsafe { (input(d, nd), input(y, ny), input(target, nt)) };
        let st = ctrl.step_with_target(d, y, target, &mut c.u, &mut c.uf);
        let code = status_code(st);
        if (code as c_int) < 0 {
            set_error(format_args!("{name}: {st}"));
            return code as c_int;
        }
        // SAFETY: valid for nu / nuf writes (contract); copy handles overlap with d, y.
        unsafe {
            output(&c.u, u);
            output(&c.uf, uf);
        }
        if code != DssNnStatus::DSS_NN_OK {
            set_error(format_args!("{name}: {st}"));
        }
        code as c_int
    })
}

/// One sample of a tracking controller (`pi-lead`): reads `target[0..n]` (the numerical
/// substructure's interface displacements `z1`, m) and `measured[0..n]` (the measured
/// specimen displacements `z2`, m), writes the command `u[0..n]` (m) and advances the
/// controller to the next sample; `n` is [`dss_nn_controller_n_outputs`] (=
/// [`dss_nn_controller_n_inputs`]) and `nt`, `nm`, `nu` must equal it. The same arithmetic as
/// the simulation's `pi-lead` row: the results are bit-identical. A DSS controller is
/// refused with `DSS_NN_ERR_WRONG_STEP`. The output may alias the inputs.
///
/// Returns 0 ok; `DSS_NN_NON_FINITE_INPUT` or `DSS_NN_NON_FINITE_CONTROL` (nothing advanced,
/// `u` holds the last output); < 0 an argument error (nothing done, `u` untouched). Never
/// allocates, never panics.
///
/// # Safety
/// `c` is NULL or a live controller, used by no other thread during the call; each data
/// pointer is NULL or valid for its length.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn dss_nn_controller_step_tracking(
    c: *mut DssNnController,
    target: *const f64,
    nt: usize,
    measured: *const f64,
    nm: usize,
    u: *mut f64,
    nu: usize,
) -> c_int {
    const NAME: &str = "dss_nn_controller_step_tracking";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: forwarded contract.
        let c = match unsafe { live(NAME, c) } {
            Ok(c) => c,
            Err(code) => return code,
        };
        if let Err(code) = non_null(
            NAME,
            &[
                ("target", target.is_null()),
                ("measured", measured.is_null()),
                ("u", u.is_null()),
            ],
        ) {
            return code as c_int;
        }
        let Inner::PiLead(ctrl) = &mut c.inner else {
            return wrong_step(
                NAME,
                c,
                "dss_nn_controller_step or dss_nn_controller_step_target",
            );
        };
        let n = ctrl.n_channels();
        if let Err(code) = lengths(
            NAME,
            "controller",
            &[("nt", nt, n), ("nm", nm, n), ("nu", nu, n)],
        ) {
            return code as c_int;
        }
        // SAFETY: non-NULL and valid for n reads (contract).
        let (r, xm) = unsafe { (input(target, n), input(measured, n)) };
        let st = ctrl.step(r, xm, &mut c.u);
        let code = status_code(st);
        if (code as c_int) < 0 {
            set_error(format_args!("{NAME}: {st}"));
            return code as c_int;
        }
        // SAFETY: valid for n writes (contract).
        unsafe { output(&c.u, u) };
        if code != DssNnStatus::DSS_NN_OK {
            set_error(format_args!("{NAME}: {st}"));
        }
        code as c_int
    })
}

/// Back to the state after construction (controller state, observer, NN weights and
/// filters zero; an exported `W0` is not restored; `pi-lead`: every filter state zero).
/// Allocates for `lqr-nn-composite`: call it between runs, not in the real-time loop.
/// Returns 0, or `DSS_NN_ERR_NULL_CONTROLLER` for NULL.
///
/// # Safety
/// `c` is NULL or a live controller, used by no other thread during the call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_reset(c: *mut DssNnController) -> c_int {
    const NAME: &str = "dss_nn_controller_reset";
    guard(NAME, DssNnStatus::DSS_NN_ERR_INTERNAL as c_int, || {
        // SAFETY: contract.
        let c = match unsafe { live(NAME, c) } {
            Ok(c) => c,
            Err(code) => return code,
        };
        match &mut c.inner {
            Inner::Dss(d) => d.reset(),
            Inner::PiLead(p) => p.reset(),
        }
        c.u.fill(0.0);
        c.uf.fill(0.0);
        DssNnStatus::DSS_NN_OK as c_int
    })
}

/// A count of a controller (0 for NULL): `dss` for a DSS controller, `pi` for `pi-lead`.
///
/// # Safety
/// `c` is NULL or a live controller.
unsafe fn count(
    c: *const DssNnController,
    dss: impl Fn(&DssController) -> usize,
    pi: impl Fn(&PiLead) -> usize,
) -> usize {
    // SAFETY: contract.
    unsafe { c.as_ref() }.map_or(0, |c| match &c.inner {
        Inner::Dss(d) => dss(d),
        Inner::PiLead(p) => pi(p),
    })
}

/// Number of excitation channels `nd` (length of `d`); 0 for `pi-lead` (it reads no
/// excitation) and for NULL.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_excitations(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_excitation, |_| 0) }
}

/// Length of the target state [`dss_nn_controller_step_target`] reads: `2 ny` for
/// `lqr-nn-inverse`, else 0 (also for NULL).
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_target(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_target, |_| 0) }
}

/// Number of DSS error channels `ny` (length of `y`; for `pi-lead` the channels, the length
/// of its `target` and `measured`); 0 for NULL.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_outputs(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_error, PiLead::n_channels) }
}

/// Number of control channels `nu` (length of `u` and of `uf`); 0 for NULL.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_n_inputs(c: *const DssNnController) -> usize {
    // SAFETY: contract.
    unsafe { count(c, DssController::n_control, PiLead::n_channels) }
}

/// The sample period the controller was designed for, s (NaN for NULL). Step it at exactly
/// this period.
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_sample_time(c: *const DssNnController) -> f64 {
    // SAFETY: contract.
    unsafe { c.as_ref() }.map_or(f64::NAN, |c| match &c.inner {
        Inner::Dss(d) => d.ts(),
        Inner::PiLead(p) => p.ts(),
    })
}

/// The controller's id (`lqr`, ..., `pi-lead`), NUL-terminated, valid until the controller
/// is freed; "" for NULL. `pi-lead` is stepped by [`dss_nn_controller_step_tracking`], the
/// others by [`dss_nn_controller_step`] or [`dss_nn_controller_step_target`].
///
/// # Safety
/// `c` is NULL or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn dss_nn_controller_id(c: *const DssNnController) -> *const c_char {
    // SAFETY: contract.
    unsafe { c.as_ref() }.map_or(c"".as_ptr(), |c| c.id.as_ptr())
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

//! The per-sample DSS controller: the discretized 2-DOF controller (39), the optional NN
//! compensator (16) with law (18), (32) or the composite law, and for law (32) the source of
//! the closed-loop state of (12).
//!
//! - [`DssController`]: `x̂[k+1] = A x̂[k] + B_d d[k] + B_y y[k]`, `u[k] = -K x̂[k] + u_f[k]`
//!   (eq. (2) plus the compensation). Built from design parts (validated once), stepped
//!   without allocation; the simulation ([`crate::sim`]) and the fixed-rate loop of a rig
//!   ([`crate::realtime`]) step the same object, so both share one implementation.
//! - [`StepStatus`], [`Fault`]: what a step reports on bad data or divergence.
//! - [`ControllerKind`], [`StateEstimate`]: the names scenarios use; every kind is one unit,
//!   its file in `controller/kinds/` behind [`ControllerSpec`] (module docs there).
//! - [`NnSection`]: the `[nn]` section, the settings of the compensator kinds.
//! - [`ControllerParts`], [`CompensatorParts`]: the design parts as data, from which
//!   [`ControllerParts::build`] makes the controller without a design step (what an exported
//!   controller holds).
//! - [`PiLead`] ([`PiLeadConfig`]): the vRTHS benchmark's baseline, a PI controller on the
//!   tracking error with a phase lead on the target (Tustin), per channel; not a DSS design.
//! - [`Ats`] ([`AtsConfig`]): the adaptive time series compensator (Chae et al. 2013), an
//!   inverse model of the transfer system on the target's state whose coefficients are
//!   identified online by least squares; simulation only, not a DSS design.
//!
//! Sign conventions are those of [`crate::nn`]: `u_f` is *added* to the linear control and
//! enters the closed loop (12) as `-u_f`. `y = z1 - z2` (numerical minus physical output, m).
//! Time in seconds.

mod ats;
mod kinds;
mod nn_section;
mod parts;
mod pi_lead;
mod source;
mod state_estimate;
mod status;

pub use ats::{Ats, AtsConfig, TargetState, solve_window};
pub use kinds::{
    ControllerKind, ControllerSpec, DesignContext, LoopKind, PartsError, WorkDims, WorkItem,
};
pub use nn_section::NnSection;
pub use parts::{CompensatorParts, ControllerParts};
pub use pi_lead::{ConverterConfig, PiLead, PiLeadCoefficients, PiLeadConfig};
pub use source::{SourceParts, StateSource};
pub use state_estimate::StateEstimate;
pub use status::{ControllerError, Fault, StepStatus};

use nalgebra::{DMatrix, DVector};

use crate::design::DiscreteController;
use crate::lti::kernel::gemv_acc;
use crate::nn::{Compensator, Guard, NnStatus};

/// The DSS controller of one [`ControllerKind`], stepped once per sample.
///
/// Per sample `k` ([`step`](Self::step)), in this order:
/// 1. `u_lin = -K x̂[k]` (the output matrix of (39), strictly proper: no `d[k]`, `y[k]` term);
/// 2. with a compensator: `u_f[k] = W_kᵀ Φ(d[k..])` and the weight/filter update to `k + 1`
///    ([`NnCompensator::step`](crate::nn::NnCompensator::step)); law (32) is given `x[k]` from the state source: the observer
///    of (12) (`state_estimate = "observer"`, state `x̃[k]`), `[x_m[k]; x̂[k]]` with the design
///    model (36) driven by `[u; d]` (`"model-state"`), or `[x_p[k]; x̂[k]]` with the plant
///    state supplied by the simulation (`"true-state"`, [`step_with_plant_state`](Self::step_with_plant_state));
/// 3. `u[k] = u_lin + u_f[k]`;
/// 4. `x̂[k+1] = A x̂[k] + B_d d[k] + B_y y[k]`, then the state source:
///    observer `x̃[k+1] = A_o x̃[k] + B_o [d[k]; -u_f[k]; y[k]]`, or design model
///    `x_m[k+1] = A_m x_m[k] + B_m [u[k]; d[k]]` (nothing for `true-state`).
///
/// The matrices are the ZOH discretizations of the design ([`crate::sim::Setup`]
/// builds every part from a scenario). Everything is preallocated at
/// construction: `step` does not allocate, lock, or do I/O, and is deterministic (the same
/// inputs give bit-identical outputs). The state source is only stepped for law (32), the
/// only consumer of `x`.
#[derive(Debug, Clone)]
pub struct DssController {
    kind: ControllerKind,
    ts: f64,
    nd: usize,
    ny: usize,
    nu: usize,
    // (39)
    a: DMatrix<f64>,
    b_d: DMatrix<f64>,
    b_y: DMatrix<f64>,
    c: DMatrix<f64>,
    nn: Option<Compensator>,
    source: Option<StateSource>,
    guard: Option<Guard>,
    /// Length of the target state the compensator reads (0: none).
    n_target: usize,
    // state
    xh: DVector<f64>,
    u_last: DVector<f64>,
    uf_last: DVector<f64>,
    steps: u64,
    // scratch
    xh_next: DVector<f64>,
    u: DVector<f64>,
    uf: DVector<f64>,
    x_est: DVector<f64>,
    y_buf: Vec<f64>,
    uf_raw: DVector<f64>,
}

impl DssController {
    /// Builds the controller `kind` from its design parts: the discretized controller (39),
    /// the NN compensator (none for `lqr`) and, when the compensator needs the closed-loop
    /// state (law (32)), its [`StateSource`]. Everything the step needs is checked here,
    /// once; [`step`](Self::step) cannot fail on a consistent controller.
    ///
    /// # Errors
    /// [`ControllerError::Parts`] when the parts do not fit `kind` or each other (a
    /// compensator for `lqr` or none for an NN kind, a missing or superfluous state source,
    /// channel counts of the state source that do not match the controller).
    pub fn new(
        kind: ControllerKind,
        linear: &DiscreteController,
        nn: Option<Compensator>,
        source: Option<StateSource>,
    ) -> Result<Self, ControllerError> {
        let parts = |problem: String| ControllerError::Parts {
            kind: kind.id(),
            problem,
        };
        let (nc, nd, ny, nu) = (
            linear.a.nrows(),
            linear.b_d.ncols(),
            linear.b_y.ncols(),
            linear.c.nrows(),
        );
        if !kind.is_dss() {
            return Err(parts(
                "not an LQR/Kalman 2-DOF controller (pi-lead and ideal are rows of a run)".into(),
            ));
        }
        match (kind.spec().compensated(), &nn) {
            (false, Some(_)) => {
                return Err(parts(format!("`{}` takes no NN compensator", kind.id())));
            }
            (true, None) => return Err(parts("an NN controller needs its compensator".into())),
            (false, None) | (true, Some(_)) => {}
        }
        let needs_state = nn.as_ref().is_some_and(|n| n.needs_state());
        // Length of x for law (32): the observer estimates all of (12); the design model
        // gives the plant part, the controller state x̂ the rest.
        let mut n_x = 0;
        match (&source, needs_state) {
            (None, true) => return Err(parts("law (32) needs a state source".into())),
            (Some(_), false) => {
                return Err(parts(
                    "a state source is only used by law (32) (its compensator needs no state)"
                        .into(),
                ));
            }
            (None, false) => {}
            (Some(src), true) => {
                let inputs = match src.estimate {
                    StateEstimate::Observer => nd + nu + ny,
                    StateEstimate::ModelState => nu + nd,
                    StateEstimate::TrueState => 0,
                };
                if src.block.n_inputs() != inputs {
                    return Err(parts(format!(
                        "the {:?} state source has {} inputs, expected {inputs}",
                        src.estimate,
                        src.block.n_inputs()
                    )));
                }
                n_x = match src.estimate {
                    StateEstimate::Observer => src.block.n_states(),
                    StateEstimate::ModelState => src.block.n_states() + nc,
                    StateEstimate::TrueState => src.plant.len() + nc,
                };
            }
        }
        let n_target = nn.as_ref().map_or(0, Compensator::n_target);
        Ok(Self {
            kind,
            ts: linear.ts,
            nd,
            ny,
            nu,
            a: linear.a.clone(),
            b_d: linear.b_d.clone(),
            b_y: linear.b_y.clone(),
            c: linear.c.clone(),
            nn,
            source,
            guard: None,
            n_target,
            xh: DVector::zeros(nc),
            u_last: DVector::zeros(nu),
            uf_last: DVector::zeros(nu),
            steps: 0,
            xh_next: DVector::zeros(nc),
            u: DVector::zeros(nu),
            uf: DVector::zeros(nu),
            x_est: DVector::zeros(n_x),
            y_buf: vec![0.0; ny],
            uf_raw: DVector::zeros(nu),
        })
    }

    /// The controller behind the guard `guard` ([`crate::nn::Guard`]: bounded `u_f`, dead
    /// zone, excitation test, supervisor fading `u_f` out when adaptation hurts).
    ///
    /// # Errors
    /// [`ControllerError::Parts`] for a controller without compensator or a guard whose
    /// channel counts differ from the controller's.
    pub fn with_guard(mut self, guard: Guard) -> Result<Self, ControllerError> {
        let parts = |problem: String| ControllerError::Parts {
            kind: self.kind.id(),
            problem,
        };
        if self.nn.is_none() {
            return Err(parts("a guard needs an adaptive compensator".into()));
        }
        let (_, bd, c) = &guard.parts().filter;
        if bd.ncols() != self.nu || c.nrows() != self.ny {
            return Err(parts(format!(
                "the guard's G_yu is {}x{}, the controller has {} outputs and {} controls",
                c.nrows(),
                bd.ncols(),
                self.ny,
                self.nu
            )));
        }
        self.guard = Some(guard);
        Ok(self)
    }

    /// One sample: writes `u[k] = -K x̂[k] + u_f[k]` into `u` and `u_f[k]` into `uf` (0 for
    /// `lqr`) and advances to `k + 1` (see the type docs for the order and
    /// [`StepStatus`] for what happens on bad data).
    ///
    /// `d`: excitation (`nd`, m); `y = z1 - z2`: DSS error (`ny`, m); `u`, `uf`: outputs
    /// (`nu`).
    ///
    /// A controller with the `true-state` source needs the plant state every sample: it
    /// answers [`StepStatus::LengthMismatch`] for `x_p` here (use
    /// [`step_with_plant_state`](Self::step_with_plant_state)).
    pub fn step(&mut self, d: &[f64], y: &[f64], u: &mut [f64], uf: &mut [f64]) -> StepStatus {
        self.step_with_plant_state(d, y, &[], u, uf)
    }

    /// [`step`](Self::step) with the plant part `x_p[k]` of (12) (the state of the design
    /// model (36) at sample `k`) for the `true-state` source of law (32); `x_p` must be
    /// empty for every other controller ([`n_plant_state`](Self::n_plant_state) entries).
    pub fn step_with_plant_state(
        &mut self,
        d: &[f64],
        y: &[f64],
        x_p: &[f64],
        u: &mut [f64],
        uf: &mut [f64],
    ) -> StepStatus {
        self.step_with_inputs(d, y, x_p, &[], u, uf)
    }

    /// [`step`](Self::step) with the target state `target[k]`: the numerical substructure's
    /// interface displacements, then velocities, at sample `k` (`2 ny` entries, m and m/s),
    /// which the adaptive inverse compensator (`lqr-nn-inverse`) reads; `target` must be empty
    /// for every other controller ([`n_target`](Self::n_target) entries).
    pub fn step_with_target(
        &mut self,
        d: &[f64],
        y: &[f64],
        target: &[f64],
        u: &mut [f64],
        uf: &mut [f64],
    ) -> StepStatus {
        self.step_with_inputs(d, y, &[], target, u, uf)
    }

    /// [`step`](Self::step) with every named input: the plant state `x_p` of the `true-state`
    /// source ([`n_plant_state`](Self::n_plant_state) entries) and the target state
    /// ([`n_target`](Self::n_target) entries); each empty where the controller has no use
    /// for it.
    pub fn step_with_inputs(
        &mut self,
        d: &[f64],
        y: &[f64],
        x_p: &[f64],
        target: &[f64],
        u: &mut [f64],
        uf: &mut [f64],
    ) -> StepStatus {
        let n_plant = self.n_plant_state();
        for (what, got, expected) in [
            ("d", d.len(), self.nd),
            ("y", y.len(), self.ny),
            ("u", u.len(), self.nu),
            ("uf", uf.len(), self.nu),
            ("x_p", x_p.len(), n_plant),
            ("target", target.len(), self.n_target),
        ] {
            if got != expected {
                return StepStatus::LengthMismatch {
                    what,
                    expected,
                    got,
                };
            }
        }
        for (signal, values) in [("d", d), ("y", y), ("x_p", x_p), ("target", target)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                self.hold(u, uf);
                return StepStatus::NonFiniteInput { signal, index };
            }
        }
        if let Some(src) = self.source.as_mut() {
            src.plant.as_mut_slice().copy_from_slice(x_p);
        }
        self.step_checked(d, y, target, u, uf)
    }

    /// [`step`](Self::step) from the measured outputs: `y = z1 - z2` (`z1` numerical,
    /// `z2` physical substructure, `ny` each).
    pub fn step_measured(
        &mut self,
        d: &[f64],
        z1: &[f64],
        z2: &[f64],
        u: &mut [f64],
        uf: &mut [f64],
    ) -> StepStatus {
        self.step_measured_with_target(d, z1, z2, &[], u, uf)
    }

    /// [`step_measured`](Self::step_measured) with the target state (see
    /// [`step_with_target`](Self::step_with_target)).
    pub fn step_measured_with_target(
        &mut self,
        d: &[f64],
        z1: &[f64],
        z2: &[f64],
        target: &[f64],
        u: &mut [f64],
        uf: &mut [f64],
    ) -> StepStatus {
        for (what, got) in [("z1", z1.len()), ("z2", z2.len())] {
            if got != self.ny {
                return StepStatus::LengthMismatch {
                    what,
                    expected: self.ny,
                    got,
                };
            }
        }
        for (signal, values) in [("z1", z1), ("z2", z2)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                if u.len() == self.nu && uf.len() == self.nu {
                    self.hold(u, uf);
                }
                return StepStatus::NonFiniteInput { signal, index };
            }
        }
        let mut y = std::mem::take(&mut self.y_buf);
        for ((yi, a), b) in y.iter_mut().zip(z1).zip(z2) {
            *yi = a - b;
        }
        let st = self.step_with_inputs(d, &y, &[], target, u, uf);
        self.y_buf = y;
        st
    }

    fn hold(&self, u: &mut [f64], uf: &mut [f64]) {
        u.copy_from_slice(self.u_last.as_slice());
        uf.copy_from_slice(self.uf_last.as_slice());
    }

    /// The step proper; lengths checked, `d`, `y` finite.
    ///
    /// The products run over the column-major slices ([`gemv_acc`]) in the same order as
    /// nalgebra's `gemv` (term by term, column by column), so the results are bit-identical to it.
    fn step_checked(
        &mut self,
        d: &[f64],
        y: &[f64],
        target: &[f64],
        u: &mut [f64],
        uf: &mut [f64],
    ) -> StepStatus {
        // 1. u = -K x̂[k]
        let u_s = self.u.as_mut_slice();
        u_s.fill(0.0);
        gemv_acc(u_s, &[(1.0, self.c.as_slice(), self.xh.as_slice())]);
        // 2. u_f[k] and the NN update
        self.uf.fill(0.0);
        let mut fault = None;
        if let Some(nn) = self.nn.as_mut() {
            if let Some(src) = &self.source {
                match src.estimate {
                    StateEstimate::Observer => self.x_est.copy_from(src.block.state()),
                    StateEstimate::ModelState | StateEstimate::TrueState => {
                        let xs = src.state().as_slice();
                        let np = xs.len();
                        let xe = self.x_est.as_mut_slice();
                        xe[..np].copy_from_slice(xs);
                        xe[np..].copy_from_slice(self.xh.as_slice());
                    }
                }
            }
            // behind a guard the law learns from its prediction of the error with its
            // whole output applied, and only when the guard lets it
            let guarded = self.guard.is_some();
            let y_law = match self.guard.as_mut() {
                Some(g) => {
                    nn.set_learning(g.before(d, y));
                    g.y_law()
                }
                None => y,
            };
            let out = if guarded {
                self.uf_raw.as_mut_slice()
            } else {
                self.uf.as_mut_slice()
            };
            let status = nn.step_with_target(d, y_law, self.x_est.as_slice(), target, out);
            if let Some(g) = self.guard.as_mut() {
                g.after(self.uf_raw.as_slice(), self.uf.as_mut_slice());
            }
            match status {
                NnStatus::Ok => {}
                NnStatus::Diverged { reason } => fault = Some(Fault::Nn(reason)),
                // Lengths are consistent by construction; keep the state if not.
                NnStatus::LengthMismatch { .. } => {
                    self.hold(u, uf);
                    return StepStatus::Diverged {
                        fault: Fault::NonFiniteControl,
                    };
                }
            }
        }
        // 3. u[k] = u_lin + u_f[k]
        let mut u_finite = true;
        for (ui, &fi) in self.u.as_mut_slice().iter_mut().zip(self.uf.as_slice()) {
            *ui += fi;
            u_finite &= ui.is_finite();
        }
        if !u_finite {
            self.hold(u, uf);
            return StepStatus::Diverged {
                fault: Fault::NonFiniteControl,
            };
        }
        u.copy_from_slice(self.u.as_slice());
        uf.copy_from_slice(self.uf.as_slice());
        // 4. advance (39) and the state source, committing only finite states
        let xn = self.xh_next.as_mut_slice();
        xn.fill(0.0);
        gemv_acc(
            xn,
            &[
                (1.0, self.a.as_slice(), self.xh.as_slice()),
                (1.0, self.b_d.as_slice(), d),
                (1.0, self.b_y.as_slice(), y),
            ],
        );
        let mut finite = xn.iter().all(|v| v.is_finite());
        if let Some(src) = self.source.as_mut() {
            let (nd, nu) = (self.nd, self.nu);
            let input = src.input.as_mut_slice();
            match src.estimate {
                StateEstimate::Observer => {
                    input[..nd].copy_from_slice(d);
                    for (v, &f) in input[nd..nd + nu].iter_mut().zip(self.uf.as_slice()) {
                        *v = -f;
                    }
                    input[nd + nu..].copy_from_slice(y);
                }
                StateEstimate::ModelState => {
                    input[..nu].copy_from_slice(self.u.as_slice());
                    input[nu..].copy_from_slice(d);
                }
                StateEstimate::TrueState => {}
            }
            finite &= src.block.stage(input);
            if finite {
                src.block.commit();
            }
        }
        if !finite {
            return StepStatus::Diverged {
                fault: Fault::NonFiniteState,
            };
        }
        std::mem::swap(&mut self.xh, &mut self.xh_next);
        self.u_last.copy_from(&self.u);
        self.uf_last.copy_from(&self.uf);
        self.steps += 1;
        match fault {
            None => StepStatus::Ok,
            Some(fault) => StepStatus::Diverged { fault },
        }
    }

    /// Back to the state after construction: `x̂ = 0`, state source 0, NN reset (`W = 0`,
    /// zero taps and filters), last output 0. Between runs, not per sample: the composite
    /// law rebuilds its state, which allocates.
    pub fn reset(&mut self) {
        self.xh.fill(0.0);
        if let Some(src) = self.source.as_mut() {
            src.block.reset();
            src.plant.fill(0.0);
        }
        if let Some(nn) = self.nn.as_mut() {
            nn.reset();
        }
        if let Some(g) = self.guard.as_mut() {
            g.reset();
        }
        self.uf_raw.fill(0.0);
        self.u_last.fill(0.0);
        self.uf_last.fill(0.0);
        self.steps = 0;
    }

    /// The controller kind.
    pub fn kind(&self) -> ControllerKind {
        self.kind
    }
    /// Sample period (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Number of excitation channels `nd`.
    pub fn n_excitation(&self) -> usize {
        self.nd
    }
    /// Number of DSS error channels `ny`.
    pub fn n_error(&self) -> usize {
        self.ny
    }
    /// Number of control channels `nu`.
    pub fn n_control(&self) -> usize {
        self.nu
    }
    /// Number of committed steps since construction or [`reset`](Self::reset).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The controller state `x̂[k]` of (39).
    pub fn controller_state(&self) -> &DVector<f64> {
        &self.xh
    }
    /// The state-source state (observer `x̃[k]` of (12), design-model state, or the last
    /// supplied plant state), law (32) only.
    pub fn source_state(&self) -> Option<&DVector<f64>> {
        self.source.as_ref().map(|s| s.state())
    }
    /// Length of the plant state `x_p` that [`step_with_plant_state`](Self::step_with_plant_state)
    /// needs: the states of (36) for the `true-state` source of law (32), else 0.
    pub fn n_plant_state(&self) -> usize {
        self.source.as_ref().map_or(0, |s| s.plant.len())
    }
    /// Length of the target state [`step_with_target`](Self::step_with_target) needs: `2 ny`
    /// for the adaptive inverse compensator, else 0.
    pub fn n_target(&self) -> usize {
        self.n_target
    }
    /// The guard's fade factor of the last step (0..1; 1 without a guard).
    pub fn uf_active(&self) -> f64 {
        self.guard.as_ref().map_or(1.0, Guard::fade)
    }
    /// The guard's fallbacks so far (entries into "adaptation hurts"): 0 for an unguarded
    /// adaptive controller, `None` without a compensator.
    pub fn fallbacks(&self) -> Option<u64> {
        self.nn
            .as_ref()
            .map(|_| self.guard.as_ref().map_or(0, Guard::fallbacks))
    }
    /// The guard, if any.
    pub fn guard(&self) -> Option<&Guard> {
        self.guard.as_ref()
    }
    /// The state `x[k]` law (32) was given in the last step (in (12)'s coordinates; empty
    /// for the other controllers).
    pub fn law_state(&self) -> &DVector<f64> {
        &self.x_est
    }
    /// The last good `u` (zero before the first step).
    pub fn last_u(&self) -> &DVector<f64> {
        &self.u_last
    }
    /// The last good `u_f` (zero before the first step and for `lqr`).
    pub fn last_uf(&self) -> &DVector<f64> {
        &self.uf_last
    }
    /// The NN compensator (weights, filters, monitors), if any.
    pub fn nn(&self) -> Option<&Compensator> {
        self.nn.as_ref()
    }
    /// The compensator's learned parameters now, `vec(W)` column by column
    /// ([`Compensator::parameters`]; `u_f[k]` of the next step is made with them); empty
    /// without a compensator. Borrowed: reading them allocates nothing.
    pub fn parameters(&self) -> &[f64] {
        self.nn.as_ref().map_or(&[], Compensator::parameters)
    }
    /// NN weights `W` (`N x nu`) of the paper's laws (18)/(32); `None` for `lqr` and for the
    /// composite law (use `nn()` and [`CompositeCompensator::weight_vector`](crate::nn::CompositeCompensator::weight_vector)).
    pub fn weights(&self) -> Option<&DMatrix<f64>> {
        self.nn
            .as_ref()
            .and_then(|n| n.paper())
            .map(|n| n.weights())
    }
    /// Filtered regressor matrix `L` of (28a), law (32) only.
    pub fn l_matrix(&self) -> Option<&DMatrix<f64>> {
        self.nn
            .as_ref()
            .and_then(|n| n.paper())
            .and_then(|n| n.l_matrix())
    }
}

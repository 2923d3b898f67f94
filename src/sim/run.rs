//! The sampled-data DSS test loop (Sec. IV-B), one controller at a time.
//!
//! Each sample `k` (period `ts`, `t_k = k ts`, `k = 0..=N`):
//! 1. the physical substructure (truth) is measured: `z2 = [y31, y32]` (LVDTs) and the
//!    interface forces `f` (load cells), with sensor noise;
//! 2. the numerical substructure output `z1[k] = C_n x_n[k]` is read;
//! 3. the DSS error `y[k] = z1[k] - z2[k]` (measured) and the control
//!    `u[k] = -K x̂[k] + u_f[k]` are formed (`u_f` from the NN compensator, 0 for `lqr`);
//! 4. controller and observer advance one sample ([`DssController::step`] does 3 and 4, the
//!    same code a real-time loop runs), the numerical substructure (driven by `d[k]` and the
//!    measured `f[k]`, held) too; the truth is integrated over `[t_k, t_k+1]` with `u[k]`
//!    held (zero-order hold).
//!
//! The loop does no I/O: it fills a [`Trace`] that writers and metrics read afterwards.

use nalgebra::DVector;

use crate::realtime::{DssController, Fault, StepStatus};
use crate::scenario::{ControllerKind, PlantKind};
use crate::signal::Excitation;
use crate::truth::PhysicalSubstructure;

use super::setup::Setup;

/// The recorded signals of one run, one vector per column, `len() = N + 1` samples (fewer
/// when the run stopped early).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Sample times `t_k = k ts` (s).
    pub t: Vec<f64>,
    /// Excitation `d[k]` per channel (m).
    pub d: Vec<Vec<f64>>,
    /// Numerical-substructure outputs `z1[k]` (m).
    pub z1: Vec<Vec<f64>>,
    /// Measured physical-substructure outputs `z2[k]` (m).
    pub z2: Vec<Vec<f64>>,
    /// DSS error `y[k] = z1[k] - z2[k]` (m).
    pub y: Vec<Vec<f64>>,
    /// Applied control `u[k]` (actuator demand).
    pub u: Vec<Vec<f64>>,
    /// NN compensation `u_f[k]` (0 without a compensator).
    pub uf: Vec<Vec<f64>>,
}

impl Trace {
    fn with_channels(nd: usize, ny: usize, nu: usize, cap: usize) -> Self {
        let cols = |n: usize| (0..n).map(|_| Vec::with_capacity(cap)).collect::<Vec<_>>();
        Self {
            t: Vec::with_capacity(cap),
            d: cols(nd),
            z1: cols(ny),
            z2: cols(ny),
            y: cols(ny),
            u: cols(nu),
            uf: cols(nu),
        }
    }
    /// Number of samples recorded.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// All samples ran.
    Completed,
    /// Stopped early at time `t` (s): diverging NN weights, non-finite values, or a truth
    /// model that blew up.
    Diverged {
        /// Time of the last sample.
        t: f64,
        /// Why.
        reason: String,
    },
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunStatus::Completed => write!(f, "ok"),
            RunStatus::Diverged { t, reason } => write!(f, "diverged at t = {t:.4} s: {reason}"),
        }
    }
}

/// What the NN compensator looked like during the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NnSummary {
    /// Final ‖W‖_F.
    pub final_weight_norm: f64,
    /// Largest ‖W‖_F seen.
    pub max_weight_norm: f64,
    /// Largest |u_f| entry seen.
    pub max_abs_uf: f64,
    /// Smallest eigenvalue of L(t) at the end (law (32) PE monitor), if the law has one.
    pub min_eig_l: Option<f64>,
}

/// The result of one controller run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The controller.
    pub controller: ControllerKind,
    /// How it ended.
    pub status: RunStatus,
    /// The recorded signals.
    pub trace: Trace,
    /// NN monitors (None for `lqr`).
    pub nn: Option<NnSummary>,
}

/// Errors that prevent a run from starting at all.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The truth model could not be built.
    #[error("truth model: {0}")]
    Truth(String),
    /// The signal could not be built.
    #[error("signal: {0}")]
    Signal(String),
    /// The NN compensator could not be built.
    #[error("NN compensator: {0}")]
    Nn(String),
    /// Channel counts of the parts do not fit.
    #[error("channel counts do not fit: {0}")]
    Channels(String),
    /// The observer asked to stop (e.g. Ctrl-C) at time `t`.
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Simulated time reached (s).
        t: f64,
    },
}

/// Observes a run without taking part in it (progress bars, logging, interruption).
pub trait RunObserver {
    /// Called every `<dyn RunObserver>::EVERY` samples and at the end with the samples done and
    /// the total.
    fn progress(&mut self, _done: usize, _total: usize) {}
    /// Polled every `EVERY` samples; `true` stops the run with [`RunError::Interrupted`]
    /// (nothing of an interrupted run is returned, so nothing half-done can be written).
    fn should_stop(&self) -> bool {
        false
    }
}

impl dyn RunObserver {
    /// How often (in samples) [`RunObserver::progress`] is called.
    pub const EVERY: usize = 1000;
}

/// An observer that ignores everything.
pub struct Quiet;
impl RunObserver for Quiet {}

/// Runs `controller` on `setup` with the given truth and excitation.
///
/// The truth is reset first; the same `truth` and `signal` can serve several controllers.
pub fn run_controller(
    setup: &Setup,
    controller: ControllerKind,
    truth: &mut dyn PhysicalSubstructure,
    signal: &dyn Excitation,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, RunError> {
    let sc = &setup.scenario;
    let ts = sc.sample_time;
    let cl = &setup.closed_loop;
    let (nu, nd, ny) = (cl.b_u.ncols(), cl.b_d.ncols(), cl.c.nrows());
    if signal.n_channels() != nd {
        return Err(RunError::Channels(format!(
            "signal has {} channels, the plant has {nd} excitation inputs",
            signal.n_channels()
        )));
    }
    if truth.n_channels() != ny {
        return Err(RunError::Channels(format!(
            "truth has {} channels, the plant has {ny} outputs",
            truth.n_channels()
        )));
    }
    let n_samples = (signal.duration() / ts).round() as usize;
    truth.reset();

    let mut ctrl =
        DssController::new(setup, controller).map_err(|e| RunError::Nn(e.to_string()))?;
    let mut numerical = setup.numerical.clone();
    numerical.reset();

    let mut d = DVector::zeros(nd);
    let mut z1 = DVector::zeros(ny);
    let mut z2 = vec![0.0; ny];
    let mut f = vec![0.0; ny];
    let mut y = DVector::zeros(ny);
    let mut u = DVector::zeros(nu);
    let mut uf = DVector::zeros(nu);
    let mut num_in = DVector::zeros(numerical.n_inputs());
    let mut trace = Trace::with_channels(nd, ny, nu, n_samples + 1);
    let mut status = RunStatus::Completed;
    let mut summary = ctrl.nn().map(|_| NnSummary::default());

    for k in 0..=n_samples {
        if k % <dyn RunObserver>::EVERY == 0 {
            observer.progress(k, n_samples + 1);
            if observer.should_stop() {
                return Err(RunError::Interrupted { t: k as f64 * ts });
            }
        }
        let t = k as f64 * ts;
        signal.eval(t, d.as_mut_slice());
        truth.measure(&mut z2, &mut f);
        numerical.output(num_in.as_slice(), z1.as_mut_slice());
        for i in 0..ny {
            y[i] = z1[i] - z2[i];
        }
        // u[k] = -K x̂[k] + u_f[k]; the controller (and NN, observer) advance to k + 1.
        let st = ctrl.step(
            d.as_slice(),
            y.as_slice(),
            u.as_mut_slice(),
            uf.as_mut_slice(),
        );
        if let (Some(nn), Some(s)) = (ctrl.nn(), summary.as_mut()) {
            let w = nn.weight_norm();
            s.max_weight_norm = s.max_weight_norm.max(w);
            s.final_weight_norm = w;
            s.max_abs_uf = uf.iter().fold(s.max_abs_uf, |m, v| m.max(v.abs()));
        }
        let mut state_fault = false;
        match st {
            StepStatus::Ok => {}
            StepStatus::Diverged {
                fault: Fault::NonFiniteState,
            } => state_fault = true,
            StepStatus::Diverged {
                fault: Fault::Nn(reason),
            } => {
                status = RunStatus::Diverged {
                    t,
                    reason: format!("NN compensator: {reason}"),
                };
            }
            StepStatus::NonFiniteInput { .. }
            | StepStatus::Diverged {
                fault: Fault::NonFiniteControl,
            } => {
                status = RunStatus::Diverged {
                    t,
                    reason: format!("non-finite DSS error or control ({st})"),
                };
            }
            StepStatus::LengthMismatch { .. } => {
                return Err(RunError::Channels(format!("controller: {st}")));
            }
        }
        // Finite but beyond 1e100, the squares in the ISE overflow: a divergence like NaN.
        if status == RunStatus::Completed && !y.iter().chain(u.iter()).all(|v| v.abs() < 1e100) {
            status = RunStatus::Diverged {
                t,
                reason: "DSS error or control beyond 1e100".into(),
            };
        }
        if status != RunStatus::Completed {
            break;
        }
        trace.t.push(t);
        for i in 0..nd {
            trace.d[i].push(d[i]);
        }
        for i in 0..ny {
            trace.z1[i].push(z1[i]);
            trace.z2[i].push(z2[i]);
            trace.y[i].push(y[i]);
        }
        for i in 0..nu {
            trace.u[i].push(u[i]);
            trace.uf[i].push(uf[i]);
        }
        if k == n_samples {
            break;
        }

        // Advance the rig over [t_k, t_k+1] with inputs held.
        num_in.rows_mut(0, nd).copy_from(&d);
        match sc.plant {
            PlantKind::Qm => {
                for i in 0..ny {
                    num_in[nd + i] = f[i];
                }
            }
            PlantKind::Tf => num_in.rows_mut(nd, nu).copy_from(&u),
        }
        numerical.advance(num_in.as_slice());

        if let Err(e) = truth.advance(u.as_slice()) {
            status = RunStatus::Diverged {
                t: t + ts,
                reason: format!("truth model: {e}"),
            };
            break;
        }
        if state_fault || !numerical.is_finite() {
            status = RunStatus::Diverged {
                t: t + ts,
                reason: "non-finite controller or numerical-substructure state".into(),
            };
            break;
        }
    }
    observer.progress(trace.len(), n_samples + 1);
    if let (Some(nn), Some(s)) = (ctrl.nn(), summary.as_mut()) {
        s.min_eig_l = nn.monitor().min_eig_l;
    }
    Ok(RunResult {
        controller,
        status,
        trace,
        nn: summary,
    })
}

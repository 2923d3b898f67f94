//! The sampled-data DSS test loop (Sec. IV-B), one controller at a time.
//!
//! Each sample `k` (period `ts`, `t_k = k ts`, `k = 0..=N`):
//! 1. the physical substructure (truth) is measured: `z2 = [y31, y32]` (LVDTs) and the
//!    interface forces `f` (load cells), with sensor noise;
//! 2. the numerical substructure output `z1[k] = C_n x_n[k]` is read;
//! 3. the DSS error `y[k] = z1[k] - z2[k]` (measured) and the control
//!    `u[k] = -K x̂[k] + u_f[k]` are formed (`u_f` from the NN compensator, 0 for `lqr`);
//! 4. controller, numerical substructure (driven by `d[k]` and the measured `f[k]`, held) and
//!    observer advance one sample; the truth is integrated over `[t_k, t_k+1]` with `u[k]`
//!    held (zero-order hold).
//!
//! The loop does no I/O: it fills a [`Trace`] that writers and metrics read afterwards.

use nalgebra::DVector;

use crate::nn::{CompositeCompensator, LawConfig, NnCompensator, NnStatus, SigmoidBasis};
use crate::scenario::{ControllerKind, PlantKind, StateEstimate};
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
}

/// Observes a run without taking part in it (progress bars, logging).
pub trait RunObserver {
    /// Called every `EVERY` (1000) samples and at the end with the samples done and
    /// the total.
    fn progress(&mut self, _done: usize, _total: usize) {}
}

impl dyn RunObserver {
    /// How often (in samples) `progress` is called.
    pub const EVERY: usize = 1000;
}

/// An observer that ignores everything.
pub struct Quiet;
impl RunObserver for Quiet {}

/// The compensator of a run: one of the paper's laws or the composite law.
enum Compensator {
    Paper(Box<NnCompensator>),
    Composite(Box<CompositeCompensator>),
}

impl Compensator {
    fn step(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        match self {
            Self::Paper(c) => c.step(d, y, x, uf),
            Self::Composite(c) => c.step(d, y, x, uf),
        }
    }
    fn weight_norm(&self) -> f64 {
        match self {
            Self::Paper(c) => c.weights().norm(),
            Self::Composite(c) => c.weight_vector().norm(),
        }
    }
    fn monitor(&self) -> crate::nn::NnMonitor {
        match self {
            Self::Paper(c) => c.monitor(),
            Self::Composite(c) => c.monitor(),
        }
    }
}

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

    let mut nn = match controller {
        ControllerKind::Lqr => None,
        ControllerKind::LqrNnEmod | ControllerKind::LqrNnParamError => {
            let law = if controller == ControllerKind::LqrNnEmod {
                LawConfig::EMod(sc.nn.emod.clone())
            } else {
                LawConfig::ParamError(sc.nn.param_error.clone())
            };
            let basis =
                SigmoidBasis::new(&sc.nn.basis, nd).map_err(|e| RunError::Nn(e.to_string()))?;
            Some(Compensator::Paper(Box::new(
                NnCompensator::new(
                    &basis,
                    &law,
                    setup.f.f.clone(),
                    &cl.a,
                    &cl.b_u,
                    ts,
                    sc.nn.weight_bound,
                )
                .map_err(|e| RunError::Nn(e.to_string()))?,
            )))
        }
        ControllerKind::LqrNnComposite => Some(Compensator::Composite(Box::new(
            CompositeCompensator::new(
                &sc.nn.composite,
                nd,
                &cl.a,
                &cl.b_u,
                &cl.c,
                ts,
                sc.nn.weight_bound,
            )
            .map_err(|e| RunError::Nn(e.to_string()))?,
        ))),
    };

    let ctrl = &setup.controller;
    let mut numerical = setup.numerical.clone();
    numerical.reset();
    let mut state_observer = setup.observer.clone();
    state_observer.reset();
    let mut model = setup.design_model.clone();
    model.reset();
    let nc = ctrl.a.nrows();
    let n_plant = setup.closed_loop.n_plant;

    let mut xh = DVector::zeros(nc);
    let mut xh_next = DVector::zeros(nc);
    let mut d = DVector::zeros(nd);
    let mut z1 = DVector::zeros(ny);
    let mut z2 = vec![0.0; ny];
    let mut f = vec![0.0; ny];
    let mut y = DVector::zeros(ny);
    let mut u = DVector::zeros(nu);
    let mut uf = DVector::zeros(nu);
    let mut num_in = DVector::zeros(numerical.ninputs());
    let mut obs_in = DVector::zeros(nd + nu + ny);
    let mut model_in = DVector::zeros(nu + nd);
    let mut x_est = DVector::zeros(cl.nstates());
    let mut trace = Trace::with_channels(nd, ny, nu, n_samples + 1);
    let mut status = RunStatus::Completed;
    let mut summary = nn.as_ref().map(|_| NnSummary::default());

    for k in 0..=n_samples {
        if k % <dyn RunObserver>::EVERY == 0 {
            observer.progress(k, n_samples + 1);
        }
        let t = k as f64 * ts;
        signal.eval(t, d.as_mut_slice());
        truth.measure(&mut z2, &mut f);
        numerical.output(&num_in, &mut z1);
        for i in 0..ny {
            y[i] = z1[i] - z2[i];
        }
        // u = -K x̂ (+ u_f)
        u.gemv(1.0, &ctrl.c, &xh, 0.0);
        uf.fill(0.0);
        if let Some(nn) = nn.as_mut() {
            match sc.nn.state_estimate {
                StateEstimate::Observer => x_est.copy_from(state_observer.state()),
                StateEstimate::TrueState => {
                    x_est.rows_mut(0, n_plant).copy_from(model.state());
                    x_est.rows_mut(n_plant, nc).copy_from(&xh);
                }
            }
            let st = nn.step(
                d.as_slice(),
                y.as_slice(),
                x_est.as_slice(),
                uf.as_mut_slice(),
            );
            match st {
                NnStatus::Ok => {}
                NnStatus::Diverged { reason } => {
                    status = RunStatus::Diverged {
                        t,
                        reason: format!("NN compensator: {reason}"),
                    };
                }
                NnStatus::LengthMismatch {
                    what,
                    expected,
                    got,
                } => {
                    return Err(RunError::Channels(format!(
                        "NN compensator {what}: expected {expected}, got {got}"
                    )));
                }
            }
            if let Some(s) = summary.as_mut() {
                let w = nn.weight_norm();
                s.max_weight_norm = s.max_weight_norm.max(w);
                s.final_weight_norm = w;
                s.max_abs_uf = uf.iter().fold(s.max_abs_uf, |m, v| m.max(v.abs()));
            }
        }
        u += &uf;
        // Beyond 1e100 the squares in the ISE overflow: treat as divergence, like NaN.
        if status == RunStatus::Completed && !(y.iter().chain(u.iter()).all(|v| v.abs() < 1e100)) {
            status = RunStatus::Diverged {
                t,
                reason: "DSS error or control non-finite or beyond 1e100".into(),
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

        // Advance everything over [t_k, t_k+1] with inputs held.
        xh_next.gemv(1.0, &ctrl.a, &xh, 0.0);
        xh_next.gemv(1.0, &ctrl.b_d, &d, 1.0);
        xh_next.gemv(1.0, &ctrl.b_y, &y, 1.0);
        std::mem::swap(&mut xh, &mut xh_next);

        num_in.rows_mut(0, nd).copy_from(&d);
        match sc.plant {
            PlantKind::Qm => {
                for i in 0..ny {
                    num_in[nd + i] = f[i];
                }
            }
            PlantKind::Tf => num_in.rows_mut(nd, nu).copy_from(&u),
        }
        numerical.advance(&num_in);

        obs_in.rows_mut(0, nd).copy_from(&d);
        for i in 0..nu {
            obs_in[nd + i] = -uf[i];
        }
        obs_in.rows_mut(nd + nu, ny).copy_from(&y);
        state_observer.advance(&obs_in);

        model_in.rows_mut(0, nu).copy_from(&u);
        model_in.rows_mut(nu, nd).copy_from(&d);
        model.advance(&model_in);

        if let Err(e) = truth.advance(u.as_slice()) {
            status = RunStatus::Diverged {
                t: t + ts,
                reason: format!("truth model: {e}"),
            };
            break;
        }
        if !numerical.is_finite() || !xh.iter().all(|v| v.is_finite()) {
            status = RunStatus::Diverged {
                t: t + ts,
                reason: "non-finite controller or numerical-substructure state".into(),
            };
            break;
        }
    }
    observer.progress(trace.len(), n_samples + 1);
    if let (Some(nn), Some(s)) = (nn.as_ref(), summary.as_mut()) {
        s.min_eig_l = nn.monitor().min_eig_l;
    }
    Ok(RunResult {
        controller,
        status,
        trace,
        nn: summary,
    })
}

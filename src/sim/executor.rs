//! The sampled-data DSS test loop (Sec. IV-B) as an executor with observers (after argmin's
//! `Executor`): the loop owns the order of the steps and the termination rules; what is done
//! with each sample (recording a [`Trace`](super::Trace), progress bars, interruption) is an
//! observer's business.
//!
//! Each sample `k` (period `ts`, `t_k = k ts`, `k = 0..=N`):
//! 1. the rig is read ([`SimRig`], [`RigIo::read`]): `d[k]`, the numerical substructure's
//!    `z1[k]` and the physical substructure's measured `z2[k]` (with sensor noise);
//! 2. the DSS error `y[k] = z1[k] - z2[k]` and the control `u[k] = -K x̂[k] + u_f[k]` are
//!    formed and the controller advances ([`DssController::step`], the same code a real-time
//!    loop runs);
//! 3. a sample whose step was good is handed to the observers ([`RunObserver::sample`]);
//! 4. unless `k = N`, `u[k]` is written to the rig ([`RigIo::write`]): the numerical
//!    substructure and the truth advance over `[t_k, t_{k+1}]` with their inputs held.
//!
//! A run stops early, with [`RunStatus::Diverged`], on a diverging NN, a non-finite or
//! overflowing (beyond `1e100`) error or control, a failing truth model or a non-finite
//! controller or numerical-substructure state, and with [`RunStatus::LimitExceeded`] when the
//! truth passes a limit of the set-up (stroke, velocity, force). The loop does no I/O.

use crate::controller::{Ats, DssController, Fault, PiLead, StepStatus, TargetState};
use crate::realtime::RigIo;
use crate::truth::TruthError;

use super::rig::{RigError, SimRig};
use super::run::{NnSummary, RunError, RunStatus};

/// One good sample of a run, as the observers see it (SI units: m, s).
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Sample index `k`.
    pub k: usize,
    /// `t_k = k ts` (s).
    pub t: f64,
    /// Excitation `d[k]`.
    pub d: &'a [f64],
    /// Numerical-substructure output `z1[k]`.
    pub z1: &'a [f64],
    /// Measured physical-substructure output `z2[k]`.
    pub z2: &'a [f64],
    /// DSS error `y[k] = z1[k] - z2[k]`.
    pub y: &'a [f64],
    /// Control `u[k]`.
    pub u: &'a [f64],
    /// NN compensation `u_f[k]` (as applied).
    pub uf: &'a [f64],
    /// The guard's fade factor of `u_f[k]` (0..1; 1 without a guard).
    pub uf_active: f64,
    /// The learned parameters that made this sample's control, read before the step
    /// adapted them: `vec(W_k)` of an NN compensator ([`DssController::parameters`]),
    /// `[a0, a1, a2]` of each channel of the ATS row in channel order; empty for a row
    /// that does not adapt.
    pub parameters: &'a [f64],
    /// All outputs of the numerical substructure (`z1` first; a component plant's structure
    /// adds its other floors).
    pub outputs: &'a [f64],
    /// The reference structure's outputs (empty when the plant has none).
    pub reference: &'a [f64],
    /// A component plant's measured interface force as the numerical substructure
    /// receives it with this sample's write (N, [`SimRig::fed_force`]: the load-cell reading
    /// `force_delay` samples before, sensor noise included); empty for the other plants.
    pub f_m: &'a [f64],
    /// A component plant's command after the transfer system's D/A converter
    /// ([`SimRig::applied_command`]: saturation, quantizer), what the truth holds over the
    /// next interval; empty for the other plants.
    pub u_da: &'a [f64],
}

/// Observes a run without taking part in it (recording, progress bars, interruption).
pub trait RunObserver {
    /// Called every `<dyn RunObserver>::EVERY` samples and at the end with the samples done and
    /// the total.
    fn progress(&mut self, _done: usize, _total: usize) {}
    /// Polled every `EVERY` samples; `true` stops the run with [`RunError::Interrupted`]
    /// (nothing of an interrupted run is returned, so nothing half-done can be written).
    fn should_stop(&self) -> bool {
        false
    }
    /// Called with every sample the run keeps (a sample whose step diverged is not kept).
    fn sample(&mut self, _s: &Sample<'_>) {}
}

impl dyn RunObserver {
    /// How often (in samples) [`RunObserver::progress`] is called.
    pub const EVERY: usize = 1000;
}

/// Two observers as one (the first is told first).
impl<A: RunObserver, B: RunObserver> RunObserver for (A, B) {
    fn progress(&mut self, done: usize, total: usize) {
        self.0.progress(done, total);
        self.1.progress(done, total);
    }
    fn should_stop(&self) -> bool {
        self.0.should_stop() || self.1.should_stop()
    }
    fn sample(&mut self, s: &Sample<'_>) {
        self.0.sample(s);
        self.1.sample(s);
    }
}

impl<T: RunObserver + ?Sized> RunObserver for &mut T {
    fn progress(&mut self, done: usize, total: usize) {
        (**self).progress(done, total);
    }
    fn should_stop(&self) -> bool {
        (**self).should_stop()
    }
    fn sample(&mut self, s: &Sample<'_>) {
        (**self).sample(s);
    }
}

/// An observer that ignores everything.
pub struct Quiet;
impl RunObserver for Quiet {}

/// How a run ended and what its NN compensator did.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Completed, or where and why it stopped.
    pub status: RunStatus,
    /// NN monitors (None without a compensator).
    pub nn: Option<NnSummary>,
}

/// The controller side of a loop.
enum LoopController<'r> {
    /// A DSS controller (LQR/Kalman 2-DOF, with or without a compensator).
    Dss(&'r mut DssController),
    /// The PI-lead baseline on the target `z1` and the measurement `z2`.
    PiLead(&'r mut PiLead),
    /// The adaptive time series compensator on the target's state (from the rig) and the
    /// measurement `z2`.
    Ats(&'r mut Ats),
    /// The ideal transfer system's row: the command is the target `z1` (the rig's ideal
    /// physical side follows `z1` itself and ignores it).
    Ideal,
}

/// The loop of one controller on one simulated rig (module docs).
pub struct Executor<'r, 'a> {
    rig: &'r mut SimRig<'a>,
    ctrl: LoopController<'r>,
    n_samples: usize,
    observers: Vec<&'r mut dyn RunObserver>,
}

impl<'r, 'a> Executor<'r, 'a> {
    /// A loop over samples `k = 0..=n_samples` (`N = n_samples`).
    pub fn new(rig: &'r mut SimRig<'a>, ctrl: &'r mut DssController, n_samples: usize) -> Self {
        Self {
            rig,
            ctrl: LoopController::Dss(ctrl),
            n_samples,
            observers: Vec::new(),
        }
    }

    /// The loop of the PI-lead baseline: `u = PI[lead[z1] - z2]`.
    pub fn pi_lead(rig: &'r mut SimRig<'a>, ctrl: &'r mut PiLead, n_samples: usize) -> Self {
        Self {
            rig,
            ctrl: LoopController::PiLead(ctrl),
            n_samples,
            observers: Vec::new(),
        }
    }

    /// The loop of the adaptive time series compensator: `u = a0 x_t + a1 ẋ_t + a2 ẍ_t` of
    /// the target's state, which the rig gives ([`SimRig::target_state`]).
    pub fn ats(rig: &'r mut SimRig<'a>, ctrl: &'r mut Ats, n_samples: usize) -> Self {
        Self {
            rig,
            ctrl: LoopController::Ats(ctrl),
            n_samples,
            observers: Vec::new(),
        }
    }

    /// The loop of the ideal transfer system's row on a rig made by [`SimRig::ideal`]: `u = z1`.
    pub fn ideal(rig: &'r mut SimRig<'a>, n_samples: usize) -> Self {
        Self {
            rig,
            ctrl: LoopController::Ideal,
            n_samples,
            observers: Vec::new(),
        }
    }

    /// Adds an observer; observers are called in the order they were added.
    pub fn observe(mut self, observer: &'r mut dyn RunObserver) -> Self {
        self.observers.push(observer);
        self
    }

    /// Runs the loop.
    ///
    /// # Errors
    /// [`RunError::Channels`] when the controller and the rig do not fit,
    /// [`RunError::Interrupted`] when an observer asked to stop. A divergence is not an
    /// error: it is the [`Outcome`]'s status.
    pub fn run(mut self) -> Result<Outcome, RunError> {
        let (rig, n) = (&mut *self.rig, self.n_samples);
        let ts = rig.ts();
        let (nd, ny, nu) = (rig.n_excitation(), rig.n_error(), rig.n_control());
        let sizes = match &self.ctrl {
            LoopController::Dss(c) => (c.n_excitation(), c.n_error(), c.n_control()),
            LoopController::PiLead(c) => (nd, c.n_channels(), c.n_channels()),
            LoopController::Ats(c) => (nd, c.n_channels(), c.n_channels()),
            LoopController::Ideal => (nd, ny, ny),
        };
        for (what, c, r) in [
            ("excitation", sizes.0, nd),
            ("error", sizes.1, ny),
            ("control", sizes.2, nu),
        ] {
            if c != r {
                return Err(RunError::Channels(format!(
                    "controller has {c} {what} channels, the rig {r}"
                )));
            }
        }
        let mut d = vec![0.0; nd];
        let (mut z1, mut z2, mut y) = (vec![0.0; ny], vec![0.0; ny], vec![0.0; ny]);
        let (mut u, mut uf) = (vec![0.0; nu], vec![0.0; nu]);
        // a component plant's fed-back force and D/A command (empty otherwise)
        let (mut f_m, mut u_da) = if rig.is_component() {
            (vec![0.0; ny], vec![0.0; nu])
        } else {
            (Vec::new(), Vec::new())
        };
        // the plant state of (36) for law (32)'s `true-state` source (empty otherwise)
        let mut x_p = match &self.ctrl {
            LoopController::Dss(c) => vec![0.0; c.n_plant_state()],
            _ => Vec::new(),
        };
        // the target's velocity and acceleration for the ATS row (empty otherwise)
        let nt = if matches!(self.ctrl, LoopController::Ats(_)) {
            ny
        } else {
            0
        };
        let (mut xt, mut vt, mut at) = (vec![0.0; nt], vec![0.0; nt], vec![0.0; nt]);
        // the target state of the adaptive inverse compensator (empty otherwise)
        let mut target = match &self.ctrl {
            LoopController::Dss(c) => vec![0.0; c.n_target()],
            _ => Vec::new(),
        };
        // the learned parameters in effect at each sample (allocated here, copied per sample)
        let mut params = match &self.ctrl {
            LoopController::Dss(c) => vec![0.0; c.parameters().len()],
            LoopController::Ats(c) => vec![0.0; 3 * c.n_channels()],
            LoopController::PiLead(_) | LoopController::Ideal => Vec::new(),
        };
        let mut status = RunStatus::Completed;
        // the weight norm every sample; the PE monitor (an eigenvalue solve of L that
        // allocates) once, at the end
        let nn_of = |c: &LoopController<'_>| match c {
            LoopController::Dss(c) => c.nn().map(|nn| nn.weight_norm()),
            LoopController::PiLead(_) | LoopController::Ats(_) | LoopController::Ideal => None,
        };
        let mut summary = nn_of(&self.ctrl).map(|_| NnSummary::default());
        let mut done = 0;

        for k in 0..=n {
            if k % <dyn RunObserver>::EVERY == 0 {
                for o in self.observers.iter_mut() {
                    o.progress(k, n + 1);
                }
                if self.observers.iter().any(|o| o.should_stop()) {
                    return Err(RunError::Interrupted { t: k as f64 * ts });
                }
            }
            let t = k as f64 * ts;
            // The simulated rig's read cannot fail.
            if let Err(e) = rig.read(k as u64, &mut d, &mut z1, &mut z2) {
                status = RunStatus::Diverged {
                    t,
                    reason: e.to_string(),
                };
                break;
            }
            for i in 0..ny {
                y[i] = z1[i] - z2[i];
            }
            match &self.ctrl {
                LoopController::Dss(c) => params.copy_from_slice(c.parameters()),
                LoopController::Ats(c) => {
                    for (i, p) in params.chunks_exact_mut(3).enumerate() {
                        p.copy_from_slice(&c.coefficients(i));
                    }
                }
                LoopController::PiLead(_) | LoopController::Ideal => {}
            }
            // u[k] = -K x̂[k] + u_f[k]; the controller (and NN, observer) advance to k + 1.
            let st = match &mut self.ctrl {
                LoopController::Dss(c) => {
                    if !x_p.is_empty() {
                        rig.plant_state(&mut x_p)
                            .map_err(|e| RunError::Channels(format!("true-state source: {e}")))?;
                    }
                    if !target.is_empty() && !rig.target_vector(&mut target) {
                        return Err(RunError::Channels(
                            "the controller reads the target state, the rig has none".into(),
                        ));
                    }
                    c.step_with_inputs(&d, &y, &x_p, &target, &mut u, &mut uf)
                }
                LoopController::PiLead(c) => c.step(&z1, &z2, &mut u),
                LoopController::Ats(c) => {
                    rig.target_state(k as u64, &mut xt, &mut vt, &mut at)
                        .map_err(|e| RunError::Channels(format!("ats: {e}")))?;
                    let target = TargetState {
                        x: &xt,
                        v: &vt,
                        a: &at,
                    };
                    c.step(target, &z2, &mut u)
                }
                LoopController::Ideal => {
                    u.copy_from_slice(&z1);
                    StepStatus::Ok
                }
            };
            if let (Some(w), Some(s)) = (nn_of(&self.ctrl), summary.as_mut()) {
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
            if status == RunStatus::Completed && !y.iter().chain(u.iter()).all(|v| v.abs() < 1e100)
            {
                status = RunStatus::Diverged {
                    t,
                    reason: "DSS error or control beyond 1e100".into(),
                };
            }
            if status != RunStatus::Completed {
                break;
            }
            let uf_active = match &self.ctrl {
                LoopController::Dss(c) => c.uf_active(),
                LoopController::PiLead(_) | LoopController::Ats(_) | LoopController::Ideal => 1.0,
            };
            if !f_m.is_empty() {
                rig.fed_force(k as u64, &mut f_m);
                rig.applied_command(&u, &mut u_da);
            }
            let sample = Sample {
                k,
                t,
                uf_active,
                d: &d,
                z1: &z1,
                z2: &z2,
                y: &y,
                u: &u,
                uf: &uf,
                parameters: &params,
                outputs: rig.outputs(),
                reference: rig.reference(),
                f_m: &f_m,
                u_da: &u_da,
            };
            for o in self.observers.iter_mut() {
                o.sample(&sample);
            }
            done = k + 1;
            if k == n {
                break;
            }
            // Advance the rig over [t_k, t_k+1] with inputs held.
            match rig.write(k as u64, &u) {
                Err(RigError::Truth(TruthError::LimitExceeded {
                    quantity,
                    unit,
                    value,
                    limit,
                    t: t_end,
                })) => {
                    status = RunStatus::LimitExceeded {
                        t: t_end,
                        quantity,
                        unit,
                        value,
                        limit,
                    };
                    break;
                }
                Err(RigError::Truth(e)) => {
                    status = RunStatus::Diverged {
                        t: t + ts,
                        reason: format!("truth model: {e}"),
                    };
                    break;
                }
                Err(RigError::NonFiniteNumerical) => state_fault = true,
                Err(e @ RigError::NoTarget) => {
                    return Err(RunError::Channels(e.to_string()));
                }
                Ok(()) => {}
            }
            if state_fault {
                status = RunStatus::Diverged {
                    t: t + ts,
                    reason: "non-finite controller or numerical-substructure state".into(),
                };
                break;
            }
        }
        for o in self.observers.iter_mut() {
            o.progress(done, n + 1);
        }
        if let (LoopController::Dss(c), Some(s)) = (&self.ctrl, summary.as_mut()) {
            s.min_eig_l = c.nn().and_then(|nn| nn.monitor().min_eig_l);
            s.fallbacks = c.fallbacks();
        }
        Ok(Outcome {
            status,
            nn: summary,
        })
    }
}

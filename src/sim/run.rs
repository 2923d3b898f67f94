//! One controller's closed-loop test on the simulated rig: [`run_controller`] builds the
//! controller and the rig from a [`Setup`], runs the [`Executor`] with a [`Recorder`] and a
//! [`WelchAccumulator`] (the error spectrum) and
//! returns the [`RunResult`] that writers and metrics read afterwards.

use crate::controller::{Ats, ControllerKind, LoopKind, PiLead};
use crate::signal::Excitation;
use crate::truth::PhysicalSubstructure;
use crate::truth::SensorModel;

use super::adaptation::{AdaptationHistory, AdaptationRecorder, AdaptedParameters};
use super::components::ComponentRig;
use super::executor::Executor;
use super::executor::RunObserver;
use super::rig::SimRig;
use super::setup::Setup;
use super::spectrum::{ErrorSpectrum, WelchAccumulator};
use super::trace::{MetricsRecorder, Recorder};
use super::trace::{RunMetrics, Trace};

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
    /// Stopped at time `t` (s) because the physical set-up passed one of its limits (the
    /// actuator's stroke, velocity or force): the test failed, nothing diverged.
    LimitExceeded {
        /// End time of the step that passed the limit (s).
        t: f64,
        /// What passed its limit: `stroke`, `velocity` or `actuator force`.
        quantity: &'static str,
        /// SI unit of `value` and `limit` (`m`, `m/s`, `N`).
        unit: &'static str,
        /// The value reached (signed, SI).
        value: f64,
        /// The limit on its magnitude (SI).
        limit: f64,
    },
}

impl RunStatus {
    /// When the run stopped early (s), `None` for a completed run.
    pub fn stopped_at(&self) -> Option<f64> {
        match self {
            RunStatus::Completed => None,
            RunStatus::Diverged { t, .. } | RunStatus::LimitExceeded { t, .. } => Some(*t),
        }
    }

    /// The short label of a run that stopped early (`diverged`, `limit`), `None` when it
    /// completed: what a figure's title or a sweep row says.
    pub fn stop_label(&self) -> Option<&'static str> {
        match self {
            RunStatus::Completed => None,
            RunStatus::Diverged { .. } => Some("diverged"),
            RunStatus::LimitExceeded { .. } => Some("limit"),
        }
    }
}

/// A length in mm and a velocity in mm/s (a stroke of 7 mm reads better than 0.007 m);
/// forces stay in N.
fn display_quantity(value: f64, unit: &str) -> (f64, &str) {
    match unit {
        "m" => (value * 1e3, "mm"),
        "m/s" => (value * 1e3, "mm/s"),
        _ => (value, unit),
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunStatus::Completed => write!(f, "ok"),
            RunStatus::Diverged { t, reason } => write!(f, "diverged at t = {t:.4} s: {reason}"),
            RunStatus::LimitExceeded {
                t,
                quantity,
                unit,
                value,
                limit,
            } => {
                let (v, u) = display_quantity(value.abs(), unit);
                let (l, _) = display_quantity(*limit, unit);
                write!(f, "limit: {quantity} {v:.3} {u} > {l} {u} at t = {t:.4} s")
            }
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
    /// The guard's fallbacks (entries into "adaptation hurts"; 0 unguarded).
    pub fallbacks: Option<u64>,
}

/// The result of one controller run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The controller.
    pub controller: ControllerKind,
    /// How it ended.
    pub status: RunStatus,
    /// The recorded signals: every sample, or a bounded trace of a run longer than
    /// `limits.trace_rows` ([`Trace::decimation`]).
    pub trace: Trace,
    /// The metrics, accumulated from every sample while the run ran.
    pub metrics: RunMetrics,
    /// NN monitors (None for `lqr`).
    pub nn: Option<NnSummary>,
    /// Welch PSD of each DSS error channel, accumulated during the run
    /// (`super::spectrum`); None when the run was too short for one segment.
    pub spectrum: Option<ErrorSpectrum>,
    /// The learned parameters over the run, decimated (`super::adaptation`): the NN weights
    /// of an adaptive row, the ATS coefficients; None for a row that does not adapt.
    pub adaptation: Option<AdaptationHistory>,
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

/// Runs `controller` on `setup` with the given truth and excitation.
///
/// The truth is reset first; the same `truth` and `signal` can serve several controllers.
/// The trace keeps at most `limits.trace_rows` rows of the scenario (every sample of a
/// shorter run); the metrics come from every sample; an adaptive row's parameters are
/// recorded at most [`ADAPTATION_ROWS`](super::ADAPTATION_ROWS) times (plus the last
/// sample).
///
/// # Errors
/// [`RunError`] when the run cannot start (channel counts, the compensator) or was
/// interrupted; a divergence is reported in [`RunResult::status`].
pub fn run_controller(
    setup: &Setup,
    controller: ControllerKind,
    truth: &mut dyn PhysicalSubstructure,
    signal: &dyn Excitation,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, RunError> {
    run_with_parts(
        setup,
        setup.components.as_ref(),
        controller,
        truth,
        signal,
        observer,
    )
}

/// As [`run_controller`], with the rig-side parts of a component plant given (a sweep
/// sample's: its specimen changes the numerical substructure too; the design is `setup`'s).
///
/// # Errors
/// As [`run_controller`]; the `ideal` row without component parts is
/// [`RunError::Channels`].
pub fn run_with_parts(
    setup: &Setup,
    parts: Option<&ComponentRig>,
    controller: ControllerKind,
    truth: &mut dyn PhysicalSubstructure,
    signal: &dyn Excitation,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, RunError> {
    let ts = setup.scenario.sample_time;
    let cl = &setup.closed_loop;
    let (nd, ny, nu) = cl.channels();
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
    let mut recorder = Recorder::bounded(
        ts,
        (nd, ny, nu),
        n_samples,
        setup.scenario.limits.trace_rows,
    );
    let mut metrics = MetricsRecorder::new(ts, ny);
    let mut welch = WelchAccumulator::for_run(ts, ny, n_samples + 1);
    let mut adaptation = None;
    let outcome = match controller.spec().loop_kind() {
        LoopKind::Ideal => {
            let parts = parts.ok_or_else(|| {
                RunError::Channels(
                    "the `ideal` row needs a component plant (plant = \"components\")".into(),
                )
            })?;
            let sensors = SensorModel::new(&setup.scenario.sensors, ts);
            let mut rig =
                SimRig::ideal(setup, parts, sensors, signal).map_err(RunError::Channels)?;
            Executor::ideal(&mut rig, n_samples)
                .observe(observer)
                .observe(&mut recorder)
                .observe(&mut metrics)
                .observe(&mut welch)
                .run()?
        }
        LoopKind::PiLead => {
            let mut rig = SimRig::with_parts(setup, parts, truth, signal);
            let mut ctrl = PiLead::new(&setup.scenario.pi_lead, ny, ts)
                .map_err(|e| RunError::Nn(e.to_string()))?;
            Executor::pi_lead(&mut rig, &mut ctrl, n_samples)
                .observe(observer)
                .observe(&mut recorder)
                .observe(&mut metrics)
                .observe(&mut welch)
                .run()?
        }
        LoopKind::Ats => {
            let mut rig = SimRig::with_parts(setup, parts, truth, signal);
            let mut ctrl =
                Ats::new(&setup.scenario.ats, ny, ts).map_err(|e| RunError::Nn(e.to_string()))?;
            let kind = AdaptedParameters::AtsCoefficients {
                channels: ctrl.n_channels(),
            };
            let mut history = AdaptationRecorder::new(kind, n_samples);
            let outcome = Executor::ats(&mut rig, &mut ctrl, n_samples)
                .observe(observer)
                .observe(&mut recorder)
                .observe(&mut metrics)
                .observe(&mut welch)
                .observe(&mut history)
                .run()?;
            adaptation = Some(history.finish());
            outcome
        }
        LoopKind::Dss => {
            let mut rig = SimRig::with_parts(setup, parts, truth, signal);
            let mut ctrl = setup
                .controller(controller)
                .map_err(|e| RunError::Nn(e.to_string()))?;
            let mut history = ctrl.nn().map(|_| {
                let n_outputs = ctrl.n_control();
                let kind = AdaptedParameters::Weights {
                    n_basis: ctrl.parameters().len() / n_outputs.max(1),
                    n_outputs,
                };
                AdaptationRecorder::new(kind, n_samples)
            });
            let mut exec = Executor::new(&mut rig, &mut ctrl, n_samples)
                .observe(observer)
                .observe(&mut recorder)
                .observe(&mut metrics)
                .observe(&mut welch);
            if let Some(h) = history.as_mut() {
                exec = exec.observe(h);
            }
            let outcome = exec.run()?;
            adaptation = history.map(AdaptationRecorder::finish);
            outcome
        }
    };
    Ok(RunResult {
        controller,
        status: outcome.status,
        trace: recorder.into_trace(),
        metrics: metrics.finish(),
        nn: outcome.nn,
        spectrum: welch.and_then(|w| w.spectrum()),
        adaptation,
    })
}

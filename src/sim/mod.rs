//! Closed-loop simulation of a DSS test: the factory of a run, the simulated rig, the sample
//! loop and its observers, metrics and outputs.
//!
//! Data flow of one run: `setup` turns a validated scenario into the design, the
//! discretized blocks and the parts of a run (controller, truth, signal); `rig` steps the
//! rig side of a sample (signal -> truth -> numerical substructure); `executor` runs the
//! sample loop with observers, of which `trace`'s recorder fills the (bounded) [`Trace`]
//! and its metrics recorder accumulates the metrics from every sample, and `adaptation`'s
//! recorder the decimated history of an adaptive row's learned parameters
//! ([`AdaptationHistory`]); `run` puts these
//! together for one controller; [`metrics`] computes synchronization measures, on slices and
//! sample by sample (`metrics::running`); `spectrum` the Welch PSD of the DSS error
//! (streamed during the run); [`criteria`] the vRTHS benchmark's evaluation
//! criteria J1-J9;
//! `summary` holds a run's per-controller metrics (a `summary.csv` row) and [`files`]
//! writes the files of a run or a design (through [`crate::io`]), the time series streamed
//! while the run runs ([`files::TimeseriesStream`]).
//!
//! # Examples
//! The ISE `∫ y² dt` of [`metrics::ise`] by the trapezoid rule: `y = t` sampled at 0, 0.5,
//! 1 s gives `0.5 (0/2 + 0.25 + 1/2) = 0.375` m² s (the exact integral is 1/3).
//! ```
//! use dss_nn::sim::metrics::ise;
//!
//! assert!((ise(&[0.0, 0.5, 1.0], 0.5) - 0.375).abs() < 1e-15);
//! ```

mod adaptation;
mod components;
pub mod criteria;
mod executor;
#[doc(hidden)]
pub mod files;
pub mod metrics;
mod rig;
mod run;
mod setup;
mod spectrum;
mod summary;
mod trace;

pub use adaptation::{
    ADAPTATION_ROWS, AdaptationHistory, AdaptationRecorder, AdaptedParameters, adaptation_stride,
};
pub use components::{ComponentRig, IdealSpec, NumericalBlock};
pub use executor::{Executor, Outcome, Quiet, RunObserver, Sample};
pub use rig::{Coupling, NoPlantState, RigError, SimRig};
pub use run::{NnSummary, RunError, RunResult, RunStatus, run_controller, run_with_parts};
pub use setup::{Setup, SetupError, dss_plant};
pub use spectrum::{
    ErrorSpectrum, MAX_NPERSEG, MIN_NPERSEG, NpersegError, WelchAccumulator, frequencies,
    nperseg_for, welch,
};
pub use summary::{CRITERIA_COLUMNS, SummaryRow, timeseries_columns};
pub use trace::{M4Bucket, MetricsRecorder, Recorder, RunMetrics, RunningIse, flat_row};

pub use trace::Trace;

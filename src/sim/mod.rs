//! Closed-loop simulation of a DSS test, metrics and outputs.
//!
//! [`setup`] turns a scenario into the design and the discretized blocks, [`run`] steps the
//! sampled-data loop for one controller, [`metrics`] computes synchronization measures,
//! [`summary`] holds a run's per-controller metrics (a `summary.csv` row) and [`files`]
//! writes the files of a run or a design (through [`crate::io`]).

pub mod files;
pub mod linear_truth;
pub mod metrics;
pub mod run;
pub mod setup;
pub mod summary;

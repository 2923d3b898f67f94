//! Closed-loop simulation of a DSS test, metrics and outputs.
//!
//! [`setup`] turns a scenario into the design and the discretized blocks, [`run`] steps the
//! sampled-data loop for one controller, [`metrics`] computes synchronization measures and
//! [`output`] writes files atomically.

pub mod files;
pub mod linear_truth;
pub mod metrics;
pub mod output;
pub mod run;
pub mod setup;

//! Closed-loop simulation of a DSS test, metrics and outputs.

pub mod metrics;
pub mod output;

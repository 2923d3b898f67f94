//! Closed-loop simulation of a DSS test, metrics and outputs.

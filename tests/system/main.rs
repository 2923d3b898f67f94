//! The library's system-level services: robustness sweeps against individual runs and their
//! statistics, the scenario parser and validation under proptest, atomic file writes and exact
//! CSV round trips, and in-memory rendering of figures.

mod output_atomic;
mod plots_render;
mod scenario_proptest;
mod sweep_lib;

//! The library's system-level services: robustness sweeps against individual runs and their
//! statistics, the scenario parser and validation under proptest, atomic file writes and exact
//! CSV round trips, in-memory rendering of figures, and the layering of the crate itself.

#[path = "../common/mod.rs"]
mod common;

mod api_surface;
mod kinds;
mod layering;
mod limits_estimate;
mod output_atomic;
mod output_manifest;
mod plots_render;
mod plots_views;
mod scenario_include;
mod scenario_paths;
mod scenario_proptest;
mod sweep_lib;
mod sweep_resume;
mod templates;

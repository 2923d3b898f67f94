//! # dss-nn
//!
//! Control of dynamically substructured systems (DSS) after Li, Na, Stoten and Ren,
//! *Adaptive Neural Network Feedforward Control for Dynamically Substructured Systems*.
//!
//! The crate is laid out along the data flow of a DSS test, bottom-up; a module only uses
//! the ones above it in this table (see `docs/architecture.md`):
//!
//! | stage | module | paper |
//! |---|---|---|
//! | validation vocabulary of scenario values | [`config`] | - |
//! | output files: atomic writes, number format, CSV tables | [`io`] | - |
//! | LTI numerics (state space, realization, discretization, Riccati, Lyapunov), the per-sample LTI block | [`lti`] | - |
//! | model blocks: quasi-motorcycle (QM) substructures, DSS framework `G0, G1, G2` | [`model`] | Sec. II, eqs. (1)-(10) |
//! | design: augmented system, LQR/Kalman 2-DOF controller, closed loop, state sources of law (32) | [`design`] | eqs. (11)-(12), (36)-(39) |
//! | adaptive NN feedforward compensators | [`nn`] | eqs. (16)-(18), (24)-(32) |
//! | physical-substructure truth models (the simulated rig) | [`truth`] | Sec. II-B |
//! | excitation signals | [`signal`] | Sec. IV-B |
//! | the per-sample DSS controller, built from design parts | [`controller`] | eqs. (2), (16), (32), (39) |
//! | fixed-rate loop for a rig | [`realtime`] | - |
//! | scenario files | [`scenario`] | Table II defaults |
//! | the factory of a run, the simulated rig, the sample loop with observers, metrics | [`sim`] | Sec. IV-B |
//! | exported controllers: the running controller as JSON + CSV, read back without a design step | [`export`] | eqs. (12), (16)-(39) |
//! | robustness sweeps (Monte Carlo over uncertain rigs) | [`sweep`] | - |
//! | figures and reports | [`plot`] | Sec. IV, Figs. 6-11 |
//!
//! Units are SI throughout (m, N, kg, s); frequencies are in rad/s inside the numerics and
//! in Hz only at the user-facing edges (scenario files, CSV outputs), where the name says so.
//!
//! The public types use [`nalgebra`] matrices; the crate re-exports it so that a user's
//! `nalgebra` is the same version.

#![deny(missing_docs)]

pub mod config;
pub mod controller;
pub mod design;
pub mod export;
pub mod io;
pub mod lti;
pub mod model;
pub mod nn;
#[cfg(feature = "plot")]
pub mod plot;
pub mod realtime;
pub mod scenario;
pub mod signal;
pub mod sim;
pub mod sweep;
pub mod truth;

pub use nalgebra;

/// The README's Rust examples, compiled and run as doctests (`cargo test --doc`), so that
/// they cannot fall out of step with the library.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

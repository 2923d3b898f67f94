//! # dss-nn
//!
//! Control of dynamically substructured systems (DSS) after Li, Na, Stoten and Ren,
//! *Adaptive Neural Network Feedforward Control for Dynamically Substructured Systems*.
//!
//! The crate is laid out along the data flow of a DSS test:
//!
//! | stage | module | paper |
//! |---|---|---|
//! | LTI numerics (state space, realization, discretization, Riccati, Lyapunov) | [`lti`] | - |
//! | model blocks: quasi-motorcycle (QM) substructures, DSS framework `G0, G1, G2` | [`model`] | Sec. II, eqs. (1)-(10) |
//! | design: augmented system, LQR/Kalman 2-DOF controller, closed loop | [`design`] | eqs. (11)-(12), (36)-(39) |
//! | adaptive NN feedforward compensators | [`nn`] | eqs. (16)-(18), (24)-(32) |
//! | physical-substructure truth models (the simulated rig) | [`truth`] | Sec. II-B |
//! | excitation signals | [`signal`] | Sec. IV-B |
//! | closed-loop simulation, metrics and outputs | [`sim`] | Sec. IV-B |
//! | output files: atomic writes, number format, CSV tables | [`io`] | - |
//! | scenario files | [`scenario`] | Table II defaults |
//! | real-time controller, fixed-rate loop, simulated rig | [`realtime`] | eqs. (2), (16), (32), (39) |
//! | robustness sweeps (Monte Carlo over uncertain rigs) | [`sweep`] | - |
//!
//! Units are SI throughout (m, N, kg, s); frequencies are in rad/s inside the numerics and
//! in Hz only at the user-facing edges (scenario files, CSV outputs), where the name says so.

#![deny(missing_docs)]

pub mod config;
pub mod controller;
pub mod design;
pub mod io;
pub mod lti;
pub mod model;
pub mod nn;
pub mod plot;
pub mod realtime;
pub mod scenario;
pub mod signal;
pub mod sim;
pub mod sweep;
pub mod truth;

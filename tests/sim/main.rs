//! The simulated DSS test (Sec. III, IV-B) and its parts: the truth models and excitation
//! signals, the metrics against closed forms, the nominal loop against an independently
//! composed linear sampled-data system, NN compensators in the loop, and the real-time
//! `DssController` reproducing the simulation bit for bit.

#[path = "../common/mod.rs"]
mod common;

mod metrics_closed_forms;
mod realtime_controller;
mod signal_shapes;
mod sim_nn;
mod sim_nominal;
mod truth_effects;
mod truth_models;
mod truth_signal;

//! The simulated DSS test (Sec. III, IV-B) and its parts: the truth models and excitation
//! signals (with the vRTHS servo-hydraulic truth and the benchmark-style sensors), the metrics against closed forms, the nominal loop against an independently
//! composed linear sampled-data system, NN compensators in the loop, and the real-time
//! `DssController` reproducing the simulation bit for bit.

#[path = "../common/mod.rs"]
mod common;

mod metrics_closed_forms;
mod realtime_controller;
mod signal_shapes;
mod sim_nn;
mod sim_nominal;
mod sim_streaming;
mod spectrum_welch;
mod true_state;
mod truth_effects;
mod truth_models;
mod truth_sensors;
mod truth_servo;
mod truth_signal;
mod vrths_ats;
mod vrths_ats_run;
mod vrths_criteria;
mod vrths_ground_motion;
mod vrths_inverse;
mod vrths_pi_lead;
mod vrths_run;

//! The QM DSS design (Sec. II-B, IV-A): block realizations, the augmented system (36), the
//! LQR/Kalman controller (39) and the closed loop (12), against the paper's transfer functions,
//! identities and python-control golden values (`tests/golden/qm_design.json`); the discrete,
//! delay-aware design against independent constructions, and its own sampled cost and the H2
//! norm of `d -> y` against closed forms (`lq_eval.rs`); the loop-at-a-time stability margins
//! of the feedback loop `K_y Gu`; the residuals of Theorem 2's assumptions and the balanced
//! coordinates of law (32) (`design::coordinates`); the vRTHS servo-hydraulic transfer-system
//! model.

mod components;
mod design_margins;
mod design_qm;
mod discrete;
mod lq_eval;
mod servo_hydraulic;
mod theorem2;

//! The LTI core (`dss_nn::lti`) from outside: state-space construction, c2d, frequency
//! response, interconnections and realizations (closed forms, identities, python-control /
//! scipy golden values in `tests/golden/`, typed errors); the Lyapunov, Sylvester and Riccati
//! solvers, LQR and LQE (golden values, residual identities under proptest, errors); and
//! balanced truncation (Gramians, Hankel singular values, the H∞ error bound).

mod carex;
mod lti_are_errors;
mod lti_are_golden;
mod lti_are_residuals;
mod lti_balred;
mod lti_butterworth;
mod lti_care_regressions;
mod lti_dare;
mod lti_dare_singular_r;
mod lti_dlq_golden;
mod lti_margins;
mod lti_sampled;
mod lti_ss_errors;
mod lti_ss_golden;
mod lti_ss_identities;

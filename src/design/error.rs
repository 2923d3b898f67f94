//! The failures of the design steps (realization, Riccati equations, the closed loop's
//! assumptions, `P` and `F`): [`DesignError`], each variant naming the step and why.

use crate::lti::LtiError;

/// Failure of a design step; each variant says which step and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A DSS block has the wrong shape.
    #[error("DSS block {block}: {problem}")]
    Block {
        /// `G0`, `G1` or `G2`.
        block: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The LQR design failed (e.g. (A, B_u) of (36) not stabilizable).
    #[error("LQR design of eq. (36) failed: {0}")]
    Lqr(#[source] LtiError),
    /// The Kalman filter design failed (e.g. (C, A) of (36) not detectable).
    #[error("Kalman filter design of eq. (37) failed: {0}")]
    Kalman(#[source] LtiError),
    /// Assumption 1 is violated: the closed loop (12) is not asymptotically stable.
    #[error(
        "Assumption 1 violated: closed loop (12) is not Hurwitz (max real part of its poles {max_real_part:e})"
    )]
    Assumption1 {
        /// The largest real part of the closed-loop poles.
        max_real_part: f64,
    },
    /// Another LTI step (Lyapunov, eigenvalues, discretization) failed.
    #[error("{step}: {source}")]
    Lti {
        /// The design step.
        step: &'static str,
        /// The numerical failure.
        #[source]
        source: LtiError,
    },
    /// A user-given matching matrix F has the wrong shape or values.
    #[error("matching matrix F: {0}")]
    MatchingF(String),
}

impl DesignError {
    pub(crate) fn lti(step: &'static str) -> impl FnOnce(LtiError) -> DesignError {
        move |source| DesignError::Lti { step, source }
    }
}

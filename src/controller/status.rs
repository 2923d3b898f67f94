//! What a controller step reports, and why a controller could not be built.

use std::fmt;

use crate::config::ConfigError;
use crate::nn::{Divergence, NnError};

/// Failure to build a [`DssController`](super::DssController), a [`PiLead`](super::PiLead) or
/// an [`Ats`](super::Ats).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// An invalid configuration value (the key path is named).
    #[error("invalid controller configuration: {0}")]
    Config(#[from] ConfigError),
    /// The NN compensator (basis, law parameters, `F`) could not be built.
    #[error("NN compensator: {0}")]
    Nn(#[from] NnError),
    /// The design parts do not fit the controller kind or each other.
    #[error("controller `{kind}`: {problem}")]
    Parts {
        /// The controller kind's id.
        kind: &'static str,
        /// What does not fit.
        problem: String,
    },
}

/// Why a step was not a plain success.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// The NN compensator rejected its update (weights non-finite or above the bound, or
    /// `Wᵀ Φ` overflowed); its weights and filters stay at the last good values.
    Nn(Divergence),
    /// `u[k]` would be non-finite (overflow of `-K x̂ + u_f`).
    NonFiniteControl,
    /// The advanced controller or state-source state would be non-finite (overflow).
    NonFiniteState,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Nn(d) => write!(f, "NN compensator: {d}"),
            Self::NonFiniteControl => write!(f, "non-finite control u"),
            Self::NonFiniteState => write!(f, "non-finite controller or observer state"),
        }
    }
}

/// Outcome of one [`DssController::step`](super::DssController::step).
#[must_use]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepStatus {
    /// `u[k]` was computed and the controller advanced to `k + 1`.
    Ok,
    /// An input sample (`d`, `y`, `z1` or `z2`) is NaN or infinite. Nothing advanced; `u`
    /// and `u_f` hold the last good output (zero before the first good step).
    NonFiniteInput {
        /// `"d"`, `"y"`, `"z1"` or `"z2"` (`"target"` or `"measured"` for
        /// [`PiLead`](super::PiLead); also `"target velocity"`, `"target acceleration"` for
        /// [`Ats`](super::Ats)).
        signal: &'static str,
        /// Index of the first offending entry.
        index: usize,
    },
    /// A fault; see [`Fault`] for what advanced and what was output:
    /// [`Fault::Nn`]: `u = -K x̂ + u_f` with `u_f` from the last good weights (0 on an
    /// overflowed output), the linear controller and the state source advanced;
    /// [`Fault::NonFiniteControl`]: the last good `u`, `u_f` are output, the linear
    /// controller and state source did not advance (the NN may have);
    /// [`Fault::NonFiniteState`]: `u[k]` is output, the state stays at sample `k`.
    Diverged {
        /// What went wrong.
        fault: Fault,
    },
    /// A slice has the wrong length (programmer error): nothing was done, outputs untouched.
    LengthMismatch {
        /// `"d"`, `"y"`, `"z1"`, `"z2"`, `"u"` or `"uf"` (`"target"`, `"measured"`,
        /// `"u"` for [`PiLead`](super::PiLead); also `"target velocity"`,
        /// `"target acceleration"` for [`Ats`](super::Ats)).
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
}

impl StepStatus {
    /// `true` for [`StepStatus::Ok`].
    pub fn is_ok(&self) -> bool {
        matches!(self, Self::Ok)
    }
}

impl fmt::Display for StepStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Ok => write!(f, "ok"),
            Self::NonFiniteInput { signal, index } => {
                write!(f, "non-finite input {signal}[{index}]")
            }
            Self::Diverged { fault } => write!(f, "{fault}"),
            Self::LengthMismatch {
                what,
                expected,
                got,
            } => write!(f, "{what}: expected length {expected}, got {got}"),
        }
    }
}

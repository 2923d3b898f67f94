//! What the compensators report: the construction error [`NnError`], the per-sample
//! [`NnStatus`] with its [`Divergence`] reason, the [`NnMonitor`] health indicators, and the
//! argument checks shared by the constructors.

use std::fmt;

use nalgebra::DMatrix;

use crate::config::{ConfigError, human};

/// Failure to build an [`NnCompensator`](super::NnCompensator).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NnError {
    /// A hyper-parameter is out of range; the field is prefixed with `law.` for law
    /// parameters, and is `ts` or `weight_bound` for the sampling arguments.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Matrix sizes do not fit together.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// The quantity whose size is wrong.
        what: &'static str,
        /// The size it must have.
        expected: String,
        /// The size it has.
        got: String,
    },
    /// A matrix argument contains NaN or infinity.
    #[error("{what} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// The quantity.
        what: &'static str,
        /// Row of the first offending entry.
        row: usize,
        /// Column of the first offending entry.
        col: usize,
    },
}

/// Why a [`NnCompensator::step`](super::NnCompensator::step) refused to advance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Divergence {
    /// An input sample is NaN or infinite.
    NonFiniteInput {
        /// `"d"`, `"y"` or `"x"`.
        signal: &'static str,
        /// Index of the first offending entry.
        index: usize,
    },
    /// The output `W^T Phi` overflowed.
    NonFiniteOutput,
    /// The updated weights contain NaN or infinity.
    NonFiniteWeights,
    /// The updated weights exceed the bound, `||W||_F > weight_bound`.
    WeightBound {
        /// Frobenius norm of the rejected update.
        norm: f64,
        /// The configured bound.
        bound: f64,
    },
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFiniteInput { signal, index } => {
                write!(f, "non-finite input {signal}[{index}]")
            }
            Self::NonFiniteOutput => write!(f, "non-finite compensation signal u_f"),
            Self::NonFiniteWeights => write!(f, "non-finite NN weights"),
            Self::WeightBound { norm, bound } => {
                write!(f, "NN weight norm {norm:e} exceeds the bound {bound:e}")
            }
        }
    }
}

/// Outcome of one [`NnCompensator::step`](super::NnCompensator::step).
#[must_use]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NnStatus {
    /// The sample was processed and the state advanced.
    Ok,
    /// The sample was rejected; the state (weights, filters) was left at its last good value.
    /// The caller should stop this controller's run.
    Diverged {
        /// What went wrong.
        reason: Divergence,
    },
    /// A slice argument has the wrong length (programmer error); nothing was done and
    /// `u_f` is untouched.
    LengthMismatch {
        /// `"d"`, `"y"`, `"x"` or `"uf"`.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
    },
}

impl NnStatus {
    /// `true` for [`NnStatus::Ok`].
    pub fn is_ok(&self) -> bool {
        matches!(self, Self::Ok)
    }
}

/// Cheap and on-demand health indicators of a compensator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NnMonitor {
    /// Frobenius norm `||W||_F` of the current weights.
    pub weight_norm: f64,
    /// Smallest eigenvalue of the filtered regressor matrix `L` (28a), the persistent-
    /// excitation monitor of Remark 4. `None` for law (18), which has no `L`.
    pub min_eig_l: Option<f64>,
    /// Largest `|u_f,j|` output since construction or the last [`NnCompensator::reset`](super::NnCompensator::reset).
    pub max_abs_uf: f64,
    /// Number of samples processed (accepted steps).
    pub steps: u64,
}

/// Checks the sample period (> 0) and the weight bound (> 0; `INFINITY` allowed).
pub(super) fn check_ts_and_bound(ts: f64, weight_bound: f64) -> Result<(), NnError> {
    crate::config::positive("ts", ts)?;
    if weight_bound.is_nan() || weight_bound <= 0.0 {
        return Err(ConfigError::new(
            "weight_bound",
            format!("must be > 0, got {}", human(weight_bound)),
        )
        .into());
    }
    Ok(())
}

pub(super) fn check_finite(what: &'static str, m: &DMatrix<f64>) -> Result<(), NnError> {
    for (col, c) in m.column_iter().enumerate() {
        if let Some(row) = c.iter().position(|v| !v.is_finite()) {
            return Err(NnError::NonFinite { what, row, col });
        }
    }
    Ok(())
}

pub(super) fn dim_err(what: &'static str, expected: String, m: &DMatrix<f64>) -> NnError {
    NnError::Dimension {
        what,
        expected,
        got: format!("{}x{}", m.nrows(), m.ncols()),
    }
}

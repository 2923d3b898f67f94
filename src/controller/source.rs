//! The state source of law (32): what supplies the closed-loop state `x = [x_p; x̂]` of (12),
//! which a rig does not measure, stepped alongside the controller.
//!
//! - [`StateEstimate::Observer`]: the ZOH-discretized observer of (12)
//!   ([`ClosedLoop::observer`](crate::design::ClosedLoop::observer)),
//!   `x̃[k+1] = A_o x̃[k] + B_o [d[k]; -u_f[k]; y[k]]`, and `x[k] = x̃[k]`.
//! - [`StateEstimate::ModelState`]: the ZOH-discretized design model (36)
//!   ([`LqgDesign::design_model`](crate::design::LqgDesign::design_model)) run open loop,
//!   `x_m[k+1] = A_m x_m[k] + B_m [u[k]; d[k]]`, and `x[k] = [x_m[k]; x̂[k]]`.
//! - [`StateEstimate::TrueState`]: `x[k] = [x_p[k]; x̂[k]]` with `x_p[k]` given to
//!   [`DssController::step_with_plant_state`](super::DssController::step_with_plant_state)
//!   every sample by the simulation (nothing is stepped here).

use nalgebra::DVector;

use super::StateEstimate;
use crate::lti::DiscreteBlock;

/// The state source of law (32) as data: its kind and, for the two implementable kinds,
/// its discrete block.
#[derive(Debug, Clone)]
pub enum SourceParts {
    /// The observer of (12), inputs `[d; -u_f; y]`, state and output `x̃` (`nx` states).
    Observer(DiscreteBlock),
    /// The design model (36), inputs `[u; d]`, state `x_m` (the plant part of (12)).
    ModelState(DiscreteBlock),
    /// The plant part `x_p` of (12) (`n_plant` states), supplied every sample.
    TrueState {
        /// States of the design model (36).
        n_plant: usize,
    },
}

impl SourceParts {
    /// The kind.
    pub fn estimate(&self) -> StateEstimate {
        match self {
            Self::Observer(_) => StateEstimate::Observer,
            Self::ModelState(_) => StateEstimate::ModelState,
            Self::TrueState { .. } => StateEstimate::TrueState,
        }
    }
    /// The discrete block (`None` for [`SourceParts::TrueState`]).
    pub fn block(&self) -> Option<&DiscreteBlock> {
        match self {
            Self::Observer(b) | Self::ModelState(b) => Some(b),
            Self::TrueState { .. } => None,
        }
    }
}

/// Where law (32) takes `x` from, with its state (module docs).
#[derive(Debug, Clone)]
pub struct StateSource {
    pub(super) estimate: StateEstimate,
    /// Observer or design model; for `true-state` an empty block (0 states, 0 inputs).
    pub(super) block: DiscreteBlock,
    /// Input `v[k]`: observer `[d; -u_f; y]`, design model `[u; d]`; empty for `true-state`.
    pub(super) input: DVector<f64>,
    /// `true-state`: the plant part `x_p[k]` of this sample; empty otherwise.
    pub(super) plant: DVector<f64>,
}

impl StateSource {
    /// A source from its parts, starting from the zero state.
    pub fn new(parts: &SourceParts) -> Self {
        let (block, n_plant) = match parts {
            SourceParts::Observer(b) | SourceParts::ModelState(b) => (b.clone(), 0),
            SourceParts::TrueState { n_plant } => (
                DiscreteBlock::from_matrices(
                    nalgebra::DMatrix::zeros(0, 0),
                    nalgebra::DMatrix::zeros(0, 0),
                    nalgebra::DMatrix::zeros(0, 0),
                    nalgebra::DMatrix::zeros(0, 0),
                ),
                *n_plant,
            ),
        };
        let mut block = block;
        block.reset();
        Self {
            estimate: parts.estimate(),
            input: DVector::zeros(block.n_inputs()),
            block,
            plant: DVector::zeros(n_plant),
        }
    }
    /// The estimate kind.
    pub fn estimate(&self) -> StateEstimate {
        self.estimate
    }
    /// The source's own state: the observer's `x̃[k]`, the design model's `x_m[k]`, or the
    /// last supplied `x_p[k]` (`true-state`).
    pub fn state(&self) -> &DVector<f64> {
        match self.estimate {
            StateEstimate::TrueState => &self.plant,
            _ => self.block.state(),
        }
    }
}

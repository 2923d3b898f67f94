//! The state source of law (32): a discrete LTI block stepped alongside the controller that
//! supplies the closed-loop state `x = [x_p; x̂]` of (12), which a rig does not measure.
//!
//! - [`StateEstimate::Observer`]: the ZOH-discretized observer of (12)
//!   ([`ClosedLoop::observer`](crate::design::ClosedLoop::observer)),
//!   `x̃[k+1] = A_o x̃[k] + B_o [d[k]; -u_f[k]; y[k]]`, and `x[k] = x̃[k]`.
//! - [`StateEstimate::TrueState`]: the ZOH-discretized design model (36)
//!   ([`LqgDesign::design_model`](crate::design::LqgDesign::design_model)),
//!   `x_m[k+1] = A_m x_m[k] + B_m [u[k]; d[k]]`, and `x[k] = [x_m[k]; x̂[k]]`.

use nalgebra::DVector;

use super::StateEstimate;
use crate::lti::DiscreteBlock;

/// Where law (32) takes `x` from: the estimate kind and its discrete block (module docs).
#[derive(Debug, Clone)]
pub struct StateSource {
    pub(super) estimate: StateEstimate,
    pub(super) block: DiscreteBlock,
    /// Input `v[k]`: observer `[d; -u_f; y]`, design model `[u; d]`.
    pub(super) input: DVector<f64>,
}

impl StateSource {
    /// A source of the given kind from its discrete block (the observer of (12) for
    /// [`StateEstimate::Observer`], the design model (36) for [`StateEstimate::TrueState`]),
    /// starting from the zero state.
    pub fn new(estimate: StateEstimate, block: &DiscreteBlock) -> Self {
        let mut block = block.clone();
        block.reset();
        Self {
            estimate,
            input: DVector::zeros(block.n_inputs()),
            block,
        }
    }
    /// The estimate kind.
    pub fn estimate(&self) -> StateEstimate {
        self.estimate
    }
    /// The block's state (`x̃[k]` or `x_m[k]`).
    pub fn state(&self) -> &DVector<f64> {
        self.block.state()
    }
}

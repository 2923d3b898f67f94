//! The design parts of a [`DssController`] as plain data: what
//! [`Setup::controller`](crate::sim::Setup::controller) assembles from a design and
//! what an exported controller ([`crate::export`]) holds, so that a controller can be rebuilt
//! from them without any design step (no Riccati equation, no balanced truncation, no
//! discretization).
//!
//! [`ControllerParts::build`] only validates shapes and values and precomputes what the
//! constructors of the compensators precompute from their inputs (the filter coefficients
//! `e^{-ts/k}`, `e^{-l ts}`, the eigen-decomposition of `B_uᵀ B_u` of law (32), the coefficients of its exactly sampled
//! filters (28)); those are
//! deterministic functions of the parts, so two controllers built from bit-identical parts
//! step bit-identically.

use nalgebra::DMatrix;

use super::{ControllerError, ControllerKind, DssController, SourceParts, StateSource};
use crate::design::DiscreteController;
use crate::lti::DiscreteBlock;
use crate::nn::{
    BasisConfig, Compensator, CompositeCompensator, CompositeLaw, Guard, GuardParts,
    InverseCompensator, InverseLaw, LawConfig, NnCompensator, NnError, SigmoidBasis,
};

/// The compensator of an NN controller kind, as data.
// built once when a controller is made or loaded, never per sample: the size is immaterial
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum CompensatorParts {
    /// Law (18) or (32) ([`NnCompensator`]).
    Paper {
        /// The basis (16).
        basis: BasisConfig,
        /// Law (18) or (32) with its gains.
        law: LawConfig,
        /// `F` of (18)/(32), `nu x ny`.
        f: DMatrix<f64>,
        /// `A` of the closed loop (12), `nx x nx` (law (32); may be empty for (18)).
        a_cl: DMatrix<f64>,
        /// `B_u` of the closed loop (12), `nx x nu` (law (32); may be empty for (18)).
        b_u_cl: DMatrix<f64>,
        /// Law (32) in other coordinates of (12): the map `T` (`r x nx`) from (12)'s state to
        /// the coordinates of `a_cl`, `b_u_cl` (`r x r`, `r x nu`); `None`: (12)'s own.
        x_map: Option<DMatrix<f64>>,
        /// Initial weights `W(0)`, `N x nu`.
        w0: DMatrix<f64>,
    },
    /// The composite filtered-regressor law ([`CompositeCompensator`]).
    Composite {
        /// Basis and gains.
        law: CompositeLaw,
        /// The discrete regressor filter `(A_d, B_d, C)` of `G_yu` in real Schur coordinates
        /// ([`CompositeCompensator::regressor_filter`]).
        filter: (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
        /// The discrete strut-velocity model (velocity channels only).
        velocity: Option<DiscreteBlock>,
        /// Initial weights `W(0)`, `N x nu`.
        w0: DMatrix<f64>,
    },
    /// The adaptive inverse compensator on the target state ([`InverseCompensator`]).
    Inverse {
        /// Basis and gains.
        law: InverseLaw,
        /// The discrete regressor filter `(A_d, B_d, C)` of `G_yu` in real Schur coordinates.
        filter: (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
        /// Initial weights `W(0)`, `N x nu`.
        w0: DMatrix<f64>,
    },
}

/// Everything a [`DssController`] is built from.
#[derive(Debug, Clone)]
pub struct ControllerParts {
    /// The controller kind.
    pub kind: ControllerKind,
    /// The discretized controller (39) (with the sample period).
    pub linear: DiscreteController,
    /// The compensator (`None` for `lqr`).
    pub compensator: Option<CompensatorParts>,
    /// Largest accepted `‖W‖_F` of the compensator (> 0; `INFINITY`: no bound).
    pub weight_bound: f64,
    /// The state source of law (32).
    pub source: Option<SourceParts>,
    /// The guard of an adaptive kind (`[nn.guard] enabled`; `None`: unguarded).
    pub guard: Option<GuardParts>,
}

impl ControllerParts {
    /// Builds the controller: the compensator from its parts, then [`DssController::new`].
    ///
    /// # Errors
    /// [`ControllerError::Nn`] when the compensator cannot be built (invalid law or basis
    /// parameters, sizes, non-finite entries, initial weights of the wrong shape or beyond
    /// the bound), [`ControllerError::Parts`] when the parts do not fit each other.
    pub fn build(&self) -> Result<DssController, ControllerError> {
        let ts = self.linear.ts;
        let nd = self.linear.b_d.ncols();
        let nn = match &self.compensator {
            None => None,
            Some(CompensatorParts::Paper {
                basis,
                law,
                f,
                a_cl,
                b_u_cl,
                x_map,
                w0,
            }) => {
                let basis = SigmoidBasis::new(basis, nd).map_err(NnError::from)?;
                let mut c = NnCompensator::new(
                    &basis,
                    law,
                    f.clone(),
                    a_cl,
                    b_u_cl,
                    ts,
                    self.weight_bound,
                )?;
                if let Some(t) = x_map {
                    c.set_state_map(t)?;
                }
                // W(0) = 0 is the constructor's state; anything else (or a wrong shape,
                // which set_weights reports) is set
                if w0.shape() != c.weights().shape() || w0.iter().any(|&v| v != 0.0) {
                    c.set_weights(w0)?;
                }
                Some(Compensator::Paper(Box::new(c)))
            }
            Some(CompensatorParts::Composite {
                law,
                filter,
                velocity,
                w0,
            }) => {
                let mut c = CompositeCompensator::from_filter(
                    law,
                    nd,
                    (&filter.0, &filter.1, &filter.2),
                    velocity.as_ref(),
                    ts,
                    self.weight_bound,
                )?;
                let norm = w0.norm();
                if norm > self.weight_bound {
                    return Err(NnError::Config(crate::config::ConfigError::new(
                        "weight_bound",
                        format!(
                            "initial ||W||_F = {norm} exceeds the bound {}",
                            self.weight_bound
                        ),
                    ))
                    .into());
                }
                if w0.iter().any(|&v| v != 0.0) || w0.shape() != (c.n_basis(), c.n_outputs()) {
                    c.set_weights(w0)?;
                }
                Some(Compensator::Composite(Box::new(c)))
            }
            Some(CompensatorParts::Inverse { law, filter, w0 }) => {
                let mut c = InverseCompensator::from_filter(
                    law,
                    (&filter.0, &filter.1, &filter.2),
                    ts,
                    self.weight_bound,
                )?;
                if w0.iter().any(|&v| v != 0.0) || w0.shape() != (c.n_basis(), c.n_outputs()) {
                    c.set_weights(w0)?;
                }
                Some(Compensator::Inverse(Box::new(c)))
            }
        };
        let source = self.source.as_ref().map(StateSource::new);
        let ctrl = DssController::new(self.kind, &self.linear, nn, source)?;
        match &self.guard {
            None => Ok(ctrl),
            Some(g) => ctrl.with_guard(Guard::new(g, ts)?),
        }
    }
}

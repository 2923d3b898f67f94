//! Linear time-invariant numerics on nalgebra.
//!
//! - [`TimeBase`]: continuous time or discrete time with its sample period (never a bare float).
//! - `poly`: SISO polynomial transfer functions and their well-scaled realization.
//! - `statespace`: MIMO `StateSpace {A, B, C, D}` with interconnections and frequency response
//!   (the evaluation in `freq.rs`; small dense-matrix routines in `dense.rs`).
//! - `minreal`: removal of uncontrollable / unobservable parts.
//! - `discretize`: zero-order hold (augmented matrix exponential) and Tustin.
//! - `rk4`: a continuous block stepped by fixed-step RK4 with inputs at the stage times.
//! - `lyapunov`: Sylvester and Lyapunov equations (Bartels-Stewart).
//! - [`balred`]: Hankel singular values and square-root balanced truncation.
//! - [`riccati`]: continuous and discrete algebraic Riccati equations, `lqr`, `lqe`, `dlqr`, `dlqe`.
//! - [`margins`]: gain, phase, delay and disk margins of a SISO loop (`margin`, `diskmargin`).
//!
//! Conventions: frequencies in rad/s; polynomial coefficients highest power first (as
//! MATLAB and python-control); matrices are `nalgebra::DMatrix<f64>`.

mod balred;
mod block;
pub(crate) mod dense;
mod discretize;
pub(crate) mod error;
mod freq;
pub(crate) mod kernel;
mod lyapunov;
mod margins;
mod minreal;
mod poly;
pub mod riccati;
mod rk4;
mod sampled;
mod schur;
mod statespace;

pub use balred::{Balanced, HSV_ZERO_TOL, balred, hsvd, order_for_tolerance};
pub use discretize::{Discretization, ZOH_NORM_LIMIT, zoh_matrices};
pub use lyapunov::{
    RESIDUAL_TOL, dlyap, dlyap_residual, lyap, lyap_residual, sylvester, sylvester_residual,
};
pub use margins::{
    DiskMargin, GainCrossover, MarginError, Margins, PhaseCrossover, closed_loop_poles,
    disk_margin, margins,
};
pub use poly::{Poly, TransferFunction};
pub use sampled::{SampledCost, sampled_cost, sampled_noise};
pub use schur::real_schur;
pub use statespace::FeedbackSign;

pub use block::DiscreteBlock;
pub use error::LtiError;
pub use rk4::Rk4Block;
pub use statespace::{StateSpace, TimeBase};

//! Controller design for a DSS (Sec. III-A, IV-A).
//!
//! Data flow: [`DssPlant`] (`G0, G1, G2`, eq. (1)) -> [`Augmented`] (eq. (36)) ->
//! [`LqgDesign`] (LQR gain `K`, Kalman gain `L`, controller-observer (37)-(39)) ->
//! [`ClosedLoop`] (eq. (12)) with its Lyapunov matrix `P` and the matching matrix `F` used by
//! the NN laws (18) and (32).

mod closed_loop;
mod dss;
mod error;
mod lqg;

pub use closed_loop::{ClosedLoop, FChoice, MatchingF};
pub use dss::{Augmented, DssPlant};
pub use error::DesignError;
pub use lqg::{DesignWeights, DiscreteController, LqgDesign};

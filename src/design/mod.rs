//! Controller design for a DSS (Sec. III-A, IV-A).
//!
//! Data flow: [`DssPlant`] (`G0, G1, G2`, eq. (1)) -> [`Augmented`] (eq. (36)) ->
//! [`LqgDesign`] (LQR gain `K`, Kalman gain `L`, controller-observer (37)-(39)) ->
//! [`ClosedLoop`] (eq. (12)) with its Lyapunov matrix `P` and the matching matrix `F` used by
//! the NN laws (18) and (32); the state sources of law (32) (observer of (12), design model
//! (36)) in [`ClosedLoop::observer`] and [`LqgDesign::design_model`]; the coordinates of
//! (12) law (32) works in and the residuals of Theorem 2's assumptions in
//! [`ClosedLoop::law_coordinates`]; the loop-at-a-time
//! stability margins of the feedback loop `K_y Gu` in [`LoopMargins`]; the discrete design's
//! own cost and the H2 norm of `d -> y` of any strictly proper controller on its sampled
//! problem in [`SampledLqProblem`].

mod closed_loop;
mod coordinates;
mod discrete;
mod dss;
mod error;
mod lq_eval;
mod lqg;
mod margins;
mod observer;

pub use closed_loop::{ClosedLoop, FChoice, MatchingF};
pub use coordinates::{LawCoordinates, MINIMAL_HSV_TOL, Realization, disturbance_residual};
pub use discrete::DiscreteLqgDesign;
pub use dss::{Augmented, DssPlant};
pub use error::DesignError;
pub use lq_eval::{LqCost, SampledLqProblem};
pub use lqg::{
    DesignMethod, DesignWeights, DiscreteController, LqgDesign, MAX_DESIGN_DELAY_SAMPLES,
};
pub use margins::{BreakPoint, LoopMargins, LoopMarginsError, broken_loop, loop_transfer};

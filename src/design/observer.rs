//! State sources for law (32): where the closed-loop state `x = [x_p; x̂]` of (12) comes from.
//!
//! Law (32) needs `x`, which is not measured on a rig. Two continuous-time models provide it,
//! ZOH-discretized by the caller when continuous (the sample loop holds its inputs over a
//! sample):
//!
//! - [`ClosedLoop::observer`]: a Kalman observer of (12),
//!   `x̃' = (A - L_o C) x̃ + B_d d + B_u (-u_f) + L_o y`, inputs `[d; -u_f; y]`, output `x̃`;
//!   for the discrete loop of the discrete design the Kalman predictor
//!   `x̃[k+1] = (A - L_o C) x̃[k] + B_d d[k] + B_u (-u_f[k]) + L_o y[k]` with the intensities
//!   mapped to the sample time (`qn / ts`, `rn / ts`, as in [`crate::design::DiscreteLqgDesign`]).
//!   The process noise enters through `B_u`, where (15) puts the uncertainty (intensity
//!   `kalman_qn I`), the measurement noise has intensity `kalman_rn I`: the weights of the
//!   controller's own Kalman filter (Sec. IV-A).
//! - [`LqgDesign::design_model`]: the design model (36) itself,
//!   `x_p' = Abar x_p + Bbar_u u + Bbar_d d`, inputs `[u; d]`, output `x_p` (the `model-state`
//!   option: the true plant state of (12) only as far as the rig is the design model).

use nalgebra::DMatrix;

use super::{ClosedLoop, DesignError, DesignWeights, LqgDesign};
use crate::lti::riccati::{dlqe, lqe};
use crate::lti::{StateSpace, TimeBase};

impl ClosedLoop {
    /// The continuous Kalman observer of (12) with inputs `[d; -u_f; y]` and the full state
    /// `x̃` as output (module docs), with the Kalman weights of `w`.
    ///
    /// # Errors
    /// [`DesignError::Kalman`] when the filter Riccati equation fails, [`DesignError::Lti`]
    /// when the realization is inconsistent.
    pub fn observer(&self, w: &DesignWeights) -> Result<StateSpace, DesignError> {
        let (nx, nu, nd, ny) = (
            self.n_states(),
            self.b_u.ncols(),
            self.b_d.ncols(),
            self.c.nrows(),
        );
        let (qn, rn) = (
            DMatrix::identity(nu, nu) * w.kalman_qn,
            DMatrix::identity(ny, ny) * w.kalman_rn,
        );
        let gain = match self.time_base {
            TimeBase::Continuous => {
                lqe(&self.a, &self.b_u, &self.c, &qn, &rn)
                    .map_err(DesignError::Kalman)?
                    .l
            }
            // the intensities mapped to the sample time as in the discrete design
            TimeBase::Discrete { ts } => {
                dlqe(&self.a, &self.b_u, &self.c, &(qn / ts), &(rn / ts))
                    .map_err(DesignError::Kalman)?
                    .l
            }
        };
        let mut b = DMatrix::zeros(nx, nd + nu + ny);
        b.view_mut((0, 0), (nx, nd)).copy_from(&self.b_d);
        b.view_mut((0, nd), (nx, nu)).copy_from(&self.b_u);
        b.view_mut((0, nd + nu), (nx, ny)).copy_from(&gain);
        StateSpace::new(
            &self.a - &gain * &self.c,
            b,
            DMatrix::identity(nx, nx),
            DMatrix::zeros(nx, nd + nu + ny),
            self.time_base,
        )
        .map_err(DesignError::lti("observer of (12)"))
    }
}

impl LqgDesign {
    /// The design model (36) driven by `[u; d]`, with the full state `x_p` as output.
    ///
    /// # Errors
    /// [`DesignError::Lti`] when the realization is inconsistent.
    pub fn design_model(&self) -> Result<StateSpace, DesignError> {
        let aug = self.augmented();
        let (n, nu, nd) = (aug.n_states(), aug.b_u.ncols(), aug.b_d.ncols());
        let mut b = DMatrix::zeros(n, nu + nd);
        b.view_mut((0, 0), (n, nu)).copy_from(&aug.b_u);
        b.view_mut((0, nu), (n, nd)).copy_from(&aug.b_d);
        StateSpace::new(
            aug.a.clone(),
            b,
            DMatrix::identity(n, n),
            DMatrix::zeros(n, nu + nd),
            TimeBase::Continuous,
        )
        .map_err(DesignError::lti("design model (36)"))
    }
}

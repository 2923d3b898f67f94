//! A discrete-time LTI block stepped in place: `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`.

use nalgebra::{DMatrix, DVector};

use super::discretize::Discretization;
use super::{LtiError, StateSpace};

/// A discrete LTI system with its state and a scratch vector: stepping allocates nothing.
#[derive(Debug, Clone)]
pub struct DiscreteBlock {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    x: DVector<f64>,
    next: DVector<f64>,
}

impl DiscreteBlock {
    /// ZOH discretization of a continuous system at `ts` (exact for inputs held over a sample).
    pub fn zoh(sys: &StateSpace, ts: f64) -> Result<Self, LtiError> {
        let (a, b, c, d) = sys.c2d(ts, Discretization::Zoh)?.into_parts();
        Ok(Self::from_matrices(a, b, c, d))
    }

    /// From discrete matrices (shapes must agree).
    pub fn from_matrices(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Self {
        let n = a.nrows();
        Self {
            a,
            b,
            c,
            d,
            x: DVector::zeros(n),
            next: DVector::zeros(n),
        }
    }

    /// The state matrix `A` (discrete).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// The input matrix `B` (discrete).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// The state.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }
    /// Number of inputs.
    pub fn ninputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn noutputs(&self) -> usize {
        self.c.nrows()
    }
    /// Sets the state to zero.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }
    /// `y = C x + D u` for the current state.
    pub fn output(&self, u: &DVector<f64>, y: &mut DVector<f64>) {
        y.gemv(1.0, &self.c, &self.x, 0.0);
        y.gemv(1.0, &self.d, u, 1.0);
    }
    /// `x <- A x + B u`.
    pub fn advance(&mut self, u: &DVector<f64>) {
        self.next.gemv(1.0, &self.a, &self.x, 0.0);
        self.next.gemv(1.0, &self.b, u, 1.0);
        std::mem::swap(&mut self.x, &mut self.next);
    }
    /// True when every state entry is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().all(|v| v.is_finite())
    }
}

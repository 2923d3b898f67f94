//! A discrete-time LTI block stepped in place, the one per-sample LTI object of the crate:
//! `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]`.
//!
//! Every per-sample linear system (the numerical substructure, the observer of (12), the
//! design model (36) of the `model-state` option, the `dss-linear` truth, the composite law's
//! strut-velocity model) is one of these. The products run through `kernel::gemv_acc`, whose
//! summation order is nalgebra's `gemv` (term by term, column by column), so the results are
//! bit-identical to successive `gemv` calls; stepping allocates nothing.

use nalgebra::{DMatrix, DVector};

use super::discretize::Discretization;
use super::kernel::gemv_acc;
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
    ///
    /// # Errors
    /// As [`StateSpace::c2d`].
    pub fn zoh(sys: &StateSpace, ts: f64) -> Result<Self, LtiError> {
        let (a, b, c, d) = sys.c2d(ts, Discretization::Zoh)?.into_parts();
        Ok(Self::from_matrices(a, b, c, d))
    }

    /// From discrete matrices.
    ///
    /// # Panics
    /// When the shapes do not agree (`A` square, `B`, `C`, `D` conformal): a programmer error.
    pub fn from_matrices(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Self {
        let n = a.nrows();
        assert!(
            a.ncols() == n
                && b.nrows() == n
                && c.ncols() == n
                && d.nrows() == c.nrows()
                && d.ncols() == b.ncols(),
            "DiscreteBlock: A {}x{}, B {}x{}, C {}x{}, D {}x{} do not agree",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            c.nrows(),
            c.ncols(),
            d.nrows(),
            d.ncols()
        );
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
    /// The output matrix `C`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// The feedthrough `D`.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// The state `x[k]`.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }
    /// Sets the state to zero.
    pub fn reset(&mut self) {
        self.x.fill(0.0);
    }
    /// `y = C x + D u` for the current state (`u`: `n_inputs`, `y`: `n_outputs`).
    pub fn output(&self, u: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        gemv_acc(
            y,
            &[
                (1.0, self.c.as_slice(), self.x.as_slice()),
                (1.0, self.d.as_slice(), u),
            ],
        );
    }
    /// `y = C x`: the output of a strictly proper block, without the `D u` term.
    pub fn state_output(&self, y: &mut [f64]) {
        y.fill(0.0);
        gemv_acc(y, &[(1.0, self.c.as_slice(), self.x.as_slice())]);
    }
    /// `x <- A x + B u`.
    pub fn advance(&mut self, u: &[f64]) {
        self.next_state(u);
        std::mem::swap(&mut self.x, &mut self.next);
    }
    /// Computes the next state `A x + B u` without committing it and returns whether every
    /// entry is finite; [`commit`](Self::commit) then makes it the state. Lets a caller
    /// advance several blocks only when all of them stay finite.
    pub fn stage(&mut self, u: &[f64]) -> bool {
        self.next_state(u);
        self.next.iter().all(|v| v.is_finite())
    }
    /// Makes the state computed by the last [`stage`](Self::stage) the current one.
    pub fn commit(&mut self) {
        std::mem::swap(&mut self.x, &mut self.next);
    }
    /// The next state `A x + B u` into the scratch vector, not committed.
    fn next_state(&mut self, u: &[f64]) {
        let next = self.next.as_mut_slice();
        next.fill(0.0);
        gemv_acc(
            next,
            &[
                (1.0, self.a.as_slice(), self.x.as_slice()),
                (1.0, self.b.as_slice(), u),
            ],
        );
    }
    /// True when every state entry is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().all(|v| v.is_finite())
    }
}

//! The generalized DSS framework of Fig. 1 and its augmented realization (36).
//!
//! `y = z1 - z2 = G1 d - G0 u - G2 u` (eq. (1)). With `Gi ~ (Ai, Bi, Ci, 0)` strictly proper,
//! eq. (36): `x = [x0; x1; x2]`, `Abar = blkdiag(A0, A1, A2)`, `Bbar_u = [B0; 0; B2]`,
//! `Bbar_d = [0; B1; 0]`, `Cbar = [-C0, C1, -C2]`. The states `x1` are not reachable from `u`:
//! the pair `(Abar, Bbar_u)` is only stabilizable (it is when `G1` is stable).

use nalgebra::DMatrix;

use super::DesignError;
use crate::lti::{StateSpace, TimeBase};

/// The three blocks of a DSS (Fig. 1), continuous time, strictly proper.
#[derive(Debug, Clone)]
pub struct DssPlant {
    g0: StateSpace,
    g1: StateSpace,
    g2: StateSpace,
}

/// The augmented realization (36) with the block sizes of `x0, x1, x2`.
#[derive(Debug, Clone, PartialEq)]
pub struct Augmented {
    /// `Abar`, n x n.
    pub a: DMatrix<f64>,
    /// `Bbar_u`, n x nu.
    pub b_u: DMatrix<f64>,
    /// `Bbar_d`, n x nd.
    pub b_d: DMatrix<f64>,
    /// `Cbar`, ny x n.
    pub c: DMatrix<f64>,
    /// State counts of `x0, x1, x2`.
    pub block_sizes: [usize; 3],
}

impl Augmented {
    /// Number of states `n = n0 + n1 + n2`.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of control inputs.
    pub fn n_inputs(&self) -> usize {
        self.b_u.ncols()
    }
    /// Number of excitation inputs.
    pub fn n_excitations(&self) -> usize {
        self.b_d.ncols()
    }
    /// Number of DSS error outputs.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }
}

impl DssPlant {
    /// Checks the blocks: continuous, strictly proper (`D = 0`), `G1` is ny x nd,
    /// `G0` and `G2` are ny x nu.
    ///
    /// # Errors
    /// [`DesignError::Block`] naming the block and the problem.
    pub fn new(g0: StateSpace, g1: StateSpace, g2: StateSpace) -> Result<Self, DesignError> {
        for (name, g) in [("G0", &g0), ("G1", &g1), ("G2", &g2)] {
            if g.time() != TimeBase::Continuous {
                return Err(DesignError::Block {
                    block: name,
                    problem: "must be a continuous-time system".into(),
                });
            }
            if g.d().iter().any(|v| *v != 0.0) {
                return Err(DesignError::Block {
                    block: name,
                    problem: "must be strictly proper (D = 0), as Sec. IV-A assumes".into(),
                });
            }
        }
        let ny = g1.n_outputs();
        for (name, g) in [("G0", &g0), ("G2", &g2)] {
            if g.n_outputs() != ny {
                return Err(DesignError::Block {
                    block: name,
                    problem: format!("has {} outputs but G1 has {ny}", g.n_outputs()),
                });
            }
        }
        if g0.n_inputs() != g2.n_inputs() {
            return Err(DesignError::Block {
                block: "G2",
                problem: format!(
                    "has {} inputs but G0 has {} (both are driven by u)",
                    g2.n_inputs(),
                    g0.n_inputs()
                ),
            });
        }
        Ok(Self { g0, g1, g2 })
    }

    /// `G0`.
    pub fn g0(&self) -> &StateSpace {
        &self.g0
    }
    /// `G1`.
    pub fn g1(&self) -> &StateSpace {
        &self.g1
    }
    /// `G2`.
    pub fn g2(&self) -> &StateSpace {
        &self.g2
    }
    /// `Gu = G0 + G2`: the channel from `u` to `-y` (eq. (11)).
    pub fn gu(&self) -> Result<StateSpace, DesignError> {
        self.g0
            .parallel(&self.g2)
            .map_err(DesignError::lti("Gu = G0 + G2"))
    }

    /// The augmented realization (36).
    pub fn augmented(&self) -> Augmented {
        let (n0, n1, n2) = (self.g0.n_states(), self.g1.n_states(), self.g2.n_states());
        let n = n0 + n1 + n2;
        let (nu, nd, ny) = (self.g0.n_inputs(), self.g1.n_inputs(), self.g1.n_outputs());
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (n0, n0)).copy_from(self.g0.a());
        a.view_mut((n0, n0), (n1, n1)).copy_from(self.g1.a());
        a.view_mut((n0 + n1, n0 + n1), (n2, n2))
            .copy_from(self.g2.a());
        let mut b_u = DMatrix::zeros(n, nu);
        b_u.view_mut((0, 0), (n0, nu)).copy_from(self.g0.b());
        b_u.view_mut((n0 + n1, 0), (n2, nu)).copy_from(self.g2.b());
        let mut b_d = DMatrix::zeros(n, nd);
        b_d.view_mut((n0, 0), (n1, nd)).copy_from(self.g1.b());
        let mut c = DMatrix::zeros(ny, n);
        c.view_mut((0, 0), (ny, n0)).copy_from(&(-self.g0.c()));
        c.view_mut((0, n0), (ny, n1)).copy_from(self.g1.c());
        c.view_mut((0, n0 + n1), (ny, n2))
            .copy_from(&(-self.g2.c()));
        Augmented {
            a,
            b_u,
            b_d,
            c,
            block_sizes: [n0, n1, n2],
        }
    }
}

//! The closed loop (12) of the LQG-controlled DSS, seen from the NN compensator.
//!
//! Plant (36) `x_p' = Abar x_p + Bbar_u u + Bbar_d d`, `y = Cbar x_p`; controller (39)
//! `x̂' = A_c x̂ + Bbar_d d + L y`; control `u = -K x̂ + u_f` (Fig. 5: the NN output is added
//! after the linear controller, which does not see it). With `x = [x_p; x̂]` and the input
//! `-u_f` as in eq. (12), `x' = A x + B_u (-u_f) + B_d d`, `y = C x`:
//!
//! ```text
//! A = [[Abar, -Bbar_u K], [L Cbar, A_c]],  B_u = [[-Bbar_u], [0]],
//! B_d = [[Bbar_d], [Bbar_d]],              C = [Cbar, 0].
//! ```
//!
//! Its transfer matrix is `G_CL = [(I + Gu Ky)⁻¹ G_d, (I + Gu Ky)⁻¹ Gu]` with
//! `G_d = G1 - Gu K_d` (eq. (11)). Assumption 1 (A Hurwitz) is checked; `P` solves
//! `Aᵀ P + P A = -Q` (Remark 1), and `F` is the matching matrix of law (18): ideally
//! `P B_u = Cᵀ Fᵀ`, which generally has no exact solution (it is an SPR-type condition).

use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::{DesignError, LqgDesign};
use crate::config::human;
use crate::lti::{StateSpace, TimeBase};
use crate::lti::{dlyap, lyap};

/// The closed loop (12).
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    /// `A`, 2n x 2n, Hurwitz (continuous) or Schur (discrete), checked.
    pub a: DMatrix<f64>,
    /// `B_u`, input matrix of `-u_f`.
    pub b_u: DMatrix<f64>,
    /// `B_d`, input matrix of `d`.
    pub b_d: DMatrix<f64>,
    /// `C`, output `y`.
    pub c: DMatrix<f64>,
    /// Number of plant states n (the controller has n more).
    pub n_plant: usize,
    /// Continuous (the paper's design) or discrete with the sample time (the discrete,
    /// delay-aware design: `x[k+1] = A x[k] + B_u (-u_f[k]) + B_d d[k]`).
    pub time_base: TimeBase,
    poles: Vec<Complex<f64>>,
}

/// How the matching matrix `F` (nu x ny) of laws (18) and (32) is chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FChoice {
    /// `F = gain I` (needs nu = ny). With `C B_u > 0` (here `C B_u = 43.6 I`) the gradient
    /// term of (18) then pushes `u_f` the right way at high frequency.
    Identity {
        /// The scalar gain.
        gain: f64,
    },
    /// A user-given matrix, rows of length ny.
    Explicit {
        /// Row-major entries.
        rows: Vec<Vec<f64>>,
    },
    /// Least squares: `F = argmin ‖P B_u - Cᵀ Fᵀ‖_F`.
    LeastSquares,
}

impl Default for FChoice {
    fn default() -> Self {
        FChoice::Identity { gain: 1.0 }
    }
}

/// A matching matrix with its residual `‖P B_u - Cᵀ Fᵀ‖_F / ‖P B_u‖_F`.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchingF {
    /// `F`, nu x ny.
    pub f: DMatrix<f64>,
    /// Relative residual of the matching condition `P B_u = Cᵀ Fᵀ`.
    pub residual: f64,
}

impl ClosedLoop {
    /// Builds (12) from a design and checks Assumption 1.
    ///
    /// # Errors
    /// [`DesignError::Assumption1`] if `A` is not Hurwitz; [`DesignError::Lti`] if its
    /// eigenvalues cannot be computed.
    pub fn new(design: &LqgDesign) -> Result<Self, DesignError> {
        let aug = design.augmented();
        let n = aug.n_states();
        let (nu, nd, ny) = (aug.n_inputs(), aug.n_excitations(), aug.n_outputs());
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, 0), (n, n)).copy_from(&aug.a);
        a.view_mut((0, n), (n, n))
            .copy_from(&(-(&aug.b_u * design.k())));
        a.view_mut((n, 0), (n, n)).copy_from(&(design.l() * &aug.c));
        a.view_mut((n, n), (n, n)).copy_from(design.a_c());
        let mut b_u = DMatrix::zeros(2 * n, nu);
        b_u.view_mut((0, 0), (n, nu)).copy_from(&(-&aug.b_u));
        let mut b_d = DMatrix::zeros(2 * n, nd);
        b_d.view_mut((0, 0), (n, nd)).copy_from(&aug.b_d);
        b_d.view_mut((n, 0), (n, nd)).copy_from(&aug.b_d);
        let mut c = DMatrix::zeros(ny, 2 * n);
        c.view_mut((0, 0), (ny, n)).copy_from(&aug.c);
        Self::from_parts(a, b_u, b_d, c, n, TimeBase::Continuous)
    }

    /// (12) from its matrices (the plant part first, `n_plant` states, then the controller's),
    /// checking Assumption 1 in its time base: `A` Hurwitz (continuous) or Schur, all poles
    /// inside the unit circle (discrete).
    ///
    /// # Errors
    /// [`DesignError::Assumption1`] (with the largest real part, or the largest modulus minus
    /// one for a discrete loop), [`DesignError::Lti`] for inconsistent shapes or failed
    /// eigenvalues.
    pub fn from_parts(
        a: DMatrix<f64>,
        b_u: DMatrix<f64>,
        b_d: DMatrix<f64>,
        c: DMatrix<f64>,
        n_plant: usize,
        time_base: TimeBase,
    ) -> Result<Self, DesignError> {
        let (ny, nu) = (c.nrows(), b_u.ncols());
        let sys = StateSpace::new(
            a.clone(),
            b_u.clone(),
            c.clone(),
            DMatrix::zeros(ny, nu),
            time_base,
        )
        .map_err(DesignError::lti("closed loop (12)"))?;
        let poles = sys.poles().map_err(DesignError::lti("closed-loop poles"))?;
        let margin = |p: &Complex<f64>| match time_base {
            TimeBase::Continuous => p.re,
            TimeBase::Discrete { .. } => p.norm() - 1.0,
        };
        let max_real_part = poles.iter().map(margin).fold(f64::NEG_INFINITY, f64::max);
        if max_real_part.is_nan() || max_real_part >= 0.0 {
            return Err(DesignError::Assumption1 { max_real_part });
        }
        Ok(Self {
            a,
            b_u,
            b_d,
            c,
            n_plant,
            time_base,
            poles,
        })
    }

    /// Number of closed-loop states.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Channel counts `(n_d, n_y, n_u)`: excitations, DSS errors, controls.
    pub fn channels(&self) -> (usize, usize, usize) {
        (self.b_d.ncols(), self.c.nrows(), self.b_u.ncols())
    }
    /// Closed-loop poles (all with negative real part).
    pub fn poles(&self) -> &[Complex<f64>] {
        &self.poles
    }

    fn ss(&self, b: &DMatrix<f64>) -> StateSpace {
        StateSpace::new(
            self.a.clone(),
            b.clone(),
            self.c.clone(),
            DMatrix::zeros(self.c.nrows(), b.ncols()),
            self.time_base,
        )
        .expect("closed-loop matrices have consistent shapes by construction")
    }
    /// `(A, B_d, C, 0)`: from `d` to `y`, `(I + Gu Ky)⁻¹ G_d`.
    pub fn g_yd(&self) -> StateSpace {
        self.ss(&self.b_d)
    }
    /// `(A, B_u, C, 0)`: from `-u_f` to `y`, `(I + Gu Ky)⁻¹ Gu`.
    pub fn g_y_neg_uf(&self) -> StateSpace {
        self.ss(&self.b_u)
    }

    /// `P` solving `Aᵀ P + P A = -Q` (Remark 1), or for a discrete loop the Stein equation
    /// `Aᵀ P A - P = -Q` (the discrete Lyapunov function `V = xᵀ P x` decreasing along the
    /// loop); `q = None` means `Q = I`.
    ///
    /// # Errors
    /// [`DesignError::Lti`] if the Lyapunov solver fails its residual check.
    pub fn lyapunov_p(&self, q: Option<&DMatrix<f64>>) -> Result<DMatrix<f64>, DesignError> {
        let n = self.n_states();
        let eye = DMatrix::identity(n, n);
        let q = q.unwrap_or(&eye);
        match self.time_base {
            TimeBase::Continuous => lyap(&self.a.transpose(), q),
            TimeBase::Discrete { .. } => dlyap(&self.a.transpose(), q),
        }
        .map_err(DesignError::lti("Lyapunov P of (12)"))
    }

    /// The closed loop as the continuous-time rate model the NN laws (18), (32) are written
    /// for, `x' = A x + B_u (-u_f) + B_d d`: the loop's own `(A, B_u)` when it is continuous;
    /// for a discrete loop the difference quotient over one sample,
    /// `A = (A_d - I) / ts`, `B_u = B_ud / ts`, so that `x[k+1] - x[k] = ts (A x[k] + B_u v[k])`
    /// holds exactly at the sampling instants. Defined with delay states too (a pole at
    /// `z = 0` maps to `-1/ts`), where a matrix logarithm is not.
    pub fn rate_model(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        match self.time_base {
            TimeBase::Continuous => (self.a.clone(), self.b_u.clone()),
            TimeBase::Discrete { ts } => {
                let n = self.n_states();
                ((&self.a - DMatrix::identity(n, n)) / ts, &self.b_u / ts)
            }
        }
    }

    /// The matching matrix `F` chosen by `choice`, with the residual of `P B_u = Cᵀ Fᵀ`.
    ///
    /// # Errors
    /// [`DesignError::MatchingF`] for a wrong-shaped or non-finite explicit matrix, or
    /// `Identity` with nu != ny; [`DesignError::Lti`] if `P` cannot be computed.
    pub fn matching_f(&self, p: &DMatrix<f64>, choice: &FChoice) -> Result<MatchingF, DesignError> {
        let (nu, ny) = (self.b_u.ncols(), self.c.nrows());
        // a discrete loop is matched through its rate model's B_u (see `rate_model`)
        let pb = match self.time_base {
            TimeBase::Continuous => p * &self.b_u,
            TimeBase::Discrete { ts } => p * (&self.b_u / ts),
        };
        let f = match choice {
            FChoice::Identity { gain } => {
                if nu != ny {
                    return Err(DesignError::MatchingF(format!(
                        "`identity` needs as many inputs as outputs (nu = {nu}, ny = {ny})"
                    )));
                }
                if !gain.is_finite() {
                    return Err(DesignError::MatchingF(format!(
                        "gain must be finite, got {}",
                        human(*gain)
                    )));
                }
                DMatrix::identity(nu, ny) * *gain
            }
            FChoice::Explicit { rows } => {
                if rows.len() != nu || rows.iter().any(|r| r.len() != ny) {
                    return Err(DesignError::MatchingF(format!(
                        "explicit F must be {nu} rows of {ny} entries"
                    )));
                }
                if rows.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(DesignError::MatchingF("entries must be finite".into()));
                }
                DMatrix::from_fn(nu, ny, |i, j| rows[i][j])
            }
            FChoice::LeastSquares => {
                // min ‖Cᵀ X - P B_u‖ over X = Fᵀ (ny x nu).
                let ct = self.c.transpose();
                let svd = ct.svd(true, true);
                let x = svd
                    .solve(&pb, 1e-12 * svd.singular_values.max())
                    .map_err(|e| DesignError::MatchingF(format!("least squares failed: {e}")))?;
                x.transpose()
            }
        };
        let residual = (&pb - self.c.transpose() * f.transpose()).norm() / pb.norm();
        Ok(MatchingF { f, residual })
    }
}

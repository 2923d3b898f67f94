//! A strictly proper discrete controller evaluated on the sampled LQG problem of the
//! discrete design ([`DiscreteLqgDesign::lq_problem`](super::DiscreteLqgDesign::lq_problem)),
//! by Stein equations (discrete Lyapunov, [`crate::lti::dlyap`]), not by
//! simulation: the stationary expected value of the design's own cost, and the H2 norm of
//! the `d -> y` channel.
//!
//! # The problem
//! ```text
//! x[k+1] = Φ x[k] + Γ u[k] + Γ_d d[k] + w[k],   y[k] = C x[k] + v[k],
//! E[w wᵀ] = W,   E[v vᵀ] = V,   w, v white, independent of each other,
//! stage cost  ℓ[k] = x[k]ᵀ Q x[k] + 2 x[k]ᵀ N u[k] + u[k]ᵀ R u[k]
//! ```
//! For the discrete design `x` is the delay-augmented state `x_a`, `(Q, N, R)` the exact
//! sampled weights of the continuous cost `∫ (q yᵀy + r u_pᵀu_p) dt` (Van Loan,
//! [`crate::lti::sampled`]; with delay the plant's input `u_p` is a buffer state, so its
//! weights are in `Q` and `N = 0`), `W` the sampled process noise on the plant states and
//! `V = (rn / ts) I`, independent of `w` as the design models them (see
//! [`super::DiscreteLqgDesign`]). The cost omits the constant that
//! the noise adds between the sampling instants (`∫ tr(q Cᵀ C Σ(t)) dt` of the intra-sample
//! covariance): it is the same for every controller.
//!
//! # The controller and the loop
//! A strictly proper controller `ξ[k+1] = A_k ξ[k] + B_kd d[k] + B_ky y[k]`,
//! `u[k] = C_k ξ[k]` ([`DiscreteController`]: the discrete design's, or the ZOH-discretized
//! continuous one) gives, with `z = [x; ξ]`,
//!
//! ```text
//! z[k+1] = A_z z[k] + B_zn [w; v] + B_zd d[k],   A_z = [[Φ, Γ C_k], [B_ky C, A_k]],
//! B_zn [w; v] = [w; B_ky v],   B_zd = [Γ_d; B_kd],   y = C_z z + v,   C_z = [C, 0].
//! ```
//!
//! # Cost
//! With `d = 0` the stationary covariance `X = E[z zᵀ]` solves the Stein equation
//! `X = A_z X A_zᵀ + blockdiag(W, B_ky V B_kyᵀ)` (`A_z` checked Schur), and with
//! `M = blockdiag(I, C_k)` (`[x; u] = M z`)
//!
//! ```text
//! J = lim E[ℓ[k]] = tr(Mᵀ [[Q, N], [Nᵀ, R]] M X)    (per sample; J / ts per second).
//! ```
//!
//! For any stabilizing causal `u[k]` independent of `w[k]` (every strictly proper
//! controller), `J = tr(S W) + E[(u + K x)ᵀ (R + Γᵀ S Γ) (u + K x)]` with `S`, `K` the
//! discrete LQR's Riccati solution and gain (completion of squares with `V(x) = xᵀ S x`); for
//! the LQG controller `u = -K x̂` with the Kalman predictor this is
//! `J* = tr(S W) + tr(Kᵀ (R + Γᵀ S Γ) K P)` (`P` the a-priori error covariance), the least
//! `J` of all such controllers. `tests/design/lq_eval.rs` checks the Stein value against
//! this closed form.
//!
//! # Cost of `d` pulses
//! `d` is not in the noise model, and on the design model no noise reaches the states `d`
//! drives through `G1` (`x1` of (36): `Bbar_u` has no `x1` rows), so the predictor's `x1`
//! rows are zero, `x̂1 = 0` under noise and `J` does not depend on the `x1` columns of `K`,
//! i.e. on the feedforward `K_d`. What `K_d` is optimal for is the cost of the response to
//! a pulse `d[0] = e_j` ([`SampledLqProblem::d_pulse_cost`]): `tr(Mᵀ [[Q, N], [Nᵀ, R]] M P_d)`
//! with the Gramian `P_d` below, `tr(Γ_dᵀ S Γ_d)` for the discrete design and not less for
//! any other controller whose `u[k]` uses `d` and `y` up to `k - 1`.
//!
//! # H2 norm of `d -> y`
//! `‖G_yd‖₂² = tr(C_z P_d C_zᵀ)` with `P_d = A_z P_d A_zᵀ + B_zd B_zdᵀ` (no feedthrough: both
//! the plant and the controller are strictly proper in `d`). Normalization: each channel
//! `d_j[k]` a white sequence of unit variance (1 m²) held over the sample, so `‖G_yd‖₂²`
//! (dimensionless, m² of `y` per m² of `d`) is the stationary `E[yᵀ y]` per sample of the
//! noise-free `y`, and equals `Σ_k ‖h_k‖_F²`, the energy of the pulse responses
//! `h_k = C_z A_zᵏ B_zd`. For band-limited white noise of intensity `σ²` (m² s, variance
//! `σ² / ts` per sample) the ISE grows by `(σ² / ts) ‖G_yd‖₂²` per second. A narrow-band
//! excitation sees `|G_yd|` in its band instead ([`SampledLqProblem::g_yd`] gives the
//! channel for its frequency response).

use nalgebra::DMatrix;

use super::{DesignError, DiscreteController};
use crate::lti::dlyap;
use crate::lti::{StateSpace, TimeBase};

/// The sampled LQG problem of the discrete design (module docs): model, cost, noise.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLqProblem {
    /// `Φ` (n x n).
    pub phi: DMatrix<f64>,
    /// `Γ`, input matrix of `u` (n x nu).
    pub gamma_u: DMatrix<f64>,
    /// `Γ_d`, input matrix of `d` (n x nd).
    pub gamma_d: DMatrix<f64>,
    /// `C` (ny x n).
    pub c: DMatrix<f64>,
    /// State weight `Q` (n x n, symmetric).
    pub q: DMatrix<f64>,
    /// Cross weight `N` (n x nu).
    pub n: DMatrix<f64>,
    /// Input weight `R` (nu x nu, symmetric).
    pub r: DMatrix<f64>,
    /// Process-noise covariance `W` (n x n).
    pub w: DMatrix<f64>,
    /// Measurement-noise covariance `V` (ny x ny).
    pub v: DMatrix<f64>,
    /// Sample time (s).
    pub ts: f64,
}

/// The stationary expected stage cost of a controller on a [`SampledLqProblem`], split by
/// term (module docs); `total = state + cross + input`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqCost {
    /// `E[ℓ]`, per sample.
    pub total: f64,
    /// `E[xᵀ Q x]`.
    pub state: f64,
    /// `E[2 xᵀ N u]`.
    pub cross: f64,
    /// `E[uᵀ R u]`.
    pub input: f64,
}

impl SampledLqProblem {
    /// `(n, nu, nd, ny)`.
    fn dims(&self) -> (usize, usize, usize, usize) {
        (
            self.phi.nrows(),
            self.gamma_u.ncols(),
            self.gamma_d.ncols(),
            self.c.nrows(),
        )
    }

    /// The closed loop's `A_z` of `ctrl` on this model (module docs), checked Schur.
    ///
    /// # Errors
    /// [`DesignError::Lti`] when the controller's shapes do not fit the problem,
    /// [`DesignError::Assumption1`] (largest pole modulus minus one) when the loop is not
    /// Schur stable.
    pub fn loop_matrix(&self, ctrl: &DiscreteController) -> Result<DMatrix<f64>, DesignError> {
        let (n, nu, nd, ny) = self.dims();
        let nk = ctrl.a.nrows();
        let shapes = ctrl.a.ncols() == nk
            && ctrl.b_y.shape() == (nk, ny)
            && ctrl.b_d.shape() == (nk, nd)
            && ctrl.c.shape() == (nu, nk);
        if !shapes {
            return Err(DesignError::Lti {
                step: "controller on the sampled LQG problem",
                source: crate::lti::LtiError::Dimension {
                    what: "controller (A_k | B_kd, B_ky | C_k)",
                    expected: format!("{nk}x{nk} | {nk}x{nd}, {nk}x{ny} | {nu}x{nk}"),
                    got: format!(
                        "{}x{} | {}x{}, {}x{} | {}x{}",
                        ctrl.a.nrows(),
                        ctrl.a.ncols(),
                        ctrl.b_d.nrows(),
                        ctrl.b_d.ncols(),
                        ctrl.b_y.nrows(),
                        ctrl.b_y.ncols(),
                        ctrl.c.nrows(),
                        ctrl.c.ncols()
                    ),
                },
            });
        }
        let mut a = DMatrix::zeros(n + nk, n + nk);
        a.view_mut((0, 0), (n, n)).copy_from(&self.phi);
        a.view_mut((0, n), (n, nk))
            .copy_from(&(&self.gamma_u * &ctrl.c));
        a.view_mut((n, 0), (nk, n))
            .copy_from(&(&ctrl.b_y * &self.c));
        a.view_mut((n, n), (nk, nk)).copy_from(&ctrl.a);
        let sys = StateSpace::new(
            a.clone(),
            DMatrix::zeros(n + nk, 0),
            DMatrix::zeros(0, n + nk),
            DMatrix::zeros(0, 0),
            TimeBase::Discrete { ts: self.ts },
        )
        .map_err(DesignError::lti("sampled loop"))?;
        let poles = sys
            .poles()
            .map_err(DesignError::lti("sampled loop poles"))?;
        let rho = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
        if rho.is_nan() || rho >= 1.0 {
            return Err(DesignError::Assumption1 {
                max_real_part: rho - 1.0,
            });
        }
        Ok(a)
    }

    /// The stationary expected stage cost of `ctrl` under the problem's noise, with `d = 0`
    /// (module docs: one Stein equation).
    ///
    /// # Errors
    /// Those of [`Self::loop_matrix`]; [`DesignError::Lti`] when the Stein equation fails.
    pub fn lq_cost(&self, ctrl: &DiscreteController) -> Result<LqCost, DesignError> {
        let a = self.loop_matrix(ctrl)?;
        let (n, _, _, _) = self.dims();
        let nk = ctrl.a.nrows();
        let mut noise = DMatrix::zeros(n + nk, n + nk);
        noise.view_mut((0, 0), (n, n)).copy_from(&self.w);
        noise
            .view_mut((n, n), (nk, nk))
            .copy_from(&(&ctrl.b_y * &self.v * ctrl.b_y.transpose()));
        let noise = (&noise + noise.transpose()) * 0.5;
        let x = dlyap(&a, &noise).map_err(DesignError::lti("Stein equation of the cost"))?;
        Ok(self.cost_of(&x, ctrl))
    }

    /// The stage cost summed over the response to a unit pulse `d[0] = e_j` of each
    /// excitation channel, without noise: `Σ_j Σ_k ℓ[k] = tr(Mᵀ [[Q, N], [Nᵀ, R]] M P_d)`
    /// with `P_d` the Gramian of [`Self::h2_d_to_y`] (the squared H2 norm of `d` to the
    /// cost's output; the same as the stationary cost under unit-variance white `d`). For
    /// the discrete design it is `tr(Γ_dᵀ S Γ_d)`, the least value of all controllers whose
    /// `u[k]` uses `d` and `y` up to `k - 1` (after a pulse the problem is deterministic
    /// from `x[1] = Γ_d e_j`, and `u = -K x` is its optimum): the feedforward `K_d` is
    /// designed for this, and [`Self::lq_cost`] does not see it where no noise reaches the
    /// states `d` drives.
    ///
    /// # Errors
    /// As [`Self::lq_cost`].
    pub fn d_pulse_cost(&self, ctrl: &DiscreteController) -> Result<LqCost, DesignError> {
        let p = self.d_gramian(ctrl)?;
        Ok(self.cost_of(&p, ctrl))
    }

    /// `tr(Mᵀ [[Q, N], [Nᵀ, R]] M X)` for a covariance `X` of `z = [x; ξ]`, by term.
    fn cost_of(&self, x: &DMatrix<f64>, ctrl: &DiscreteController) -> LqCost {
        let (n, _, _, _) = self.dims();
        let nk = ctrl.a.nrows();
        let xxx = x.view((0, 0), (n, n));
        let xkx = x.view((n, 0), (nk, n));
        let xkk = x.view((n, n), (nk, nk));
        // E[x xᵀ] = X_xx, E[u xᵀ] = C_k X_ξx, E[u uᵀ] = C_k X_ξξ C_kᵀ
        let uxt = &ctrl.c * xkx;
        let uut = &ctrl.c * xkk * ctrl.c.transpose();
        let state = (&self.q * xxx).trace();
        let cross = 2.0 * (&self.n * &uxt).trace();
        let input = (&self.r * uut).trace();
        LqCost {
            total: state + cross + input,
            state,
            cross,
            input,
        }
    }

    /// The loop's `d -> y` channel `(A_z, B_zd, C_z, 0)` (module docs) as a discrete
    /// [`StateSpace`] (for its frequency response).
    ///
    /// # Errors
    /// As [`Self::loop_matrix`].
    pub fn g_yd(&self, ctrl: &DiscreteController) -> Result<StateSpace, DesignError> {
        let a = self.loop_matrix(ctrl)?;
        let (n, _, nd, ny) = self.dims();
        let nk = ctrl.a.nrows();
        let mut b = DMatrix::zeros(n + nk, nd);
        b.view_mut((0, 0), (n, nd)).copy_from(&self.gamma_d);
        b.view_mut((n, 0), (nk, nd)).copy_from(&ctrl.b_d);
        let mut c = DMatrix::zeros(ny, n + nk);
        c.view_mut((0, 0), (ny, n)).copy_from(&self.c);
        StateSpace::new(
            a,
            b,
            c,
            DMatrix::zeros(ny, nd),
            TimeBase::Discrete { ts: self.ts },
        )
        .map_err(DesignError::lti("sampled loop d -> y"))
    }

    /// `P_d = A_z P_d A_zᵀ + B_zd B_zdᵀ` (module docs).
    fn d_gramian(&self, ctrl: &DiscreteController) -> Result<DMatrix<f64>, DesignError> {
        let g = self.g_yd(ctrl)?;
        let b = g.b();
        dlyap(g.a(), &(b * b.transpose()))
            .map_err(DesignError::lti("Stein equation of the d -> y Gramian"))
    }

    /// The H2 norm `‖G_yd‖₂` of the loop's `d -> y` channel (module docs: unit-variance white
    /// `d[k]` per channel; `‖G_yd‖₂²` is `E[yᵀ y]` per sample, in m² per m² of `d`).
    ///
    /// # Errors
    /// As [`Self::lq_cost`].
    pub fn h2_d_to_y(&self, ctrl: &DiscreteController) -> Result<f64, DesignError> {
        let p = self.d_gramian(ctrl)?;
        let (n, _, _, ny) = self.dims();
        let cz = &self.c;
        let pxx = p.view((0, 0), (n, n));
        debug_assert_eq!(cz.shape(), (ny, n));
        Ok((cz * pxx * cz.transpose()).trace().max(0.0).sqrt())
    }
}

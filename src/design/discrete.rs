//! Discrete-time, delay-aware LQG design of the 2-DOF DSS controller
//! (`[design] method = "discrete"`), the sampled-data counterpart of (36)-(39).
//!
//! # Model
//! The augmented DSS (36) `x_p' = Abar x_p + Bbar_u u + Bbar_d d`, `y = Cbar x_p` is
//! ZOH-discretized at the sample time `ts` (`u`, `d` held over a sample):
//! `x_p[k+1] = Φ x_p[k] + Γ_u u_p[k] + Γ_d d[k]`. The input that reaches the plant is the
//! control delayed by `n_d = delay_samples` samples, `u_p[k] = u[k - n_d]`, modelled by a
//! buffer of `n_d` input vectors `ξ_1[k] = u[k-1], ..., ξ_{n_d}[k] = u[k-n_d]`:
//!
//! ```text
//! x_a = [x_p; ξ_1; ...; ξ_nd],   x_a[k+1] = Φ_a x_a[k] + Γ_a u[k] + Γ_da d[k],   y = C_a x_a
//! Φ_a = [[Φ, 0, ..., 0, Γ_u], [0, 0, ..., 0], [0, I, 0, ...], ..., [0, ..., I, 0]]
//! Γ_a = [0; I; 0; ...; 0],   Γ_da = [Γ_d; 0],   C_a = [Cbar, 0]
//! ```
//! (with `n_d = 0`: `Φ_a = Φ`, `Γ_a = Γ_u`). `u[k]` is computed from the data up to `k - 1`
//! and applied at `k`; a rig whose output stage adds one more sample is modelled by
//! `n_d = 1`.
//!
//! # Weights, mapped exactly to the sample time
//! The continuous weights of Sec. IV-A are kept as what they mean:
//! - LQR: the continuous cost `J = ∫ (q yᵀ y + r u_pᵀ u_p) dt` of the plant with its input
//!   `u_p` held over each sample is, sample by sample, exactly
//!   `Σ_k [x_p; u_p]ᵀ [[Q_d, N], [Nᵀ, R_q + ts r I]] [x_p; u_p]` (Van Loan,
//!   [`crate::lti::sampled_cost`], with `R_q = ∫ Γ_u(t)ᵀ q Cbarᵀ Cbar Γ_u(t) dt`).
//!   Without delay this is the discrete LQR with the cross term `N`; with delay `u_p[k] =
//!   ξ_nd[k]` is a state, so `N` and `R_q` weight the buffer state and `ts r I` weights
//!   `u[k]` itself (`Σ_k u_p[k]ᵀ R u_p[k] = Σ_k u[k]ᵀ R u[k]` over the horizon).
//! - Kalman: the process noise, white with intensity `qn I` at the plant input, gives the
//!   discrete covariance `Q_w = ∫ e^(Abar t) Bbar_u qn Bbar_uᵀ e^(Abarᵀ t) dt`
//!   ([`crate::lti::sampled_noise`]) on the plant states; the measurement noise,
//!   white with intensity `rn I` and averaged over a sample, has covariance `(rn / ts) I`.
//!
//! So the discrete design minimizes the paper's continuous cost for the sampled, delayed
//! plant, and tends to the continuous design as `ts -> 0` with `n_d = 0`.
//!
//! # Controller and closed loop
//! LQR `u[k] = -K x̂[k]` (`dlqr`), and the Kalman predictor (`dlqe`, a-priori form)
//! `x̂[k+1] = Φ_a x̂[k] + Γ_a u[k] + Γ_da d[k] + L (y[k] - C_a x̂[k])`, so the discrete
//! controller (39) is
//! `x̂[k+1] = A_c x̂[k] + Γ_da d[k] + L y[k]`, `u[k] = -K x̂[k]`, `A_c = Φ_a - Γ_a K - L C_a`:
//! strictly proper, as the ZOH-emulated continuous one. The NN output is added after it,
//! `u = -K x̂ + u_f`, so with `x = [x_a; x̂]` the discrete closed loop (12) is
//!
//! ```text
//! x[k+1] = A x[k] + B_u (-u_f[k]) + B_d d[k],   y = C x
//! A = [[Φ_a, -Γ_a K], [L C_a, A_c]],   B_u = [[-Γ_a], [0]],   B_d = [[Γ_da], [Γ_da]],   C = [C_a, 0]
//! ```
//! with the poles of `Φ_a - Γ_a K` and of `Φ_a - L C_a` (separation principle).
//!
//! # The problem it solves
//! [`DiscreteLqgDesign::lq_problem`] returns the model, the stage cost
//! `[x_a; u]ᵀ [[Q, N], [Nᵀ, R]] [x_a; u]` (without delay `Q = Q_d`, `N`, `R = R_q + ts r I`;
//! with delay the `Q_a` above, `N = 0`, `R = ts r I`) and the noise covariances the gains are
//! optimal for, so that any strictly proper controller (e.g. the ZOH-discretized continuous
//! design) can be evaluated on it ([`super::SampledLqProblem`]).

use nalgebra::{Complex, DMatrix};

use super::{
    ClosedLoop, DesignError, DesignWeights, DiscreteController, DssPlant, SampledLqProblem,
};
use crate::lti::riccati::{dlqe, dlqr};
use crate::lti::zoh_matrices;
use crate::lti::{StateSpace, TimeBase};
use crate::lti::{sampled_cost, sampled_noise};

/// The discrete, delay-aware LQG design (module docs).
#[derive(Debug, Clone)]
pub struct DiscreteLqgDesign {
    ts: f64,
    delay_samples: usize,
    n_plant: usize,
    phi: DMatrix<f64>,
    gamma_u: DMatrix<f64>,
    gamma_d: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    l: DMatrix<f64>,
    a_c: DMatrix<f64>,
    lqr_poles: Vec<Complex<f64>>,
    kalman_poles: Vec<Complex<f64>>,
    problem: SampledLqProblem,
    lqr_s: DMatrix<f64>,
    kalman_p: DMatrix<f64>,
}

impl DiscreteLqgDesign {
    /// The design of `plant` at the sample time `ts` with `w.delay_samples` samples of input
    /// delay and the weights of `w` mapped as in the module docs.
    ///
    /// # Errors
    /// [`DesignError::Lti`] when the discretization fails, [`DesignError::Lqr`] /
    /// [`DesignError::Kalman`] when a discrete Riccati equation has no stabilizing solution.
    pub fn new(plant: &DssPlant, w: &DesignWeights, ts: f64) -> Result<Self, DesignError> {
        let aug = plant.augmented();
        let (n, nu, nd, ny) = (
            aug.n_states(),
            aug.n_inputs(),
            aug.n_excitations(),
            aug.n_outputs(),
        );
        let mut b = DMatrix::zeros(n, nu + nd);
        b.view_mut((0, 0), (n, nu)).copy_from(&aug.b_u);
        b.view_mut((0, nu), (n, nd)).copy_from(&aug.b_d);
        let (phi_p, gamma) = zoh_matrices(&aug.a, &b, ts)
            .map_err(DesignError::lti("ZOH of the design model (36)"))?;
        let gamma_up = gamma.columns(0, nu).into_owned();
        let gamma_dp = gamma.columns(nu, nd).into_owned();

        let nd_s = w.delay_samples;
        let na = n + nd_s * nu;
        let mut phi = DMatrix::zeros(na, na);
        phi.view_mut((0, 0), (n, n)).copy_from(&phi_p);
        let mut gamma_u = DMatrix::zeros(na, nu);
        if nd_s == 0 {
            gamma_u.copy_from(&gamma_up);
        } else {
            // the oldest buffered input reaches the plant; u[k] enters the buffer
            phi.view_mut((0, n + (nd_s - 1) * nu), (n, nu))
                .copy_from(&gamma_up);
            for i in 1..nd_s {
                let (r, c) = (n + i * nu, n + (i - 1) * nu);
                phi.view_mut((r, c), (nu, nu))
                    .copy_from(&DMatrix::identity(nu, nu));
            }
            gamma_u
                .view_mut((n, 0), (nu, nu))
                .copy_from(&DMatrix::identity(nu, nu));
        }
        let mut gamma_d = DMatrix::zeros(na, nd);
        gamma_d.view_mut((0, 0), (n, nd)).copy_from(&gamma_dp);
        let mut gamma_w = DMatrix::zeros(na, nu);
        gamma_w.view_mut((0, 0), (n, nu)).copy_from(&gamma_up);
        let mut c = DMatrix::zeros(ny, na);
        c.view_mut((0, 0), (ny, n)).copy_from(&aug.c);

        // the continuous cost over one held sample (module docs)
        let q_c = aug.c.transpose() * &aug.c * w.lqr_q;
        let (q_d, n_x, r_q) = sampled_cost(&aug.a, &aug.b_u, &q_c, &DMatrix::zeros(nu, nu), ts)
            .map_err(DesignError::lti("sampled LQR cost"))?;
        let r_u = DMatrix::identity(nu, nu) * (w.lqr_r * ts);
        // the stage cost [x_a; u]ᵀ [[Q, N], [Nᵀ, R]] [x_a; u] (module docs)
        let (q_x, n_xu, r_uu) = if nd_s == 0 {
            (q_d, n_x, &r_q + &r_u)
        } else {
            let u_p = n + (nd_s - 1) * nu;
            let mut q_a = DMatrix::zeros(na, na);
            q_a.view_mut((0, 0), (n, n)).copy_from(&q_d);
            q_a.view_mut((0, u_p), (n, nu)).copy_from(&n_x);
            q_a.view_mut((u_p, 0), (nu, n)).copy_from(&n_x.transpose());
            q_a.view_mut((u_p, u_p), (nu, nu)).copy_from(&r_q);
            (q_a, DMatrix::zeros(na, nu), r_u)
        };
        let lqr = if nd_s == 0 {
            // cross term: u = -K x with K = K~ + R^-1 Nᵀ, K~ the gain of
            // (Φ - Γ R^-1 Nᵀ, Γ, Q - N R^-1 Nᵀ, R)
            let r_inv_nt = r_uu
                .clone()
                .cholesky()
                .ok_or(DesignError::Lqr(crate::lti::LtiError::NotDefinite {
                    what: "sampled input weight R_d",
                    kind: "",
                }))?
                .solve(&n_xu.transpose());
            let phi_t = &phi - &gamma_u * &r_inv_nt;
            let q_t = &q_x - &n_xu * &r_inv_nt;
            let q_t = (&q_t + q_t.transpose()) * 0.5;
            let mut g = dlqr(&phi_t, &gamma_u, &q_t, &r_uu).map_err(DesignError::Lqr)?;
            g.k += r_inv_nt;
            g
        } else {
            dlqr(&phi, &gamma_u, &q_x, &r_uu).map_err(DesignError::Lqr)?
        };
        let q_w = sampled_noise(
            &aug.a,
            &aug.b_u,
            &(DMatrix::identity(nu, nu) * w.kalman_qn),
            ts,
        )
        .map_err(DesignError::lti("sampled process noise"))?;
        let mut g_w = DMatrix::zeros(na, n);
        g_w.view_mut((0, 0), (n, n))
            .copy_from(&DMatrix::identity(n, n));
        let rn = DMatrix::identity(ny, ny) * (w.kalman_rn / ts);
        let lqe = dlqe(&phi, &g_w, &c, &q_w, &rn).map_err(DesignError::Kalman)?;
        let a_c = &phi - &gamma_u * &lqr.k - &lqe.l * &c;
        let problem = SampledLqProblem {
            phi: phi.clone(),
            gamma_u: gamma_u.clone(),
            gamma_d: gamma_d.clone(),
            c: c.clone(),
            q: q_x,
            n: n_xu,
            r: r_uu,
            w: &g_w * q_w * g_w.transpose(),
            v: rn,
            ts,
        };
        Ok(Self {
            ts,
            delay_samples: nd_s,
            n_plant: n,
            phi,
            gamma_u,
            gamma_d,
            c,
            k: lqr.k,
            l: lqe.l,
            a_c,
            lqr_poles: lqr.poles,
            kalman_poles: lqe.poles,
            problem,
            lqr_s: lqr.s,
            kalman_p: lqe.p,
        })
    }

    /// The sampled LQG problem this design solves (model, stage cost, noise; see
    /// [`SampledLqProblem`]), on which any strictly proper controller can be evaluated.
    pub fn lq_problem(&self) -> &SampledLqProblem {
        &self.problem
    }
    /// The discrete LQR's Riccati solution `S` (cost to go `xᵀ S x` of the stage cost of
    /// [`Self::lq_problem`]).
    pub fn lqr_s(&self) -> &DMatrix<f64> {
        &self.lqr_s
    }
    /// The Kalman predictor's a-priori error covariance `P` under the noise of
    /// [`Self::lq_problem`].
    pub fn kalman_p(&self) -> &DMatrix<f64> {
        &self.kalman_p
    }

    /// Sample time (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }
    /// Samples of input delay in the model.
    pub fn delay_samples(&self) -> usize {
        self.delay_samples
    }
    /// Number of states of (36) before the delay buffer.
    pub fn n_plant(&self) -> usize {
        self.n_plant
    }
    /// `Φ_a` of the delay-augmented discrete plant.
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }
    /// `Γ_a`, the input matrix of `u`.
    pub fn gamma_u(&self) -> &DMatrix<f64> {
        &self.gamma_u
    }
    /// `Γ_da`, the input matrix of `d`.
    pub fn gamma_d(&self) -> &DMatrix<f64> {
        &self.gamma_d
    }
    /// `C_a`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// LQR gain `K` (`u[k] = -K x̂[k]`).
    pub fn k(&self) -> &DMatrix<f64> {
        &self.k
    }
    /// Kalman predictor gain `L`.
    pub fn l(&self) -> &DMatrix<f64> {
        &self.l
    }
    /// Poles of `Φ_a - Γ_a K` (z-plane).
    pub fn lqr_poles(&self) -> &[Complex<f64>] {
        &self.lqr_poles
    }
    /// Poles of `Φ_a - L C_a` (z-plane).
    pub fn kalman_poles(&self) -> &[Complex<f64>] {
        &self.kalman_poles
    }

    /// The discrete controller (39): `x̂[k+1] = A_c x̂ + Γ_da d + L y`, `u = -K x̂`.
    pub fn controller(&self) -> DiscreteController {
        DiscreteController {
            a: self.a_c.clone(),
            b_d: self.gamma_d.clone(),
            b_y: self.l.clone(),
            c: -&self.k,
            ts: self.ts,
        }
    }

    /// The discrete closed loop (12) (module docs), Assumption 1 checked (poles inside the
    /// unit circle).
    ///
    /// # Errors
    /// [`DesignError::Assumption1`] if a pole is on or outside the unit circle.
    pub fn closed_loop(&self) -> Result<ClosedLoop, DesignError> {
        let na = self.phi.nrows();
        let (nu, nd, ny) = (self.gamma_u.ncols(), self.gamma_d.ncols(), self.c.nrows());
        let mut a = DMatrix::zeros(2 * na, 2 * na);
        a.view_mut((0, 0), (na, na)).copy_from(&self.phi);
        a.view_mut((0, na), (na, na))
            .copy_from(&(-(&self.gamma_u * &self.k)));
        a.view_mut((na, 0), (na, na))
            .copy_from(&(&self.l * &self.c));
        a.view_mut((na, na), (na, na)).copy_from(&self.a_c);
        let mut b_u = DMatrix::zeros(2 * na, nu);
        b_u.view_mut((0, 0), (na, nu)).copy_from(&(-&self.gamma_u));
        let mut b_d = DMatrix::zeros(2 * na, nd);
        b_d.view_mut((0, 0), (na, nd)).copy_from(&self.gamma_d);
        b_d.view_mut((na, 0), (na, nd)).copy_from(&self.gamma_d);
        let mut c = DMatrix::zeros(ny, 2 * na);
        c.view_mut((0, 0), (ny, na)).copy_from(&self.c);
        ClosedLoop::from_parts(a, b_u, b_d, c, na, TimeBase::Discrete { ts: self.ts })
    }

    /// The delay-augmented discrete plant driven by `[u; d]` with the full state `x_a` as
    /// output: the state source of law (32)'s `model-state` option for this design.
    ///
    /// # Errors
    /// [`DesignError::Lti`] when the realization is inconsistent.
    pub fn design_model(&self) -> Result<StateSpace, DesignError> {
        let na = self.phi.nrows();
        let (nu, nd) = (self.gamma_u.ncols(), self.gamma_d.ncols());
        let mut b = DMatrix::zeros(na, nu + nd);
        b.view_mut((0, 0), (na, nu)).copy_from(&self.gamma_u);
        b.view_mut((0, nu), (na, nd)).copy_from(&self.gamma_d);
        StateSpace::new(
            self.phi.clone(),
            b,
            DMatrix::identity(na, na),
            DMatrix::zeros(na, nu + nd),
            TimeBase::Discrete { ts: self.ts },
        )
        .map_err(DesignError::lti("discrete design model (36)"))
    }
}

//! The sampled NN feedforward compensator of laws (18) and (32): configuration, state and
//! scratch, and the allocation-free per-sample [`NnCompensator::step`]. The weight update is
//! forward Euler for (18) and, by default, semi-implicit for (32) (backward Euler in the
//! stiff `L W G` term, see the [module docs](super) of `nn`, "Weight update").

use nalgebra::{DMatrix, DVector};

use super::basis::{SigmoidBasis, TapHistory};
use super::law::LawConfig;
use super::param_error::ParamErrorParts;
use super::status::{
    Divergence, NnError, NnMonitor, NnStatus, check_finite, check_ts_and_bound, dim_err,
};
use crate::lti::kernel::{cholesky_solve_batch_in_place, dot, gemm_by_columns, gemv_acc};

#[derive(Debug, Clone)]
enum LawParts {
    EMod { sigma: f64 },
    ParamError(Box<ParamErrorParts>),
}

/// Adaptive NN feedforward compensator `u_f = W^T Phi(d)` (16) with law (18) or (32),
/// sampled with period `ts`. See the [module docs](super) for the discretization and the
/// per-sample semantics.
#[derive(Debug, Clone)]
pub struct NnCompensator {
    // configuration
    basis: SigmoidBasis,
    f: DMatrix<f64>,
    gamma: f64,
    ts: f64,
    weight_bound: f64,
    nu: usize,
    ny: usize,
    nx: usize,
    // state
    history: TapHistory,
    w: DMatrix<f64>,
    weight_norm: f64,
    max_abs_uf: f64,
    steps: u64,
    // scratch
    phi: DVector<f64>,
    y: DVector<f64>,
    fy: DVector<f64>,
    uf: DVector<f64>,
    w_new: DMatrix<f64>,
    // law-specific config, state and scratch
    law: LawParts,
    /// Whether the weights are updated ([`NnCompensator::set_learning`]).
    learn: bool,
}

impl NnCompensator {
    /// Builds a compensator with `W(0) = 0`, zero tap history and zero filter states.
    ///
    /// * `basis`: the validated basis (`n_d` channels, `N` functions).
    /// * `law`: law (18) or (32); validated here (error fields prefixed `law.`).
    /// * `f`: `F` of (18)/(32), `nu x ny`.
    /// * `a_cl`, `b_u_cl`: `A` (`nx x nx`) and `B_u` (`nx x nu`) of the closed loop (12).
    ///   Used by law (32) only; ignored (may be empty) for law (18).
    /// * `ts`: sample period, s (> 0).
    /// * `weight_bound`: largest accepted `||W||_F` (> 0; `f64::INFINITY` disables the
    ///   bound, non-finite weights are always rejected).
    ///
    /// # Errors
    /// [`NnError::Config`] for out-of-range parameters, [`NnError::Dimension`] for
    /// inconsistent sizes (`F` empty, `A` not square, `B_u` not `nx x nu`),
    /// [`NnError::NonFinite`] for NaN/inf entries of `F`, `A`, `B_u`.
    pub fn new(
        basis: &SigmoidBasis,
        law: &LawConfig,
        f: DMatrix<f64>,
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        ts: f64,
        weight_bound: f64,
    ) -> Result<Self, NnError> {
        law.validate().map_err(|e| e.within("law"))?;
        check_ts_and_bound(ts, weight_bound)?;
        let (nu, ny) = f.shape();
        if nu == 0 || ny == 0 {
            return Err(dim_err("F", "nu x ny with nu, ny >= 1".into(), &f));
        }
        check_finite("F", &f)?;
        let n = basis.n_basis();
        let (nx, law_parts) = match law {
            LawConfig::EMod(l) => (0, LawParts::EMod { sigma: l.sigma }),
            LawConfig::ParamError(p) => {
                let nx = a_cl.nrows();
                if nx == 0 || a_cl.ncols() != nx {
                    return Err(dim_err("A", "square nx x nx, nx >= 1".into(), a_cl));
                }
                if b_u_cl.shape() != (nx, nu) {
                    return Err(dim_err("B_u", format!("{nx}x{nu} (nx x nu)"), b_u_cl));
                }
                check_finite("A", a_cl)?;
                check_finite("B_u", b_u_cl)?;
                let parts = ParamErrorParts::new(p, a_cl, b_u_cl, None, n, ts);
                (nx, LawParts::ParamError(Box::new(parts)))
            }
        };
        Ok(Self {
            basis: basis.clone(),
            f,
            gamma: law.gamma(),
            ts,
            weight_bound,
            nu,
            ny,
            nx,
            history: TapHistory::new(basis),
            w: DMatrix::zeros(n, nu),
            weight_norm: 0.0,
            max_abs_uf: 0.0,
            steps: 0,
            phi: DVector::zeros(n),
            y: DVector::zeros(ny),
            fy: DVector::zeros(nu),
            uf: DVector::zeros(nu),
            w_new: DMatrix::zeros(n, nu),
            law: law_parts,
            learn: true,
        })
    }

    /// Processes sample `k`: pushes `d_k` into the tap history, forms `Phi_k`, writes
    /// `u_f[k] = W_k^T Phi_k` into `uf` (to be applied over `[k, k+1)`), then advances the
    /// weights to `W_{k+1}` and (law 32) the filters to sample `k+1`.
    ///
    /// `d`: excitation (`n_d`, m); `y`: DSS error (`ny`); `x`: closed-loop state of (12)
    /// (`nx`) for law (32), ignored (may be empty) for law (18); `uf`: output (`nu`).
    ///
    /// Does not allocate. On a non-finite input nothing is changed and `uf` is set to 0.
    /// If the update would make `W` non-finite or larger than `weight_bound`, `uf` keeps
    /// this sample's output from the last good `W_k`, and `W`, the filters and the monitors
    /// stay at their values before the call (the tap history has taken `d_k`); the status
    /// is `Diverged`.
    pub fn step(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX, the only feature `step_avx` is compiled for.
            return unsafe { self.step_avx(d, y, x, uf) };
        }
        self.step_portable(d, y, x, uf)
    }

    /// [`step_portable`](Self::step_portable) compiled for AVX (no FMA: the same roundings).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn step_avx(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        self.step_portable(d, y, x, uf)
    }

    /// The body of [`step`](Self::step), for the baseline target.
    #[inline(always)]
    fn step_portable(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        // --- lengths and finiteness: reject before touching anything
        let needs_state = self.needs_state();
        for (what, got, expected, check) in [
            ("d", d.len(), self.basis.n_channels, true),
            ("y", y.len(), self.ny, true),
            ("x", x.len(), self.nx, needs_state),
            ("uf", uf.len(), self.nu, true),
        ] {
            if check && got != expected {
                return NnStatus::LengthMismatch {
                    what,
                    expected,
                    got,
                };
            }
        }
        let x_used: &[f64] = if needs_state { x } else { &[] };
        for (signal, values) in [("d", d), ("y", y), ("x", x_used)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                uf.fill(0.0);
                return NnStatus::Diverged {
                    reason: Divergence::NonFiniteInput { signal, index },
                };
            }
        }

        // --- basis and output (16) from W_k
        self.history.push(d);
        self.basis.eval(&self.history, &mut self.phi);
        self.uf.gemv_tr(1.0, &self.w, &self.phi, 0.0);
        if self.uf.iter().any(|v| !v.is_finite()) {
            uf.fill(0.0);
            return NnStatus::Diverged {
                reason: Divergence::NonFiniteOutput,
            };
        }
        uf.copy_from_slice(self.uf.as_slice());

        // --- W_{k+1} into scratch: forward Euler for (18) and for (32) with
        // `integrator = "euler"`; backward Euler in the L W G term of (32) otherwise
        // (module docs of `nn`, "Weight update")
        self.y.copy_from_slice(y);
        self.fy.gemv(1.0, &self.f, &self.y, 0.0);
        let g = self.ts * self.gamma;
        self.w_new.copy_from(&self.w);
        match &mut self.law {
            // frozen (a guard's dead zone or excitation test): W stays, the filters go on
            _ if !self.learn => {}
            LawParts::EMod { sigma } => {
                // (18): W' = gamma (Phi (F y)^T - sigma ||y|| W)
                let decay = 1.0 - g * *sigma * self.y.norm();
                self.w_new.ger(g, &self.phi, &self.fy, decay);
            }
            LawParts::ParamError(p) if p.config.semi_implicit => {
                let (c, s, sc) = (&p.config, &p.state, &mut p.scratch);
                // (32) with M = B_u W^T L - Q: W' = gamma (Phi (F y)^T + sigma Q^T B_u)
                // - gamma sigma L W G, G = B_u^T B_u = V diag(lambda) V^T. Backward Euler in
                // the last term: W+ + c L W+ G = W + g (Phi (F y)^T + sigma Q^T B_u),
                // c = g sigma; column j of W+ V solves (I + c lambda_j L) w = (rhs V)_j.
                let (nx, n, nu, r) = (c.a.nrows(), self.phi.len(), self.nu, c.bu_rows);
                let (q, bu) = (s.q.as_slice(), c.b_u.as_slice());
                let (phi, fy) = (self.phi.as_slice(), self.fy.as_slice());
                let gsig = g * c.sigma;
                // W+ = W + g Phi (F y)^T + g sigma Q^T B_u (rows of B_u below r are zero)
                let w_new = self.w_new.as_mut_slice();
                for j in 0..nu {
                    let a = g * fy[j];
                    let bu_j = &bu[j * nx..j * nx + r];
                    for i in 0..n {
                        let wij = &mut w_new[j * n + i];
                        *wij += a * phi[i];
                        *wij += gsig * dot(&q[i * nx..i * nx + r], bu_j);
                    }
                }
                // rhs = W+ V
                let rhs = sc.rhs.as_mut_slice();
                rhs.fill(0.0);
                for j in 0..nu {
                    gemv_acc(
                        &mut rhs[j * n..(j + 1) * n],
                        &[(1.0, w_new, &c.g_vec.as_slice()[j * nu..(j + 1) * nu])],
                    );
                }
                let (l, chol) = (s.l.as_slice(), sc.chol.as_mut_slice());
                for (j, chol_j) in chol.chunks_exact_mut(n * n).enumerate() {
                    let lam = gsig * c.g_eig[j];
                    // lower triangle of I + lam L
                    for jj in 0..n {
                        let (l_col, c_col) = (&l[jj * n..(jj + 1) * n], &mut chol_j[jj * n..]);
                        c_col[jj] = l_col[jj] * lam + 1.0;
                        for (cij, &lij) in c_col[jj + 1..n].iter_mut().zip(&l_col[jj + 1..]) {
                            *cij = lij * lam;
                        }
                    }
                }
                if cholesky_solve_batch_in_place(chol, rhs, n).is_err() {
                    return NnStatus::Diverged {
                        reason: Divergence::NonFiniteWeights,
                    };
                }
                // W+ = (W+ V) V^T
                let v = c.g_vec.as_slice();
                for i in 0..n {
                    for jj in 0..nu {
                        let mut acc = 0.0;
                        for j in 0..nu {
                            acc += rhs[j * n + i] * v[j * nu + jj];
                        }
                        w_new[jj * n + i] = acc;
                    }
                }
            }
            LawParts::ParamError(p) => {
                let (c, s, sc) = (&p.config, &p.state, &mut p.scratch);
                // (30): M = B_u W^T L - Q
                sc.wt_l.gemm_tr(1.0, &self.w, &s.l, 0.0);
                sc.m.copy_from(&s.q);
                gemm_by_columns(&mut sc.m, 1.0, &c.b_u, &sc.wt_l, -1.0);
                // (32): W' = gamma (Phi (F y)^T - sigma M^T B_u)
                sc.mt_b.gemm_tr(1.0, &sc.m, &c.b_u, 0.0);
                self.w_new.ger(g, &self.phi, &self.fy, 1.0);
                let gs = g * c.sigma;
                self.w_new.zip_apply(&sc.mt_b, |w, v| *w -= gs * v);
            }
        }
        let norm = self.w_new.norm();
        if !norm.is_finite() || self.w_new.iter().any(|v| !v.is_finite()) {
            return NnStatus::Diverged {
                reason: Divergence::NonFiniteWeights,
            };
        }
        if norm > self.weight_bound {
            return NnStatus::Diverged {
                reason: Divergence::WeightBound {
                    norm,
                    bound: self.weight_bound,
                },
            };
        }

        // --- commit: filters of law (32) from the sample-k values, then W
        if let LawParts::ParamError(p) = &mut self.law {
            p.advance_filters(x, &self.phi, &self.w);
        }
        std::mem::swap(&mut self.w, &mut self.w_new);
        self.weight_norm = norm;
        for v in uf.iter() {
            self.max_abs_uf = self.max_abs_uf.max(v.abs());
        }
        self.steps += 1;
        NnStatus::Ok
    }

    /// Law (32) in other coordinates of (12): the state `x` given to [`step`](Self::step)
    /// (`nx = t.ncols()` entries) is mapped to `z = T x` before it enters (24), and the `A`,
    /// `B_u` given to [`new`](Self::new) are those of the same coordinates (`r x r`,
    /// `r x nu`, `r = t.nrows()`; e.g. `A_z = T A T⁺`, `B_z = T B_u` of a realization of
    /// the minimal part of (12)). Filters and weights start again from zero.
    ///
    /// # Errors
    /// [`NnError::Dimension`] when `T` does not have `r` rows and at least one column or
    /// the compensator is not law (32), [`NnError::NonFinite`] for NaN/inf entries.
    pub fn set_state_map(&mut self, t: &DMatrix<f64>) -> Result<(), NnError> {
        let LawParts::ParamError(p) = &mut self.law else {
            return Err(dim_err("T", "a law (32) compensator".into(), t));
        };
        let r = p.n_law_states();
        if t.nrows() != r || t.ncols() == 0 {
            return Err(dim_err("T", format!("{r} x nx, nx >= 1"), t));
        }
        check_finite("T", t)?;
        p.config.x_map = Some(t.clone());
        self.nx = p.n_input_states();
        self.reset();
        Ok(())
    }

    /// The map `T` of [`set_state_map`](Self::set_state_map) (law (32) in other coordinates).
    pub fn state_map(&self) -> Option<&DMatrix<f64>> {
        match &self.law {
            LawParts::ParamError(p) => p.config.x_map.as_ref(),
            LawParts::EMod { .. } => None,
        }
    }

    /// Freezes (`false`) or resumes (`true`, the default) the weight update; frozen, `W`
    /// stays while law (32)'s filters go on ([`crate::nn::Guard`]).
    pub fn set_learning(&mut self, on: bool) {
        self.learn = on;
    }

    /// `true` if [`step`](Self::step) needs the closed-loop state `x` (law (32)).
    pub fn needs_state(&self) -> bool {
        matches!(self.law, LawParts::ParamError(_))
    }

    /// Current weights `W` (`N x nu`).
    pub fn weights(&self) -> &DMatrix<f64> {
        &self.w
    }

    /// Sets the weights `W` (`N x nu`), e.g. the initial weights of an exported controller;
    /// [`reset`](Self::reset) still returns to `W = 0`.
    ///
    /// # Errors
    /// [`NnError::Dimension`] for a wrong shape, [`NnError::NonFinite`] for NaN/inf entries,
    /// [`NnError::Config`] on `weight_bound` when `||W||_F` exceeds the bound.
    pub fn set_weights(&mut self, w: &DMatrix<f64>) -> Result<(), NnError> {
        if w.shape() != self.w.shape() {
            let expected = format!("{}x{}", self.w.nrows(), self.w.ncols());
            return Err(dim_err("W", expected, w));
        }
        check_finite("W", w)?;
        let norm = w.norm();
        if norm > self.weight_bound {
            return Err(crate::config::ConfigError::new(
                "weight_bound",
                format!(
                    "initial ||W||_F = {norm} exceeds the bound {}",
                    self.weight_bound
                ),
            )
            .into());
        }
        self.w.copy_from(w);
        self.weight_norm = norm;
        Ok(())
    }

    /// Basis vector `Phi` of the last accepted or attempted sample (zeros before the first).
    pub fn phi(&self) -> &DVector<f64> {
        &self.phi
    }

    /// The basis.
    pub fn basis(&self) -> &SigmoidBasis {
        &self.basis
    }

    /// Number of basis functions `N`.
    pub fn n_basis(&self) -> usize {
        self.phi.len()
    }

    /// Number of compensation outputs `nu`.
    pub fn n_outputs(&self) -> usize {
        self.nu
    }

    /// Sample period, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Filtered state `x_f` of (24a) (law (32) only).
    pub fn x_f(&self) -> Option<&DVector<f64>> {
        match &self.law {
            LawParts::ParamError(p) => Some(&p.state.x_f),
            LawParts::EMod { .. } => None,
        }
    }

    /// Filtered basis `Phi_f` of (24b) (law (32) only).
    pub fn phi_f(&self) -> Option<&DVector<f64>> {
        match &self.law {
            LawParts::ParamError(p) => Some(&p.state.phi_f),
            LawParts::EMod { .. } => None,
        }
    }

    /// Filtered regressor matrix `L` of (28a), `N x N` (law (32) only).
    pub fn l_matrix(&self) -> Option<&DMatrix<f64>> {
        match &self.law {
            LawParts::ParamError(p) => Some(&p.state.l),
            LawParts::EMod { .. } => None,
        }
    }

    /// Auxiliary matrix `Q` of (28b), `nx x N` (law (32) only).
    pub fn q_matrix(&self) -> Option<&DMatrix<f64>> {
        match &self.law {
            LawParts::ParamError(p) => Some(&p.state.q),
            LawParts::EMod { .. } => None,
        }
    }

    /// Health indicators. The smallest eigenvalue of `L` is computed here (allocates; do
    /// not call it every sample).
    pub fn monitor(&self) -> NnMonitor {
        let min_eig_l = match &self.law {
            LawParts::ParamError(p) => Some(
                p.state
                    .l
                    .clone()
                    .symmetric_eigenvalues()
                    .iter()
                    .copied()
                    .fold(f64::INFINITY, f64::min),
            ),
            LawParts::EMod { .. } => None,
        };
        NnMonitor {
            weight_norm: self.weight_norm,
            min_eig_l,
            max_abs_uf: self.max_abs_uf,
            steps: self.steps,
        }
    }

    /// Back to the state after construction: `W = 0`, zero tap history, zero filters and
    /// monitors.
    pub fn reset(&mut self) {
        self.history.clear();
        self.w.fill(0.0);
        self.weight_norm = 0.0;
        self.max_abs_uf = 0.0;
        self.steps = 0;
        self.phi.fill(0.0);
        if let LawParts::ParamError(p) = &mut self.law {
            p.reset();
        }
    }
}

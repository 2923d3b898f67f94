//! The per-sample [`CompositeCompensator::step`] as named stages, in this order ([module
//! docs](super), "Per-sample semantics"): input checks, basis `Phi_k`
//! ([`basis_stage`](CompositeCompensator::basis_stage)), output `u_f[k] = W_k^T Phi_k`,
//! filtered regressor `Psi[k]` and `y0[k]` from the filter states, learning signals
//! (low-passed), windowed `L`, `Q`, normalised gradient, regularised Newton step, weight
//! checks, commit. Everything before the commit writes only the scratch and the excitation
//! and basis histories, so a rejected update leaves weights, filters and `L`, `Q` as they
//! were.

use super::CompositeCompensator;
use crate::lti::kernel::{
    cholesky_in_place, gemm_by_columns, solve_in_place, symmetric_lower_mul_sub,
};
use crate::nn::{Divergence, NnStatus};

impl CompositeCompensator {
    /// Processes sample `k` (module docs): writes `u_f[k] = W_k^T Phi_k` into `uf` and
    /// advances weights, `L`, `Q` and the filters. `x` is ignored (may be empty).
    ///
    /// Does not allocate. On a non-finite input nothing is changed and `uf` is set to 0; on
    /// a rejected update (non-finite or `||W||_F > weight_bound`) `uf` keeps this sample's
    /// output and everything but the excitation and basis histories stays as before the
    /// call.
    pub fn step(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX, the only feature `step_avx` is compiled for.
            return unsafe { self.step_avx(d, y, x, uf) };
        }
        self.step_body(d, y, x, uf)
    }

    /// [`step`](Self::step) compiled for AVX (4 lanes instead of SSE2's 2; no FMA, so the
    /// roundings are those of the baseline build).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn step_avx(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        self.step_body(d, y, x, uf)
    }

    /// The body of [`step`](Self::step), for the baseline target: the stages in order (all
    /// inlined, so that the AVX build compiles them for AVX too).
    #[inline(always)]
    fn step_body(&mut self, d: &[f64], y: &[f64], _x: &[f64], uf: &mut [f64]) -> NnStatus {
        if let Err(status) = self.check_inputs(d, y, uf) {
            return status;
        }
        self.basis_stage(d);
        if let Err(status) = self.output_stage(uf) {
            return status;
        }
        self.regressor_stage(y);
        self.learning_signals_stage();
        let tr = self.window_stage();
        if self.learn {
            self.gradient_stage(tr);
            if let Err(status) = self.newton_stage(tr) {
                return status;
            }
        } else {
            // frozen: the weights stay, L, Q and the filters go on
            self.scratch.w_new.copy_from(&self.state.w);
        }
        let norm = match self.checked_norm() {
            Ok(norm) => norm,
            Err(status) => return status,
        };
        self.commit(norm, uf);
        NnStatus::Ok
    }

    /// Slice lengths, then finiteness of `d` and `y` (`uf` zeroed on a non-finite input).
    #[inline(always)]
    fn check_inputs(&self, d: &[f64], y: &[f64], uf: &mut [f64]) -> Result<(), NnStatus> {
        let cfg = &self.config;
        for (what, got, expected) in [
            ("d", d.len(), cfg.nd),
            ("y", y.len(), cfg.ny),
            ("uf", uf.len(), cfg.nu),
        ] {
            if got != expected {
                return Err(NnStatus::LengthMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        for (signal, values) in [("d", d), ("y", y)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                uf.fill(0.0);
                return Err(NnStatus::Diverged {
                    reason: Divergence::NonFiniteInput { signal, index },
                });
            }
        }
        Ok(())
    }

    /// `u_f[k] = W_k^T Phi_k` into `uf` (`uf` zeroed if it is not finite).
    #[inline(always)]
    fn output_stage(&mut self, uf: &mut [f64]) -> Result<(), NnStatus> {
        let (cfg, st, sc) = (&self.config, &self.state, &mut self.scratch);
        let n = cfg.layout.n;
        for i in 0..cfg.nu {
            sc.uf[i] = st.w.rows(i * n, n).dot(&st.phi);
        }
        if sc.uf.iter().any(|v| !v.is_finite()) {
            uf.fill(0.0);
            return Err(NnStatus::Diverged {
                reason: Divergence::NonFiniteOutput,
            });
        }
        uf.copy_from_slice(sc.uf.as_slice());
        Ok(())
    }

    /// `Psi[k]` and `y0[k] = y[k] - G_yu[u_f][k]` from the filter states at `k` (driven by
    /// samples up to `k - 1`): tap `j` of a channel is its tap 0 delayed by `j m_q` samples,
    /// read from the ring buffer of `C z`.
    #[inline(always)]
    fn regressor_stage(&mut self, y: &[f64]) {
        let (cfg, st, sc) = (&self.config, &mut self.state, &mut self.scratch);
        let (n, nu, hist) = (cfg.layout.n, cfg.nu, cfg.layout.hist);
        gemm_by_columns(&mut sc.cz, 1.0, &cfg.channel.c, &st.z, 0.0);
        let block = cfg.layout.groups.len() * nu;
        st.psi_hist
            .columns_mut(st.newest * block, block)
            .copy_from(&sc.cz.columns(0, block));
        for i in 0..nu {
            for (q, g) in cfg.layout.groups.iter().enumerate() {
                for j in 0..g.taps {
                    let slot = super::features::ring_slot(st.newest, j * g.spacing, hist);
                    sc.psi
                        .column_mut(i * n + g.offset + j)
                        .copy_from(&st.psi_hist.column(slot * block + q * nu + i));
                }
            }
            if cfg.basis.bias {
                sc.psi
                    .column_mut(i * n + n - 1)
                    .copy_from(&sc.cz.column(block + i));
            }
        }
        sc.y.copy_from_slice(y);
        sc.y0.copy_from(&sc.y);
        sc.y0 -= sc.cz.column(block + nu);
    }

    /// The learning signals `Psi`, `y0`, `y`: low-passed copies when `error_cutoff_hz > 0`
    /// (the new low-pass states wait in the scratch for the commit).
    #[inline(always)]
    fn learning_signals_stage(&mut self) {
        let (cfg, st, sc) = (&self.config, &self.state, &mut self.scratch);
        if let (Some(pole), Some(s), Some(next)) = (
            cfg.error_pole,
            st.error_lp.as_ref(),
            sc.error_lp_next.as_mut(),
        ) {
            use super::filter::ErrorLowPass;
            let (psi, y0, y) = (
                sc.psi_l.as_mut_slice(),
                sc.y0_l.as_mut_slice(),
                sc.y_l.as_mut_slice(),
            );
            ErrorLowPass::apply(pole, &s.psi, &mut next.psi, sc.psi.as_slice(), psi);
            ErrorLowPass::apply(pole, &s.y0, &mut next.y0, sc.y0.as_slice(), y0);
            ErrorLowPass::apply(pole, &s.y, &mut next.y, sc.y.as_slice(), y);
        } else {
            sc.psi_l.copy_from(&sc.psi);
            sc.y0_l.copy_from(&sc.y0);
            sc.y_l.copy_from(&sc.y);
        }
    }

    /// `L+ = alpha L + beta Psi^T Psi`, `Q+ = alpha Q - beta Psi^T y0` with sample `k`, into
    /// the scratch; returns `tr L+`.
    #[inline(always)]
    fn window_stage(&mut self) -> f64 {
        let (cfg, st, sc) = (&self.config, &self.state, &mut self.scratch);
        // L+ = alpha L + beta Psi^T Psi as rank-one updates with the rows of Psi, on the
        // lower triangle only (all that the Newton step and the monitor read)
        sc.psi_t.tr_copy_from(&sc.psi_l);
        sc.l_new.copy_from(&st.l_mat);
        for r in 0..cfg.ny {
            let col = sc.psi_t.column(r);
            sc.l_new
                .syger(cfg.beta, &col, &col, if r == 0 { cfg.alpha } else { 1.0 });
        }
        sc.q_new.copy_from(&st.q_vec);
        sc.q_new.gemv_tr(-cfg.beta, &sc.psi_l, &sc.y0_l, cfg.alpha);
        sc.l_new.trace()
    }

    /// `w+ = w - ts gamma Psi^T y / (eps + l tr L)` (normalised gradient) into the scratch.
    #[inline(always)]
    fn gradient_stage(&mut self, tr: f64) {
        let (cfg, st, sc) = (&self.config, &self.state, &mut self.scratch);
        // gradient: g = Psi^T y
        sc.g.gemv_tr(1.0, &sc.psi_l, &sc.y_l, 0.0);
        sc.w_new.copy_from(&st.w);
        let mu = cfg.ts * cfg.gamma / (cfg.eps + cfg.l * tr);
        sc.w_new.axpy(-mu, &sc.g, 1.0);
    }

    /// `w+ -= kappa (L + (delta tr L + eps) I)^{-1} M`, `M = L w - Q` (regularised Newton
    /// step), with the time-sliced factorization of a snapshot of `L + reg I`: one slice of
    /// columns per sample, the solve with the latest complete factor rescaled by the trace
    /// ratio. A pivot that is not positive rejects the update.
    #[inline(always)]
    fn newton_stage(&mut self, tr: f64) -> Result<(), NnStatus> {
        let (cfg, st, sc) = (&self.config, &mut self.state, &mut self.scratch);
        if cfg.kappa > 0.0 {
            let p = cfg.layout.n * cfg.nu;
            symmetric_lower_mul_sub(
                sc.l_new.as_slice(),
                st.w.as_slice(),
                sc.q_new.as_slice(),
                sc.m.as_mut_slice(),
            );
            // time-sliced factorization: a snapshot of L + reg I is factored over
            // `newton_slices` samples; the solve uses the latest complete factor
            let reg = cfg.delta * tr + cfg.eps;
            if st.slice == 0 {
                st.fact_work.copy_from(&sc.l_new);
                for i in 0..p {
                    st.fact_work[(i, i)] += reg;
                }
                st.work_trace = tr + p as f64 * reg;
            }
            let cols = cfg.slices[st.slice]..cfg.slices[st.slice + 1];
            if cholesky_in_place(
                st.fact_work.as_mut_slice(),
                p,
                st.work_inv.as_mut_slice(),
                cols,
            )
            .is_err()
            {
                return Err(NnStatus::Diverged {
                    reason: Divergence::NonFiniteWeights,
                });
            }
            st.slice += 1;
            if st.slice + 1 == cfg.slices.len() {
                std::mem::swap(&mut st.fact, &mut st.fact_work);
                std::mem::swap(&mut st.fact_inv, &mut st.work_inv);
                st.fact_trace = st.work_trace;
                st.fact_ready = true;
                st.slice = 0;
            }
            if st.fact_ready {
                // a stale factor is rescaled by the growth of the trace since its snapshot
                // (the excitation level changes fast at the start and along a ramp), so
                // that the step stays a fraction of the way to the least-squares solution
                solve_in_place(
                    st.fact.as_slice(),
                    st.fact_inv.as_slice(),
                    sc.m.as_mut_slice(),
                );
                let scale = st.fact_trace / (tr + p as f64 * reg);
                sc.w_new.axpy(-cfg.kappa * scale, &sc.m, 1.0);
            }
        }
        Ok(())
    }

    /// `||w+||`, or the rejection when it is not finite or above `weight_bound`.
    #[inline(always)]
    fn checked_norm(&self) -> Result<f64, NnStatus> {
        let norm = self.scratch.w_new.norm();
        if !norm.is_finite() {
            return Err(NnStatus::Diverged {
                reason: Divergence::NonFiniteWeights,
            });
        }
        let bound = self.config.weight_bound;
        if norm > bound {
            return Err(NnStatus::Diverged {
                reason: Divergence::WeightBound { norm, bound },
            });
        }
        Ok(norm)
    }

    /// Commits the update: the low-pass states, `W`, `L`, `Q`, then advances the filters
    /// `z+ = A_d z + B_d input` (per column: `Phi_k` tap 0 per channel, the bias, `u_f[k]`)
    /// and the monitors.
    #[inline(always)]
    fn commit(&mut self, norm: f64, uf: &[f64]) {
        let (cfg, st, sc) = (&self.config, &mut self.state, &mut self.scratch);
        let nu = cfg.nu;
        let nq = cfg.layout.groups.len();
        let block = nq * nu;
        std::mem::swap(&mut st.error_lp, &mut sc.error_lp_next);
        std::mem::swap(&mut st.w, &mut sc.w_new);
        std::mem::swap(&mut st.l_mat, &mut sc.l_new);
        std::mem::swap(&mut st.q_vec, &mut sc.q_new);
        // filters: z+ = A_d z + B_d input (per column)
        cfg.channel.advance(&st.z, &mut sc.z_next);
        for i in 0..nu {
            let b = cfg.channel.bd.column(i);
            for q in 0..nq {
                sc.z_next.column_mut(q * nu + i).axpy(sc.phi0[q], &b, 1.0);
            }
            sc.z_next.column_mut(block + i).axpy(1.0, &b, 1.0);
        }
        sc.z_next
            .column_mut(block + nu)
            .gemv(1.0, &cfg.channel.bd, &sc.uf, 1.0);
        std::mem::swap(&mut st.z, &mut sc.z_next);
        st.weight_norm = norm;
        for v in uf.iter() {
            st.max_abs_uf = st.max_abs_uf.max(v.abs());
        }
        st.steps += 1;
    }
}

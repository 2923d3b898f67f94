//! Law (32)'s fixed data, filter states and scratch, and the sampled filters (24) and (28)
//! (see the [module docs](super) of `nn`, "Discretization").
//!
//! Over one sample `[t_k, t_k + ts)` the inputs `x_k`, `Phi_k` and the weights `W_k` are
//! held. (24) is then solved exactly: with `a(τ) = e^{-τ/k}`,
//! `Phi_f(τ) = Phi_k + a(τ) e`, `e = Phi_f[k] - Phi_k`, and `x_f(τ) = x_k + a(τ) ε`,
//! `ε = x_f[k] - x_k`. The bracket of (28b) becomes `b(τ) = b0 + a(τ) b1` with
//! `b0 = -A x_k + B_u W_kᵀ Phi_k` and `b1 = -ε / k - A ε + B_u W_kᵀ e`, so both integrands
//! of (28) are polynomials of degree 2 in `a(τ)`:
//!
//! - `L[k+1] = e^{-l ts} L[k] + I0 Phi_k Phi_kᵀ + I1 (Phi_k eᵀ + e Phi_kᵀ) + I2 e eᵀ`,
//! - `Q[k+1] = e^{-l ts} Q[k] + b0 (I0 Phi_k + I1 e)ᵀ + b1 (I1 Phi_k + I2 e)ᵀ`,
//!
//! with `I_n = ∫_0^ts e^{-l (ts - τ)} e^{-n τ / k} dτ
//! = e^{-min(l, n/k) ts} (1 - e^{-|l - n/k| ts}) / |l - n/k|` (`ts e^{-l ts}` when
//! `l = n/k`), evaluated with `expm1` ([`held_integrals`]). This is exact for those inputs;
//! [`MatrixFilter::ExponentialEuler`] instead holds `Phi_f Phi_fᵀ` and `b Phi_fᵀ` at their
//! `τ = 0` values (`L[k+1] = e^{-l ts} L[k] + I0 Phi_f[k] Phi_f[k]ᵀ`, first order in `ts`).
//!
//! Optionally the law works in other coordinates of (12), `z = T x` (`T`: `r x nx`, e.g. a
//! balanced realization of the minimal part, `A_z = T A T⁺`, `B_z = T B_u` given by the
//! caller): the state passed to the step is then mapped by `T` before it enters (24).

use nalgebra::{DMatrix, DVector};

use super::law::{MatrixFilter, ParamErrorLaw, WeightIntegrator};
use crate::lti::kernel::{dot, gemv_acc, nonzero_rows};

/// `[I0, I1, I2]`, `I_n = ∫_0^ts e^{-l (ts - τ)} e^{-n τ / k} dτ` (module docs), each as the
/// integral of a decaying exponential so that no term overflows: `I0 = (1 - e^{-l ts}) / l`
/// exactly as the exponential-Euler coefficient.
pub(crate) fn held_integrals(ts: f64, k: f64, l: f64) -> [f64; 3] {
    let mut out = [-(-l * ts).exp_m1() / l, 0.0, 0.0];
    for (n, o) in out.iter_mut().enumerate().skip(1) {
        let rate = n as f64 / k;
        let c = (l - rate).abs();
        let decay = (-l.min(rate) * ts).exp();
        *o = if c == 0.0 {
            decay * ts
        } else {
            decay * (-(-c * ts).exp_m1() / c)
        };
    }
    out
}

/// Fixed data of law (32): the closed-loop matrices and the exact filter coefficients.
#[derive(Debug, Clone)]
pub(super) struct ParamErrorConfig {
    pub(super) sigma: f64,
    pub(super) k: f64,
    /// `A` of (12) in the law's coordinates, `r x r`.
    pub(super) a: DMatrix<f64>,
    /// `B_u` of (12) in the law's coordinates, `r x nu`.
    pub(super) b_u: DMatrix<f64>,
    /// Map `T` (`r x nx`) from the state given to the step to the law's coordinates
    /// (`None`: the identity, `r = nx`).
    pub(super) x_map: Option<DMatrix<f64>>,
    /// Rows of `B_u` that take part in products: `B_u` is zero below this row (for (12),
    /// the lower half `n..2n`), rounded up to a multiple of 8 (the block of [`dot`]) so that
    /// skipping the zero rows leaves every sum bit-identical (capped at `r`).
    pub(super) bu_rows: usize,
    /// `exp(-ts / k)`.
    pub(super) alpha_f: f64,
    /// `exp(-l ts)`.
    pub(super) alpha_l: f64,
    /// `[I0, I1, I2]` of [`held_integrals`]; `I0 = (1 - exp(-l ts)) / l`.
    pub(super) i_held: [f64; 3],
    /// Exact sampling of (28) ([`MatrixFilter::Exact`]).
    pub(super) exact: bool,
    /// Semi-implicit weight step (see [`WeightIntegrator`]).
    pub(super) semi_implicit: bool,
    /// Eigenvalues of `G = B_uᵀ B_u` (nu).
    pub(super) g_eig: DVector<f64>,
    /// Orthonormal eigenvectors of `G` (nu x nu, columns).
    pub(super) g_vec: DMatrix<f64>,
}

/// Filter states of law (32), eqs. (24) and (28).
#[derive(Debug, Clone)]
pub(super) struct FilterState {
    pub(super) x_f: DVector<f64>,
    pub(super) phi_f: DVector<f64>,
    pub(super) l: DMatrix<f64>,
    pub(super) q: DMatrix<f64>,
}

/// Scratch of law (32).
#[derive(Debug, Clone)]
pub(super) struct ParamErrorScratch {
    /// `x_k` in the law's coordinates.
    pub(super) x: DVector<f64>,
    /// `b0` (exact) or the sample-`k` bracket (exponential Euler).
    pub(super) bracket: DVector<f64>,
    /// `b1` (exact).
    bracket1: DVector<f64>,
    /// `ε = x_f[k] - x_k` (exact).
    x_gap: DVector<f64>,
    /// `e = Phi_f[k] - Phi_k` (exact).
    phi_gap: DVector<f64>,
    /// `I0 Phi_k + I1 e` and `I1 Phi_k + I2 e` (exact).
    g0: DVector<f64>,
    g1: DVector<f64>,
    pub(super) w_phi_f: DVector<f64>,
    w_gap: DVector<f64>,
    pub(super) wt_l: DMatrix<f64>,
    pub(super) m: DMatrix<f64>,
    pub(super) mt_b: DMatrix<f64>,
    /// Right-hand side of the semi-implicit step, in `G`'s eigenbasis (n x nu).
    pub(super) rhs: DMatrix<f64>,
    /// `I + c lambda_j L` for `j = 0..nu` side by side, factored in place (n x n nu).
    pub(super) chol: DMatrix<f64>,
}

/// Law (32)'s configuration, state and scratch.
#[derive(Debug, Clone)]
pub(super) struct ParamErrorParts {
    pub(super) config: ParamErrorConfig,
    pub(super) state: FilterState,
    pub(super) scratch: ParamErrorScratch,
}

impl ParamErrorParts {
    /// Parts for `N = n` basis functions and `nu` outputs; shapes checked by the caller.
    pub(super) fn new(
        p: &ParamErrorLaw,
        a: &DMatrix<f64>,
        b_u: &DMatrix<f64>,
        x_map: Option<&DMatrix<f64>>,
        n: usize,
        ts: f64,
    ) -> Self {
        let (r, nu) = b_u.shape();
        let g_eigen = (b_u.transpose() * b_u).symmetric_eigen();
        Self {
            config: ParamErrorConfig {
                sigma: p.sigma,
                k: p.k,
                a: a.clone(),
                b_u: b_u.clone(),
                x_map: x_map.cloned(),
                bu_rows: nonzero_rows(b_u),
                alpha_f: (-ts / p.k).exp(),
                alpha_l: (-p.l * ts).exp(),
                i_held: held_integrals(ts, p.k, p.l),
                exact: p.matrix_filter == MatrixFilter::Exact,
                semi_implicit: p.integrator == WeightIntegrator::SemiImplicit,
                g_eig: g_eigen.eigenvalues.clone(),
                g_vec: g_eigen.eigenvectors.clone(),
            },
            state: FilterState {
                x_f: DVector::zeros(r),
                phi_f: DVector::zeros(n),
                l: DMatrix::zeros(n, n),
                q: DMatrix::zeros(r, n),
            },
            scratch: ParamErrorScratch {
                x: DVector::zeros(r),
                bracket: DVector::zeros(r),
                bracket1: DVector::zeros(r),
                x_gap: DVector::zeros(r),
                phi_gap: DVector::zeros(n),
                g0: DVector::zeros(n),
                g1: DVector::zeros(n),
                w_phi_f: DVector::zeros(nu),
                w_gap: DVector::zeros(nu),
                wt_l: DMatrix::zeros(nu, n),
                m: DMatrix::zeros(r, n),
                mt_b: DMatrix::zeros(n, nu),
                rhs: DMatrix::zeros(n, nu),
                chol: DMatrix::zeros(n, n * nu),
            },
        }
    }

    /// States of (12) the law works with (`r`).
    pub(super) fn n_law_states(&self) -> usize {
        self.config.a.nrows()
    }

    /// Length of the state passed to the step (`nx`: `T`'s columns, or `r`).
    pub(super) fn n_input_states(&self) -> usize {
        self.config
            .x_map
            .as_ref()
            .map_or(self.config.a.nrows(), |t| t.ncols())
    }

    /// Advances (24) and (28) from sample `k` to `k + 1` for `x_k` (given coordinates),
    /// `Phi_k` and the weights `W_k` held over the sample (module docs). Allocation-free.
    pub(super) fn advance_filters(&mut self, x: &[f64], phi: &DVector<f64>, w: &DMatrix<f64>) {
        let (c, s, sc) = (&self.config, &mut self.state, &mut self.scratch);
        match &c.x_map {
            None => sc.x.copy_from_slice(x),
            Some(t) => {
                let xs = sc.x.as_mut_slice();
                xs.fill(0.0);
                gemv_acc(xs, &[(1.0, t.as_slice(), x)]);
            }
        }
        let nx = c.a.nrows();
        let n = s.phi_f.len();
        let inv_k = 1.0 / c.k;
        let (q, alpha_l) = (s.q.as_mut_slice(), c.alpha_l);
        if c.exact {
            let [i0, i1, i2] = c.i_held;
            let (xk, phik) = (sc.x.as_slice(), phi.as_slice());
            // gaps of the filters to their held inputs
            for ((g, &xf), &xi) in sc.x_gap.iter_mut().zip(s.x_f.as_slice()).zip(xk) {
                *g = xf - xi;
            }
            for ((g, &pf), &pi) in sc.phi_gap.iter_mut().zip(s.phi_f.as_slice()).zip(phik) {
                *g = pf - pi;
            }
            let (e, wv) = (sc.phi_gap.as_slice(), w.as_slice());
            for j in 0..sc.w_phi_f.len() {
                sc.w_phi_f[j] = dot(&wv[j * n..(j + 1) * n], phik);
                sc.w_gap[j] = dot(&wv[j * n..(j + 1) * n], e);
            }
            // b0 = -A x_k + B_u W_kᵀ Phi_k, b1 = -ε / k - A ε + B_u W_kᵀ e
            let b0 = sc.bracket.as_mut_slice();
            b0.fill(0.0);
            gemv_acc(
                b0,
                &[
                    (-1.0, c.a.as_slice(), xk),
                    (1.0, c.b_u.as_slice(), sc.w_phi_f.as_slice()),
                ],
            );
            let b1 = sc.bracket1.as_mut_slice();
            for (b, &g) in b1.iter_mut().zip(sc.x_gap.as_slice()) {
                *b = -inv_k * g;
            }
            gemv_acc(
                b1,
                &[
                    (-1.0, c.a.as_slice(), sc.x_gap.as_slice()),
                    (1.0, c.b_u.as_slice(), sc.w_gap.as_slice()),
                ],
            );
            for ((g0, g1), (&pi, &ei)) in sc
                .g0
                .iter_mut()
                .zip(sc.g1.iter_mut())
                .zip(phik.iter().zip(e))
            {
                *g0 = i0 * pi + i1 * ei;
                *g1 = i1 * pi + i2 * ei;
            }
            // (28b): Q[k+1] = e^{-l ts} Q + b0 g0ᵀ + b1 g1ᵀ
            for ((qj, &g0j), &g1j) in q
                .chunks_exact_mut(nx)
                .zip(sc.g0.as_slice())
                .zip(sc.g1.as_slice())
            {
                for ((qij, &b0i), &b1i) in qj.iter_mut().zip(b0.iter()).zip(b1.iter()) {
                    *qij = alpha_l * *qij + g0j * b0i + g1j * b1i;
                }
            }
            // (28a), lower triangle then mirrored, so that L stays exactly symmetric
            for j in 0..n {
                let (pj, ej) = (phik[j], e[j]);
                for i in j..n {
                    let (pi, ei) = (phik[i], e[i]);
                    let v = alpha_l * s.l[(i, j)]
                        + (i0 * (pi * pj) + i1 * (pi * ej + ei * pj) + i2 * (ei * ej));
                    s.l[(i, j)] = v;
                    s.l[(j, i)] = v;
                }
            }
        } else {
            // bracket of (28b) at sample k: (x - x_f)/k - A x_f + B_u W_k^T Phi_f
            let br = sc.bracket.as_mut_slice();
            for ((b, &xi), &xfi) in br.iter_mut().zip(sc.x.as_slice()).zip(s.x_f.as_slice()) {
                *b = -inv_k * xfi + inv_k * xi;
            }
            let (wv, phi_f) = (w.as_slice(), s.phi_f.as_slice());
            for (j, wpf) in sc.w_phi_f.as_mut_slice().iter_mut().enumerate() {
                *wpf = dot(&wv[j * n..(j + 1) * n], phi_f);
            }
            gemv_acc(
                br,
                &[
                    (-1.0, c.a.as_slice(), s.x_f.as_slice()),
                    (1.0, c.b_u.as_slice(), sc.w_phi_f.as_slice()),
                ],
            );
            // (28b) with the bracket and Phi_f held at their sample-k values
            let beta_l = c.i_held[0];
            for (qj, &pfj) in q.chunks_exact_mut(nx).zip(phi_f) {
                let a = beta_l * pfj;
                for (qij, &bi) in qj.iter_mut().zip(br.iter()) {
                    *qij = a * bi + alpha_l * *qij;
                }
            }
            // (28a), written out so that L stays exactly symmetric
            for j in 0..n {
                for i in j..n {
                    let v = alpha_l * s.l[(i, j)] + beta_l * (s.phi_f[i] * s.phi_f[j]);
                    s.l[(i, j)] = v;
                    s.l[(j, i)] = v;
                }
            }
        }
        // (24a,b) exactly for x and Phi held over the sample
        let one_minus = 1.0 - c.alpha_f;
        s.x_f.axpy(one_minus, &sc.x, c.alpha_f);
        s.phi_f.axpy(one_minus, phi, c.alpha_f);
    }

    /// Zero filters.
    pub(super) fn reset(&mut self) {
        self.state.x_f.fill(0.0);
        self.state.phi_f.fill(0.0);
        self.state.l.fill(0.0);
        self.state.q.fill(0.0);
    }
}

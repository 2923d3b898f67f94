//! Filtered-regressor composite learning law (beyond the paper): the NN output is learned as
//! a true feedforward through the known closed-loop channel from `u_f` to `y`.
//!
//! # Why
//! Law (18) correlates the *unfiltered* basis with `y`, and law (32) learns from state
//! residuals whose `u_f` and `d` input matrices have disjoint supports in (12); with the
//! paper's nearly constant sigmoid both act like integral action on `y`. Here the basis is
//! normalised and spread over time, and the regressor is the basis *filtered by the plant
//! channel it acts through* ("filtered-x", as in FxLMS), so that the learning problem is a
//! linear least-squares problem in `w = vec(W)`.
//!
//! # Basis
//! Basis channels `q`, each a scalar signal `phi_q[k]` (zero before the first sample) read at
//! `taps_q` taps spaced `m_q` samples: `Phi_{q,j}[k] = phi_q[k - j m_q]`. With the centred
//! sigmoid `S0(v) = S(v) - S(0)`, `S(v) = a / (1 + exp(-b v)) - c`:
//! - displacement, per excitation channel `c` (`taps`, `m = tap_spacing`):
//!   `phi = S0(s d_c[k])`, `s = input_scale` (1/m);
//! - rate, per excitation channel (`rate_taps > 0`; `rate_taps` taps spaced
//!   `rate_tap_spacing`, 0 = `tap_spacing`): `phi = S0(s_v v_c[k])` with the backward
//!   difference `v_c[k] = (d_c[k] - d_c[k - m_v]) / (m_v ts)` (m/s, `d = 0` before the start),
//!   `s_v = rate_scale` (s/m), `m_v = rate_lag`;
//! - with `rate_abs`, the even part `|S0(s_v v_c[k])|` per excitation channel, same taps as
//!   the rate (compression/rebound damping asymmetry `c v + c' |v|`);
//! - velocity, per excitation channel (`velocity_taps > 0`, spaced `velocity_tap_spacing`,
//!   0 = `tap_spacing`): `phi = S0(s_w w_c[k])`, `s_w = velocity_scale` (s/m), where `w_c` is
//!   the strut velocity that a model of the emulated system predicts from `d` (for the QM rig
//!   [`QmParams::strut_velocity_model`](crate::model::qm::QmParams::strut_velocity_model): the
//!   Table II body as one rigid body on the two struts, ZOH-discretized here:
//!   `w[k] = C x[k] + D d[k]`, `x[k+1] = A x[k] + B d[k]`). The rig's strut friction
//!   `F_c tanh(w / w_f)` and its compression/rebound damping switch with the sign of the
//!   *strut* velocity, which near the body modes is far from the road's rate `d'`.
//!
//! The rate and velocity channels are sign-like; with `channel_cutoff_hz > 0` each is passed
//! after `S0` through the critically damped low-pass `(p / (s + p))^2`,
//! `p = 2 pi channel_cutoff_hz`, as two exact first-order sections
//! `s+ = e^{-p ts} s + (1 - e^{-p ts}) x` (the displacement channels are not filtered).
//!
//! [`BasisShape::Linear`] replaces `S0(x)` by `x` (`a`, `b`, `c` unused). An optional constant
//! `1` comes last. Order: displacement channels (`n = c taps + j`), then rate channels
//! (`n = nd taps + c rate_taps + j`), then the `|.|` channels, then the velocity channels,
//! then the bias; `N = nd (taps + rate_taps (1 + rate_abs) + velocity_taps) (+1)`. Defaults:
//! `a = 2, b = 2, c = 1` (`S(v) = tanh(v)`), `input_scale = 400 /m` (`s max|d| = 1` for the
//! paper's 2.5 mm: mildly saturating), 6 taps 10 ms apart, 2 velocity taps 20 ms apart with
//! `velocity_scale = 300 s/m` (switching within ~3 mm/s of zero velocity) low-passed at
//! 12 Hz, bias on, no rate channels (`N = 17`, 34 weights).
//!
//! # Filtered regressor
//! `G_yu = -C (sI - A)^{-1} B_u` is the channel from `u_f` to `y` of (12) (which is fed
//! `-u_f`), ZOH-discretized at `ts`: `(A_d, B_d, C)` with `B_d = -∫_0^ts e^{A t} dt B_u`. With
//! `w = vec(W)` (column-major, index `i N + n` for basis `n`, output `i`), the regressor
//! matrix `Psi[k]` (`ny x N nu`) has the columns `psi_{n,i} = G_yu[e_i Phi_n]`, so that for
//! constant weights `G_yu[u_f] = Psi w`. Since tap `j` is tap `0` delayed by `j m` samples
//! of the same channel signal (zero before the start), `psi_{(q,j),i}[k] =
//! psi_{(q,0),i}[k - j m_q]` exactly, for the rate channels as for the displacement channels:
//! only `n_q nu` (+ `nu` for the bias) filter copies of `nx` states run, and a delay line of
//! their outputs holds the rest. `G_yu` is first reduced to a minimal realization (26 of 32
//! states for the paper loop), then by balanced truncation ([`balred`]) to the smallest order
//! whose H-infinity error bound `2 sum(discarded Hankel singular values)` is at most
//! `filter_tol` (default 1e-3) times the largest one (12 states for the paper loop: the
//! HSVs drop 160x after the 12th; `filter_tol = 0` keeps the minimal realization), and
//! brought to real Schur form by orthogonal transformations, so `A_d z` is a quasi-triangular
//! product. Another copy runs on the actual `u_f` sequence:
//! `y_uf = G_yu[u_f]`, and `y0 = y - y_uf` is the error that would occur without
//! compensation (exact for the nominal model whatever the weight history).
//!
//! # Learning law
//! With `error_cutoff_hz > 0` the learning signals `Psi`, `y0` and `y` below are first passed,
//! entry by entry, through the same critically damped second-order low-pass as the channels
//! (cut-off `error_cutoff_hz`, default 20 Hz): the fit then weights only the band where the
//! nominal `G_yu` is trustworthy. Filtering both sides of `y0 + Psi w = 0` by the same linear
//! filter keeps its solution for constant weights. ([`regressor`](CompositeCompensator::regressor)
//! and [`y0`](CompositeCompensator::y0) return the unfiltered signals.)
//!
//! Exponentially windowed information (forgetting rate `l`, exact for integrands held over
//! a sample, `alpha = e^{-l ts}`, `beta = (1 - alpha) / l`):
//! `L[k+1] = alpha L[k] + beta Psi[k]^T Psi[k]`, `Q[k+1] = alpha Q[k] - beta Psi[k]^T y0[k]`
//! (`L = ∫ e^{-l(t-τ)} Psi^T Psi`, `Q = -∫ e^{-l(t-τ)} Psi^T y0`), so that `L w = Q` is the
//! windowed least-squares condition for `y0 + Psi w = 0`, and `M = L w - Q` is the weight
//! error information (`M = L (w - w*)` when `y0 = -Psi w*`). With `L`, `Q` including sample
//! `k`, the update is
//!
//! ```text
//! w[k+1] = w[k] - ts gamma Psi[k]^T y[k] / (eps + l tr L)          (normalised gradient)
//!               - kappa (L + (delta tr L + eps) I)^{-1} M          (regularised Newton step)
//! ```
//!
//! with `kappa = 1 - e^{-rate ts}`. `l tr L` is the windowed mean of `||Psi||_F^2`, so the
//! gradient term has the rate `gamma` (1/s) whatever the excitation level; the Newton step
//! moves at most a fraction `kappa` of the way to the regularised least-squares solution
//! (`(L + delta tr L I)^{-1} L` has eigenvalues in `[0, 1)`), so it too is bounded whatever the
//! excitation level, and `w` relaxes to `L^{-1} Q` with the time constant `1 / rate` where
//! `L` is well excited. The step is a Cholesky solve on a preallocated `N nu` square
//! workspace. With `newton_slices = K > 1` the factorization of a snapshot of
//! `L + (delta tr L + eps) I` is spread over `K` samples (column slices of equal work) and the
//! step solves with the latest complete factor, rescaled by the ratio of the snapshot's trace
//! to the current one (so that a stale factor of a smaller `L`, at the start or along a ramp,
//! cannot overshoot); `K = 1` (default) factors the current matrix every sample. Only the
//! lower triangle of `L` is stored.
//!
//! # Per-sample semantics (as [`NnCompensator::step`](super::NnCompensator::step))
//! At sample `k`: push `d_k`, form `Phi_k`, output `u_f[k] = W_k^T Phi_k` (held over
//! `[k, k+1)`); read `Psi[k]` and `y_uf[k]` from the filter states (driven by samples up to
//! `k - 1`: the discrete channel has no feedthrough); update `L`, `Q`, `W`; advance the
//! filters with `Phi_k` and `u_f[k]`.
//!
//! # Tuning (see `configs/paper.toml`, `[nn.composite]`)
//! Tuned on the paper chirp (`configs/paper.toml`) only, with candidate bases screened on the
//! 40 rigs of `configs/paper-sweep.toml`. Paper-chirp ISE of `y` (20 s, m^2 s) of the default:
//! 1.80e-8 (1.76-1.88e-8 over sensor seeds 1-6). `l`: window `1/l` long enough to hold a period
//! or more of the slowest excitation frequency that matters, short enough to track a chirp
//! (default `l = 4 /s`; 3 / 5: 2.0 / 1.7e-8, but with `l = 5` the sweep's worst ratio to `lqr`
//! is 0.13 instead of 0.088). `rate`: how fast the Newton step follows the least-squares
//! solution (default 50 /s; 30 and 100 within 6 %; keep `delta >= 1e-6` when `rate` is high). `gamma`: the gradient correction
//! on the measured `y` (default 1 /s; 0.3-3 within 10 %). Slope `b`: 1-3 equal within 20 %,
//! 10 and above (saturated, sign-like displacement basis) worse. The `bias` term matters
//! (without it 100x worse on the rigid-body truth). Raise `delta` when `L` is poorly excited.
//!
//! Velocity channels: `velocity_scale` 100 / 300 / 1000 s/m gave 2.1 / 2.0 / 2.3e-8 (with the
//! 20-sample spacing and `l = 3`); `velocity_tap_spacing` 5 / 10 / 20 / 30 samples: 2.2 / 2.2
//! / 2.0 / 2.4e-8; 3 taps instead of 2 were worse on rigs with 2 samples of I/O delay and 3 ms
//! of valve lag (the sweep's hard cases). `channel_cutoff_hz` 8-20 Hz within 15 % and
//! `error_cutoff_hz` 15-30 Hz within 10 % on the chirp. Without the error low-pass the sweep's
//! worst ratio to `lqr` rose from 0.088 to 0.41; without either low-pass, sharp channels
//! (`velocity_scale` 100-300) raised the chirp ISE 100-250x.
//!
//! Rate channels (off by default): sign-like bases of `d'` have harmonics at 30-50 Hz, where
//! the nominal `G_yu` misses the rig's extra actuator lag and I/O delay; the least-squares
//! iteration through `y0` then grows an oscillation at the third harmonic of the excitation.
//! With `rate_scale = 40`, 6 taps and the error low-pass the chirp reached 1.80e-8 too, but 7
//! of the 40 sweep rigs (all with 2 samples of delay and >= 2 ms lag) went to ISE ~3e-3; a
//! channel low-pass at 5-15 Hz keeps such a rig bounded but gives back the gain on the chirp
//! (2.4-2.9e-8). Keep `rate_scale max|d'|` near 1 if they are used.
//!
//! Cost (`cargo bench --bench composite`, 2-core machine, step compiled for AVX at run time):
//! 5.3 us per step at the default size (34 weights, 12-state filter), 3.6 us without the
//! velocity channels (26 weights); `newton_slices = 2` saves ~0.4 us.
//!
//! # Safety
//! As the paper's laws: [`CompositeCompensator::step`] never allocates or panics on data;
//! non-finite inputs, a non-finite output, non-finite weights or `||W||_F > weight_bound`
//! are reported as [`NnStatus::Diverged`] and leave weights, filters and `L`, `Q` at their
//! last good values. [`CompositeCompensator::monitor`] gives `||W||_F`, `max |u_f|` and the
//! smallest eigenvalue of `L` (the persistent-excitation monitor).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::basis::{BasisConfig, SigmoidBasis};
use super::compensator::{
    Divergence, NnError, NnMonitor, NnStatus, check_finite, dim_err, gemm_by_columns,
};
use crate::config::{ConfigError, non_negative, positive};
use crate::lti::balred::{balred, hsvd, order_for_tolerance};
use crate::lti::discretize::Discretization;
use crate::lti::lyapunov::real_schur;
use crate::lti::{StateSpace, TimeBase};

/// Shape of the basis functions of the composite law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BasisShape {
    /// Centred sigmoid `S(s d) - S(0)`, `S(v) = a / (1 + exp(-b v)) - c`.
    #[default]
    Sigmoid,
    /// Linear `s d` (`a`, `b`, `c` unused): the adaptive FIR special case.
    Linear,
}

/// Scenario section `[nn.composite]`: basis and gains of the filtered-regressor composite
/// law (module docs). `Default` gives the tuned values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompositeLaw {
    /// Basis shape.
    pub shape: BasisShape,
    /// Sigmoid bound `a` (> 0).
    pub a: f64,
    /// Sigmoid slope `b` (> 0).
    pub b: f64,
    /// Sigmoid offset `c` (finite).
    pub c: f64,
    /// Factor from `d` (m) to the basis argument, 1/m (> 0); set `b input_scale max|d| ≈ 1`.
    pub input_scale: f64,
    /// Taps per excitation channel (>= 1).
    pub taps: usize,
    /// Tap spacing in samples (>= 1).
    pub tap_spacing: usize,
    /// Append a constant basis function.
    pub bias: bool,
    /// Taps per rate channel (0: no rate channels), spaced `rate_tap_spacing`.
    pub rate_taps: usize,
    /// Factor from the excitation rate `d'` (m/s) to the basis argument, s/m (> 0 when
    /// `rate_taps > 0`); set `rate_scale max|d'| ≈ 1` (module docs, "Tuning").
    pub rate_scale: f64,
    /// Spacing of the rate taps in samples (>= 1; 0 means `tap_spacing`).
    pub rate_tap_spacing: usize,
    /// Lag `m_v` (samples, >= 1) of the backward difference `(d[k] - d[k - m_v]) / (m_v ts)`.
    pub rate_lag: usize,
    /// Also append `|Phi_v|` for every rate tap (even part: damping asymmetry).
    pub rate_abs: bool,
    /// Taps per velocity channel (0: none), spaced `velocity_tap_spacing`. A velocity
    /// channel is `S0(s_w v_c)` of the strut velocity `v_c` predicted from `d` by the
    /// emulated system's model (module docs); it needs such a model (QM plant).
    pub velocity_taps: usize,
    /// Factor from the predicted strut velocity (m/s) to the basis argument, s/m (> 0 when
    /// `velocity_taps > 0`).
    pub velocity_scale: f64,
    /// Spacing of the velocity taps in samples (0 means `tap_spacing`).
    pub velocity_tap_spacing: usize,
    /// Cut-off (Hz) of the critically damped second-order low-pass applied to every rate and
    /// velocity channel after `S0` (0: none). Keeps the harmonics of these sign-like channels
    /// out of the band where the nominal `G_yu` is unreliable.
    pub channel_cutoff_hz: f64,
    /// Cut-off (Hz) of the critically damped second-order low-pass applied to the regressor
    /// `Psi`, to `y0` and to `y` before they enter `L`, `Q` and the gradient (0: none). The
    /// least-squares fit then weights only the band below it: above it the nominal `G_yu`
    /// is unreliable (rig lag and delay) and the iteration through `y0` may diverge there.
    pub error_cutoff_hz: f64,
    /// Balanced truncation of the regressor filter `G_yu` (>= 0): the smallest order whose
    /// H-infinity error bound `2 sum(discarded Hankel singular values)` is at most
    /// `filter_tol` times the largest one. 0 keeps the minimal realization.
    pub filter_tol: f64,
    /// Rate of the normalised gradient term, 1/s (>= 0).
    pub gamma: f64,
    /// Rate of the regularised Newton step on `M`, 1/s (>= 0).
    pub rate: f64,
    /// Samples over which one Cholesky factorization of the Newton matrix is spread (>= 1):
    /// the step then solves with a factor up to `2 newton_slices - 1` samples old, and its
    /// cost per sample is about `1 / newton_slices` of a factorization plus two triangular
    /// solves. 1 factors every sample.
    pub newton_slices: usize,
    /// Forgetting rate of `L` and `Q`, 1/s (> 0).
    pub l: f64,
    /// Regularisation of the Newton step relative to `tr L` (>= 0).
    pub delta: f64,
    /// Absolute floor of the normalisers `eps + l tr L` and `delta tr L + eps` (> 0), in the
    /// units of `L` (m^2 s per unit of `u_f`^2... i.e. `y^2 s / u_f^2`).
    pub eps: f64,
}

impl Default for CompositeLaw {
    fn default() -> Self {
        Self {
            shape: BasisShape::Sigmoid,
            a: 2.0,
            b: 2.0,
            c: 1.0,
            input_scale: 400.0,
            taps: 6,
            tap_spacing: 10,
            bias: true,
            rate_taps: 0,
            rate_scale: 20.0,
            rate_tap_spacing: 0,
            rate_lag: 1,
            rate_abs: false,
            velocity_taps: 2,
            velocity_scale: 300.0,
            velocity_tap_spacing: 20,
            channel_cutoff_hz: 12.0,
            error_cutoff_hz: 20.0,
            filter_tol: 1e-3,
            gamma: 1.0,
            rate: 50.0,
            newton_slices: 1,
            l: 4.0,
            delta: 1e-6,
            eps: 1e-12,
        }
    }
}

impl CompositeLaw {
    /// The basis part as a [`BasisConfig`].
    pub fn basis_config(&self) -> BasisConfig {
        BasisConfig {
            a: self.a,
            b: self.b,
            c: self.c,
            input_scale: self.input_scale,
            taps: self.taps,
            tap_spacing: self.tap_spacing,
            bias: self.bias,
        }
    }

    /// Checks every field (bare key names).
    ///
    /// # Errors
    /// Any error of [`BasisConfig::validate`]; `gamma`, `rate`, `delta` negative; `l`, `eps`
    /// not > 0; anything not finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.basis_config().validate()?;
        if self.rate_taps > 0 {
            positive("rate_scale", self.rate_scale)?;
        }
        if self.velocity_taps > 0 {
            positive("velocity_scale", self.velocity_scale)?;
        }
        non_negative("channel_cutoff_hz", self.channel_cutoff_hz)?;
        non_negative("error_cutoff_hz", self.error_cutoff_hz)?;
        non_negative("filter_tol", self.filter_tol)?;
        if self.rate_lag == 0 {
            return Err(ConfigError::new("rate_lag", "must be >= 1, got 0"));
        }
        if self.newton_slices == 0 {
            return Err(ConfigError::new("newton_slices", "must be >= 1, got 0"));
        }
        non_negative("gamma", self.gamma)?;
        non_negative("rate", self.rate)?;
        positive("l", self.l)?;
        non_negative("delta", self.delta)?;
        positive("eps", self.eps)
    }
}

/// Left-looking Cholesky factorization of columns `j0..j1` of the symmetric positive definite
/// `A` (lower triangle used), in place, on the contiguous column-major storage: column `j`
/// becomes column `j` of the factor once columns `0..j` are. Allocation-free. Returns false
/// if a pivot is not positive (or NaN).
#[inline(always)]
fn cholesky_columns(
    a: &mut DMatrix<f64>,
    inv_diag: &mut DVector<f64>,
    j0: usize,
    j1: usize,
) -> bool {
    let n = a.nrows();
    let s = a.as_mut_slice();
    for j in j0..j1 {
        // a[j.., j] -= sum_{k<j} a[j, k] a[j.., k], four columns k per pass over a[j.., j]
        let (head, tail) = s.split_at_mut(j * n);
        let dst = &mut tail[j..n];
        let mut k = 0;
        while k + 4 <= j {
            let c = [
                head[j + k * n],
                head[j + (k + 1) * n],
                head[j + (k + 2) * n],
                head[j + (k + 3) * n],
            ];
            let s0 = &head[k * n + j..k * n + n];
            let s1 = &head[(k + 1) * n + j..(k + 1) * n + n];
            let s2 = &head[(k + 2) * n + j..(k + 2) * n + n];
            let s3 = &head[(k + 3) * n + j..(k + 3) * n + n];
            for ((((d, a0), a1), a2), a3) in dst.iter_mut().zip(s0).zip(s1).zip(s2).zip(s3) {
                *d -= c[0] * a0 + c[1] * a1 + c[2] * a2 + c[3] * a3;
            }
            k += 4;
        }
        while k < j {
            let c = head[j + k * n];
            for (d, a) in dst.iter_mut().zip(&head[k * n + j..k * n + n]) {
                *d -= c * a;
            }
            k += 1;
        }
        let d = s[j + j * n];
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        s[j + j * n] = d;
        let inv = 1.0 / d;
        inv_diag[j] = inv;
        for v in &mut s[j * n + j + 1..j * n + n] {
            *v *= inv;
        }
    }
    true
}

/// Solves `F F^T x = b` in place for the lower-triangular Cholesky factor `F` with the
/// reciprocals of its diagonal in `inv_diag` (column oriented, allocation-free).
#[inline(always)]
fn cholesky_solve_factored(f: &DMatrix<f64>, inv_diag: &DVector<f64>, b: &mut DVector<f64>) {
    let n = f.nrows();
    let s = f.as_slice();
    let x = b.as_mut_slice();
    // forward: F z = b
    for j in 0..n {
        let xj = x[j] * inv_diag[j];
        x[j] = xj;
        for (xi, f) in x[j + 1..n].iter_mut().zip(&s[j * n + j + 1..j * n + n]) {
            *xi -= f * xj;
        }
    }
    // backward: F^T x = z; the dot product of column j with x in four partial sums (a
    // single running sum would be one long dependency chain)
    for j in (0..n).rev() {
        let col = &s[j * n + j + 1..j * n + n];
        let xs = &x[j + 1..n];
        let mut acc = [0.0f64; 4];
        let mut ci = col.chunks_exact(4);
        let mut xi = xs.chunks_exact(4);
        for (c, v) in (&mut ci).zip(&mut xi) {
            for l in 0..4 {
                acc[l] += c[l] * v[l];
            }
        }
        let mut tail = 0.0;
        for (c, v) in ci.remainder().iter().zip(xi.remainder()) {
            tail += c * v;
        }
        let dot = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
        x[j] = (x[j] - dot) * inv_diag[j];
    }
}

/// `m = L w - q` for symmetric `L` of which only the lower triangle is read: one pass over
/// the columns, a dot product (four partial sums) and an axpy per column (allocation-free).
#[inline(always)]
fn symmetric_lower_mul(l: &DMatrix<f64>, w: &DVector<f64>, q: &DVector<f64>, m: &mut DVector<f64>) {
    let n = l.nrows();
    let s = l.as_slice();
    let w = w.as_slice();
    let m = m.as_mut_slice();
    for (mi, qi) in m.iter_mut().zip(q.iter()) {
        *mi = -qi;
    }
    for c in 0..n {
        let col = &s[c * n + c + 1..c * n + n];
        let wc = w[c];
        // below-diagonal part of column c: contributes to m[c] (row c of the upper
        // triangle) and to m[c+1..] (the column itself)
        let mut acc = [0.0f64; 4];
        let mut tail = 0.0;
        {
            let ws = &w[c + 1..n];
            let mut ci = col.chunks_exact(4);
            let mut wi = ws.chunks_exact(4);
            for (a, b) in (&mut ci).zip(&mut wi) {
                for k in 0..4 {
                    acc[k] += a[k] * b[k];
                }
            }
            for (a, b) in ci.remainder().iter().zip(wi.remainder()) {
                tail += a * b;
            }
        }
        for (mi, a) in m[c + 1..n].iter_mut().zip(col) {
            *mi += a * wc;
        }
        m[c] += s[c * n + c] * wc + ((acc[0] + acc[1]) + (acc[2] + acc[3]) + tail);
    }
}

/// Slot of the entry `back` samples before slot `newest` of a ring buffer of length `len`
/// (`back < len`): a compare instead of an integer division (the per-sample step reads
/// dozens of taps).
#[inline(always)]
fn ring_slot(newest: usize, back: usize, len: usize) -> usize {
    debug_assert!(back < len && newest < len);
    if newest >= back {
        newest - back
    } else {
        newest + len - back
    }
}

/// Boundaries `0 = b_0 < ... < b_K = n` splitting the columns of an `n x n` left-looking
/// Cholesky factorization into `K` slices of about equal work (column `j` costs about
/// `(j + 1) (n - j)` multiply-adds).
fn cholesky_slices(n: usize, k: usize) -> Vec<usize> {
    let work = |j: usize| ((j + 1) * (n - j)) as f64;
    let total: f64 = (0..n).map(work).sum();
    let mut bounds = vec![0];
    let mut acc = 0.0;
    for j in 0..n {
        acc += work(j);
        let slice = bounds.len();
        if slice < k && acc >= total * slice as f64 / k as f64 {
            bounds.push(j + 1);
        }
    }
    while bounds.len() < k {
        bounds.push(n);
    }
    bounds.push(n);
    bounds
}

/// The discrete filter `G_yu` used for the regressor, in real Schur coordinates: `A_d` is
/// upper quasi-triangular (zero below the first subdiagonal), so `A_d z` costs about half a
/// dense product.
#[derive(Debug, Clone)]
struct Channel {
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    c: DMatrix<f64>,
}

impl Channel {
    /// `out = A_d z` column by column, using the quasi-triangular structure.
    #[inline(always)]
    fn advance(&self, z: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        let nx = self.ad.nrows();
        let a = self.ad.as_slice();
        for (zc, oc) in z
            .as_slice()
            .chunks_exact(nx)
            .zip(out.as_mut_slice().chunks_exact_mut(nx))
        {
            oc.fill(0.0);
            for (j, &zj) in zc.iter().enumerate() {
                let rows = (j + 2).min(nx);
                for (o, aij) in oc[..rows].iter_mut().zip(&a[j * nx..j * nx + rows]) {
                    *o += aij * zj;
                }
            }
        }
    }
}

/// What a basis channel is made of (module docs, "Basis").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Feature {
    /// `S(s d_c) - S(0)`.
    Displacement(usize),
    /// `S(s_v v_c) - S(0)`.
    Rate(usize),
    /// `|S(s_v v_c) - S(0)|`.
    AbsRate(usize),
    /// Low-passed `S(s_w v_c) - S(0)` of the model's strut velocity `v_c`.
    Velocity(usize),
}

/// The low-pass of the learning signals (`error_cutoff_hz`): two exact first-order sections
/// `s+ = p s + (1 - p) x` in cascade, on every entry of `Psi`, `y0` and `y`.
#[derive(Debug, Clone)]
struct ErrorFilter {
    pole: f64,
    /// States: `[section 1 | section 2]` of `Psi` (`ny x 2p`), `y0` and `y` (`ny x 2`).
    psi: DMatrix<f64>,
    y0: DMatrix<f64>,
    y: DMatrix<f64>,
    /// The states after this sample, committed with the weights.
    psi_new: DMatrix<f64>,
    y0_new: DMatrix<f64>,
    y_new: DMatrix<f64>,
}

impl ErrorFilter {
    /// Filters `x` (`ny x cols`, column-major) into `out`, from the states `s` into `s_new`.
    #[inline(always)]
    fn apply(pole: f64, s: &DMatrix<f64>, s_new: &mut DMatrix<f64>, x: &[f64], out: &mut [f64]) {
        let cols = s.ncols() / 2;
        let ny = s.nrows();
        for c in 0..cols {
            for r in 0..ny {
                let v = x[c * ny + r];
                let s1 = pole * s[(r, c)] + (1.0 - pole) * v;
                let s2 = pole * s[(r, cols + c)] + (1.0 - pole) * s1;
                s_new[(r, c)] = s1;
                s_new[(r, cols + c)] = s2;
                out[c * ny + r] = s2;
            }
        }
    }

    /// Zero states.
    fn reset(&mut self) {
        self.psi.fill(0.0);
        self.y0.fill(0.0);
        self.y.fill(0.0);
    }
}

/// The strut-velocity predictor of the velocity channels: a ZOH-discretized model from `d`
/// to the strut velocities, and the critically damped low-pass of each channel.
#[derive(Debug, Clone)]
struct VelocityModel {
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    x: DVector<f64>,
    x_next: DVector<f64>,
    /// This sample's channel values (after `S0`).
    out: DVector<f64>,
}

/// One basis channel: its feature, the index of its tap 0 in `Phi` and its number of taps.
#[derive(Debug, Clone, Copy)]
struct Group {
    feature: Feature,
    offset: usize,
    taps: usize,
    spacing: usize,
}

/// Adaptive feedforward `u_f = W^T Phi(d)` with the filtered-regressor composite law (module
/// docs). Same `step` signature as [`NnCompensator`](super::NnCompensator).
#[derive(Debug, Clone)]
pub struct CompositeCompensator {
    // configuration
    basis: SigmoidBasis,
    shape: BasisShape,
    s0: f64,
    rate_scale: f64,
    rate_lag: usize,
    groups: Vec<Group>,
    hist: usize,
    channel: Channel,
    velocity: Option<VelocityModel>,
    velocity_scale: f64,
    /// Low-pass pole `e^{-w_c ts}` of the rate and velocity channels (0: none).
    channel_pole: f64,
    /// Low-pass states per basis channel, `n_groups x 2` (first and second section).
    channel_lp: DMatrix<f64>,
    error_filter: Option<ErrorFilter>,
    ts: f64,
    gamma: f64,
    l: f64,
    delta: f64,
    eps: f64,
    kappa: f64,
    alpha: f64,
    beta: f64,
    weight_bound: f64,
    nd: usize,
    nu: usize,
    ny: usize,
    n: usize,
    // state
    /// Raw excitation, `nd x (rate_lag + 1)` ring buffer, column `d_newest` is `d[k]`.
    d_hist: DMatrix<f64>,
    d_newest: usize,
    /// Tap-0 basis values per basis channel, `n_groups x hist` ring buffer (slot `newest`).
    phi0_hist: DMatrix<f64>,
    w: DVector<f64>,
    /// Filter states: columns `q nu + i` (basis channel `q`, output `i`), then
    /// `n_groups nu + i` (bias), then the last column `G_yu` on `u_f`.
    z: DMatrix<f64>,
    /// Ring buffer of `C z` for the basis-channel columns, one `ny x n_groups nu` block per
    /// sample.
    psi_hist: DMatrix<f64>,
    newest: usize,
    l_mat: DMatrix<f64>,
    q_vec: DVector<f64>,
    weight_norm: f64,
    max_abs_uf: f64,
    steps: u64,
    // scratch
    phi: DVector<f64>,
    phi0: DVector<f64>,
    cz: DMatrix<f64>,
    z_next: DMatrix<f64>,
    psi: DMatrix<f64>,
    psi_t: DMatrix<f64>,
    /// `Psi`, `y0`, `y` as used for learning (low-passed when `error_cutoff_hz > 0`).
    psi_l: DMatrix<f64>,
    y0_l: DVector<f64>,
    y_l: DVector<f64>,
    y: DVector<f64>,
    y0: DVector<f64>,
    uf: DVector<f64>,
    l_new: DMatrix<f64>,
    q_new: DVector<f64>,
    m: DVector<f64>,
    g: DVector<f64>,
    /// Latest complete Cholesky factor of `L + (delta tr L + eps) I` (lower triangle).
    fact: DMatrix<f64>,
    fact_ready: bool,
    /// Trace of the matrix `fact` factors, and of the one `fact_work` is factoring.
    fact_trace: f64,
    work_trace: f64,
    /// Factorization in progress, one slice of columns per sample.
    fact_work: DMatrix<f64>,
    /// Reciprocals of the diagonals of `fact` and `fact_work`.
    fact_inv: DVector<f64>,
    work_inv: DVector<f64>,
    slices: Vec<usize>,
    slice: usize,
    w_new: DVector<f64>,
}

impl CompositeCompensator {
    /// Builds the compensator with `W = 0` and zero filters.
    ///
    /// * `law`: basis and gains (validated here, fields prefixed `law.`);
    /// * `nd`: number of excitation channels;
    /// * `a_cl`, `b_u_cl`, `c_cl`: `A`, `B_u`, `C` of the closed loop (12) (fed `-u_f`);
    /// * `ts`: sample period (s); `weight_bound`: largest accepted `||W||_F`.
    ///
    /// `G_yu` is reduced to a minimal realization, truncated by balanced truncation
    /// (`law.filter_tol`) and brought to real Schur form (the minimal realization and the
    /// Schur form by orthogonal transformations: the transfer function is unchanged up to
    /// rounding; the truncation error is bounded as in the module docs).
    ///
    /// This constructor has no strut-velocity model, so it refuses `law.velocity_taps > 0`,
    /// which the default law has: use [`with_velocity_model`](Self::with_velocity_model)
    /// (as [`Setup::controller`](crate::sim::setup::Setup::controller) does for the QM plant) or set
    /// `velocity_taps = 0`.
    ///
    /// # Errors
    /// [`NnError::Config`] for out-of-range parameters (and on `law.velocity_taps` as above),
    /// [`NnError::Dimension`] for inconsistent sizes, [`NnError::NonFinite`] for NaN/inf
    /// matrix entries, a [`NnError::Config`] on `law.filter_tol` if the balanced truncation
    /// fails, and on `ts` if the ZOH discretization (or the minimal realization or Schur form
    /// of `G_yu`) fails.
    pub fn new(
        law: &CompositeLaw,
        nd: usize,
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        c_cl: &DMatrix<f64>,
        ts: f64,
        weight_bound: f64,
    ) -> Result<Self, NnError> {
        Self::with_velocity_model(law, nd, a_cl, b_u_cl, c_cl, ts, weight_bound, None)
    }

    /// As [`new`](Self::new), with the strut-velocity model of the velocity channels: a
    /// continuous-time [`StateSpace`] from the `nd` excitations to `nd` strut velocities
    /// (m/s), e.g. [`QmParams::strut_velocity_model`](crate::model::qm::QmParams::strut_velocity_model).
    ///
    /// # Errors
    /// As [`new`](Self::new); a [`NnError::Config`] on `law.velocity_taps` when
    /// `velocity_taps > 0` and no model is given, and [`NnError::Dimension`] when the model
    /// is not `nd x nd`.
    #[allow(clippy::too_many_arguments)]
    pub fn with_velocity_model(
        law: &CompositeLaw,
        nd: usize,
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        c_cl: &DMatrix<f64>,
        ts: f64,
        weight_bound: f64,
        velocity_model: Option<&StateSpace>,
    ) -> Result<Self, NnError> {
        law.validate().map_err(|e| e.within("law"))?;
        super::compensator::check_ts_and_bound(ts, weight_bound)?;
        let basis = SigmoidBasis::new(&law.basis_config(), nd)?;
        let nx = a_cl.nrows();
        if nx == 0 || a_cl.ncols() != nx {
            return Err(dim_err("A", "square nx x nx, nx >= 1".into(), a_cl));
        }
        let nu = b_u_cl.ncols();
        if b_u_cl.nrows() != nx || nu == 0 {
            return Err(dim_err("B_u", format!("{nx} x nu, nu >= 1"), b_u_cl));
        }
        let ny = c_cl.nrows();
        if c_cl.ncols() != nx || ny == 0 {
            return Err(dim_err("C", format!("ny x {nx}, ny >= 1"), c_cl));
        }
        check_finite("A", a_cl)?;
        check_finite("B_u", b_u_cl)?;
        check_finite("C", c_cl)?;
        // G_yu = -C (sI - A)^-1 B_u: the input matrix is -B_u.
        let sys = StateSpace::new(
            a_cl.clone(),
            -b_u_cl,
            c_cl.clone(),
            DMatrix::zeros(ny, nu),
            TimeBase::Continuous,
        )
        .and_then(|s| s.minreal(None))
        .map_err(|e| ConfigError::new("ts", format!("minimal realization of G_yu: {e}")))?;
        // balanced truncation: the smallest order whose H-infinity error bound
        // 2 sum(discarded HSVs) is at most filter_tol times the largest HSV
        let sys = if law.filter_tol > 0.0 {
            let hsv = hsvd(&sys).map_err(|e| {
                ConfigError::new(
                    "law.filter_tol",
                    format!("Hankel singular values of G_yu: {e}"),
                )
            })?;
            let order = order_for_tolerance(&hsv, law.filter_tol);
            balred(&sys, order)
                .map_err(|e| {
                    ConfigError::new(
                        "law.filter_tol",
                        format!("balanced truncation of G_yu: {e}"),
                    )
                })?
                .sys
        } else {
            sys
        };
        let sys = sys
            .c2d(ts, Discretization::Zoh)
            .map_err(|e| ConfigError::new("ts", format!("ZOH discretization of G_yu: {e}")))?;
        let (ad, bd, c, _) = sys.into_parts();
        let (u, t) = real_schur(&ad)
            .map_err(|e| ConfigError::new("ts", format!("Schur form of G_yu: {e}")))?;
        let channel = Channel {
            ad: t,
            bd: u.tr_mul(&bd),
            c: c * &u,
        };
        let velocity = match (law.velocity_taps, velocity_model) {
            (0, _) => None,
            (_, None) => {
                return Err(ConfigError::new(
                    "law.velocity_taps",
                    "velocity channels need a strut-velocity model (plant = \"qm\")",
                )
                .into());
            }
            (_, Some(model)) => {
                if model.ninputs() != nd || model.noutputs() != nd {
                    return Err(dim_err(
                        "velocity model D",
                        format!("{nd} x {nd}"),
                        model.d(),
                    ));
                }
                let disc = model.c2d(ts, Discretization::Zoh).map_err(|e| {
                    ConfigError::new(
                        "law.velocity_taps",
                        format!("ZOH discretization of the strut-velocity model: {e}"),
                    )
                })?;
                let (ad, bd, c, d) = disc.into_parts();
                let n = ad.nrows();
                Some(VelocityModel {
                    ad,
                    bd,
                    c,
                    d,
                    x: DVector::zeros(n),
                    x_next: DVector::zeros(n),
                    out: DVector::zeros(nd),
                })
            }
        };
        let mut comp = Self::from_discrete(law, basis, channel, ts, weight_bound)?;
        comp.velocity = velocity;
        Ok(comp)
    }

    fn from_discrete(
        law: &CompositeLaw,
        basis: SigmoidBasis,
        channel: Channel,
        ts: f64,
        weight_bound: f64,
    ) -> Result<Self, NnError> {
        let nd = basis.n_channels;
        let (nx, nu) = channel.bd.shape();
        let ny = channel.c.nrows();
        let rate_spacing = if law.rate_tap_spacing == 0 {
            law.tap_spacing
        } else {
            law.rate_tap_spacing
        };
        let mut groups = Vec::new();
        let mut offset = 0;
        let mut push = |feature, taps, spacing| {
            groups.push(Group {
                feature,
                offset,
                taps,
                spacing,
            });
            offset += taps;
        };
        for c in 0..nd {
            push(Feature::Displacement(c), law.taps, law.tap_spacing);
        }
        if law.rate_taps > 0 {
            for c in 0..nd {
                push(Feature::Rate(c), law.rate_taps, rate_spacing);
            }
            if law.rate_abs {
                for c in 0..nd {
                    push(Feature::AbsRate(c), law.rate_taps, rate_spacing);
                }
            }
        }
        if law.velocity_taps > 0 {
            let spacing = if law.velocity_tap_spacing == 0 {
                law.tap_spacing
            } else {
                law.velocity_tap_spacing
            };
            for c in 0..nd {
                push(Feature::Velocity(c), law.velocity_taps, spacing);
            }
        }
        let n = offset + usize::from(law.bias);
        let nq = groups.len();
        let p = n * nu;
        let nz = nq * nu + nu + 1;
        let hist = groups
            .iter()
            .map(|g| (g.taps - 1) * g.spacing + 1)
            .max()
            .unwrap_or(1);
        let alpha = (-law.l * ts).exp();
        let s0 = match law.shape {
            BasisShape::Sigmoid => basis.a / 2.0 - basis.c,
            BasisShape::Linear => 0.0,
        };
        Ok(Self {
            basis,
            shape: law.shape,
            s0,
            rate_scale: law.rate_scale,
            rate_lag: law.rate_lag,
            groups,
            hist,
            channel,
            velocity: None,
            velocity_scale: law.velocity_scale,
            channel_pole: if law.channel_cutoff_hz > 0.0 {
                (-2.0 * std::f64::consts::PI * law.channel_cutoff_hz * ts).exp()
            } else {
                0.0
            },
            channel_lp: DMatrix::zeros(nq, 2),
            error_filter: (law.error_cutoff_hz > 0.0).then(|| ErrorFilter {
                pole: (-2.0 * std::f64::consts::PI * law.error_cutoff_hz * ts).exp(),
                psi: DMatrix::zeros(ny, 2 * n * nu),
                y0: DMatrix::zeros(ny, 2),
                y: DMatrix::zeros(ny, 2),
                psi_new: DMatrix::zeros(ny, 2 * n * nu),
                y0_new: DMatrix::zeros(ny, 2),
                y_new: DMatrix::zeros(ny, 2),
            }),
            ts,
            gamma: law.gamma,
            l: law.l,
            delta: law.delta,
            eps: law.eps,
            kappa: -(-law.rate * ts).exp_m1(),
            alpha,
            beta: -(-law.l * ts).exp_m1() / law.l,
            weight_bound,
            nd,
            nu,
            ny,
            n,
            d_hist: DMatrix::zeros(nd, law.rate_lag + 1),
            d_newest: 0,
            phi0_hist: DMatrix::zeros(nq, hist),
            w: DVector::zeros(p),
            z: DMatrix::zeros(nx, nz),
            psi_hist: DMatrix::zeros(ny, nq * nu * hist),
            newest: 0,
            l_mat: DMatrix::zeros(p, p),
            q_vec: DVector::zeros(p),
            weight_norm: 0.0,
            max_abs_uf: 0.0,
            steps: 0,
            phi: DVector::zeros(n),
            phi0: DVector::zeros(nq),
            cz: DMatrix::zeros(ny, nz),
            z_next: DMatrix::zeros(nx, nz),
            psi: DMatrix::zeros(ny, p),
            psi_t: DMatrix::zeros(p, ny),
            psi_l: DMatrix::zeros(ny, p),
            y0_l: DVector::zeros(ny),
            y_l: DVector::zeros(ny),
            y: DVector::zeros(ny),
            y0: DVector::zeros(ny),
            uf: DVector::zeros(nu),
            l_new: DMatrix::zeros(p, p),
            q_new: DVector::zeros(p),
            m: DVector::zeros(p),
            g: DVector::zeros(p),
            fact: DMatrix::zeros(p, p),
            fact_ready: false,
            fact_trace: 0.0,
            work_trace: 0.0,
            fact_work: DMatrix::zeros(p, p),
            fact_inv: DVector::zeros(p),
            work_inv: DVector::zeros(p),
            slices: cholesky_slices(p, law.newton_slices.min(p).max(1)),
            slice: 0,
            w_new: DVector::zeros(p),
        })
    }

    /// Centred basis function of the argument `v` (already scaled).
    fn shape_fn(&self, v: f64) -> f64 {
        match self.shape {
            BasisShape::Sigmoid => {
                self.basis.a / (1.0 + (-self.basis.b * v).exp()) - self.basis.c - self.s0
            }
            BasisShape::Linear => v,
        }
    }

    /// Tap-0 value of a basis channel for the current excitation history.
    fn feature_value(&self, feature: Feature) -> f64 {
        let lag = self.rate_lag;
        let len = lag + 1;
        let rate = |c: usize| {
            let old = self.d_hist[(c, ring_slot(self.d_newest, lag, len))];
            self.rate_scale * (self.d_hist[(c, self.d_newest)] - old) / (lag as f64 * self.ts)
        };
        match feature {
            Feature::Displacement(c) => {
                self.shape_fn(self.basis.input_scale * self.d_hist[(c, self.d_newest)])
            }
            Feature::Rate(c) => self.shape_fn(rate(c)),
            Feature::AbsRate(c) => self.shape_fn(rate(c)).abs(),
            Feature::Velocity(c) => self.velocity.as_ref().map_or(0.0, |v| v.out[c]),
        }
    }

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

    /// The body of [`step`](Self::step), for the baseline target.
    #[inline(always)]
    fn step_body(&mut self, d: &[f64], y: &[f64], _x: &[f64], uf: &mut [f64]) -> NnStatus {
        for (what, got, expected) in [
            ("d", d.len(), self.nd),
            ("y", y.len(), self.ny),
            ("uf", uf.len(), self.nu),
        ] {
            if got != expected {
                return NnStatus::LengthMismatch {
                    what,
                    expected,
                    got,
                };
            }
        }
        for (signal, values) in [("d", d), ("y", y)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                uf.fill(0.0);
                return NnStatus::Diverged {
                    reason: Divergence::NonFiniteInput { signal, index },
                };
            }
        }
        let (n, nu, ny) = (self.n, self.nu, self.ny);
        let hist = self.hist;
        let nq = self.groups.len();

        // --- basis and output from W_k
        self.d_newest = (self.d_newest + 1) % (self.rate_lag + 1);
        for (c, &dc) in d.iter().enumerate() {
            self.d_hist[(c, self.d_newest)] = dc;
        }
        self.newest = (self.newest + 1) % hist;
        if let Some(mut vm) = self.velocity.take() {
            // v[k] = C x + D d_k, then x+ = A x + B d_k; S0 and the low-pass per channel.
            let nv = vm.x.len();
            for c in 0..self.nd {
                let mut v = 0.0;
                for (i, xi) in vm.x.iter().enumerate() {
                    v += vm.c[(c, i)] * xi;
                }
                for (i, di) in d.iter().enumerate() {
                    v += vm.d[(c, i)] * di;
                }
                vm.out[c] = self.shape_fn(self.velocity_scale * v);
            }
            for r in 0..nv {
                let mut v = 0.0;
                for (i, xi) in vm.x.iter().enumerate() {
                    v += vm.ad[(r, i)] * xi;
                }
                for (i, di) in d.iter().enumerate() {
                    v += vm.bd[(r, i)] * di;
                }
                vm.x_next[r] = v;
            }
            std::mem::swap(&mut vm.x, &mut vm.x_next);
            self.velocity = Some(vm);
        }
        for q in 0..nq {
            let g = self.groups[q];
            let mut v = self.feature_value(g.feature);
            let p = self.channel_pole;
            if p > 0.0 && !matches!(g.feature, Feature::Displacement(_)) {
                // critically damped low-pass of the sign-like channels
                self.channel_lp[(q, 0)] = p * self.channel_lp[(q, 0)] + (1.0 - p) * v;
                self.channel_lp[(q, 1)] =
                    p * self.channel_lp[(q, 1)] + (1.0 - p) * self.channel_lp[(q, 0)];
                v = self.channel_lp[(q, 1)];
            }
            self.phi0[q] = v;
            self.phi0_hist[(q, self.newest)] = v;
            for j in 0..g.taps {
                let slot = ring_slot(self.newest, j * g.spacing, hist);
                self.phi[g.offset + j] = self.phi0_hist[(q, slot)];
            }
        }
        if self.basis.bias {
            self.phi[n - 1] = 1.0;
        }
        for i in 0..nu {
            self.uf[i] = self.w.rows(i * n, n).dot(&self.phi);
        }
        if self.uf.iter().any(|v| !v.is_finite()) {
            uf.fill(0.0);
            return NnStatus::Diverged {
                reason: Divergence::NonFiniteOutput,
            };
        }
        uf.copy_from_slice(self.uf.as_slice());

        // --- filtered regressor Psi[k] and y0[k] from the filter states at k
        gemm_by_columns(&mut self.cz, 1.0, &self.channel.c, &self.z, 0.0);
        let block = nq * nu;
        self.psi_hist
            .columns_mut(self.newest * block, block)
            .copy_from(&self.cz.columns(0, block));
        for i in 0..nu {
            for (q, g) in self.groups.iter().enumerate() {
                for j in 0..g.taps {
                    let slot = ring_slot(self.newest, j * g.spacing, hist);
                    self.psi
                        .column_mut(i * n + g.offset + j)
                        .copy_from(&self.psi_hist.column(slot * block + q * nu + i));
                }
            }
            if self.basis.bias {
                self.psi
                    .column_mut(i * n + n - 1)
                    .copy_from(&self.cz.column(block + i));
            }
        }
        self.y.copy_from_slice(y);
        self.y0.copy_from(&self.y);
        self.y0 -= self.cz.column(block + nu);
        // the learning signals: low-passed copies when error_cutoff_hz > 0
        if let Some(ef) = self.error_filter.as_mut() {
            let (psi, y0, y) = (
                self.psi_l.as_mut_slice(),
                self.y0_l.as_mut_slice(),
                self.y_l.as_mut_slice(),
            );
            ErrorFilter::apply(ef.pole, &ef.psi, &mut ef.psi_new, self.psi.as_slice(), psi);
            ErrorFilter::apply(ef.pole, &ef.y0, &mut ef.y0_new, self.y0.as_slice(), y0);
            ErrorFilter::apply(ef.pole, &ef.y, &mut ef.y_new, self.y.as_slice(), y);
        } else {
            self.psi_l.copy_from(&self.psi);
            self.y0_l.copy_from(&self.y0);
            self.y_l.copy_from(&self.y);
        }

        // --- L, Q with sample k
        let p = n * nu;
        // L+ = alpha L + beta Psi^T Psi as rank-one updates with the rows of Psi, on the
        // lower triangle only (all that the Newton step and the monitor read)
        self.psi_t.tr_copy_from(&self.psi_l);
        self.l_new.copy_from(&self.l_mat);
        for r in 0..ny {
            let col = self.psi_t.column(r);
            self.l_new
                .syger(self.beta, &col, &col, if r == 0 { self.alpha } else { 1.0 });
        }
        self.q_new.copy_from(&self.q_vec);
        self.q_new
            .gemv_tr(-self.beta, &self.psi_l, &self.y0_l, self.alpha);
        let tr = self.l_new.trace();

        // --- weight update
        // gradient: g = Psi^T y
        self.g.gemv_tr(1.0, &self.psi_l, &self.y_l, 0.0);
        self.w_new.copy_from(&self.w);
        let mu = self.ts * self.gamma / (self.eps + self.l * tr);
        self.w_new.axpy(-mu, &self.g, 1.0);
        // Newton: (L + (delta tr L + eps) I) s = M = L w - Q
        if self.kappa > 0.0 {
            symmetric_lower_mul(&self.l_new, &self.w, &self.q_new, &mut self.m);
            // time-sliced factorization: a snapshot of L + reg I is factored over
            // `newton_slices` samples; the solve uses the latest complete factor
            let reg = self.delta * tr + self.eps;
            if self.slice == 0 {
                self.fact_work.copy_from(&self.l_new);
                for i in 0..p {
                    self.fact_work[(i, i)] += reg;
                }
                self.work_trace = tr + p as f64 * reg;
            }
            let (j0, j1) = (self.slices[self.slice], self.slices[self.slice + 1]);
            if !cholesky_columns(&mut self.fact_work, &mut self.work_inv, j0, j1) {
                return NnStatus::Diverged {
                    reason: Divergence::NonFiniteWeights,
                };
            }
            self.slice += 1;
            if self.slice + 1 == self.slices.len() {
                std::mem::swap(&mut self.fact, &mut self.fact_work);
                std::mem::swap(&mut self.fact_inv, &mut self.work_inv);
                self.fact_trace = self.work_trace;
                self.fact_ready = true;
                self.slice = 0;
            }
            if self.fact_ready {
                // a stale factor is rescaled by the growth of the trace since its snapshot
                // (the excitation level changes fast at the start and along a ramp), so
                // that the step stays a fraction of the way to the least-squares solution
                cholesky_solve_factored(&self.fact, &self.fact_inv, &mut self.m);
                let scale = self.fact_trace / (tr + p as f64 * reg);
                self.w_new.axpy(-self.kappa * scale, &self.m, 1.0);
            }
        }
        let norm = self.w_new.norm();
        if !norm.is_finite() {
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

        // --- commit
        if let Some(ef) = self.error_filter.as_mut() {
            std::mem::swap(&mut ef.psi, &mut ef.psi_new);
            std::mem::swap(&mut ef.y0, &mut ef.y0_new);
            std::mem::swap(&mut ef.y, &mut ef.y_new);
        }
        std::mem::swap(&mut self.w, &mut self.w_new);
        std::mem::swap(&mut self.l_mat, &mut self.l_new);
        std::mem::swap(&mut self.q_vec, &mut self.q_new);
        // filters: z+ = A_d z + B_d input (per column)
        self.channel.advance(&self.z, &mut self.z_next);
        for i in 0..nu {
            let b = self.channel.bd.column(i);
            for q in 0..nq {
                self.z_next
                    .column_mut(q * nu + i)
                    .axpy(self.phi0[q], &b, 1.0);
            }
            self.z_next.column_mut(block + i).axpy(1.0, &b, 1.0);
        }
        self.z_next
            .column_mut(block + nu)
            .gemv(1.0, &self.channel.bd, &self.uf, 1.0);
        std::mem::swap(&mut self.z, &mut self.z_next);
        self.weight_norm = norm;
        for v in uf.iter() {
            self.max_abs_uf = self.max_abs_uf.max(v.abs());
        }
        self.steps += 1;
        NnStatus::Ok
    }

    /// `false`: the composite law does not use the closed-loop state.
    pub fn needs_state(&self) -> bool {
        false
    }

    /// Current weights as `W` (`N x nu`); allocates.
    pub fn weights(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(self.n, self.nu, self.w.as_slice())
    }

    /// Current weights `w = vec(W)` (column-major).
    pub fn weight_vector(&self) -> &DVector<f64> {
        &self.w
    }

    /// Sets the weights (`N x nu`); with `gamma = rate = 0` they stay frozen.
    ///
    /// # Errors
    /// [`NnError::Dimension`] for a wrong shape, [`NnError::NonFinite`] for NaN/inf.
    pub fn set_weights(&mut self, w: &DMatrix<f64>) -> Result<(), NnError> {
        if w.shape() != (self.n, self.nu) {
            return Err(dim_err("W", format!("{}x{}", self.n, self.nu), w));
        }
        check_finite("W", w)?;
        self.w.copy_from_slice(w.as_slice());
        self.weight_norm = self.w.norm();
        Ok(())
    }

    /// Basis vector `Phi_k` of the last sample.
    pub fn phi(&self) -> &DVector<f64> {
        &self.phi
    }

    /// Filtered regressor `Psi[k]` of the last sample (`ny x N nu`).
    pub fn regressor(&self) -> &DMatrix<f64> {
        &self.psi
    }

    /// `y0[k] = y[k] - G_yu[u_f][k]` of the last sample.
    pub fn y0(&self) -> &DVector<f64> {
        &self.y0
    }

    /// The windowed information matrix `L` (`N nu` square; allocates: only its lower
    /// triangle is stored).
    pub fn l_matrix(&self) -> DMatrix<f64> {
        // only the lower triangle is kept up to date
        let mut l = self.l_mat.clone();
        l.fill_upper_triangle_with_lower_triangle();
        l
    }

    /// The windowed vector `Q` (`N nu`).
    pub fn q_vector(&self) -> &DVector<f64> {
        &self.q_vec
    }

    /// Number of basis functions `N`.
    pub fn n_basis(&self) -> usize {
        self.n
    }

    /// Number of compensation outputs `nu`.
    pub fn n_outputs(&self) -> usize {
        self.nu
    }

    /// Number of states of the regressor filter `G_yu`.
    pub fn filter_order(&self) -> usize {
        self.channel.ad.nrows()
    }

    /// Health indicators; the smallest eigenvalue of `L` is computed here (allocates).
    pub fn monitor(&self) -> NnMonitor {
        let min_eig = self
            .l_matrix()
            .symmetric_eigenvalues()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        NnMonitor {
            weight_norm: self.weight_norm,
            min_eig_l: Some(min_eig),
            max_abs_uf: self.max_abs_uf,
            steps: self.steps,
        }
    }

    /// Back to the state after construction (zero weights, filters, `L`, `Q`, monitors).
    pub fn reset(&mut self) {
        self.d_hist.fill(0.0);
        self.d_newest = 0;
        self.phi0_hist.fill(0.0);
        self.w.fill(0.0);
        self.z.fill(0.0);
        self.psi_hist.fill(0.0);
        self.newest = 0;
        self.l_mat.fill(0.0);
        self.q_vec.fill(0.0);
        self.weight_norm = 0.0;
        self.max_abs_uf = 0.0;
        self.steps = 0;
        self.phi.fill(0.0);
        if let Some(vm) = self.velocity.as_mut() {
            vm.x.fill(0.0);
            vm.out.fill(0.0);
        }
        self.channel_lp.fill(0.0);
        if let Some(ef) = self.error_filter.as_mut() {
            ef.reset();
        }
        self.fact_ready = false;
        self.slice = 0;
        self.fact_trace = 0.0;
        self.work_trace = 0.0;
    }
}

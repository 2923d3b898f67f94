//! Filtered-regressor composite learning law (beyond the paper): the NN output is learned as
//! a true feedforward through the known closed-loop channel from `u_f` to `y`.
//!
//! Conventions: SI units (m, m/s, s), time in seconds, sample period `ts`. As for the
//! paper's laws, `u_f` is *added* by the caller to the linear control, so it enters the
//! closed loop (12) as `-u_f`; `G_yu` below includes that sign.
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
//!   [`QmParams::strut_velocity_model`](crate::model::QmParams::strut_velocity_model): the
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
//! their outputs holds the rest. `G_yu` is first reduced to a minimal realization, then by
//! balanced truncation ([`balred`]) to the smallest order whose H-infinity error bound
//! `2 sum(discarded Hankel singular values)` is at most `filter_tol` (default 1e-3) times
//! the largest one (`filter_tol = 0` keeps the minimal realization), and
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
//! workspace (the kernels of `crate::lti::kernel::cholesky`; a pivot that is not positive
//! rejects the update as non-finite weights). With `newton_slices = K > 1` the factorization of a snapshot of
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
//! # Tuning
//! The defaults were tuned on the paper chirp (`configs/paper.toml`) and screened on the 40
//! rigs of `configs/paper-sweep.toml`. The measured numbers (ISE per parameter, ratios to
//! `lqr`, sweep results, the filter orders of the paper loop, the cost per step), each with
//! the command that produced it, are in
//! `docs/composite-tuning.md` of the repository.
//!
//! # Safety
//! As the paper's laws: [`CompositeCompensator::step`] never allocates or panics on data;
//! non-finite inputs, a non-finite output, non-finite weights or `||W||_F > weight_bound`
//! are reported as [`NnStatus::Diverged`] and leave weights, filters and `L`, `Q` at their
//! last good values. [`CompositeCompensator::monitor`] gives `||W||_F`, `max |u_f|` and the
//! smallest eigenvalue of `L` (the persistent-excitation monitor).
//!
//! # Code
//! [`config`]: the `[nn.composite]` section; [`features`]: the basis channels; [`filter`]: the
//! regressor filter `G_yu` and the learning-signal low-pass; [`step`]: the per-sample stages.
//! [`CompositeCompensator`] is its immutable [`Config`], the evolving [`State`] (rebuilt by
//! [`reset`](CompositeCompensator::reset)) and the preallocated [`Scratch`].

use nalgebra::{DMatrix, DVector};

use super::basis::SigmoidBasis;
use super::status::{NnError, NnMonitor, check_finite, check_ts_and_bound, dim_err};
use crate::lti::kernel::cholesky_column_slices;
use crate::lti::{DiscreteBlock, StateSpace, TimeBase};

mod config;
mod features;
pub(super) mod filter;
mod step;

pub use config::{BasisShape, CompositeLaw};
use features::Layout;
use filter::{Channel, ErrorLowPass};

/// The immutable part: basis layout and shape, the regressor filter, the strut-velocity
/// model with zero state, the low-pass poles and the gains of the update.
#[derive(Debug, Clone)]
struct Config {
    basis: SigmoidBasis,
    shape: BasisShape,
    /// `S(0)`, subtracted by the centred sigmoid (0 for the linear shape).
    s0: f64,
    rate_scale: f64,
    rate_lag: usize,
    velocity_scale: f64,
    layout: Layout,
    channel: Channel,
    /// The strut-velocity model as built (zero state): the state starts from a copy.
    velocity: Option<DiscreteBlock>,
    /// Low-pass pole `e^{-w_c ts}` of the rate and velocity channels (0: none).
    channel_pole: f64,
    /// Low-pass pole of the learning signals (`None`: no low-pass).
    error_pole: Option<f64>,
    ts: f64,
    gamma: f64,
    l: f64,
    delta: f64,
    eps: f64,
    /// `1 - e^{-rate ts}`.
    kappa: f64,
    /// `e^{-l ts}`.
    alpha: f64,
    /// `(1 - e^{-l ts}) / l`.
    beta: f64,
    weight_bound: f64,
    nd: usize,
    nu: usize,
    ny: usize,
    /// Column boundaries of the `newton_slices` slices of the Newton factorization.
    slices: Vec<usize>,
}

/// What evolves from sample to sample (all zero after construction and [`reset`]).
///
/// [`reset`]: CompositeCompensator::reset
#[derive(Debug, Clone)]
struct State {
    /// Raw excitation, `nd x (rate_lag + 1)` ring buffer, column `d_newest` is `d[k]`.
    d_hist: DMatrix<f64>,
    d_newest: usize,
    /// Tap-0 basis values per basis channel, `n_groups x hist` ring buffer (slot `newest`).
    phi0_hist: DMatrix<f64>,
    newest: usize,
    /// Low-pass states per basis channel, `n_groups x 2` (first and second section).
    channel_lp: DMatrix<f64>,
    /// The strut-velocity model with its state.
    velocity: Option<DiscreteBlock>,
    /// Basis vector `Phi_k` of the last sample.
    phi: DVector<f64>,
    /// Weights `w = vec(W)`.
    w: DVector<f64>,
    /// Filter states: columns `q nu + i` (basis channel `q`, output `i`), then
    /// `n_groups nu + i` (bias), then the last column `G_yu` on `u_f`.
    z: DMatrix<f64>,
    /// Ring buffer of `C z` for the basis-channel columns, one `ny x n_groups nu` block per
    /// sample.
    psi_hist: DMatrix<f64>,
    /// `L` (lower triangle) and `Q`.
    l_mat: DMatrix<f64>,
    q_vec: DVector<f64>,
    /// States of the learning-signal low-pass.
    error_lp: Option<ErrorLowPass>,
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
    /// The next slice of `fact_work` to factor.
    slice: usize,
    weight_norm: f64,
    max_abs_uf: f64,
    steps: u64,
}

impl State {
    /// The state after construction.
    fn new(cfg: &Config) -> Self {
        let (nu, ny, n) = (cfg.nu, cfg.ny, cfg.layout.n);
        let (nq, hist) = (cfg.layout.groups.len(), cfg.layout.hist);
        let nx = cfg.channel.ad.nrows();
        let p = n * nu;
        let nz = nq * nu + nu + 1;
        Self {
            d_hist: DMatrix::zeros(cfg.nd, cfg.rate_lag + 1),
            d_newest: 0,
            phi0_hist: DMatrix::zeros(nq, hist),
            newest: 0,
            channel_lp: DMatrix::zeros(nq, 2),
            velocity: cfg.velocity.clone(),
            phi: DVector::zeros(n),
            w: DVector::zeros(p),
            z: DMatrix::zeros(nx, nz),
            psi_hist: DMatrix::zeros(ny, nq * nu * hist),
            l_mat: DMatrix::zeros(p, p),
            q_vec: DVector::zeros(p),
            error_lp: cfg.error_pole.map(|_| ErrorLowPass::zeros(ny, p)),
            fact: DMatrix::zeros(p, p),
            fact_ready: false,
            fact_trace: 0.0,
            work_trace: 0.0,
            fact_work: DMatrix::zeros(p, p),
            fact_inv: DVector::zeros(p),
            work_inv: DVector::zeros(p),
            slice: 0,
            weight_norm: 0.0,
            max_abs_uf: 0.0,
            steps: 0,
        }
    }
}

/// Preallocated per-sample workspace: every entry is written before it is read within a
/// step (so [`reset`](CompositeCompensator::reset) leaves it alone), except `psi` and `y0`,
/// which keep the last sample's values for the accessors.
#[derive(Debug, Clone)]
struct Scratch {
    /// This sample's velocity channel values (after `S0`, before the channel low-pass).
    velocity: DVector<f64>,
    /// This sample's tap-0 value per basis channel (the filters' inputs).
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
    w_new: DVector<f64>,
    /// The low-pass states after this sample, committed with the weights.
    error_lp_next: Option<ErrorLowPass>,
}

impl Scratch {
    fn new(cfg: &Config) -> Self {
        let (nu, ny, n) = (cfg.nu, cfg.ny, cfg.layout.n);
        let nq = cfg.layout.groups.len();
        let nx = cfg.channel.ad.nrows();
        let p = n * nu;
        let nz = nq * nu + nu + 1;
        Self {
            velocity: DVector::zeros(cfg.nd),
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
            w_new: DVector::zeros(p),
            error_lp_next: cfg.error_pole.map(|_| ErrorLowPass::zeros(ny, p)),
        }
    }
}

/// Adaptive feedforward `u_f = W^T Phi(d)` with the filtered-regressor composite law (module
/// docs). Same `step` signature as [`NnCompensator`](super::NnCompensator).
#[derive(Debug, Clone)]
pub struct CompositeCompensator {
    config: Config,
    state: State,
    scratch: Scratch,
    /// Whether the weights are updated ([`set_learning`](Self::set_learning)).
    learn: bool,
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
    /// (as [`Setup::controller`](crate::sim::Setup::controller) does for the QM plant) or set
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
    /// (m/s), e.g. [`QmParams::strut_velocity_model`](crate::model::QmParams::strut_velocity_model).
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
        Self::for_closed_loop(
            law,
            nd,
            a_cl,
            b_u_cl,
            c_cl,
            TimeBase::Continuous,
            ts,
            weight_bound,
            velocity_model,
        )
    }

    /// As [`with_velocity_model`](Self::with_velocity_model) for a closed loop (12) in either
    /// time base: a continuous `(A, B_u, C)` is ZOH-discretized at `ts` after the reduction;
    /// a discrete one (the discrete, delay-aware design, `time_base = Discrete { ts }`) is used
    /// as it is, so that the regressor filter contains the design's delay.
    ///
    /// # Errors
    /// As [`with_velocity_model`](Self::with_velocity_model); a [`NnError::Config`] on `ts`
    /// when a discrete loop's sample time is not `ts`.
    #[allow(clippy::too_many_arguments)]
    pub fn for_closed_loop(
        law: &CompositeLaw,
        nd: usize,
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        c_cl: &DMatrix<f64>,
        time_base: TimeBase,
        ts: f64,
        weight_bound: f64,
        velocity_model: Option<&StateSpace>,
    ) -> Result<Self, NnError> {
        law.validate().map_err(|e| e.within("law"))?;
        // every size the layout computes must be representable (unchecked afterwards)
        super::sizes::composite_sizes(law, nd, 1, 1, 0).map_err(|e| e.within("law"))?;
        check_ts_and_bound(ts, weight_bound)?;
        let basis = SigmoidBasis::new(&law.basis_config(), nd)?;
        let channel = Channel::from_closed_loop(a_cl, b_u_cl, c_cl, time_base, ts, law.filter_tol)?;
        let velocity = features::velocity_model(law, nd, ts, velocity_model)?;
        Ok(Self::from_config(Config::new(
            law,
            basis,
            channel,
            velocity,
            ts,
            weight_bound,
        )))
    }

    /// As [`with_velocity_model`](Self::with_velocity_model) from an already built regressor
    /// filter and strut-velocity model (e.g. read back from an exported controller): no
    /// minimal realization, balanced truncation, ZOH or Schur form is computed, so the
    /// compensator steps bit-identically to the one whose [`regressor_filter`](Self::regressor_filter)
    /// and [`velocity_model`](Self::velocity_model) were exported.
    ///
    /// * `filter`: `(A_d, B_d, C)` of the discrete `G_yu` (`nx x nx` upper quasi-triangular,
    ///   `nx x nu`, `ny x nx`), as [`regressor_filter`](Self::regressor_filter) returns them;
    /// * `velocity`: the discrete strut-velocity model (`nd` inputs and outputs; its state is
    ///   ignored and starts at zero), required when `law.velocity_taps > 0`.
    ///
    /// # Errors
    /// As [`new`](Self::new) for the law, `ts` and the bound; [`NnError::Dimension`] for
    /// inconsistent filter or model sizes (or `A_d` not zero below its first subdiagonal,
    /// which the per-sample product relies on), [`NnError::NonFinite`] for NaN/inf entries, a
    /// [`NnError::Config`] on `law.velocity_taps` when the model is missing.
    pub fn from_filter(
        law: &CompositeLaw,
        nd: usize,
        filter: (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
        velocity: Option<&DiscreteBlock>,
        ts: f64,
        weight_bound: f64,
    ) -> Result<Self, NnError> {
        law.validate().map_err(|e| e.within("law"))?;
        // every size the layout computes must be representable (unchecked afterwards)
        super::sizes::composite_sizes(law, nd, 1, 1, 0).map_err(|e| e.within("law"))?;
        check_ts_and_bound(ts, weight_bound)?;
        let basis = SigmoidBasis::new(&law.basis_config(), nd)?;
        let channel = Channel::from_matrices(filter.0, filter.1, filter.2)?;
        let velocity = match (law.velocity_taps, velocity) {
            (0, _) => None,
            (_, None) => {
                return Err(crate::config::ConfigError::new(
                    "law.velocity_taps",
                    "velocity channels need a strut-velocity model",
                )
                .into());
            }
            (_, Some(block)) => {
                if block.n_inputs() != nd || block.n_outputs() != nd {
                    return Err(dim_err(
                        "velocity model D",
                        format!("{nd} x {nd}"),
                        block.d(),
                    ));
                }
                for (what, m) in [
                    ("velocity model A", block.a()),
                    ("velocity model B", block.b()),
                    ("velocity model C", block.c()),
                    ("velocity model D", block.d()),
                ] {
                    check_finite(what, m)?;
                }
                let mut block = block.clone();
                block.reset();
                Some(block)
            }
        };
        Ok(Self::from_config(Config::new(
            law,
            basis,
            channel,
            velocity,
            ts,
            weight_bound,
        )))
    }

    /// The discrete regressor filter `G_yu` as `(A_d, B_d, C)` in the real Schur coordinates
    /// the step uses (module docs, "Filtered regressor").
    pub fn regressor_filter(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        let ch = &self.config.channel;
        (&ch.ad, &ch.bd, &ch.c)
    }

    /// The discrete strut-velocity model of the velocity channels with zero state (`None`
    /// without velocity channels).
    pub fn velocity_model(&self) -> Option<&DiscreteBlock> {
        self.config.velocity.as_ref()
    }

    /// A compensator in its initial state (zero weights and filters) for `config`.
    fn from_config(config: Config) -> Self {
        Self {
            state: State::new(&config),
            scratch: Scratch::new(&config),
            config,
            learn: true,
        }
    }

    /// Freezes (`false`) or resumes (`true`, the default) the weight update: frozen, the
    /// weights stay while `L`, `Q` and the filters go on (a guard's dead zone and excitation
    /// test, [`crate::nn::Guard`]).
    pub fn set_learning(&mut self, on: bool) {
        self.learn = on;
    }

    /// `false`: the composite law does not use the closed-loop state.
    pub fn needs_state(&self) -> bool {
        false
    }

    /// Current weights as `W` (`N x nu`); allocates.
    pub fn weights(&self) -> DMatrix<f64> {
        DMatrix::from_column_slice(
            self.config.layout.n,
            self.config.nu,
            self.state.w.as_slice(),
        )
    }

    /// Current weights `w = vec(W)` (column-major).
    pub fn weight_vector(&self) -> &DVector<f64> {
        &self.state.w
    }

    /// Sets the weights (`N x nu`); with `gamma = rate = 0` they stay frozen.
    ///
    /// # Errors
    /// [`NnError::Dimension`] for a wrong shape, [`NnError::NonFinite`] for NaN/inf.
    pub fn set_weights(&mut self, w: &DMatrix<f64>) -> Result<(), NnError> {
        if w.shape() != (self.config.layout.n, self.config.nu) {
            return Err(dim_err(
                "W",
                format!("{}x{}", self.config.layout.n, self.config.nu),
                w,
            ));
        }
        check_finite("W", w)?;
        self.state.w.copy_from_slice(w.as_slice());
        self.state.weight_norm = self.state.w.norm();
        Ok(())
    }

    /// Basis vector `Phi_k` of the last sample.
    pub fn phi(&self) -> &DVector<f64> {
        &self.state.phi
    }

    /// Filtered regressor `Psi[k]` of the last sample (`ny x N nu`).
    pub fn regressor(&self) -> &DMatrix<f64> {
        &self.scratch.psi
    }

    /// `y0[k] = y[k] - G_yu[u_f][k]` of the last sample.
    pub fn y0(&self) -> &DVector<f64> {
        &self.scratch.y0
    }

    /// The windowed information matrix `L` (`N nu` square; allocates: only its lower
    /// triangle is stored).
    pub fn l_matrix(&self) -> DMatrix<f64> {
        // only the lower triangle is kept up to date
        let mut l = self.state.l_mat.clone();
        l.fill_upper_triangle_with_lower_triangle();
        l
    }

    /// The windowed vector `Q` (`N nu`).
    pub fn q_vector(&self) -> &DVector<f64> {
        &self.state.q_vec
    }

    /// Number of basis functions `N`.
    pub fn n_basis(&self) -> usize {
        self.config.layout.n
    }

    /// Number of compensation outputs `nu`.
    pub fn n_outputs(&self) -> usize {
        self.config.nu
    }

    /// Number of states of the regressor filter `G_yu`.
    pub fn filter_order(&self) -> usize {
        self.config.channel.ad.nrows()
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
            weight_norm: self.state.weight_norm,
            min_eig_l: Some(min_eig),
            max_abs_uf: self.state.max_abs_uf,
            steps: self.state.steps,
        }
    }

    /// Back to the state after construction (zero weights, filters, `L`, `Q`, monitors):
    /// rebuilds the state, so it allocates (not for the per-sample path).
    pub fn reset(&mut self) {
        self.state = State::new(&self.config);
    }
}

impl Config {
    /// The configuration of `law` with its basis, regressor filter and strut-velocity model.
    fn new(
        law: &CompositeLaw,
        basis: SigmoidBasis,
        channel: Channel,
        velocity: Option<DiscreteBlock>,
        ts: f64,
        weight_bound: f64,
    ) -> Self {
        let nd = basis.n_channels;
        let nu = channel.bd.ncols();
        let ny = channel.c.nrows();
        let layout = Layout::new(law, nd);
        let p = layout.n * nu;
        let s0 = match law.shape {
            BasisShape::Sigmoid => basis.a / 2.0 - basis.c,
            BasisShape::Linear => 0.0,
        };
        let pole = |hz: f64| (-2.0 * std::f64::consts::PI * hz * ts).exp();
        Self {
            basis,
            shape: law.shape,
            s0,
            rate_scale: law.rate_scale,
            rate_lag: law.rate_lag,
            velocity_scale: law.velocity_scale,
            layout,
            channel,
            velocity,
            channel_pole: if law.channel_cutoff_hz > 0.0 {
                pole(law.channel_cutoff_hz)
            } else {
                0.0
            },
            error_pole: (law.error_cutoff_hz > 0.0).then(|| pole(law.error_cutoff_hz)),
            ts,
            gamma: law.gamma,
            l: law.l,
            delta: law.delta,
            eps: law.eps,
            kappa: -(-law.rate * ts).exp_m1(),
            alpha: (-law.l * ts).exp(),
            beta: -(-law.l * ts).exp_m1() / law.l,
            weight_bound,
            nd,
            nu,
            ny,
            slices: cholesky_column_slices(p, law.newton_slices.min(p).max(1)),
        }
    }
}

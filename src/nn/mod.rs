//! Adaptive NN feedforward compensators, eqs. (16)-(18) and (24)-(32).
//!
//! # Setting
//! The closed loop (12) of the linear 2-DOF DSS controller is
//! `x' = A x + B_u (-u_f) + B_d d`, `y = C x`, with `x` in `R^nx`, `u_f` in `R^nu`,
//! `y` in `R^ny`, `d` in `R^nd`. The compensator output `u_f = W^T Phi(d)` (16),
//! `W` in `R^{N x nu}`, is *added* by the caller to the linear control
//! `u = K_d d + K_y y + u_f`, so it enters (12) with a minus sign.
//!
//! # Basis (16), Remark 6
//! `S(v) = a / (1 + exp(-b v)) - c` (paper `a = 2`, `b = 0.01`, `c = 0.1`) applied to each
//! excitation channel at the taps `k, k-m, ..., k-(taps-1)m` (paper: 4 taps, `m = 1`), with
//! `v = input_scale * d_i` and `d` in metres (the paper does not state the unit of `d`
//! inside the sigmoid). `N = nd * taps` (+1 with the optional constant bias term). The
//! ordering is channel-major, see [`SigmoidBasis`]. The tap history is zero before the
//! first samples, so those taps read `S(0) = a/2 - c`. The paper's "4 neurons" is read as
//! 4 taps per channel (`N = 8` on the two-channel rig).
//!
//! # Laws
//! With `Gamma = gamma I_N` (scalar gain) and `F` in `R^{nu x ny}` given:
//! * (18), Theorem 1, e-modification: `W' = Gamma (Phi y^T F^T - sigma ||y|| W)`
//!   (`||y||` Euclidean). Does not use `A`, `B_u`.
//! * (32), Theorem 2, parameter error: with the filters
//!   (24a,b) `k x_f' + x_f = x`, `k Phi_f' + Phi_f = Phi` (zero initial values),
//!   (28a) `L' = -l L + Phi_f Phi_f^T`,
//!   (28b) `Q' = -l Q + [(x - x_f)/k - A x_f + B_u W^T Phi_f] Phi_f^T` (`L(0) = Q(0) = 0`),
//!   (30) `M = B_u W^T L - Q`, the law is `W' = Gamma (Phi y^T F^T - sigma M^T B_u)`.
//!   `A`, `B_u` are the closed-loop matrices of (12) and `x` its state, supplied by the
//!   caller every sample (an estimate on a rig; that choice is the caller's). The term
//!   `M^T B_u` is invariant under an orthogonal change of state coordinates
//!   (`x -> T x`, `A -> T A T^T`, `B_u -> T B_u`), not under a general similarity.
//!
//! # Discretization (sample period `ts`)
//! At sample `k` the caller passes `d_k`, `y_k` (and `x_k` for law (32)). The compensator
//! 1. pushes `d_k` into the tap history and forms `Phi_k`;
//! 2. outputs `u_f[k] = W_k^T Phi_k`, to be applied (held) over `[k, k+1)`;
//! 3. computes `W_{k+1}` from `Phi_k`, `y_k`, `W_k` and, for (32), the sample-`k` filter
//!    values `L_k`, `Q_k` (see "Weight update" below);
//! 4. (law (32)) advances the filters from sample `k` to `k + 1` with `x_k`, `Phi_k` and
//!    `W_k` held over the sample (the weights change only at the sample instants):
//!    (24) exactly, `x_f[k+1] = e^{-ts/k} x_f[k] + (1 - e^{-ts/k}) x_k`, likewise `Phi_f`
//!    with `Phi_k`; (28) by [`MatrixFilter`]: `exact` (the default) integrates
//!    `Phi_f(τ) Phi_f(τ)^T` and the bracket `b(τ) Phi_f(τ)^T`,
//!    `b = (x - x_f)/k - A x_f + B_u W^T Phi_f`, in closed form along the exact solutions
//!    of (24) within the sample (sums of `e^{-n τ / k}`, `n = 0, 1, 2`, against
//!    `e^{-l (ts - τ)}`; formulas in `nn/param_error.rs`), so `L[k+1]`, `Q[k+1]` are the
//!    values of the continuous (24) + (28) for those held inputs up to rounding;
//!    `exponential-euler` holds the products at their sample-`k` values,
//!    `L[k+1] = e^{-l ts} L[k] + (1 - e^{-l ts})/l Phi_f[k] Phi_f[k]^T`, likewise `Q` with
//!    `b_k Phi_f[k]^T` (first order in `ts`: with `k = ts`, `Phi_f` covers 63 % of its gap to
//!    `Phi_k` within the sample).
//!
//! The exact filter update matters: with the paper's `k = 1 ms` and `ts = 1 ms`, forward
//! Euler of (24) would sit at its stability limit.
//!
//! # Weight update
//! With `g = ts gamma`:
//! * law (18): forward Euler, `W_{k+1} = W_k + g (Phi_k (F y_k)^T - sigma ||y_k|| W_k)`.
//!   Explicit, so stable only while `ts gamma sigma ||y||` stays well below 2.
//! * law (32), `integrator = "semi-implicit"` (the default, [`WeightIntegrator`]): since
//!   `M^T B_u = L W G - Q^T B_u` with `G = B_u^T B_u`, the law is
//!   `W' = gamma (Phi (F y)^T + sigma Q^T B_u) - gamma sigma L W G`. The stiff last term is
//!   stepped backward (implicit in `W_{k+1}`), the rest forward:
//!   `W_{k+1} + g sigma L_k W_{k+1} G = W_k + g (Phi_k (F y_k)^T + sigma Q_k^T B_u)`.
//!   With `G = V diag(lambda) V^T`, column `j` of `W_{k+1} V` solves the symmetric positive
//!   definite system `(I + g sigma lambda_j L_k) w = (rhs V)_j` (one Cholesky solve per
//!   output; a pivot that is not positive rejects the update). The parameter-error term then
//!   relaxes at any rate `gamma sigma lambda(L) lambda(G)` instead of blowing up; the
//!   gradient term stays explicit.
//! * law (32), `integrator = "euler"`: forward Euler in every term, the literal
//!   discretization `W_{k+1} = W_k + g (Phi_k (F y_k)^T - sigma M_k^T B_u)`,
//!   `M_k = B_u W_k^T L_k - Q_k` (30). Stable only while
//!   `ts gamma sigma lambda_max(L) lambda_max(B_u^T B_u)` stays well below 2, which the QM
//!   rig exceeds.
//!
//! The divergence check in [`NnCompensator::step`] catches an unstable update.
//!
//! A third law beyond the paper, the filtered-regressor composite law, lives in
//! [`CompositeCompensator`] (see its module docs); the adaptive inverse compensator on the
//! target state in [`InverseCompensator`]; the guard every adaptive row may run behind
//! (`[nn.guard]`: bounded `u_f`, dead zone, excitation test, supervisor) in [`Guard`].
//!
//! # Safety
//! [`NnCompensator::step`] does not allocate and never panics on data. Non-finite inputs,
//! non-finite or too large (`||W||_F > weight_bound`) updated weights are reported as
//! [`NnStatus::Diverged`] and leave the weights and filters at their last good values.

mod basis;
mod compensator;
mod composite;
mod guard;
mod inverse;
mod law;
mod param_error;
mod sizes;
mod status;

pub use basis::{BasisConfig, SigmoidBasis, TapHistory};
pub use compensator::NnCompensator;
pub use composite::{BasisShape, CompositeCompensator, CompositeLaw};
pub use guard::{Guard, GuardConfig, GuardParts, l1_gain};
pub use inverse::{InverseCompensator, InverseLaw};
pub use law::{EModLaw, LawConfig, MatrixFilter, ParamErrorLaw, WeightIntegrator};
pub use sizes::{LawSizes, MAX_STATE_VALUES, MAX_TAP_SPAN, composite_sizes, paper_sizes};
pub use status::{Divergence, NnError, NnMonitor, NnStatus};

/// A feedforward compensator of any law: the paper's (18)/(32), the composite
/// filtered-regressor law or the adaptive inverse compensator. All share the per-sample
/// contract of [`NnCompensator::step`].
#[derive(Debug, Clone)]
pub enum Compensator {
    /// Law (18) or (32).
    Paper(Box<NnCompensator>),
    /// The composite filtered-regressor law ([`CompositeCompensator`]).
    Composite(Box<CompositeCompensator>),
    /// The adaptive inverse compensator on the target state ([`InverseCompensator`]).
    Inverse(Box<InverseCompensator>),
}

impl Compensator {
    /// One sample (see [`NnCompensator::step`]); `x` is used by law (32) only. The inverse
    /// compensator needs the target: [`step_with_target`](Self::step_with_target).
    pub fn step(&mut self, d: &[f64], y: &[f64], x: &[f64], uf: &mut [f64]) -> NnStatus {
        self.step_with_target(d, y, x, &[], uf)
    }
    /// One sample with the target state `target` (`2 ny`: the numerical substructure's
    /// interface displacements, then velocities), read by the inverse compensator only.
    pub fn step_with_target(
        &mut self,
        d: &[f64],
        y: &[f64],
        x: &[f64],
        target: &[f64],
        uf: &mut [f64],
    ) -> NnStatus {
        match self {
            Self::Paper(c) => c.step(d, y, x, uf),
            Self::Composite(c) => c.step(d, y, x, uf),
            Self::Inverse(c) => c.step(target, y, uf),
        }
    }
    /// Freezes (`false`) or resumes the weight update (the filters go on).
    pub fn set_learning(&mut self, on: bool) {
        match self {
            Self::Paper(c) => c.set_learning(on),
            Self::Composite(c) => c.set_learning(on),
            Self::Inverse(c) => c.set_learning(on),
        }
    }
    /// True when [`Compensator::step`] needs the closed-loop state `x` (law (32)).
    pub fn needs_state(&self) -> bool {
        match self {
            Self::Paper(c) => c.needs_state(),
            Self::Composite(c) => c.needs_state(),
            Self::Inverse(_) => false,
        }
    }
    /// Length of the target state the compensator reads (0 but for the inverse one).
    pub fn n_target(&self) -> usize {
        match self {
            Self::Inverse(c) => c.n_target(),
            Self::Paper(_) | Self::Composite(_) => 0,
        }
    }
    /// Back to `W = 0` and zero filters.
    pub fn reset(&mut self) {
        match self {
            Self::Paper(c) => c.reset(),
            Self::Composite(c) => c.reset(),
            Self::Inverse(c) => c.reset(),
        }
    }
    /// `‖W‖_F` (cheap).
    pub fn weight_norm(&self) -> f64 {
        match self {
            Self::Paper(c) => c.weights().norm(),
            Self::Composite(c) => c.weight_vector().norm(),
            Self::Inverse(c) => c.inner().weight_vector().norm(),
        }
    }
    /// The learned parameters now: `vec(W)`, the weights `W` (`N x nu`) column by column
    /// (entry `(i, j)` at `i + N j`), for every law. Borrowed, so reading them allocates
    /// nothing (the simulation records their history, `sim::AdaptationHistory`).
    pub fn parameters(&self) -> &[f64] {
        match self {
            Self::Paper(c) => c.weights().as_slice(),
            Self::Composite(c) => c.weight_vector().as_slice(),
            Self::Inverse(c) => c.inner().weight_vector().as_slice(),
        }
    }
    /// Monitors, including the smallest eigenvalue of `L` (allocates; not for the hot path).
    pub fn monitor(&self) -> NnMonitor {
        match self {
            Self::Paper(c) => c.monitor(),
            Self::Composite(c) => c.monitor(),
            Self::Inverse(c) => c.monitor(),
        }
    }
    /// The paper-law compensator, if this is one.
    pub fn paper(&self) -> Option<&NnCompensator> {
        match self {
            Self::Paper(c) => Some(c),
            Self::Composite(_) | Self::Inverse(_) => None,
        }
    }
    /// The composite compensator, if this is one.
    pub fn composite(&self) -> Option<&CompositeCompensator> {
        match self {
            Self::Composite(c) => Some(c),
            Self::Paper(_) | Self::Inverse(_) => None,
        }
    }
    /// The inverse compensator, if this is one.
    pub fn inverse(&self) -> Option<&InverseCompensator> {
        match self {
            Self::Inverse(c) => Some(c),
            Self::Paper(_) | Self::Composite(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_config_serde_tags_and_unknown_fields() {
        let l: LawConfig = toml::from_str("law = \"e-mod\"\ngamma = 2.0").unwrap();
        assert_eq!(
            l,
            LawConfig::EMod(EModLaw {
                gamma: 2.0,
                sigma: 0.0002
            })
        );
        let l: LawConfig = toml::from_str("law = \"param-error\"\nk = 0.01").unwrap();
        assert_eq!(
            l,
            LawConfig::ParamError(ParamErrorLaw {
                k: 0.01,
                ..ParamErrorLaw::default()
            })
        );
        assert!(toml::from_str::<LawConfig>("law = \"e-mod\"\nkk = 1.0").is_err());
        assert!(toml::from_str::<LawConfig>("law = \"emod\"").is_err());
        let b: BasisConfig = toml::from_str("taps = 2").unwrap();
        assert_eq!(b.taps, 2);
        assert_eq!(b.a, 2.0);
        assert!(toml::from_str::<BasisConfig>("tapz = 2").is_err());
    }

    #[test]
    fn validation_names_fields() {
        let b = BasisConfig {
            taps: 0,
            ..BasisConfig::default()
        };
        assert_eq!(SigmoidBasis::new(&b, 2).unwrap_err().field, "basis.taps");
        let b = BasisConfig {
            tap_spacing: 0,
            ..BasisConfig::default()
        };
        assert_eq!(b.validate().unwrap_err().field, "tap_spacing");
        let b = BasisConfig {
            b: f64::NAN,
            ..BasisConfig::default()
        };
        assert_eq!(b.validate().unwrap_err().field, "b");
        let l = ParamErrorLaw {
            k: 0.0,
            ..ParamErrorLaw::default()
        };
        assert_eq!(l.validate().unwrap_err().field, "k");
        let l = EModLaw {
            gamma: -1.0,
            sigma: 0.0,
        };
        assert_eq!(l.validate().unwrap_err().field, "gamma");
        assert!(
            EModLaw {
                gamma: 0.0,
                sigma: 0.0
            }
            .validate()
            .is_ok()
        );
        let basis = SigmoidBasis::new(&BasisConfig::default(), 2).unwrap();
        let e = NnCompensator::new(
            &basis,
            &LawConfig::ParamError(ParamErrorLaw {
                l: -1.0,
                ..ParamErrorLaw::default()
            }),
            nalgebra::DMatrix::identity(2, 2),
            &nalgebra::DMatrix::zeros(0, 0),
            &nalgebra::DMatrix::zeros(0, 0),
            1e-3,
            1e6,
        )
        .unwrap_err();
        assert_eq!(
            e,
            NnError::Config(crate::config::ConfigError::new(
                "law.l",
                "must be > 0, got -1"
            ))
        );
    }

    #[test]
    fn paper_basis_layout() {
        let basis = SigmoidBasis::new(&BasisConfig::default(), 2).unwrap();
        assert_eq!(basis.n_basis(), 8);
        let mut h = TapHistory::new(&basis);
        let mut phi = nalgebra::DVector::zeros(8);
        basis.eval(&h, &mut phi);
        for v in phi.iter() {
            assert!((v - 0.9).abs() < 1e-15); // S(0) = a/2 - c
        }
        h.push(&[1.0, -2.0]);
        h.push(&[3.0, 4.0]);
        basis.eval(&h, &mut phi);
        let s = |v: f64| 2.0 / (1.0 + (-0.01 * v).exp()) - 0.1;
        let want = [
            s(3.0),
            s(1.0),
            s(0.0),
            s(0.0),
            s(4.0),
            s(-2.0),
            s(0.0),
            s(0.0),
        ];
        for (p, w) in phi.iter().zip(want) {
            assert!((p - w).abs() < 1e-15);
        }
    }
}

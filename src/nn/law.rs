//! Hyper-parameters of the two adaptive laws, (18) and (32).

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, non_negative, positive};

/// Law (18), Theorem 1 (e-modification):
/// `W' = Gamma (Phi y^T F^T - sigma ||y|| W)`, `Gamma = gamma I_N`.
/// `Default`: the paper's `gamma = 30`, `sigma = 0.0002` (Sec. IV-A).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EModLaw {
    /// Scalar learning gain `gamma` of `Gamma = gamma I` (>= 0; 0 freezes `W = 0`).
    pub gamma: f64,
    /// e-modification gain `sigma` (>= 0).
    pub sigma: f64,
}

impl Default for EModLaw {
    fn default() -> Self {
        Self {
            gamma: 30.0,
            sigma: 0.0002,
        }
    }
}

impl EModLaw {
    /// Checks the fields (bare key names `gamma`, `sigma`).
    ///
    /// # Errors
    /// `gamma` or `sigma` negative or not finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative("gamma", self.gamma)?;
        non_negative("sigma", self.sigma)
    }
}

/// Law (32), Theorem 2 (parameter-error driven):
/// `W' = Gamma (Phi y^T F^T - sigma M^T B_u)` with the filters (24) (constant `k`) and
/// (28) (forgetting rate `l`). `Default`: the paper's `gamma = 5.5`, `sigma = 1`,
/// `k = 0.001` s, `l = 100` 1/s (Sec. IV-A), the semi-implicit weight step and the exact
/// sampling of (28).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ParamErrorLaw {
    /// Scalar learning gain `gamma` of `Gamma = gamma I` (>= 0; 0 freezes `W = 0`).
    pub gamma: f64,
    /// Gain `sigma` of the parameter-error term (>= 0).
    pub sigma: f64,
    /// Time constant `k` of the first-order filters (24), s (> 0).
    pub k: f64,
    /// Forgetting rate `l` of the matrix filters (28), 1/s (> 0).
    pub l: f64,
    /// How the weight ODE is stepped over a sample.
    pub integrator: WeightIntegrator,
    /// How the matrix filters (28) are sampled.
    pub matrix_filter: MatrixFilter,
}

/// Sampling of the matrix filters (28) `L' = -l L + Phi_f Phi_fᵀ`,
/// `Q' = -l Q + b Phi_fᵀ` over one sample period `ts`, with `x`, `Phi` and `W` held over
/// the sample and `x_f`, `Phi_f` the exact solutions of (24) for those held inputs
/// (`Phi_f(τ) = Phi_k + e^{-τ/k} (Phi_f[k] - Phi_k)`, likewise `x_f`), so that the
/// integrands are sums of exponentials in `τ` (module docs of [`crate::nn`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MatrixFilter {
    /// Exact for those inputs: the products `Phi_f Phi_fᵀ` and `b Phi_fᵀ` integrated in
    /// closed form against `e^{-l(ts-τ)}` (rounding error only).
    #[default]
    Exact,
    /// Exponential Euler: the products held at their sample-`k` values over the sample
    /// (first order in `ts`; with `k = ts`, `Phi_f` moves by `1 - e^{-1} ≈ 63 %` of its gap
    /// to `Phi` within the sample). The discretization before issue 19.
    ExponentialEuler,
}

/// Time stepping of the weight ODE of law (32) over one sample period `ts`.
///
/// The parameter-error term is linear in `W`: `-gamma sigma M^T B_u = -gamma sigma (L W G -
/// Q^T B_u)` with `G = B_u^T B_u`. Its rate `gamma sigma lambda(L) lambda(G)` depends on the
/// state coordinates of (12) and reaches ~1e3-1e4 1/s on the QM rig, beyond forward Euler's
/// stability limit `2 / ts`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightIntegrator {
    /// Backward Euler in the `L W G` term, forward Euler in the rest (A-stable: the stiff
    /// part relaxes instead of blowing up; the slow dynamics are those of the ODE).
    #[default]
    SemiImplicit,
    /// Forward Euler `W[k+1] = W[k] + ts W'(k)` in every term (the literal discretization).
    Euler,
}

impl Default for ParamErrorLaw {
    fn default() -> Self {
        Self {
            gamma: 5.5,
            sigma: 1.0,
            k: 0.001,
            l: 100.0,
            integrator: WeightIntegrator::SemiImplicit,
            matrix_filter: MatrixFilter::Exact,
        }
    }
}

impl ParamErrorLaw {
    /// Checks the fields (bare key names `gamma`, `sigma`, `k`, `l`).
    ///
    /// # Errors
    /// `gamma` or `sigma` negative; `k` or `l` not > 0; anything not finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative("gamma", self.gamma)?;
        non_negative("sigma", self.sigma)?;
        positive("k", self.k)?;
        positive("l", self.l)
    }
}

/// Choice of adaptive law. In a scenario file the variant is selected by the key
/// `law = "e-mod"` or `law = "param-error"`, next to that law's fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "kebab-case")]
pub enum LawConfig {
    /// Law (18), Theorem 1.
    EMod(EModLaw),
    /// Law (32), Theorem 2.
    ParamError(ParamErrorLaw),
}

impl LawConfig {
    /// Checks the selected law's fields (bare key names).
    ///
    /// # Errors
    /// As [`EModLaw::validate`] or [`ParamErrorLaw::validate`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::EMod(law) => law.validate(),
            Self::ParamError(law) => law.validate(),
        }
    }

    /// Scalar learning gain `gamma` of the selected law.
    pub fn gamma(&self) -> f64 {
        match self {
            Self::EMod(law) => law.gamma,
            Self::ParamError(law) => law.gamma,
        }
    }
}

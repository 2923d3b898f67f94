//! The `[nn]` section of a scenario: the settings of every NN compensator kind (the basis
//! (16) and `F` of laws (18) and (32), their gains, law (32)'s state source and coordinates,
//! the composite law) and the weight bound that stops a diverging run.

use serde::{Deserialize, Serialize};

use super::StateEstimate;
use crate::design::{FChoice, Realization};
use crate::nn::{BasisConfig, CompositeLaw, EModLaw, GuardConfig, InverseLaw, ParamErrorLaw};

/// NN compensator settings shared by both laws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NnSection {
    /// Basis (16).
    pub basis: BasisConfig,
    /// Matching matrix `F` of laws (18) and (32).
    pub f: FChoice,
    /// A run whose weight norm ‖W‖_F exceeds this is stopped as diverged.
    pub weight_bound: f64,
    /// Source of `x` for law (32).
    pub state_estimate: StateEstimate,
    /// Coordinates of (12) law (32) works in (left out of the serialized form when it is
    /// the default `physical`, so that scenario hashes do not change with the key).
    #[serde(skip_serializing_if = "Realization::is_physical")]
    pub realization: Realization,
    /// Law (18) gains.
    pub emod: EModLaw,
    /// Law (32) gains.
    pub param_error: ParamErrorLaw,
    /// Basis and gains of the composite law (`lqr-nn-composite`).
    #[serde(default)]
    pub composite: CompositeLaw,
    /// Basis and gains of the adaptive inverse compensator (`lqr-nn-inverse`); left out of
    /// the serialized form at its defaults, so that scenario hashes do not change with it.
    #[serde(skip_serializing_if = "is_default_inverse")]
    pub inverse: InverseLaw,
    /// The guard of every adaptive row; left out of the serialized form when it is the
    /// default (off).
    #[serde(skip_serializing_if = "is_default_guard")]
    pub guard: GuardConfig,
}

fn is_default_inverse(l: &InverseLaw) -> bool {
    *l == InverseLaw::default()
}

fn is_default_guard(g: &GuardConfig) -> bool {
    *g == GuardConfig::default()
}

impl Default for NnSection {
    fn default() -> Self {
        Self {
            basis: BasisConfig::default(),
            f: FChoice::default(),
            weight_bound: 1e3,
            state_estimate: StateEstimate::default(),
            realization: Realization::default(),
            emod: EModLaw::default(),
            param_error: ParamErrorLaw::default(),
            composite: CompositeLaw::default(),
            inverse: InverseLaw::default(),
            guard: GuardConfig::default(),
        }
    }
}

//! The truth models' registry: [`TruthConfig`] and its reading by `model` (errors at the
//! offending line; `model` defaults to `"rigid-body"`, the default truth of every scenario)
//! generated from one list of `Variant(Config) => "model"` lines; everything else that varies
//! by model is the configuration's [`TruthSpec`] in the model's own file.

use serde::{Deserialize, Deserializer, Serialize};

use super::{
    DssLinearConfig, PaperLinearConfig, RigidBodyConfig, ServoHydraulicTruthConfig, TruthSpec,
};
use crate::config::ConfigError;
use crate::config::tagged::{self, Tagged};

/// Generates [`TruthConfig`], its [`Tagged`] reading and its dispatch to the models'
/// [`TruthSpec`] from `Variant(Config) => "model"` lines.
macro_rules! truths {
    ($($(#[$doc:meta])* $variant:ident($config:ty) => $model:literal,)+) => {
        /// The simulated physical substructure (`[truth] model = "..."`): one variant per
        /// model of the registry in `truth/models.rs`.
        #[derive(Debug, Clone, PartialEq, Serialize)]
        #[serde(tag = "model")]
        #[allow(clippy::large_enum_variant)] // read once per scenario
        #[non_exhaustive]
        pub enum TruthConfig {
            $($(#[$doc])* #[serde(rename = $model)] $variant($config),)+
        }

        impl Tagged for TruthConfig {
            const TAG: &'static str = "model";
            const KINDS: &'static [&'static str] = &[$($model,)+];
            const DEFAULT: Option<&'static str> = Some("rigid-body");

            fn deserialize_kind<'de, D: Deserializer<'de>>(
                kind: &str,
                d: D,
            ) -> Result<Self, D::Error> {
                Ok(match kind {
                    $($model => Self::$variant(Deserialize::deserialize(d)?),)+
                    other => return Err(serde::de::Error::unknown_variant(other, Self::KINDS)),
                })
            }
        }

        impl TruthConfig {
            /// The model's spec: everything that varies by truth model.
            pub fn spec(&self) -> &dyn TruthSpec {
                match self {
                    $(Self::$variant(c) => c,)+
                }
            }

            /// The model's spec, mutable (resolving, sweep draws).
            pub fn spec_mut(&mut self) -> &mut dyn TruthSpec {
                match self {
                    $(Self::$variant(c) => c,)+
                }
            }

            /// One configuration of every model, at its defaults, in registration order.
            pub fn registry() -> &'static [TruthConfig] {
                static ALL: std::sync::OnceLock<Vec<TruthConfig>> = std::sync::OnceLock::new();
                ALL.get_or_init(|| vec![$(Self::$variant(<$config>::default()),)+])
            }
        }
    };
}

truths! {
    /// The paper's linear design model, eqs. (5)-(10).
    PaperLinear(PaperLinearConfig) => "paper-linear",
    /// One rigid body in heave and pitch with optional nonlinearities.
    RigidBody(RigidBodyConfig) => "rigid-body",
    /// For `plant = "tf"` scenarios: the plant's own transfer system `G2`, stepped exactly.
    DssLinear(DssLinearConfig) => "dss-linear",
    /// A servo-hydraulic transfer system on a linear specimen (its parameters come from the
    /// plant, [`TruthPlant::ServoHydraulic`](super::TruthPlant::ServoHydraulic)).
    ServoHydraulic(ServoHydraulicTruthConfig) => "servo-hydraulic",
}

impl<'de> Deserialize<'de> for TruthConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        tagged::deserialize(d)
    }
}

impl Default for TruthConfig {
    fn default() -> Self {
        Self::RigidBody(RigidBodyConfig::default())
    }
}

impl TruthConfig {
    /// Checks every value; the key path is relative to the truth section (e.g.
    /// `actuator.gain[0]`).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.spec().validate()
    }

    /// The model's name as a scenario file spells it (`truth.model`).
    pub fn model_name(&self) -> &'static str {
        self.spec().model()
    }
}

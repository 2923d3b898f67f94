//! Reading `[truth]` by its `model` (errors at the offending line; `model` defaults to
//! `"rigid-body"`, the default truth of every scenario).

use serde::{Deserialize, Deserializer};

use super::TruthConfig;
use crate::config::tagged::{self, Tagged};

/// The keys of `model = "dss-linear"`: none.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoKeys {}

impl Tagged for TruthConfig {
    const TAG: &'static str = "model";
    const KINDS: &'static [&'static str] = &[
        "paper-linear",
        "rigid-body",
        "dss-linear",
        "servo-hydraulic",
    ];
    const DEFAULT: Option<&'static str> = Some("rigid-body");

    fn deserialize_kind<'de, D: Deserializer<'de>>(kind: &str, d: D) -> Result<Self, D::Error> {
        Ok(match kind {
            "paper-linear" => Self::PaperLinear(Deserialize::deserialize(d)?),
            "rigid-body" => Self::RigidBody(Deserialize::deserialize(d)?),
            "dss-linear" => {
                NoKeys::deserialize(d)?;
                Self::DssLinear
            }
            "servo-hydraulic" => Self::ServoHydraulic(Deserialize::deserialize(d)?),
            other => return Err(serde::de::Error::unknown_variant(other, Self::KINDS)),
        })
    }
}

impl<'de> Deserialize<'de> for TruthConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        tagged::deserialize(d)
    }
}

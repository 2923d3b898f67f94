//! `ats`: the adaptive time series compensator ([`crate::controller::Ats`]), the field's
//! adaptive baseline; a row of a run on a component plant (its loop takes the target's state
//! from the simulated rig), not a DSS controller.

use super::{ControllerSpec, DesignContext, LoopKind, PartsError, no_parts};
use crate::config::ConfigError;
use crate::controller::{ControllerParts, NnSection};
use crate::model::PlantKind;

pub(super) const ID: &str = "ats";
pub(super) const DSS: bool = false;
pub(super) const SPEC: Ats = Ats;

pub(super) struct Ats;

impl ControllerSpec for Ats {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "adaptive time series compensator (ATS)"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((140, 86, 75), true)
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Ats
    }
    fn check(&self, plant: PlantKind, _nn: &NnSection) -> Result<(), ConfigError> {
        if plant != PlantKind::Components {
            return Err(ConfigError::new(
                "controllers",
                "`ats` (a displacement command from the target's state) needs plant = \"components\"",
            ));
        }
        Ok(())
    }
    fn parts(&self, _ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        Err(no_parts(ID))
    }
}

//! `ideal`: a perfect transfer system (the specimen follows the numerical substructure's
//! interface displacement exactly), the reference row of a component plant; simulation only.

use super::{ControllerSpec, DesignContext, LoopKind, PartsError, no_parts};
use crate::config::ConfigError;
use crate::controller::{ControllerParts, NnSection};
use crate::model::PlantKind;

pub(super) const ID: &str = "ideal";
pub(super) const DSS: bool = false;
pub(super) const SPEC: Ideal = Ideal;

pub(super) struct Ideal;

impl ControllerSpec for Ideal {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "ideal transfer system (reference row)"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((90, 90, 90), true)
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Ideal
    }
    fn check(&self, plant: PlantKind, _nn: &NnSection) -> Result<(), ConfigError> {
        if plant != PlantKind::Components {
            return Err(ConfigError::new(
                "controllers",
                "`ideal` (a perfect transfer system) needs plant = \"components\"",
            ));
        }
        Ok(())
    }
    fn parts(&self, _ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        Err(no_parts(ID))
    }
}

//! `pi-lead`: the vRTHS benchmark's baseline, PI on the tracking error plus a phase lead on
//! the target ([`crate::controller::PiLead`]); a row of a run, not a DSS controller.

use super::{ControllerSpec, DesignContext, LoopKind, PartsError, no_parts};
use crate::controller::ControllerParts;

pub(super) const ID: &str = "pi-lead";
pub(super) const DSS: bool = false;
pub(super) const SPEC: PiLead = PiLead;

pub(super) struct PiLead;

impl ControllerSpec for PiLead {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "PI + lead (vRTHS baseline)"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((255, 127, 14), true)
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::PiLead
    }
    fn parts(&self, _ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        Err(no_parts(ID))
    }
}

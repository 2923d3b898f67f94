//! `lqr`: the LQR/Kalman 2-DOF controller alone, eq. (2).

use super::{ControllerKind, ControllerSpec, DesignContext, LoopKind, PartsError, parts_of};
use crate::controller::ControllerParts;

pub(super) const ID: &str = "lqr";
pub(super) const DSS: bool = true;
pub(super) const SPEC: Lqr = Lqr;

pub(super) struct Lqr;

impl ControllerSpec for Lqr {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "LQR alone"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((31, 119, 180), false)
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Dss
    }
    fn parts(&self, ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        Ok(parts_of(ControllerKind::Lqr, ctx, None, None))
    }
}

//! `lqr-nn-emod`: LQR plus the NN compensator (16) with the e-modification law (18),
//! Theorem 1.

use super::{
    ControllerKind, ControllerSpec, DesignContext, LoopKind, PartsError, WorkDims, WorkItem, paper,
};
use crate::controller::{ControllerParts, NnSection};
use crate::nn::LawConfig;

pub(super) const ID: &str = "lqr-nn-emod";
pub(super) const DSS: bool = true;
pub(super) const SPEC: EMod = EMod;

pub(super) struct EMod;

impl ControllerSpec for EMod {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "LQR + NN, law (18) (Theorem 1)"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((214, 39, 40), true)
    }
    fn paper_figure(&self) -> &'static str {
        " (paper Fig. 9)"
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Dss
    }
    fn compensated(&self) -> bool {
        true
    }
    fn work(&self, nn: &NnSection, d: &WorkDims, n: f64) -> Vec<WorkItem> {
        paper::work(ID, nn, d, n, false)
    }
    fn parts(&self, ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        paper::parts(
            ControllerKind::LqrNnEmod,
            ctx,
            LawConfig::EMod(ctx.nn.emod.clone()),
        )
    }
}

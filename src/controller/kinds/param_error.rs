//! `lqr-nn-param-error`: LQR plus the NN compensator (16) with the parameter-error law (32),
//! Theorem 2 (filters (24), (28), the state of (12) from `nn.state_estimate`).

use super::{
    ControllerKind, ControllerSpec, DesignContext, LoopKind, PartsError, WorkDims, WorkItem, paper,
};
use crate::controller::{ControllerParts, NnSection};
use crate::nn::LawConfig;

pub(super) const ID: &str = "lqr-nn-param-error";
pub(super) const DSS: bool = true;
pub(super) const SPEC: ParamError = ParamError;

pub(super) struct ParamError;

impl ControllerSpec for ParamError {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "LQR + NN, law (32) (Theorem 2)"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((44, 160, 44), false)
    }
    fn paper_figure(&self) -> &'static str {
        " (paper Fig. 10)"
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Dss
    }
    fn compensated(&self) -> bool {
        true
    }
    fn work(&self, nn: &NnSection, d: &WorkDims, n: f64) -> Vec<WorkItem> {
        paper::work(ID, nn, d, n, true)
    }
    fn parts(&self, ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        paper::parts(
            ControllerKind::LqrNnParamError,
            ctx,
            LawConfig::ParamError(ctx.nn.param_error.clone()),
        )
    }
}

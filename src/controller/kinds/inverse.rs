//! `lqr-nn-inverse`: LQR plus the adaptive inverse compensator on the target state (beyond
//! the paper, [`InverseCompensator`]): the regressors are the numerical substructure's
//! interface displacement and velocity, learned by filtered-x least squares through the
//! nominal closed-loop channel `G_yu` of (12). Component plants only (the target state is
//! the numerical substructure's).

use nalgebra::DMatrix;

use super::{
    ControllerKind, ControllerSpec, DesignContext, LoopKind, PartsError, WorkDims, WorkItem,
    parts_of,
};
use crate::config::ConfigError;
use crate::config::human::rounded as num;
use crate::controller::{CompensatorParts, ControllerError, ControllerParts, NnSection};
use crate::model::PlantKind;
use crate::nn::{InverseCompensator, NnError};

pub(super) const ID: &str = "lqr-nn-inverse";
pub(super) const DSS: bool = true;
pub(super) const SPEC: Inverse = Inverse;

pub(super) struct Inverse;

impl ControllerSpec for Inverse {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "LQR + adaptive inverse compensator (target state)"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((23, 190, 207), false)
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Dss
    }
    fn compensated(&self) -> bool {
        true
    }

    fn check(&self, plant: PlantKind, _nn: &NnSection) -> Result<(), ConfigError> {
        if plant != PlantKind::Components {
            return Err(ConfigError::new(
                "controllers",
                "`lqr-nn-inverse` reads the numerical substructure's interface state and needs \
                 plant = \"components\"",
            ));
        }
        Ok(())
    }

    fn work(&self, nn: &NnSection, d: &WorkDims, n: f64) -> Vec<WorkItem> {
        let law = &nn.inverse;
        let nb = 2.0 * d.ny * law.taps as f64 + f64::from(u8::from(law.bias));
        let p = nb * d.nu;
        let nx = d.n_aug;
        let nz = 2.0 * d.ny * d.nu + d.nu + 1.0;
        let hist = (law.taps as f64 - 1.0) * law.tap_spacing as f64 + 1.0;
        let key = if law.taps > law.tap_spacing {
            "nn.inverse.taps"
        } else {
            "nn.inverse.tap_spacing"
        };
        vec![
            WorkItem {
                key: "nn.inverse.taps".into(),
                what: format!("{ID}: {} weights, {} samples", num(p), num(n)),
                bytes: 8.0 * (4.0 * p * p + nx * nz),
                flop: n * (p.powi(3) / 3.0 + 8.0 * p * p + 2.0 * nx * nx * nz + 40.0 * nb),
            },
            WorkItem {
                key: key.into(),
                what: format!("{ID}: tap ring buffers of {} samples", num(hist)),
                bytes: 8.0 * hist * (d.ny * 2.0 * d.ny * d.nu + 2.0 * d.ny),
                flop: n * d.ny * p,
            },
        ]
    }

    fn parts(&self, ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        let nn_error = |e: NnError| PartsError::Controller(ControllerError::Nn(e));
        let cl = ctx.closed_loop;
        let comp = InverseCompensator::for_closed_loop(
            &ctx.nn.inverse,
            &cl.a,
            &cl.b_u,
            &cl.c,
            cl.time_base,
            ctx.ts,
            ctx.nn.weight_bound,
        )
        .map_err(nn_error)?;
        let (ad, bd, c) = comp.regressor_filter();
        let nn = CompensatorParts::Inverse {
            law: ctx.nn.inverse.clone(),
            filter: (ad.clone(), bd.clone(), c.clone()),
            w0: DMatrix::zeros(comp.n_basis(), comp.n_outputs()),
        };
        Ok(parts_of(ControllerKind::LqrNnInverse, ctx, Some(nn), None))
    }
}

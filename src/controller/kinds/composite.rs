//! `lqr-nn-composite`: LQR plus the filtered-regressor composite law (beyond the paper,
//! [`CompositeCompensator`]): the regressor filter `G_yu` designed from (12), velocity
//! channels from the QM rig's strut-velocity model.

use nalgebra::DMatrix;

use super::{
    ControllerKind, ControllerSpec, DesignContext, LoopKind, PartsError, WorkDims, WorkItem,
    parts_of,
};
use crate::config::human::rounded as num;
use crate::config::{ConfigError, human};
use crate::controller::{CompensatorParts, ControllerError, ControllerParts, NnSection};
use crate::model::PlantKind;
use crate::nn::{CompositeCompensator, NnError};

pub(super) const ID: &str = "lqr-nn-composite";
pub(super) const DSS: bool = true;
pub(super) const SPEC: Composite = Composite;

pub(super) struct Composite;

impl ControllerSpec for Composite {
    fn id(&self) -> &'static str {
        ID
    }
    fn title(&self) -> &'static str {
        "LQR + NN, composite filtered-regressor law"
    }
    fn style(&self) -> ((u8, u8, u8), bool) {
        ((148, 103, 189), false)
    }
    fn loop_kind(&self) -> LoopKind {
        LoopKind::Dss
    }
    fn compensated(&self) -> bool {
        true
    }

    fn check(&self, plant: PlantKind, nn: &NnSection) -> Result<(), ConfigError> {
        if plant != PlantKind::Qm && nn.composite.velocity_taps > 0 {
            return Err(ConfigError::new(
                "nn.composite.velocity_taps",
                "velocity channels predict the QM struts' velocity and need plant = \"qm\"; \
                 set velocity_taps = 0 for a transfer-function or component plant",
            ));
        }
        Ok(())
    }

    fn lint(
        &self,
        nn: &NnSection,
        peak: f64,
        quantity: crate::signal::ExcitationQuantity,
    ) -> Vec<(String, String)> {
        // the excitation's own unit: a displacement in mm, a ground acceleration in m/s²
        let (value, unit, per) = match quantity {
            crate::signal::ExcitationQuantity::Displacement => (peak * 1e3, "mm", "/m"),
            crate::signal::ExcitationQuantity::Acceleration => (peak, "m/s²", "s²/m"),
        };
        let s = nn.composite.input_scale;
        let r = s * peak;
        if peak.is_nan() || peak <= 0.0 || (1.0 / 3.0..=3.0).contains(&r) {
            return Vec::new();
        }
        vec![(
            "nn.composite.input_scale".into(),
            format!(
                "input_scale x max|d| = {} (input_scale = {} {per}, max|d| = {} {unit}): the \
                 basis is {} ; 1 / max|d| = {} {per}, or `input_scale = \"auto\"`",
                human(r),
                human(s),
                human(value),
                if r > 1.0 {
                    "saturated most of the time"
                } else {
                    "almost linear"
                },
                human(1.0 / peak)
            ),
        )]
    }

    fn work(&self, nn: &NnSection, d: &WorkDims, n: f64) -> Vec<WorkItem> {
        let law = &nn.composite;
        let spacing = |s: usize| {
            if s == 0 { law.tap_spacing } else { s }
        };
        // (taps, spacing, taps key, spacing key, groups per channel)
        let mut groups = vec![(law.taps, law.tap_spacing, "taps", "tap_spacing", 1.0)];
        if law.rate_taps > 0 {
            let g = if law.rate_abs { 2.0 } else { 1.0 };
            groups.push((
                law.rate_taps,
                spacing(law.rate_tap_spacing),
                "rate_taps",
                "rate_tap_spacing",
                g,
            ));
        }
        if law.velocity_taps > 0 {
            groups.push((
                law.velocity_taps,
                spacing(law.velocity_tap_spacing),
                "velocity_taps",
                "velocity_tap_spacing",
                1.0,
            ));
        }
        let nq: f64 = groups.iter().map(|g| g.4 * d.nd).sum();
        let nb: f64 = groups.iter().map(|g| g.4 * d.nd * g.0 as f64).sum::<f64>()
            + f64::from(u8::from(law.bias));
        let p = nb * d.nu;
        let nx = d.n_aug;
        let nz = nq * d.nu + d.nu + 1.0;
        let widest = groups
            .iter()
            .max_by_key(|g| g.0)
            .copied()
            .unwrap_or(groups[0]);
        let mut items = vec![WorkItem {
            key: format!("nn.composite.{}", widest.2),
            what: format!("{ID}: {} weights, {} samples", num(p), num(n)),
            bytes: 8.0 * (4.0 * p * p + nx * nz),
            flop: n * (p.powi(3) / 3.0 + 8.0 * p * p + 2.0 * nx * nx * nz + 40.0 * nb),
        }];
        let (hist, g) = groups
            .iter()
            .map(|g| ((g.0 as f64 - 1.0) * g.1 as f64 + 1.0, g))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .expect("the displacement channels are always there");
        let key = if g.0 > g.1 { g.2 } else { g.3 };
        items.push(WorkItem {
            key: format!("nn.composite.{key}"),
            what: format!("{ID}: tap ring buffers of {} samples", num(hist)),
            bytes: 8.0 * hist * (d.ny * nq * d.nu + nq),
            flop: n * d.ny * p,
        });
        items.push(WorkItem {
            key: "nn.composite.rate_lag".into(),
            what: format!(
                "{ID}: excitation history of {} samples",
                law.rate_lag as f64 + 1.0
            ),
            bytes: 8.0 * d.nd * (law.rate_lag as f64 + 1.0),
            flop: 0.0,
        });
        items
    }

    fn parts(&self, ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError> {
        let nn_error = |e: NnError| PartsError::Controller(ControllerError::Nn(e));
        let cl = ctx.closed_loop;
        let law = &ctx.nn.composite;
        // Velocity channels predict the strut velocity with the emulated QM model.
        let velocity = match ctx.qm_rig {
            Some(rig) if law.velocity_taps > 0 => {
                Some(rig.strut_velocity_model().map_err(|e| {
                    nn_error(NnError::Config(ConfigError::new("rig", e.to_string())))
                })?)
            }
            _ => None,
        };
        let comp = CompositeCompensator::for_closed_loop(
            law,
            cl.b_d.ncols(),
            &cl.a,
            &cl.b_u,
            &cl.c,
            cl.time_base,
            ctx.ts,
            ctx.nn.weight_bound,
            velocity.as_ref(),
        )
        .map_err(nn_error)?;
        let (ad, bd, c) = comp.regressor_filter();
        let nn = CompensatorParts::Composite {
            law: law.clone(),
            filter: (ad.clone(), bd.clone(), c.clone()),
            velocity: comp.velocity_model().cloned(),
            w0: DMatrix::zeros(comp.n_basis(), comp.n_outputs()),
        };
        Ok(parts_of(
            ControllerKind::LqrNnComposite,
            ctx,
            Some(nn),
            None,
        ))
    }
}

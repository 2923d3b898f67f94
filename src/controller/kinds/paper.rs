//! What the paper's two laws share: the sigmoid basis (16) over a tapped delay line, the
//! compensator [`NnCompensator`](crate::nn::NnCompensator) and its work estimate. Law (32)
//! adds the rate model of (12) in the coordinates of `nn.realization` and a state source.

use nalgebra::DMatrix;

use super::{
    ControllerKind, DesignContext, PartsError, WorkDims, WorkItem, parts_of, state_source,
};
use crate::config::human::rounded as num;
use crate::controller::{CompensatorParts, ControllerError, ControllerParts, NnSection};
use crate::nn::{LawConfig, NnError, SigmoidBasis};

/// The parts of `kind` with the paper's `law`.
pub(super) fn parts(
    kind: ControllerKind,
    ctx: &DesignContext<'_>,
    law: LawConfig,
) -> Result<ControllerParts, PartsError> {
    let cl = ctx.closed_loop;
    let nd = cl.b_d.ncols();
    // validated here for the error message and N
    let basis =
        SigmoidBasis::new(&ctx.nn.basis, nd).map_err(|e| ControllerError::Nn(NnError::from(e)))?;
    let nu = ctx.f.nrows();
    // laws (18), (32) are continuous-time laws: a discrete loop enters through its rate
    // model (ClosedLoop::rate_model); law (32) in the coordinates of nn.realization
    let (a_rate, b_u_rate, x_map) = match &law {
        LawConfig::ParamError(_) => {
            let lc = cl.law_coordinates(ctx.nn.realization)?;
            (lc.a, lc.b_u, lc.t)
        }
        LawConfig::EMod(_) => {
            let (a, b) = cl.rate_model();
            (a, b, None)
        }
    };
    let source = match &law {
        LawConfig::ParamError(_) => Some(state_source(ctx)?),
        LawConfig::EMod(_) => None,
    };
    let nn = CompensatorParts::Paper {
        basis: ctx.nn.basis.clone(),
        law,
        f: ctx.f.clone(),
        a_cl: a_rate,
        b_u_cl: b_u_rate,
        x_map,
        w0: DMatrix::zeros(basis.n_basis(), nu),
    };
    Ok(parts_of(kind, ctx, Some(nn), source))
}

/// The basis, weights and (law (32)) filters of `id` over `n` samples.
pub(super) fn work(
    id: &str,
    nn: &NnSection,
    d: &WorkDims,
    n: f64,
    param_error: bool,
) -> Vec<WorkItem> {
    let b = &nn.basis;
    let nb = d.nd * b.taps as f64 + f64::from(u8::from(b.bias));
    let hist = (b.taps as f64 - 1.0) * b.tap_spacing as f64 + 1.0;
    let (mut bytes, mut flop) = (8.0 * 3.0 * nb * d.nu, nb * (40.0 + 4.0 * d.nu));
    if param_error {
        bytes += 8.0 * (nb * nb * (1.0 + d.nu) + 2.0 * d.n_cl * nb);
        flop += 2.0 * nb.powi(3) / 3.0
            + 2.0 * nb * nb * d.nu
            + 4.0 * d.n_cl * nb
            + 2.0 * d.n_cl * d.n_cl;
    }
    let key = if b.taps > b.tap_spacing {
        "nn.basis.taps"
    } else {
        "nn.basis.tap_spacing"
    };
    vec![
        WorkItem {
            key: "nn.basis.taps".into(),
            what: format!("{id}: {} basis functions, {} samples", num(nb), num(n)),
            bytes,
            flop: n * flop,
        },
        WorkItem {
            key: key.into(),
            what: format!("{id}: basis delay line of {} samples", num(hist)),
            bytes: 8.0 * d.nd * hist,
            flop: 0.0,
        },
    ]
}

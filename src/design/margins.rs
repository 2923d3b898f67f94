//! Loop-at-a-time stability margins of the LQG 2-DOF loop (36)-(39).
//!
//! Plant (1): `y = G1 d - Gu u` with `Gu = G0 + G2`; controller (2), (39):
//! `u = K_d d + K_y y`. The feedback loop is `u -> -Gu u -> y -> K_y y -> u`; with `e = -y`
//! it is the negative-feedback loop `u = -K_y e`, `e = Gu u`, so the loop transfers are
//!
//! - broken at the plant input `u`: `L_u = K_y Gu` (nu x nu),
//! - broken at the plant output `y`: `L_y = Gu K_y` (ny x ny),
//!
//! and `det(I + L_u) = det(I + L_y)` carries the closed-loop poles of the feedback part of (12).
//! `K_d` and `G1` only drive the loop (the states `x1` of `G1` are not reachable from `u`), so
//! they do not enter the margins.
//!
//! One channel `i` is broken at a time with the other channels `r` closed: the SISO loop
//! `l_i = L_ii - L_ir (I + L_rr)^-1 L_ri` (so `1 + l_i = det(I + L) / det(I + L_rr)`). It is
//! formed in state space as the MIMO loop `L` (realization: `Gu` then `K_y` in series, or the
//! reverse) closed by unit negative feedback through `E_r = diag(1 for j != i, 0 for i)`
//! ([`StateSpace::feedback`]), from input `i` to output `i`. Closing `l_i` again with unit
//! negative feedback gives the poles of the whole loop, i.e. the poles of (12) without those of
//! `G1`. For each `l_i`: gain, phase, delay and balanced disk margins ([`crate::lti::margins`]).
//! Frequencies in rad/s, delays in seconds; the design is the continuous one (the sampled
//! loop's extra lag, e.g. one sample of I/O delay, is what the delay margin is compared with).

use nalgebra::DMatrix;

use super::{DiscreteLqgDesign, DssPlant, LqgDesign};
use crate::lti::FeedbackSign;
use crate::lti::{LtiError, StateSpace, TimeBase};
use crate::lti::{MarginError, Margins, margins};

/// Where the loop is broken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BreakPoint {
    /// At the plant input `u` (loop `K_y Gu`).
    Input,
    /// At the plant output `y` (loop `Gu K_y`).
    Output,
}

impl std::fmt::Display for BreakPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BreakPoint::Input => write!(f, "input u"),
            BreakPoint::Output => write!(f, "output y"),
        }
    }
}

/// Failure of the loop-margin computation of a design.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopMarginsError {
    /// The loop transfer could not be formed.
    #[error("loop transfer broken at the plant {point}: {source}")]
    Loop {
        /// The break point.
        point: BreakPoint,
        /// The failing interconnection.
        #[source]
        source: LtiError,
    },
    /// A channel index beyond the loop's size.
    #[error("channel {channel} out of range: the plant {point} has {size} channels")]
    Channel {
        /// The break point.
        point: BreakPoint,
        /// The (zero-based) channel asked for.
        channel: usize,
        /// The number of channels.
        size: usize,
    },
    /// The margins of one broken loop failed.
    #[error("margins at the plant {point}, channel {}: {source}", channel + 1)]
    Margins {
        /// The break point.
        point: BreakPoint,
        /// The (zero-based) channel.
        channel: usize,
        /// The failure.
        #[source]
        source: MarginError,
    },
}

/// The margins of every broken loop of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopMargins {
    /// Broken at the plant input, one entry per channel of `u`.
    pub input: Vec<Margins>,
    /// Broken at the plant output, one entry per channel of `y`.
    pub output: Vec<Margins>,
}

impl LoopMargins {
    /// Margins of every channel at the plant input and output.
    ///
    /// # Errors
    /// [`LoopMarginsError`] naming the break point and channel.
    pub fn new(plant: &DssPlant, design: &LqgDesign) -> Result<Self, LoopMarginsError> {
        Self::from_loops(
            &loop_transfer(plant, design, BreakPoint::Input)?,
            &loop_transfer(plant, design, BreakPoint::Output)?,
        )
    }

    /// Margins of the discrete, delay-aware design: the loop that runs, `K_y(z) P(z)` with
    /// `P(z)` the ZOH of `Gu` behind the design's input delay (the design's own model
    /// `(Φ_a, Γ_a, C_a)`), broken as in [`LoopMargins::new`] (frequencies up to Nyquist).
    ///
    /// # Errors
    /// [`LoopMarginsError`] naming the break point and channel.
    pub fn of_discrete(design: &DiscreteLqgDesign) -> Result<Self, LoopMarginsError> {
        let loop_of = |point| {
            let err = |source| LoopMarginsError::Loop { point, source };
            // the design's own delay-augmented discrete plant; its `C_a` carries the minus of
            // `y = G1 d - Gu u` (eq. (1)), so `u -> y` is `-P(z)`
            let pd = StateSpace::new(
                design.phi().clone(),
                design.gamma_u().clone(),
                -design.c(),
                DMatrix::zeros(design.c().nrows(), design.gamma_u().ncols()),
                TimeBase::Discrete { ts: design.ts() },
            )
            .map_err(err)?;
            let ctrl = design.controller();
            let ky = StateSpace::new(
                ctrl.a.clone(),
                ctrl.b_y.clone(),
                ctrl.c.clone(),
                DMatrix::zeros(ctrl.c.nrows(), ctrl.b_y.ncols()),
                TimeBase::Discrete { ts: ctrl.ts },
            )
            .map_err(err)?;
            match point {
                BreakPoint::Input => pd.series(&ky),
                BreakPoint::Output => ky.series(&pd),
            }
            .map_err(err)
        };
        Self::from_loops(&loop_of(BreakPoint::Input)?, &loop_of(BreakPoint::Output)?)
    }

    /// Margins of every channel of the MIMO loops broken at the plant input and output.
    ///
    /// # Errors
    /// [`LoopMarginsError`] naming the break point and channel.
    pub fn from_loops(
        l_input: &StateSpace,
        l_output: &StateSpace,
    ) -> Result<Self, LoopMarginsError> {
        let mut out = Self {
            input: Vec::new(),
            output: Vec::new(),
        };
        for (point, l) in [(BreakPoint::Input, l_input), (BreakPoint::Output, l_output)] {
            for channel in 0..l.n_inputs() {
                let li = break_channel(l, point, channel)?;
                let m = margins(&li).map_err(|source| LoopMarginsError::Margins {
                    point,
                    channel,
                    source,
                })?;
                match point {
                    BreakPoint::Input => out.input.push(m),
                    BreakPoint::Output => out.output.push(m),
                }
            }
        }
        Ok(out)
    }

    /// `(point, zero-based channel, margins)` of every broken loop, input channels first.
    pub fn iter(&self) -> impl Iterator<Item = (BreakPoint, usize, &Margins)> {
        let inp = self
            .input
            .iter()
            .enumerate()
            .map(|(i, m)| (BreakPoint::Input, i, m));
        let outp = self
            .output
            .iter()
            .enumerate()
            .map(|(i, m)| (BreakPoint::Output, i, m));
        inp.chain(outp)
    }
}

/// The MIMO loop transfer broken at `point`: `K_y Gu` (input) or `Gu K_y` (output).
///
/// # Errors
/// [`LoopMarginsError::Loop`] if the blocks do not connect.
pub fn loop_transfer(
    plant: &DssPlant,
    design: &LqgDesign,
    point: BreakPoint,
) -> Result<StateSpace, LoopMarginsError> {
    let err = |source| LoopMarginsError::Loop { point, source };
    let gu = plant.g0().parallel(plant.g2()).map_err(err)?;
    let ky = design.k_y();
    match point {
        BreakPoint::Input => gu.series(&ky),
        BreakPoint::Output => ky.series(&gu),
    }
    .map_err(err)
}

/// The SISO loop broken at channel `channel` (zero-based) of `point`, the other channels
/// closed by unit negative feedback (see the module docs).
///
/// # Errors
/// [`LoopMarginsError::Channel`] for a channel out of range, [`LoopMarginsError::Loop`] if
/// the partial loop is ill-posed.
pub fn broken_loop(
    plant: &DssPlant,
    design: &LqgDesign,
    point: BreakPoint,
    channel: usize,
) -> Result<StateSpace, LoopMarginsError> {
    let l = loop_transfer(plant, design, point)?;
    break_channel(&l, point, channel)
}

fn break_channel(
    l: &StateSpace,
    point: BreakPoint,
    channel: usize,
) -> Result<StateSpace, LoopMarginsError> {
    let m = l.n_inputs();
    if channel >= m {
        return Err(LoopMarginsError::Channel {
            point,
            channel,
            size: m,
        });
    }
    let err = |source| LoopMarginsError::Loop { point, source };
    let mut e = DMatrix::identity(m, m);
    e[(channel, channel)] = 0.0;
    let others = StateSpace::gain(e, l.time()).map_err(err)?;
    l.feedback(&others, FeedbackSign::Negative)
        .and_then(|cl| cl.select_inputs(&[channel]))
        .and_then(|cl| cl.select_outputs(&[channel]))
        .map_err(err)
}

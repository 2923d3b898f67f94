//! The basis channels of the composite law ([module docs](super), "Basis"): their layout in
//! `Phi`, the strut-velocity model of the velocity channels, the centred basis function
//! `S0`, the critically damped channel low-pass and the ring buffers of the taps, and the
//! per-sample stage that forms `Phi_k` from `d_k`.

use nalgebra::DMatrix;

use super::config::{BasisShape, CompositeLaw};
use super::{CompositeCompensator, Config};
use crate::config::ConfigError;
use crate::lti::{DiscreteBlock, StateSpace};
use crate::nn::NnError;
use crate::nn::status::dim_err;

/// What a basis channel is made of (module docs, "Basis").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Feature {
    /// `S(s d_c) - S(0)`.
    Displacement(usize),
    /// `S(s_v v_c) - S(0)`.
    Rate(usize),
    /// `|S(s_v v_c) - S(0)|`.
    AbsRate(usize),
    /// Low-passed `S(s_w v_c) - S(0)` of the model's strut velocity `v_c`.
    Velocity(usize),
}

/// One basis channel: its feature, the index of its tap 0 in `Phi`, its number of taps and
/// their spacing in samples.
#[derive(Debug, Clone, Copy)]
pub(super) struct Group {
    pub(super) feature: Feature,
    pub(super) offset: usize,
    pub(super) taps: usize,
    pub(super) spacing: usize,
}

/// The basis channels in `Phi` order (displacement, rate, `|rate|`, velocity; the bias, if
/// any, is the last entry of `Phi` after them), and the ring-buffer length that holds every
/// tap.
#[derive(Debug, Clone)]
pub(super) struct Layout {
    pub(super) groups: Vec<Group>,
    /// `max_q (taps_q - 1) m_q + 1`: slots of the tap-0 ring buffers.
    pub(super) hist: usize,
    /// Number of basis functions `N`, bias included.
    pub(super) n: usize,
}

impl Layout {
    /// The channels of `law` for `nd` excitation channels.
    pub(super) fn new(law: &CompositeLaw, nd: usize) -> Self {
        let rate_spacing = if law.rate_tap_spacing == 0 {
            law.tap_spacing
        } else {
            law.rate_tap_spacing
        };
        let mut groups = Vec::new();
        let mut offset = 0;
        let mut push = |feature, taps, spacing| {
            groups.push(Group {
                feature,
                offset,
                taps,
                spacing,
            });
            offset += taps;
        };
        for c in 0..nd {
            push(Feature::Displacement(c), law.taps, law.tap_spacing);
        }
        if law.rate_taps > 0 {
            for c in 0..nd {
                push(Feature::Rate(c), law.rate_taps, rate_spacing);
            }
            if law.rate_abs {
                for c in 0..nd {
                    push(Feature::AbsRate(c), law.rate_taps, rate_spacing);
                }
            }
        }
        if law.velocity_taps > 0 {
            let spacing = if law.velocity_tap_spacing == 0 {
                law.tap_spacing
            } else {
                law.velocity_tap_spacing
            };
            for c in 0..nd {
                push(Feature::Velocity(c), law.velocity_taps, spacing);
            }
        }
        let n = offset + usize::from(law.bias);
        let hist = groups
            .iter()
            .map(|g| (g.taps - 1) * g.spacing + 1)
            .max()
            .unwrap_or(1);
        Self { groups, hist, n }
    }
}

/// The strut-velocity predictor of the velocity channels, `w[k] = C x[k] + D d[k]`,
/// `x[k+1] = A x[k] + B d[k]`: the continuous `model` (`nd` excitations to `nd` strut
/// velocities, m/s) ZOH-discretized at `ts`, with zero state. `None` without velocity
/// channels.
///
/// # Errors
/// A [`NnError::Config`] on `law.velocity_taps` when `velocity_taps > 0` and there is no
/// model or its discretization fails, [`NnError::Dimension`] when it is not `nd x nd`.
pub(super) fn velocity_model(
    law: &CompositeLaw,
    nd: usize,
    ts: f64,
    model: Option<&StateSpace>,
) -> Result<Option<DiscreteBlock>, NnError> {
    match (law.velocity_taps, model) {
        (0, _) => Ok(None),
        (_, None) => Err(ConfigError::new(
            "law.velocity_taps",
            "velocity channels need a strut-velocity model (plant = \"qm\")",
        )
        .into()),
        (_, Some(model)) => {
            if model.n_inputs() != nd || model.n_outputs() != nd {
                return Err(dim_err(
                    "velocity model D",
                    format!("{nd} x {nd}"),
                    model.d(),
                ));
            }
            let block = DiscreteBlock::zoh(model, ts).map_err(|e| {
                ConfigError::new(
                    "law.velocity_taps",
                    format!("ZOH discretization of the strut-velocity model: {e}"),
                )
            })?;
            Ok(Some(block))
        }
    }
}

/// Slot of the entry `back` samples before slot `newest` of a ring buffer of length `len`
/// (`back < len`): a compare instead of an integer division (the per-sample step reads
/// dozens of taps).
#[inline(always)]
pub(super) fn ring_slot(newest: usize, back: usize, len: usize) -> usize {
    debug_assert!(back < len && newest < len);
    if newest >= back {
        newest - back
    } else {
        newest + len - back
    }
}

impl Config {
    /// Centred basis function `S0` of the argument `v` (already scaled).
    #[inline(always)]
    pub(super) fn shape_fn(&self, v: f64) -> f64 {
        match self.shape {
            BasisShape::Sigmoid => {
                self.basis.a / (1.0 + (-self.basis.b * v).exp()) - self.basis.c - self.s0
            }
            BasisShape::Linear => v,
        }
    }

    /// Tap-0 value of a basis channel for the excitation history `d_hist` (newest column
    /// `d_newest`) and this sample's velocity channel values `velocity` (after `S0`).
    #[inline(always)]
    fn feature_value(
        &self,
        d_hist: &DMatrix<f64>,
        d_newest: usize,
        velocity: &[f64],
        feature: Feature,
    ) -> f64 {
        let lag = self.rate_lag;
        let len = lag + 1;
        let rate = |c: usize| {
            let old = d_hist[(c, ring_slot(d_newest, lag, len))];
            self.rate_scale * (d_hist[(c, d_newest)] - old) / (lag as f64 * self.ts)
        };
        match feature {
            Feature::Displacement(c) => {
                self.shape_fn(self.basis.input_scale * d_hist[(c, d_newest)])
            }
            Feature::Rate(c) => self.shape_fn(rate(c)),
            Feature::AbsRate(c) => self.shape_fn(rate(c)).abs(),
            // written by the velocity stage whenever there are velocity channels
            Feature::Velocity(c) => velocity[c],
        }
    }
}

impl CompositeCompensator {
    /// Stage 1 of [`step`](Self::step): pushes `d_k` into the excitation history, steps the
    /// strut-velocity model, and forms `Phi_k` (every channel's tap 0, low-passed for the
    /// sign-like channels, into its ring buffer; the taps read from it; the bias).
    #[inline(always)]
    pub(super) fn basis_stage(&mut self, d: &[f64]) {
        let (cfg, st, sc) = (&self.config, &mut self.state, &mut self.scratch);
        let hist = cfg.layout.hist;
        st.d_newest = (st.d_newest + 1) % (cfg.rate_lag + 1);
        for (c, &dc) in d.iter().enumerate() {
            st.d_hist[(c, st.d_newest)] = dc;
        }
        st.newest = (st.newest + 1) % hist;
        if let Some(block) = st.velocity.as_mut() {
            // v[k] = C x + D d_k, then x+ = A x + B d_k; S0 per channel (the low-pass below)
            let out = sc.velocity.as_mut_slice();
            block.output(d, out);
            for v in out.iter_mut() {
                *v = cfg.shape_fn(cfg.velocity_scale * *v);
            }
            block.advance(d);
        }
        for (q, g) in cfg.layout.groups.iter().enumerate() {
            let mut v =
                cfg.feature_value(&st.d_hist, st.d_newest, sc.velocity.as_slice(), g.feature);
            let p = cfg.channel_pole;
            if p > 0.0 && !matches!(g.feature, Feature::Displacement(_)) {
                // critically damped low-pass of the sign-like channels
                st.channel_lp[(q, 0)] = p * st.channel_lp[(q, 0)] + (1.0 - p) * v;
                st.channel_lp[(q, 1)] =
                    p * st.channel_lp[(q, 1)] + (1.0 - p) * st.channel_lp[(q, 0)];
                v = st.channel_lp[(q, 1)];
            }
            sc.phi0[q] = v;
            st.phi0_hist[(q, st.newest)] = v;
            for j in 0..g.taps {
                let slot = ring_slot(st.newest, j * g.spacing, hist);
                st.phi[g.offset + j] = st.phi0_hist[(q, slot)];
            }
        }
        if cfg.basis.bias {
            st.phi[cfg.layout.n - 1] = 1.0;
        }
    }
}

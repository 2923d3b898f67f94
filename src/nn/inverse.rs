//! Adaptive inverse compensator on the command path (beyond the paper): the mismatch between
//! the nominal and the actual transfer system, learned around the LQG loop from the target
//! state.
//!
//! Conventions: SI units (m, m/s, s), sample period `ts`. `u_f` is *added* to the linear
//! control (it enters (12) as `-u_f`). The *target* is the numerical substructure's
//! interface state at sample `k`, `r[k] = [x_t,1..x_t,ny, ẋ_t,1..ẋ_t,ny]` (displacements,
//! then velocities): an RTHS target computes the numerical substructure itself, so the
//! state is exact at every sample (no sensor noise, unlike the acceleration, which carries
//! the load cell's noise through the measured force).
//!
//! # Why the target
//! A perturbed transfer system (valve `β1`, `β2`, leakage `a3`, specimen `k_e`) changes the
//! map from the command to the specimen's motion. Around the LQG loop the tracking error it
//! leaves is, in the band of the structure, a filter of the *target motion* (a gain error,
//! a lead or lag): `y ≈ y_nom + H[r]`. An inverse of that mismatch is a short filter of the
//! target state, `u_f = Σ_j (a_j x_t[k - j m] + b_j ẋ_t[k - j m]) + c`; a filter of the
//! excitation `a_g` (the composite law's basis) would have to model the whole structure in
//! between.
//!
//! # Basis
//! Linear, per target channel `c` (`2 ny` channels): `Phi_{c,j}[k] = s_c r_c[k - j m]`,
//! `j = 0..taps-1`, `m = tap_spacing`, with `s_c = displacement_scale` (1/m) for the
//! displacements and `velocity_scale` (s/m) for the velocities (both make the entries of
//! order one for the benchmark's motion: the scales only weigh the regularisation), and an
//! optional constant last. `N = 2 ny taps (+1)`.
//!
//! # Learning law
//! The filtered-x least squares of the composite law ([`CompositeCompensator`], module docs
//! "Filtered regressor", "Learning law"), with this basis in place of the excitation's: the
//! regressor `Psi = G_yu[Phi]` through the nominal closed-loop channel `u_f -> y` of (12)
//! (minimal, balanced-truncated to `filter_tol`, ZOH, real Schur form), the error without
//! compensation `y0 = y - G_yu[u_f]`, both low-passed at `error_cutoff_hz`, the exponentially
//! windowed information `L` (forgetting rate `l`, window `1/l`) and `Q`, and the update
//!
//! ```text
//! w+ = w - ts gamma Psi^T y / (eps + l tr L) - kappa (L + (delta tr L + eps) I)^{-1} (L w - Q)
//! ```
//!
//! (`kappa = 1 - e^{-rate ts}`): `w` relaxes with the time constant `1/rate` to the windowed
//! least-squares solution of `y0 + Psi w = 0`, i.e. recursive least squares with exponential
//! forgetting; the normalised gradient (rate `gamma`) acts on the measured `y`.
//!
//! # Defaults
//! Tuned on vRTHS case 1 with El Centro (nominal and the 20 draws of
//! `configs/vrths-case1-sweep.toml`); the numbers and what was tried are in
//! `docs/inverse-compensator.md` of the repository.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::composite::{BasisShape, CompositeCompensator, CompositeLaw};
use super::status::{NnError, NnMonitor, NnStatus};
use crate::config::{ConfigError, non_negative, positive};
use crate::lti::TimeBase;

/// Scenario section `[nn.inverse]`: basis and gains of the adaptive inverse compensator
/// (module docs). `Default` gives the tuned values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InverseLaw {
    /// Taps per target channel (>= 1).
    pub taps: usize,
    /// Tap spacing in samples (>= 1).
    pub tap_spacing: usize,
    /// Factor from the target displacement (m) to its basis entries, 1/m (> 0).
    pub displacement_scale: f64,
    /// Factor from the target velocity (m/s) to its basis entries, s/m (> 0).
    pub velocity_scale: f64,
    /// Append a constant basis function.
    pub bias: bool,
    /// Cut-off (Hz) of the critically damped second-order low-pass of `Psi`, `y0`, `y`
    /// before they enter `L`, `Q` and the gradient (0: none).
    pub error_cutoff_hz: f64,
    /// Balanced truncation of the regressor filter `G_yu` (>= 0; 0 keeps the minimal
    /// realization).
    pub filter_tol: f64,
    /// Rate of the normalised gradient term, 1/s (>= 0).
    pub gamma: f64,
    /// Rate at which `w` follows the windowed least-squares solution, 1/s (>= 0).
    pub rate: f64,
    /// Forgetting rate of `L` and `Q`, 1/s (> 0): the window is about `1 / l`.
    pub l: f64,
    /// Regularisation of the least-squares step relative to `tr L` (>= 0).
    pub delta: f64,
    /// Absolute floor of the normalisers (> 0), units of `L`.
    pub eps: f64,
}

impl Default for InverseLaw {
    fn default() -> Self {
        Self {
            taps: 3,
            tap_spacing: 16,
            displacement_scale: 1e3,
            velocity_scale: 30.0,
            bias: false,
            error_cutoff_hz: 20.0,
            filter_tol: 1e-3,
            gamma: 0.0,
            rate: 20.0,
            l: 0.5,
            delta: 1e-3,
            eps: 1e-3,
        }
    }
}

impl InverseLaw {
    /// Checks every field (bare key names).
    ///
    /// # Errors
    /// `taps`, `tap_spacing` zero; scales, `l`, `eps` not > 0; `gamma`, `rate`, `delta`,
    /// `error_cutoff_hz`, `filter_tol` negative; anything not finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.taps == 0 {
            return Err(ConfigError::new("taps", "must be >= 1, got 0"));
        }
        if self.tap_spacing == 0 {
            return Err(ConfigError::new("tap_spacing", "must be >= 1, got 0"));
        }
        positive("displacement_scale", self.displacement_scale)?;
        positive("velocity_scale", self.velocity_scale)?;
        non_negative("error_cutoff_hz", self.error_cutoff_hz)?;
        non_negative("filter_tol", self.filter_tol)?;
        non_negative("gamma", self.gamma)?;
        non_negative("rate", self.rate)?;
        positive("l", self.l)?;
        non_negative("delta", self.delta)?;
        positive("eps", self.eps)
    }

    /// The composite law with this basis: linear, unit input scale (the target is scaled
    /// before it enters), no rate or velocity channels.
    pub fn composite(&self) -> CompositeLaw {
        CompositeLaw {
            shape: BasisShape::Linear,
            input_scale: 1.0,
            taps: self.taps,
            tap_spacing: self.tap_spacing,
            bias: self.bias,
            rate_taps: 0,
            velocity_taps: 0,
            channel_cutoff_hz: 0.0,
            error_cutoff_hz: self.error_cutoff_hz,
            filter_tol: self.filter_tol,
            gamma: self.gamma,
            rate: self.rate,
            newton_slices: 1,
            l: self.l,
            delta: self.delta,
            eps: self.eps,
            ..CompositeLaw::default()
        }
    }
}

/// The adaptive inverse compensator (module docs): the target state scaled into the basis
/// of a filtered-x least-squares law.
#[derive(Debug, Clone)]
pub struct InverseCompensator {
    law: InverseLaw,
    inner: CompositeCompensator,
    /// `s_c` per target channel.
    scales: Vec<f64>,
    /// The scaled target of this sample.
    scaled: Vec<f64>,
}

impl InverseCompensator {
    /// Builds the compensator for `ny` interface channels (`2 ny` target channels) on the
    /// closed loop (12) `(A, B_u, C)` (fed `-u_f`) in `time_base`, sampled at `ts`.
    ///
    /// # Errors
    /// [`NnError::Config`] for out-of-range parameters (fields prefixed `law.`), and as
    /// [`CompositeCompensator::for_closed_loop`].
    #[allow(clippy::too_many_arguments)]
    pub fn for_closed_loop(
        law: &InverseLaw,
        a_cl: &DMatrix<f64>,
        b_u_cl: &DMatrix<f64>,
        c_cl: &DMatrix<f64>,
        time_base: TimeBase,
        ts: f64,
        weight_bound: f64,
    ) -> Result<Self, NnError> {
        law.validate().map_err(|e| e.within("law"))?;
        let ny = c_cl.nrows();
        let inner = CompositeCompensator::for_closed_loop(
            &law.composite(),
            2 * ny,
            a_cl,
            b_u_cl,
            c_cl,
            time_base,
            ts,
            weight_bound,
            None,
        )?;
        Ok(Self::wrap(law, inner, ny))
    }

    /// As [`for_closed_loop`](Self::for_closed_loop) from an already built regressor filter
    /// `(A_d, B_d, C)` (real Schur coordinates, as [`regressor_filter`](Self::regressor_filter)
    /// returns it): no design step.
    ///
    /// # Errors
    /// As [`CompositeCompensator::from_filter`].
    pub fn from_filter(
        law: &InverseLaw,
        filter: (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
        ts: f64,
        weight_bound: f64,
    ) -> Result<Self, NnError> {
        law.validate().map_err(|e| e.within("law"))?;
        let ny = filter.2.nrows();
        let inner = CompositeCompensator::from_filter(
            &law.composite(),
            2 * ny,
            filter,
            None,
            ts,
            weight_bound,
        )?;
        Ok(Self::wrap(law, inner, ny))
    }

    fn wrap(law: &InverseLaw, inner: CompositeCompensator, ny: usize) -> Self {
        let scales = (0..2 * ny)
            .map(|c| {
                if c < ny {
                    law.displacement_scale
                } else {
                    law.velocity_scale
                }
            })
            .collect();
        Self {
            law: law.clone(),
            inner,
            scales,
            scaled: vec![0.0; 2 * ny],
        }
    }

    /// One sample: `target` is `r[k]` (`2 ny`: displacements, then velocities), `y` the DSS
    /// error; writes `u_f[k]` into `uf` and advances the law. The contract on bad data is
    /// [`CompositeCompensator::step`]'s. Does not allocate.
    pub fn step(&mut self, target: &[f64], y: &[f64], uf: &mut [f64]) -> NnStatus {
        if target.len() != self.scaled.len() {
            return NnStatus::LengthMismatch {
                what: "target",
                expected: self.scaled.len(),
                got: target.len(),
            };
        }
        for ((s, &r), &c) in self.scaled.iter_mut().zip(target).zip(&self.scales) {
            *s = c * r;
        }
        self.inner.step(&self.scaled, y, &[], uf)
    }

    /// Freezes (`false`) or resumes the weight update; the filters and `L`, `Q` go on.
    pub fn set_learning(&mut self, on: bool) {
        self.inner.set_learning(on);
    }

    /// The law.
    pub fn law(&self) -> &InverseLaw {
        &self.law
    }
    /// Number of target channels (`2 ny`).
    pub fn n_target(&self) -> usize {
        self.scaled.len()
    }
    /// The least-squares law it runs.
    pub fn inner(&self) -> &CompositeCompensator {
        &self.inner
    }
    /// The regressor filter `G_yu` (see [`CompositeCompensator::regressor_filter`]).
    pub fn regressor_filter(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        self.inner.regressor_filter()
    }
    /// Number of basis functions `N`.
    pub fn n_basis(&self) -> usize {
        self.inner.n_basis()
    }
    /// Number of outputs `nu`.
    pub fn n_outputs(&self) -> usize {
        self.inner.n_outputs()
    }
    /// Sets the weights (`N x nu`).
    ///
    /// # Errors
    /// As [`CompositeCompensator::set_weights`].
    pub fn set_weights(&mut self, w: &DMatrix<f64>) -> Result<(), NnError> {
        self.inner.set_weights(w)
    }
    /// Health indicators (allocates).
    pub fn monitor(&self) -> NnMonitor {
        self.inner.monitor()
    }
    /// Back to zero weights and filters (allocates).
    pub fn reset(&mut self) {
        self.inner.reset();
        self.scaled.fill(0.0);
    }
}

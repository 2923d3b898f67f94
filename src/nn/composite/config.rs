//! The `[nn.composite]` scenario section: basis layout, shape and gains of the
//! filtered-regressor composite law ([module docs](super)), with the tuned defaults and
//! their validation.

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, non_negative, positive};
use crate::nn::BasisConfig;

/// Shape of the basis functions of the composite law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BasisShape {
    /// Centred sigmoid `S(s d) - S(0)`, `S(v) = a / (1 + exp(-b v)) - c`.
    #[default]
    Sigmoid,
    /// Linear `s d` (`a`, `b`, `c` unused): the adaptive FIR special case.
    Linear,
}

/// Scenario section `[nn.composite]`: basis and gains of the filtered-regressor composite
/// law (module docs). `Default` gives the tuned values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CompositeLaw {
    /// Basis shape.
    pub shape: BasisShape,
    /// Sigmoid bound `a` (> 0).
    pub a: f64,
    /// Sigmoid slope `b` (> 0).
    pub b: f64,
    /// Sigmoid offset `c` (finite).
    pub c: f64,
    /// Factor from `d` (m) to the basis argument, 1/m (> 0); set `b input_scale max|d| ≈ 1`.
    /// A scenario file may say `"auto"`: the loader sets `1 / max|d|` of its excitation
    /// (`scenario::Scenario::from_toml_str`).
    pub input_scale: f64,
    /// Taps per excitation channel (>= 1).
    pub taps: usize,
    /// Tap spacing in samples (>= 1).
    pub tap_spacing: usize,
    /// Append a constant basis function.
    pub bias: bool,
    /// Taps per rate channel (0: no rate channels), spaced `rate_tap_spacing`.
    pub rate_taps: usize,
    /// Factor from the excitation rate `d'` (m/s) to the basis argument, s/m (> 0 when
    /// `rate_taps > 0`); set `rate_scale max|d'| ≈ 1` (`docs/composite-tuning.md`, rate channels).
    pub rate_scale: f64,
    /// Spacing of the rate taps in samples (>= 1; 0 means `tap_spacing`).
    pub rate_tap_spacing: usize,
    /// Lag `m_v` (samples, >= 1) of the backward difference `(d[k] - d[k - m_v]) / (m_v ts)`.
    pub rate_lag: usize,
    /// Also append `|Phi_v|` for every rate tap (even part: damping asymmetry).
    pub rate_abs: bool,
    /// Taps per velocity channel (0: none), spaced `velocity_tap_spacing`. A velocity
    /// channel is `S0(s_w v_c)` of the strut velocity `v_c` predicted from `d` by the
    /// emulated system's model (module docs); it needs such a model (QM plant).
    pub velocity_taps: usize,
    /// Factor from the predicted strut velocity (m/s) to the basis argument, s/m (> 0 when
    /// `velocity_taps > 0`).
    pub velocity_scale: f64,
    /// Spacing of the velocity taps in samples (0 means `tap_spacing`).
    pub velocity_tap_spacing: usize,
    /// Cut-off (Hz) of the critically damped second-order low-pass applied to every rate and
    /// velocity channel after `S0` (0: none). Keeps the harmonics of these sign-like channels
    /// out of the band where the nominal `G_yu` is unreliable.
    pub channel_cutoff_hz: f64,
    /// Cut-off (Hz) of the critically damped second-order low-pass applied to the regressor
    /// `Psi`, to `y0` and to `y` before they enter `L`, `Q` and the gradient (0: none). The
    /// least-squares fit then weights only the band below it: above it the nominal `G_yu`
    /// is unreliable (rig lag and delay) and the iteration through `y0` may diverge there.
    pub error_cutoff_hz: f64,
    /// Balanced truncation of the regressor filter `G_yu` (>= 0): the smallest order whose
    /// H-infinity error bound `2 sum(discarded Hankel singular values)` is at most
    /// `filter_tol` times the largest one. 0 keeps the minimal realization.
    pub filter_tol: f64,
    /// Rate of the normalised gradient term, 1/s (>= 0).
    pub gamma: f64,
    /// Rate of the regularised Newton step on `M`, 1/s (>= 0).
    pub rate: f64,
    /// Samples over which one Cholesky factorization of the Newton matrix is spread (>= 1):
    /// the step then solves with a factor up to `2 newton_slices - 1` samples old, and its
    /// cost per sample is about `1 / newton_slices` of a factorization plus two triangular
    /// solves. 1 factors every sample.
    pub newton_slices: usize,
    /// Forgetting rate of `L` and `Q`, 1/s (> 0).
    pub l: f64,
    /// Regularisation of the Newton step relative to `tr L` (>= 0).
    pub delta: f64,
    /// Absolute floor of the normalisers `eps + l tr L` and `delta tr L + eps` (> 0), in the
    /// units of `L` (m^2 s per unit of `u_f`^2... i.e. `y^2 s / u_f^2`).
    pub eps: f64,
}

impl Default for CompositeLaw {
    fn default() -> Self {
        Self {
            shape: BasisShape::Sigmoid,
            a: 2.0,
            b: 2.0,
            c: 1.0,
            input_scale: 400.0,
            taps: 6,
            tap_spacing: 10,
            bias: true,
            rate_taps: 0,
            rate_scale: 20.0,
            rate_tap_spacing: 0,
            rate_lag: 1,
            rate_abs: false,
            velocity_taps: 2,
            velocity_scale: 300.0,
            velocity_tap_spacing: 20,
            channel_cutoff_hz: 12.0,
            error_cutoff_hz: 20.0,
            filter_tol: 1e-3,
            gamma: 1.0,
            rate: 50.0,
            newton_slices: 1,
            l: 4.0,
            delta: 1e-6,
            eps: 1e-12,
        }
    }
}

impl CompositeLaw {
    /// The basis part as a [`BasisConfig`].
    pub fn basis_config(&self) -> BasisConfig {
        BasisConfig {
            a: self.a,
            b: self.b,
            c: self.c,
            input_scale: self.input_scale,
            taps: self.taps,
            tap_spacing: self.tap_spacing,
            bias: self.bias,
        }
    }

    /// Checks every field (bare key names).
    ///
    /// # Errors
    /// Any error of [`BasisConfig::validate`]; `gamma`, `rate`, `delta` negative; `l`, `eps`
    /// not > 0; anything not finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.basis_config().validate()?;
        if self.rate_taps > 0 {
            positive("rate_scale", self.rate_scale)?;
        }
        if self.velocity_taps > 0 {
            positive("velocity_scale", self.velocity_scale)?;
        }
        non_negative("channel_cutoff_hz", self.channel_cutoff_hz)?;
        non_negative("error_cutoff_hz", self.error_cutoff_hz)?;
        non_negative("filter_tol", self.filter_tol)?;
        if self.rate_lag == 0 {
            return Err(ConfigError::new("rate_lag", "must be >= 1, got 0"));
        }
        if self.newton_slices == 0 {
            return Err(ConfigError::new("newton_slices", "must be >= 1, got 0"));
        }
        non_negative("gamma", self.gamma)?;
        non_negative("rate", self.rate)?;
        positive("l", self.l)?;
        non_negative("delta", self.delta)?;
        positive("eps", self.eps)
    }
}

//! Sigmoidal basis `Phi(d)` of eq. (16) over a tapped delay line of the excitation
//! (Remark 6, Sec. IV-A).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, positive};

/// Scenario description of the basis `Phi(d)` (eq. (16), Remark 6). `Default` gives the
/// paper's values (Sec. IV-A): `a = 2`, `b = 0.01`, `c = 0.1`, 4 taps per channel at a
/// spacing of one sample, no bias term, `input_scale = 1` (d in metres).
///
/// The paper does not state the unit of `d` inside the sigmoid; `input_scale` multiplies
/// the excitation (in metres) before it enters `S`, so `input_scale = 1000` reads `d` in
/// millimetres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BasisConfig {
    /// Bound `a` of the sigmoid `S(v) = a / (1 + exp(-b v)) - c` (> 0).
    pub a: f64,
    /// Slope `b` of the sigmoid, per unit of `v` (> 0).
    pub b: f64,
    /// Bias `c` of the sigmoid (any finite value).
    pub c: f64,
    /// Factor from the excitation `d_i` (m) to the sigmoid argument, `v = input_scale * d_i` (> 0).
    pub input_scale: f64,
    /// Number of taps per excitation channel, `d_i(k), d_i(k-m), ...` (>= 1).
    pub taps: usize,
    /// Spacing `m` of the taps in samples (>= 1).
    pub tap_spacing: usize,
    /// Append a constant basis function `1` after the sigmoids.
    pub bias: bool,
}

impl Default for BasisConfig {
    fn default() -> Self {
        Self {
            a: 2.0,
            b: 0.01,
            c: 0.1,
            input_scale: 1.0,
            taps: 4,
            tap_spacing: 1,
            bias: false,
        }
    }
}

impl BasisConfig {
    /// Checks every field. Error fields are the bare key names (`taps`, `a`, ...); prefix
    /// them with the section path via [`ConfigError::within`].
    ///
    /// # Errors
    /// `a`, `b`, `input_scale` not finite and > 0; `c` not finite; `taps` or `tap_spacing` 0.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("a", self.a)?;
        positive("b", self.b)?;
        finite("c", self.c)?;
        positive("input_scale", self.input_scale)?;
        if self.taps == 0 {
            return Err(ConfigError::new("taps", "must be >= 1, got 0"));
        }
        if self.tap_spacing == 0 {
            return Err(ConfigError::new("tap_spacing", "must be >= 1, got 0"));
        }
        Ok(())
    }
}

/// The validated basis for a given number of excitation channels `n_d`.
///
/// `Phi` has `N = n_d * taps (+ 1 with bias)` entries, ordered channel-major:
///
/// ```text
/// Phi(k) = [ S(s d_1(k)), S(s d_1(k-m)), ..., S(s d_1(k-(taps-1)m)),
///            S(s d_2(k)), ...,
///            ...,
///            S(s d_nd(k)), ..., S(s d_nd(k-(taps-1)m)),
///            1 (only with bias) ]
/// ```
///
/// with `S(v) = a / (1 + exp(-b v)) - c`, `s = input_scale` and `m = tap_spacing`. Before
/// the first samples the tap history is zero, so those taps read `S(0) = a/2 - c`.
///
/// The paper's "single-layer NN with 4 neurons" with
/// `Phi(d) = [Phi(d_i(k)), ..., Phi(d_i(k-3))]` is read as 4 taps per channel, i.e. `N = 8`
/// for the two-channel rig (the text is ambiguous between 4 per channel and 4 in total).
#[derive(Debug, Clone, PartialEq)]
pub struct SigmoidBasis {
    /// Bound `a`.
    pub a: f64,
    /// Slope `b`.
    pub b: f64,
    /// Bias `c`.
    pub c: f64,
    /// Factor from `d` to the sigmoid argument.
    pub input_scale: f64,
    /// Taps per channel.
    pub taps: usize,
    /// Tap spacing in samples.
    pub tap_spacing: usize,
    /// Constant term appended.
    pub bias: bool,
    /// Number of excitation channels `n_d`.
    pub n_channels: usize,
}

impl SigmoidBasis {
    /// Validates `config` and fixes the number of channels.
    ///
    /// # Errors
    /// Any error of [`BasisConfig::validate`], with the field prefixed `basis.`
    /// (e.g. `basis.taps`); `n_channels` = 0.
    pub fn new(config: &BasisConfig, n_channels: usize) -> Result<Self, ConfigError> {
        config.validate().map_err(|e| e.within("basis"))?;
        if n_channels == 0 {
            return Err(ConfigError::new("n_channels", "must be >= 1, got 0"));
        }
        // N and the delay line must be representable: n_basis() and history_len() are
        // unchecked afterwards
        super::sizes::paper_sizes(config, n_channels, 1, 0).map_err(|e| e.within("basis"))?;
        Ok(Self {
            a: config.a,
            b: config.b,
            c: config.c,
            input_scale: config.input_scale,
            taps: config.taps,
            tap_spacing: config.tap_spacing,
            bias: config.bias,
            n_channels,
        })
    }

    /// Number `N` of basis functions.
    pub fn n_basis(&self) -> usize {
        self.n_channels * self.taps + usize::from(self.bias)
    }

    /// Number of past samples per channel the delay line must hold,
    /// `(taps - 1) * tap_spacing + 1`.
    pub fn history_len(&self) -> usize {
        (self.taps - 1) * self.tap_spacing + 1
    }

    /// `S(input_scale * d) = a / (1 + exp(-b * input_scale * d)) - c`. Saturates (no NaN)
    /// for large finite `|d|`.
    pub fn sigmoid(&self, d: f64) -> f64 {
        self.a / (1.0 + (-self.b * self.input_scale * d).exp()) - self.c
    }

    /// Writes `Phi` for the delay line's current contents into `phi` (see the ordering
    /// above). Does not allocate.
    ///
    /// # Panics
    /// If `phi.len() != self.n_basis()` or `history` was built for a different basis
    /// (programmer error).
    pub fn eval(&self, history: &TapHistory, phi: &mut DVector<f64>) {
        assert_eq!(phi.len(), self.n_basis(), "phi has the wrong length");
        assert_eq!(
            history.buf.shape(),
            (self.n_channels, self.history_len()),
            "tap history built for another basis"
        );
        for i in 0..self.n_channels {
            for j in 0..self.taps {
                phi[i * self.taps + j] = self.sigmoid(history.lagged(i, j * self.tap_spacing));
            }
        }
        if self.bias {
            phi[self.n_channels * self.taps] = 1.0;
        }
    }
}

/// Tapped delay line of the excitation `d` (raw values, m): a ring buffer of
/// `history_len` samples per channel, zero before the first push.
#[derive(Debug, Clone, PartialEq)]
pub struct TapHistory {
    /// `n_d x history_len`; column `newest` holds `d(k)`.
    buf: DMatrix<f64>,
    newest: usize,
}

impl TapHistory {
    /// An all-zero delay line sized for `basis`.
    pub fn new(basis: &SigmoidBasis) -> Self {
        Self {
            buf: DMatrix::zeros(basis.n_channels, basis.history_len()),
            newest: 0,
        }
    }

    /// Pushes the sample `d(k)` (one value per channel), dropping the oldest. Does not allocate.
    ///
    /// # Panics
    /// If `d.len()` differs from the number of channels (programmer error).
    pub fn push(&mut self, d: &[f64]) {
        assert_eq!(d.len(), self.buf.nrows(), "d has the wrong length");
        let len = self.buf.ncols();
        self.newest = (self.newest + 1) % len;
        for (i, &di) in d.iter().enumerate() {
            self.buf[(i, self.newest)] = di;
        }
    }

    /// `d_channel(k - lag)`, 0 before the first samples.
    ///
    /// # Panics
    /// If `channel` or `lag` is out of range.
    pub fn lagged(&self, channel: usize, lag: usize) -> f64 {
        let len = self.buf.ncols();
        assert!(lag < len, "lag {lag} beyond the delay line ({len})");
        self.buf[(channel, (self.newest + len - lag) % len)]
    }

    /// Zeroes the delay line.
    pub fn clear(&mut self) {
        self.buf.fill(0.0);
        self.newest = 0;
    }
}

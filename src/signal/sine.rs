//! Sinusoidal excitation (`kind = "sine"`): `s(t) = r(t) A sin(2 pi f t + phase)` with the
//! optional linear fade-in `r(t) = min(t / T_f, 1)` (`fade_in = T_f`, s; 0 = none), `t` the
//! channel's own time after its delay.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, non_negative, positive};

use super::Excitation;
use super::delay::{default_delays, delay_key, delay_slot};
use super::delay::{eval_delayed, resolve_delays};
use super::kinds::{fade as fade_text, mm, sig};
use super::{SignalError, SignalSpec};
use crate::config::slot::{SlotResult, scalar};

/// Configuration of [`Sine`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SineConfig {
    /// Amplitude `A` (m).
    pub amplitude: f64,
    /// Frequency `f` (Hz).
    pub frequency_hz: f64,
    /// Phase at the channel's start (rad).
    pub phase: f64,
    /// Test duration (s).
    pub duration: f64,
    /// Linear fade-in of the amplitude over the first `fade_in` s of each channel (0 = none).
    #[serde(skip_serializing_if = "super::is_zero")]
    pub fade_in: f64,
    /// Per-channel delays (s); absent = from `wheelbase`/`speed` or [`PAPER_DELAYS`](super::PAPER_DELAYS).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delays: Option<Vec<f64>>,
    /// Wheelbase (m) for derived delays.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelbase: Option<f64>,
    /// Vehicle speed (m/s) for derived delays.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

impl Default for SineConfig {
    fn default() -> Self {
        Self {
            amplitude: 2.5e-3,
            frequency_hz: 2.0,
            phase: 0.0,
            duration: 20.0,
            fade_in: 0.0,
            delays: None,
            wheelbase: None,
            speed: None,
        }
    }
}

impl SineConfig {
    /// Rejects invalid values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite("amplitude", self.amplitude)?;
        positive("frequency_hz", self.frequency_hz)?;
        finite("phase", self.phase)?;
        positive("duration", self.duration)?;
        non_negative("fade_in", self.fade_in)?;
        resolve_delays(&self.delays, self.wheelbase, self.speed).map(|_| ())
    }
}

/// The fade-in factor `min(t / T_f, 1)` (1 without fade-in).
pub(super) fn fade(fade_in: f64, t: f64) -> f64 {
    if fade_in > 0.0 {
        (t / fade_in).min(1.0)
    } else {
        1.0
    }
}

/// Sinusoid `r(t) A sin(2 pi f t + phase)` per channel after its delay.
#[derive(Debug, Clone, PartialEq)]
pub struct Sine {
    amplitude: f64,
    omega: f64,
    phase: f64,
    duration: f64,
    fade_in: f64,
    delays: Vec<f64>,
}

impl Sine {
    /// Builds the sinusoid.
    ///
    /// # Errors
    /// An invalid value (named).
    pub fn new(cfg: &SineConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            amplitude: cfg.amplitude,
            omega: 2.0 * PI * cfg.frequency_hz,
            phase: cfg.phase,
            duration: cfg.duration,
            fade_in: cfg.fade_in,
            delays: resolve_delays(&cfg.delays, cfg.wheelbase, cfg.speed)?,
        })
    }
}

impl Excitation for Sine {
    fn n_channels(&self) -> usize {
        self.delays.len()
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        eval_delayed(&self.delays, t, out, |tl| {
            fade(self.fade_in, tl) * self.amplitude * (self.omega * tl + self.phase).sin()
        });
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

impl SignalSpec for SineConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        SineConfig::validate(self)
    }
    fn channel_delays(&self) -> Result<Vec<f64>, ConfigError> {
        resolve_delays(&self.delays, self.wheelbase, self.speed)
    }
    fn delay_key(&self) -> &'static str {
        delay_key(&self.delays)
    }
    fn duration(&self) -> Option<f64> {
        Some(self.duration)
    }
    fn highest_frequency_hz(&self) -> Option<(f64, &'static str)> {
        Some((self.frequency_hz, "frequency_hz"))
    }
    fn summary(&self, delays: &str) -> String {
        format!(
            "sine {} Hz, {}, {} s{}{delays}",
            sig(self.frequency_hz),
            mm(self.amplitude),
            sig(self.duration),
            fade_text(self.fade_in)
        )
    }
    fn build(&self, _base_dir: &std::path::Path) -> Result<Box<dyn Excitation>, SignalError> {
        Ok(Box::new(Sine::new(self)?))
    }
    fn amplitude_key(&self) -> &'static str {
        "signal.amplitude"
    }
    fn resolve(&mut self, _base_dir: &std::path::Path) {
        default_delays(&mut self.delays, self.wheelbase);
    }
    fn unserialized_defaults(&self) -> &'static [(&'static str, f64)] {
        &[("fade_in", 0.0)]
    }
    fn sweep_paths(&self) -> &'static [&'static str] {
        &[
            "signal.amplitude",
            "signal.frequency_hz",
            "signal.phase",
            "signal.duration",
            "signal.delays",
            "signal.wheelbase",
            "signal.speed",
        ]
    }
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>> {
        match field {
            "amplitude" => Some(scalar(&mut self.amplitude, index, path)),
            "frequency_hz" => Some(scalar(&mut self.frequency_hz, index, path)),
            "phase" => Some(scalar(&mut self.phase, index, path)),
            "duration" => Some(scalar(&mut self.duration, index, path)),
            _ => delay_slot(
                &mut self.delays,
                &mut self.wheelbase,
                &mut self.speed,
                field,
                index,
                path,
            ),
        }
    }
}

//! The paper's test signal (Sec. IV-B, `kind = "chirp"`): linear sine sweep with a linear
//! amplitude ramp, `s(t) = A(t) sin(phi(t))`, `phi(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 T))`,
//! instantaneous frequency `f(t) = f0 + (f1 - f0) t / T` (Hz), `A(t) = A min(t / T_r, 1)`;
//! for `t > T` the frequency stays at `f1` (phase continuous).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, non_negative, positive};

use super::Excitation;
use super::delay::{default_delays, delay_key, delay_slot};
use super::delay::{eval_delayed, resolve_delays};
use super::kinds::{mm, sig};
use super::{SignalError, SignalSpec};
use crate::config::slot::{SlotResult, scalar};

/// Configuration of [`Chirp`]; defaults are the paper's test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChirpConfig {
    /// Final amplitude `A` (m), reached at `ramp_time`.
    pub amplitude: f64,
    /// Start frequency `f0` (Hz).
    pub f0_hz: f64,
    /// End frequency `f1` (Hz), reached at `duration`.
    pub f1_hz: f64,
    /// Sweep duration `T` (s), also the test duration.
    pub duration: f64,
    /// Amplitude ramp time `T_r` (s), 0 = full amplitude from the start.
    pub ramp_time: f64,
    /// Per-channel delays (s); absent = from `wheelbase`/`speed` or [`PAPER_DELAYS`](super::PAPER_DELAYS).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delays: Option<Vec<f64>>,
    /// Wheelbase (m) for derived delays `[0, wheelbase / speed]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelbase: Option<f64>,
    /// Vehicle speed (m/s) for derived delays.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

impl Default for ChirpConfig {
    fn default() -> Self {
        Self {
            amplitude: 2.5e-3,
            f0_hz: 10.0,
            f1_hz: 2.0,
            duration: 20.0,
            ramp_time: 20.0,
            delays: None,
            wheelbase: None,
            speed: None,
        }
    }
}

impl ChirpConfig {
    /// Rejects invalid values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite("amplitude", self.amplitude)?;
        positive("f0_hz", self.f0_hz)?;
        positive("f1_hz", self.f1_hz)?;
        positive("duration", self.duration)?;
        non_negative("ramp_time", self.ramp_time)?;
        resolve_delays(&self.delays, self.wheelbase, self.speed).map(|_| ())
    }
}

/// Linear sine sweep with a linear amplitude ramp (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Chirp {
    amplitude: f64,
    f0: f64,
    f1: f64,
    duration: f64,
    ramp_time: f64,
    delays: Vec<f64>,
}

impl Chirp {
    /// Builds the chirp.
    ///
    /// # Errors
    /// An invalid value (named).
    ///
    /// # Examples
    /// The paper's chirp at `t = 0.5` s: `A(t) = 2.5 mm * 0.5 / 20`, `phi = 2 pi * 4.95`; the
    /// rear wheel's channel, delayed 0.85 s, is still zero.
    /// ```
    /// use dss_nn::signal::Excitation;
    /// use dss_nn::signal::{Chirp, ChirpConfig};
    ///
    /// let chirp = Chirp::new(&ChirpConfig::default()).unwrap();
    /// let mut d = [0.0; 2];
    /// chirp.eval(0.5, &mut d);
    /// let expected = 2.5e-3 * 0.5 / 20.0 * (2.0 * std::f64::consts::PI * 4.95).sin();
    /// assert!((d[0] - expected).abs() < 1e-18 && d[1] == 0.0);
    /// assert_eq!(chirp.frequency_hz(5.0), 8.0); // f0 + (f1 - f0) t / T = 10 - 8 * 5 / 20
    /// ```
    pub fn new(cfg: &ChirpConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            amplitude: cfg.amplitude,
            f0: cfg.f0_hz,
            f1: cfg.f1_hz,
            duration: cfg.duration,
            ramp_time: cfg.ramp_time,
            delays: resolve_delays(&cfg.delays, cfg.wheelbase, cfg.speed)?,
        })
    }

    /// Channel delays (s).
    pub fn delays(&self) -> &[f64] {
        &self.delays
    }

    /// Instantaneous frequency `f(t)` of the undelayed sweep (Hz), `t >= 0`.
    pub fn frequency_hz(&self, t: f64) -> f64 {
        self.f0 + (self.f1 - self.f0) * t.min(self.duration) / self.duration
    }

    /// Phase `phi(t)` of the undelayed sweep (rad), `t >= 0`.
    pub fn phase(&self, t: f64) -> f64 {
        let tc = t.min(self.duration);
        let swept = self.f0 * tc + (self.f1 - self.f0) * tc * tc / (2.0 * self.duration);
        2.0 * PI * (swept + self.f1 * (t - tc))
    }

    /// Amplitude envelope `A(t)` of the undelayed sweep (m), `t >= 0`.
    pub fn envelope(&self, t: f64) -> f64 {
        if self.ramp_time > 0.0 {
            self.amplitude * (t / self.ramp_time).min(1.0)
        } else {
            self.amplitude
        }
    }

    /// The undelayed sweep `s(t)` (m); zero for `t < 0`.
    pub fn base(&self, t: f64) -> f64 {
        if t < 0.0 {
            0.0
        } else {
            self.envelope(t) * self.phase(t).sin()
        }
    }
}

impl Excitation for Chirp {
    fn n_channels(&self) -> usize {
        self.delays.len()
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        eval_delayed(&self.delays, t, out, |tl| self.base(tl));
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

impl SignalSpec for ChirpConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        ChirpConfig::validate(self)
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
        Some(if self.f0_hz >= self.f1_hz {
            (self.f0_hz, "f0_hz")
        } else {
            (self.f1_hz, "f1_hz")
        })
    }
    fn summary(&self, delays: &str) -> String {
        format!(
            "chirp {} → {} Hz, {}, {} s{}{delays}",
            sig(self.f0_hz),
            sig(self.f1_hz),
            mm(self.amplitude),
            sig(self.duration),
            if self.ramp_time > 0.0 {
                format!(", amplitude ramp {} s", sig(self.ramp_time))
            } else {
                String::new()
            }
        )
    }
    fn build(&self, _base_dir: &std::path::Path) -> Result<Box<dyn Excitation>, SignalError> {
        Ok(Box::new(Chirp::new(self)?))
    }
    fn amplitude_key(&self) -> &'static str {
        "signal.amplitude"
    }
    fn chirp(&self) -> Option<&ChirpConfig> {
        Some(self)
    }
    fn resolve(&mut self, _base_dir: &std::path::Path) {
        default_delays(&mut self.delays, self.wheelbase);
    }
    fn sweep_paths(&self) -> &'static [&'static str] {
        &[
            "signal.amplitude",
            "signal.f0_hz",
            "signal.f1_hz",
            "signal.duration",
            "signal.ramp_time",
            "signal.delays",
            "signal.wheelbase",
            "signal.speed",
        ]
    }
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>> {
        match field {
            "amplitude" => Some(scalar(&mut self.amplitude, index, path)),
            "f0_hz" => Some(scalar(&mut self.f0_hz, index, path)),
            "f1_hz" => Some(scalar(&mut self.f1_hz, index, path)),
            "duration" => Some(scalar(&mut self.duration, index, path)),
            "ramp_time" => Some(scalar(&mut self.ramp_time, index, path)),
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

//! Step excitation (`kind = "step"`): `s(t) = A` for `t >= t_step`, else 0; with
//! `fade_in = T_f > 0` the step rises linearly, `s(t) = A min((t - t_step) / T_f, 1)` for
//! `t >= t_step` (a ramp of rate `A / T_f`).

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, non_negative, positive};

use super::Excitation;
use super::delay::{default_delays, delay_key, delay_slot};
use super::delay::{eval_delayed, resolve_delays};
use super::kinds::{fade as fade_text, mm, sig};
use super::{SignalError, SignalSpec};
use crate::config::slot::{SlotResult, scalar};

/// Configuration of [`Step`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepConfig {
    /// Step height `A` (m).
    pub amplitude: f64,
    /// Step time of the undelayed channel (s).
    pub time: f64,
    /// Test duration (s).
    pub duration: f64,
    /// Rise time of a linear fade-in of the step (s), 0 = an ideal step.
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

impl Default for StepConfig {
    fn default() -> Self {
        Self {
            amplitude: 2.5e-3,
            time: 0.0,
            duration: 5.0,
            fade_in: 0.0,
            delays: None,
            wheelbase: None,
            speed: None,
        }
    }
}

impl StepConfig {
    /// Rejects invalid values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        finite("amplitude", self.amplitude)?;
        non_negative("time", self.time)?;
        positive("duration", self.duration)?;
        non_negative("fade_in", self.fade_in)?;
        resolve_delays(&self.delays, self.wheelbase, self.speed).map(|_| ())
    }
}

/// Step `A` at `time + tau_j` on channel `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    amplitude: f64,
    time: f64,
    duration: f64,
    fade_in: f64,
    delays: Vec<f64>,
}

impl Step {
    /// Builds the step.
    ///
    /// # Errors
    /// An invalid value (named).
    pub fn new(cfg: &StepConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self {
            amplitude: cfg.amplitude,
            time: cfg.time,
            duration: cfg.duration,
            fade_in: cfg.fade_in,
            delays: resolve_delays(&cfg.delays, cfg.wheelbase, cfg.speed)?,
        })
    }
}

impl Excitation for Step {
    fn n_channels(&self) -> usize {
        self.delays.len()
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        eval_delayed(&self.delays, t, out, |tl| {
            if tl >= self.time {
                super::sine::fade(self.fade_in, tl - self.time) * self.amplitude
            } else {
                0.0
            }
        });
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

impl SignalSpec for StepConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        StepConfig::validate(self)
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
    fn summary(&self, delays: &str) -> String {
        format!(
            "step of {} at {} s, {} s{}{delays}",
            mm(self.amplitude),
            sig(self.time),
            sig(self.duration),
            fade_text(self.fade_in)
        )
    }
    fn build(&self, _base_dir: &std::path::Path) -> Result<Box<dyn Excitation>, SignalError> {
        Ok(Box::new(Step::new(self)?))
    }
    fn amplitude_key(&self) -> &'static str {
        "signal.amplitude"
    }
    fn rate_hint(&self) -> &'static str {
        if self.fade_in == 0.0 {
            "; an ideal step needs amplitude / sample_time: set `signal.fade_in`"
        } else {
            ""
        }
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
            "signal.time",
            "signal.duration",
            "signal.delays",
            "signal.wheelbase",
            "signal.speed",
        ]
    }
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>> {
        match field {
            "amplitude" => Some(scalar(&mut self.amplitude, index, path)),
            "time" => Some(scalar(&mut self.time, index, path)),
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

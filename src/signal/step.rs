//! Step excitation (`kind = "step"`): `s(t) = A` for `t >= t_step`, else 0; with
//! `fade_in = T_f > 0` the step rises linearly, `s(t) = A min((t - t_step) / T_f, 1)` for
//! `t >= t_step` (a ramp of rate `A / T_f`).

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, non_negative, positive};

use super::Excitation;
use super::delay::{eval_delayed, resolve_delays};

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

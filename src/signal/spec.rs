//! What varies by signal kind, behind one trait: every `[signal]` kind's configuration
//! implements [`SignalSpec`] in its own file, and [`SignalConfig`](super::SignalConfig) is
//! generated from one registration list (`signal/kinds.rs`), so a new kind is its file plus
//! one line there; a missing piece is a compile error (a required method), never a wildcard
//! match arm.

use std::path::Path;

use super::{ChirpConfig, Excitation, SignalError};
use crate::config::ConfigError;
use crate::config::slot::SlotResult;

/// The physical quantity of `d`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitationQuantity {
    /// A displacement (m, plotted in mm): chirp, sine, step, road profiles.
    Displacement,
    /// The ground acceleration of a ground-motion record (m/s²).
    Acceleration,
}

/// Everything that varies by signal kind.
pub trait SignalSpec {
    /// Checks every value; key paths are relative to the signal section (e.g. `f0_hz`).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the key.
    fn validate(&self) -> Result<(), ConfigError>;

    /// The channel delays `tau_j` (s), one per channel, as the built signal uses them.
    ///
    /// # Errors
    /// Inconsistent delay keys (paths relative to the section, e.g. `delays[1]`).
    fn channel_delays(&self) -> Result<Vec<f64>, ConfigError>;

    /// The number of channels, without forming the delays.
    ///
    /// # Errors
    /// As [`channel_delays`](Self::channel_delays).
    fn n_channels(&self) -> Result<usize, ConfigError> {
        self.channel_delays().map(|d| d.len())
    }

    /// The key that sets the channels and their delays in the section.
    fn delay_key(&self) -> &'static str;

    /// The test duration (s), `None` when a file sets it.
    fn duration(&self) -> Option<f64>;

    /// The highest frequency the signal is meant to excite (Hz) and the key that sets it;
    /// `None` without a nominal band.
    fn highest_frequency_hz(&self) -> Option<(f64, &'static str)> {
        None
    }

    /// One line for report headings, from the values; `delays` is the formatted channel
    /// delays (`, delays [0, 0.85] s`, or empty).
    fn summary(&self, delays: &str) -> String;

    /// Builds the signal, a file path resolved against `base_dir`; configuration errors
    /// relative to the section.
    ///
    /// # Errors
    /// As [`build_signal`](super::build_signal).
    fn build(&self, base_dir: &Path) -> Result<Box<dyn Excitation>, SignalError>;

    /// The quantity of `d` (plots, units).
    fn quantity(&self) -> ExcitationQuantity {
        ExcitationQuantity::Displacement
    }

    /// The key (in the scenario, `signal.` included) that sets the signal's size.
    fn amplitude_key(&self) -> &'static str;

    /// A hint appended to the warning that the signal's rate exceeds an actuator's velocity
    /// limit (`""`: none).
    fn rate_hint(&self) -> &'static str {
        ""
    }

    /// The swept sine whose instantaneous frequency the error-vs-frequency figure reads.
    fn chirp(&self) -> Option<&ChirpConfig> {
        None
    }

    /// Resolves what the run used for `scenario.resolved.toml`: default delays written out,
    /// a file path made absolute against `base_dir`.
    fn resolve(&mut self, _base_dir: &Path) {}
    /// The file the signal reads at every build, relative to the scenario's directory as
    /// the scenario names it, with its key (a road profile, a ground-motion record).
    fn input_file(&self) -> Option<(&'static str, &Path)> {
        None
    }

    /// Keys left out of the serialized form at their defaults (scenario hashes), with the
    /// value the resolved scenario writes.
    fn unserialized_defaults(&self) -> &'static [(&'static str, f64)] {
        &[]
    }

    /// The key paths (`signal.` included) a sweep may sample.
    fn sweep_paths(&self) -> &'static [&'static str];

    /// The value at the field `field` (the path without `signal.`) with channel `index`;
    /// `path` is the whole path for messages. `None`: no such field (the caller names the
    /// known paths); `Some(Err)`: a message naming the path (an index where none is taken,
    /// an unset optional value).
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>>;

    /// The signal's own item of the resource estimate for `runs` runs of `n` samples on `nd`
    /// channels: the key that sets it, what it is, bytes and flop; `None`: negligible.
    fn work(&self, _n: f64, _runs: f64, _nd: f64) -> Option<(&'static str, String, f64, f64)> {
        None
    }
}

//! The signal kinds' registry: [`SignalConfig`] and its reading by `kind` (errors at the
//! offending line, `kind` defaults to `"chirp"`) generated from one list of `Variant(Config)
//! => "kind"` lines; everything else that varies by kind is the configuration's
//! [`SignalSpec`] in the kind's own file.

use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};

use super::{
    ChirpConfig, ExcitationQuantity, GroundMotionConfig, RoadCsvConfig, RoadIso8608Config,
    SignalSpec, SineConfig, StepConfig,
};
use crate::config::ConfigError;
use crate::config::tagged::{self, Tagged};

/// Generates [`SignalConfig`], its [`Tagged`] reading and its dispatch to the kinds'
/// [`SignalSpec`] from `Variant(Config) => "kind"` lines.
macro_rules! signals {
    ($($(#[$doc:meta])* $variant:ident($config:ty) => $kind:literal,)+) => {
        /// Which excitation drives the test (`kind = "..."`, default `"chirp"`): one variant
        /// per kind of the registry in `signal/kinds.rs`.
        #[derive(Debug, Clone, PartialEq, Serialize)]
        #[serde(tag = "kind")]
        #[non_exhaustive]
        pub enum SignalConfig {
            $($(#[$doc])* #[serde(rename = $kind)] $variant($config),)+
        }

        impl Tagged for SignalConfig {
            const TAG: &'static str = "kind";
            const KINDS: &'static [&'static str] = &[$($kind,)+];
            const DEFAULT: Option<&'static str> = Some("chirp");

            fn deserialize_kind<'de, D: Deserializer<'de>>(
                kind: &str,
                d: D,
            ) -> Result<Self, D::Error> {
                Ok(match kind {
                    $($kind => Self::$variant(Deserialize::deserialize(d)?),)+
                    other => return Err(serde::de::Error::unknown_variant(other, Self::KINDS)),
                })
            }
        }

        impl SignalConfig {
            /// The `kind` value of this signal.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Self::$variant(_) => $kind,)+
                }
            }

            /// The kind's spec: everything that varies by signal kind.
            pub fn spec(&self) -> &dyn SignalSpec {
                match self {
                    $(Self::$variant(c) => c,)+
                }
            }

            /// The kind's spec, mutable (resolving, sweep draws).
            pub fn spec_mut(&mut self) -> &mut dyn SignalSpec {
                match self {
                    $(Self::$variant(c) => c,)+
                }
            }
        }
    };
}

signals! {
    /// Linear sine sweep with amplitude ramp (the paper's test).
    Chirp(ChirpConfig) => "chirp",
    /// Sinusoid.
    Sine(SineConfig) => "sine",
    /// Step.
    Step(StepConfig) => "step",
    /// Road profile from a CSV file.
    RoadCsv(RoadCsvConfig) => "road-csv",
    /// Random road profile after ISO 8608.
    RoadIso8608(RoadIso8608Config) => "road-iso8608",
    /// Ground-acceleration record from a CSV file.
    GroundMotion(GroundMotionConfig) => "ground-motion",
}

impl<'de> Deserialize<'de> for SignalConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        tagged::deserialize(d)
    }
}

impl Default for SignalConfig {
    fn default() -> Self {
        Self::Chirp(ChirpConfig::default())
    }
}

impl SignalConfig {
    /// Checks every value; key paths are relative to the signal section (e.g. `f0_hz`).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.spec().validate()
    }

    /// The channel delays `tau_j` (s), one per channel (wheel), as the built signal uses
    /// them: explicit `delays`, `[0, wheelbase / speed]`, or the paper's `[0, 0.85]` (for a
    /// road CSV: `[0, wheelbase / speed]`, which applies only when the file has no rear
    /// column `d2`).
    ///
    /// # Errors
    /// Inconsistent delay keys (paths relative to the section, e.g. `delays[1]`).
    pub fn channel_delays(&self) -> Result<Vec<f64>, ConfigError> {
        self.spec().channel_delays()
    }

    /// The number of channels, without forming the delays (a ground-motion record's
    /// `channels` may be any number before it is checked against the plant).
    ///
    /// # Errors
    /// As [`Self::channel_delays`].
    pub fn n_channels(&self) -> Result<usize, ConfigError> {
        self.spec().n_channels()
    }

    /// The key that sets the channels and their delays in the section: `delays`, or
    /// `wheelbase` when they come from the wheelbase and the speed (`channels` for a
    /// ground-motion record, whose channels all carry the record undelayed).
    pub fn delay_key(&self) -> &'static str {
        self.spec().delay_key()
    }

    /// The test duration (s), `None` for a road CSV or a ground-motion record that takes it
    /// from the file.
    pub fn duration(&self) -> Option<f64> {
        self.spec().duration()
    }

    /// The highest frequency the signal is meant to excite (Hz) and the key that sets it:
    /// `max(f0, f1)` of a chirp, the sine's frequency, `n_max speed` of an ISO 8608 road;
    /// `None` for a step, a road CSV and a ground-motion record (no nominal band).
    pub fn highest_frequency_hz(&self) -> Option<(f64, &'static str)> {
        self.spec().highest_frequency_hz()
    }

    /// The quantity of `d` (a displacement, or a ground acceleration).
    pub fn quantity(&self) -> ExcitationQuantity {
        self.spec().quantity()
    }

    /// One line for report headings, from the values (not the paper's text), e.g.
    /// `chirp 10 → 2 Hz, 2.5 mm, 20 s, delays [0, 0.85] s`.
    pub fn summary(&self) -> String {
        let delays = match self.channel_delays() {
            Ok(d) => format!(
                ", delays [{}] s",
                d.iter().map(|v| sig(*v)).collect::<Vec<_>>().join(", ")
            ),
            Err(_) => String::new(),
        };
        self.spec().summary(&delays)
    }
}

/// `", fade-in T s"`, or nothing without a fade-in.
pub(super) fn fade(t: f64) -> String {
    if t > 0.0 {
        format!(", fade-in {} s", sig(t))
    } else {
        String::new()
    }
}

/// A length in mm for a summary.
pub(super) fn mm(a: f64) -> String {
    format!("{} mm", sig(a * 1e3))
}

pub(super) use crate::config::human::sig4 as sig;

/// `path` joined to `base_dir`, canonical when it exists (the resolved scenario lives in the
/// output folder, not next to the file).
pub(super) fn absolute(base_dir: &Path, path: &Path) -> std::path::PathBuf {
    let p = base_dir.join(path);
    std::fs::canonicalize(&p).unwrap_or(p)
}

//! The signal kinds as data: reading `[signal]` by its `kind` (errors at the offending line,
//! `kind` defaults to `"chirp"`), and what a scenario needs to know about a signal before it
//! is built (channel delays, duration, highest excitation frequency, a one-line summary).

use serde::{Deserialize, Deserializer};

use super::SignalConfig;
use super::delay::resolve_delays;
use crate::config::ConfigError;
use crate::config::tagged::{self, Tagged};

impl Tagged for SignalConfig {
    const TAG: &'static str = "kind";
    const KINDS: &'static [&'static str] = &[
        "chirp",
        "sine",
        "step",
        "road-csv",
        "road-iso8608",
        "ground-motion",
    ];
    const DEFAULT: Option<&'static str> = Some("chirp");

    fn deserialize_kind<'de, D: Deserializer<'de>>(kind: &str, d: D) -> Result<Self, D::Error> {
        Ok(match kind {
            "chirp" => Self::Chirp(Deserialize::deserialize(d)?),
            "sine" => Self::Sine(Deserialize::deserialize(d)?),
            "step" => Self::Step(Deserialize::deserialize(d)?),
            "road-csv" => Self::RoadCsv(Deserialize::deserialize(d)?),
            "road-iso8608" => Self::RoadIso8608(Deserialize::deserialize(d)?),
            "ground-motion" => Self::GroundMotion(Deserialize::deserialize(d)?),
            other => return Err(serde::de::Error::unknown_variant(other, Self::KINDS)),
        })
    }
}

impl<'de> Deserialize<'de> for SignalConfig {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        tagged::deserialize(d)
    }
}

impl SignalConfig {
    /// The `kind` value of this signal.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Chirp(_) => "chirp",
            Self::Sine(_) => "sine",
            Self::Step(_) => "step",
            Self::RoadCsv(_) => "road-csv",
            Self::RoadIso8608(_) => "road-iso8608",
            Self::GroundMotion(_) => "ground-motion",
        }
    }

    /// The channel delays `tau_j` (s), one per channel (wheel), as the built signal uses
    /// them: explicit `delays`, `[0, wheelbase / speed]`, or the paper's `[0, 0.85]` (for a
    /// road CSV: `[0, wheelbase / speed]`, which applies only when the file has no rear
    /// column `d2`).
    ///
    /// # Errors
    /// Inconsistent delay keys (paths relative to the section, e.g. `delays[1]`).
    pub fn channel_delays(&self) -> Result<Vec<f64>, ConfigError> {
        match self {
            Self::Chirp(c) => resolve_delays(&c.delays, c.wheelbase, c.speed),
            Self::Sine(c) => resolve_delays(&c.delays, c.wheelbase, c.speed),
            Self::Step(c) => resolve_delays(&c.delays, c.wheelbase, c.speed),
            Self::RoadCsv(c) => Ok(vec![0.0, c.wheelbase / c.speed]),
            Self::RoadIso8608(c) => Ok(vec![0.0, c.wheelbase / c.speed]),
            Self::GroundMotion(c) => Ok(vec![0.0; c.channels]),
        }
    }

    /// The number of channels, without forming the delays (a ground-motion record's
    /// `channels` may be any number before it is checked against the plant).
    ///
    /// # Errors
    /// As [`Self::channel_delays`].
    pub fn n_channels(&self) -> Result<usize, ConfigError> {
        match self {
            Self::GroundMotion(c) => Ok(c.channels),
            other => other.channel_delays().map(|d| d.len()),
        }
    }

    /// The key that sets the channels and their delays in the section: `delays`, or
    /// `wheelbase` when they come from the wheelbase and the speed (`channels` for a
    /// ground-motion record, whose channels all carry the record undelayed).
    pub fn delay_key(&self) -> &'static str {
        let explicit = match self {
            Self::Chirp(c) => c.delays.is_some(),
            Self::Sine(c) => c.delays.is_some(),
            Self::Step(c) => c.delays.is_some(),
            Self::RoadCsv(_) | Self::RoadIso8608(_) => false,
            Self::GroundMotion(_) => return "channels",
        };
        if explicit { "delays" } else { "wheelbase" }
    }

    /// The test duration (s), `None` for a road CSV or a ground-motion record that takes it
    /// from the file.
    pub fn duration(&self) -> Option<f64> {
        match self {
            Self::Chirp(c) => Some(c.duration),
            Self::Sine(c) => Some(c.duration),
            Self::Step(c) => Some(c.duration),
            Self::RoadCsv(c) => c.duration,
            Self::RoadIso8608(c) => Some(c.duration),
            Self::GroundMotion(_) => None,
        }
    }

    /// The highest frequency the signal is meant to excite (Hz) and the key that sets it:
    /// `max(f0, f1)` of a chirp, the sine's frequency, `n_max speed` of an ISO 8608 road;
    /// `None` for a step, a road CSV and a ground-motion record (no nominal band).
    pub fn highest_frequency_hz(&self) -> Option<(f64, &'static str)> {
        match self {
            Self::Chirp(c) => Some(if c.f0_hz >= c.f1_hz {
                (c.f0_hz, "f0_hz")
            } else {
                (c.f1_hz, "f1_hz")
            }),
            Self::Sine(c) => Some((c.frequency_hz, "frequency_hz")),
            Self::RoadIso8608(c) => Some((c.n_max * c.speed, "n_max")),
            Self::Step(_) | Self::RoadCsv(_) | Self::GroundMotion(_) => None,
        }
    }

    /// One line for report headings, from the values (not the paper's text), e.g.
    /// `chirp 10 → 2 Hz, 2.5 mm, 20 s, delays [0, 0.85] s`.
    pub fn summary(&self) -> String {
        let mm = |a: f64| format!("{} mm", sig(a * 1e3));
        let delays = match self.channel_delays() {
            Ok(d) => format!(
                ", delays [{}] s",
                d.iter().map(|v| sig(*v)).collect::<Vec<_>>().join(", ")
            ),
            Err(_) => String::new(),
        };
        match self {
            Self::Chirp(c) => format!(
                "chirp {} → {} Hz, {}, {} s{}{delays}",
                sig(c.f0_hz),
                sig(c.f1_hz),
                mm(c.amplitude),
                sig(c.duration),
                if c.ramp_time > 0.0 {
                    format!(", amplitude ramp {} s", sig(c.ramp_time))
                } else {
                    String::new()
                }
            ),
            Self::Sine(c) => format!(
                "sine {} Hz, {}, {} s{}{delays}",
                sig(c.frequency_hz),
                mm(c.amplitude),
                sig(c.duration),
                fade(c.fade_in)
            ),
            Self::Step(c) => format!(
                "step of {} at {} s, {} s{}{delays}",
                mm(c.amplitude),
                sig(c.time),
                sig(c.duration),
                fade(c.fade_in)
            ),
            Self::RoadCsv(c) => format!(
                "measured road profile {} at {} m/s{}{delays}",
                c.path.display(),
                sig(c.speed),
                c.duration
                    .map_or(String::new(), |d| format!(", {} s", sig(d)))
            ),
            Self::RoadIso8608(c) => format!(
                "ISO 8608 class {:?} random road at {} m/s, {} s (seed {}){delays}",
                c.class,
                sig(c.speed),
                sig(c.duration),
                c.seed
            ),
            Self::GroundMotion(c) => format!(
                "ground-motion record {} x {}, {} channel{}",
                c.path.display(),
                sig(c.scale),
                c.channels,
                if c.channels == 1 { "" } else { "s" }
            ),
        }
    }
}

fn fade(t: f64) -> String {
    if t > 0.0 {
        format!(", fade-in {} s", sig(t))
    } else {
        String::new()
    }
}

/// A number with at most 4 significant digits, without trailing zeros.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

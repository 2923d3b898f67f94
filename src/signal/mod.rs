//! Excitation signals `d(t)` (road displacement under the wheels, m), paper Sec. IV-B.
//!
//! Every signal has one channel per wheel; channel `j` is the base signal delayed by
//! `tau_j` (s) and is zero before its delay: `d_j(t) = s(t - tau_j)`, `s(t) = 0` for `t < 0`.
//! The delays are either given directly (`delays = [0.0, 0.85]`) or derived from the
//! wheelbase and the vehicle speed (`wheelbase = 1.7`, `speed = 2.0` give
//! `[0, wheelbase / speed] = [0, 0.85]`), the rear wheel meeting the road profile later.
//!
//! - [`Chirp`] (`kind = "chirp"`, the paper's test): linear sine sweep with a linear amplitude
//!   ramp, `s(t) = A(t) sin(phi(t))`, `phi(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 T))`,
//!   instantaneous frequency `f(t) = f0 + (f1 - f0) t / T` (Hz), `A(t) = A min(t / T_r, 1)`.
//!   Paper values: `f0 = 10 Hz`, `f1 = 2 Hz`, `T = 20 s`, `A = 2.5e-3 m`, `T_r = 20 s`.
//!   For `t > T` the frequency stays at `f1` (phase continuous).
//! - [`Sine`] (`kind = "sine"`): `s(t) = r(t) A sin(2 pi f t + phase)`, optional fade-in
//!   `r(t) = min(t / T_f, 1)`.
//! - [`Step`] (`kind = "step"`): `s(t) = A` for `t >= t_step`, else 0 (with a fade-in: a ramp
//!   to `A` over `T_f`).
//! - [`RoadCsv`] (`kind = "road-csv"`): a measured profile from a CSV file with a header and the
//!   columns `t,d` (time in s) or `x,d` (distance in m, `t = x / speed`); linear interpolation,
//!   zero before the first sample, the last value held after the end. Front wheel `d1`, rear
//!   wheel `d2` delayed by `wheelbase / speed`; or separate front and rear columns
//!   `t,d1,d2` / `x,d1,d2`, each wheel's own profile, no delay added.
//!
//! - [`RoadIso8608`] (`kind = "road-iso8608"`): a random road profile of ISO 8608 roughness
//!   class A-H (see its docs), seeded and deterministic; rear wheel delayed by
//!   `wheelbase / speed`.
//! - [`GroundMotion`] (`kind = "ground-motion"`): a ground-acceleration record `a_g(t)`
//!   (m/s², not a displacement) from a CSV file `t,ag`, scaled, linearly interpolated, zero
//!   outside the record, the same on every channel (the vRTHS benchmark's excitation).
//!
//! The form of the paper's chirp (sine, linear sweep, linear ramp) is not stated in the paper;
//! this is the natural reading of Sec. IV-B ("two ramping chirp signals"), and the README lists
//! it among the deviations one can configure.

use std::path::{Path, PathBuf};

use crate::config::ConfigError;

mod chirp;
mod delay;
mod ground_motion;
mod iso8608;
mod kinds;
mod road_csv;
mod sine;
mod spec;
mod step;

pub use chirp::{Chirp, ChirpConfig};
pub use delay::PAPER_DELAYS;
pub use ground_motion::{GroundMotion, GroundMotionConfig};
pub use iso8608::{ISO8608_N0, RoadIso8608, RoadIso8608Config, RoughnessClass};
pub use kinds::SignalConfig;
pub use road_csv::{RoadCsv, RoadCsvConfig};
pub use sine::{Sine, SineConfig};
pub use spec::{ExcitationQuantity, SignalSpec};
pub use step::{Step, StepConfig};

/// A multichannel excitation signal `d(t)`.
pub trait Excitation: Send + Sync {
    /// Number of channels (wheels).
    fn n_channels(&self) -> usize;

    /// Writes `d(t)` into `out` (m; m/s² for a ground motion).
    ///
    /// # Panics
    /// If `out.len() != self.n_channels()`.
    fn eval(&self, t: f64, out: &mut [f64]);

    /// Nominal test duration (s).
    fn duration(&self) -> f64;
}

/// Errors of signal construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// An invalid configuration value (the key path is named).
    #[error("invalid signal configuration: {0}")]
    Config(#[from] ConfigError),
    /// The road file cannot be read.
    #[error("cannot read road profile {}: {message}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system message.
        message: String,
    },
    /// The road file has invalid content.
    #[error("road profile {}, line {line}{}: {problem}", .path.display(), column_suffix(.column))]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// 1-based column number and column name, where one is at fault.
        column: Option<(usize, String)>,
        /// What is wrong.
        problem: String,
    },
    /// A ground-motion record cannot be read or is invalid: names the key (`signal.path`),
    /// the file and, for its content, the line.
    #[error("`{key}`: ground-motion record {}{}: {problem}", .path.display(), line_suffix(.line))]
    Record {
        /// The key naming the file.
        key: &'static str,
        /// The file.
        path: PathBuf,
        /// 1-based line number (`None`: the file as a whole).
        line: Option<u64>,
        /// What is wrong.
        problem: String,
    },
}

fn line_suffix(line: &Option<u64>) -> String {
    line.map_or(String::new(), |l| format!(", line {l}"))
}

fn column_suffix(column: &Option<(usize, String)>) -> String {
    match column {
        Some((i, name)) => format!(", column {i} (`{name}`)"),
        None => String::new(),
    }
}

/// `skip_serializing_if` of keys added after the first release: a key at its default is not
/// serialized, so the scenario hash of a sweep (`sweep::shards`) stays what it was.
pub(crate) fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Builds the signal; a road or ground-motion file path is resolved relative to `base_dir`
/// (the scenario file's directory). Configuration errors name the key with the prefix
/// `signal.`.
///
/// # Errors
/// [`SignalError::Config`] for invalid values, [`SignalError::Io`] / [`SignalError::Csv`]
/// for an unreadable or invalid road file, [`SignalError::Record`] for an unreadable or
/// invalid ground-motion record.
pub fn build_signal(
    cfg: &SignalConfig,
    base_dir: &Path,
) -> Result<Box<dyn Excitation>, SignalError> {
    cfg.spec().build(base_dir).map_err(|e| match e {
        SignalError::Config(e) => SignalError::Config(e.within("signal")),
        other => other,
    })
}

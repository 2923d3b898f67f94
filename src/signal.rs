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
//! - [`Sine`] (`kind = "sine"`): `s(t) = A sin(2 pi f t + phase)`.
//! - [`Step`] (`kind = "step"`): `s(t) = A` for `t >= t_step`, else 0.
//! - [`RoadCsv`] (`kind = "road-csv"`): a measured profile from a CSV file with a header and the
//!   columns `t,d` (time in s) or `x,d` (distance in m, `t = x / speed`); linear interpolation,
//!   zero before the first sample, the last value held after the end. Front wheel `d1`, rear
//!   wheel `d2` delayed by `wheelbase / speed`.
//!
//! - [`RoadIso8608`] (`kind = "road-iso8608"`): a random road profile of ISO 8608 roughness
//!   class A-H (see its docs), seeded and deterministic; rear wheel delayed by
//!   `wheelbase / speed`.
//!
//! The form of the paper's chirp (sine, linear sweep, linear ramp) is not stated in the paper;
//! this is the natural reading (see `NOTES.md`).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite, non_negative, positive};

/// Delays of the paper's test: `d2` lags `d1` by 0.85 s (1.7 m wheelbase at 2 m/s).
pub const PAPER_DELAYS: [f64; 2] = [0.0, 0.85];

/// A multichannel excitation signal `d(t)`.
pub trait Excitation: Send + Sync {
    /// Number of channels (wheels).
    fn n_channels(&self) -> usize;

    /// Writes `d(t)` (m) into `out`.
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
}

fn column_suffix(column: &Option<(usize, String)>) -> String {
    match column {
        Some((i, name)) => format!(", column {i} (`{name}`)"),
        None => String::new(),
    }
}

/// Channel delays: explicit, or `[0, wheelbase / speed]`, or [`PAPER_DELAYS`] when neither is
/// given. Giving both forms is an error.
fn resolve_delays(
    delays: &Option<Vec<f64>>,
    wheelbase: Option<f64>,
    speed: Option<f64>,
) -> Result<Vec<f64>, ConfigError> {
    match (delays, wheelbase, speed) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => Err(ConfigError::new(
            "delays",
            "give either `delays` or `wheelbase` and `speed`, not both",
        )),
        (Some(d), None, None) => {
            if d.is_empty() {
                return Err(ConfigError::new("delays", "needs at least one channel"));
            }
            for (j, &v) in d.iter().enumerate() {
                non_negative(&format!("delays[{j}]"), v)?;
            }
            Ok(d.clone())
        }
        (None, Some(w), Some(s)) => {
            positive("wheelbase", w)?;
            positive("speed", s)?;
            Ok(vec![0.0, w / s])
        }
        (None, Some(_), None) => Err(ConfigError::new(
            "speed",
            "is required together with `wheelbase`",
        )),
        (None, None, Some(_)) => Err(ConfigError::new(
            "wheelbase",
            "is required together with `speed`",
        )),
        (None, None, None) => Ok(PAPER_DELAYS.to_vec()),
    }
}

fn eval_delayed(delays: &[f64], t: f64, out: &mut [f64], base: impl Fn(f64) -> f64) {
    assert_eq!(
        out.len(),
        delays.len(),
        "signal eval: out must have {} elements",
        delays.len()
    );
    for (o, &tau) in out.iter_mut().zip(delays) {
        let tl = t - tau;
        *o = if tl < 0.0 { 0.0 } else { base(tl) };
    }
}

/// Which excitation drives the test (`kind = "..."`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SignalConfig {
    /// Linear sine sweep with amplitude ramp (the paper's test).
    Chirp(ChirpConfig),
    /// Sinusoid.
    Sine(SineConfig),
    /// Step.
    Step(StepConfig),
    /// Road profile from a CSV file.
    RoadCsv(RoadCsvConfig),
    /// Random road profile after ISO 8608.
    RoadIso8608(RoadIso8608Config),
}

impl Default for SignalConfig {
    fn default() -> Self {
        Self::Chirp(ChirpConfig::default())
    }
}

impl SignalConfig {
    /// Checks every value; key paths are relative to the signal section (e.g. `f0_hz`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::Chirp(c) => c.validate(),
            Self::Sine(c) => c.validate(),
            Self::Step(c) => c.validate(),
            Self::RoadCsv(c) => c.validate(),
            Self::RoadIso8608(c) => c.validate(),
        }
    }
}

/// Builds the signal; a road file path is resolved relative to `base_dir` (the scenario
/// file's directory). Configuration errors name the key with the prefix `signal.`.
///
/// # Errors
/// [`SignalError::Config`] for invalid values, [`SignalError::Io`] / [`SignalError::Csv`]
/// for an unreadable or invalid road file.
pub fn build_signal(
    cfg: &SignalConfig,
    base_dir: &Path,
) -> Result<Box<dyn Excitation>, SignalError> {
    let prefix = |e: ConfigError| SignalError::Config(e.within("signal"));
    Ok(match cfg {
        SignalConfig::Chirp(c) => Box::new(Chirp::new(c).map_err(prefix)?),
        SignalConfig::Sine(c) => Box::new(Sine::new(c).map_err(prefix)?),
        SignalConfig::Step(c) => Box::new(Step::new(c).map_err(prefix)?),
        SignalConfig::RoadCsv(c) => {
            c.validate().map_err(prefix)?;
            Box::new(RoadCsv::from_file(&base_dir.join(&c.path), c)?)
        }
        SignalConfig::RoadIso8608(c) => Box::new(RoadIso8608::new(c).map_err(prefix)?),
    })
}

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
    /// Per-channel delays (s); absent = from `wheelbase`/`speed` or [`PAPER_DELAYS`].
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
    /// Per-channel delays (s); absent = from `wheelbase`/`speed` or [`PAPER_DELAYS`].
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
        resolve_delays(&self.delays, self.wheelbase, self.speed).map(|_| ())
    }
}

/// Sinusoid `A sin(2 pi f t + phase)` per channel after its delay.
#[derive(Debug, Clone, PartialEq)]
pub struct Sine {
    amplitude: f64,
    omega: f64,
    phase: f64,
    duration: f64,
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
            self.amplitude * (self.omega * tl + self.phase).sin()
        });
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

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
    /// Per-channel delays (s); absent = from `wheelbase`/`speed` or [`PAPER_DELAYS`].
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
        resolve_delays(&self.delays, self.wheelbase, self.speed).map(|_| ())
    }
}

/// Step `A` at `time + tau_j` on channel `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    amplitude: f64,
    time: f64,
    duration: f64,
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
            if tl >= self.time { self.amplitude } else { 0.0 }
        });
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

/// Configuration of [`RoadCsv`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadCsvConfig {
    /// CSV file, relative to the scenario file's directory.
    pub path: PathBuf,
    /// Wheelbase (m): the rear wheel lags by `wheelbase / speed`.
    #[serde(default = "default_wheelbase")]
    pub wheelbase: f64,
    /// Vehicle speed (m/s): converts distance to time and sets the rear delay.
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Test duration (s); absent = the last time in the file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
}

fn default_wheelbase() -> f64 {
    1.7
}

fn default_speed() -> f64 {
    2.0
}

impl RoadCsvConfig {
    /// Rejects invalid values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.path.as_os_str().is_empty() {
            return Err(ConfigError::new("path", "must name a CSV file"));
        }
        positive("wheelbase", self.wheelbase)?;
        positive("speed", self.speed)?;
        if let Some(d) = self.duration {
            positive("duration", d)?;
        }
        Ok(())
    }
}

/// A road profile sampled at increasing times, linearly interpolated.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadCsv {
    t: Vec<f64>,
    d: Vec<f64>,
    delays: [f64; 2],
    duration: f64,
}

impl RoadCsv {
    /// Reads the profile from `path` (already resolved) with the settings of `cfg`
    /// (`cfg.path` is not used).
    ///
    /// # Errors
    /// [`SignalError::Io`] if the file cannot be read, [`SignalError::Csv`] (file, line,
    /// column) for a bad header, a non-numeric or non-finite value, non-increasing time or
    /// distance, or fewer than 2 rows; [`SignalError::Config`] for invalid settings.
    pub fn from_file(path: &Path, cfg: &RoadCsvConfig) -> Result<Self, SignalError> {
        cfg.validate()?;
        let text = std::fs::read_to_string(path).map_err(|e| SignalError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_csv_text(&text, path, cfg)
    }

    /// Parses CSV text; `path` is only used in error messages.
    ///
    /// # Errors
    /// As [`Self::from_file`].
    pub fn from_csv_text(
        text: &str,
        path: &Path,
        cfg: &RoadCsvConfig,
    ) -> Result<Self, SignalError> {
        cfg.validate()?;
        let err = |line: u64, column: Option<(usize, &str)>, problem: String| SignalError::Csv {
            path: path.to_path_buf(),
            line,
            column: column.map(|(i, n)| (i, n.to_string())),
            problem,
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = rdr
            .headers()
            .map_err(|e| err(1, None, e.to_string()))?
            .clone();
        let names: Vec<&str> = header.iter().collect();
        let by_distance = match names.as_slice() {
            ["t", "d"] => false,
            ["x", "d"] => true,
            _ => {
                return Err(err(
                    1,
                    None,
                    format!("header must be `t,d` or `x,d`, got `{}`", names.join(",")),
                ));
            }
        };
        let first = names[0];
        let (mut t, mut d) = (Vec::new(), Vec::new());
        let mut last_line = 1;
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(last_line + 1, |p| p.line());
                err(line, None, e.to_string())
            })?;
            let line = rec.position().map_or(last_line + 1, |p| p.line());
            last_line = line;
            let mut vals = [0.0; 2];
            for (i, name) in [first, "d"].into_iter().enumerate() {
                let raw = &rec[i];
                let v: f64 = raw.parse().map_err(|_| {
                    err(
                        line,
                        Some((i + 1, name)),
                        format!("`{raw}` is not a number"),
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        line,
                        Some((i + 1, name)),
                        format!("value {v} is not finite"),
                    ));
                }
                vals[i] = v;
            }
            let time = if by_distance {
                vals[0] / cfg.speed
            } else {
                vals[0]
            };
            if let Some(&prev) = t.last()
                && time <= prev
            {
                let what = if by_distance { "distance" } else { "time" };
                return Err(err(
                    line,
                    Some((1, first)),
                    format!("{what} {} is not greater than the previous row's", vals[0]),
                ));
            }
            t.push(time);
            d.push(vals[1]);
        }
        if t.len() < 2 {
            return Err(err(
                last_line,
                None,
                format!("needs at least 2 data rows, found {}", t.len()),
            ));
        }
        let duration = cfg.duration.unwrap_or(t[t.len() - 1]);
        Ok(Self {
            t,
            d,
            delays: [0.0, cfg.wheelbase / cfg.speed],
            duration,
        })
    }

    /// Sample times of the front wheel profile (s).
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Channel delays `[0, wheelbase / speed]` (s).
    pub fn delays(&self) -> [f64; 2] {
        self.delays
    }

    /// Front profile at time `t` (m): zero before the first sample, held after the last.
    pub fn front(&self, t: f64) -> f64 {
        let n = self.t.len();
        if t < self.t[0] {
            return 0.0;
        }
        if t >= self.t[n - 1] {
            return self.d[n - 1];
        }
        // first index with t_i > t; 1 <= i <= n - 1 here
        let i = self.t.partition_point(|&ti| ti <= t);
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let (d0, d1) = (self.d[i - 1], self.d[i]);
        d0 + (d1 - d0) * (t - t0) / (t1 - t0)
    }
}

impl Excitation for RoadCsv {
    fn n_channels(&self) -> usize {
        2
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        assert_eq!(out.len(), 2, "signal eval: out must have 2 elements");
        for (o, &tau) in out.iter_mut().zip(&self.delays) {
            *o = self.front(t - tau);
        }
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

/// ISO 8608 roughness class, A (smoothest) to H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RoughnessClass {
    /// `Gd(n0) = 16e-6 m^3`.
    A,
    /// `64e-6 m^3`.
    B,
    /// `256e-6 m^3`.
    C,
    /// `1024e-6 m^3`.
    D,
    /// `4096e-6 m^3`.
    E,
    /// `16384e-6 m^3`.
    F,
    /// `65536e-6 m^3`.
    G,
    /// `262144e-6 m^3`.
    H,
}

impl RoughnessClass {
    /// Geometric-mean displacement PSD of the class at `n0 = 0.1 cycle/m`, m^3
    /// (`16e-6 * 4^index`, ISO 8608 Table 1).
    pub fn gd_n0(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }
}

/// ISO 8608 reference spatial frequency `n0 = 0.1` cycle/m.
pub const ISO8608_N0: f64 = 0.1;

/// Configuration of [`RoadIso8608`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoadIso8608Config {
    /// Roughness class `"A"`..`"H"`.
    pub class: RoughnessClass,
    /// Vehicle speed (m/s).
    pub speed: f64,
    /// Wheelbase (m): the rear wheel lags by `wheelbase / speed`.
    pub wheelbase: f64,
    /// Test duration (s).
    pub duration: f64,
    /// Seed of the random phases.
    pub seed: u64,
    /// Lower band edge (cycle/m).
    pub n_min: f64,
    /// Upper band edge (cycle/m).
    pub n_max: f64,
    /// Number of cosines.
    pub components: usize,
    /// Linear fade-in of the profile over the first `ramp_time` s of each wheel (0 = none).
    pub ramp_time: f64,
}

impl Default for RoadIso8608Config {
    fn default() -> Self {
        Self {
            class: RoughnessClass::B,
            speed: 2.0,
            wheelbase: 1.7,
            duration: 30.0,
            seed: 1,
            n_min: 0.011,
            n_max: 2.83,
            components: 512,
            ramp_time: 2.0,
        }
    }
}

impl RoadIso8608Config {
    /// Rejects invalid values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("speed", self.speed)?;
        positive("wheelbase", self.wheelbase)?;
        positive("duration", self.duration)?;
        positive("n_min", self.n_min)?;
        positive("n_max", self.n_max)?;
        if self.n_max <= self.n_min {
            return Err(ConfigError::new(
                "n_max",
                format!("must exceed n_min = {}, got {}", self.n_min, self.n_max),
            ));
        }
        if self.components == 0 {
            return Err(ConfigError::new("components", "must be >= 1, got 0"));
        }
        non_negative("ramp_time", self.ramp_time)
    }
}

/// Random road profile after ISO 8608: displacement PSD (one-sided, in spatial frequency
/// `n`, cycle/m) `Gd(n) = Gd(n0) (n / n0)^-2`, `n0 = 0.1 cycle/m`, `Gd(n0)` the class value
/// ([`RoughnessClass::gd_n0`]), on the band `[n_min, n_max]` (default 0.011-2.83 cycle/m,
/// i.e. wavelengths 0.35-91 m).
///
/// Synthesis as a sum of `K = components` cosines at the band's midpoint frequencies
/// `n_k = n_min + (k + 1/2) dn`, `dn = (n_max - n_min) / K`:
/// `h(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k x + phi_k)`, phases `phi_k` uniform on
/// `[0, 2 pi)` from a ChaCha12 generator (`StdRng`) seeded with `seed` (deterministic). Its
/// variance is `sum_k Gd(n_k) dn ≈ ∫ Gd dn`; the profile repeats after `1 / dn` m (182 m with
/// the defaults). At speed `v`, `s(t) = r(t) h(v t)` with the fade-in `r(t) = min(t / T_r, 1)`;
/// front `d1(t) = s(t)`, rear `d2(t) = s(t - wheelbase / v)`, both zero before their start.
#[derive(Debug, Clone, PartialEq)]
pub struct RoadIso8608 {
    /// `2 pi n_k v` (rad/s).
    omega: Vec<f64>,
    amp: Vec<f64>,
    phase: Vec<f64>,
    ramp_time: f64,
    duration: f64,
    delays: [f64; 2],
}

impl RoadIso8608 {
    /// Builds the profile.
    ///
    /// # Errors
    /// An invalid value (named).
    pub fn new(cfg: &RoadIso8608Config) -> Result<Self, ConfigError> {
        use rand::SeedableRng;
        use rand::distr::{Distribution, StandardUniform};
        cfg.validate()?;
        let mut rng = rand::rngs::StdRng::seed_from_u64(cfg.seed);
        let k = cfg.components;
        let dn = (cfg.n_max - cfg.n_min) / k as f64;
        let gd0 = cfg.class.gd_n0();
        let mut omega = Vec::with_capacity(k);
        let mut amp = Vec::with_capacity(k);
        let mut phase = Vec::with_capacity(k);
        for i in 0..k {
            let n = cfg.n_min + (i as f64 + 0.5) * dn;
            let gd = gd0 * (n / ISO8608_N0).powi(-2);
            omega.push(2.0 * PI * n * cfg.speed);
            amp.push((2.0 * gd * dn).sqrt());
            let u: f64 = StandardUniform.sample(&mut rng);
            phase.push(2.0 * PI * u);
        }
        Ok(Self {
            omega,
            amp,
            phase,
            ramp_time: cfg.ramp_time,
            duration: cfg.duration,
            delays: [0.0, cfg.wheelbase / cfg.speed],
        })
    }

    /// Channel delays `[0, wheelbase / speed]` (s).
    pub fn delays(&self) -> [f64; 2] {
        self.delays
    }

    /// The profile `h(v t)` without fade-in (m), any `t`.
    pub fn profile(&self, t: f64) -> f64 {
        self.omega
            .iter()
            .zip(&self.amp)
            .zip(&self.phase)
            .map(|((w, a), p)| a * (w * t + p).cos())
            .sum()
    }

    /// Variance of the synthesized profile, `sum_k A_k^2 / 2` (m^2).
    pub fn variance(&self) -> f64 {
        self.amp.iter().map(|a| 0.5 * a * a).sum()
    }

    /// The undelayed, faded-in signal `s(t)` (m); zero for `t < 0`.
    pub fn base(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let r = if self.ramp_time > 0.0 {
            (t / self.ramp_time).min(1.0)
        } else {
            1.0
        };
        r * self.profile(t)
    }
}

impl Excitation for RoadIso8608 {
    fn n_channels(&self) -> usize {
        2
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        eval_delayed(&self.delays, t, out, |tl| self.base(tl));
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

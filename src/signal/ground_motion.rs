//! A ground-motion record (`kind = "ground-motion"`): the ground acceleration `a_g(t)`
//! (m/s²) from a CSV file with the header `t,ag` (time in s, acceleration in m/s²), as the
//! vRTHS benchmark's El Centro record `data/vrths/el-centro-1940-ns.csv`.
//!
//! `a_g(t) = scale · (a_i + (a_{i+1} - a_i) (t - t_i) / (t_{i+1} - t_i))` for
//! `t_i <= t <= t_{i+1}` (linear interpolation), 0 before the first sample time and after
//! the last; the signal lasts until the last sample time. Every channel carries the same
//! record (`channels`, default 1: one horizontal excitation of the whole structure).
//! `scale` sets the intensity (the benchmark runs El Centro at `scale = 0.4`); a negative
//! scale reverses the polarity.
//!
//! A record is refused, naming `signal.path`, the file and the line, unless: the header is
//! exactly `t,ag`; every field is a finite number; the first time is `>= 0`; the times
//! increase strictly; there are at least 2 rows.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, finite};

use super::kinds::{absolute, sig};
use super::{Excitation, SignalError};
use super::{ExcitationQuantity, SignalSpec};
use crate::config::slot::{SlotResult, scalar};

/// The key the errors of a record name.
const PATH_KEY: &str = "signal.path";

/// Configuration of [`GroundMotion`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundMotionConfig {
    /// CSV file `t,ag` (s, m/s²), relative to the scenario file's directory.
    pub path: PathBuf,
    /// Intensity factor on the record (finite, non-zero; default 1).
    #[serde(default = "default_scale")]
    pub scale: f64,
    /// Number of channels, each the same record (>= 1; default 1).
    #[serde(default = "default_channels")]
    pub channels: usize,
}

fn default_scale() -> f64 {
    1.0
}

fn default_channels() -> usize {
    1
}

impl GroundMotionConfig {
    /// Rejects invalid values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.path.as_os_str().is_empty() {
            return Err(ConfigError::new("path", "must name a CSV file"));
        }
        finite("scale", self.scale)?;
        if self.scale == 0.0 {
            return Err(ConfigError::new("scale", "must not be 0"));
        }
        if self.channels == 0 {
            return Err(ConfigError::new("channels", "must be >= 1, got 0"));
        }
        Ok(())
    }
}

/// A ground-acceleration record, linearly interpolated and scaled.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMotion {
    t: Vec<f64>,
    ag: Vec<f64>,
    scale: f64,
    channels: usize,
}

impl GroundMotion {
    /// Reads the record from `path` (already resolved) with the settings of `cfg`
    /// (`cfg.path` is not used).
    ///
    /// # Errors
    /// [`SignalError::Config`] for invalid settings; [`SignalError::Record`] (naming
    /// `signal.path`, the file and, for its content, the line) if the file cannot be read
    /// or is not a valid record (see the module documentation).
    pub fn from_file(path: &Path, cfg: &GroundMotionConfig) -> Result<Self, SignalError> {
        cfg.validate()?;
        let text = std::fs::read_to_string(path).map_err(|e| SignalError::Record {
            key: PATH_KEY,
            path: path.to_path_buf(),
            line: None,
            problem: format!("cannot read: {e}"),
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
        cfg: &GroundMotionConfig,
    ) -> Result<Self, SignalError> {
        cfg.validate()?;
        let err = |line: u64, problem: String| SignalError::Record {
            key: PATH_KEY,
            path: path.to_path_buf(),
            line: Some(line),
            problem,
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = rdr.headers().map_err(|e| err(1, e.to_string()))?.clone();
        let names: Vec<&str> = header.iter().collect();
        if names != ["t", "ag"] {
            return Err(err(
                1,
                format!("header must be `t,ag`, got `{}`", names.join(",")),
            ));
        }
        let (mut t, mut ag) = (Vec::new(), Vec::new());
        let mut last_line = 1;
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(last_line + 1, |p| p.line());
                err(line, e.to_string())
            })?;
            let line = rec.position().map_or(last_line + 1, |p| p.line());
            last_line = line;
            let mut vals = [0.0; 2];
            for (i, name) in ["t", "ag"].into_iter().enumerate() {
                let raw = &rec[i];
                let v: f64 = raw.parse().map_err(|_| {
                    err(
                        line,
                        format!("column {} (`{name}`): `{raw}` is not a number", i + 1),
                    )
                })?;
                if !v.is_finite() {
                    return Err(err(
                        line,
                        format!("column {} (`{name}`): value {v} is not finite", i + 1),
                    ));
                }
                vals[i] = v;
            }
            let [time, a] = vals;
            match t.last() {
                None if time < 0.0 => {
                    return Err(err(line, format!("the first time {time} is negative")));
                }
                Some(&prev) if time <= prev => {
                    return Err(err(
                        line,
                        format!("time {time} is not greater than the previous row's {prev}"),
                    ));
                }
                _ => {}
            }
            t.push(time);
            ag.push(a);
        }
        if t.len() < 2 {
            return Err(err(
                last_line,
                format!("needs at least 2 data rows, found {}", t.len()),
            ));
        }
        Ok(Self {
            t,
            ag,
            scale: cfg.scale,
            channels: cfg.channels,
        })
    }

    /// Sample times of the record (s).
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Accelerations of the record as read, unscaled (m/s²).
    pub fn record(&self) -> &[f64] {
        &self.ag
    }

    /// The intensity factor.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Peak ground acceleration of the scaled record, `|scale| max_i |a_i|` (m/s²).
    pub fn pga(&self) -> f64 {
        self.scale.abs() * self.ag.iter().fold(0.0_f64, |m, a| m.max(a.abs()))
    }

    /// The scaled ground acceleration at `t` (m/s²): interpolated, 0 outside the record.
    pub fn accel(&self, t: f64) -> f64 {
        let n = self.t.len();
        if !(t >= self.t[0] && t <= self.t[n - 1]) {
            return 0.0;
        }
        // first index with t_i > t, in 1..=n (n: t is the last time)
        let i = self.t.partition_point(|&ti| ti <= t);
        if i == n {
            return self.scale * self.ag[n - 1];
        }
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let (a0, a1) = (self.ag[i - 1], self.ag[i]);
        self.scale * (a0 + (a1 - a0) * (t - t0) / (t1 - t0))
    }
}

impl Excitation for GroundMotion {
    fn n_channels(&self) -> usize {
        self.channels
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.channels,
            "signal eval: out must have {} elements",
            self.channels
        );
        out.fill(self.accel(t));
    }

    fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }
}

impl SignalSpec for GroundMotionConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        GroundMotionConfig::validate(self)
    }
    fn channel_delays(&self) -> Result<Vec<f64>, ConfigError> {
        Ok(vec![0.0; self.channels])
    }
    fn n_channels(&self) -> Result<usize, ConfigError> {
        Ok(self.channels)
    }
    fn delay_key(&self) -> &'static str {
        "channels"
    }
    fn duration(&self) -> Option<f64> {
        None
    }
    fn summary(&self, _delays: &str) -> String {
        format!(
            "ground-motion record {} x {}, {} channel{}",
            self.path.display(),
            sig(self.scale),
            self.channels,
            if self.channels == 1 { "" } else { "s" }
        )
    }
    fn build(&self, base_dir: &Path) -> Result<Box<dyn Excitation>, SignalError> {
        GroundMotionConfig::validate(self)?;
        Ok(Box::new(GroundMotion::from_file(
            &base_dir.join(&self.path),
            self,
        )?))
    }
    fn quantity(&self) -> ExcitationQuantity {
        ExcitationQuantity::Acceleration
    }
    fn amplitude_key(&self) -> &'static str {
        "signal.scale"
    }
    fn resolve(&mut self, base_dir: &Path) {
        self.path = absolute(base_dir, &self.path);
    }
    fn input_file(&self) -> Option<(&'static str, &Path)> {
        Some(("signal.path", &self.path))
    }
    fn sweep_paths(&self) -> &'static [&'static str] {
        &["signal.scale"]
    }
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>> {
        match field {
            "scale" => Some(scalar(&mut self.scale, index, path)),
            _ => None,
        }
    }
}

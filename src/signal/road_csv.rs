//! A measured road profile from a CSV file (`kind = "road-csv"`), linearly interpolated, zero
//! before the first sample, the last value held after the end.
//!
//! File format: a header line, then one row per sample, comma separated, numbers in SI units
//! (m, s), time (or distance) strictly increasing, at least 2 rows:
//! - `t,d`: time (s) and the road displacement under the front wheel (m); the rear wheel
//!   sees the same profile `wheelbase / speed` later;
//! - `x,d`: distance travelled (m, `t = x / speed`) and the displacement;
//! - `t,d1,d2` or `x,d1,d2`: separate front (`d1`) and rear (`d2`) profiles, each wheel's own,
//!   no delay added (`wheelbase` is then not used).
//!
//! Whitespace around fields is ignored; a NaN, an infinite or a non-numeric field is an error
//! naming the line and the column.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, positive};

use super::SignalSpec;
use super::kinds::{absolute, sig};
use super::{Excitation, SignalError};
use crate::config::slot::{SlotResult, opt_scalar, scalar};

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
    /// The rear profile of a file with the columns `d1,d2`.
    d_rear: Option<Vec<f64>>,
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
        let (by_distance, value_names): (bool, &[&str]) = match names.as_slice() {
            ["t", "d"] => (false, &["d"]),
            ["x", "d"] => (true, &["d"]),
            ["t", "d1", "d2"] => (false, &["d1", "d2"]),
            ["x", "d1", "d2"] => (true, &["d1", "d2"]),
            _ => {
                return Err(err(
                    1,
                    None,
                    format!(
                        "header must be `t,d`, `x,d`, `t,d1,d2` or `x,d1,d2`, got `{}`",
                        names.join(",")
                    ),
                ));
            }
        };
        let first = names[0];
        let two = value_names.len() == 2;
        let (mut t, mut d, mut d2) = (Vec::new(), Vec::new(), Vec::new());
        let mut last_line = 1;
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(last_line + 1, |p| p.line());
                err(line, None, e.to_string())
            })?;
            let line = rec.position().map_or(last_line + 1, |p| p.line());
            last_line = line;
            let mut vals = [0.0; 3];
            for (i, name) in std::iter::once(first)
                .chain(value_names.iter().copied())
                .enumerate()
            {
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
            if two {
                d2.push(vals[2]);
            }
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
            delays: if two {
                [0.0, 0.0]
            } else {
                [0.0, cfg.wheelbase / cfg.speed]
            },
            d_rear: two.then_some(d2),
            duration,
        })
    }

    /// Sample times of the front wheel profile (s).
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Channel delays (s): `[0, wheelbase / speed]`, or `[0, 0]` for separate columns.
    pub fn delays(&self) -> [f64; 2] {
        self.delays
    }

    /// Front profile at time `t` (m): zero before the first sample, held after the last.
    pub fn front(&self, t: f64) -> f64 {
        interpolate(&self.t, &self.d, t)
    }

    /// Rear profile at time `t` (m) of a file with separate columns (`d2`), else `None`.
    pub fn rear(&self, t: f64) -> Option<f64> {
        self.d_rear.as_ref().map(|d| interpolate(&self.t, d, t))
    }
}

/// `d` at `t`, linear between samples, zero before the first, held after the last.
fn interpolate(ts: &[f64], d: &[f64], t: f64) -> f64 {
    let n = ts.len();
    if t < ts[0] {
        return 0.0;
    }
    if t >= ts[n - 1] {
        return d[n - 1];
    }
    // first index with t_i > t; 1 <= i <= n - 1 here
    let i = ts.partition_point(|&ti| ti <= t);
    let (t0, t1) = (ts[i - 1], ts[i]);
    let (d0, d1) = (d[i - 1], d[i]);
    d0 + (d1 - d0) * (t - t0) / (t1 - t0)
}

impl Excitation for RoadCsv {
    fn n_channels(&self) -> usize {
        2
    }

    fn eval(&self, t: f64, out: &mut [f64]) {
        assert_eq!(out.len(), 2, "signal eval: out must have 2 elements");
        match &self.d_rear {
            None => {
                for (o, &tau) in out.iter_mut().zip(&self.delays) {
                    *o = self.front(t - tau);
                }
            }
            Some(rear) => {
                out[0] = self.front(t);
                out[1] = interpolate(&self.t, rear, t);
            }
        }
    }

    fn duration(&self) -> f64 {
        self.duration
    }
}

impl SignalSpec for RoadCsvConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        RoadCsvConfig::validate(self)
    }
    fn channel_delays(&self) -> Result<Vec<f64>, ConfigError> {
        Ok(vec![0.0, self.wheelbase / self.speed])
    }
    fn delay_key(&self) -> &'static str {
        "wheelbase"
    }
    fn duration(&self) -> Option<f64> {
        self.duration
    }
    fn summary(&self, delays: &str) -> String {
        format!(
            "measured road profile {} at {} m/s{}{delays}",
            self.path.display(),
            sig(self.speed),
            self.duration
                .map_or(String::new(), |d| format!(", {} s", sig(d)))
        )
    }
    fn build(&self, base_dir: &Path) -> Result<Box<dyn Excitation>, SignalError> {
        RoadCsvConfig::validate(self)?;
        Ok(Box::new(RoadCsv::from_file(
            &base_dir.join(&self.path),
            self,
        )?))
    }
    fn amplitude_key(&self) -> &'static str {
        "signal.path"
    }
    fn resolve(&mut self, base_dir: &Path) {
        self.path = absolute(base_dir, &self.path);
    }
    fn input_file(&self) -> Option<(&'static str, &Path)> {
        Some(("signal.path", &self.path))
    }
    fn sweep_paths(&self) -> &'static [&'static str] {
        &["signal.wheelbase", "signal.speed", "signal.duration"]
    }
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>> {
        match field {
            "wheelbase" => Some(scalar(&mut self.wheelbase, index, path)),
            "speed" => Some(scalar(&mut self.speed, index, path)),
            "duration" => Some(opt_scalar(&mut self.duration, index, path)),
            _ => None,
        }
    }
}

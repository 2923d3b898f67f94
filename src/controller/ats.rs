//! The adaptive time series compensator (`ats`; Chae, Kazemibidokhti, Ricles, *Adaptive time
//! series compensator for delay compensation of servo-hydraulic actuator systems for real-time
//! hybrid simulation*, Earthquake Engineering & Structural Dynamics 42 (2013) 1697-1715), the
//! field's adaptive baseline: an inverse model of the transfer system whose coefficients are
//! identified online, implemented from its published description; a row of a run, not a DSS
//! controller.
//!
//! Per channel and sample `k` (units: m, s; `ts` the sample period):
//! - **command**: `u_c[k] = a0 x_t[k] + a1 ẋ_t[k] + a2 ẍ_t[k]` of the target `x_t` (the
//!   numerical substructure's interface displacement `y_n1`) and its velocity and acceleration
//!   (from the numerical substructure's state and its inputs at `t_k`: the state the RTHS
//!   integrator has); `a1` acts as a time lead (`a1 ≈ τ` for a pure delay `τ`, `a2 ≈ τ²/2` the
//!   next Taylor term), `a0` as an inverse gain;
//! - **identification**: the measured displacement `x_m` and the command `u_c` go through the
//!   same low-pass `H` (a digital Butterworth, [`Sos::butterworth_lowpass`]; default 6th order
//!   at 20 Hz), `x_f = H[x_m]`, `u_f = H[u_c]`, so that the filter's lag cancels between the
//!   two sides. The derivatives of `x_f` are central differences one sample back,
//!   `ẋ_f[k-1] = (x_f[k] - x_f[k-2]) / (2 ts)`, `ẍ_f[k-1] = (x_f[k] - 2 x_f[k-1] + x_f[k-2]) / ts²`
//!   (second-order accurate, aligned with `x_f[k-1]` and `u_f[k-1]`). Every `D`-th aligned
//!   point `φ = [x_f, ẋ_f, ẍ_f]`, `u_f` enters a moving window of `P` points (default `P = 64`
//!   over `window = 1` s: `D = round(window / (P ts))`, 64 samples at 4096 Hz). Each time a
//!   point enters a full window and adaptation has started, least squares over the window,
//!   `(XᵀX) â = Xᵀ u`, `X` the `P x 3` matrix of the points `φ`, gives `â` (solved by Cholesky
//!   after scaling `XᵀX` to a unit diagonal; a window whose scaled `XᵀX` has a pivot below
//!   `1e-12`, i.e. regressors that are numerically collinear, leaves the coefficients as they
//!   are and counts as skipped);
//! - **limits**: each update moves `a_i` towards `â_i` by at most `max_change_i` (default
//!   `0.2`, `5 ms`, `1e-4 s²`), then clamps it to `[lower_i, upper_i]` (default
//!   `a0 ∈ [0.7, 1.3]`, `a1 ∈ [0, 0.08] s`, `a2 ∈ [0, 3.2e-3] s²`);
//! - **start**: adaptation starts (and stays on) once `|x_f|` exceeds `start_threshold`
//!   (default 0.25 mm); before, the initial coefficients (default `a0 = 1`, `a1 = 5 ms`,
//!   `a2 = a1²/2`) act, and the window fills all along.
//!
//! Converters as the benchmark's (the A/D-D/A block of [`ConverterConfig`]): an A/D on the
//! measured displacement as the controller reads it, a D/A on the command, `u[k] = Q(u_c[k])`;
//! the identification sees `Q(x_m)` and `Q(u_c)`. The target is computed, not converted.
//!
//! Simulation only: the simulated rig gives the target's state to the kind's loop
//! (`crate::sim`); the kind is not a [`DssController`](super::DssController), so it is not
//! exported and not in the C API. Built and validated once ([`Ats::new`]); [`Ats::step`] does
//! not allocate, and the same inputs give bit-identical outputs.

use serde::{Deserialize, Serialize};

use super::pi_lead::converters_serde;
use super::{ControllerError, ConverterConfig, Fault, StepStatus};
use crate::config::{ConfigError, finite, non_negative, positive};
use crate::lti::{Sos, SosState};

/// The smallest Cholesky pivot (squared) of the scaled `XᵀX` an update accepts.
const MIN_PIVOT: f64 = 1e-12;

/// Configuration of [`Ats`] (`[ats]`); the defaults are the published values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtsConfig {
    /// Length of the identification window (s, > 0; default 1).
    #[serde(default = "default_window")]
    pub window: f64,
    /// Points in the window (>= 3: three unknowns; default 64).
    #[serde(default = "default_window_points")]
    pub window_points: usize,
    /// Order of the Butterworth low-pass on `x_m` and `u_c` (1..=20; default 6).
    #[serde(default = "default_filter_order")]
    pub filter_order: usize,
    /// Its cutoff (Hz, > 0, below the Nyquist frequency; default 20).
    #[serde(default = "default_filter_cutoff")]
    pub filter_cutoff: f64,
    /// `|x_f|` (m) above which adaptation starts (>= 0; default 2.5e-4).
    #[serde(default = "default_start_threshold")]
    pub start_threshold: f64,
    /// Initial `[a0, a1, a2]` (1, s, s²; default `[1, 5e-3, 1.25e-5]`, `a2 = a1²/2`).
    #[serde(default = "default_initial")]
    pub initial: [f64; 3],
    /// Largest change of `[a0, a1, a2]` per update (>= 0; default `[0.2, 5e-3, 1e-4]`).
    #[serde(default = "default_max_change")]
    pub max_change: [f64; 3],
    /// Lower bounds of `[a0, a1, a2]` (default `[0.7, 0, 0]`).
    #[serde(default = "default_lower")]
    pub lower: [f64; 3],
    /// Upper bounds of `[a0, a1, a2]` (default `[1.3, 0.08, 3.2e-3]`).
    #[serde(default = "default_upper")]
    pub upper: [f64; 3],
    /// The converters (A/D on `x_m`, D/A on the command), or `converters = false` for none
    /// (default: on, the benchmark's span and quantum).
    #[serde(default = "default_converters", with = "converters_serde")]
    pub converters: Option<ConverterConfig>,
}

fn default_window() -> f64 {
    1.0
}
fn default_window_points() -> usize {
    64
}
fn default_filter_order() -> usize {
    6
}
fn default_filter_cutoff() -> f64 {
    20.0
}
fn default_start_threshold() -> f64 {
    2.5e-4
}
fn default_initial() -> [f64; 3] {
    [1.0, 5e-3, 0.5 * 5e-3 * 5e-3]
}
fn default_max_change() -> [f64; 3] {
    [0.2, 5e-3, 1e-4]
}
fn default_lower() -> [f64; 3] {
    [0.7, 0.0, 0.0]
}
fn default_upper() -> [f64; 3] {
    [1.3, 0.08, 3.2e-3]
}
fn default_converters() -> Option<ConverterConfig> {
    Some(ConverterConfig::default())
}

impl Default for AtsConfig {
    fn default() -> Self {
        Self {
            window: default_window(),
            window_points: default_window_points(),
            filter_order: default_filter_order(),
            filter_cutoff: default_filter_cutoff(),
            start_threshold: default_start_threshold(),
            initial: default_initial(),
            max_change: default_max_change(),
            lower: default_lower(),
            upper: default_upper(),
            converters: default_converters(),
        }
    }
}

impl AtsConfig {
    /// Whether every value is the default (the section is then left out of a scenario's
    /// serialized form, which keeps the hashes of scenarios without it).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Rejects invalid values, naming the key (`ats.window`, `ats.lower[1]`, ...).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let within = |e: ConfigError| e.within("ats");
        positive("window", self.window).map_err(within)?;
        if self.window_points < 3 {
            return Err(within(ConfigError::new(
                "window_points",
                format!(
                    "must be >= 3 (three coefficients), got {}",
                    self.window_points
                ),
            )));
        }
        if !(1..=20).contains(&self.filter_order) {
            return Err(within(ConfigError::new(
                "filter_order",
                format!("must be in 1..=20, got {}", self.filter_order),
            )));
        }
        positive("filter_cutoff", self.filter_cutoff).map_err(within)?;
        non_negative("start_threshold", self.start_threshold).map_err(within)?;
        for i in 0..3 {
            let key = |name: &str| format!("{name}[{i}]");
            finite(&key("initial"), self.initial[i]).map_err(within)?;
            non_negative(&key("max_change"), self.max_change[i]).map_err(within)?;
            finite(&key("lower"), self.lower[i]).map_err(within)?;
            finite(&key("upper"), self.upper[i]).map_err(within)?;
            if self.lower[i] > self.upper[i] {
                return Err(within(ConfigError::new(
                    key("lower"),
                    format!(
                        "must be <= upper[{i}] = {}, got {}",
                        self.upper[i], self.lower[i]
                    ),
                )));
            }
            if !(self.lower[i]..=self.upper[i]).contains(&self.initial[i]) {
                return Err(within(ConfigError::new(
                    key("initial"),
                    format!(
                        "must be in [lower[{i}], upper[{i}]] = [{}, {}], got {}",
                        self.lower[i], self.upper[i], self.initial[i]
                    ),
                )));
            }
        }
        if let Some(c) = &self.converters {
            c.validate()
                .map_err(|e| e.within("converters").within("ats"))?;
        }
        Ok(())
    }

    /// Samples between two window points at the sample period `ts`,
    /// `round(window / (window_points ts))`.
    ///
    /// # Errors
    /// [`ConfigError`] on `ats.window_points` when the spacing is below one sample.
    pub fn decimation(&self, ts: f64) -> Result<usize, ConfigError> {
        let d = (self.window / (self.window_points as f64 * ts)).round();
        if d.is_nan() || d < 1.0 {
            return Err(ConfigError::new(
                "ats.window_points",
                format!(
                    "window / window_points = {} s is below half a sample ({ts} s)",
                    self.window / self.window_points as f64
                ),
            ));
        }
        Ok(d as usize)
    }
}

/// The target of one sample, per channel: displacement, velocity and acceleration (m, m/s,
/// m/s²).
#[derive(Debug, Clone, Copy)]
pub struct TargetState<'a> {
    /// `x_t[k]`.
    pub x: &'a [f64],
    /// `ẋ_t[k]`.
    pub v: &'a [f64],
    /// `ẍ_t[k]`.
    pub a: &'a [f64],
}

/// One channel's state.
#[derive(Debug, Clone)]
struct Channel {
    /// Filter states of `x_m` and `u_c`.
    fx: SosState,
    fu: SosState,
    /// `x_f[k-1]`, `x_f[k-2]`, `u_f[k-1]`, and how many filtered samples there are (up to 2).
    xf1: f64,
    xf2: f64,
    uf1: f64,
    seen: u8,
    /// The window: `[x_f, ẋ_f, ẍ_f, u_f]` per point, a ring of `P` entries.
    ring: Vec<[f64; 4]>,
    head: usize,
    len: usize,
    /// Aligned samples since the last window point (a point is taken at 0).
    phase: usize,
    coef: [f64; 3],
    active: bool,
    updates: u64,
    skipped: u64,
    /// The last command, and the one of this step before it is committed.
    u: f64,
    pending: f64,
}

/// The adaptive time series compensator on `n` channels (module docs).
#[derive(Debug, Clone)]
pub struct Ats {
    ts: f64,
    cfg: AtsConfig,
    filter: Sos,
    decimation: usize,
    channels: Vec<Channel>,
    steps: u64,
}

impl Ats {
    /// The compensator of `cfg` on `n_channels` channels at the sample period `ts` (s).
    ///
    /// # Errors
    /// [`ControllerError::Config`] naming the key (`ats.window`, ...; `sample_time` for
    /// `ts`; `ats.filter_cutoff` at or above the Nyquist frequency),
    /// [`ControllerError::Parts`] for zero channels.
    pub fn new(cfg: &AtsConfig, n_channels: usize, ts: f64) -> Result<Self, ControllerError> {
        cfg.validate()?;
        positive("sample_time", ts)?;
        if n_channels == 0 {
            return Err(ControllerError::Parts {
                kind: "ats",
                problem: "needs at least one channel".into(),
            });
        }
        let filter = Sos::butterworth_lowpass(cfg.filter_order, cfg.filter_cutoff, ts)
            .map_err(|e| ConfigError::new("ats.filter_cutoff", e.to_string()))?;
        let decimation = cfg.decimation(ts)?;
        let channel = Channel {
            fx: filter.state(),
            fu: filter.state(),
            xf1: 0.0,
            xf2: 0.0,
            uf1: 0.0,
            seen: 0,
            ring: vec![[0.0; 4]; cfg.window_points],
            head: 0,
            len: 0,
            phase: 0,
            coef: cfg.initial,
            active: false,
            updates: 0,
            skipped: 0,
            u: 0.0,
            pending: 0.0,
        };
        Ok(Self {
            ts,
            cfg: *cfg,
            filter,
            decimation,
            channels: vec![channel; n_channels],
            steps: 0,
        })
    }

    /// One sample of every channel: from the target's state and the measured displacement
    /// `x_m[k]` (m), writes the command `u[k]` (m) and advances to `k + 1` (filters, window,
    /// identification).
    ///
    /// A slice of the wrong length: [`StepStatus::LengthMismatch`], nothing done. A
    /// non-finite input: [`StepStatus::NonFiniteInput`] (`"target"`, `"target velocity"`,
    /// `"target acceleration"` or `"measured"`), nothing advanced, `u` holds the last command
    /// (zero before the first step). A non-finite command (overflow; impossible with
    /// converters): [`StepStatus::Diverged`] with [`Fault::NonFiniteControl`], the same hold.
    pub fn step(&mut self, target: TargetState<'_>, measured: &[f64], u: &mut [f64]) -> StepStatus {
        let n = self.channels.len();
        for (what, got) in [
            ("target", target.x.len()),
            ("target velocity", target.v.len()),
            ("target acceleration", target.a.len()),
            ("measured", measured.len()),
            ("u", u.len()),
        ] {
            if got != n {
                return StepStatus::LengthMismatch {
                    what,
                    expected: n,
                    got,
                };
            }
        }
        for (signal, values) in [
            ("target", target.x),
            ("target velocity", target.v),
            ("target acceleration", target.a),
            ("measured", measured),
        ] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                self.hold(u);
                return StepStatus::NonFiniteInput { signal, index };
            }
        }
        let conv = self.cfg.converters;
        let mut finite = true;
        for (i, ch) in self.channels.iter_mut().enumerate() {
            let c = ch.coef;
            let uc = c[0] * target.x[i] + c[1] * target.v[i] + c[2] * target.a[i];
            ch.pending = quantize(&conv, uc);
            finite &= ch.pending.is_finite();
        }
        if !finite {
            self.hold(u);
            return StepStatus::Diverged {
                fault: Fault::NonFiniteControl,
            };
        }
        for (ch, (uk, &xm)) in self.channels.iter_mut().zip(u.iter_mut().zip(measured)) {
            *uk = ch.pending;
            ch.u = ch.pending;
            let xm = quantize(&conv, xm);
            advance(
                ch,
                &self.filter,
                &self.cfg,
                self.decimation,
                self.ts,
                xm,
                ch.pending,
            );
        }
        self.steps += 1;
        StepStatus::Ok
    }

    fn hold(&self, u: &mut [f64]) {
        for (uk, ch) in u.iter_mut().zip(&self.channels) {
            *uk = ch.u;
        }
    }

    /// Back to the state after construction (filters, window, coefficients, last command).
    pub fn reset(&mut self) {
        for ch in &mut self.channels {
            ch.fx.reset();
            ch.fu.reset();
            (ch.xf1, ch.xf2, ch.uf1, ch.seen) = (0.0, 0.0, 0.0, 0);
            ch.ring.fill([0.0; 4]);
            (ch.head, ch.len, ch.phase) = (0, 0, 0);
            ch.coef = self.cfg.initial;
            ch.active = false;
            (ch.updates, ch.skipped) = (0, 0);
            (ch.u, ch.pending) = (0.0, 0.0);
        }
        self.steps = 0;
    }

    /// The coefficients `[a0, a1, a2]` of channel `i` now (panics for `i >= n_channels`).
    pub fn coefficients(&self, i: usize) -> [f64; 3] {
        self.channels[i].coef
    }

    /// Whether channel `i` adapts (its filtered displacement has exceeded the threshold).
    pub fn adapting(&self, i: usize) -> bool {
        self.channels[i].active
    }

    /// Updates of channel `i` that solved the window, and those skipped (collinear window).
    pub fn updates(&self, i: usize) -> (u64, u64) {
        (self.channels[i].updates, self.channels[i].skipped)
    }

    /// Samples between two window points.
    pub fn decimation(&self) -> usize {
        self.decimation
    }

    /// The low-pass on `x_m` and `u_c`.
    pub fn filter(&self) -> &Sos {
        &self.filter
    }

    /// The configuration.
    pub fn config(&self) -> &AtsConfig {
        &self.cfg
    }

    /// Sample period (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Number of channels.
    pub fn n_channels(&self) -> usize {
        self.channels.len()
    }

    /// Committed steps since construction or [`reset`](Self::reset).
    pub fn steps(&self) -> u64 {
        self.steps
    }
}

/// Filters, the window and the identification of one channel for the sample with the
/// (converted) measurement `xm` and command `uc`.
fn advance(
    ch: &mut Channel,
    filter: &Sos,
    cfg: &AtsConfig,
    decimation: usize,
    ts: f64,
    xm: f64,
    uc: f64,
) {
    let xf = filter.step(&mut ch.fx, xm);
    let uf = filter.step(&mut ch.fu, uc);
    if !ch.active && xf.abs() > cfg.start_threshold {
        ch.active = true;
    }
    if ch.seen >= 2 {
        if ch.phase == 0 {
            let v = (xf - ch.xf2) / (2.0 * ts);
            let a = (xf - 2.0 * ch.xf1 + ch.xf2) / (ts * ts);
            let p = ch.ring.len();
            ch.ring[ch.head] = [ch.xf1, v, a, ch.uf1];
            ch.head = (ch.head + 1) % p;
            ch.len = (ch.len + 1).min(p);
            if ch.active && ch.len == p {
                match solve_window(&ch.ring) {
                    Some(est) => {
                        for (j, c) in ch.coef.iter_mut().enumerate() {
                            let step = (est[j] - *c).clamp(-cfg.max_change[j], cfg.max_change[j]);
                            *c = (*c + step).clamp(cfg.lower[j], cfg.upper[j]);
                        }
                        ch.updates += 1;
                    }
                    None => ch.skipped += 1,
                }
            }
        }
        ch.phase = (ch.phase + 1) % decimation;
    } else {
        ch.seen += 1;
    }
    (ch.xf2, ch.xf1, ch.uf1) = (ch.xf1, xf, uf);
}

/// The least-squares estimate `â` of `(XᵀX) â = Xᵀ u` over the window's points
/// `[φ; u]` (module docs), or `None` for a window whose scaled `XᵀX` has a pivot below
/// `1e-12` or a non-finite result. Allocation-free.
pub fn solve_window(points: &[[f64; 4]]) -> Option<[f64; 3]> {
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for p in points {
        for i in 0..3 {
            r[i] += p[i] * p[3];
            for j in 0..=i {
                m[i][j] += p[i] * p[j];
            }
        }
    }
    let d = [m[0][0].sqrt(), m[1][1].sqrt(), m[2][2].sqrt()];
    if !d.iter().all(|v| v.is_finite() && *v > 0.0) {
        return None;
    }
    // unit diagonal: s = D⁻¹ (XᵀX) D⁻¹, b = D⁻¹ Xᵀu; Cholesky s = L Lᵀ (lower triangle)
    let mut l = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            let dot: f64 = l[i][..j].iter().zip(&l[j][..j]).map(|(a, b)| a * b).sum();
            let s = m[i][j] / (d[i] * d[j]) - dot;
            if i == j {
                if s.is_nan() || s <= MIN_PIVOT {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut z = [0.0; 3];
    for i in 0..3 {
        let mut s = r[i] / d[i];
        for k in 0..i {
            s -= l[i][k] * z[k];
        }
        z[i] = s / l[i][i];
    }
    let mut a = [0.0; 3];
    for i in (0..3).rev() {
        let mut s = z[i];
        for k in i + 1..3 {
            s -= l[k][i] * a[k];
        }
        a[i] = s / l[i][i];
    }
    let est = [a[0] / d[0], a[1] / d[1], a[2] / d[2]];
    est.iter().all(|v| v.is_finite()).then_some(est)
}

/// `x` through the converter, if any.
#[inline]
fn quantize(c: &Option<ConverterConfig>, x: f64) -> f64 {
    match c {
        Some(c) => c.apply(x),
        None => x,
    }
}

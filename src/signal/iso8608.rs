//! A random road profile after ISO 8608 (`kind = "road-iso8608"`): roughness classes A-H,
//! a sum of cosines with seeded random phases (see [`RoadIso8608`]), the rear wheel delayed by
//! `wheelbase / speed`.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, human, non_negative, positive};

use super::Excitation;
use super::delay::eval_delayed;
use super::kinds::sig;
use super::{SignalError, SignalSpec};
use crate::config::human::rounded;
use crate::config::slot::{Slot, SlotResult, scalar};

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
                format!(
                    "must exceed n_min = {}, got {}",
                    human(self.n_min),
                    human(self.n_max)
                ),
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

impl SignalSpec for RoadIso8608Config {
    fn validate(&self) -> Result<(), ConfigError> {
        RoadIso8608Config::validate(self)
    }
    fn channel_delays(&self) -> Result<Vec<f64>, ConfigError> {
        Ok(vec![0.0, self.wheelbase / self.speed])
    }
    fn delay_key(&self) -> &'static str {
        "wheelbase"
    }
    fn duration(&self) -> Option<f64> {
        Some(self.duration)
    }
    fn highest_frequency_hz(&self) -> Option<(f64, &'static str)> {
        Some((self.n_max * self.speed, "n_max"))
    }
    fn summary(&self, delays: &str) -> String {
        format!(
            "ISO 8608 class {:?} random road at {} m/s, {} s (seed {}){delays}",
            self.class,
            sig(self.speed),
            sig(self.duration),
            self.seed
        )
    }
    fn build(&self, _base_dir: &std::path::Path) -> Result<Box<dyn Excitation>, SignalError> {
        Ok(Box::new(RoadIso8608::new(self)?))
    }
    fn amplitude_key(&self) -> &'static str {
        "signal.class"
    }
    fn sweep_paths(&self) -> &'static [&'static str] {
        &[
            "signal.speed",
            "signal.wheelbase",
            "signal.duration",
            "signal.seed",
            "signal.ramp_time",
        ]
    }
    fn slot(&mut self, field: &str, index: Option<usize>, path: &str) -> Option<SlotResult<'_>> {
        match field {
            "wheelbase" => Some(scalar(&mut self.wheelbase, index, path)),
            "speed" => Some(scalar(&mut self.speed, index, path)),
            "duration" => Some(scalar(&mut self.duration, index, path)),
            "ramp_time" => Some(scalar(&mut self.ramp_time, index, path)),
            "seed" if index.is_none() => Some(Ok(Slot::U64(&mut self.seed))),
            _ => None,
        }
    }
    fn work(&self, n: f64, runs: f64, nd: f64) -> Option<(&'static str, String, f64, f64)> {
        let k = self.components as f64;
        Some((
            "signal.components",
            format!(
                "ISO 8608 road: {} cosines x {} samples",
                rounded(k),
                rounded(n)
            ),
            24.0 * k * runs,
            runs * n * 40.0 * nd * k,
        ))
    }
}

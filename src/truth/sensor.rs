//! Sensor model of the rig: LVDTs (actuator displacement, m) and load cells (interface force, N).
//!
//! A measured value is `Q(x + sigma * n)` with `n ~ N(0, 1)` drawn from a seeded ChaCha12
//! generator (`rand::rngs::StdRng`), `sigma` the noise standard deviation of the sensor type
//! and `Q` its converter ([`Converter`]: saturation at `±span`, then rounding to the quantum
//! `q`, `q * round(x / q)`). `sigma = 0` disables the noise (no draws), `q = 0` the
//! quantisation and `span = 0` the saturation (only the LVDT has a span: in newtons a
//! converter span would clip the force). Draw order per measurement: `z2[0], z2[1], ..., f[0],
//! f[1], ...` (types with zero noise are skipped). Only the measured outputs are affected,
//! never the truth's state.
//!
//! # Noise as a power
//! The noise may be given as a standard deviation (`*_noise_std`) or, as Simulink's
//! band-limited white-noise block does (a Gaussian value held over each sample), as a noise
//! power `P` (`*_noise_power`, m²·s or N²·s): `sigma = sqrt(P / ts)` with `ts` the sample
//! period (the vRTHS benchmark: `P = 6.25e-14 m²·s` at `ts = 1/4096 s` gives
//! `sigma = 1.6e-5 m`). At most one of the two per sensor type.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, non_negative};

/// Sensor noise, converter span and quantisation (default: ideal sensors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Seed of the noise generator.
    pub seed: u64,
    /// LVDT noise standard deviation (m).
    pub lvdt_noise_std: f64,
    /// Load-cell noise standard deviation (N).
    pub load_cell_noise_std: f64,
    /// LVDT noise power (m²·s), `sigma = sqrt(power / ts)`; 0 = not given.
    #[serde(skip_serializing_if = "is_zero")]
    pub lvdt_noise_power: f64,
    /// Load-cell noise power (N²·s), `sigma = sqrt(power / ts)`; 0 = not given.
    #[serde(skip_serializing_if = "is_zero")]
    pub load_cell_noise_power: f64,
    /// LVDT quantum (m), 0 = no quantisation.
    pub lvdt_quantum: f64,
    /// LVDT A/D span (m): the reading saturates at `±lvdt_span`; 0 = no saturation.
    #[serde(skip_serializing_if = "is_zero")]
    pub lvdt_span: f64,
    /// Load-cell quantum (N), 0 = no quantisation.
    pub load_cell_quantum: f64,
}

/// The keys added after the first scenarios are left out of the serialized form while off, so
/// an existing scenario serializes (and hashes, `sweep-manifest.json`) as before.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            lvdt_noise_std: 0.0,
            load_cell_noise_std: 0.0,
            lvdt_noise_power: 0.0,
            load_cell_noise_power: 0.0,
            lvdt_quantum: 0.0,
            lvdt_span: 0.0,
            load_cell_quantum: 0.0,
        }
    }
}

impl SensorConfig {
    /// Rejects negative or non-finite values and a noise given both as a standard deviation
    /// and as a power, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative("lvdt_noise_std", self.lvdt_noise_std)?;
        non_negative("load_cell_noise_std", self.load_cell_noise_std)?;
        non_negative("lvdt_noise_power", self.lvdt_noise_power)?;
        non_negative("load_cell_noise_power", self.load_cell_noise_power)?;
        non_negative("lvdt_quantum", self.lvdt_quantum)?;
        non_negative("lvdt_span", self.lvdt_span)?;
        non_negative("load_cell_quantum", self.load_cell_quantum)?;
        for (power_key, power, std_key, std) in [
            (
                "lvdt_noise_power",
                self.lvdt_noise_power,
                "lvdt_noise_std",
                self.lvdt_noise_std,
            ),
            (
                "load_cell_noise_power",
                self.load_cell_noise_power,
                "load_cell_noise_std",
                self.load_cell_noise_std,
            ),
        ] {
            if power > 0.0 && std > 0.0 {
                return Err(ConfigError::new(
                    power_key,
                    format!(
                        "give the noise either as {std_key} or as {power_key}, not both \
                         ({std_key} = {std}, {power_key} = {power})"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The LVDT noise standard deviation (m) at the sample period `ts` (s): `lvdt_noise_std`,
    /// or `sqrt(lvdt_noise_power / ts)` when the power is given.
    pub fn lvdt_std(&self, ts: f64) -> f64 {
        resolve_std(self.lvdt_noise_std, self.lvdt_noise_power, ts)
    }

    /// The load-cell noise standard deviation (N) at the sample period `ts` (s), as
    /// [`Self::lvdt_std`].
    pub fn load_cell_std(&self, ts: f64) -> f64 {
        resolve_std(self.load_cell_noise_std, self.load_cell_noise_power, ts)
    }
}

fn resolve_std(std: f64, power: f64, ts: f64) -> f64 {
    if power > 0.0 {
        (power / ts).sqrt()
    } else {
        std
    }
}

/// An A/D or D/A converter on a signal in its own unit: saturation at `±span`, then
/// rounding to the quantum, `q * round(x / q)` (half away from zero). `span = 0` and
/// `quantum = 0` switch the respective effect off.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Converter {
    /// Saturation level (> 0), 0 = none.
    pub span: f64,
    /// Quantizer step (> 0), 0 = none.
    pub quantum: f64,
}

impl Converter {
    /// A converter with the given span and quantum (both >= 0; 0 = off).
    pub fn new(span: f64, quantum: f64) -> Self {
        Self { span, quantum }
    }

    /// The converted value of `x`.
    #[inline]
    pub fn convert(&self, x: f64) -> f64 {
        let x = if self.span > 0.0 {
            x.clamp(-self.span, self.span)
        } else {
            x
        };
        if self.quantum > 0.0 {
            self.quantum * (x / self.quantum).round()
        } else {
            x
        }
    }
}

/// The sensors of one rig: the resolved noise levels and converters plus the noise generator
/// state.
#[derive(Debug)]
pub struct SensorModel {
    seed: u64,
    rng: StdRng,
    lvdt_std: f64,
    load_cell_std: f64,
    lvdt: Converter,
    load_cell: Converter,
}

impl SensorModel {
    /// A sensor model for the sample period `ts` (s, > 0; it turns a noise power into a
    /// standard deviation), seeded with `cfg.seed` (call [`SensorConfig::validate`] first).
    pub fn new(cfg: &SensorConfig, ts: f64) -> Self {
        Self {
            seed: cfg.seed,
            rng: StdRng::seed_from_u64(cfg.seed),
            lvdt_std: cfg.lvdt_std(ts),
            load_cell_std: cfg.load_cell_std(ts),
            lvdt: Converter::new(cfg.lvdt_span, cfg.lvdt_quantum),
            load_cell: Converter::new(0.0, cfg.load_cell_quantum),
        }
    }

    /// Re-seeds the generator: the noise sequence starts again.
    pub fn reset(&mut self) {
        self.rng = StdRng::seed_from_u64(self.seed);
    }

    /// The LVDT noise standard deviation in use (m).
    pub fn lvdt_std(&self) -> f64 {
        self.lvdt_std
    }

    /// The load-cell noise standard deviation in use (N).
    pub fn load_cell_std(&self) -> f64 {
        self.load_cell_std
    }

    /// Applies noise, saturation and quantisation in place to exact displacements `z2` (m)
    /// and forces `f` (N), any number of each (one each for a single-channel rig).
    pub fn apply(&mut self, z2: &mut [f64], f: &mut [f64]) {
        for x in z2.iter_mut() {
            *x = corrupt(*x, self.lvdt_std, &self.lvdt, &mut self.rng);
        }
        for x in f.iter_mut() {
            *x = corrupt(*x, self.load_cell_std, &self.load_cell, &mut self.rng);
        }
    }

    /// Measures one displacement (m) and one force (N): [`Self::apply`] on one channel,
    /// returning `(z2_measured, f_measured)`.
    pub fn measure_one(&mut self, z2: f64, f: f64) -> (f64, f64) {
        let (mut z, mut g) = ([z2], [f]);
        self.apply(&mut z, &mut g);
        (z[0], g[0])
    }
}

fn corrupt(x: f64, std: f64, converter: &Converter, rng: &mut StdRng) -> f64 {
    let noisy = if std > 0.0 {
        let n: f64 = StandardNormal.sample(rng);
        x + std * n
    } else {
        x
    };
    converter.convert(noisy)
}

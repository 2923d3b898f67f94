//! Sensor model of the rig: LVDTs (actuator displacement, m) and load cells (interface force, N).
//!
//! A measured value is `q * round((x + sigma * n) / q)` with `n ~ N(0, 1)` drawn from a seeded
//! ChaCha12 generator (`rand::rngs::StdRng`), `sigma` the noise standard deviation and `q` the
//! quantum of the sensor type; `sigma = 0` disables the noise (no draws) and `q = 0` the
//! quantisation. Draw order per measurement: `z2[0], z2[1], f[0], f[1]` (types with zero noise
//! are skipped). Only the measured outputs are affected, never the truth's state.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, non_negative};

/// Sensor noise and quantisation (default: ideal sensors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Seed of the noise generator.
    pub seed: u64,
    /// LVDT noise standard deviation (m).
    pub lvdt_noise_std: f64,
    /// Load-cell noise standard deviation (N).
    pub load_cell_noise_std: f64,
    /// LVDT quantum (m), 0 = no quantisation.
    pub lvdt_quantum: f64,
    /// Load-cell quantum (N), 0 = no quantisation.
    pub load_cell_quantum: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            lvdt_noise_std: 0.0,
            load_cell_noise_std: 0.0,
            lvdt_quantum: 0.0,
            load_cell_quantum: 0.0,
        }
    }
}

impl SensorConfig {
    /// Rejects negative or non-finite values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative("lvdt_noise_std", self.lvdt_noise_std)?;
        non_negative("load_cell_noise_std", self.load_cell_noise_std)?;
        non_negative("lvdt_quantum", self.lvdt_quantum)?;
        non_negative("load_cell_quantum", self.load_cell_quantum)?;
        Ok(())
    }
}

/// The sensors of one rig: configuration plus the noise generator state.
#[derive(Debug)]
pub struct SensorModel {
    cfg: SensorConfig,
    rng: StdRng,
}

impl SensorModel {
    /// A sensor model seeded with `cfg.seed` (call [`SensorConfig::validate`] first).
    pub fn new(cfg: &SensorConfig) -> Self {
        Self {
            cfg: cfg.clone(),
            rng: StdRng::seed_from_u64(cfg.seed),
        }
    }

    /// Re-seeds the generator: the noise sequence starts again.
    pub fn reset(&mut self) {
        self.rng = StdRng::seed_from_u64(self.cfg.seed);
    }

    /// Applies noise and quantisation in place to exact displacements `z2` (m) and forces
    /// `f` (N).
    pub fn apply(&mut self, z2: &mut [f64], f: &mut [f64]) {
        let (s_z, q_z) = (self.cfg.lvdt_noise_std, self.cfg.lvdt_quantum);
        let (s_f, q_f) = (self.cfg.load_cell_noise_std, self.cfg.load_cell_quantum);
        for x in z2.iter_mut() {
            *x = corrupt(*x, s_z, q_z, &mut self.rng);
        }
        for x in f.iter_mut() {
            *x = corrupt(*x, s_f, q_f, &mut self.rng);
        }
    }
}

fn corrupt(x: f64, std: f64, quantum: f64, rng: &mut StdRng) -> f64 {
    let noisy = if std > 0.0 {
        let n: f64 = StandardNormal.sample(rng);
        x + std * n
    } else {
        x
    };
    if quantum > 0.0 {
        quantum * (noisy / quantum).round()
    } else {
        noisy
    }
}

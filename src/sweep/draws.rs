//! The draws of a sweep: the random numbers of sample `k` and the sampled scenario.
//!
//! Draw `p` of sample `k` uses its own SplitMix64 stream (Steele, Lea, Flood 2014) started at
//! `mix(mix(mix(seed) + k) + p)` with the SplitMix64 finalizer `mix`. A draw therefore depends
//! only on `(seed, k, p)`: any subset of samples (a shard) can be reproduced alone, and adding
//! a parameter at the end of the list does not change the others. From that stream:
//! `u = (x >> 11) 2^-53 ∈ [0, 1)`; `U(lo, hi) = lo + (hi - lo) u`; `N(mean, std^2)` by
//! Marsaglia's polar method, truncation by rejection (at most [`MAX_REJECTIONS`] tries, after
//! which the mean is used: with the bounds rule of [`crate::scenario::sweep`] the chance of
//! that is below `0.81^10000`); a choice among `n` values by `floor(x n / 2^64)`. The
//! generator is implemented here, so the draws do not change with a dependency's version.
//!
//! Applying the draws writes each one at its key path ([`crate::scenario::key_path`]) of a
//! copy of the scenario, which is then validated like a loaded one.

use crate::config::ConfigError;
use crate::scenario::Scenario;
use crate::scenario::{ParamPath, is_integer_path, set_value};
use crate::scenario::{ParamSpec, SweepConfig};

/// Tries of the rejection sampler of a truncated normal before it falls back to the mean.
pub const MAX_REJECTIONS: usize = 10_000;

impl SweepConfig {
    /// The draws of sample `k`, one per parameter in list order (see the module
    /// documentation). Depends only on `(seed, k)` and the distributions.
    pub fn draw(&self, k: usize) -> Vec<f64> {
        let base = mix(mix(self.seed).wrapping_add(k as u64));
        self.params
            .iter()
            .enumerate()
            .map(|(p, spec)| {
                let mut rng = SplitMix64(mix(base.wrapping_add(p as u64)));
                draw_one(spec, &mut rng)
            })
            .collect()
    }

    /// Sample `k` of `base`: the draws and the scenario with them applied (validated,
    /// without a `[sweep]` section).
    ///
    /// # Errors
    /// The validation error of the sampled scenario (e.g. a normal draw that made a scale
    /// negative), with its key path.
    pub fn sample(&self, base: &Scenario, k: usize) -> (Vec<f64>, Result<Scenario, ConfigError>) {
        let draws = self.draw(k);
        let sc = self.apply(base, &draws);
        (draws, sc)
    }

    /// Applies draws (one per parameter) to `base`.
    ///
    /// # Errors
    /// A path that does not resolve in `base`, a wrong number of draws, or the validation
    /// error of the result.
    pub fn apply(&self, base: &Scenario, draws: &[f64]) -> Result<Scenario, ConfigError> {
        if draws.len() != self.params.len() {
            return Err(ConfigError::new(
                "sweep.params",
                format!("{} draws for {} parameters", draws.len(), self.params.len()),
            ));
        }
        let mut sc = base.clone();
        sc.sweep = None;
        for (i, (spec, &x)) in self.params.iter().zip(draws).enumerate() {
            let at = format!("sweep.params[{i}].path");
            let path: ParamPath = spec.path.parse().map_err(|e| ConfigError::new(&at, e))?;
            set_value(&mut sc, &path, spec.relative, x).map_err(|e| ConfigError::new(&at, e))?;
        }
        sc.validate()?;
        Ok(sc)
    }
}

fn draw_one(spec: &ParamSpec, rng: &mut SplitMix64) -> f64 {
    if let Some(u) = &spec.uniform {
        if is_integer_path(&spec.path) {
            let n = (u.hi - u.lo) as u64 + 1;
            return u.lo + rng.below(n) as f64;
        }
        return u.lo + (u.hi - u.lo) * rng.unit();
    }
    if let Some(nd) = &spec.normal {
        if nd.std == 0.0 {
            return nd.mean;
        }
        let lo = nd.lo.unwrap_or(f64::NEG_INFINITY);
        let hi = nd.hi.unwrap_or(f64::INFINITY);
        for _ in 0..MAX_REJECTIONS {
            let x = nd.mean + nd.std * rng.standard_normal();
            if (lo..=hi).contains(&x) {
                return x;
            }
        }
        return nd.mean;
    }
    if let Some(c) = &spec.choice {
        return c[rng.below(c.len() as u64) as usize];
    }
    0.0
}

/// The SplitMix64 finalizer (a bijection of `u64`).
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64 generator.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        let z = mix(self.0);
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z
    }
    /// Uniform on `[0, 1)` with 53 random bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform integer in `0..n` (`n >= 1`), `floor(x n / 2^64)`.
    fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() as u128 * n as u128) >> 64) as u64
    }
    /// Standard normal by Marsaglia's polar method.
    fn standard_normal(&mut self) -> f64 {
        loop {
            let u = 2.0 * self.unit() - 1.0;
            let v = 2.0 * self.unit() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                return u * (-2.0 * s.ln() / s).sqrt();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // SplitMix64 reference: seed 0 gives 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, ...
        let mut g = SplitMix64(0);
        assert_eq!(g.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(g.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(g.next_u64(), 0x06c4_5d18_8009_454f);
    }
}

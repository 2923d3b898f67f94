//! The `[sweep]` section of a scenario: a robustness sweep's sample count, seed and
//! parameter distributions (run by `dss-nn sweep`, [`crate::sweep`]).
//!
//! Sample `k` (`k = 0..samples`) applies one draw of every parameter to the scenario, which
//! gives an ordinary, validated [`Scenario`] (without `[sweep]`). Only the truth model
//! (`truth.*`), a component plant's physical substructure (`components.transfer.*`,
//! `components.specimen.*`), the sensors (`sensors.*`) and the signal (`signal.*`) can be sampled
//! ([`super::key_path`]): the design (rig parameters, weights, sample time, NN settings) is
//! the same for every sample, as in the RTHS benchmarks, where one controller meets a
//! nominal and several perturbed plants.
//!
//! ```toml
//! [sweep]
//! samples = 40
//! seed = 2024
//!
//! [[sweep.params]]
//! path = "truth.body.mass_scale"          # key path of the value to sample
//! uniform = { lo = 0.9, hi = 1.3 }        # U(lo, hi)
//!
//! [[sweep.params]]
//! path = "truth.actuator.gain"            # no index: both channels get the same draw
//! relative = true                         # value = draw x the scenario's value
//! normal = { mean = 1.0, std = 0.05, lo = 0.85, hi = 1.15 }   # N(mean, std^2) truncated to [lo, hi]
//!
//! [[sweep.params]]
//! path = "truth.actuator.delay_samples"   # an integer parameter
//! choice = [0, 1, 2]                      # one of the listed values, equally likely
//! ```
//! A per-channel value is addressed as `name[j]` (`j = 0` front, `1` rear) for one channel or
//! `name` for both channels with one common draw. Paths are checked when the scenario is
//! loaded; an unknown one is a [`ConfigError`] naming it and listing the known paths. With
//! `relative = true` the value is `draw * nominal`, where the nominal is the scenario's value
//! (for `truth.actuator.gain` / `pole` left unset, the rig's `actuator_gain` / `actuator_pole`).
//! Integer parameters take `choice` or `uniform` with integer bounds (every integer in
//! `[lo, hi]` equally likely) and cannot be relative.
//!
//! Truncation bounds of a normal must contain the mean, and when both are given span at least
//! `0.5 std`, so one try of the rejection sampler succeeds with probability >= 0.19
//! ([`crate::sweep::draws`] gives the random numbers).

use serde::{Deserialize, Serialize};

use super::Scenario;
use super::key_path::{ParamKind, ParamPath, param_kind};
use crate::config::ConfigError;

/// `U(lo, hi)`; for an integer parameter, every integer in `[lo, hi]` equally likely.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformDist {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound (`>= lo`).
    pub hi: f64,
}

/// `N(mean, std^2)`, optionally truncated to `[lo, hi]` (either bound may be absent).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalDist {
    /// Mean.
    pub mean: f64,
    /// Standard deviation (`>= 0`).
    pub std: f64,
    /// Lower truncation bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lo: Option<f64>,
    /// Upper truncation bound.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hi: Option<f64>,
}

/// One sampled parameter: a key path and exactly one distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamSpec {
    /// Key path, e.g. `truth.body.mass_scale` or `truth.actuator.gain[0]` (also accepted
    /// as `key = "..."`, so that a scenario whose signal reads a file keeps `path` for that
    /// file alone).
    #[serde(alias = "key")]
    pub path: String,
    /// The draw multiplies the scenario's value instead of replacing it.
    #[serde(default)]
    pub relative: bool,
    /// Uniform distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform: Option<UniformDist>,
    /// Normal distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<NormalDist>,
    /// One of the listed values, equally likely.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choice: Option<Vec<f64>>,
}

impl ParamSpec {
    /// The column name in `sweep.csv`: the path, with `/nominal` appended for a relative
    /// parameter (the column then holds the factor, not the value).
    pub fn column(&self) -> String {
        if self.relative {
            format!("{}/nominal", self.path)
        } else {
            self.path.clone()
        }
    }
}

/// The `[sweep]` section of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepConfig {
    /// Number of samples (`>= 1`); `dss-nn sweep --samples` overrides it.
    pub samples: usize,
    /// Seed of the draws.
    #[serde(default)]
    pub seed: u64,
    /// The sampled parameters, drawn independently.
    #[serde(default)]
    pub params: Vec<ParamSpec>,
}

fn is_count(x: f64) -> bool {
    x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x <= 2f64.powi(53)
}

impl SweepConfig {
    /// Checks the section against the scenario it belongs to; key paths are relative to the
    /// section (e.g. `params[2].path`).
    ///
    /// # Errors
    /// The first invalid value: a zero sample count, an unknown or malformed path, a path
    /// given twice (or with and without an index), a missing or doubled distribution, bounds
    /// out of order, a relative integer parameter, non-integer values for an integer one.
    pub fn validate(&self, sc: &Scenario) -> Result<(), ConfigError> {
        if self.samples == 0 {
            return Err(ConfigError::new("samples", "must be >= 1, got 0"));
        }
        let mut seen: Vec<ParamPath> = Vec::new();
        for (i, p) in self.params.iter().enumerate() {
            let at = |field: &str| format!("params[{i}].{field}");
            let kind = param_kind(sc, &p.path).map_err(|e| ConfigError::new(at("path"), e))?;
            let parsed: ParamPath = p
                .path
                .parse()
                .map_err(|e| ConfigError::new(at("path"), e))?;
            if let Some(q) = seen.iter().find(|q| {
                q.name == parsed.name
                    && (q.index.is_none() || parsed.index.is_none() || q.index == parsed.index)
            }) {
                return Err(ConfigError::new(
                    at("path"),
                    format!("`{}` overlaps `{q}` sampled earlier", p.path),
                ));
            }
            seen.push(parsed);
            let n = [p.uniform.is_some(), p.normal.is_some(), p.choice.is_some()]
                .iter()
                .filter(|b| **b)
                .count();
            if n != 1 {
                return Err(ConfigError::new(
                    format!("params[{i}]"),
                    format!(
                        "`{}`: give exactly one distribution of `uniform = {{ lo, hi }}`, \
                         `normal = {{ mean, std }}` or `choice = [..]` (got {n})",
                        p.path
                    ),
                ));
            }
            if kind == ParamKind::Integer && p.relative {
                return Err(ConfigError::new(
                    at("relative"),
                    format!("`{}` is an integer and cannot be relative", p.path),
                ));
            }
            if let Some(u) = &p.uniform {
                crate::config::finite(&at("uniform.lo"), u.lo)?;
                crate::config::finite(&at("uniform.hi"), u.hi)?;
                if u.hi < u.lo {
                    return Err(ConfigError::new(
                        at("uniform"),
                        format!("hi = {} is below lo = {}", u.hi, u.lo),
                    ));
                }
                if kind == ParamKind::Integer && !(is_count(u.lo) && is_count(u.hi)) {
                    return Err(ConfigError::new(
                        at("uniform"),
                        format!(
                            "`{}` is an integer: lo and hi must be non-negative integers",
                            p.path
                        ),
                    ));
                }
            }
            if let Some(nd) = &p.normal {
                if kind == ParamKind::Integer {
                    return Err(ConfigError::new(
                        at("normal"),
                        format!("`{}` is an integer: use `choice` or `uniform`", p.path),
                    ));
                }
                crate::config::finite(&at("normal.mean"), nd.mean)?;
                crate::config::non_negative(&at("normal.std"), nd.std)?;
                let lo = nd.lo.unwrap_or(f64::NEG_INFINITY);
                let hi = nd.hi.unwrap_or(f64::INFINITY);
                if lo.is_nan() || hi.is_nan() || !(lo <= nd.mean && nd.mean <= hi) {
                    return Err(ConfigError::new(
                        at("normal"),
                        format!(
                            "truncation bounds [{lo}, {hi}] must contain the mean {}",
                            nd.mean
                        ),
                    ));
                }
                if nd.std > 0.0 && hi - lo < 0.5 * nd.std {
                    return Err(ConfigError::new(
                        at("normal"),
                        format!(
                            "truncation interval [{lo}, {hi}] is narrower than 0.5 std = {}: \
                             use a uniform distribution",
                            0.5 * nd.std
                        ),
                    ));
                }
            }
            if let Some(c) = &p.choice {
                if c.is_empty() {
                    return Err(ConfigError::new(
                        at("choice"),
                        "must list at least one value",
                    ));
                }
                for (j, v) in c.iter().enumerate() {
                    crate::config::finite(&at(&format!("choice[{j}]")), *v)?;
                    if kind == ParamKind::Integer && !is_count(*v) {
                        return Err(ConfigError::new(
                            at(&format!("choice[{j}]")),
                            format!("`{}` is an integer: got {v}", p.path),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// The `sweep.csv` column names of the parameters, in list order.
    pub fn columns(&self) -> Vec<String> {
        self.params.iter().map(ParamSpec::column).collect()
    }
}

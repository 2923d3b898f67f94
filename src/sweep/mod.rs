//! Robustness sweeps: Monte Carlo over an uncertain rig (the physical substructure) and
//! excitation, every listed controller on every sample.
//!
//! A scenario's optional `[sweep]` section lists parameter distributions, a sample count and a
//! seed. Sample `k` (`k = 0..samples`) applies one draw of every parameter to the scenario,
//! which gives an ordinary, validated [`Scenario`] (without `[sweep]`). Only the truth model
//! (`truth.*`), the sensors (`sensors.*`) and the signal (`signal.*`) can be sampled: the
//! design (rig parameters, weights, sample time, NN settings) is the same for every sample,
//! as in the RTHS benchmarks, where one controller meets a nominal and several perturbed
//! plants.
//!
//! # Parameters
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
//! # Random numbers
//! Draw `p` of sample `k` uses its own SplitMix64 stream (Steele, Lea, Flood 2014) started at
//! `mix(mix(mix(seed) + k) + p)` with the SplitMix64 finalizer `mix`. A draw therefore depends
//! only on `(seed, k, p)`: any subset of samples (a shard) can be reproduced alone, and adding
//! a parameter at the end of the list does not change the others. From that stream:
//! `u = (x >> 11) 2^-53 ∈ [0, 1)`; `U(lo, hi) = lo + (hi - lo) u`; `N(mean, std^2)` by
//! Marsaglia's polar method, truncation by rejection (at most [`MAX_REJECTIONS`] tries, after
//! which the mean is used: with the rule below the chance of that is below `0.81^10000`);
//! a choice among `n` values by `floor(x n / 2^64)`. The generator is implemented here, so the
//! draws do not change with a dependency's version.
//!
//! Truncation bounds of a normal must contain the mean, and when both are given span at least
//! `0.5 std`, so one try succeeds with probability >= 0.19.
//!
//! Submodules: [`run`] runs a sweep in parallel, [`table`] holds its rows, the CSV files,
//! the summary statistics, shard manifests and their merge, [`plot`] draws the ISE
//! distributions.

pub mod plot;
pub mod run;
pub mod table;

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::config::ConfigError;
use crate::scenario::Scenario;
use crate::signal::SignalConfig;
use crate::truth::{N_CHANNELS, TruthConfig};

pub use run::{SweepError, run_sample, run_sweep};
pub use table::{ControllerSummary, Manifest, SampleStatus, SweepRow, SweepTable, merge_dirs};

/// Tries of the rejection sampler of a truncated normal before it falls back to the mean.
pub const MAX_REJECTIONS: usize = 10_000;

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
    /// Key path, e.g. `truth.body.mass_scale` or `truth.actuator.gain[0]`.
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

/// A parsed key path: `name` and an optional channel index (`name[j]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamPath {
    /// Dotted name, e.g. `truth.actuator.gain`.
    pub name: String,
    /// Channel index, `None` for a scalar or for all channels.
    pub index: Option<usize>,
}

impl FromStr for ParamPath {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (name, index) = match s.find('[') {
            None => (s, None),
            Some(open) => {
                let rest = &s[open + 1..];
                let idx = rest
                    .strip_suffix(']')
                    .and_then(|i| i.parse::<usize>().ok())
                    .ok_or_else(|| {
                        format!("malformed index in `{s}`: expected `name[j]` with an integer j")
                    })?;
                (&s[..open], Some(idx))
            }
        };
        let ok = !name.is_empty()
            && name.split('.').all(|seg| {
                !seg.is_empty() && seg.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            });
        if !ok {
            return Err(format!(
                "malformed path `{s}`: expected dotted words like `truth.body.mass_scale`"
            ));
        }
        Ok(Self {
            name: name.to_string(),
            index,
        })
    }
}

impl fmt::Display for ParamPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "{}[{i}]", self.name),
            None => write!(f, "{}", self.name),
        }
    }
}

/// What a key path resolves to inside a scenario.
enum Slot<'a> {
    /// Real values (one, or both channels of a per-channel value).
    Real(Vec<&'a mut f64>),
    /// An integer count.
    Usize(&'a mut usize),
    /// A 64-bit integer (seed).
    U64(&'a mut u64),
}

/// Whether a path holds a real number or an integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    /// A real number.
    Real,
    /// A non-negative integer.
    Integer,
}

fn channels<'a>(
    arr: &'a mut [f64; N_CHANNELS],
    index: Option<usize>,
    path: &str,
) -> SlotResult<'a> {
    match index {
        None => Ok(Slot::Real(arr.iter_mut().collect())),
        Some(j) if j < N_CHANNELS => Ok(Slot::Real(vec![&mut arr[j]])),
        Some(j) => Err(format!(
            "channel index {j} out of range in `{path}` (channels 0..{N_CHANNELS})"
        )),
    }
}

fn scalar<'a>(x: &'a mut f64, index: Option<usize>, path: &str) -> SlotResult<'a> {
    match index {
        None => Ok(Slot::Real(vec![x])),
        Some(_) => Err(format!("`{path}` is a scalar and takes no index")),
    }
}

fn opt_scalar<'a>(x: &'a mut Option<f64>, index: Option<usize>, path: &str) -> SlotResult<'a> {
    match x {
        Some(v) => scalar(v, index, path),
        None => Err(format!(
            "`{path}` is not set in the scenario: set it to sample it"
        )),
    }
}

type SlotResult<'a> = Result<Slot<'a>, String>;

/// Paths of the rigid-body truth (per-channel ones also take `[j]`).
const RIGID_BODY_PATHS: &[&str] = &[
    "truth.body.mass_scale",
    "truth.body.inertia_scale",
    "truth.strut.stiffness_scale",
    "truth.strut.damping_scale",
    "truth.strut.cubic_stiffness",
    "truth.strut.rebound_ratio",
    "truth.strut.coulomb_friction",
    "truth.strut.damping_switch_velocity",
    "truth.strut.friction_velocity",
    "truth.actuator.gain",
    "truth.actuator.pole",
    "truth.actuator.lag",
    "truth.actuator.velocity_limit",
    "truth.actuator.stroke_limit",
    "truth.actuator.delay_samples",
];

const SENSOR_PATHS: &[&str] = &[
    "sensors.seed",
    "sensors.lvdt_noise_std",
    "sensors.load_cell_noise_std",
    "sensors.lvdt_quantum",
    "sensors.load_cell_quantum",
];

fn signal_paths(sig: &SignalConfig) -> &'static [&'static str] {
    match sig {
        SignalConfig::Chirp(_) => &[
            "signal.amplitude",
            "signal.f0_hz",
            "signal.f1_hz",
            "signal.duration",
            "signal.ramp_time",
            "signal.delays",
            "signal.wheelbase",
            "signal.speed",
        ],
        SignalConfig::Sine(_) => &[
            "signal.amplitude",
            "signal.frequency_hz",
            "signal.phase",
            "signal.duration",
            "signal.delays",
            "signal.wheelbase",
            "signal.speed",
        ],
        SignalConfig::Step(_) => &[
            "signal.amplitude",
            "signal.time",
            "signal.duration",
            "signal.delays",
            "signal.wheelbase",
            "signal.speed",
        ],
        SignalConfig::RoadCsv(_) => &["signal.wheelbase", "signal.speed", "signal.duration"],
        SignalConfig::RoadIso8608(_) => &[
            "signal.speed",
            "signal.wheelbase",
            "signal.duration",
            "signal.seed",
            "signal.ramp_time",
        ],
    }
}

/// The key paths that can be sampled in `sc` (per-channel ones also take `[j]`).
pub fn known_paths(sc: &Scenario) -> Vec<&'static str> {
    let mut v = Vec::new();
    if let TruthConfig::RigidBody(_) = sc.truth {
        v.extend_from_slice(RIGID_BODY_PATHS);
    }
    v.extend_from_slice(SENSOR_PATHS);
    v.extend_from_slice(signal_paths(&sc.signal));
    v
}

fn unknown(path: &ParamPath, sc: &Scenario) -> String {
    let model = match sc.truth {
        TruthConfig::PaperLinear(_) => "paper-linear",
        TruthConfig::RigidBody(_) => "rigid-body",
        TruthConfig::DssLinear => "dss-linear",
    };
    format!(
        "unknown parameter path `{path}` (truth model `{model}`); known: {}",
        known_paths(sc).join(", ")
    )
}

/// Resolves a path to the value(s) it addresses. `Option` per-channel actuator values are
/// filled with their nominal (the rig's) first, which does not change the scenario's meaning.
fn slot<'a>(sc: &'a mut Scenario, path: &ParamPath) -> SlotResult<'a> {
    let msg = unknown(path, sc);
    let p = path.to_string();
    let idx = path.index;
    let name = path.name.as_str();
    if let Some(rest) = name.strip_prefix("truth.") {
        let rig_gain = sc.rig.actuator_gain;
        let rig_pole = sc.rig.actuator_pole;
        let TruthConfig::RigidBody(rb) = &mut sc.truth else {
            return Err(msg);
        };
        return match rest {
            "body.mass_scale" => scalar(&mut rb.body.mass_scale, idx, &p),
            "body.inertia_scale" => scalar(&mut rb.body.inertia_scale, idx, &p),
            "strut.stiffness_scale" => channels(&mut rb.strut.stiffness_scale, idx, &p),
            "strut.damping_scale" => channels(&mut rb.strut.damping_scale, idx, &p),
            "strut.cubic_stiffness" => channels(&mut rb.strut.cubic_stiffness, idx, &p),
            "strut.rebound_ratio" => channels(&mut rb.strut.rebound_ratio, idx, &p),
            "strut.coulomb_friction" => channels(&mut rb.strut.coulomb_friction, idx, &p),
            "strut.damping_switch_velocity" => {
                scalar(&mut rb.strut.damping_switch_velocity, idx, &p)
            }
            "strut.friction_velocity" => scalar(&mut rb.strut.friction_velocity, idx, &p),
            "actuator.gain" => channels(rb.actuator.gain.get_or_insert(rig_gain), idx, &p),
            "actuator.pole" => channels(rb.actuator.pole.get_or_insert(rig_pole), idx, &p),
            "actuator.lag" => channels(&mut rb.actuator.lag, idx, &p),
            "actuator.velocity_limit" | "actuator.stroke_limit" => {
                let v = if rest == "actuator.velocity_limit" {
                    &mut rb.actuator.velocity_limit
                } else {
                    &mut rb.actuator.stroke_limit
                };
                match v {
                    Some(a) => channels(a, idx, &p),
                    None => Err(format!(
                        "`{}` is not set in the scenario (no limit): set it to sample it",
                        path.name
                    )),
                }
            }
            "actuator.delay_samples" => match idx {
                None => Ok(Slot::Usize(&mut rb.actuator.delay_samples)),
                Some(_) => Err(format!("`{p}` is a scalar and takes no index")),
            },
            _ => Err(msg),
        };
    }
    if let Some(rest) = name.strip_prefix("sensors.") {
        let s = &mut sc.sensors;
        return match rest {
            "seed" => match idx {
                None => Ok(Slot::U64(&mut s.seed)),
                Some(_) => Err(format!("`{p}` is a scalar and takes no index")),
            },
            "lvdt_noise_std" => scalar(&mut s.lvdt_noise_std, idx, &p),
            "load_cell_noise_std" => scalar(&mut s.load_cell_noise_std, idx, &p),
            "lvdt_quantum" => scalar(&mut s.lvdt_quantum, idx, &p),
            "load_cell_quantum" => scalar(&mut s.load_cell_quantum, idx, &p),
            _ => Err(msg),
        };
    }
    if let Some(rest) = name.strip_prefix("signal.") {
        if !signal_paths(&sc.signal).contains(&name) {
            return Err(msg);
        }
        // The fields every periodic/step signal shares.
        macro_rules! common {
            ($c:expr) => {
                match rest {
                    "amplitude" => scalar(&mut $c.amplitude, idx, &p),
                    "duration" => scalar(&mut $c.duration, idx, &p),
                    "wheelbase" => opt_scalar(&mut $c.wheelbase, idx, &p),
                    "speed" => opt_scalar(&mut $c.speed, idx, &p),
                    "delays" => match &mut $c.delays {
                        None => Err(format!(
                            "`signal.delays` is not set in the scenario (delays come from \
                             wheelbase/speed or the default): set it, or sample `signal.speed`"
                        )),
                        Some(d) => match idx {
                            None => Ok(Slot::Real(d.iter_mut().collect())),
                            Some(j) if j < d.len() => Ok(Slot::Real(vec![&mut d[j]])),
                            Some(j) => Err(format!(
                                "channel index {j} out of range in `{p}` (channels 0..{})",
                                d.len()
                            )),
                        },
                    },
                    _ => Err(msg),
                }
            };
        }
        return match &mut sc.signal {
            SignalConfig::Chirp(c) => match rest {
                "f0_hz" => scalar(&mut c.f0_hz, idx, &p),
                "f1_hz" => scalar(&mut c.f1_hz, idx, &p),
                "ramp_time" => scalar(&mut c.ramp_time, idx, &p),
                _ => common!(c),
            },
            SignalConfig::Sine(c) => match rest {
                "frequency_hz" => scalar(&mut c.frequency_hz, idx, &p),
                "phase" => scalar(&mut c.phase, idx, &p),
                _ => common!(c),
            },
            SignalConfig::Step(c) => match rest {
                "time" => scalar(&mut c.time, idx, &p),
                _ => common!(c),
            },
            SignalConfig::RoadCsv(c) => match rest {
                "wheelbase" => scalar(&mut c.wheelbase, idx, &p),
                "speed" => scalar(&mut c.speed, idx, &p),
                "duration" => opt_scalar(&mut c.duration, idx, &p),
                _ => Err(msg),
            },
            SignalConfig::RoadIso8608(c) => match rest {
                "wheelbase" => scalar(&mut c.wheelbase, idx, &p),
                "speed" => scalar(&mut c.speed, idx, &p),
                "duration" => scalar(&mut c.duration, idx, &p),
                "ramp_time" => scalar(&mut c.ramp_time, idx, &p),
                "seed" if idx.is_none() => Ok(Slot::U64(&mut c.seed)),
                _ => Err(msg),
            },
        };
    }
    Err(msg)
}

/// Checks that `path` addresses a sampleable value of `sc` and says which kind.
///
/// # Errors
/// A message naming the path: unknown (with the known paths listed), malformed, an index
/// out of range, or an optional value the scenario does not set.
pub fn resolve(sc: &Scenario, path: &str) -> Result<ParamKind, String> {
    let parsed: ParamPath = path.parse()?;
    let mut probe = sc.clone();
    Ok(match slot(&mut probe, &parsed)? {
        Slot::Real(_) => ParamKind::Real,
        Slot::Usize(_) | Slot::U64(_) => ParamKind::Integer,
    })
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
            let kind = resolve(sc, &p.path).map_err(|e| ConfigError::new(at("path"), e))?;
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
            match slot(&mut sc, &path).map_err(|e| ConfigError::new(&at, e))? {
                Slot::Real(vals) => {
                    for v in vals {
                        *v = if spec.relative { *v * x } else { x };
                    }
                }
                Slot::Usize(v) => *v = x as usize,
                Slot::U64(v) => *v = x as u64,
            }
        }
        sc.validate()?;
        Ok(sc)
    }
}

fn draw_one(spec: &ParamSpec, rng: &mut SplitMix64) -> f64 {
    if let Some(u) = &spec.uniform {
        if resolve_is_integer(spec, u) {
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

/// The integer-valued paths (all others are real).
const INTEGER_PATHS: &[&str] = &["truth.actuator.delay_samples", "sensors.seed"];

/// A uniform of an integer path draws integers (the kind is a property of the path name, so
/// a draw does not need the scenario).
fn resolve_is_integer(spec: &ParamSpec, _u: &UniformDist) -> bool {
    let name = spec.path.split('[').next().unwrap_or("");
    INTEGER_PATHS.contains(&name)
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

/// A deterministic slice of the samples: shard `index` of `count` (1-based) runs the samples
/// `k` with `k mod count == index - 1`. Written and parsed as `i/n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// 1-based shard index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep (`1/1`).
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// The sample indices of this shard among `0..samples`, ascending.
    pub fn samples(&self, samples: usize) -> Vec<usize> {
        (self.index - 1..samples).step_by(self.count).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    /// Parses `i/n` with `1 <= i <= n`.
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("invalid shard `{s}`: expected `i/n` with integers 1 <= i <= n (e.g. `2/8`)")
        };
        let (i, n) = s.trim().split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 {
            return Err(format!(
                "invalid shard `{s}`: the shard count n must be >= 1"
            ));
        }
        if index == 0 {
            return Err(format!(
                "invalid shard `{s}`: shards are numbered from 1 (1/{count} .. {count}/{count})"
            ));
        }
        if index > count {
            return Err(format!(
                "invalid shard `{s}`: index {index} exceeds the shard count {count}"
            ));
        }
        Ok(Self { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_slices_partition_the_samples() {
        let mut all: Vec<usize> = (1..=3)
            .flat_map(|i| Shard { index: i, count: 3 }.samples(10))
            .collect();
        all.sort();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(Shard { index: 2, count: 3 }.samples(10), vec![1, 4, 7]);
    }

    #[test]
    fn splitmix_reference_values() {
        // SplitMix64 reference: seed 0 gives 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, ...
        let mut g = SplitMix64(0);
        assert_eq!(g.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(g.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(g.next_u64(), 0x06c4_5d18_8009_454f);
    }
}

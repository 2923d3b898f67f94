//! Key paths of a scenario: the values a `[sweep]` section can sample, and how a path reads
//! and writes a value of a [`Scenario`].
//!
//! A path is a dotted name with an optional channel index: `truth.body.mass_scale`,
//! `truth.actuator.gain[0]` (`j = 0` front, `1` rear) for one channel, or
//! `truth.actuator.gain` for both channels with one common value. Only the truth model
//! (`truth.*`, rigid-body truth only), a component plant's physical substructure
//! (`components.transfer.*`, `components.specimen.*`: the transfer system and the specimen,
//! which the numerical substructure also reads), the sensors (`sensors.*`) and the signal
//! (`signal.*`, the fields of its kind) can be addressed: the design (rig parameters,
//! weights, sample time, NN settings) is never sampled. Integer paths
//! (`truth.actuator.delay_samples`, `sensors.seed`, `signal.seed`) hold counts; all others
//! real numbers in SI units. An `Option` actuator value left unset (`truth.actuator.gain` / `pole`) is filled
//! with its nominal, the rig's `actuator_gain` / `actuator_pole`, which does not change the
//! scenario's meaning.

use std::fmt;
use std::str::FromStr;

use super::Scenario;
use crate::config::slot::{Slot, SlotResult, opt_scalar, scalar};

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

/// Whether a path holds a real number or an integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamKind {
    /// A real number.
    Real,
    /// A non-negative integer.
    Integer,
}

/// Paths of a component plant's physical substructure (`plant = "components"`): the transfer
/// system and the specimen, which the truth model and the numerical substructure (the
/// specimen's share removed from the structure) read; the design keeps the nominal values.
const COMPONENT_PATHS: &[&str] = &[
    "components.transfer.a1b0",
    "components.transfer.beta1",
    "components.transfer.beta2",
    "components.transfer.a2",
    "components.transfer.a3",
    "components.transfer.gain",
    "components.specimen.m_e",
    "components.specimen.k_e",
    "components.specimen.zeta_e",
    "components.specimen.c_e",
];

const SENSOR_PATHS: &[&str] = &[
    "sensors.seed",
    "sensors.lvdt_noise_std",
    "sensors.load_cell_noise_std",
    "sensors.lvdt_quantum",
    "sensors.load_cell_quantum",
    "sensors.lvdt_noise_power",
    "sensors.load_cell_noise_power",
    "sensors.lvdt_span",
];

/// The key paths that can be sampled in `sc` (per-channel ones also take `[j]`).
pub fn known_paths(sc: &Scenario) -> Vec<&'static str> {
    let mut v = Vec::new();
    v.extend_from_slice(sc.truth.spec().sweep_paths());
    if sc.components.is_some() {
        v.extend_from_slice(COMPONENT_PATHS);
    }
    v.extend_from_slice(SENSOR_PATHS);
    v.extend_from_slice(sc.signal.spec().sweep_paths());
    v
}

fn unknown(path: &ParamPath, sc: &Scenario) -> String {
    let model = sc.truth.model_name();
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
    if let Some(rest) = name.strip_prefix("components.") {
        let Some(c) = sc.components.as_mut() else {
            return Err(msg);
        };
        let (t, s) = (&mut c.transfer, &mut c.specimen);
        return match rest {
            "transfer.a1b0" => scalar(&mut t.a1b0, idx, &p),
            "transfer.beta1" => scalar(&mut t.beta1, idx, &p),
            "transfer.beta2" => scalar(&mut t.beta2, idx, &p),
            "transfer.a2" => scalar(&mut t.a2, idx, &p),
            "transfer.a3" => scalar(&mut t.a3, idx, &p),
            "transfer.gain" => scalar(&mut t.gain, idx, &p),
            "specimen.m_e" => scalar(&mut s.m_e, idx, &p),
            "specimen.k_e" => scalar(&mut s.k_e, idx, &p),
            "specimen.zeta_e" => opt_scalar(&mut s.zeta_e, idx, &p),
            "specimen.c_e" => opt_scalar(&mut s.c_e, idx, &p),
            _ => Err(msg),
        };
    }
    if let Some(rest) = name.strip_prefix("truth.") {
        if !sc.truth.spec().sweep_paths().contains(&name) {
            return Err(msg);
        }
        // the model's own fields (truth/); an unset actuator gain or pole is the rig's
        let rig = sc.rig.clone();
        return sc
            .truth
            .spec_mut()
            .slot(rest, idx, &p, &rig)
            .unwrap_or(Err(msg));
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
            "lvdt_noise_power" => scalar(&mut s.lvdt_noise_power, idx, &p),
            "load_cell_noise_power" => scalar(&mut s.load_cell_noise_power, idx, &p),
            "lvdt_span" => scalar(&mut s.lvdt_span, idx, &p),
            _ => Err(msg),
        };
    }
    if let Some(rest) = name.strip_prefix("signal.") {
        if !sc.signal.spec().sweep_paths().contains(&name) {
            return Err(msg);
        }
        // the kind's own fields (signal/)
        return sc.signal.spec_mut().slot(rest, idx, &p).unwrap_or(Err(msg));
    }
    Err(msg)
}

/// Checks that `path` addresses a sampleable value of `sc` and says which kind.
///
/// # Errors
/// A message naming the path: unknown (with the known paths listed), malformed, an index
/// out of range, or an optional value the scenario does not set.
pub fn param_kind(sc: &Scenario, path: &str) -> Result<ParamKind, String> {
    let parsed: ParamPath = path.parse()?;
    let mut probe = sc.clone();
    Ok(match slot(&mut probe, &parsed)? {
        Slot::Real(_) => ParamKind::Real,
        Slot::Usize(_) | Slot::U64(_) => ParamKind::Integer,
    })
}

/// Writes the draw `x` at `path` of `sc`: the value itself, or `x` times the scenario's
/// value when `relative` (both channels of a per-channel path without index); an integer
/// path takes `x` truncated to an integer.
///
/// # Errors
/// As [`param_kind`].
pub fn set_value(
    sc: &mut Scenario,
    path: &ParamPath,
    relative: bool,
    x: f64,
) -> Result<(), String> {
    match slot(sc, path)? {
        Slot::Real(vals) => {
            for v in vals {
                *v = if relative { *v * x } else { x };
            }
        }
        Slot::Usize(v) => *v = x as usize,
        Slot::U64(v) => *v = x as u64,
    }
    Ok(())
}

/// The integer-valued paths (all others are real).
const INTEGER_PATHS: &[&str] = &["truth.actuator.delay_samples", "sensors.seed"];

/// Whether a uniform draw of `path` is an integer (every integer in `[lo, hi]` equally
/// likely): `truth.actuator.delay_samples` and `sensors.seed`. The kind is a property of the
/// path name, so a draw does not need the scenario. (`signal.seed` is not listed: its uniform
/// draws are real and truncated by [`set_value`]; changing that would change the draws.)
pub fn is_integer_path(path: &str) -> bool {
    let name = path.split('[').next().unwrap_or("");
    INTEGER_PATHS.contains(&name)
}

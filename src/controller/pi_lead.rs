//! The vRTHS benchmark's baseline controller (`pi-lead`; Silva et al., MSSP 135 (2020)
//! 106381, its sample controller): a phase lead on the target and a PI controller on the
//! tracking error, one independent pair per channel, in discrete time.
//!
//! Continuous design (units: the target `r` and the measured displacement `x_m` in m, the
//! command `u` in m; rad/s for `z`, `p`):
//! - lead `L(s) = k (s + z) / (s + p)`, DC gain `k z / p` (benchmark: `k = 50.8316336027`,
//!   `z = 168.6036181018`, `p = 8570.3973394443`, DC gain 1 to 5e-13);
//! - PI `C(s) = kp + ki / s` (benchmark: `kp = 2`, `ki = 95`);
//! - `e = L[r] - x_m`, `u = C[e]` (positive `e`: the specimen is behind the target).
//!
//! Both are discretized by Tustin's rule without prewarping, `s = (2/ts) (z - 1)/(z + 1)`,
//! so a discrete frequency response at `ω` equals the continuous one at the warped frequency
//! `(2/ts) tan(ω ts / 2)`. With `c = 2/ts` the difference equations are
//! - lead: `v[k] = b0 w[k] + b1 w[k-1] - a1 v[k-1]`, `b0 = k (c + z)/(c + p)`,
//!   `b1 = -k (c - z)/(c + p)`, `a1 = -(c - p)/(c + p)`;
//! - PI: `I[k] = I[k-1] + (ki ts / 2)(e[k] + e[k-1])`, `u[k] = kp e[k] + I[k]`; for a
//!   constant `e` from `k = 0` on, `u[k] = kp e + ki ts (k + 1/2) e`.
//!
//! All states are zero at `k = 0` (`w[-1] = v[-1] = e[-1] = I[-1] = 0`). The controller has
//! direct feedthrough: `u[k]` depends on `r[k]` and `x_m[k]`.
//!
//! Converters: as in the benchmark's companion model, A/D-D/A blocks (saturation at
//! `±span`, then rounding to the nearest multiple of `quantum`, half away from zero:
//! `Q(x) = quantum · round(clamp(x, -span, span) / quantum)`) sit at four points: the
//! lead's input `w = Q(r)` and output `Q(v)`, the tracking error `Q(e)` and the PI output
//! `u = Q(C[e])`. The benchmark applies them to the signals in metres, `span = 3.8`,
//! `quantum = 2⁻¹⁸`. The filter states run on the unsaturated values (no anti-windup). The
//! rig's converters (the A/D of `x_m`, the sensors) are not part of this controller.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{ControllerError, Fault, StepStatus};
use crate::config::{ConfigError, non_negative, positive};

/// The benchmark's A/D-D/A converter: saturation at `±span`, then a quantizer of step
/// `quantum` (both in the signal's unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConverterConfig {
    /// Saturation limit (> 0; benchmark 3.8).
    #[serde(default = "default_span")]
    pub span: f64,
    /// Quantizer step (> 0, <= span; benchmark `2⁻¹⁸ = 3.814697265625e-6`, 18 bits).
    #[serde(default = "default_quantum")]
    pub quantum: f64,
}

fn default_span() -> f64 {
    3.8
}

fn default_quantum() -> f64 {
    2f64.powi(-18)
}

impl Default for ConverterConfig {
    fn default() -> Self {
        Self {
            span: default_span(),
            quantum: default_quantum(),
        }
    }
}

impl ConverterConfig {
    /// Rejects invalid values; field names relative to the converter table.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("span", self.span)?;
        positive("quantum", self.quantum)?;
        if self.quantum > self.span {
            return Err(ConfigError::new(
                "quantum",
                format!("must be <= span = {}, got {}", self.span, self.quantum),
            ));
        }
        Ok(())
    }

    /// `Q(x) = quantum · round(clamp(x, -span, span) / quantum)` (half away from zero).
    #[inline]
    pub fn apply(&self, x: f64) -> f64 {
        self.quantum * (x.clamp(-self.span, self.span) / self.quantum).round()
    }
}

/// Configuration of [`PiLead`] (`[pi_lead]`); the defaults are the benchmark's values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PiLeadConfig {
    /// Proportional gain `kp` (>= 0; benchmark 2).
    #[serde(default = "default_kp")]
    pub kp: f64,
    /// Integral gain `ki` (1/s, >= 0; benchmark 95).
    #[serde(default = "default_ki")]
    pub ki: f64,
    /// Lead gain `k` (> 0; benchmark 50.8316336027).
    #[serde(default = "default_lead_gain")]
    pub lead_gain: f64,
    /// Lead zero `z` (rad/s, > 0: the zero at `s = -z`; benchmark 168.6036181018).
    #[serde(default = "default_lead_zero")]
    pub lead_zero: f64,
    /// Lead pole `p` (rad/s, > 0: the pole at `s = -p`; benchmark 8570.3973394443).
    #[serde(default = "default_lead_pole")]
    pub lead_pole: f64,
    /// The converters at the four points, or `converters = false` for none (default: on,
    /// with the benchmark's span and quantum).
    #[serde(default = "default_converters", with = "converters_serde")]
    pub converters: Option<ConverterConfig>,
}

fn default_kp() -> f64 {
    2.0
}
fn default_ki() -> f64 {
    95.0
}
fn default_lead_gain() -> f64 {
    50.8316336027
}
fn default_lead_zero() -> f64 {
    168.6036181018
}
fn default_lead_pole() -> f64 {
    8570.3973394443
}
fn default_converters() -> Option<ConverterConfig> {
    Some(ConverterConfig::default())
}

impl Default for PiLeadConfig {
    fn default() -> Self {
        Self {
            kp: default_kp(),
            ki: default_ki(),
            lead_gain: default_lead_gain(),
            lead_zero: default_lead_zero(),
            lead_pole: default_lead_pole(),
            converters: default_converters(),
        }
    }
}

impl PiLeadConfig {
    /// Rejects invalid values, naming the key (`pi_lead.kp`, `pi_lead.converters.span`, ...).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let within = |e: ConfigError| e.within("pi_lead");
        non_negative("kp", self.kp).map_err(within)?;
        non_negative("ki", self.ki).map_err(within)?;
        if self.kp == 0.0 && self.ki == 0.0 {
            return Err(within(ConfigError::new(
                "kp",
                "kp and ki are both 0: the controller would output 0",
            )));
        }
        positive("lead_gain", self.lead_gain).map_err(within)?;
        positive("lead_zero", self.lead_zero).map_err(within)?;
        positive("lead_pole", self.lead_pole).map_err(within)?;
        if let Some(c) = &self.converters {
            c.validate()
                .map_err(|e| e.within("converters").within("pi_lead"))?;
        }
        Ok(())
    }

    /// DC gain of the lead, `k z / p`.
    pub fn lead_dc_gain(&self) -> f64 {
        self.lead_gain * self.lead_zero / self.lead_pole
    }
}

/// `converters = false` (none) | `true` (the benchmark's) | `{ span = .., quantum = .. }`.
pub(super) mod converters_serde {
    use std::fmt;

    use serde::de::{self, MapAccess, Visitor, value::MapAccessDeserializer};

    use super::{ConverterConfig, Deserialize, Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(
        c: &Option<ConverterConfig>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match c {
            None => s.serialize_bool(false),
            Some(c) => c.serialize(s),
        }
    }

    struct ConvertersVisitor;

    impl<'de> Visitor<'de> for ConvertersVisitor {
        type Value = Option<ConverterConfig>;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("`false`, `true` or a table `{ span = .., quantum = .. }`")
        }

        fn visit_bool<E: de::Error>(self, on: bool) -> Result<Self::Value, E> {
            Ok(on.then(ConverterConfig::default))
        }

        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            ConverterConfig::deserialize(MapAccessDeserializer::new(map)).map(Some)
        }
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<ConverterConfig>, D::Error> {
        d.deserialize_any(ConvertersVisitor)
    }
}

/// Tustin coefficients of one channel's lead and PI (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiLeadCoefficients {
    /// Lead `b0`.
    pub b0: f64,
    /// Lead `b1`.
    pub b1: f64,
    /// Lead `a1`.
    pub a1: f64,
    /// PI proportional gain `kp`.
    pub kp: f64,
    /// PI integrator gain per sample, `ki ts / 2`.
    pub ki_half_ts: f64,
}

/// The state of one channel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct ChannelState {
    /// Lead input `w[k-1]` and output `v[k-1]`.
    w: f64,
    v: f64,
    /// PI input `e[k-1]` and integrator `I[k-1]`.
    e: f64,
    integ: f64,
    /// The last output `u[k-1]`.
    u: f64,
}

/// The benchmark's PI-lead controller on `n` channels (see the module documentation).
///
/// Built and validated once ([`new`](Self::new)); [`step`](Self::step) does not allocate,
/// and the same inputs give bit-identical outputs.
#[derive(Debug, Clone)]
pub struct PiLead {
    ts: f64,
    coef: PiLeadCoefficients,
    converter: Option<ConverterConfig>,
    state: Vec<ChannelState>,
    /// Scratch: the states of `k + 1`, committed only when all are finite.
    next: Vec<ChannelState>,
    steps: u64,
}

impl PiLead {
    /// The controller of `cfg` on `n_channels` channels at the sample period `ts` (s).
    ///
    /// # Errors
    /// [`ControllerError::Config`] naming the key (`pi_lead.kp`, ...; `sample_time` for
    /// `ts`), [`ControllerError::Parts`] for zero channels.
    pub fn new(cfg: &PiLeadConfig, n_channels: usize, ts: f64) -> Result<Self, ControllerError> {
        cfg.validate()?;
        positive("sample_time", ts)?;
        if n_channels == 0 {
            return Err(ControllerError::Parts {
                kind: "pi-lead",
                problem: "needs at least one channel".into(),
            });
        }
        let c = 2.0 / ts;
        let (k, z, p) = (cfg.lead_gain, cfg.lead_zero, cfg.lead_pole);
        let coef = PiLeadCoefficients {
            b0: k * (c + z) / (c + p),
            b1: -k * (c - z) / (c + p),
            a1: -(c - p) / (c + p),
            kp: cfg.kp,
            ki_half_ts: cfg.ki * ts / 2.0,
        };
        Ok(Self {
            ts,
            coef,
            converter: cfg.converters,
            state: vec![ChannelState::default(); n_channels],
            next: vec![ChannelState::default(); n_channels],
            steps: 0,
        })
    }

    /// The controller of given Tustin coefficients (an exported `pi-lead`, no design step:
    /// [`new`](Self::new) computes `coef` from a [`PiLeadConfig`]) on `n_channels` channels
    /// at the sample period `ts` (s), with the converters `converter` (`None`: none). Steps
    /// bit-identically to the controller whose [`coefficients`](Self::coefficients) and
    /// [`converter`](Self::converter) these are.
    ///
    /// # Errors
    /// [`ControllerError::Config`] for a non-finite coefficient, an invalid converter or `ts`,
    /// [`ControllerError::Parts`] for zero channels.
    pub fn from_coefficients(
        coef: PiLeadCoefficients,
        converter: Option<ConverterConfig>,
        n_channels: usize,
        ts: f64,
    ) -> Result<Self, ControllerError> {
        positive("sample_time", ts)?;
        for (key, v) in [
            ("b0", coef.b0),
            ("b1", coef.b1),
            ("a1", coef.a1),
            ("kp", coef.kp),
            ("ki_half_ts", coef.ki_half_ts),
        ] {
            crate::config::finite(key, v)?;
        }
        if let Some(c) = &converter {
            c.validate().map_err(|e| e.within("converters"))?;
        }
        if n_channels == 0 {
            return Err(ControllerError::Parts {
                kind: "pi-lead",
                problem: "needs at least one channel".into(),
            });
        }
        Ok(Self {
            ts,
            coef,
            converter,
            state: vec![ChannelState::default(); n_channels],
            next: vec![ChannelState::default(); n_channels],
            steps: 0,
        })
    }

    /// One sample of every channel: from the target `r[k]` (the numerical substructure's
    /// interface displacement, m) and the measured displacement `x_m[k]` (m), writes the
    /// command `u[k]` (m) and advances to `k + 1`.
    ///
    /// A slice of the wrong length: [`StepStatus::LengthMismatch`], nothing done. A
    /// non-finite input: [`StepStatus::NonFiniteInput`] (`"target"` or `"measured"`),
    /// nothing advanced, `u` holds the last output (zero before the first step). A
    /// non-finite result (overflow; impossible with converters): [`StepStatus::Diverged`]
    /// with [`Fault::NonFiniteControl`], the same hold.
    pub fn step(&mut self, target: &[f64], measured: &[f64], u: &mut [f64]) -> StepStatus {
        let n = self.state.len();
        for (what, got) in [
            ("target", target.len()),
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
        for (signal, values) in [("target", target), ("measured", measured)] {
            if let Some(index) = values.iter().position(|v| !v.is_finite()) {
                self.hold(u);
                return StepStatus::NonFiniteInput { signal, index };
            }
        }
        let (co, conv) = (self.coef, self.converter);
        let mut finite = true;
        for ((s, next), (uk, (&r, &xm))) in self
            .state
            .iter()
            .zip(self.next.iter_mut())
            .zip(u.iter_mut().zip(target.iter().zip(measured)))
        {
            let w = quantize(&conv, r);
            let v = co.b0 * w + co.b1 * s.w - co.a1 * s.v;
            let e = quantize(&conv, quantize(&conv, v) - xm);
            let integ = s.integ + co.ki_half_ts * (e + s.e);
            let out = quantize(&conv, co.kp * e + integ);
            finite &= v.is_finite() && integ.is_finite() && out.is_finite();
            *next = ChannelState {
                w,
                v,
                e,
                integ,
                u: out,
            };
            *uk = out;
        }
        if !finite {
            self.hold(u);
            return StepStatus::Diverged {
                fault: Fault::NonFiniteControl,
            };
        }
        std::mem::swap(&mut self.state, &mut self.next);
        self.steps += 1;
        StepStatus::Ok
    }

    fn hold(&self, u: &mut [f64]) {
        for (uk, s) in u.iter_mut().zip(&self.state) {
            *uk = s.u;
        }
    }

    /// Back to the state after construction (all filter states and the last output 0).
    pub fn reset(&mut self) {
        self.state.fill(ChannelState::default());
        self.steps = 0;
    }

    /// Sample period (s).
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Number of channels.
    pub fn n_channels(&self) -> usize {
        self.state.len()
    }

    /// Committed steps since construction or [`reset`](Self::reset).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The Tustin coefficients (the same on every channel).
    pub fn coefficients(&self) -> PiLeadCoefficients {
        self.coef
    }

    /// The converters, if any.
    pub fn converter(&self) -> Option<&ConverterConfig> {
        self.converter.as_ref()
    }
}

/// `x` through the converter, if any.
#[inline]
fn quantize(c: &Option<ConverterConfig>, x: f64) -> f64 {
    match c {
        Some(c) => c.apply(x),
        None => x,
    }
}

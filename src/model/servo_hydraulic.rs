//! A servo-hydraulic transfer system acting on a linear specimen: the transfer-system model of
//! the virtual RTHS benchmark (Silva, Gomez, Maghareh, Dyke, Spencer, *Benchmark control
//! problem for real-time hybrid simulation*, MSSP 135 (2020) 106381, Sec. 2.2, after Carrion
//! and Spencer's model of servo-hydraulic actuators with control-structure interaction).
//!
//! # Equations (SI units: m, N, kg, s; displacement and force positive in the same direction)
//! The controller's command `u` (m) is multiplied by the command gain `g` (-); the error
//! `g u - x` against the specimen's actual displacement `x` drives the servo-valve
//!
//! ```text
//! (1)  V(s) = a1β0 / (s² + β1 s + β2) · (g U(s) - X(s))        (V in N/s)
//! (2)  F' = v - a2 ẋ - a3 F                                     (actuator force F, N)
//! (3)  m_e ẍ + c_e ẋ + k_e x = F                                (specimen)
//! ```
//!
//! with `a2 ẋ` the control-structure interaction (CSI, the oil flow the moving piston takes).
//! The load cell reads `F`. With `P(s) = s² + β1 s + β2` and `S(s) = m_e s² + c_e s + k_e`,
//! eliminating `V` and `F` gives the transfer functions from the command
//!
//! ```text
//! (4)  X(s)/U(s) = a1β0 g / D(s),   F(s)/U(s) = a1β0 g S(s) / D(s),
//!      D(s) = P(s) ((s + a3) S(s) + a2 s) + a1β0,
//! ```
//!
//! fifth order with leading coefficient `m_e`; the DC gains are `a1β0 g / (a1β0 + β2 a3 k_e)`
//! (m/m) and `k_e` times that (N/m).
//!
//! # Realization
//! [`state_space`] realizes (1)-(3) in physical coordinates, state
//! `[v, v', F, x, ẋ]` (N/s, N/s², N, m, m/s), input `u` (m), outputs `[x, F]`, no
//! feedthrough; [`command_to_displacement_tf`] and [`command_to_force_tf`] form (4) from the
//! parameters (coefficients highest power first).
//!
//! In SI units the entries of `A` span 3e-2 (`1/m_e`) to 2e13 (`a1β0`): evaluations by
//! orthogonal transformations (frequency response, `dc_gain`, Riccati equations) lose most of
//! their relative accuracy on it. Call [`StateSpace::balance`] first (an exact power-of-two
//! diagonal scaling of the states, as `lti::poly`'s realizations do): its frequency response
//! equals the transfer function (4) to ~1e-11 relative up to 3e4 rad/s.
//!
//! # Nominal values (the benchmark's)
//! `a1β0 = 2.1283e13`, `β1 = 425`, `β2 = 9.9976e4`, `a2 = 4.2297e6`, `a3 = 3.3`, `g = 1.0261`;
//! specimen `m_e = 29.13 kg`, `k_e = 1.19e6 N/m`, `ζ_e = 0.0097`, `c_e = 2 ζ_e sqrt(k_e m_e)`
//! (= 114.22 N s/m).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, positive};
use crate::lti::TransferFunction;
use crate::lti::{LtiError, StateSpace, TimeBase};

/// Number of states of [`state_space`]: `[v, v', F, x, ẋ]`.
pub const N_SERVO_STATES: usize = 5;
/// State index of the valve output `v` (N/s).
pub const STATE_VALVE: usize = 0;
/// State index of the valve rate `v'` (N/s²).
pub const STATE_VALVE_RATE: usize = 1;
/// State index of the actuator force `F` (N).
pub const STATE_FORCE: usize = 2;
/// State index of the specimen displacement `x` (m).
pub const STATE_DISPLACEMENT: usize = 3;
/// State index of the specimen velocity `ẋ` (m/s).
pub const STATE_VELOCITY: usize = 4;

/// The benchmark's nominal specimen damping ratio `ζ_e` (-).
pub const NOMINAL_ZETA_E: f64 = 0.0097;

/// Servo-valve, actuator and command-gain parameters of eqs. (1)-(2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoHydraulicParams {
    /// Valve gain `a1β0` (N/(m·s³)), the numerator of (1).
    pub a1b0: f64,
    /// Valve denominator coefficient `β1` (1/s).
    pub beta1: f64,
    /// Valve denominator coefficient `β2` (1/s²).
    pub beta2: f64,
    /// Control-structure interaction coefficient `a2` (N/m).
    pub a2: f64,
    /// Actuator pole `a3` (1/s) of `1/(s + a3)`.
    pub a3: f64,
    /// Command gain `g` (-), acting on the controller's output after the D/A.
    pub gain: f64,
}

impl Default for ServoHydraulicParams {
    fn default() -> Self {
        Self {
            a1b0: 2.1283e13,
            beta1: 425.0,
            beta2: 9.9976e4,
            a2: 4.2297e6,
            a3: 3.3,
            gain: 1.0261,
        }
    }
}

impl ServoHydraulicParams {
    /// Rejects non-positive or non-finite values, naming the key (e.g. `a3`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("a1b0", self.a1b0)?;
        positive("beta1", self.beta1)?;
        positive("beta2", self.beta2)?;
        positive("a2", self.a2)?;
        positive("a3", self.a3)?;
        positive("gain", self.gain)
    }
}

/// The linear specimen of eq. (3): mass, stiffness and either the damping ratio `zeta_e` or
/// the damping coefficient `c_e` (exactly one of the two).
///
/// In a scenario file, a section without either key takes the nominal `zeta_e = 0.0097`;
/// with both, [`SpecimenParams::validate`] refuses it. Given `zeta_e`, the damping follows the
/// stiffness (`c_e = 2 ζ_e sqrt(k_e m_e)`), so a perturbed `k_e` recomputes `c_e`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SpecimenToml")]
pub struct SpecimenParams {
    /// Specimen mass `m_e` (kg).
    pub m_e: f64,
    /// Specimen stiffness `k_e` (N/m).
    pub k_e: f64,
    /// Damping ratio `ζ_e` (-).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zeta_e: Option<f64>,
    /// Damping coefficient `c_e` (N s/m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c_e: Option<f64>,
}

impl Default for SpecimenParams {
    fn default() -> Self {
        Self {
            m_e: 29.13,
            k_e: 1.19e6,
            zeta_e: Some(NOMINAL_ZETA_E),
            c_e: None,
        }
    }
}

/// What a scenario file holds: both damping keys optional, defaults filled in by `From`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecimenToml {
    #[serde(default = "default_m_e")]
    m_e: f64,
    #[serde(default = "default_k_e")]
    k_e: f64,
    #[serde(default)]
    zeta_e: Option<f64>,
    #[serde(default)]
    c_e: Option<f64>,
}

fn default_m_e() -> f64 {
    SpecimenParams::default().m_e
}

fn default_k_e() -> f64 {
    SpecimenParams::default().k_e
}

impl From<SpecimenToml> for SpecimenParams {
    fn from(t: SpecimenToml) -> Self {
        let zeta_e = match (t.zeta_e, t.c_e) {
            (None, None) => Some(NOMINAL_ZETA_E),
            (z, _) => z,
        };
        Self {
            m_e: t.m_e,
            k_e: t.k_e,
            zeta_e,
            c_e: t.c_e,
        }
    }
}

impl SpecimenParams {
    /// The damping coefficient `c_e` (N s/m): the given `c_e`, or `2 ζ_e sqrt(k_e m_e)`.
    /// NaN when neither is set (refused by [`Self::validate`]).
    pub fn c_e(&self) -> f64 {
        match (self.c_e, self.zeta_e) {
            (Some(c), _) => c,
            (None, Some(z)) => 2.0 * z * (self.k_e * self.m_e).sqrt(),
            (None, None) => f64::NAN,
        }
    }

    /// Natural frequency `sqrt(k_e / m_e)` (rad/s).
    pub fn natural_frequency(&self) -> f64 {
        (self.k_e / self.m_e).sqrt()
    }

    /// Rejects non-positive or non-finite values and a damping given twice or not at all,
    /// naming the key (`m_e`, `k_e`, `zeta_e`, `c_e`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("m_e", self.m_e)?;
        positive("k_e", self.k_e)?;
        match (self.zeta_e, self.c_e) {
            (Some(_), Some(_)) => Err(ConfigError::new(
                "c_e",
                "give either zeta_e or c_e, not both",
            )),
            (None, None) => Err(ConfigError::new(
                "zeta_e",
                "the specimen needs a damping: zeta_e or c_e",
            )),
            (Some(z), None) => positive("zeta_e", z),
            (None, Some(c)) => positive("c_e", c),
        }
    }
}

/// The continuous-time model (1)-(3): state `[v, v', F, x, ẋ]`, input `u` (m, before the
/// gain `g`), outputs `[x (m); F (N)]`, `D = 0`.
///
/// ```text
/// v''  = -β2 v - β1 v' + a1β0 (g u - x)
/// F'   = v - a3 F - a2 ẋ
/// ẍ    = (F - c_e ẋ - k_e x) / m_e
/// ```
///
/// Call the parameters' `validate` first; the model does not check signs.
///
/// # Errors
/// [`LtiError::NonFinite`] if a parameter is not finite (or the specimen has no damping).
pub fn state_space(
    params: &ServoHydraulicParams,
    specimen: &SpecimenParams,
) -> Result<StateSpace, LtiError> {
    let (m, c, k) = (specimen.m_e, specimen.c_e(), specimen.k_e);
    let mut a = DMatrix::zeros(N_SERVO_STATES, N_SERVO_STATES);
    a[(STATE_VALVE, STATE_VALVE_RATE)] = 1.0;
    a[(STATE_VALVE_RATE, STATE_VALVE)] = -params.beta2;
    a[(STATE_VALVE_RATE, STATE_VALVE_RATE)] = -params.beta1;
    a[(STATE_VALVE_RATE, STATE_DISPLACEMENT)] = -params.a1b0;
    a[(STATE_FORCE, STATE_VALVE)] = 1.0;
    a[(STATE_FORCE, STATE_FORCE)] = -params.a3;
    a[(STATE_FORCE, STATE_VELOCITY)] = -params.a2;
    a[(STATE_DISPLACEMENT, STATE_VELOCITY)] = 1.0;
    a[(STATE_VELOCITY, STATE_FORCE)] = 1.0 / m;
    a[(STATE_VELOCITY, STATE_DISPLACEMENT)] = -k / m;
    a[(STATE_VELOCITY, STATE_VELOCITY)] = -c / m;
    let mut b = DMatrix::zeros(N_SERVO_STATES, 1);
    b[(STATE_VALVE_RATE, 0)] = params.a1b0 * params.gain;
    let mut cm = DMatrix::zeros(2, N_SERVO_STATES);
    cm[(0, STATE_DISPLACEMENT)] = 1.0;
    cm[(1, STATE_FORCE)] = 1.0;
    StateSpace::new(a, b, cm, DMatrix::zeros(2, 1), TimeBase::Continuous)
}

/// Polynomial product (coefficients highest power first).
fn conv(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, &a) in p.iter().enumerate() {
        for (j, &b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// The denominator `D(s) = P(s) ((s + a3) S(s) + a2 s) + a1β0` of (4), highest power first
/// (leading coefficient `m_e`).
pub fn characteristic_polynomial(
    params: &ServoHydraulicParams,
    specimen: &SpecimenParams,
) -> [f64; 6] {
    let valve = [1.0, params.beta1, params.beta2];
    let s_poly = [specimen.m_e, specimen.c_e(), specimen.k_e];
    let mut inner = conv(&[1.0, params.a3], &s_poly); // degree 3
    inner[2] += params.a2;
    let mut den = conv(&valve, &inner); // degree 5
    den[5] += params.a1b0;
    std::array::from_fn(|i| den[i])
}

/// The command-to-displacement transfer function `X/U = a1β0 g / D(s)` of (4), formed from
/// the parameters.
///
/// # Errors
/// [`LtiError::NonFinite`] for a non-finite parameter, [`LtiError::ZeroLeading`] for
/// `m_e = 0`.
pub fn command_to_displacement_tf(
    params: &ServoHydraulicParams,
    specimen: &SpecimenParams,
) -> Result<TransferFunction, LtiError> {
    let den = characteristic_polynomial(params, specimen);
    TransferFunction::new(&[params.a1b0 * params.gain], &den, TimeBase::Continuous)
}

/// The command-to-force transfer function `F/U = a1β0 g (m_e s² + c_e s + k_e) / D(s)` of
/// (4), formed from the parameters.
///
/// # Errors
/// As [`command_to_displacement_tf`].
pub fn command_to_force_tf(
    params: &ServoHydraulicParams,
    specimen: &SpecimenParams,
) -> Result<TransferFunction, LtiError> {
    let den = characteristic_polynomial(params, specimen);
    let k = params.a1b0 * params.gain;
    let num = [k * specimen.m_e, k * specimen.c_e(), k * specimen.k_e];
    TransferFunction::new(&num, &den, TimeBase::Continuous)
}

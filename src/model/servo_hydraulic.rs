//! PROVISIONAL (replaced by the servo branch): servo-hydraulic transfer system on a specimen.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, positive};
use crate::lti::{LtiError, StateSpace, TimeBase};

/// Servo-hydraulic actuator parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoHydraulicParams {
    /// a1 beta0
    pub a1b0: f64,
    /// beta1
    pub beta1: f64,
    /// beta2
    pub beta2: f64,
    /// a2
    pub a2: f64,
    /// a3
    pub a3: f64,
    /// command gain
    pub gain: f64,
}
impl Default for ServoHydraulicParams {
    fn default() -> Self {
        Self { a1b0: 2.1283e13, beta1: 425.0, beta2: 9.9976e4, a2: 4.2297e6, a3: 3.3, gain: 1.0261 }
    }
}
impl ServoHydraulicParams {
    /// checks
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("a1b0", self.a1b0)?;
        positive("beta1", self.beta1)?;
        positive("beta2", self.beta2)?;
        positive("a2", self.a2)?;
        positive("a3", self.a3)?;
        positive("gain", self.gain)
    }
}
/// Specimen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpecimenParams {
    /// mass
    pub m_e: f64,
    /// stiffness
    pub k_e: f64,
    /// damping ratio
    pub zeta_e: Option<f64>,
    /// damping
    pub c_e: Option<f64>,
}
impl Default for SpecimenParams {
    fn default() -> Self {
        Self { m_e: 29.13, k_e: 1.19e6, zeta_e: Some(0.0097), c_e: None }
    }
}
impl SpecimenParams {
    /// damping
    pub fn c_e(&self) -> f64 {
        self.c_e.unwrap_or_else(|| 2.0 * self.zeta_e.unwrap_or(0.0) * (self.k_e * self.m_e).sqrt())
    }
    /// checks
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("m_e", self.m_e)?;
        positive("k_e", self.k_e)
    }
}
/// u -> [x; F], states [v, v', F, x, x'].
pub fn state_space(p: &ServoHydraulicParams, s: &SpecimenParams) -> Result<StateSpace, LtiError> {
    let mut a = DMatrix::zeros(5, 5);
    let mut b = DMatrix::zeros(5, 1);
    let mut c = DMatrix::zeros(2, 5);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = -p.beta2;
    a[(1, 1)] = -p.beta1;
    a[(1, 3)] = -p.a1b0;
    b[(1, 0)] = p.a1b0 * p.gain;
    a[(2, 0)] = 1.0;
    a[(2, 2)] = -p.a3;
    a[(2, 4)] = -p.a2;
    a[(3, 4)] = 1.0;
    a[(4, 2)] = 1.0 / s.m_e;
    a[(4, 3)] = -s.k_e / s.m_e;
    a[(4, 4)] = -s.c_e() / s.m_e;
    c[(0, 3)] = 1.0;
    c[(1, 2)] = 1.0;
    StateSpace::new(a, b, c, DMatrix::zeros(2, 1), TimeBase::Continuous)
}

//! The quasi-motorcycle (QM) rig of Sec. II-B, parameters of Table II.
//!
//! Sign conventions: displacements positive up (m), forces `f3j` are the inertial forces of
//! the body on the strut base / wheel hub (N), positive down on the wheel, as in eqs. (3)-(6):
//! `y_j = G_ydj d_j - G_yfj f_j`.

use serde::{Deserialize, Serialize};

use crate::scenario::{ConfigError, positive};

/// QM rig parameters (Table II) and the identified actuators of eqs. (9)-(10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QmParams {
    /// Body mass m3 (kg).
    pub m3: f64,
    /// Body pitch moment of inertia J (kg m^2).
    pub j: f64,
    /// Body length L (m).
    pub l: f64,
    /// Front end to centre of mass L1 (m).
    pub l1: f64,
    /// Rear end to centre of mass L2 (m).
    pub l2: f64,
    /// Front / rear suspension stiffness k31, k32 (N/m).
    pub k3: [f64; 2],
    /// Front / rear suspension damping c31, c32 (N s/m).
    pub c3: [f64; 2],
    /// Front / rear wheel mass m1, m2 (kg).
    pub m_wheel: [f64; 2],
    /// Front / rear tyre stiffness k1, k2 (N/m).
    pub k_wheel: [f64; 2],
    /// Front / rear tyre damping c1, c2 (N s/m).
    pub c_wheel: [f64; 2],
    /// Actuator model `G_Ay = gain / (s + pole)`: gain (1/s), eqs. (9)-(10).
    pub actuator_gain: [f64; 2],
    /// Actuator pole (rad/s).
    pub actuator_pole: [f64; 2],
}

impl Default for QmParams {
    fn default() -> Self {
        Self {
            m3: 229.0,
            j: 62.7,
            l: 1.60,
            l1: 0.800,
            l2: 0.800,
            k3: [34.8e3, 39.5e3],
            c3: [717.0, 970.0],
            m_wheel: [12.3, 15.7],
            k_wheel: [384e3, 409e3],
            c_wheel: [700.0, 816.0],
            actuator_gain: [43.6, 43.6],
            actuator_pole: [37.6, 37.6],
        }
    }
}

impl QmParams {
    /// Front end mass of the decoupled design model, `m31 = m3 L1 / L`.
    pub fn m31(&self) -> f64 {
        self.m3 * self.l1 / self.l
    }
    /// Rear end mass of the decoupled design model, `m32 = m3 L2 / L`.
    pub fn m32(&self) -> f64 {
        self.m3 * self.l2 / self.l
    }
    /// End-point inertia coefficients `(P1, P2, P3)` of eqs. (5)-(6).
    pub fn p_coeffs(&self) -> (f64, f64, f64) {
        let l2sq = self.l * self.l;
        let p1 = (self.m3 * self.l1 * self.l1 + self.j) / l2sq;
        let p2 = (self.m3 * self.l2 * self.l2 + self.j) / l2sq;
        let p3 = (self.m3 * self.l1 * self.l2 - self.j) / l2sq;
        (p1, p2, p3)
    }

    /// Rejects physically impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("m3", self.m3)?;
        positive("j", self.j)?;
        positive("l", self.l)?;
        positive("l1", self.l1)?;
        positive("l2", self.l2)?;
        for i in 0..2 {
            positive(&format!("k3[{i}]"), self.k3[i])?;
            positive(&format!("c3[{i}]"), self.c3[i])?;
            positive(&format!("m_wheel[{i}]"), self.m_wheel[i])?;
            positive(&format!("k_wheel[{i}]"), self.k_wheel[i])?;
            positive(&format!("c_wheel[{i}]"), self.c_wheel[i])?;
            positive(&format!("actuator_gain[{i}]"), self.actuator_gain[i])?;
            positive(&format!("actuator_pole[{i}]"), self.actuator_pole[i])?;
        }
        let sum = self.l1 + self.l2;
        if (sum - self.l).abs() > 1e-9 * self.l {
            return Err(ConfigError::new(
                "l",
                format!("L1 + L2 = {sum} must equal L = {}", self.l),
            ));
        }
        Ok(())
    }
}

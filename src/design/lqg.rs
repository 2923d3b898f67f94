//! LQR/Kalman 2-DOF DSS controller, eqs. (36)-(39).
//!
//! - LQR on (36): `u = -K x`, minimizing `∫ (xᵀ Q x + uᵀ R u) dt` with `Q = q Cbarᵀ Cbar`
//!   (i.e. `q yᵀy`) and `R = r I` (paper: q = 1, r = 0.01); `K = R⁻¹ Bbar_uᵀ S`,
//!   `Abarᵀ S + S Abar - S Bbar_u R⁻¹ Bbar_uᵀ S + Q = 0`.
//! - Kalman filter (37): process noise enters through `Bbar_u` (actuator input noise) with
//!   covariance `Qn = qn I`, measurement noise `Rn = rn I` (paper: qn = 1, rn = 0.25);
//!   `L = P Cbarᵀ Rn⁻¹`, `Abar P + P Abarᵀ - P Cbarᵀ Rn⁻¹ Cbar P + Bbar_u Qn Bbar_uᵀ = 0`.
//!   The paper does not say where the process noise enters; `Bbar_u` is the natural reading.
//! - Controller-observer (39), with the printed typo read as `B_cy = L`, `C_c = -K`:
//!   `x̂' = A_c x̂ + Bbar_d d + L y`, `u = -K x̂`, `A_c = Abar - L Cbar - Bbar_u K`,
//!   so `K_y ~ (A_c, L, -K, 0)`, `K_d ~ (A_c, Bbar_d, -K, 0)` and `u = K_d d + K_y y` (eq. (2)).
//!
//! `K`, `L` depend on the realization of the blocks; the frequency responses of `K_y`, `K_d`
//! and the closed-loop poles do not.

use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::{Augmented, DesignError, DssPlant};
use crate::config::{ConfigError, positive};
use crate::lti::Discretization;
use crate::lti::riccati::{lqe, lqr};
use crate::lti::{StateSpace, TimeBase};

/// How the 2-DOF controller is designed (`[design] method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DesignMethod {
    /// The paper's: LQR and Kalman filter in continuous time on (36), the controller (39)
    /// then ZOH-discretized at the sample time.
    #[default]
    Continuous,
    /// Discrete-time and delay-aware ([`DiscreteLqgDesign`](super::DiscreteLqgDesign)): (36)
    /// ZOH-discretized at the sample time and augmented with `delay_samples` samples of input
    /// delay, LQR and Kalman filter at the sample time.
    Discrete,
}

impl DesignMethod {
    /// `true` for [`DesignMethod::Continuous`].
    pub fn is_continuous(&self) -> bool {
        *self == Self::Continuous
    }
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The largest `[design] delay_samples` accepted (each sample adds `nu` states to the design).
pub const MAX_DESIGN_DELAY_SAMPLES: usize = 50;

/// Design weights of Sec. IV-A and the design method (the `[design]` section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DesignWeights {
    /// LQR state weight scale q in `Q = q Cbarᵀ Cbar` (paper: 1).
    pub lqr_q: f64,
    /// LQR input weight r in `R = r I` (paper: 0.01).
    pub lqr_r: f64,
    /// Kalman process-noise intensity qn in `Qn = qn I`, entering through `Bbar_u` (paper: 1).
    pub kalman_qn: f64,
    /// Kalman measurement-noise intensity rn in `Rn = rn I` (paper: 0.25).
    pub kalman_rn: f64,
    /// Continuous (the paper's, default) or discrete, delay-aware design. Left out of the
    /// serialized form when it is the default, so that a scenario's hash (sweep manifests)
    /// does not change with the key's existence.
    #[serde(skip_serializing_if = "DesignMethod::is_continuous")]
    pub method: DesignMethod,
    /// Samples of input delay the designer knows (computation and I/O), modelled by the
    /// discrete design; 0 with the continuous method. Not the truth's `delay_samples`: the
    /// design may know the rig's delay or not.
    #[serde(skip_serializing_if = "is_zero")]
    pub delay_samples: usize,
}

impl Default for DesignWeights {
    fn default() -> Self {
        Self {
            lqr_q: 1.0,
            lqr_r: 0.01,
            kalman_qn: 1.0,
            kalman_rn: 0.25,
            method: DesignMethod::Continuous,
            delay_samples: 0,
        }
    }
}

impl DesignWeights {
    /// All weights finite and > 0; `delay_samples` only with the discrete method, at most
    /// [`MAX_DESIGN_DELAY_SAMPLES`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("lqr_q", self.lqr_q)?;
        positive("lqr_r", self.lqr_r)?;
        positive("kalman_qn", self.kalman_qn)?;
        positive("kalman_rn", self.kalman_rn)?;
        if self.method == DesignMethod::Continuous && self.delay_samples > 0 {
            return Err(ConfigError::new(
                "delay_samples",
                format!(
                    "{} samples of delay are only modelled by method = \"discrete\"; the continuous design has none",
                    self.delay_samples
                ),
            ));
        }
        if self.delay_samples > MAX_DESIGN_DELAY_SAMPLES {
            return Err(ConfigError::new(
                "delay_samples",
                format!(
                    "must be <= {MAX_DESIGN_DELAY_SAMPLES}, got {}",
                    self.delay_samples
                ),
            ));
        }
        Ok(())
    }
}

/// The designed 2-DOF controller (39) with its ingredients.
#[derive(Debug, Clone)]
pub struct LqgDesign {
    aug: Augmented,
    k: DMatrix<f64>,
    l: DMatrix<f64>,
    a_c: DMatrix<f64>,
    lqr_poles: Vec<Complex<f64>>,
    kalman_poles: Vec<Complex<f64>>,
}

/// A discrete-time controller `x̂[k+1] = A x̂[k] + B_d d[k] + B_y y[k]`, `u[k] = C x̂[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteController {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix of the excitation d.
    pub b_d: DMatrix<f64>,
    /// Input matrix of the DSS error y.
    pub b_y: DMatrix<f64>,
    /// Output matrix (`-K`).
    pub c: DMatrix<f64>,
    /// Sample period (s).
    pub ts: f64,
}

impl LqgDesign {
    /// LQR + Kalman design on the augmented system (36) of `plant`.
    ///
    /// # Errors
    /// [`DesignError::Lqr`] / [`DesignError::Kalman`] when a Riccati equation has no
    /// stabilizing solution (unstabilizable / undetectable DSS) or fails its checks.
    pub fn new(plant: &DssPlant, w: &DesignWeights) -> Result<Self, DesignError> {
        let aug = plant.augmented();
        let (nu, ny) = (aug.n_inputs(), aug.n_outputs());
        let q = aug.c.transpose() * &aug.c * w.lqr_q;
        let r = DMatrix::identity(nu, nu) * w.lqr_r;
        let lqr = lqr(&aug.a, &aug.b_u, &q, &r).map_err(DesignError::Lqr)?;
        let qn = DMatrix::identity(nu, nu) * w.kalman_qn;
        let rn = DMatrix::identity(ny, ny) * w.kalman_rn;
        let lqe = lqe(&aug.a, &aug.b_u, &aug.c, &qn, &rn).map_err(DesignError::Kalman)?;
        let a_c = &aug.a - &lqe.l * &aug.c - &aug.b_u * &lqr.k;
        Ok(Self {
            aug,
            k: lqr.k,
            l: lqe.l,
            a_c,
            lqr_poles: lqr.poles,
            kalman_poles: lqe.poles,
        })
    }

    /// The augmented system (36) the design is based on.
    pub fn augmented(&self) -> &Augmented {
        &self.aug
    }
    /// LQR gain `K` (nu x n; realization dependent).
    pub fn k(&self) -> &DMatrix<f64> {
        &self.k
    }
    /// Kalman gain `L` (n x ny; realization dependent).
    pub fn l(&self) -> &DMatrix<f64> {
        &self.l
    }
    /// Controller state matrix `A_c = Abar - L Cbar - Bbar_u K`.
    pub fn a_c(&self) -> &DMatrix<f64> {
        &self.a_c
    }
    /// Poles of `Abar - Bbar_u K`.
    pub fn lqr_poles(&self) -> &[Complex<f64>] {
        &self.lqr_poles
    }
    /// Poles of `Abar - L Cbar`.
    pub fn kalman_poles(&self) -> &[Complex<f64>] {
        &self.kalman_poles
    }

    fn block(&self, b: &DMatrix<f64>) -> StateSpace {
        let (nu, m) = (self.k.nrows(), b.ncols());
        StateSpace::new(
            self.a_c.clone(),
            b.clone(),
            -&self.k,
            DMatrix::zeros(nu, m),
            TimeBase::Continuous,
        )
        .expect("controller blocks have consistent shapes by construction")
    }

    /// Feedback controller `K_y ~ (A_c, L, -K, 0)`.
    pub fn k_y(&self) -> StateSpace {
        self.block(&self.l)
    }
    /// Feedforward controller `K_d ~ (A_c, Bbar_d, -K, 0)`.
    pub fn k_d(&self) -> StateSpace {
        self.block(&self.aug.b_d)
    }
    /// The whole 2-DOF controller with inputs `[d; y]`: `(A_c, [Bbar_d, L], -K, 0)`.
    pub fn controller(&self) -> StateSpace {
        let (n, nd, ny) = (self.a_c.nrows(), self.aug.b_d.ncols(), self.l.ncols());
        let mut b = DMatrix::zeros(n, nd + ny);
        b.view_mut((0, 0), (n, nd)).copy_from(&self.aug.b_d);
        b.view_mut((0, nd), (n, ny)).copy_from(&self.l);
        self.block(&b)
    }

    /// The controller discretized at `ts` by zero-order hold of `d` and `y` over each sample
    /// (exact for held inputs). The result is strictly proper: `u[k]` depends on `x̂[k]` only.
    ///
    /// # Errors
    /// [`DesignError::Lti`] if the discretization fails (bad period).
    pub fn discretize(&self, ts: f64) -> Result<DiscreteController, DesignError> {
        let sys = self
            .controller()
            .c2d(ts, Discretization::Zoh)
            .map_err(DesignError::lti("controller discretization"))?;
        let nd = self.aug.b_d.ncols();
        let ny = self.l.ncols();
        let (a, b, c, _) = sys.into_parts();
        Ok(DiscreteController {
            b_d: b.columns(0, nd).into_owned(),
            b_y: b.columns(nd, ny).into_owned(),
            a,
            c,
            ts,
        })
    }
}

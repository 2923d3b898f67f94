//! The paper's linear design model of the physical substructure, eqs. (5)-(10).
//!
//! Per channel `j` (1 front, 2 rear):
//! - actuator (9)-(10): `y3j' = -p_j y3j + g_j u_j` (`G_Ayj = g_j / (s + p_j)`);
//! - decoupled end mass (7)-(8): `m3j y_b3j'' = k3j (y3j - y_b3j) + c3j (y3j' - y_b3j')` with
//!   `m31 = m3 L1 / L`, `m32 = m3 L2 / L`, i.e. `y_b3j = G_3j y3j`,
//!   `G_3j = (c3j s + k3j) / (m3j s^2 + c3j s + k3j)`;
//! - interface forces (5)-(6): `f31 = P2 y_b31'' + P3 y_b32''`, `f32 = P3 y_b31'' + P1 y_b32''`.
//!
//! State `x = [y31, y32, y_b31, y_b32, y_b31', y_b32']`, input `u = [u1, u2]`, outputs
//! `[y31, y32, f31, f32] = C x + D u`; `D != 0` because `y3j'` (damper term) contains `u_j`.
//! See [`paper_linear_matrices`].
//!
//! Stepping: with [`LinearIntegrator::Exact`] the state moves by the zero-order-hold
//! discretization `x_{k+1} = Ad x_k + Bd u_k`, `[[Ad, Bd], [0, I]] = exp([[A, B], [0, 0]] ts)`
//! (computed once at construction); with [`LinearIntegrator::Rk4`] by classical RK4 with
//! `substeps` steps of `ts / substeps` per sample.

use nalgebra::{DMatrix, SMatrix, SVector};
use serde::{Deserialize, Serialize};

use super::{
    N_CHANNELS, PhysicalSubstructure, SensorConfig, SensorModel, TruthError, check_input,
    check_outputs,
};
use crate::config::human::rounded;
use crate::config::{ConfigError, positive};
use crate::model::PlantKind;
use crate::model::QmParams;

const NX: usize = 6;

/// Integration method of the paper-linear truth (`integrator = "exact" | "rk4"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LinearIntegrator {
    /// Exact zero-order-hold step (matrix exponential).
    #[default]
    Exact,
    /// Classical fourth-order Runge-Kutta with `substeps` per sample.
    Rk4,
}

/// Configuration of the paper-linear truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PaperLinearConfig {
    /// Integration method (default exact ZOH).
    pub integrator: LinearIntegrator,
    /// RK4 steps per sample (>= 1; used by `rk4` only).
    pub substeps: usize,
}

impl Default for PaperLinearConfig {
    fn default() -> Self {
        Self {
            integrator: LinearIntegrator::Exact,
            substeps: 8,
        }
    }
}

impl PaperLinearConfig {
    /// Rejects `substeps = 0`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.substeps == 0 {
            return Err(ConfigError::new("substeps", "must be >= 1, got 0"));
        }
        Ok(())
    }
}

/// Continuous-time matrices `(A, B, C, D)` (6x6, 6x2, 4x6, 4x2) of the paper-linear model:
/// `x' = A x + B u`, `[y31, y32, f31, f32] = C x + D u`, state
/// `x = [y31, y32, y_b31, y_b32, y_b31', y_b32']`.
pub fn paper_linear_matrices(
    params: &QmParams,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (p1, p2, p3) = params.p_coeffs();
    let m = [params.m31(), params.m32()];
    let mut a = DMatrix::zeros(NX, NX);
    let mut b = DMatrix::zeros(NX, N_CHANNELS);
    for j in 0..N_CHANNELS {
        let (k, c) = (params.k3[j], params.c3[j]);
        let (g, p) = (params.actuator_gain[j], params.actuator_pole[j]);
        a[(j, j)] = -p;
        b[(j, j)] = g;
        a[(2 + j, 4 + j)] = 1.0;
        // m y_b'' = k (y3 - y_b) + c (-p y3 + g u - y_b')
        a[(4 + j, j)] = (k - c * p) / m[j];
        a[(4 + j, 2 + j)] = -k / m[j];
        a[(4 + j, 4 + j)] = -c / m[j];
        b[(4 + j, j)] = c * g / m[j];
    }
    let me = DMatrix::from_row_slice(2, 2, &[p2, p3, p3, p1]);
    let mut c = DMatrix::zeros(4, NX);
    let mut d = DMatrix::zeros(4, N_CHANNELS);
    c[(0, 0)] = 1.0;
    c[(1, 1)] = 1.0;
    let acc_a = a.rows(4, 2).into_owned();
    let acc_b = b.rows(4, 2).into_owned();
    c.rows_mut(2, 2).copy_from(&(&me * acc_a));
    d.rows_mut(2, 2).copy_from(&(&me * acc_b));
    (a, b, c, d)
}

/// The paper's linear design model as a truth (see the module documentation).
#[derive(Debug)]
pub struct PaperLinearTruth {
    a: SMatrix<f64, NX, NX>,
    b: SMatrix<f64, NX, N_CHANNELS>,
    c: SMatrix<f64, 4, NX>,
    d: SMatrix<f64, 4, N_CHANNELS>,
    ad: SMatrix<f64, NX, NX>,
    bd: SMatrix<f64, NX, N_CHANNELS>,
    integrator: LinearIntegrator,
    substeps: usize,
    ts: f64,
    x: SVector<f64, NX>,
    u_held: SVector<f64, N_CHANNELS>,
    k: u64,
    sensors: SensorModel,
}

impl PaperLinearTruth {
    /// Builds the model for `params` and sample period `ts`.
    ///
    /// # Errors
    /// [`TruthError::Config`] for invalid values (paths relative to the section:
    /// `substeps`, `ts`, or the rig / sensor field names).
    pub fn new(
        cfg: &PaperLinearConfig,
        sensors: &SensorConfig,
        params: &QmParams,
        ts: f64,
    ) -> Result<Self, TruthError> {
        positive("ts", ts)?;
        cfg.validate()?;
        params.validate()?;
        sensors.validate()?;
        let (a, b, c, d) = paper_linear_matrices(params);
        let mut aug = DMatrix::zeros(NX + N_CHANNELS, NX + N_CHANNELS);
        aug.view_mut((0, 0), (NX, NX)).copy_from(&(&a * ts));
        aug.view_mut((0, NX), (NX, N_CHANNELS))
            .copy_from(&(&b * ts));
        let e = aug.exp();
        Ok(Self {
            a: SMatrix::from_iterator(a.iter().copied()),
            b: SMatrix::from_iterator(b.iter().copied()),
            c: SMatrix::from_iterator(c.iter().copied()),
            d: SMatrix::from_iterator(d.iter().copied()),
            ad: SMatrix::from_iterator(e.view((0, 0), (NX, NX)).iter().copied()),
            bd: SMatrix::from_iterator(e.view((0, NX), (NX, N_CHANNELS)).iter().copied()),
            integrator: cfg.integrator,
            substeps: cfg.substeps,
            ts,
            x: SVector::zeros(),
            u_held: SVector::zeros(),
            k: 0,
            sensors: SensorModel::new(sensors, ts),
        })
    }

    /// Current state `[y31, y32, y_b31, y_b32, y_b31', y_b32']` (m, m/s).
    pub fn state(&self) -> [f64; NX] {
        self.x.into()
    }

    /// Sets the state (same ordering as [`Self::state`]); time and held input are unchanged.
    pub fn set_state(&mut self, x: [f64; NX]) {
        self.x = SVector::from(x);
    }

    /// The exact ZOH matrices `(Ad, Bd)` used by [`LinearIntegrator::Exact`].
    pub fn discrete_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        (
            DMatrix::from_iterator(NX, NX, self.ad.iter().copied()),
            DMatrix::from_iterator(NX, N_CHANNELS, self.bd.iter().copied()),
        )
    }

    fn outputs(&self) -> SVector<f64, 4> {
        self.c * self.x + self.d * self.u_held
    }
}

impl PhysicalSubstructure for PaperLinearTruth {
    fn n_channels(&self) -> usize {
        N_CHANNELS
    }

    fn sample_time(&self) -> f64 {
        self.ts
    }

    fn time(&self) -> f64 {
        self.k as f64 * self.ts
    }

    fn measure(&mut self, z2: &mut [f64], f: &mut [f64]) {
        self.exact_outputs(z2, f);
        self.sensors.apply(z2, f);
    }

    fn exact_outputs(&self, z2: &mut [f64], f: &mut [f64]) {
        check_outputs(z2, f);
        let y = self.outputs();
        z2.copy_from_slice(&[y[0], y[1]]);
        f.copy_from_slice(&[y[2], y[3]]);
    }

    fn advance(&mut self, u: &[f64]) -> Result<(), TruthError> {
        check_input(u, self.time())?;
        self.u_held = SVector::from([u[0], u[1]]);
        match self.integrator {
            LinearIntegrator::Exact => {
                self.x = self.ad * self.x + self.bd * self.u_held;
            }
            LinearIntegrator::Rk4 => {
                let h = self.ts / self.substeps as f64;
                let bu = self.b * self.u_held;
                let rhs = |x: &SVector<f64, NX>| self.a * x + bu;
                let mut x = self.x;
                for _ in 0..self.substeps {
                    let k1 = rhs(&x);
                    let k2 = rhs(&(x + k1 * (0.5 * h)));
                    let k3 = rhs(&(x + k2 * (0.5 * h)));
                    let k4 = rhs(&(x + k3 * h));
                    x += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
                }
                self.x = x;
            }
        }
        self.k += 1;
        if self.x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(TruthError::NonFinite { t: self.time() })
        }
    }

    fn reset(&mut self) {
        self.x = SVector::zeros();
        self.u_held = SVector::zeros();
        self.k = 0;
        self.sensors.reset();
    }
}

impl super::TruthSpec for PaperLinearConfig {
    fn model(&self) -> &'static str {
        "paper-linear"
    }
    fn plant(&self) -> PlantKind {
        PlantKind::Qm
    }
    fn validate(&self) -> Result<(), ConfigError> {
        PaperLinearConfig::validate(self)
    }
    fn summary(&self) -> String {
        "paper-linear truth (the design model itself)".into()
    }
    fn work(&self, runs: f64, n: f64, _nu: f64) -> Vec<(&'static str, String, f64, f64)> {
        let steps = match self.integrator {
            LinearIntegrator::Exact => 1.0,
            LinearIntegrator::Rk4 => 4.0 * self.substeps as f64,
        };
        vec![(
            "truth.substeps",
            format!(
                "truth: {} runs x {} samples x {} steps",
                rounded(runs),
                rounded(n),
                rounded(steps)
            ),
            0.0,
            runs * n * steps * 240.0,
        )]
    }
    fn build(
        &self,
        sensors: &SensorConfig,
        plant: super::TruthPlant<'_>,
        ts: f64,
    ) -> Result<Box<dyn super::PhysicalSubstructure>, TruthError> {
        let params = super::qm_plant(plant, sensors, "paper-linear")?;
        PaperLinearConfig::validate(self).map_err(|e| e.within("truth"))?;
        Ok(Box::new(PaperLinearTruth::new(self, sensors, params, ts)?))
    }
}

//! The physical substructure of a general (`plant = "tf"`) DSS: the transfer system `G2`
//! itself, `z2 = G2 u`, stepped exactly (ZOH of the held `u`), with the scenario's LVDT sensor
//! model on `z2`. Such a plant has no separately measured interface force: the numerical
//! substructure receives `u` (`z1 = G1 d - G0 u`), so the force outputs are zero.

use nalgebra::{DMatrix, DVector};

use super::{PhysicalSubstructure, SensorConfig, SensorModel, TruthError};
use crate::lti::zoh_matrices;
use crate::lti::{DiscreteBlock, LtiError, StateSpace};
use serde::{Deserialize, Serialize};

use crate::config::ConfigError;
use crate::model::PlantKind;

/// `G2` as a truth model (`model = "dss-linear"`).
#[derive(Debug)]
pub struct LinearTruth {
    block: DiscreteBlock,
    u_prev: DVector<f64>,
    ts: f64,
    k: u64,
    sensors: SensorModel,
    zero_f: Vec<f64>,
}

impl LinearTruth {
    /// Discretizes `g2` (continuous, strictly proper) at `ts`.
    pub fn new(g2: &StateSpace, sensors: &SensorConfig, ts: f64) -> Result<Self, LtiError> {
        let (phi, gamma) = zoh_matrices(g2.a(), g2.b(), ts)?;
        let d = DMatrix::zeros(g2.n_outputs(), g2.n_inputs());
        Ok(Self {
            block: DiscreteBlock::from_matrices(phi, gamma, g2.c().clone(), d),
            u_prev: DVector::zeros(g2.n_inputs()),
            ts,
            k: 0,
            sensors: SensorModel::new(sensors, ts),
            zero_f: vec![0.0; g2.n_outputs()],
        })
    }
}

impl PhysicalSubstructure for LinearTruth {
    fn n_channels(&self) -> usize {
        self.block.n_outputs()
    }
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn time(&self) -> f64 {
        self.k as f64 * self.ts
    }
    fn measure(&mut self, z2: &mut [f64], f: &mut [f64]) {
        self.exact_outputs(z2, f);
        self.sensors.apply(z2, &mut self.zero_f);
        self.zero_f.fill(0.0);
    }
    fn exact_outputs(&self, z2: &mut [f64], f: &mut [f64]) {
        self.block.state_output(z2);
        f.fill(0.0);
    }
    fn advance(&mut self, u: &[f64]) -> Result<(), TruthError> {
        let t = self.time();
        if u.len() != self.u_prev.len() {
            return Err(TruthError::Dimension {
                what: "advance: u",
                expected: self.u_prev.len(),
                got: u.len(),
            });
        }
        for (channel, &value) in u.iter().enumerate() {
            if !value.is_finite() {
                return Err(TruthError::NonFiniteInput { t, channel, value });
            }
        }
        self.u_prev.copy_from_slice(u);
        self.block.advance(self.u_prev.as_slice());
        self.k += 1;
        if !self.block.is_finite() {
            return Err(TruthError::NonFinite { t: self.time() });
        }
        Ok(())
    }
    fn reset(&mut self) {
        self.block.reset();
        self.u_prev.fill(0.0);
        self.k = 0;
        self.sensors.reset();
    }
    /// The state of `G2`'s realization (the one the design model (36) holds as `x2`).
    fn g2_state(&self) -> Option<&[f64]> {
        Some(self.block.state().as_slice())
    }
}

/// `model = "dss-linear"`: no keys (the model is the plant's own `G2`).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DssLinearConfig {}

impl super::TruthSpec for DssLinearConfig {
    fn model(&self) -> &'static str {
        "dss-linear"
    }
    fn plant(&self) -> PlantKind {
        PlantKind::Tf
    }
    fn role(&self) -> &'static str {
        "the plant's own G2"
    }
    fn validate(&self) -> Result<(), ConfigError> {
        Ok(())
    }
    fn summary(&self) -> String {
        "dss-linear truth (the plant's own G2)".into()
    }
    fn work(&self, _runs: f64, _n: f64, _nu: f64) -> Vec<(&'static str, String, f64, f64)> {
        Vec::new()
    }
    fn build(
        &self,
        sensors: &SensorConfig,
        plant: super::TruthPlant<'_>,
        ts: f64,
    ) -> Result<Box<dyn PhysicalSubstructure>, TruthError> {
        let super::TruthPlant::Dss(g2) = plant else {
            return Err(TruthError::Plant(
                "`dss-linear` needs a `plant = \"tf\"`".into(),
            ));
        };
        Ok(Box::new(LinearTruth::new(g2, sensors, ts).map_err(
            |e| TruthError::Plant(format!("dss-linear truth discretization: {e}")),
        )?))
    }
}

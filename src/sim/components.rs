//! The rig-side parts of a component plant (`plant = "components"`, see
//! [`crate::scenario::components`]): the numerical substructure stepped as the scenario asks
//! (ZOH or RK4), the interface-force delay, the reference structure whose response the
//! evaluation criteria compare with, and what the ideal transfer system needs.

use nalgebra::DVector;

use crate::lti::{DiscreteBlock, LtiError, Rk4Block, StateSpace};
use crate::model::structure::{InterfaceKinematics, SpecimenShare};
use crate::scenario::components::{ComponentModels, ComponentsPlant, NumericalIntegration};

/// A continuous block stepped once per sample: exactly for held inputs (ZOH) or by RK4 with
/// the inputs at the stage times.
#[derive(Debug, Clone)]
pub enum NumericalBlock {
    /// ZOH-discretized: uses the inputs at the start of the sample.
    Zoh(DiscreteBlock),
    /// RK4: uses the inputs at the start, the midpoint and the end of the sample.
    Rk4(Rk4Block),
}

impl NumericalBlock {
    /// `sys` stepped at `ts` with `integration`.
    ///
    /// # Errors
    /// As the discretization.
    pub fn new(
        sys: &StateSpace,
        ts: f64,
        integration: NumericalIntegration,
    ) -> Result<Self, LtiError> {
        Ok(match integration {
            NumericalIntegration::Zoh => Self::Zoh(DiscreteBlock::zoh(sys, ts)?),
            NumericalIntegration::Rk4 => Self::Rk4(Rk4Block::new(sys, ts)?),
        })
    }
    /// Whether [`advance`](Self::advance) reads the midpoint and end inputs.
    pub fn uses_stage_inputs(&self) -> bool {
        matches!(self, Self::Rk4(_))
    }
    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        match self {
            Self::Zoh(b) => b.n_inputs(),
            Self::Rk4(b) => b.n_inputs(),
        }
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        match self {
            Self::Zoh(b) => b.n_outputs(),
            Self::Rk4(b) => b.n_outputs(),
        }
    }
    /// The state at the current sample.
    pub fn state(&self) -> &DVector<f64> {
        match self {
            Self::Zoh(b) => b.state(),
            Self::Rk4(b) => b.state(),
        }
    }
    /// Zero state.
    pub fn reset(&mut self) {
        match self {
            Self::Zoh(b) => b.reset(),
            Self::Rk4(b) => b.reset(),
        }
    }
    /// True when the state is finite.
    pub fn is_finite(&self) -> bool {
        match self {
            Self::Zoh(b) => b.is_finite(),
            Self::Rk4(b) => b.is_finite(),
        }
    }
    /// Outputs at the current state with inputs `v`.
    pub fn output(&self, v: &[f64], y: &mut [f64]) {
        match self {
            Self::Zoh(b) => b.output(v, y),
            Self::Rk4(b) => b.output(v, y),
        }
    }
    /// One sample with the inputs at `t_k`, `t_k + ts/2`, `t_k + ts` (ZOH reads only `v0`).
    pub fn advance(&mut self, v0: &[f64], vm: &[f64], v1: &[f64]) {
        match self {
            Self::Zoh(b) => b.advance(v0),
            Self::Rk4(b) => b.advance(v0, vm, v1),
        }
    }
}

/// What the ideal transfer system needs: the interface kinematics of the numerical
/// substructure (its specimen follows the interface displacement exactly) and the specimen.
#[derive(Debug, Clone)]
pub struct IdealSpec {
    /// Interface displacement, velocity and acceleration from the numerical state.
    pub kinematics: InterfaceKinematics,
    /// The specimen: `f = m ẍ + c ẋ + k x`.
    pub specimen: SpecimenShare,
}

/// The rig-side parts of a component plant (module docs).
#[derive(Debug, Clone)]
pub struct ComponentRig {
    /// The numerical substructure: inputs `[excitations; delayed interface forces]`, outputs
    /// the interface displacements first, then the other outputs.
    pub numerical: NumericalBlock,
    /// The reference structure (structural models only): inputs the excitations, the same
    /// outputs.
    pub reference: Option<NumericalBlock>,
    /// The ideal transfer system's data (`None` when the interface outputs are not
    /// displacements of the numerical substructure's mechanics).
    pub ideal: Option<IdealSpec>,
    /// Samples between a load-cell reading and its use by the numerical substructure.
    pub force_delay: usize,
    /// Number of excitations.
    pub n_excitations: usize,
    /// Number of interface DOFs.
    pub n_interface: usize,
}

impl ComponentRig {
    /// The rig parts of `plant` at the sample time `ts`.
    ///
    /// # Errors
    /// A message naming the part that failed.
    pub fn new(plant: &ComponentsPlant, ts: f64) -> Result<Self, String> {
        let models: ComponentModels = plant.models().map_err(|e| e.within("components").to_string())?;
        let block = |what: &str, sys: &StateSpace| {
            NumericalBlock::new(sys, ts, plant.integration)
                .map_err(|e| format!("components: {what}: {e}"))
        };
        let numerical = block("numerical substructure", &models.numerical)?;
        let reference = match &models.reference {
            Some(r) => Some(block("reference structure", r)?),
            None => None,
        };
        let ideal = InterfaceKinematics::new(&models.numerical, models.n_interface)
            .ok()
            .map(|kinematics| IdealSpec {
                kinematics,
                specimen: plant.specimen_share(),
            });
        Ok(Self {
            numerical,
            reference,
            ideal,
            force_delay: plant.force_delay_samples,
            n_excitations: models.n_excitations,
            n_interface: models.n_interface,
        })
    }

    /// Number of numerical-substructure outputs (interface first).
    pub fn n_outputs(&self) -> usize {
        self.numerical.n_outputs()
    }
}

//! The rig-side parts of a component plant (`plant = "components"`, see
//! [`crate::scenario::components`]): the numerical substructure stepped as the scenario asks
//! (ZOH or RK4), the interface-force delay, the reference structure whose response the
//! evaluation criteria compare with, and what the ideal transfer system needs.

use nalgebra::{DMatrix, DVector};

use super::setup::SetupError;
use crate::lti::{DiscreteBlock, LtiError, Rk4Block, StateSpace};
use crate::model::{InterfaceKinematics, SpecimenShare};
use crate::scenario::{ComponentModels, ComponentsPlant, NumericalIntegration};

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
    /// Without a force delay the force acting now is the one being computed: `ẍ` depends on
    /// `f` through `C_i A B_f`, an algebraic loop solved by `f = (I - m C_i A B_f)⁻¹ f₀` with
    /// `f₀` the force computed with `f = 0` in `ẍ`. `None` with a delay.
    pub loop_inverse: Option<DMatrix<f64>>,
}

impl IdealSpec {
    /// The exact specimen forces for the numerical state `x` and the inputs `v` (`v`'s
    /// force entries are the forces acting now, ignored when [`Self::loop_inverse`] solves
    /// the loop); the interface displacements into `disp`, the forces into `force`.
    pub fn forces(
        &self,
        x: &DVector<f64>,
        v: &mut [f64],
        n_exc: usize,
        disp: &mut [f64],
        force: &mut [f64],
    ) {
        let ni = force.len();
        if self.loop_inverse.is_some() {
            v[n_exc..n_exc + ni].fill(0.0);
        }
        for i in 0..ni {
            let (xi, vi, ai) = self.kinematics.at(i, x, v);
            disp[i] = xi;
            force[i] = self.specimen.m * ai + self.specimen.c * vi + self.specimen.k * xi;
        }
        if let Some(inv) = &self.loop_inverse {
            // ni is the number of interface DOFs (1 for the benchmark): a tiny product
            let mut out = [0.0; 8];
            for (i, o) in out.iter_mut().enumerate().take(ni) {
                *o = (0..ni).map(|j| inv[(i, j)] * force[j]).sum();
            }
            force.copy_from_slice(&out[..ni]);
        }
    }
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
    /// The interface kinematics of the numerical substructure (the target state
    /// `[x_t; ẋ_t]` an adaptive inverse compensator reads); `None` when its interface
    /// outputs are not displacements.
    pub kinematics: Option<InterfaceKinematics>,
    /// Number of excitations.
    pub n_excitations: usize,
    /// Number of interface DOFs.
    pub n_interface: usize,
}

impl ComponentRig {
    /// The rig parts of `plant` at the sample time `ts`.
    ///
    /// # Errors
    /// [`SetupError::Components`] naming the invalid key, [`SetupError::ComponentBlock`]
    /// naming the block that cannot be discretized.
    pub fn new(plant: &ComponentsPlant, ts: f64) -> Result<Self, SetupError> {
        let models = plant
            .models()
            .map_err(|e| SetupError::Components(e.within("components")))?;
        Self::from_models(plant, &models, ts)
    }

    /// The rig parts of `plant` from its validated `models` (formed once by the caller).
    ///
    /// # Errors
    /// [`SetupError::ComponentBlock`] naming the block that cannot be discretized.
    pub fn from_models(
        plant: &ComponentsPlant,
        models: &ComponentModels,
        ts: f64,
    ) -> Result<Self, SetupError> {
        let block = |block: &'static str, sys: &StateSpace| {
            NumericalBlock::new(sys, ts, plant.integration)
                .map_err(|source| SetupError::ComponentBlock { block, source })
        };
        let numerical = block("numerical substructure", &models.numerical)?;
        let reference = match &models.reference {
            Some(r) => Some(block("reference structure", r)?),
            None => None,
        };
        let (ne, ni) = (models.n_excitations, models.n_interface);
        let kinematics = InterfaceKinematics::new(&models.numerical, ni).ok();
        let ideal = kinematics
            .clone()
            .filter(|_| ni <= 8)
            .and_then(|kinematics| {
                let specimen = plant.specimen_share();
                let loop_inverse = if plant.force_delay_samples == 0 {
                    let b_f = kinematics.acc_input.columns(ne, ni).into_owned();
                    (DMatrix::identity(ni, ni) - b_f * specimen.m).try_inverse()
                } else {
                    None
                };
                if plant.force_delay_samples == 0 && loop_inverse.is_none() {
                    return None;
                }
                Some(IdealSpec {
                    kinematics,
                    specimen,
                    loop_inverse,
                })
            });
        Ok(Self {
            numerical,
            reference,
            ideal,
            force_delay: plant.force_delay_samples,
            kinematics,
            n_excitations: models.n_excitations,
            n_interface: models.n_interface,
        })
    }

    /// Number of numerical-substructure outputs (interface first).
    pub fn n_outputs(&self) -> usize {
        self.numerical.n_outputs()
    }
}

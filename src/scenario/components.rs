//! `plant = "components"`: a DSS assembled from component substructures (`[components]`).
//!
//! - `numerical`: the numerical substructure, a structural model `M, C, K` partitioned at its
//!   interface DOFs (`kind = "structure"`, [`crate::model::structure`]) or a general continuous
//!   state space with inputs `[excitations; interface forces]` and outputs `[interface
//!   displacements; other outputs]` (`kind = "state-space"`, `D = 0`).
//! - `specimen`, `transfer`: the physical substructure, a servo-hydraulic transfer system on a
//!   linear specimen at each interface DOF ([`crate::model::servo_hydraulic`]). The same values
//!   serve the design model, the specimen's share removed from the structure and the truth
//!   model (`truth.model = "servo-hydraulic"`): a sweep that draws `components.specimen.k_e`
//!   changes the specimen and the numerical substructure together, as the vRTHS benchmark does,
//!   while the design stays nominal.
//! - `integration`: how the numerical substructure is computed at the sample time: `"zoh"`
//!   (exact for inputs held over a sample) or `"rk4"` (one RK4 step per sample, excitation
//!   interpolated at the stage times, interface force held: the benchmark's).
//! - `force_delay_samples`: samples between the load cell's reading and its use by the
//!   numerical substructure (benchmark: 1).

use serde::{Deserialize, Serialize};

use crate::config::ConfigError;
use crate::lti::{LtiError, StateSpace, TimeBase};
use crate::model::servo_hydraulic::{ServoHydraulicParams, SpecimenParams, state_space};
use crate::model::{SpecimenShare, StructureConfig};

/// Most samples of interface-force delay a scenario may ask for.
pub const MAX_FORCE_DELAY_SAMPLES: usize = 1000;

/// A numerical substructure given as a continuous state space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSpaceConfig {
    /// `A` (n x n).
    pub a: Vec<Vec<f64>>,
    /// `B` (n x (n_excitations + n_interface)): excitations first, then interface forces.
    pub b: Vec<Vec<f64>>,
    /// `C` (outputs x n): the interface displacements first.
    pub c: Vec<Vec<f64>>,
    /// Number of excitation inputs (the first columns of `B`).
    pub n_excitations: usize,
}

/// The numerical substructure of a component plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum NumericalConfig {
    /// A structural model partitioned at its interface DOFs.
    Structure(StructureConfig),
    /// A general state space.
    StateSpace(StateSpaceConfig),
}

/// How the numerical substructure is stepped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NumericalIntegration {
    /// Zero-order hold, exact for inputs held over a sample.
    #[default]
    Zoh,
    /// One RK4 step per sample, the excitation at the stage times, the force held.
    Rk4,
}

/// `[components]` (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentsPlant {
    /// The numerical substructure.
    pub numerical: NumericalConfig,
    /// The specimen at each interface DOF.
    #[serde(default)]
    pub specimen: SpecimenParams,
    /// The servo-hydraulic transfer system at each interface DOF.
    #[serde(default)]
    pub transfer: ServoHydraulicParams,
    /// Integration of the numerical substructure.
    #[serde(default)]
    pub integration: NumericalIntegration,
    /// Interface-force delay (samples).
    #[serde(default)]
    pub force_delay_samples: usize,
}

fn dense(name: &str, rows: &[Vec<f64>]) -> Result<nalgebra::DMatrix<f64>, ConfigError> {
    let ncols = rows.first().map(Vec::len).unwrap_or(0);
    if rows.is_empty() || ncols == 0 {
        return Err(ConfigError::new(name, "must be a non-empty matrix"));
    }
    crate::model::structure_matrix(name, rows, rows.len(), ncols)
}

/// The validated parts of a component plant.
#[derive(Debug, Clone)]
pub struct ComponentModels {
    /// The numerical substructure: inputs `[excitations; interface forces]`, the first
    /// `n_interface` outputs the interface displacements.
    pub numerical: StateSpace,
    /// The unpartitioned structure driven by the excitations (same outputs), when the
    /// numerical substructure is a structural model.
    pub reference: Option<StateSpace>,
    /// The physical substructure `u -> [x_s; f]`, one servo-hydraulic channel per interface.
    pub physical: StateSpace,
    /// Number of excitations.
    pub n_excitations: usize,
    /// Number of interface DOFs.
    pub n_interface: usize,
}

impl ComponentsPlant {
    /// Checks every value; key paths relative to `[components]`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.models().map(|_| ())
    }

    /// The specimen's share at each interface DOF.
    pub fn specimen_share(&self) -> SpecimenShare {
        SpecimenShare {
            m: self.specimen.m_e,
            c: self.specimen.c_e(),
            k: self.specimen.k_e,
        }
    }

    /// Validates and forms the component models.
    ///
    /// # Errors
    /// [`ConfigError`] naming the key (relative to `[components]`).
    pub fn models(&self) -> Result<ComponentModels, ConfigError> {
        self.specimen.validate().map_err(|e| e.within("specimen"))?;
        self.transfer.validate().map_err(|e| e.within("transfer"))?;
        if self.force_delay_samples > MAX_FORCE_DELAY_SAMPLES {
            return Err(ConfigError::new(
                "force_delay_samples",
                format!(
                    "{} samples is more than the {MAX_FORCE_DELAY_SAMPLES} allowed",
                    self.force_delay_samples
                ),
            ));
        }
        let lti = |key: &str| {
            let key = key.to_string();
            move |e: LtiError| ConfigError::new(key.clone(), e.to_string())
        };
        let (numerical, reference, n_exc, n_if) = match &self.numerical {
            NumericalConfig::Structure(s) => {
                let p = s
                    .partition(self.specimen_share(), "components.specimen")
                    .map_err(|e| {
                        if e.field.starts_with("components.") {
                            e
                        } else {
                            e.within("numerical")
                        }
                    })?;
                let num = p.numerical().map_err(lti("numerical"))?;
                let rf = p.reference().map_err(lti("numerical"))?;
                let (ne, ni) = (p.n_excitations(), p.n_interface());
                (num, Some(rf), ne, ni)
            }
            NumericalConfig::StateSpace(c) => {
                let at = |k: &str| format!("numerical.{k}");
                let a = dense(&at("a"), &c.a)?;
                let b = dense(&at("b"), &c.b)?;
                let cm = dense(&at("c"), &c.c)?;
                let n = a.nrows();
                if a.ncols() != n {
                    return Err(ConfigError::new(at("a"), "must be square"));
                }
                if b.nrows() != n {
                    return Err(ConfigError::new(
                        at("b"),
                        format!("must have {n} rows (the states of a), got {}", b.nrows()),
                    ));
                }
                if cm.ncols() != n {
                    return Err(ConfigError::new(
                        at("c"),
                        format!(
                            "must have {n} columns (the states of a), got {}",
                            cm.ncols()
                        ),
                    ));
                }
                if c.n_excitations == 0 || c.n_excitations >= b.ncols() {
                    return Err(ConfigError::new(
                        at("n_excitations"),
                        format!(
                            "must be at least 1 and leave at least one interface-force column of b ({} columns)",
                            b.ncols()
                        ),
                    ));
                }
                let ni = b.ncols() - c.n_excitations;
                if cm.nrows() < ni {
                    return Err(ConfigError::new(
                        at("c"),
                        format!("must have at least the {ni} interface-displacement rows"),
                    ));
                }
                let d = nalgebra::DMatrix::zeros(cm.nrows(), b.ncols());
                let sys =
                    StateSpace::new(a, b, cm, d, TimeBase::Continuous).map_err(lti("numerical"))?;
                (sys, None, c.n_excitations, ni)
            }
        };
        let one = state_space(&self.transfer, &self.specimen).map_err(lti("transfer"))?;
        let mut physical = one.clone();
        for _ in 1..n_if {
            physical = physical.append(&one).map_err(lti("transfer"))?;
        }
        // append gives [x1, F1, x2, F2, ...]; the DSS blocks want [x; F]
        let order: Vec<usize> = (0..n_if)
            .map(|j| 2 * j)
            .chain((0..n_if).map(|j| 2 * j + 1))
            .collect();
        let physical = physical.select_outputs(&order).map_err(lti("transfer"))?;
        Ok(ComponentModels {
            numerical,
            reference,
            physical,
            n_excitations: n_exc,
            n_interface: n_if,
        })
    }
}

//! Truth models of the physical substructure (the simulated rig), paper Sec. II-B.
//!
//! The physical substructure of the single-mode (SiM) QM test is the vehicle body with its
//! two suspension struts, driven at the strut bases by two hydraulic actuators (displacements
//! `y31`, `y32`, measured by LVDTs). The load cells at the strut bases measure the interface
//! forces `f31`, `f32` that are sent to the numerical wheels.
//!
//! # Conventions
//! - SI units: m, N, kg, s; displacements positive up; `j = 1` front, `j = 2` rear.
//! - `f3j` is the force of the strut on the wheel hub (strut base), positive **down**, so the
//!   wheels obey `m_j y_j'' + c_j y_j' + k_j y_j = c_j d_j' + k_j d_j - f_j`. It equals the
//!   strut force on the body, positive up: `F_j = k3j (y3j - y_b3j) + c3j (y3j' - y_b3j') + ...`.
//! - Static gravity preload is not modelled: every signal is a deviation from static
//!   equilibrium, and the zero state with `u = 0` is an equilibrium.
//!
//! # Sampled-data timing
//! A truth model holds a state at the sample instant `t_k = k ts` and the input `u_{k-1}` that
//! was held over the previous interval `[t_{k-1}, t_k)` (zero before the first call of
//! [`PhysicalSubstructure::advance`]). [`PhysicalSubstructure::measure`] and
//! [`PhysicalSubstructure::exact_outputs`] return the outputs at `t_k` computed with that
//! previous input: what the load cells read just before the new command lands. This matters
//! because the interface force has a direct term in `u` through the damper (`y3j'` depends on
//! `u_j` in the actuator model), so the discrete output equation is
//! `y_k = C x_k + D u_{k-1}`. [`PhysicalSubstructure::advance`] then holds `u_k` over
//! `[t_k, t_{k+1})` (zero-order hold) and moves the state to `t_{k+1}`.
//!
//! # Models
//! - [`PaperLinearTruth`] (`model = "paper-linear"`): exactly the paper's design model,
//!   eqs. (5)-(10) with decoupled end masses, stepped exactly (ZOH) or by RK4.
//! - [`RigidBodyTruth`] (`model = "rigid-body"`, the default): one rigid body in heave and pitch
//!   with optional strut and actuator nonlinearities, stepped by fixed-step RK4.
//!
//! - [`LinearTruth`] (`model = "dss-linear"`): the transfer system `G2` of a general
//!   (`plant = "tf"`) DSS itself, stepped exactly.
//! - [`ServoHydraulicTruth`] (`model = "servo-hydraulic"`): one servo-hydraulic actuator on a
//!   linear specimen (the vRTHS benchmark's transfer system), RK4 with a D/A converter on the
//!   command and force, stroke and velocity limits ([`TruthError::LimitExceeded`]).
//!
//! All add the sensor model of [`SensorConfig`] (seeded Gaussian noise and quantisation) to
//! the measured outputs only.

mod dss_linear;
mod models;
mod paper_linear;
mod rigid_body;
mod sensor;
mod servo_hydraulic;
mod spec;

use crate::config::{ConfigError, positive};
use crate::lti::StateSpace;
use crate::model::PlantKind;
use crate::model::QmParams;
use crate::model::servo_hydraulic::{ServoHydraulicParams, SpecimenParams};

pub use dss_linear::{DssLinearConfig, LinearTruth};
pub use models::TruthConfig;
pub use spec::{TruthSpec, fits};

pub use paper_linear::{
    LinearIntegrator, PaperLinearConfig, PaperLinearTruth, paper_linear_matrices,
};
pub use rigid_body::{
    ActuatorConfig, BodyConfig, BodyState, RigidBodyConfig, RigidBodyTruth, StrutConfig,
};
pub use sensor::{Converter, SensorConfig, SensorModel};
pub use servo_hydraulic::{OnLimit, ServoHydraulicTruth, ServoHydraulicTruthConfig};

/// Number of actuator / load-cell channels of the QM rig (front, rear).
pub const N_CHANNELS: usize = 2;

/// Errors of the truth models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    /// A configuration value is invalid (the key path is named).
    #[error("invalid truth configuration: {0}")]
    Config(#[from] ConfigError),
    /// The truth model does not fit the plant (e.g. `dss-linear` for the QM rig).
    #[error("{0}")]
    Plant(String),
    /// The state became NaN or infinite during the step that ended at `t`.
    #[error("truth state became non-finite in the step ending at t = {t} s")]
    NonFinite {
        /// End time of the failing step (s).
        t: f64,
    },
    /// The input `u` given at time `t` is NaN or infinite.
    #[error("input u[{channel}] = {value} at t = {t} s is not finite")]
    NonFiniteInput {
        /// Start time of the step (s).
        t: f64,
        /// Channel index (0 front, 1 rear).
        channel: usize,
        /// The offending value.
        value: f64,
    },
    /// A limit of the physical set-up was exceeded at the end of the step ending at `t` (the
    /// state has advanced; the test counts as failed).
    #[error("{quantity} {value} {unit} exceeds the {limit} {unit} limit at t = {t} s")]
    LimitExceeded {
        /// What exceeded its limit: `actuator force`, `stroke` or `velocity`.
        quantity: &'static str,
        /// Unit of `value` and `limit` (`N`, `m`, `m/s`).
        unit: &'static str,
        /// The value reached (signed).
        value: f64,
        /// The limit on its magnitude.
        limit: f64,
        /// End time of the step (s).
        t: f64,
    },
    /// A slice passed to the truth has the wrong number of channels.
    #[error("{what}: expected {expected} channels, got {got}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
}

/// A simulated physical substructure: actuators, struts, body and sensors.
///
/// See the module documentation for the timing of outputs relative to the held input.
pub trait PhysicalSubstructure: Send {
    /// Number of channels (2 for the QM: front, rear).
    fn n_channels(&self) -> usize;

    /// Sample period `ts` (s) the model was built for.
    fn sample_time(&self) -> f64;

    /// Current time `t_k = k ts` (s).
    fn time(&self) -> f64;

    /// Measured (noisy, quantised) outputs at the current time for the input held on the
    /// previous interval: `z2 = [y31, y32]` (m, LVDTs) and `f = [f31, f32]` (N, load cells).
    /// Each call draws fresh sensor noise.
    ///
    /// # Panics
    /// If `z2` or `f` does not have [`Self::n_channels`] elements.
    fn measure(&mut self, z2: &mut [f64], f: &mut [f64]);

    /// Noise-free outputs at the current time (same timing as [`Self::measure`]).
    ///
    /// # Panics
    /// If `z2` or `f` does not have [`Self::n_channels`] elements.
    fn exact_outputs(&self, z2: &mut [f64], f: &mut [f64]);

    /// Holds `u` (actuator commands, one per channel) over `[t, t + ts)` and moves the state to
    /// `t + ts`.
    ///
    /// # Errors
    /// [`TruthError::Dimension`] if `u` has the wrong length, [`TruthError::NonFiniteInput`]
    /// for a NaN/infinite input (the state is then left unchanged),
    /// [`TruthError::NonFinite`] if the state became non-finite and
    /// [`TruthError::LimitExceeded`] if a model with limits exceeded one (in both cases the
    /// time still advances).
    fn advance(&mut self, u: &[f64]) -> Result<(), TruthError>;

    /// Returns to the zero state at `t = 0` with zero held input, empty delay line and the
    /// sensor noise generator re-seeded (a reset run repeats the first run exactly).
    fn reset(&mut self);

    /// The state at `t_k` in the coordinates of the transfer system `G2` of a general DSS,
    /// when the truth *is* that realization ([`LinearTruth`], `dss-linear`); `None` for the
    /// QM models, whose states are not those of the design model (the `true-state` source
    /// of law (32) needs this).
    fn g2_state(&self) -> Option<&[f64]> {
        None
    }

    /// The command `u` as [`Self::advance`] would apply it (`out`, one entry per channel):
    /// after the truth's D/A converter (saturation, quantizer) where it has one
    /// (`servo-hydraulic`), else `u` unchanged. Pure: no state changes, no allocation.
    ///
    /// # Panics
    /// If `u` and `out` differ in length.
    fn applied_command(&self, u: &[f64], out: &mut [f64]) {
        out.copy_from_slice(u);
    }
}

/// The plant a truth model is built for: the QM rig's parameters, or the transfer system
/// `G2` of a general DSS (`plant = "tf"`).
#[derive(Debug, Clone, Copy)]
pub enum TruthPlant<'a> {
    /// The QM rig (Table II parameters): `paper-linear` or `rigid-body`.
    Qm(&'a QmParams),
    /// A general DSS: its `G2` (continuous, strictly proper), for `dss-linear`.
    Dss(&'a StateSpace),
    /// A servo-hydraulic transfer system on a linear specimen, for `servo-hydraulic`.
    ServoHydraulic {
        /// Servo-valve, actuator and command-gain parameters.
        params: &'a ServoHydraulicParams,
        /// The specimen.
        specimen: &'a SpecimenParams,
    },
}

impl TruthPlant<'_> {
    /// The plant kind this is.
    pub fn kind(&self) -> PlantKind {
        match self {
            Self::Qm(_) => PlantKind::Qm,
            Self::Dss(_) => PlantKind::Tf,
            Self::ServoHydraulic { .. } => PlantKind::Components,
        }
    }
}

/// Key path of the servo-hydraulic parameters in a scenario (prefix of their validation
/// errors in [`build_truth`]).
pub const SERVO_HYDRAULIC_SECTION: &str = "components.transfer";
/// Key path of the specimen parameters in a scenario.
pub const SPECIMEN_SECTION: &str = "components.specimen";

/// Builds the truth model selected by `cfg` for `plant` and the sample period `ts`: the one
/// constructor of every truth model.
///
/// Validation errors name the full key path with the section prefixes `truth.`, `sensors.`
/// and `rig.` (e.g. `truth.actuator.gain[0]`); the sample period is named `ts`.
///
/// # Errors
/// [`TruthError::Config`] for an invalid value, [`TruthError::Plant`] when the model does not
/// fit the plant (`dss-linear` or `servo-hydraulic` for the QM rig, a QM model for a `tf`
/// plant, anything but `servo-hydraulic` for a servo-hydraulic plant), and the errors of the
/// model's constructor. The servo-hydraulic plant's parameters are named under
/// [`SERVO_HYDRAULIC_SECTION`] and [`SPECIMEN_SECTION`].
pub fn build_truth(
    cfg: &TruthConfig,
    sensors: &SensorConfig,
    plant: TruthPlant<'_>,
    ts: f64,
) -> Result<Box<dyn PhysicalSubstructure>, TruthError> {
    // which model fits which plant: stated once, by each model's spec
    fits(cfg, plant.kind()).map_err(TruthError::Plant)?;
    positive("ts", ts)?;
    cfg.spec().build(sensors, plant, ts)
}

/// The QM rig's parameters of `plant` with the rig and sensor sections validated, for the
/// QM models' constructors.
fn qm_plant<'a>(
    plant: TruthPlant<'a>,
    sensors: &SensorConfig,
    model: &str,
) -> Result<&'a QmParams, TruthError> {
    let TruthPlant::Qm(params) = plant else {
        return Err(TruthError::Plant(format!("`{model}` needs the QM rig")));
    };
    params.validate().map_err(|e| e.within("rig"))?;
    sensors.validate().map_err(|e| e.within("sensors"))?;
    Ok(params)
}

/// Checks `u` against the channel count and for finiteness.
pub(crate) fn check_input(u: &[f64], t: f64) -> Result<(), TruthError> {
    if u.len() != N_CHANNELS {
        return Err(TruthError::Dimension {
            what: "advance: u",
            expected: N_CHANNELS,
            got: u.len(),
        });
    }
    for (channel, &value) in u.iter().enumerate() {
        if !value.is_finite() {
            return Err(TruthError::NonFiniteInput { t, channel, value });
        }
    }
    Ok(())
}

/// Panics with a clear message if an output slice has the wrong length.
pub(crate) fn check_outputs(z2: &[f64], f: &[f64]) {
    assert_eq!(
        z2.len(),
        N_CHANNELS,
        "truth outputs: z2 must have {N_CHANNELS} elements"
    );
    assert_eq!(
        f.len(),
        N_CHANNELS,
        "truth outputs: f must have {N_CHANNELS} elements"
    );
}

//! The factory of a run: from a validated scenario to everything a run needs, built once.
//!
//! [`Setup::new`] forms the plant blocks `G0, G1, G2` (eq. (1)), the design (36)-(39), the
//! closed loop (12) with `P` and `F`, and the ZOH discretizations of the controller, the
//! numerical substructure and the state sources of law (32). From it come the parts of a
//! run: [`Setup::controller`] (a [`DssController`] of any kind), [`Setup::truth`] (the
//! simulated physical substructure) and [`Setup::signal`] (the excitation). Nothing
//! downstream reads the scenario's sections again.

use nalgebra::DMatrix;

use crate::controller::{
    ControllerKind, ControllerParts, DesignContext, DssController, PartsError,
};
use crate::design::DiscreteController;
use crate::design::{
    ClosedLoop, DesignError, DesignMethod, DiscreteLqgDesign, DssPlant, LqgDesign, MatchingF,
};
use crate::lti::TransferFunction;
use crate::lti::{DiscreteBlock, LtiError, StateSpace, TimeBase};
use crate::model::PlantKind;
use crate::scenario::{Scenario, TfEntry};
use crate::signal::{Excitation, build_signal};
use crate::truth::{PhysicalSubstructure, TruthPlant, build_truth};

use super::components::ComponentRig;
use super::rig::Coupling;

/// Why a scenario could not be turned into a runnable setup.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// A plant block could not be realized.
    #[error("realizing {block}: {source}")]
    Realization {
        /// Which block (`rig`, `tf.g0[1][0]`, ...).
        block: String,
        /// The failure.
        #[source]
        source: LtiError,
    },
    /// The design failed.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The truth model does not fit the plant or is invalid.
    #[error(transparent)]
    Truth(#[from] crate::truth::TruthError),
    /// The excitation could not be built (e.g. a road CSV that cannot be read).
    #[error(transparent)]
    Signal(#[from] crate::signal::SignalError),
    /// `plant = "components"` without a valid `[components]` section (the key path named).
    #[error(transparent)]
    Components(crate::config::ConfigError),
    /// A block of a component plant (numerical substructure, reference structure) could
    /// not be discretized.
    #[error("components: {block}: {source}")]
    ComponentBlock {
        /// Which block.
        block: &'static str,
        /// Why.
        #[source]
        source: LtiError,
    },
    /// The controller could not be built from the design parts.
    #[error(transparent)]
    Controller(#[from] crate::controller::ControllerError),
}

/// Everything derived from a scenario before any controller runs.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The scenario (validated).
    pub(crate) scenario: Scenario,
    /// The DSS blocks.
    pub(crate) plant: DssPlant,
    /// The continuous LQR/Kalman design (the paper's; with `method = "discrete"` it is kept
    /// as the reference the discrete design is compared with).
    pub(crate) design: LqgDesign,
    /// The discrete, delay-aware design (`[design] method = "discrete"`).
    pub(crate) discrete: Option<DiscreteLqgDesign>,
    /// The closed loop (12): continuous for the paper's design, discrete (sampled at the
    /// sample time, with the design's delay) for the discrete one.
    pub(crate) closed_loop: ClosedLoop,
    /// `P` of `Aᵀ P + P A = -I` (discrete loop: `Aᵀ P A - P = -I`).
    pub(crate) p: DMatrix<f64>,
    /// The matching matrix `F` and its residual.
    pub(crate) f: MatchingF,
    /// The controller (39) that runs: the ZOH-discretized continuous design, or the discrete
    /// design's own.
    pub(crate) controller: DiscreteController,
    /// The numerical substructure, ZOH-discretized; inputs `[d; m]` with `m` the measured
    /// interface force (QM) or the control `u` (`tf` plants: `z1 = G1 d - G0 u`).
    pub(crate) numerical: DiscreteBlock,
    /// Observer of (12) for law (32): `x̃' = A x̃ + B_d d + B_u (-u_f) + L_o (y - C x̃)`,
    /// ZOH-discretized with inputs `[d; -u_f; y]` (the discrete loop's Kalman predictor for
    /// the discrete design).
    pub(crate) observer: DiscreteBlock,
    /// The design model (36) driven by `[u; d]`, ZOH-discretized (the discrete design's
    /// delay-augmented plant): the `model-state` option.
    pub(crate) design_model: DiscreteBlock,
    /// The rig-side parts of a component plant (`plant = "components"`): the numerical
    /// substructure as the scenario integrates it, the force delay, the reference structure.
    pub(crate) components: Option<ComponentRig>,
}

impl Setup {
    /// The scenario (validated).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// The DSS blocks.
    pub fn plant(&self) -> &DssPlant {
        &self.plant
    }
    /// The continuous LQR/Kalman design (the paper's; with `method = "discrete"` it is kept
    /// as the reference the discrete design is compared with).
    pub fn design(&self) -> &LqgDesign {
        &self.design
    }
    /// The discrete, delay-aware design (`[design] method = "discrete"`).
    pub fn discrete(&self) -> Option<&DiscreteLqgDesign> {
        self.discrete.as_ref()
    }
    /// The closed loop (12): continuous for the paper's design, discrete (sampled at the
    /// sample time, with the design's delay) for the discrete one.
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.closed_loop
    }
    /// `P` of `Aᵀ P + P A = -I` (discrete loop: `Aᵀ P A - P = -I`).
    pub fn p(&self) -> &DMatrix<f64> {
        &self.p
    }
    /// The matching matrix `F` and its residual.
    pub fn f(&self) -> &MatchingF {
        &self.f
    }
    /// The controller (39) that runs: the ZOH-discretized continuous design, or the discrete
    /// design's own.
    pub fn discrete_controller(&self) -> &DiscreteController {
        &self.controller
    }
    /// The numerical substructure, ZOH-discretized; inputs `[d; m]` with `m` the measured
    /// interface force (QM) or the control `u` (`tf` plants: `z1 = G1 d - G0 u`).
    pub fn numerical(&self) -> &DiscreteBlock {
        &self.numerical
    }
    /// Observer of (12) for law (32): `x̃' = A x̃ + B_d d + B_u (-u_f) + L_o (y - C x̃)`,
    /// ZOH-discretized with inputs `[d; -u_f; y]` (the discrete loop's Kalman predictor for
    /// the discrete design).
    pub fn observer(&self) -> &DiscreteBlock {
        &self.observer
    }
    /// The design model (36) driven by `[u; d]`, ZOH-discretized (the discrete design's
    /// delay-augmented plant): the `model-state` option.
    pub fn design_model(&self) -> &DiscreteBlock {
        &self.design_model
    }
    /// The rig-side parts of a component plant (`plant = "components"`): the numerical
    /// substructure as the scenario integrates it, the force delay, the reference structure.
    pub fn components(&self) -> Option<&ComponentRig> {
        self.components.as_ref()
    }
}

fn tf_matrix(name: &str, m: &[Vec<TfEntry>]) -> Result<StateSpace, SetupError> {
    let mut rows = Vec::with_capacity(m.len());
    for (i, row) in m.iter().enumerate() {
        let mut r = Vec::with_capacity(row.len());
        for (j, e) in row.iter().enumerate() {
            let tf =
                TransferFunction::new(&e.num, &e.den, TimeBase::Continuous).map_err(|source| {
                    SetupError::Realization {
                        block: format!("tf.{name}[{i}][{j}]"),
                        source,
                    }
                })?;
            r.push(tf);
        }
        rows.push(r);
    }
    StateSpace::from_tf_matrix(&rows).map_err(|source| SetupError::Realization {
        block: format!("tf.{name}"),
        source,
    })
}

/// The DSS blocks of a scenario.
pub fn dss_plant(sc: &Scenario) -> Result<DssPlant, SetupError> {
    match sc.plant {
        PlantKind::Qm => {
            let b = sc.rig.blocks().map_err(|source| SetupError::Realization {
                block: "rig".into(),
                source,
            })?;
            Ok(DssPlant::new(b.g0, b.g1, b.g2)?)
        }
        PlantKind::Tf => {
            let tf = sc.tf.as_ref().ok_or_else(|| SetupError::Realization {
                block: "tf".into(),
                source: LtiError::Dimension {
                    what: "tf section",
                    expected: "present".into(),
                    got: "missing".into(),
                },
            })?;
            let g0 = tf_matrix("g0", &tf.g0)?;
            let g1 = tf_matrix("g1", &tf.g1)?;
            let g2 = tf_matrix("g2", &tf.g2)?;
            Ok(DssPlant::new(g0, g1, g2)?)
        }
        PlantKind::Components => {
            let models = component_models(sc)?;
            let (g0, g1, g2) = crate::model::dss_blocks_of(
                &models.numerical,
                models.n_excitations,
                &models.physical,
            )
            .map_err(|source| SetupError::Realization {
                block: "components".into(),
                source,
            })?;
            Ok(DssPlant::new(g0.balance(), g1.balance(), g2.balance())?)
        }
    }
}

fn components_missing() -> SetupError {
    SetupError::Components(crate::config::ConfigError::new(
        "components",
        "is required when plant = \"components\"",
    ))
}

fn component_models(sc: &Scenario) -> Result<crate::scenario::ComponentModels, SetupError> {
    let c = sc.components.as_ref().ok_or_else(components_missing)?;
    c.models()
        .map_err(|e| SetupError::Components(e.within("components")))
}

impl Setup {
    /// Builds the setup of a validated scenario.
    ///
    /// # Errors
    /// [`SetupError`] naming the block or design step that failed.
    ///
    /// # Examples
    /// A scenario from a TOML string (every other key the paper's), its design and one
    /// controller step:
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// use dss_nn::controller::StepStatus;
    /// use dss_nn::scenario::Scenario;
    /// use dss_nn::controller::ControllerKind;
    /// use dss_nn::sim::Setup;
    ///
    /// let sc = Scenario::from_toml_str("[design]\nlqr_r = 0.02\n", "my.toml")?;
    /// assert_eq!(sc.name, "my"); // named after the origin's file stem
    /// let setup = Setup::new(&sc)?;
    /// let mut ctrl = setup.controller(ControllerKind::Lqr)?;
    /// let (mut u, mut uf) = ([0.0; 2], [0.0; 2]);
    /// assert!(matches!(ctrl.step(&[0.0; 2], &[0.0; 2], &mut u, &mut uf), StepStatus::Ok));
    /// assert_eq!((u, uf), ([0.0; 2], [0.0; 2])); // at rest, no excitation: no command
    /// // a DSS error y1 = 0.1 mm: the feedback K_y (strictly proper: one sample later) acts,
    /// // the LQR adds no u_f
    /// for _ in 0..2 {
    ///     assert!(matches!(ctrl.step(&[0.0; 2], &[1e-4, 0.0], &mut u, &mut uf), StepStatus::Ok));
    /// }
    /// assert!(u.iter().any(|v| *v != 0.0) && u.iter().all(|v| v.is_finite()));
    /// assert_eq!(uf, [0.0; 2]);
    /// let signal = setup.signal()?; // the paper's chirp, 20 s
    /// assert_eq!(signal.duration(), 20.0);
    /// # Ok(())
    /// # }
    /// ```
    pub fn new(sc: &Scenario) -> Result<Self, SetupError> {
        Self::with_plant(sc, dss_plant(sc)?)
    }

    /// Builds the setup for a given realization of the plant blocks (e.g. a similarity
    /// transform of [`dss_plant`]'s); everything else comes from the scenario.
    ///
    /// # Errors
    /// [`SetupError`] naming the design step that failed.
    pub fn with_plant(sc: &Scenario, plant: DssPlant) -> Result<Self, SetupError> {
        let ts = sc.sample_time;
        let design = LqgDesign::new(&plant, &sc.design)?;
        let discrete = match sc.design.method {
            DesignMethod::Continuous => None,
            DesignMethod::Discrete => Some(DiscreteLqgDesign::new(&plant, &sc.design, ts)?),
        };
        let closed_loop = match &discrete {
            None => ClosedLoop::new(&design)?,
            Some(dd) => dd.closed_loop()?,
        };
        let p = closed_loop.lyapunov_p(None)?;
        let f = closed_loop.matching_f(&p, &sc.nn.f)?;
        let controller = match &discrete {
            None => design.discretize(ts)?,
            Some(dd) => dd.controller(),
        };
        // continuous blocks are ZOH-discretized; discrete ones (the discrete design's) are
        // taken as they are
        let disc = |what: &'static str, sys: &StateSpace| match sys.time() {
            TimeBase::Continuous => DiscreteBlock::zoh(sys, ts).map_err(DesignError::lti(what)),
            TimeBase::Discrete { .. } => {
                let (a, b, c, d) = sys.clone().into_parts();
                Ok(DiscreteBlock::from_matrices(a, b, c, d))
            }
        };
        // the continuous numerical substructure, and a component plant's rig parts from the
        // same validated models
        let (numerical_ct, components) = match (sc.plant, &sc.components) {
            (PlantKind::Qm, _) => (
                sc.rig.wheels().map_err(|source| SetupError::Realization {
                    block: "rig (wheels)".into(),
                    source,
                })?,
                None,
            ),
            (PlantKind::Tf, _) => (
                plant
                    .g1()
                    .concat_inputs(&plant.g0().negate())
                    .map_err(DesignError::lti("numerical substructure [G1, -G0]"))?,
                None,
            ),
            (PlantKind::Components, c) => {
                let models = component_models(sc)?;
                let rig = match c {
                    Some(c) => Some(ComponentRig::from_models(c, &models, ts)?),
                    None => None,
                };
                (models.numerical, rig)
            }
        };
        let numerical = disc("numerical substructure discretization", &numerical_ct)?;
        let observer = disc(
            "observer of (12) discretization",
            &closed_loop.observer(&sc.design)?,
        )?;
        let model = match &discrete {
            None => design.design_model()?,
            Some(dd) => dd.design_model()?,
        };
        let design_model = disc("design model (36) discretization", &model)?;

        Ok(Self {
            scenario: sc.clone(),
            plant,
            design,
            discrete,
            closed_loop,
            p,
            f,
            controller,
            numerical,
            observer,
            design_model,
            components,
        })
    }
}

impl Setup {
    /// The controller `kind`: the discretized controller (39), and for the NN kinds the
    /// compensator with the scenario's basis, law, `F` and weight bound (the composite law
    /// with the strut-velocity model of the QM when it has velocity channels); for law (32)
    /// the state source chosen by `nn.state_estimate`. It is
    /// [`controller_parts`](Self::controller_parts) built.
    ///
    /// # Errors
    /// [`SetupError::Controller`] when the compensator cannot be built (invalid basis or law
    /// parameters, sizes of `F`) or the parts do not fit.
    pub fn controller(&self, kind: ControllerKind) -> Result<DssController, SetupError> {
        Ok(self.controller_parts(kind)?.build()?)
    }

    /// The design parts of the controller `kind` as data (what [`Setup::controller`] builds
    /// and what an export writes). For the composite law the regressor filter `G_yu` is
    /// designed here (minimal realization, balanced truncation, ZOH, Schur form) and the
    /// strut-velocity model discretized.
    ///
    /// # Errors
    /// As [`Setup::controller`].
    pub fn controller_parts(&self, kind: ControllerKind) -> Result<ControllerParts, SetupError> {
        let sc = &self.scenario;
        let ctx = DesignContext {
            closed_loop: &self.closed_loop,
            linear: &self.controller,
            f: &self.f.f,
            observer: &self.observer,
            design_model: &self.design_model,
            nn: &sc.nn,
            qm_rig: (sc.plant == PlantKind::Qm).then_some(&sc.rig),
            ts: sc.sample_time,
            true_state: sc.check_state_estimate(),
            guard: self.guard_parts()?,
        };
        kind.spec().parts(&ctx).map_err(|e| match e {
            PartsError::Design(e) => SetupError::Design(e),
            PartsError::Controller(e) => SetupError::Controller(e),
        })
    }

    /// The guard of the adaptive kinds (`[nn.guard]`, `None` when it is off): the l1 gains of
    /// the nominal closed-loop channels from `u_f` to the actuator's displacement `x = C_2 x_2`
    /// and velocity `ẋ = C_2 A_2 x_2 + C_2 B_2 u` (`G2`'s realization in (36),
    /// `u = -K x̂ + u_f`), ZOH-sampled, with the truth's stroke and velocity limits and the
    /// LVDT's noise.
    ///
    /// # Errors
    /// [`SetupError::Design`] for a discrete design (the channels are formed on the
    /// continuous loop) or a failed discretization; [`SetupError::Controller`] from the
    /// guard's filter.
    pub fn guard_parts(&self) -> Result<Option<crate::nn::GuardParts>, SetupError> {
        let sc = &self.scenario;
        if !sc.nn.guard.enabled {
            return Ok(None);
        }
        let cl = &self.closed_loop;
        if cl.time_base != TimeBase::Continuous {
            return Err(SetupError::Controller(
                crate::controller::ControllerError::Nn(crate::nn::NnError::Config(
                    crate::config::ConfigError::new(
                        "nn.guard.enabled",
                        "the l1 gains of u_f -> x are formed on the continuous design's loop \
                         (design.method = \"continuous\")",
                    ),
                )),
            ));
        }
        let ts = sc.sample_time;
        let g2 = self.plant.g2();
        let [n0, n1, n2] = self.plant.augmented().block_sizes;
        let (n, nx) = (cl.n_plant, cl.n_states());
        let (ny, nu) = (g2.n_outputs(), g2.n_inputs());
        let (c2, a2, b2) = (g2.c(), g2.a(), g2.b());
        let c2b2 = c2 * b2;
        let mut c = DMatrix::zeros(2 * ny, nx);
        c.view_mut((0, n0 + n1), (ny, n2)).copy_from(c2);
        c.view_mut((ny, n0 + n1), (ny, n2)).copy_from(&(c2 * a2));
        c.view_mut((ny, n), (ny, nx - n))
            .copy_from(&(-(&c2b2 * self.design.k())));
        let mut d = DMatrix::zeros(2 * ny, nu);
        d.view_mut((ny, 0), (ny, nu)).copy_from(&c2b2);
        let sys = StateSpace::new(cl.a.clone(), -&cl.b_u, c, d, TimeBase::Continuous)
            .and_then(|s| s.c2d(ts, crate::lti::Discretization::Zoh))
            .map_err(DesignError::lti("nn.guard: channels u_f -> x, ẋ"))?;
        let (ad, bd, cd, dd) = sys.into_parts();
        let samples = (30.0 / ts).ceil() as usize;
        let gain = |rows: std::ops::Range<usize>| {
            let c = cd.rows(rows.start, rows.len()).into_owned();
            let d = dd.rows(rows.start, rows.len()).into_owned();
            crate::nn::l1_gain(&ad, &bd, &c, &d, samples)
        };
        let gains = (gain(0..ny), gain(ny..2 * ny));
        let limits = match &sc.truth {
            crate::truth::TruthConfig::ServoHydraulic(t) => (t.stroke_limit, t.velocity_limit),
            other => {
                let (s, v) = other.spec().actuator_limits(0);
                (s.unwrap_or(f64::INFINITY), v.unwrap_or(f64::INFINITY))
            }
        };
        let parts = crate::nn::GuardParts::new(
            &sc.nn.guard,
            &cl.a,
            &cl.b_u,
            &cl.c,
            cl.time_base,
            ts,
            gains,
            limits,
            sc.sensors.lvdt_std(ts),
        )
        .map_err(crate::controller::ControllerError::Nn)?;
        Ok(Some(parts))
    }

    /// The truth model of the scenario: `paper-linear` / `rigid-body` for the QM rig,
    /// `dss-linear` (the plant's own `G2`) for a `tf` plant.
    ///
    /// # Errors
    /// [`SetupError::Truth`] naming the truth section when the model does not fit the plant
    /// or is invalid.
    pub fn truth(&self) -> Result<Box<dyn PhysicalSubstructure>, SetupError> {
        self.truth_of(&self.scenario)
    }

    /// The truth model of another scenario `sc` (its `truth`, `sensors`, `rig` and sample
    /// time) for this setup's plant: a sweep sample's perturbed rig under the nominal design.
    ///
    /// # Errors
    /// As [`Setup::truth`].
    pub fn truth_of(&self, sc: &Scenario) -> Result<Box<dyn PhysicalSubstructure>, SetupError> {
        let plant = match sc.plant {
            PlantKind::Qm => TruthPlant::Qm(&sc.rig),
            PlantKind::Tf => TruthPlant::Dss(self.plant.g2()),
            PlantKind::Components => match &sc.components {
                Some(c) => TruthPlant::ServoHydraulic {
                    params: &c.transfer,
                    specimen: &c.specimen,
                },
                None => return Err(components_missing()),
            },
        };
        Ok(build_truth(&sc.truth, &sc.sensors, plant, sc.sample_time)?)
    }

    /// The excitation of the scenario; a relative path (a road CSV, a ground-motion record)
    /// is resolved against [`Scenario::base_dir`]: the scenario file's directory for a
    /// loaded scenario, for the library as for the CLI.
    ///
    /// # Errors
    /// [`SetupError::Signal`] when the signal cannot be built (e.g. a missing road file,
    /// named with the path it was looked for at).
    pub fn signal(&self) -> Result<Box<dyn Excitation>, SetupError> {
        Ok(build_signal(
            &self.scenario.signal,
            self.scenario.base_dir(),
        )?)
    }

    /// What the numerical substructure receives besides `d`: the measured interface force
    /// (QM) or the control `u` (`tf` plants, `z1 = G1 d - G0 u`).
    pub fn coupling(&self) -> Coupling {
        match self.scenario.plant {
            PlantKind::Qm | PlantKind::Components => Coupling::Force,
            PlantKind::Tf => Coupling::Control,
        }
    }

    /// Whether runs of this setup have a reference structure (and so the criteria J1-J9).
    pub fn has_reference(&self) -> bool {
        self.components
            .as_ref()
            .is_some_and(|c| c.reference.is_some())
    }

    /// The rig-side parts of another scenario `sc` of this setup's component plant (a sweep
    /// sample: its specimen also changes the numerical substructure, the design stays
    /// nominal); `None` for the other plants.
    ///
    /// # Errors
    /// [`SetupError::Components`] naming the `components` key that is invalid,
    /// [`SetupError::ComponentBlock`] when a block cannot be discretized.
    pub fn component_rig_of(&self, sc: &Scenario) -> Result<Option<ComponentRig>, SetupError> {
        match (&sc.components, sc.plant) {
            (Some(c), PlantKind::Components) => Ok(Some(ComponentRig::new(c, sc.sample_time)?)),
            _ => Ok(None),
        }
    }
}

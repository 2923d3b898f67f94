//! From a validated scenario to everything a run needs: plant blocks, design (36)-(39),
//! closed loop (12) with `P` and `F`, the discretized controller and numerical substructure.

use nalgebra::DMatrix;

use crate::design::DiscreteController;
use crate::design::{ClosedLoop, DesignError, DssPlant, LqgDesign, MatchingF};
use crate::lti::poly::TransferFunction;
use crate::lti::riccati::lqe;
use crate::lti::{LtiError, StateSpace, TimeBase};
use crate::scenario::{PlantKind, Scenario, TfEntry};

use crate::lti::DiscreteBlock;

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
    #[error("truth: {0}")]
    Truth(String),
}

/// Everything derived from a scenario before any controller runs.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The scenario (validated).
    pub scenario: Scenario,
    /// The DSS blocks.
    pub plant: DssPlant,
    /// The LQR/Kalman design.
    pub design: LqgDesign,
    /// The closed loop (12).
    pub closed_loop: ClosedLoop,
    /// `P` of `Aᵀ P + P A = -I`.
    pub p: DMatrix<f64>,
    /// The matching matrix `F` and its residual.
    pub f: MatchingF,
    /// The ZOH-discretized controller (39).
    pub controller: DiscreteController,
    /// The numerical substructure, ZOH-discretized; inputs `[d; m]` with `m` the measured
    /// interface force (QM) or the control `u` (`tf` plants: `z1 = G1 d - G0 u`).
    pub numerical: DiscreteBlock,
    /// Continuous observer of (12) for law (32): `x̃' = A x̃ + B_d d + B_u (-u_f) + L_o (y - C x̃)`,
    /// ZOH-discretized with inputs `[d; -u_f; y]`.
    pub observer: DiscreteBlock,
    /// The design model (36) driven by `[u; d]`, ZOH-discretized (the `true-state` option).
    pub design_model: DiscreteBlock,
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
    }
}

impl Setup {
    /// Builds the setup of a validated scenario.
    ///
    /// # Errors
    /// [`SetupError`] naming the block or design step that failed.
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
        let closed_loop = ClosedLoop::new(&design)?;
        let p = closed_loop.lyapunov_p(None)?;
        let f = closed_loop.matching_f(&p, &sc.nn.f)?;
        let controller = design.discretize(ts)?;
        let disc = |what: &'static str, sys: &StateSpace| {
            DiscreteBlock::zoh(sys, ts).map_err(DesignError::lti(what))
        };
        let numerical_ct = match sc.plant {
            PlantKind::Qm => sc.rig.wheels().map_err(|source| SetupError::Realization {
                block: "rig (wheels)".into(),
                source,
            })?,
            PlantKind::Tf => plant
                .g1()
                .concat_inputs(&plant.g0().negate())
                .map_err(DesignError::lti("numerical substructure [G1, -G0]"))?,
        };
        let numerical = disc("numerical substructure discretization", &numerical_ct)?;

        // Observer of (12): process noise through B_u (where (15) puts the uncertainty).
        let cl = &closed_loop;
        let (nx, nu, nd, ny) = (cl.nstates(), cl.b_u.ncols(), cl.b_d.ncols(), cl.c.nrows());
        let w = &sc.design;
        let obs = lqe(
            &cl.a,
            &cl.b_u,
            &cl.c,
            &(DMatrix::identity(nu, nu) * w.kalman_qn),
            &(DMatrix::identity(ny, ny) * w.kalman_rn),
        )
        .map_err(DesignError::Kalman)?;
        let mut bo = DMatrix::zeros(nx, nd + nu + ny);
        bo.view_mut((0, 0), (nx, nd)).copy_from(&cl.b_d);
        bo.view_mut((0, nd), (nx, nu)).copy_from(&cl.b_u);
        bo.view_mut((0, nd + nu), (nx, ny)).copy_from(&obs.l);
        let obs_ct = StateSpace::new(
            &cl.a - &obs.l * &cl.c,
            bo,
            DMatrix::identity(nx, nx),
            DMatrix::zeros(nx, nd + nu + ny),
            TimeBase::Continuous,
        )
        .map_err(DesignError::lti("observer of (12)"))?;
        let observer = disc("observer of (12) discretization", &obs_ct)?;

        let aug = design.augmented();
        let n = aug.nstates();
        let mut bm = DMatrix::zeros(n, nu + nd);
        bm.view_mut((0, 0), (n, nu)).copy_from(&aug.b_u);
        bm.view_mut((0, nu), (n, nd)).copy_from(&aug.b_d);
        let model_ct = StateSpace::new(
            aug.a.clone(),
            bm,
            DMatrix::identity(n, n),
            DMatrix::zeros(n, nu + nd),
            TimeBase::Continuous,
        )
        .map_err(DesignError::lti("design model (36)"))?;
        let design_model = disc("design model (36) discretization", &model_ct)?;

        Ok(Self {
            scenario: sc.clone(),
            plant,
            design,
            closed_loop,
            p,
            f,
            controller,
            numerical,
            observer,
            design_model,
        })
    }
}

/// Builds the truth model of a scenario: `paper-linear` / `rigid-body` for the QM rig,
/// `dss-linear` (the plant's own `G2`) for a `tf` plant.
///
/// # Errors
/// A message naming the truth section when the model does not fit the plant or is invalid.
pub fn build_truth(
    sc: &Scenario,
    setup: &Setup,
) -> Result<Box<dyn crate::truth::PhysicalSubstructure>, SetupError> {
    use crate::truth::TruthConfig;
    match (&sc.truth, sc.plant) {
        (TruthConfig::DssLinear, PlantKind::Tf) => Ok(Box::new(
            super::linear_truth::LinearTruth::new(setup.plant.g2(), &sc.sensors, sc.sample_time)
                .map_err(DesignError::lti("dss-linear truth discretization"))?,
        )),
        (TruthConfig::DssLinear, PlantKind::Qm) => Err(SetupError::Truth(
            "`truth.model = \"dss-linear\"` needs `plant = \"tf\"`; the QM rig uses \"paper-linear\" or \"rigid-body\"".into(),
        )),
        (_, PlantKind::Tf) => Err(SetupError::Truth(
            "a `plant = \"tf\"` scenario needs `truth.model = \"dss-linear\"`".into(),
        )),
        (cfg, PlantKind::Qm) => crate::truth::build_truth(cfg, &sc.sensors, &sc.rig, sc.sample_time)
            .map_err(|e| SetupError::Truth(e.to_string())),
    }
}

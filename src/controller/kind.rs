//! Which controller runs, and where law (32) takes the closed-loop state from: the names a
//! scenario's `controllers = [...]` and `nn.state_estimate` use.

use serde::{Deserialize, Serialize};

/// The controllers a scenario can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// LQR/Kalman 2-DOF controller alone, eq. (2).
    Lqr,
    /// LQR plus NN compensator with the e-modification law (18), Theorem 1.
    LqrNnEmod,
    /// LQR plus NN compensator with the parameter-error law (32), Theorem 2.
    LqrNnParamError,
    /// LQR plus the filtered-regressor composite law (beyond the paper, [`crate::nn::CompositeCompensator`]).
    LqrNnComposite,
    /// The vRTHS benchmark's baseline: PI on the tracking error plus a phase lead on the
    /// target, Tustin ([`crate::controller::PiLead`]); not a [`crate::controller::DssController`].
    PiLead,
    /// A reference row, simulation only: a perfect transfer system (the specimen follows the
    /// numerical substructure's interface displacement exactly), component plants only.
    Ideal,
}

impl ControllerKind {
    /// The id used in file names and tables.
    pub fn id(&self) -> &'static str {
        match self {
            ControllerKind::Lqr => "lqr",
            ControllerKind::LqrNnEmod => "lqr-nn-emod",
            ControllerKind::LqrNnParamError => "lqr-nn-param-error",
            ControllerKind::LqrNnComposite => "lqr-nn-composite",
            ControllerKind::PiLead => "pi-lead",
            ControllerKind::Ideal => "ideal",
        }
    }
}

/// Where law (32) takes the closed-loop state `x = [x_p; x̂]` of (12) from (`x_p`: the
/// state of the design model (36), `x̂`: the controller's (39)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StateEstimate {
    /// Implementable: a dedicated observer of (12) driven by `d`, `-u_f` and the measured `y`.
    #[default]
    Observer,
    /// Implementable: `x_p` from the design model (36) run open loop on `[u; d]` (the
    /// controller knows both), `x̂` the controller's own state. It equals the true state of
    /// (12) only as far as the rig is the design model.
    ModelState,
    /// Simulation only: `x_p` read from the simulated rig every sample, where the rig's
    /// state determines the state of (36): a `plant = "tf"` DSS with the `dss-linear`
    /// truth, whose numerical substructure holds the realizations of `G1` and `G0` as
    /// separate states and whose truth is the realization of `G2` (see
    /// [`crate::sim::rig::SimRig::plant_state`]). Refused elsewhere (`nn.state_estimate`).
    TrueState,
}

impl ControllerKind {
    /// Every kind a [`crate::controller::DssController`] implements (what an export and the C
    /// ABI can hold), in the order of the scenario defaults.
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::Lqr,
        ControllerKind::LqrNnEmod,
        ControllerKind::LqrNnParamError,
        ControllerKind::LqrNnComposite,
    ];

    /// The DSS controller kind whose [`id`](Self::id) is `id` (`None` for an unknown id and
    /// for the rows that are not DSS controllers, `pi-lead` and `ideal`).
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.id() == id)
    }

    /// Whether the kind is a [`crate::controller::DssController`] (the LQR/Kalman 2-DOF
    /// controller with or without a compensator).
    pub fn is_dss(&self) -> bool {
        Self::ALL.contains(self)
    }
}

//! Where law (32) takes the closed-loop state from: the names of `nn.state_estimate`.

use serde::{Deserialize, Serialize};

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
    /// [`crate::sim::SimRig::plant_state`]). Refused elsewhere (`nn.state_estimate`).
    TrueState,
}

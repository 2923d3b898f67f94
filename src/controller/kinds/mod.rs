//! The controller kinds a scenario's `controllers = [...]` names, each one unit: everything
//! that varies by kind lives in the kind's own file behind [`ControllerSpec`] (its id and
//! title, the colour and dash of its curves, whether it is a DSS controller that can be
//! exported, which plant and `[nn]` settings it fits, its share of the work estimate, its
//! warnings, its design parts and the loop that runs it), and [`ControllerKind`] is generated
//! from one registration list below.
//!
//! Adding a kind: a file here implementing [`ControllerSpec`] (with its `ID`), one line in
//! the `kinds!` list, and for a new adaptive law its compensator in [`crate::nn`]. Every
//! other part of the crate asks the kind's spec, so a forgotten piece is a compile error
//! (the trait's required methods) or a failing test (`tests/system/kinds.rs` and the unit tests here), never a
//! wildcard match arm.

mod ats;
mod composite;
mod emod;
mod ideal;
mod inverse;
mod lqr;
mod paper;
mod param_error;
mod pi_lead;

use nalgebra::DMatrix;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{ControllerError, ControllerParts, StateEstimate};
use crate::config::ConfigError;
use crate::design::{ClosedLoop, DesignError, DiscreteController};
use crate::lti::DiscreteBlock;
use crate::model::PlantKind;
use crate::model::QmParams;

use super::NnSection;

/// Which loop runs a kind in a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopKind {
    /// A [`DssController`](super::DssController) from the kind's design parts.
    Dss,
    /// The vRTHS benchmark's PI + lead baseline ([`PiLead`](super::PiLead)).
    PiLead,
    /// A perfect transfer system (no controller): the reference row of a component plant.
    Ideal,
    /// The adaptive time series compensator ([`Ats`](super::Ats)) on the target's state,
    /// which the simulated rig of a component plant gives.
    Ats,
}

/// The channel and state counts a kind's work estimate scales with (as `f64`: the
/// estimate multiplies them with sample counts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkDims {
    /// Excitation channels `nd`.
    pub nd: f64,
    /// DSS outputs `ny`.
    pub ny: f64,
    /// Control channels `nu`.
    pub nu: f64,
    /// States of the augmented system (36) (and of the controller (39)).
    pub n_aug: f64,
    /// States of the closed loop (12).
    pub n_cl: f64,
}

/// One item of a kind's work estimate: what it holds (bytes) and computes (flop over `n`
/// samples), with the scenario key that sets its size.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkItem {
    /// The key to lower (`nn.basis.taps`, ...).
    pub key: String,
    /// What the item is, for the message.
    pub what: String,
    /// Bytes held.
    pub bytes: f64,
    /// Flop over the run.
    pub flop: f64,
}

/// What a kind's design parts are made from: the design of a [`Setup`](crate::sim::Setup)
/// and the scenario's `[nn]` section.
#[derive(Debug, Clone)]
pub struct DesignContext<'a> {
    /// The closed loop (12).
    pub closed_loop: &'a ClosedLoop,
    /// The discretized controller (39) that runs.
    pub linear: &'a DiscreteController,
    /// `F` of laws (18) and (32) (`nu x ny`).
    pub f: &'a DMatrix<f64>,
    /// The observer of (12) (the `observer` state source of law (32)).
    pub observer: &'a DiscreteBlock,
    /// The design model (36) (the `model-state` source of law (32)).
    pub design_model: &'a DiscreteBlock,
    /// The `[nn]` section.
    pub nn: &'a NnSection,
    /// The QM rig's parameters when the plant is the QM rig (the strut-velocity model of the
    /// composite law's velocity channels), else `None`.
    pub qm_rig: Option<&'a QmParams>,
    /// Sample period, s.
    pub ts: f64,
    /// Whether the simulation-only `true-state` source may be used here (the scenario's
    /// check of `nn.state_estimate`).
    pub true_state: Result<(), ConfigError>,
    /// The guard of the adaptive kinds (`[nn.guard] enabled`), designed for this loop.
    pub guard: Option<crate::nn::GuardParts>,
}

/// Why a kind's design parts could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PartsError {
    /// A design step (the coordinates of law (32)).
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The compensator or the parts.
    #[error(transparent)]
    Controller(#[from] ControllerError),
}

/// Everything that varies by controller kind.
pub trait ControllerSpec: Sync {
    /// The id in scenarios, file names and tables (`lqr-nn-emod`).
    fn id(&self) -> &'static str;
    /// A readable name for titles and legends.
    fn title(&self) -> &'static str;
    /// Colour (RGB) and dash of the kind's curves, the same in every figure.
    fn style(&self) -> ((u8, u8, u8), bool);
    /// The paper's figure the compensation figure corresponds to (`" (paper Fig. 9)"`), or `""`.
    fn paper_figure(&self) -> &'static str {
        ""
    }
    /// The loop that runs it.
    fn loop_kind(&self) -> LoopKind;
    /// Whether the LQR/Kalman controller carries an NN compensator (a DSS kind only).
    fn compensated(&self) -> bool {
        false
    }
    /// Whether the kind fits the plant and the `[nn]` section.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the key that does not fit.
    fn check(&self, _plant: PlantKind, _nn: &NnSection) -> Result<(), ConfigError> {
        Ok(())
    }
    /// Warnings for an excitation whose peak is `peak_d` (SI: m, or m/s² for a ground
    /// acceleration, as `quantity` says): `(key, message)`.
    fn lint(
        &self,
        _nn: &NnSection,
        _peak_d: f64,
        _quantity: crate::signal::ExcitationQuantity,
    ) -> Vec<(String, String)> {
        Vec::new()
    }
    /// The kind's own memory and work over `n` samples (the samples themselves, the
    /// controller (39) and the rig are counted by the caller).
    fn work(&self, _nn: &NnSection, _d: &WorkDims, _n: f64) -> Vec<WorkItem> {
        Vec::new()
    }
    /// The design parts of a [`LoopKind::Dss`] kind.
    ///
    /// # Errors
    /// [`PartsError`]; a [`ControllerError::Parts`] for a kind that has none.
    fn parts(&self, ctx: &DesignContext<'_>) -> Result<ControllerParts, PartsError>;
}

/// The error of [`ControllerSpec::parts`] for a kind that is not a DSS controller.
fn no_parts(id: &'static str) -> PartsError {
    ControllerError::Parts {
        kind: id,
        problem: "not an LQR/Kalman 2-DOF controller: it has no design parts (run it with \
                  `dss-nn run`; it cannot be exported)"
            .into(),
    }
    .into()
}

/// Generates [`ControllerKind`] and its registry from `Variant => module` lines; each
/// module defines `ID` and `SPEC`.
macro_rules! kinds {
    ($($(#[$doc:meta])* $variant:ident => $module:ident,)+) => {
        /// The controllers a scenario can run (the registry of `controller/kinds/`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum ControllerKind {
            $($(#[$doc])* $variant,)+
        }

        impl ControllerKind {
            /// Every kind, in registration order.
            pub const ALL: &'static [ControllerKind] = &[$(ControllerKind::$variant,)+];
            /// Every kind's id, in registration order.
            pub const IDS: &'static [&'static str] = &[$($module::ID,)+];

            /// The kind's spec: everything that varies by kind.
            pub fn spec(self) -> &'static dyn ControllerSpec {
                match self {
                    $(ControllerKind::$variant => &$module::SPEC,)+
                }
            }

            /// The id used in scenarios, file names and tables.
            pub const fn id(self) -> &'static str {
                match self {
                    $(ControllerKind::$variant => $module::ID,)+
                }
            }

            /// Whether the kind is a DSS controller (LQR/Kalman 2-DOF, with or without a
            /// compensator): what an export and the C ABI hold.
            pub const fn is_dss(self) -> bool {
                match self {
                    $(ControllerKind::$variant => $module::DSS,)+
                }
            }
        }
    };
}

kinds! {
    /// LQR/Kalman 2-DOF controller alone, eq. (2).
    Lqr => lqr,
    /// LQR plus NN compensator with the e-modification law (18), Theorem 1.
    LqrNnEmod => emod,
    /// LQR plus NN compensator with the parameter-error law (32), Theorem 2.
    LqrNnParamError => param_error,
    /// LQR plus the filtered-regressor composite law (beyond the paper,
    /// [`crate::nn::CompositeCompensator`]).
    LqrNnComposite => composite,
    /// The vRTHS benchmark's baseline: PI on the tracking error plus a phase lead on the
    /// target, Tustin ([`crate::controller::PiLead`]); not a [`crate::controller::DssController`].
    PiLead => pi_lead,
    /// A reference row, simulation only: a perfect transfer system (the specimen follows the
    /// numerical substructure's interface displacement exactly), component plants only.
    Ideal => ideal,
    /// The adaptive time series compensator (Chae et al. 2013), the field's adaptive
    /// baseline: an inverse model of the transfer system on the target's state, identified
    /// online ([`crate::controller::Ats`]); simulation only, component plants only.
    Ats => ats,
    /// LQR plus the adaptive inverse compensator on the target state (beyond the paper,
    /// [`crate::nn::InverseCompensator`]), component plants only.
    LqrNnInverse => inverse,
}

const fn dss_count() -> usize {
    let (mut n, mut i) = (0, 0);
    while i < ControllerKind::ALL.len() {
        if ControllerKind::ALL[i].is_dss() {
            n += 1;
        }
        i += 1;
    }
    n
}

impl ControllerKind {
    /// The DSS kinds (what an export and the C ABI can hold), in registration order: the
    /// scenario defaults' order.
    pub const DSS: [ControllerKind; dss_count()] = {
        let mut out = [ControllerKind::Lqr; dss_count()];
        let (mut n, mut i) = (0, 0);
        while i < ControllerKind::ALL.len() {
            if ControllerKind::ALL[i].is_dss() {
                out[n] = ControllerKind::ALL[i];
                n += 1;
            }
            i += 1;
        }
        out
    };

    /// The kind whose [`id`](Self::id) is `id` (any kind; `None` for an unknown id).
    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.id() == id)
    }

    /// The DSS kind whose id is `id`.
    ///
    /// # Errors
    /// A message naming `id` and the DSS ids for an unknown id or a kind that is not a DSS
    /// controller (`pi-lead`, `ideal`, `ats`).
    pub fn dss_from_id(id: &str) -> Result<Self, String> {
        Self::from_id(id).filter(|k| k.is_dss()).ok_or_else(|| {
            let ids: Vec<_> = Self::DSS.iter().map(|k| k.id()).collect();
            format!(
                "unknown controller id `{id}`, expected one of {}",
                ids.join(", ")
            )
        })
    }
}

impl Serialize for ControllerKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.id())
    }
}

impl<'de> Deserialize<'de> for ControllerKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = ControllerKind;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a controller id")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ControllerKind, E> {
                ControllerKind::from_id(v).ok_or_else(|| E::unknown_variant(v, ControllerKind::IDS))
            }
        }
        d.deserialize_str(Visitor)
    }
}

/// The state source of law (32) from the context's `nn.state_estimate`.
fn state_source(ctx: &DesignContext<'_>) -> Result<super::SourceParts, PartsError> {
    use super::SourceParts;
    Ok(match ctx.nn.state_estimate {
        StateEstimate::Observer => SourceParts::Observer(ctx.observer.clone()),
        StateEstimate::ModelState => SourceParts::ModelState(ctx.design_model.clone()),
        StateEstimate::TrueState => {
            ctx.true_state
                .clone()
                .map_err(|e| ControllerError::Nn(crate::nn::NnError::Config(e)))?;
            SourceParts::TrueState {
                n_plant: ctx.design_model.n_states(),
            }
        }
    })
}

/// The parts of a kind without compensator or with one, from the context.
fn parts_of(
    kind: ControllerKind,
    ctx: &DesignContext<'_>,
    compensator: Option<super::CompensatorParts>,
    source: Option<super::SourceParts>,
) -> ControllerParts {
    let compensated = compensator.is_some();
    ControllerParts {
        kind,
        linear: ctx.linear.clone(),
        compensator,
        weight_bound: ctx.nn.weight_bound,
        guard: if compensated { ctx.guard.clone() } else { None },
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_specs_and_dss_list_agree() {
        for (i, &k) in ControllerKind::ALL.iter().enumerate() {
            assert_eq!(k.spec().id(), k.id());
            assert_eq!(ControllerKind::IDS[i], k.id());
            assert_eq!(ControllerKind::from_id(k.id()), Some(k));
            assert_eq!(k.is_dss(), k.spec().loop_kind() == LoopKind::Dss);
        }
        assert_eq!(
            ControllerKind::DSS.map(ControllerKind::id),
            [
                "lqr",
                "lqr-nn-emod",
                "lqr-nn-param-error",
                "lqr-nn-composite",
                "lqr-nn-inverse"
            ]
        );
        assert!(ControllerKind::dss_from_id("pi-lead").is_err());
        let e = ControllerKind::dss_from_id("pid").unwrap_err();
        assert!(e.contains("`pid`") && e.contains("lqr-nn-composite"), "{e}");
    }

    #[test]
    fn serde_uses_the_ids() {
        #[derive(Debug, Deserialize, Serialize)]
        struct C {
            c: Vec<ControllerKind>,
        }
        let c: C = toml::from_str("c = [\"lqr\", \"ideal\"]").unwrap();
        assert_eq!(c.c, [ControllerKind::Lqr, ControllerKind::Ideal]);
        assert_eq!(
            toml::to_string(&c).unwrap().trim(),
            "c = [\"lqr\", \"ideal\"]"
        );
        let e = toml::from_str::<C>("c = [\"pid\"]")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("unknown variant `pid`, expected one of `lqr`, `lqr-nn-emod`"),
            "{e}"
        );
    }
}

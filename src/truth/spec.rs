//! What varies by truth model, behind one trait: every `[truth]` model's configuration
//! implements [`TruthSpec`] in its own file, and [`TruthConfig`](super::TruthConfig) is
//! generated from one registration list (`truth/models.rs`). Which model fits which plant is
//! stated once, by [`TruthSpec::plant`], and [`fits`] words the refusal for the scenario's
//! check and for [`build_truth`](super::build_truth) alike.

use crate::config::ConfigError;
use crate::config::slot::SlotResult;
use crate::model::PlantKind;
use crate::model::QmParams;

use super::{PhysicalSubstructure, SensorConfig, TruthConfig, TruthError, TruthPlant};

/// Everything that varies by truth model.
pub trait TruthSpec {
    /// The model's name as a scenario file spells it (`truth.model`).
    fn model(&self) -> &'static str;

    /// The plant the model simulates the physical substructure of.
    fn plant(&self) -> PlantKind;

    /// What the model is for its plant, in the refusal of another model (`"the plant's own
    /// G2"`); `""` when several models fit the plant.
    fn role(&self) -> &'static str {
        ""
    }

    /// Checks every value; key paths relative to the truth section.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the key.
    fn validate(&self) -> Result<(), ConfigError>;

    /// One line for reports, e.g. `rigid-body truth: body mass x1.1, ..., 8 RK4 substeps`.
    fn summary(&self) -> String;

    /// The model's items of the resource estimate for `runs` runs of `n` samples with `nu`
    /// control channels: key, what, bytes, flop.
    fn work(&self, runs: f64, n: f64, nu: f64) -> Vec<(&'static str, String, f64, f64)>;

    /// The key paths (`truth.` included) a sweep may sample.
    fn sweep_paths(&self) -> &'static [&'static str] {
        &[]
    }

    /// The value at `field` (the path without `truth.`), channel `index`, `path` the whole
    /// path for messages; an unset per-channel actuator gain or pole is filled with the rig's
    /// `rig` value first. `None`: no such field.
    fn slot(
        &mut self,
        _field: &str,
        _index: Option<usize>,
        _path: &str,
        _rig: &QmParams,
    ) -> Option<SlotResult<'_>> {
        None
    }

    /// Resolves what the run used for `scenario.resolved.toml` (the rig's actuator gain and
    /// pole where the model leaves them unset).
    fn resolve(&mut self, _rig: &QmParams) {}

    /// The actuator's stroke and velocity limits of channel `j` (m, m/s), for the warnings.
    fn actuator_limits(&self, _j: usize) -> (Option<f64>, Option<f64>) {
        (None, None)
    }

    /// The actuator's transport delay, samples (`truth.actuator.delay_samples`).
    fn delay_samples(&self) -> usize {
        0
    }

    /// Builds the model for `plant` (which [`fits`] it) with the sensor model and the
    /// sample period `ts` (> 0); validation errors with their section prefixes.
    ///
    /// # Errors
    /// As [`build_truth`](super::build_truth).
    fn build(
        &self,
        sensors: &SensorConfig,
        plant: TruthPlant<'_>,
        ts: f64,
    ) -> Result<Box<dyn PhysicalSubstructure>, TruthError>;
}

/// Whether `truth` fits `plant`; the refusal names the model(s) the plant needs.
///
/// # Errors
/// The message (without a key; the scenario names `truth.model`).
pub fn fits(truth: &TruthConfig, plant: PlantKind) -> Result<(), String> {
    let spec = truth.spec();
    if spec.plant() == plant {
        return Ok(());
    }
    let fitting: Vec<&dyn TruthSpec> = TruthConfig::registry()
        .iter()
        .map(|t| t.spec())
        .filter(|t| t.plant() == plant)
        .collect();
    let quoted = |ts: &[&dyn TruthSpec]| {
        ts.iter()
            .map(|t| format!("\"{}\"", t.model()))
            .collect::<Vec<_>>()
            .join(" or ")
    };
    Err(match fitting.as_slice() {
        [one] => format!(
            "a `plant = \"{}\"` scenario needs `truth.model = \"{}\"` ({}), got \"{}\"",
            plant.name(),
            one.model(),
            one.role(),
            spec.model()
        ),
        several => {
            let others: Vec<String> = TruthConfig::registry()
                .iter()
                .map(|t| t.spec())
                .filter(|t| t.plant() != plant)
                .map(|t| format!("`{}`: plant = \"{}\"", t.model(), t.plant().name()))
                .collect();
            format!(
                "`{}` needs another plant ({}); the {} uses {}",
                spec.model(),
                others.join("; "),
                plant.description(),
                quoted(several)
            )
        }
    })
}

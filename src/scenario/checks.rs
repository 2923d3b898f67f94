//! Checks across sections that no section can make alone: the truth model fits the plant
//! (each model's spec says which, `truth/spec.rs`), and the excitation has one channel per
//! excitation input of the plant (`d1, d2` of the QM rig; the columns of `G1` of a
//! transfer-function plant; the excitations of a component plant's numerical substructure).

use super::Scenario;
use super::components::NumericalConfig;
use crate::config::ConfigError;
use crate::model::PlantKind;

/// The number of excitation channels `d` of the scenario's plant.
pub fn plant_excitations(sc: &Scenario) -> usize {
    match (sc.plant, &sc.tf, &sc.components) {
        (PlantKind::Tf, Some(tf), _) => tf.g1.first().map_or(0, Vec::len),
        (PlantKind::Components, _, Some(c)) => match &c.numerical {
            NumericalConfig::Structure(s) => s.n_excitations(),
            NumericalConfig::StateSpace(s) => s.n_excitations,
        },
        _ => crate::truth::N_CHANNELS,
    }
}

/// Refuses a truth model that does not fit the plant (each model's spec names its plant,
/// [`crate::truth::fits`]).
pub(super) fn truth_fits(sc: &Scenario) -> Result<(), ConfigError> {
    crate::truth::fits(&sc.truth, sc.plant).map_err(|m| ConfigError::new("truth.model", m))
}

/// Refuses a signal whose channel count is not the plant's, naming the key that sets it.
pub(super) fn channels(sc: &Scenario) -> Result<(), ConfigError> {
    let nd = plant_excitations(sc);
    let n = sc.signal.n_channels().map_err(|e| e.within("signal"))?;
    if n == nd {
        return Ok(());
    }
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    let what = format!(
        "the plant has {nd} excitation channel{} (d1{})",
        plural(nd),
        if nd > 1 {
            format!("..d{nd}")
        } else {
            String::new()
        }
    );
    let key = sc.signal.delay_key();
    Err(match sc.signal.kind() {
        "ground-motion" => ConfigError::new(
            "signal.channels",
            format!("{n} channel{} of the record, {what}", plural(n)),
        ),
        "road-csv" | "road-iso8608" => ConfigError::new(
            "signal.kind",
            format!(
                "a `{}` road drives 2 wheels (front, rear), {what}",
                sc.signal.kind()
            ),
        ),
        _ if key == "delays" => ConfigError::new(
            "signal.delays",
            format!("has {n} value{}, one per channel: {what}", plural(n)),
        ),
        _ => ConfigError::new(
            "signal.wheelbase",
            format!(
                "`wheelbase`/`speed` (or their defaults) give the 2 delays [0, wheelbase / speed], \
                 {what}: give `delays` with {nd} value{}",
                plural(nd)
            ),
        ),
    })
}

//! The scenario of a subcommand: `--set` / `--controllers` ([`OverrideArgs`], parsed once
//! into [`Overrides`] and passed down), the loading and design of the scenario ([`load`])
//! and its warnings ([`check_warnings`]).

use std::path::Path;

use anyhow::{Context, Result, bail};

use dss_nn::scenario::overrides::Override;
use dss_nn::scenario::{Scenario, lint};
use dss_nn::signal::Excitation;
use dss_nn::sim::Setup;

/// `--set key.path=value` (repeatable) and `--controllers a,b` of `run`, `design` and
/// `sweep`: overrides of the scenario's keys, applied before it is parsed
/// ([`dss_nn::scenario::overrides`]).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct OverrideArgs {
    /// Override a key of the scenario, e.g. `--set design.lqr_r=1e-5` or
    /// `--set truth.actuator.gain[1]=40` (repeatable; later ones win; the same key paths and
    /// checks as the TOML file).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Run only these controllers (comma-separated ids), instead of the scenario's list.
    #[arg(long, value_delimiter = ',', value_name = "IDS")]
    pub controllers: Vec<String>,
}

/// The parsed overrides of one invocation, in the order given (`--controllers` last).
#[derive(Debug, Clone, Default)]
pub struct Overrides(Vec<Override>);

impl Overrides {
    /// Parses the overrides of the command line.
    ///
    /// # Errors
    /// A malformed `--set` (no `=`, empty key).
    pub fn parse(args: &OverrideArgs) -> Result<Self> {
        let mut v = args
            .set
            .iter()
            .map(|s| Override::parse(s).map_err(anyhow::Error::msg))
            .collect::<Result<Vec<_>>>()?;
        if !args.controllers.is_empty() {
            v.push(Override::controllers(&args.controllers));
        }
        Ok(Self(v))
    }
}

/// Loads and validates the scenario `path` with `overrides` and designs its controller.
pub fn load(path: &Path, overrides: &Overrides) -> Result<(Scenario, Setup)> {
    let sc = Scenario::load_with(path, &overrides.0)?;
    let setup = Setup::new(&sc).with_context(|| format!("designing {}", path.display()))?;
    Ok((sc, setup))
}

/// Prints the warnings of `sc` that need its excitation's length alone
/// ([`lint::length_warnings`]: a record in ms) on stderr, before the size limits that such a
/// record trips; refused with `strict`.
pub fn check_length(
    sc: &Scenario,
    path: &Path,
    signal: &dyn Excitation,
    strict: bool,
) -> Result<()> {
    report(path, &lint::length_warnings(sc, signal.duration()), strict)
}

/// Prints the warnings of `sc` with its built `signal` on stderr (`warning: <file>: ...`);
/// with `strict`, refuses the scenario when there is any. The excitation is sampled whole:
/// call it after the size limits.
pub fn check_warnings(
    sc: &Scenario,
    path: &Path,
    signal: &dyn Excitation,
    strict: bool,
) -> Result<()> {
    let stats = lint::SignalStats::of(signal, sc.sample_time);
    let mut warnings = lint::warnings(sc, &stats);
    warnings.extend(lint::plant_warnings(sc, signal, &stats));
    report(path, &warnings, strict)
}

fn report(path: &Path, warnings: &[lint::Warning], strict: bool) -> Result<()> {
    for w in warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    if strict && !warnings.is_empty() {
        bail!(
            "{}: {} warning(s) refused with --strict (nothing was run or written)",
            path.display(),
            warnings.len()
        );
    }
    Ok(())
}

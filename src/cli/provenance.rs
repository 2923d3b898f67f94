//! What every output folder records about the command that made it:
//!
//! - `scenario.resolved.toml` ([`dss_nn::scenario::resolved`]): every key with its value,
//!   a scenario that `dss-nn run` accepts and that reproduces the run's numbers;
//! - `run.json`: the dss-nn version, the command line, the working directory, the scenario
//!   file and its name, the test in one line each, and the peak memory.
//!
//! Both are staged with the folder's other files ([`super::write`]).

use std::path::Path;

use anyhow::{Context, Result};

use dss_nn::scenario::{Scenario, describe, resolved};

/// The resolved scenario's file name.
pub const RESOLVED: &str = "scenario.resolved.toml";
/// The provenance file's name.
pub const RUN_JSON: &str = "run.json";

/// The text of `scenario.resolved.toml` for the scenario `sc` (its relative paths made
/// absolute against [`Scenario::base_dir`], the scenario file's directory).
pub fn resolved_text(sc: &Scenario) -> Result<String> {
    resolved::resolved_toml(sc)
        .map_err(anyhow::Error::msg)
        .context("writing the resolved scenario")
}

/// The peak resident memory of this process so far (`VmHWM` of `/proc/self/status`, bytes);
/// `None` where there is no such file (not Linux).
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The text of `run.json`: `command` (`run`, `design`, `sweep`, `merge`, `compare`), the
/// scenario file and the scenario, if any, and `peak_rss_mb`, the peak resident memory of
/// the command when the file was made (MB = 1e6 bytes; `null` where the system does not
/// tell).
pub fn run_json(command: &str, scenario: Option<(&Path, &Scenario)>) -> Result<String> {
    let mut v = serde_json::json!({
        "format": "dss-nn-run",
        "version": 1,
        "dss_nn_version": env!("CARGO_PKG_VERSION"),
        "command": command,
        "command_line": std::env::args().collect::<Vec<_>>(),
        "working_directory": std::env::current_dir()
            .map(|d| d.display().to_string())
            .unwrap_or_default(),
    });
    if let Some((path, sc)) = scenario {
        v["scenario_file"] = serde_json::json!(path.display().to_string());
        v["scenario"] = serde_json::json!(sc.name);
        v["excitation"] = serde_json::json!(sc.signal.summary());
        v["plant"] = serde_json::json!(describe::plant_summary(sc));
        v["rig"] = serde_json::json!(describe::truth_summary(sc));
        v["controllers"] =
            serde_json::json!(sc.controllers.iter().map(|c| c.id()).collect::<Vec<_>>());
    }
    // made last, so the peak covers the runs and the figures
    v["peak_rss_mb"] = serde_json::json!(peak_rss_bytes().map(|b| b as f64 / 1e6));
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

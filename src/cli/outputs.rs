//! What every output folder records about the command that made it, and the checks of a
//! scenario before a run starts:
//!
//! - `scenario.resolved.toml` ([`dss_nn::scenario::resolved`]): every key with its value,
//!   a scenario that `dss-nn run` accepts and that reproduces the run's numbers;
//! - `run.json`: the dss-nn version, the command line, the working directory, the scenario
//!   file and its name, and the test in one line each;
//! - `manifest.txt` ([`dss_nn::io::manifest`]): the files dss-nn wrote there, so that a rerun
//!   removes the stale ones (after the new ones are in place) and nothing else;
//! - the warnings of [`dss_nn::scenario::lint`], printed on stderr, refused with `--strict`.

use std::path::Path;

use anyhow::{Context, Result, bail};

use dss_nn::io::manifest::OutputFiles;
use dss_nn::scenario::{Scenario, describe, lint, resolved};
use dss_nn::signal::Excitation;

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

/// The text of `run.json`: `command` (`run`, `design`, `sweep`, `merge`), the scenario file
/// and the scenario, if any, and `peak_rss_mb`, the peak resident memory of the command
/// when the file was made (MB = 1e6 bytes; `null` where the system does not tell).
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
    // written last, so the peak covers the runs and the figures
    v["peak_rss_mb"] = serde_json::json!(peak_rss_bytes().map(|b| b as f64 / 1e6));
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// Writes `texts` into `dir` under the manifest protocol: the manifest of old and new files
/// first, then every file (`between` is called before each, e.g. to stop on Ctrl-C), then
/// the final manifest and the removal of the stale files of an earlier run.
pub fn write_all(
    dir: &Path,
    texts: &[(String, Vec<u8>)],
    mut between: impl FnMut(&[String]) -> Result<()>,
) -> Result<()> {
    let files = OutputFiles::begin(dir, texts.iter().map(|(n, _)| n.clone()))?;
    let mut written = Vec::new();
    for (name, bytes) in texts {
        between(&written)?;
        dss_nn::io::atomic::write_atomic(&dir.join(name), bytes)
            .with_context(|| format!("writing {}", dir.join(name).display()))?;
        written.push(name.clone());
    }
    files.finish()?;
    Ok(())
}

/// Prints the warnings of `sc` with its built `signal` on stderr (`warning: <file>: ...`);
/// with `strict`, refuses them.
pub fn check_warnings(
    sc: &Scenario,
    path: &Path,
    signal: &dyn Excitation,
    strict: bool,
) -> Result<()> {
    let stats = lint::SignalStats::of(signal, sc.sample_time);
    let warnings = lint::warnings(sc, &stats);
    for w in &warnings {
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

/// Refuses an output beyond the free space of `dir`'s file system (its nearest existing
/// ancestor when it does not exist yet), and prints the estimated wall time of a command
/// predicted to take more than a minute (stderr, one line).
pub fn check_disk_and_note(
    estimate: &dss_nn::scenario::limits::Estimate,
    sc: &Scenario,
    path: &Path,
    dir: &Path,
) -> Result<()> {
    let free = available_bytes(dir);
    estimate
        .check_disk(&sc.limits, free.map(|b| (b, dir)))
        .with_context(|| format!("{}", path.display()))?;
    if let Some(note) = estimate.wall_note() {
        eprintln!("note: {}: {note}", path.display());
    }
    Ok(())
}

/// Bytes available to an unprivileged user on the file system of `dir`, or of its nearest
/// existing ancestor when it does not exist yet (`statvfs`); `None` where that cannot be
/// told (not Unix, no ancestor, a failed call).
fn available_bytes(dir: &std::path::Path) -> Option<f64> {
    let abs = std::path::absolute(dir).ok()?;
    let existing = abs.ancestors().find(|p| p.exists())?;
    statvfs_available(existing)
}

#[cfg(unix)]
fn statvfs_available(path: &std::path::Path) -> Option<f64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a NUL-terminated path, `st` a buffer of the struct statvfs fills.
    let rc = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it initialized `st`.
    let st = unsafe { st.assume_init() };
    Some(st.f_bavail as f64 * st.f_frsize as f64)
}

#[cfg(not(unix))]
fn statvfs_available(_: &std::path::Path) -> Option<f64> {
    None
}

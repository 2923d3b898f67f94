//! `dss-nn run`: the closed-loop DSS test of a scenario, one run per listed controller.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use dss_nn::scenario::Scenario;
use dss_nn::sim::files;
use dss_nn::sim::run::{Quiet, run_controller};
use dss_nn::sim::setup::Setup;

/// Loads and validates a scenario and designs its controller.
pub fn load(path: &Path) -> Result<(Scenario, Setup)> {
    let sc = Scenario::load(path)?;
    let setup = Setup::new(&sc).with_context(|| format!("designing {}", path.display()))?;
    Ok((sc, setup))
}

/// Runs every controller of the scenario and writes the CSVs atomically.
pub fn cmd_run(path: &Path, out: Option<PathBuf>, quiet: bool) -> Result<()> {
    let (sc, setup) = load(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let signal = dss_nn::signal::build_signal(&sc.signal, base)
        .with_context(|| format!("{}: signal", path.display()))?;
    let mut truth = dss_nn::sim::setup::build_truth(&sc, &setup)
        .with_context(|| format!("{}", path.display()))?;
    let ts = sc.sample_time;
    let mut texts = Vec::new();
    let mut rows = Vec::new();
    for &c in &sc.controllers {
        let r = run_controller(&setup, c, truth.as_mut(), signal.as_ref(), &mut Quiet)
            .with_context(|| format!("running {}", c.id()))?;
        if let dss_nn::sim::run::RunStatus::Diverged { .. } = &r.status {
            eprintln!("warning: {}: {}", c.id(), r.status);
        }
        texts.push((
            format!("timeseries-{}.csv", c.id()),
            files::timeseries_csv(&r, ts)?,
        ));
        rows.push(files::summarize(&r, ts)?);
    }
    texts.push(("summary.csv".into(), files::summary_csv(&rows)?));
    let dir = out.unwrap_or_else(|| sc.output_dir());
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    for (name, text) in &texts {
        files::write_file(&dir, name, text)?;
    }
    if !quiet {
        println!("scenario {} -> {}", sc.name, dir.display());
        println!(
            "{:<20} {:>13} {:>13} {:>13}  status",
            "controller", "ISE y1", "ISE y2", "ISE total"
        );
        for r in &rows {
            println!(
                "{:<20} {:>13.4e} {:>13.4e} {:>13.4e}  {}",
                r.controller,
                r.ise.first().copied().unwrap_or(0.0),
                r.ise.get(1).copied().unwrap_or(0.0),
                r.ise_total,
                r.status
            );
        }
    }
    Ok(())
}
